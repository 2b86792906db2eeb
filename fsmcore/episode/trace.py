"""What an episode leaves behind: its timeline, its events and its time series.

A record only: the runner has one row recorded per control tick, each column
group filled by its reading (``GROUPS``, from which ``COLUMNS`` follows), and the
episode's ``EventLog`` (shared, not copied) gives the timeline and the events.
Nothing reads it to decide anything while the episode runs. Times are simulated
seconds.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fsmcore.control.robot import Robot
from fsmcore.engine.interfaces import HandCommand, World
from fsmcore.geometry import Vector
from fsmcore.machine.events import EventEntry, EventLog, TimelineEntry

Reading = Callable[[World, Robot, HandCommand], float | Vector | list[float]]
"""What one column group holds at a tick: read from the world, the robot and the hand command."""

HOLDER_CODES = {"none": 0, "robot": 1, "human": 2, "both": 3}


@dataclass(frozen=True)
class ColumnGroup:
    """Adjacent columns of the series and the reading that fills them at every tick.

    Attributes:
        names: the columns, in order; the reading has this many values, or one number for them all.
        read: called once per tick, after the robot's controller has run; must only read.
    """

    names: tuple[str, ...]
    read: Reading


def _one(name: str, read: Reading) -> ColumnGroup:
    return ColumnGroup((name,), read)


def _axes(prefix: str, axes: str, read: Reading) -> ColumnGroup:
    return ColumnGroup(tuple(f"{prefix}_{axis}" for axis in axes.split()), read)


def _impedance_error(world: World, robot: Robot, command: HandCommand) -> float | Vector:
    impedance = robot.last_impedance
    return impedance.error if impedance is not None else math.nan


def _ee_velocity(world: World, robot: Robot, command: HandCommand) -> list[float]:
    twist = robot.plant.ee_twist()
    return [*twist.linear.tolist(), *twist.angular.tolist()]


GROUPS: tuple[ColumnGroup, ...] = (
    _one("t", lambda world, robot, command: world.time),
    _axes("ic_error", "x y z roll pitch yaw", _impedance_error),
    _axes("ee_velocity", "x y z wx wy wz", _ee_velocity),
    _axes("wrench", "fx fy fz tx ty tz", lambda world, robot, command: robot.last_wrench),
    _axes("hand_force", "x y z", lambda world, robot, command: world.hand.force()),
    _one("gripper_aperture", lambda world, robot, command: world.gripper.aperture()),
    _one("hand_closure", lambda world, robot, command: world.hand.closure()),
    _one("holder", lambda world, robot, command: HOLDER_CODES[world.holder().value]),
    _one("signal", lambda world, robot, command: robot.plant.signal_level()),
    _axes("ee", "x y z", lambda world, robot, command: robot.plant.ee_pose().position),
    _axes("object", "x y z", lambda world, robot, command: world.object_pose().position),
    _axes("hand", "x y z", lambda world, robot, command: world.hand.pose().position),
    _axes("hand_target", "x y z", lambda world, robot, command: command.pose.position),
    _axes("hand_target", "qw qx qy qz", lambda world, robot, command: command.pose.quaternion),
    _one("hand_target_closure", lambda world, robot, command: command.closure),
    _one("hand_target_force", lambda world, robot, command: math.nan if command.force is None else command.force),
    _axes("thrust", "fx fy fz tx ty tz", lambda world, robot, command: robot.last_thrust.body),
    _one("saturated", lambda world, robot, command: float(robot.last_thrust.saturated)),
)
"""The series' columns in groups, each with the reading that fills it: adding a column is one entry here.

``ic_error`` is the impedance error ``x_tilde`` (NaN while impedance control is
off); ``holder`` codes who holds the object (``HOLDER_CODES``: 0 nobody, 1 robot,
2 person, 3 both); ``hand_target*`` is what the hand source commanded (a
recording replays it), ``hand_target_force`` its force budget (NaN: the hand's own
limit); ``wrench_*`` is the wrench the controller commanded (world frame), ``thrust_*``
the one the propulsion produced (body frame) and ``saturated`` 1 where the two differ
(``fsmcore.control.propulsion``).
"""

COLUMNS: tuple[str, ...] = tuple(name for group in GROUPS for name in group.names)
"""Columns of the time series, one row per control tick (the names of ``GROUPS``, in order)."""


class Trace:
    """Timeline, events and time series of one episode.

    Rows are kept as lists of floats while the episode runs and become one array when
    the series is first read: writing a tick's values into a numpy row, group by group,
    costs more than reading them.

    Args:
        log: the episode's event log; the trace reads its timeline and events.
        expected_rows: rows to allocate at first (the series grows as needed).
    """

    def __init__(self, log: EventLog, expected_rows: int = 1024) -> None:
        self.log = log
        self._rows = np.empty((max(expected_rows, 16), len(COLUMNS)))
        self._count = 0
        self._pending: list[list[float]] = []
        self._readings = tuple((group.read, len(group.names)) for group in GROUPS)

    @property
    def timeline(self) -> list[TimelineEntry]:
        """The states entered, in order."""
        return self.log.timeline

    @property
    def events(self) -> list[EventEntry]:
        """The events emitted, in order."""
        return self.log.events

    def record(self, world: World, robot: Robot, command: HandCommand) -> None:
        """Append this tick's row, each group read as ``GROUPS`` says; called once per tick, only reads."""
        row: list[float] = []
        for read, width in self._readings:
            value = read(world, robot, command)
            if isinstance(value, np.ndarray):
                row.extend(value.tolist())
            elif isinstance(value, list):
                row.extend(value)
            elif width == 1:
                row.append(value)
            else:
                row.extend([value] * width)  # one number fills the whole group
        self._pending.append(row)

    def _flush(self) -> None:
        """Move the rows recorded since the series was last read into the array."""
        pending = np.array(self._pending, dtype=float)
        if pending.shape[1:] != (len(COLUMNS),):
            raise ValueError(f"trace rows must have the {len(COLUMNS)} values of COLUMNS, got shape {pending.shape}")
        needed = self._count + len(pending)
        if needed > self._rows.shape[0]:
            grown = np.empty((max(needed, 2 * self._rows.shape[0]), len(COLUMNS)))
            grown[: self._count] = self._rows[: self._count]
            self._rows = grown
        self._rows[self._count : needed] = pending
        self._count = needed
        self._pending = []

    @classmethod
    def from_series(cls, log: EventLog, series: Vector) -> Trace:
        """A trace of rows recorded before (read back from a ``trace.csv``), ticks x ``COLUMNS``."""
        trace = cls(log, len(series))
        trace._rows[: len(series)] = series
        trace._count = len(series)
        return trace

    @property
    def series(self) -> Vector:
        """The recorded rows (a view, ticks x ``COLUMNS``)."""
        if self._pending:
            self._flush()
        return self._rows[: self._count]

    def column(self, name: str) -> Vector:
        """One column of the series by name."""
        return self.series[:, COLUMNS.index(name)]

    def event_names(self) -> list[str]:
        """The events in order, names only."""
        return self.log.event_names()

    def first(self, event: str) -> EventEntry | None:
        """The first occurrence of ``event``."""
        return self.log.first(event)

    def write_csv(self, path: Path) -> None:
        """Write the series as CSV with a header row."""
        with path.open("w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(COLUMNS)
            for row in self.series:
                writer.writerow([f"{value:.6g}" for value in row])
