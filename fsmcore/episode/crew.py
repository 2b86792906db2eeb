"""The series of a scene's further robots (``World.partners``): one column group per reading and robot.

``trace.csv`` keeps the first robot's columns (``fsmcore.episode.trace.COLUMNS``) so that
every reader of a run folder reads every run alike; a run with partners adds ``partners.csv``,
one row per control tick at the same times, its columns prefixed by each partner's name
(``robot2_gripper_aperture``, ...). The partners' states are in the episode's one timeline,
their paths prefixed by their names (``fsmcore.machine.context.Episode``).
"""

from __future__ import annotations

import csv
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from fsmcore.control.robot import Robot
from fsmcore.engine.interfaces import Gripper, World
from fsmcore.geometry import Vector

PartnerReading = Callable[[World, str, Robot], "float | Vector"]
"""What one partner column group holds at a tick: read from the world, the partner's name and its controller."""

PARTNER_GROUPS: tuple[tuple[tuple[str, ...], PartnerReading], ...] = (
    (("gripper_aperture",), lambda world, name, robot: _gripper(world, name).aperture()),
    (("holds",), lambda world, name, robot: float(name in world.holding())),
    (("signal",), lambda world, name, robot: robot.plant.signal_level()),
    (("ee_x", "ee_y", "ee_z"), lambda world, name, robot: robot.plant.ee_pose().position),
    (("base_x", "base_y", "base_z"), lambda world, name, robot: robot.plant.base_pose().position),
    (("wrench_fx", "wrench_fy", "wrench_fz", "wrench_tx", "wrench_ty", "wrench_tz"), lambda w, n, r: r.last_wrench),
)
"""Each partner's columns (without the partner's prefix) and the reading that fills them; ``holds`` is 1
while both of the partner's fingers touch the object."""


def _gripper(world: World, name: str) -> Gripper:
    return next(partner.gripper for partner in world.partners if partner.name == name)


class CrewTrace:
    """The partners' series, one row per control tick.

    Args:
        robots: each partner's name and its controller, in ``World.partners`` order.
    """

    def __init__(self, robots: Sequence[tuple[str, Robot]]) -> None:
        self.robots = tuple(robots)
        self.columns = (
            "t",
            *(f"{name}_{column}" for name, _ in self.robots for names, _ in PARTNER_GROUPS for column in names),
        )
        self._rows: list[Vector] = []

    def record(self, world: World) -> None:
        """Append this tick's row; called by the runner after the first robot's trace row, only reads."""
        values: list[float] = [world.time]
        for name, robot in self.robots:
            for _, read in PARTNER_GROUPS:
                values.extend(np.atleast_1d(np.asarray(read(world, name, robot), dtype=float)).tolist())
        self._rows.append(np.array(values))

    @property
    def series(self) -> Vector:
        """The recorded rows (ticks x ``columns``)."""
        return np.array(self._rows) if self._rows else np.empty((0, len(self.columns)))

    def column(self, name: str) -> Vector:
        """One column by name."""
        return self.series[:, self.columns.index(name)]

    def write_csv(self, path: Path) -> None:
        """Write the series as CSV with a header row."""
        with path.open("w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(self.columns)
            for row in self.series:
                writer.writerow([f"{value:.6g}" for value in row])
