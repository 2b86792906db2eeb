"""``handover sweep``: many episodes of ``handover run`` on a Dask cluster into a Parquet dataset, and their report.

``handover sweep SPEC.yaml --out DIR`` runs every episode of the spec
(``docs/sweeps.md``) that DIR does not have yet, on a local cluster of one
worker process per core (``--workers N``) or on a running one
(``--scheduler tcp://HOST:PORT``); ``handover sweep report DIR --by COLUMNS``
prints the success rates, causes of failure and metrics per group and draws
them. Exit codes: 0 every episode ran (whatever its outcome); 1 some episode
raised (its row holds the error); 2 bad input; 130 interrupted.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from handover_tasks.arguments import InputError, number_in, output_folder, whole_in
from handover_tasks.cli.common import EXIT_NOT_SUCCESS, EXIT_SUCCESS

# handover_tasks.sweeps is imported by the handlers: Dask, pyarrow and matplotlib take seconds to import,
# which every other command would pay at each start.

REPORT = "report"
EXIT_INTERRUPTED = 130
"""Stopped by Ctrl-C (the shell's code for SIGINT); the rows of the finished episodes are written."""

USAGE = """
  handover sweep SPEC.yaml --out DIR [--workers N | --scheduler tcp://HOST:PORT] [--keep-runs]
  handover sweep report DIR [--by COLUMN,...] [--plots FOLDER]"""


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``handover sweep`` (and its ``report``)."""
    parser = subparsers.add_parser(
        "sweep",
        help="run a sweep of episodes on Dask, or report one",
        description="Run the episodes of a sweep spec on Dask into a Parquet dataset (docs/sweeps.md), or report them."
        " 'handover sweep SPEC.yaml --help' and 'handover sweep report --help' list each form's options.",
        usage=USAGE,
    )
    parser.add_argument("target", metavar="SPEC.yaml | report", help="the sweep's spec, or 'report'")
    parser.add_argument("rest", nargs=argparse.REMAINDER, metavar="ARGUMENTS", help="the options of either form")
    # The two forms take different arguments: each has its own parser, of the same one-line-error kind.
    parser.set_defaults(handler=_Handler(_run_parser(type(parser)), _report_parser(type(parser))))


def add_run_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the arguments of running a spec: ``SPEC.yaml``, ``--out`` and where to run (``handover campaign``'s too)."""
    parser.add_argument("spec", type=Path, metavar="SPEC.yaml", help="the sweep spec (docs/sweeps.md)")
    parser.add_argument(
        "--out", type=output_folder, required=True, metavar="DIR", help="the sweep's folder: DIR/episodes/"
    )
    where = parser.add_mutually_exclusive_group()
    where.add_argument(
        "--workers", type=whole_in(1, 256), metavar="N", help="local worker processes (default 1 per core)"
    )
    where.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="a running 'dask scheduler' instead")
    parser.add_argument(
        "--connect-timeout",
        type=number_in(0.0, 3600.0, "s"),
        default=10.0,
        metavar="SECONDS",
        help="to reach the scheduler and find a worker (default 10)",
    )
    parser.add_argument("--keep-runs", action="store_true", help="keep each episode's run folder in DIR/runs/KEY")


def _run_parser(kind: type[argparse.ArgumentParser]) -> argparse.ArgumentParser:
    parser = kind(prog="handover sweep", description="Run every episode of SPEC.yaml that DIR does not have yet.")
    add_run_arguments(parser)
    return parser


def _report_parser(kind: type[argparse.ArgumentParser]) -> argparse.ArgumentParser:
    parser = kind(prog="handover sweep report", description="Success rates, causes and metrics of a sweep, by group.")
    parser.add_argument("folder", type=Path, metavar="DIR", help="a sweep's folder (its --out)")
    parser.add_argument("--by", default="", metavar="COLUMN,...", help="group by these columns (default: one group)")
    parser.add_argument("--plots", type=output_folder, metavar="FOLDER", help="where the PNGs go (default DIR/report)")
    return parser


