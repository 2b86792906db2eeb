"""A run's folder as ``handover run`` writes it, read back: its summary and its trace.

``summary.json`` carries ``format_version``; a reader of this version refuses
another one rather than misread it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fsmcore import inputs
from fsmcore.episode.trace import COLUMNS, Trace
from fsmcore.errors import HandoverError
from fsmcore.geometry import Vector
from fsmcore.machine.events import EventLog

SUMMARY_FORMAT_VERSION = 1
"""Version of the ``summary.json`` layout; raise it when a field changes meaning or moves."""


class RunFolderError(HandoverError, ValueError):
    """The folder holds no run this version can read; the message says what is missing or different."""


@dataclass(frozen=True)
class RunFolder:
    """One run read back.

    Attributes:
        path: the folder.
        summary: ``summary.json`` as written.
        trace: the timeline and events of the summary with the series of ``trace.csv``.
    """

    path: Path
    summary: dict[str, object]
    trace: Trace

    @property
    def handovers(self) -> list[dict[str, object]]:
        """The per-handover metrics of the summary."""
        metrics = self.summary.get("metrics")
        return list(metrics.get("handovers", [])) if isinstance(metrics, dict) else []

    @property
    def label(self) -> str:
        """The run in a few words: task, backend, behavior, participant, seed."""
        keys = ("task", "backend", "behavior", "participant")
        return " · ".join([*(str(self.summary.get(key, "?")) for key in keys), f"seed {self.summary.get('seed', '?')}"])


def _summary(path: Path) -> dict[str, object]:
    file = path / "summary.json"
    if not file.is_file():
        raise RunFolderError(f"{path} holds no run: no summary.json (give a folder 'handover run --out' wrote)")
    try:
        summary = inputs.loads_json(inputs.read_text(file), inputs.MAX_FILE_BYTES)
    except inputs.BadInputError as refused:
        raise RunFolderError(f"{file} is not a run summary ({refused}); re-run the handover to write it") from None
    if not isinstance(summary, dict):
        raise RunFolderError(f"{file} is not a run summary (expected a JSON object)")
    version = summary.get("format_version")
    if version != SUMMARY_FORMAT_VERSION:
        raise RunFolderError(
            f"{file} has summary format version {version!r}; this version reads {SUMMARY_FORMAT_VERSION} "
            "(re-run the handover with this version)"
        )
    return summary


def _series(file: Path) -> Vector:
    if not file.is_file():
        raise RunFolderError(f"{file.parent} holds no trace.csv beside its summary.json; re-run the handover")
    try:
        rows = [row for _, row in inputs.csv_rows(inputs.read_text(file).splitlines())]
    except inputs.BadInputError as refused:
        raise RunFolderError(f"{file} is not a trace ({refused}); re-run the handover") from None
    if not rows or tuple(rows[0]) != COLUMNS:
        raise RunFolderError(f"{file} has other columns than this version's trace; re-run the handover")
    try:
        return np.array(rows[1:], dtype=float).reshape(-1, len(COLUMNS))
    except ValueError:
        raise RunFolderError(f"{file} has a row that is not {len(COLUMNS)} numbers; re-run the handover") from None


def _log(summary: dict[str, object]) -> EventLog:
    log = EventLog()
    timeline, events = summary.get("timeline", []), summary.get("events", [])
    if not isinstance(timeline, list) or not isinstance(events, list):
        raise RunFolderError("summary.json's timeline and events must be lists; re-run the handover")
    try:
        for entry in timeline:
            log.enter(float(entry["t"]), str(entry["path"]))
        for entry in events:
            log.emit(float(entry["t"]), str(entry["event"]), str(entry.get("detail", "")))
    except (KeyError, TypeError, ValueError, AttributeError):
        raise RunFolderError("summary.json's timeline and events must be lists of {t, path|event}") from None
    return log


def load_run(path: Path) -> RunFolder:
    """Read the run in ``path``.

    Raises:
        RunFolderError: no run there, or one written in another summary format or trace layout.
    """
    if not path.is_dir():
        raise RunFolderError(f"{path} is not a folder; give a folder 'handover run --out' wrote")
    summary = _summary(path)
    series = _series(path / "trace.csv")
    return RunFolder(path, summary, Trace.from_series(_log(summary), series))
