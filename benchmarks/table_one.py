"""The paper's Table I from simulation: failed handovers per task and behavior, on each propulsion.

N people of the seeded study population (``--participant person``, seeds
0..N-1) each do the three tasks with the rigid and the compliant robot, two
rounds each, as in the paper's study, on the ideal and on Astrobee's
propulsion. The episodes are a sweep spec built here and run by the sweep
machinery (``handover_tasks.sweeps``, docs/sweeps.md): on a local Dask cluster,
resumable (run the same command again and it runs only the episodes ``--out``
lacks), every finished episode a row of the Parquet dataset in ``OUT/episodes``.
The table is then read from that dataset (each episode's latest row with its
options), so ``--report-only`` reports a sweep that is still running or was stopped.

A simulated person repeats a round exactly (docs/study.md), so a person's two
rounds of a condition are one episode, which the sweep runs once. The table
counts failed handovers over the 2 N rounds as the paper does; the 95 % Wilson
interval of the failure rate and the two-sided Fisher exact test rigid against
compliant are over the N people, the independent trials (counting one episode
twice would shrink the intervals and the p-values without any new evidence).
Failures are listed by cause (docs/outcomes.md), with each cell's median peak
end-effector displacement and peak hand force.

Usage::

    python benchmarks/table_one.py [--people 10] [--out runs/table_one-10] [--workers N]
    python benchmarks/table_one.py --people 200 --out /work/runs/table200 --workers 1
    python benchmarks/table_one.py --people 200 --out /work/runs/table200 --report-only

``--json FILE`` also writes the table as JSON.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.stats import fisher_exact

from handover_tasks.sweeps import dataset
from handover_tasks.sweeps.driver import connect, sweep
from handover_tasks.sweeps.plan import VERSION, Episode, plan
from handover_tasks.sweeps.report import Group, group, wilson
from handover_tasks.sweeps.spec import read_text
from handover_tasks.tasks import TASKS

BEHAVIORS = ("rigid", "compliant")
PROPULSIONS = ("ideal", "astrobee")
ROUNDS = 2
"""Rounds of each task and behavior per person, as in the paper's study."""
PAPER = {"robot-to-human": (3, 3), "human-to-robot": (0, 2), "collaborative": (2, 3)}
"""The paper's Table I: failed handovers, rigid and compliant, of 10 people x 2 rounds."""


def spec_text(people: int, tasks: Sequence[str], propulsions: Sequence[str], backend: str) -> str:
    """The sweep spec of the table: every person, task, behavior and propulsion once."""
    grid = {
        "participant": ["person"],
        "backend": [backend],
        "task": list(tasks),
        "behavior": list(BEHAVIORS),
        "propulsion": list(propulsions),
        "seed": {"from": 0, "to": people - 1},
    }
    return json.dumps({"description": f"Table I: {people} people", "grid": grid})  # JSON is YAML


@dataclass(frozen=True)
class Cell:
    """One task and behavior on one propulsion: people, how many failed, why, the failure rate's interval.

    ``displacement_mm`` and ``hand_n`` are the medians over its episodes' handovers of the peak
    end-effector displacement and of the episodes' peak hand force (None when there are none).
    """

    people: int
    failed: int
    errors: int
    causes: Mapping[str, int]
    displacement_mm: float | None = None
    hand_n: float | None = None

    @property
    def interval(self) -> tuple[float, float]:
        """The failure rate's 95 % Wilson interval, over the people."""
        return wilson(self.failed, self.people)

    @staticmethod
    def of(item: Group | None) -> Cell:
        """The cell of a report group (an empty cell when no episode of it is in the dataset yet)."""
        if item is None:
            return Cell(0, 0, 0, {})
        displacement, hand = (item.metrics.get(name) for name in ("peak_ee_displacement_m", "max_hand_force_n"))
        return Cell(
            item.episodes,
            item.episodes - item.successes,
            item.errors,
            dict(item.causes.most_common()),
            1e3 * float(np.median(displacement)) if displacement else None,
            float(np.median(hand)) if hand else None,
        )


def fisher(rigid: Cell, compliant: Cell) -> float | None:
    """The two-sided Fisher exact p-value of failed against succeeded, rigid against compliant (None when empty)."""
    if rigid.people == 0 or compliant.people == 0:
        return None
    table = [[rigid.failed, rigid.people - rigid.failed], [compliant.failed, compliant.people - compliant.failed]]
    return float(fisher_exact(table, alternative="two-sided").pvalue)