class _Handler:
    """Parses the rest of the command line with the parser of the form the first argument names."""

    def __init__(self, run: argparse.ArgumentParser, report: argparse.ArgumentParser) -> None:
        self.run = run
        self.report = report

    def __call__(self, arguments: argparse.Namespace) -> int:
        if arguments.target == REPORT:
            return _report(self.report.parse_args(arguments.rest))
        return _sweep(self.run.parse_args([arguments.target, *arguments.rest]))


@dataclass(frozen=True)
class Ran:
    """What one invocation ran: its exit code so far, the episodes it ran, on how many workers, in how long."""

    code: int
    episodes: int = 0
    workers: int = 0
    wall_s: float = 0.0


def run_missing(arguments: argparse.Namespace) -> Ran:
    """Run every episode of ``arguments.spec`` that ``arguments.out`` does not have yet, saying what it did.

    ``handover campaign`` runs its spec through this too. The code is 0 when every episode ran (whatever
    its outcome), 1 when some episode raised, 130 when interrupted (the finished episodes are written).

    Raises:
        InputError: the spec is refused, or the scheduler cannot be used.
    """
    from handover_tasks.sweeps import dataset
    from handover_tasks.sweeps.driver import SchedulerError, connect, sweep
    from handover_tasks.sweeps.plan import plan
    from handover_tasks.sweeps.spec import read_spec

    try:
        episodes = plan(read_spec(arguments.spec))
    except ValueError as error:  # SpecError: every problem, one per line
        raise InputError(str(error)) from None
    have = dataset.keys(arguments.out)
    todo = [episode for episode in episodes if episode.key not in have]
    print(f"{len(episodes)} episodes; {len(episodes) - len(todo)} already in {arguments.out}, {len(todo)} to run")
    if not todo:
        return Ran(EXIT_SUCCESS)
    try:
        with connect(arguments.scheduler, arguments.workers, arguments.connect_timeout) as client:
            workers = len(client.scheduler_info()["workers"])
            started = time.perf_counter()
            tally = sweep(client, todo, arguments.out, arguments.keep_runs)
            elapsed = time.perf_counter() - started
    except SchedulerError as error:
        raise InputError(str(error)) from None
    except KeyboardInterrupt:
        folder = dataset.episodes_folder(arguments.out)
        print(f"interrupted; the episodes finished so far are in {folder}: the same command goes on", file=sys.stderr)
        return Ran(EXIT_INTERRUPTED)
    print(
        f"ran {tally.done} episodes on {workers} worker{'' if workers == 1 else 's'} "
        f"in {elapsed:.1f} s ({tally.done / elapsed:.2f}/s): "
        f"{tally.done - tally.failed - tally.errors} succeeded, {tally.failed} did not, {tally.errors} raised; "
        f"wrote {dataset.episodes_folder(arguments.out)}"
    )
    return Ran(EXIT_NOT_SUCCESS if tally.errors else EXIT_SUCCESS, tally.done, workers, elapsed)


def _sweep(arguments: argparse.Namespace) -> int:
    return run_missing(arguments).code


def _report(arguments: argparse.Namespace) -> int:
    from handover_tasks.sweeps import dataset
    from handover_tasks.sweeps.report import columns_of, format_metrics, format_rates, group, plot

    rows = dataset.read(arguments.folder).to_pylist()
    if not rows:
        raise InputError(f"{arguments.folder} has no episodes; run 'handover sweep SPEC.yaml --out {arguments.folder}'")
    by = [column.strip().replace("-", "_") for column in arguments.by.split(",") if column.strip()]
    valid = columns_of(rows)
    unknown = [column for column in by if column not in valid and column.replace("_", "-") not in valid]
    if unknown:
        raise InputError(f"unknown --by column {unknown[0]!r}; valid columns: {', '.join(valid)}")
    by = [column if column in valid else column.replace("_", "-") for column in by]
    groups = group(rows, by)
    print(f"{len(rows)} episodes in {arguments.folder}")
    print("\n".join(format_rates(groups, by)))
    print()
    print("\n".join(format_metrics(groups, by)))
    paths = plot(groups, arguments.plots or arguments.folder / REPORT)
    print("wrote " + ", ".join(str(path) for path in paths))
    return EXIT_SUCCESS
