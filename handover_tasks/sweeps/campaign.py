"""A reliability campaign's numbers: from a sweep's dataset of episodes under faults to ``campaign.json`` and a report.

A campaign is a sweep (the same spec, the same Dask machinery, the same
resumable Parquet dataset) whose spec puts faults on every task, behavior and
release rule over a population (``docs/faults.md``). Its numbers, overall and
per fault, are read from the dataset's rows:

* ``hangs``: episodes that reached no terminal within their time budget (the
  runner stopped them at the budget: every state of a shipped sequence that
  waits for the person has a timeout, so a budget reached is a machine stuck);
* ``crashes``: episodes an exception came out of (the row's ``error``);
* ``invariant_violations``: episodes a runtime monitor aborted
  (``fsmcore.episode.monitors``: the invariants and the hand-force limit);
* ``objects_lost``: episodes that ended with the object out of reach of both
  graspers, and ``objects_lost_pull_rule`` those under the pull release rule;
* ``max_hand_force_n``: the largest force on the person's hand in any episode;
* the outcomes by ``cause`` (``docs/outcomes.md``) and episodes per second.
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Mapping, Sequence
from functools import partial
from pathlib import Path
from typing import get_args

from fsmcore.episode.monitors import HandForceLimit, Invariant
from handover_tasks.outputs import write_whole

NO_FAULT = "none"
"""The fault column's label of episodes without a fault (the campaign's baseline)."""

CAMPAIGN_JSON = "campaign.json"
REPORT_MD = "report.md"

MONITORS = (HandForceLimit.name, *(monitor.name for monitor in get_args(Invariant)))
"""The names a runtime monitor's abort reason starts with (``EpisodeRunner``: ``"NAME: violation"``)."""

BUDGET_REASON = "no terminal within"
"""How the runner's reason starts when an episode reached its time budget (``EpisodeRunner._cause``)."""

Row = Mapping[str, object]


def is_hang(row: Row) -> bool:
    """The episode reached no terminal within its time budget."""
    return row.get("outcome") == "timeout" and str(row.get("reason") or "").startswith(BUDGET_REASON)


def is_crash(row: Row) -> bool:
    """An exception came out of the episode."""
    return row.get("error") is not None


def is_violation(row: Row) -> bool:
    """A runtime monitor aborted the episode."""
    reason = str(row.get("reason") or "")
    return row.get("outcome") == "aborted" and any(reason.startswith(f"{name}:") for name in MONITORS)


def tally(rows: Sequence[Row]) -> dict[str, object]:
    """The campaign's numbers over ``rows``; ``episodes_per_worker_second`` from the episodes' own run times."""
    lost = [row for row in rows if row.get("object_lost")]
    forces = [value for row in rows if isinstance(value := row.get("max_hand_force_n"), float)]
    worker_seconds = sum(value for row in rows if isinstance(value := row.get("elapsed_s"), float))
    causes = Counter(str(row.get("cause") or ("error" if is_crash(row) else row.get("outcome"))) for row in rows)
    return {
        "episodes": len(rows),
        "hangs": sum(map(is_hang, rows)),
        "crashes": sum(map(is_crash, rows)),
        "invariant_violations": sum(map(is_violation, rows)),
        "objects_lost": len(lost),
        "objects_lost_pull_rule": sum(row.get("release_rule") == "pull" for row in lost),
        "max_hand_force_n": max(forces, default=0.0),
        "causes": dict(sorted(causes.items())),
        "episodes_per_worker_second": len(rows) / worker_seconds if worker_seconds > 0 else 0.0,
    }


def fault_of(row: Row) -> str:
    """The row's fault choice as the dataset writes it, or ``NO_FAULT``."""
    return str(row.get("faults") or NO_FAULT)


def fault_name(row: Row) -> str:
    """The name of the row's fault (its parameters dropped), or ``NO_FAULT``."""
    return fault_of(row).partition(":")[0]


def summarise(rows: Sequence[Row], runs: Sequence[Mapping[str, float]]) -> dict[str, object]:
    """``campaign.json``'s content: the overall numbers, the invocations' speed, then the numbers per fault.

    Args:
        rows: every episode of the campaign.
        runs: one ``{episodes, wall_s, workers}`` per invocation that ran episodes, oldest first.
    """
    ran = sum(run["episodes"] for run in runs)
    wall = sum(run["wall_s"] for run in runs)
    names = sorted({fault_name(row) for row in rows}, key=lambda name: (name != NO_FAULT, name))
    by_fault = {name: tally([row for row in rows if fault_name(row) == name]) for name in names}
    return {
        **tally(rows),
        "episodes_per_second": ran / wall if wall > 0 else 0.0,
        "runs": list(runs),
        "faults": by_fault,
    }


def read_runs(out: Path) -> list[dict[str, float]]:
    """The invocations recorded in ``out``'s ``campaign.json`` so far (none when it has none)."""
    try:
        runs = json.loads((out / CAMPAIGN_JSON).read_text(encoding="utf-8")).get("runs", [])
    except (OSError, ValueError, AttributeError):
        return []
    return [dict(run) for run in runs if isinstance(run, dict)]


def write(out: Path, content: Mapping[str, object]) -> list[Path]:
    """Write ``campaign.json`` and ``report.md`` into ``out``, each whole (``outputs.write_whole``).

    A write that fails (a full disk) is one line, and leaves no earlier ``campaign.json`` that
    would pass for this tally: its record of earlier invocations (``runs``) goes with it, so the
    next invocation's rate counts from there; the dataset keeps every episode.

    Raises:
        OutputError: a file could not be written.
    """
    paths = []
    for name, text in ((CAMPAIGN_JSON, json.dumps(content, indent=2) + "\n"), (REPORT_MD, format_report(content))):
        path = out / name
        write_whole(f"the campaign's {name}", path, partial(Path.write_text, data=text, encoding="utf-8"))
        paths.append(path)
    return paths


_COLUMNS = ("episodes", "hangs", "crashes", "invariant_violations", "objects_lost", "objects_lost_pull_rule")


def format_report(content: Mapping[str, object]) -> str:
    """The campaign's report in Markdown: a table of the numbers per fault and overall, then the causes."""
    faults = content["faults"]
    assert isinstance(faults, dict)
    header = [*_COLUMNS, "max hand force (N)", "episodes/worker-s"]
    lines = [
        "# Fault campaign",
        "",
        f"{content['episodes']} episodes, {float(content['episodes_per_second']):.2f} episodes/s (wall, all workers).",  # type: ignore[arg-type]
        "",
        "| fault | " + " | ".join(header) + " |",
        "|---" * (len(header) + 1) + "|",
    ]
    for name, numbers in [*faults.items(), ("**all**", content)]:
        cells = [str(numbers[column]) for column in _COLUMNS]
        cells += [f"{numbers['max_hand_force_n']:.1f}", f"{numbers['episodes_per_worker_second']:.3f}"]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines += ["", "## Outcomes by cause", "", "| fault | causes |", "|---|---|"]
    for name, numbers in [*faults.items(), ("**all**", content)]:
        causes = ", ".join(f"{cause} {count}" for cause, count in numbers["causes"].items())
        lines.append(f"| {name} | {causes} |")
    return "\n".join(lines) + "\n"