def table(rows: Sequence[Mapping[str, object]]) -> dict[str, dict[str, dict[str, Cell]]]:
    """The cells by propulsion, task and behavior, from the dataset's rows of this table's episodes."""
    groups = {item.labels: item for item in group(rows, ["propulsion", "task", "behavior"])}
    propulsions = sorted({labels[0] for labels in groups}, key=_order(PROPULSIONS))
    tasks = sorted({labels[1] for labels in groups}, key=_order(tuple(TASKS)))
    return {
        propulsion: {
            task: {behavior: Cell.of(groups.get((propulsion, task, behavior))) for behavior in BEHAVIORS}
            for task in tasks
        }
        for propulsion in propulsions
    }


def _order(names: Sequence[str]) -> Callable[[str], tuple[int, str]]:
    """Sort key: the names in ``names``' order, then any other by name."""
    return lambda name: (names.index(name) if name in names else len(names), name)


def _percent(low: float, high: float) -> str:
    return f"{100 * low:.0f}-{100 * high:.0f}%"


def _pair(rigid: int, compliant: int, rigid_of: int, compliant_of: int) -> str:
    """``3/2 of 20`` when both behaviors ran as often (a finished table), else each with its own count."""
    if rigid_of == compliant_of:
        return f"{rigid}/{compliant} of {rigid_of}"
    return f"{rigid} of {rigid_of}/{compliant} of {compliant_of}"


def _number(value: float | None) -> str:
    return "-" if value is None else f"{value:.1f}"


def _causes(cell: Cell) -> str:
    return ", ".join(f"{cause} {count}" for cause, count in cell.causes.items()) or "-"


def format_table(cells: Mapping[str, Mapping[str, Mapping[str, Cell]]]) -> list[str]:
    """Table I per propulsion: failed rounds, people failed with the rate's interval, Fisher's p, causes."""
    lines = []
    for propulsion, tasks in cells.items():
        lines.append(f"propulsion {propulsion}: failed handovers (of {ROUNDS} rounds per person), rigid / compliant")
        header = (
            f"  {'task':<16} {'rounds failed':>17} {'paper':>7}   {'people failed':>15}  "
            f"{'rigid 95% CI':>12}  {'compliant 95% CI':>16}  {'Fisher p':>8}"
        )
        lines.append(header)
        for task, behaviors in tasks.items():
            rigid, compliant = behaviors["rigid"], behaviors["compliant"]
            rounds = _pair(
                ROUNDS * rigid.failed, ROUNDS * compliant.failed, ROUNDS * rigid.people, ROUNDS * compliant.people
            )
            paper = "/".join(str(count) for count in PAPER[task]) if task in PAPER else "-"
            people = _pair(rigid.failed, compliant.failed, rigid.people, compliant.people)
            p = fisher(rigid, compliant)
            lines.append(
                f"  {task:<16} {rounds:>17} {paper:>7}   {people:>15}  {_percent(*rigid.interval):>12}  "
                f"{_percent(*compliant.interval):>16}  {'-' if p is None else f'{p:.3g}':>8}"
            )
        for task, behaviors in tasks.items():
            for behavior, cell in behaviors.items():
                errors = f"; {cell.errors} raised" if cell.errors else ""
                medians = f"median peak displacement {_number(cell.displacement_mm)} mm, hand {_number(cell.hand_n)} N"
                lines.append(f"  {task} {behavior}: failures by cause: {_causes(cell)}{errors}; {medians}")
    return lines


def as_json(cells: Mapping[str, Mapping[str, Mapping[str, Cell]]]) -> dict[str, object]:
    """The table as JSON: per propulsion and task, each behavior's counts and interval, and Fisher's p."""
    return {
        propulsion: {
            task: {
                **{
                    behavior: {
                        "people": cell.people,
                        "failed": cell.failed,
                        "rounds": ROUNDS * cell.people,
                        "rounds_failed": ROUNDS * cell.failed,
                        "errors": cell.errors,
                        "interval": list(cell.interval),
                        "causes": dict(cell.causes),
                        "median_peak_displacement_mm": cell.displacement_mm,
                        "median_hand_force_n": cell.hand_n,
                    }
                    for behavior, cell in behaviors.items()
                },
                "fisher_p": fisher(behaviors["rigid"], behaviors["compliant"]),
            }
            for task, behaviors in tasks.items()
        }
        for propulsion, tasks in cells.items()
    }


