"""``handover campaign``: a reliability campaign, a sweep of episodes under faults, and its numbers.

``handover campaign SPEC.yaml --out DIR`` runs, as ``handover sweep`` does
(Dask, resumable, DIR/episodes/ a Parquet dataset), every episode of a sweep
spec that DIR does not have yet, then writes DIR/campaign.json and
DIR/report.md from every episode DIR holds: per fault and overall, the
episodes, outcomes by cause, hangs, crashes, invariant violations, objects
lost, the largest hand force and the rate (``docs/faults.md``). Exit codes: 0
no hang, no crash and no invariant violation; 1 some; 2 bad input; 130
interrupted (the finished episodes are written and the same command goes on).
"""

from __future__ import annotations

import argparse

from handover_tasks.cli.common import EXIT_NOT_SUCCESS, EXIT_SUCCESS
from handover_tasks.cli.sweep import EXIT_INTERRUPTED, add_run_arguments, run_missing

# handover_tasks.sweeps is imported by the handler: Dask and pyarrow take seconds to import.


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``handover campaign``."""
    parser = subparsers.add_parser(
        "campaign",
        help="run a fault campaign on Dask and write its numbers",
        description=__doc__.splitlines()[0].strip("`").replace("``", ""),
    )
    add_run_arguments(parser)
    parser.set_defaults(handler=handle)


def handle(arguments: argparse.Namespace) -> int:
    """Run the missing episodes, then write and print the campaign's numbers."""
    from handover_tasks.sweeps import campaign, dataset

    ran = run_missing(arguments)
    runs = campaign.read_runs(arguments.out)
    if ran.episodes:
        runs.append({"episodes": ran.episodes, "wall_s": ran.wall_s, "workers": ran.workers})
    rows = dataset.read(arguments.out).to_pylist()
    content = campaign.summarise(rows, runs)
    arguments.out.mkdir(parents=True, exist_ok=True)
    paths = campaign.write(arguments.out, content)
    print(
        f"{content['episodes']} episodes: {content['hangs']} hangs, {content['crashes']} crashes, "
        f"{content['invariant_violations']} invariant violations, {content['objects_lost']} objects lost "
        f"({content['objects_lost_pull_rule']} under the pull rule), largest hand force "
        f"{content['max_hand_force_n']:.1f} N; wrote " + ", ".join(str(path) for path in paths)
    )
    if ran.code == EXIT_INTERRUPTED:
        return ran.code
    broken = content["hangs"] or content["crashes"] or content["invariant_violations"]
    return EXIT_NOT_SUCCESS if broken else EXIT_SUCCESS
