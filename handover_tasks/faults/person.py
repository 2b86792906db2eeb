"""Faults of the person: a bump on the robot, a sudden pull, letting go at a random moment."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from typing_extensions import override

from fsmcore.engine.interfaces import FreeFlyer, HandCommand
from fsmcore.episode.hand_source import HandSource, SceneView
from fsmcore.geometry import Vector, norm
from handover_tasks.faults.catalog import WHEN, Param, fault
from handover_tasks.faults.hooks import Clock, Injection, PlantWrapper, SourceWrapper, WrapPlant, WrapSource, window

_ZERO = np.zeros(3)


class _Bumped(PlantWrapper):
    """Pushes the gripper with ``force`` (world frame) during ``start..end``, set at each control tick."""

    def __init__(self, inner: FreeFlyer, clock: Clock, force: Vector, start: float, end: float) -> None:
        super().__init__(inner, clock)
        self.force, self.start, self.end = force, start, end
        self._pushing = False

    @override
    def apply_base_wrench(self, force: Vector, torque: Vector) -> None:
        self.inner.apply_base_wrench(force, torque)
        pushing = self.start <= self.clock() < self.end
        if pushing or self._pushing:  # the push starts and ends on a tick; nothing is applied otherwise
            self.inner.apply_ee_disturbance(self.force if pushing else _ZERO, _ZERO)
        self._pushing = pushing


@fault(
    "bump",
    "the person bumps the gripper once at a random time: a push of a random strength between LOW and HIGH N,"
    " in a random direction, for DURATION s",
    "the robot is pushed off and its controller brings it back; it keeps a gripped object (the pull rule releases"
    " only on a pull lasting its dwell); the speed rule may release on a bump while the person holds it too;"
    " a floating object knocked off the closing gripper is fetched again, the robot following it as it drifts,"
    " or, drifting or tumbling faster than the robot may follow, left (aborted: object_out_of_reach)",
    Param("low", 5.0, 0.0, 100.0, "weakest push, N"),
    Param("high", 30.0, 0.0, 100.0, "strongest push, N"),
    Param("duration", 0.1, 0.02, 1.0, "how long the push lasts, s"),
    *WHEN,
)
def _bump(values: Mapping[str, float], rng: np.random.Generator) -> Injection:
    start, end = window(rng, values, values["duration"])
    direction = rng.standard_normal(3)
    force = direction / norm(direction) * float(rng.uniform(values["low"], max(values["low"], values["high"])))
    return WrapPlant(lambda plant, clock: _Bumped(plant, clock, force, start, end))


class _Spiked(SourceWrapper):
    """Moves the hand's target ``distance`` m further from the gripper during ``start..end``."""

    def __init__(self, inner: HandSource, distance: float, start: float, end: float) -> None:
        super().__init__(inner)
        self.distance, self.begin, self.until = distance, start, end

    @override
    def command(self, view: SceneView) -> HandCommand:
        command = self.inner.command(view)
        if not self.begin <= view.time < self.until:
            return command
        away = command.pose.position - view.ee_pose().position
        length = norm(away)
        if length == 0.0:
            return command
        pose = command.pose.translated(away / length * self.distance)
        return HandCommand(command.t, pose, command.closure, command.force)


@fault(
    "pull-spike",
    "the person jerks the hand DISTANCE m away from the robot for DURATION s at a random time (within the arm's"
    " force limit)",
    "a spike while both hold is a pull: the robot may release (the person holds the object) or keep it; a spike"
    " shorter than the pull rule's dwell does not release",
    Param("distance", 0.3, 0.01, 1.0, "how far the target jumps, m"),
    Param("duration", 0.2, 0.02, 2.0, "how long, s"),
    *WHEN,
)
def _pull_spike(values: Mapping[str, float], rng: np.random.Generator) -> Injection:
    start, end = window(rng, values, values["duration"])
    return WrapSource(lambda source: _Spiked(source, values["distance"], start, end))


class _LetGo(SourceWrapper):
    """Opens the hand from ``start`` on, whatever the person meant to do."""

    def __init__(self, inner: HandSource, start: float) -> None:
        super().__init__(inner)
        self.begin = start

    @override
    def command(self, view: SceneView) -> HandCommand:
        command = self.inner.command(view)
        if view.time < self.begin:
            return command
        return HandCommand(command.t, command.pose, 0.0, command.force)


@fault(
    "let-go",
    "the person opens the hand at a random time and keeps it open",
    "before the robot has released, the robot keeps the object (the pull rule never opens without a pull);"
    " after it released, the object floats free: lost, and no robot behaviour can prevent that",
    *WHEN,
)
def _let_go(values: Mapping[str, float], rng: np.random.Generator) -> Injection:
    start, _ = window(rng, values, 0.0)
    return WrapSource(lambda source: _LetGo(source, start))