def _names(text: str, valid: Sequence[str], what: str) -> list[str]:
    names = [name.strip() for name in text.split(",") if name.strip()]
    unknown = [name for name in names if name not in valid]
    if unknown or not names:
        raise argparse.ArgumentTypeError(
            f"unknown {what} {unknown[0] if unknown else text!r}; valid: {', '.join(valid)}"
        )
    return names


def _given(options: object) -> str:
    return json.dumps(json.loads(str(options)), sort_keys=True)


def table_rows(episodes: Sequence[Episode], rows: Sequence[Mapping[str, object]]) -> list[Mapping[str, object]]:
    """The rows of ``episodes``: for each, the latest row of this package version with the options it gives.

    Matched by the options the spec gives (participant, backend, task, behavior, propulsion, seed), not
    by key: a key also hashes every other option of ``handover run``, so an option added since the rows
    were written (at its default, which runs as before) would otherwise hide them.
    """
    wanted = {_given(episode.parameters["options"]) for episode in episodes}
    latest: dict[str, Mapping[str, object]] = {}
    for row in rows:
        given = _given(row["options"])
        if row["version"] == VERSION and given in wanted:
            known = latest.get(given)
            if known is None or str(row["finished_at"]) >= str(known["finished_at"]):
                latest[given] = row
    return list(latest.values())


def run(episodes: Sequence[Episode], out: Path, workers: int | None) -> None:
    """Run the episodes ``out`` lacks on a local cluster, printing what ran and how long it took."""
    have = dataset.keys(out)
    todo = [episode for episode in episodes if episode.key not in have]
    print(f"{len(episodes)} episodes; {len(episodes) - len(todo)} already in {out}, {len(todo)} to run", flush=True)
    if not todo:
        return
    with connect(None, workers) as client:
        started = time.perf_counter()
        tally = sweep(client, todo, out)
        elapsed = time.perf_counter() - started
    print(
        f"ran {tally.done} episodes in {elapsed:.1f} s ({elapsed / max(tally.done, 1):.2f} s each): "
        f"{tally.failed} failed, {tally.errors} raised",
        flush=True,
    )


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--people", type=int, default=10, help="people of the population: seeds 0..N-1 (default 10)")
    parser.add_argument("--out", type=Path, help="the sweep's folder (default runs/table_one-N)")
    parser.add_argument("--workers", type=int, help="local Dask worker processes (default one per core)")
    parser.add_argument("--backend", default="mujoco", help="physics backend (default mujoco)")
    parser.add_argument(
        "--tasks",
        type=lambda text: _names(text, tuple(TASKS), "task"),
        default=list(PAPER),  # the paper's three tasks with a person, not robot-to-robot
        help="comma-separated (default the paper's three)",
    )
    parser.add_argument(
        "--propulsions",
        type=lambda text: _names(text, PROPULSIONS, "propulsion"),
        default=list(PROPULSIONS),
        help="comma-separated (default ideal,astrobee)",
    )
    parser.add_argument("--report-only", action="store_true", help="report what OUT has; run nothing")
    parser.add_argument("--json", type=Path, metavar="FILE", help="also write the table as JSON")
    arguments = parser.parse_args(argv)
    if arguments.people < 1 or (arguments.workers is not None and arguments.workers < 1):
        parser.error("--people and --workers must be whole numbers >= 1")
    out = arguments.out or Path("runs") / f"table_one-{arguments.people}"
    episodes = plan(read_text(spec_text(arguments.people, arguments.tasks, arguments.propulsions, arguments.backend)))
    if not arguments.report_only:
        run(episodes, out, arguments.workers)
    rows = table_rows(episodes, dataset.read(out).to_pylist())
    print(
        f"{len(rows)} of the {len(episodes)} episodes are in {out} "
        f"({arguments.backend}, person seeds 0..{arguments.people - 1})"
    )
    cells = table(rows)
    print("\n".join(format_table(cells)))
    if arguments.json is not None:
        arguments.json.write_text(json.dumps(as_json(cells), indent=2) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
