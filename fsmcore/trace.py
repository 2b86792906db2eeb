"""What an episode leaves behind: its timeline, its events and its time series.

The runner writes into a ``Trace`` at every control tick; nothing here reads the
physics. Times are simulated seconds.
"""

from __future__ import annotations

import csv
import enum
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fsmcore.declaration import SEPARATOR
from fsmcore.geometry import Vector


class Event(enum.StrEnum):
    """Events the framework's own primitives and runner record."""

    IC_ON = "ic_on"
    IC_OFF = "ic_off"
    GRIPPER_OPEN = "gripper_open"
    GRIPPER_CLOSE = "gripper_close"
    SIGNAL = "signal"
    SIGNAL_OFF = "signal_off"
    RELEASE = "release"
    GRASP_OK = "grasp_ok"
    GRASP_FAILED = "grasp_failed"
    GRASP_MISSED = "grasp_missed"
    """The approach's grasp of the object closed on nothing (not the transfer's grasp check)."""
    RETRY = "retry"
    RETRY_LIMIT = "retry_limit"
    TIMEOUT = "timeout"
    MOVE = "move"
    ABORT = "abort"


@dataclass(frozen=True)
class TimelineEntry:
    """One state entered."""

    t: float
    path: str

    @property
    def phase(self) -> str:
        """The enclosing phase's path ("" for a terminal)."""
        return self.path.rpartition(SEPARATOR)[0]

    @property
    def state(self) -> str:
        """The leaf's own name."""
        return self.path.rpartition(SEPARATOR)[2]

    def as_dict(self) -> dict[str, object]:
        """The entry as ``summary.json`` lists it."""
        return {"t": round(self.t, 6), "phase": self.phase, "state": self.state, "path": self.path}


@dataclass(frozen=True)
class EventEntry:
    """One event, with an optional free-text detail."""

    t: float
    event: str
    detail: str = ""

    def as_dict(self) -> dict[str, object]:
        """The entry as ``summary.json`` lists it."""
        entry: dict[str, object] = {"t": round(self.t, 6), "event": self.event}
        if self.detail:
            entry["detail"] = self.detail
        return entry


def _axes(prefix: str, names: str) -> tuple[str, ...]:
    return tuple(f"{prefix}_{name}" for name in names.split())


COLUMNS: tuple[str, ...] = (
    "t",
    *_axes("ic_error", "x y z roll pitch yaw"),
    *_axes("ee_velocity", "x y z wx wy wz"),
    *_axes("wrench", "fx fy fz tx ty tz"),
    *_axes("hand_force", "x y z"),
    "gripper_aperture",
    "hand_closure",
    "holder",
    "signal",
    *_axes("ee", "x y z"),
    *_axes("object", "x y z"),
    *_axes("hand", "x y z"),
    *_axes("hand_target", "x y z qw qx qy qz"),
    "hand_target_closure",
)
"""Columns of the time series, one row per control tick.

``ic_error`` is the impedance error ``x_tilde`` (NaN while impedance control is
off); ``holder`` codes who holds the object: 0 nobody, 1 robot, 2 person, 3 both;
``hand_target*`` is what the hand source commanded (a recording replays it).
"""

HOLDER_CODES = {"none": 0, "robot": 1, "human": 2, "both": 3}


class Trace:
    """Timeline, events and time series of one episode."""

    def __init__(self, expected_rows: int = 1024) -> None:
        self.timeline: list[TimelineEntry] = []
        self.events: list[EventEntry] = []
        self._rows = np.empty((max(expected_rows, 16), len(COLUMNS)))
        self._count = 0

    def enter(self, t: float, path: str) -> None:
        """Record that the leaf or terminal at ``path`` was entered."""
        self.timeline.append(TimelineEntry(t, path))

    def emit(self, t: float, event: str, detail: str = "") -> None:
        """Record an event."""
        self.events.append(EventEntry(t, str(event), detail))

    def record(self, row: Vector) -> None:
        """Append one row of ``COLUMNS`` values."""
        if self._count == self._rows.shape[0]:
            self._rows = np.concatenate((self._rows, np.empty_like(self._rows)))
        self._rows[self._count] = row
        self._count += 1

    @property
    def series(self) -> Vector:
        """The recorded rows (a view, ticks x ``COLUMNS``)."""
        return self._rows[: self._count]

    def column(self, name: str) -> Vector:
        """One column of the series by name."""
        return self.series[:, COLUMNS.index(name)]

    def event_names(self) -> list[str]:
        """The events in order, names only."""
        return [entry.event for entry in self.events]

    def first(self, event: str) -> EventEntry | None:
        """The first occurrence of ``event``."""
        return next((entry for entry in self.events if entry.event == event), None)

    def write_csv(self, path: Path) -> None:
        """Write the series as CSV with a header row."""
        with path.open("w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(COLUMNS)
            for row in self.series:
                writer.writerow([f"{value:.6g}" for value in row])
