"""What happened in an episode, in order: the states entered and the events emitted.

Primitives, exits and the runner emit events into the episode's ``EventLog``;
guards and monitors read it; the trace keeps it as part of the record. Times are
simulated seconds.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from fsmcore.machine.declaration import SEPARATOR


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
    OBJECT_OUT_OF_REACH = "object_out_of_reach"
    """The floating object moves too fast for the robot to fetch it again, or has left its workspace."""
    RETRY = "retry"
    RETRY_LIMIT = "retry_limit"
    TIMEOUT = "timeout"
    MOVE = "move"
    ABORT = "abort"
    ARM_DEPLOY = "arm_deploy"
    """Astrobee's arm starts to unfold from its bay."""
    ARM_STOW = "arm_stow"
    """Astrobee's arm starts to fold back into its bay."""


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


class EventLog:
    """The states entered and the events emitted so far, in the order they happened."""

    def __init__(self) -> None:
        self.timeline: list[TimelineEntry] = []
        self.events: list[EventEntry] = []

    def enter(self, t: float, path: str) -> None:
        """Record that the leaf or terminal at ``path`` was entered."""
        self.timeline.append(TimelineEntry(t, path))

    def emit(self, t: float, event: str, detail: str = "") -> None:
        """Record an event."""
        self.events.append(EventEntry(t, str(event), detail))

    def event_names(self) -> list[str]:
        """The events in order, names only."""
        return [entry.event for entry in self.events]

    def first(self, event: str) -> EventEntry | None:
        """The first occurrence of ``event``."""
        return next((entry for entry in self.events if entry.event == event), None)
