"""Scripted participants: small deterministic people, each drawn from a seed.

A participant is a script: a generator that advances one control tick per
``yield`` and moves the hand through a few helpers (wait, pause, reach, close,
open). It sees the scene only through ``SceneView``: the gripper, the
flashlight, the object and its own hand, as a person would. The seed draws
its timing (reaction delay, reach and pull speeds) from ranges typical of
handover studies, so two seeds are two slightly different people and one seed
is always the same person.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
from typing_extensions import override

from fsmcore.geometry import Pose, mat_to_quat, slerp
from fsmcore.hand_source import HandSource, SceneView
from fsmcore.interfaces import HandCommand

Script = Iterator[None]
"""A participant's script: one ``yield`` per control tick."""

GRIPPER_OPEN = 0.9
"""The person sees the gripper as open above this aperture."""
GRIPPER_CLOSING = 0.85
"""... and as closing once it drops below this."""


@dataclass(frozen=True)
class Timing:
    """How one person moves (s, m/s)."""

    reaction: float
    reach_speed: float
    pull_speed: float
    let_go_delay: float

    @staticmethod
    def draw(rng: np.random.Generator) -> Timing:
        """One person's timing, from ranges typical of handover studies."""
        return Timing(
            reaction=float(rng.uniform(0.3, 0.6)),
            reach_speed=float(rng.uniform(0.25, 0.35)),
            pull_speed=float(rng.uniform(0.12, 0.2)),
            let_go_delay=float(rng.uniform(0.15, 0.3)),
        )


def _min_jerk(fraction: float) -> float:
    s = min(max(fraction, 0.0), 1.0)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


def _facing(direction: np.ndarray) -> np.ndarray:
    """Orientation whose local x axis points along ``direction``, z as close to world z as it can."""
    x_axis = direction / np.linalg.norm(direction)
    z_axis = np.array([0.0, 0.0, 1.0]) - x_axis[2] * x_axis
    z_axis /= np.linalg.norm(z_axis)
    return mat_to_quat(np.column_stack((x_axis, np.cross(z_axis, x_axis), z_axis)))


def far_end_grasp(view: SceneView) -> Pose:
    """Where the hand grasps the end of the object that faces the person, palm towards the robot."""
    obj = view.object_pose()
    axis = obj.rotation[:, 0]
    if np.dot(axis, view.rest_pose.position - obj.position) < 0.0:
        axis = -axis
    return Pose(obj.position + view.object_grasp_offset * axis, _facing(-axis))


def placement(view: SceneView) -> Pose:
    """Where the hand goes so that the object it holds sits centred in the open gripper."""
    ee = view.ee_pose()
    forward = ee.rotation[:, 0]
    return Pose(ee.position + 2.0 * view.object_grasp_offset * forward, _facing(-forward))


class ScriptedParticipant(HandSource):
    """Base of the scripted people: runs ``script`` and keeps the hand's current target."""

    name = "scripted"
    description = ""

    def __init__(self) -> None:
        self.timing = Timing(0.45, 0.3, 0.16, 0.2)
        self._view: SceneView | None = None
        self._script: Script | None = None
        self._pose = Pose()
        self._closure = 0.0

    @override
    def start(self, view: SceneView, rng: np.random.Generator) -> None:
        self.timing = Timing.draw(rng)
        self._view = view
        self._pose = view.hand_pose()
        self._closure = 1.0 if view.holding() else 0.0
        self._script = self.script(view)

    @override
    def command(self, view: SceneView) -> HandCommand:
        if self._script is not None:
            try:
                next(self._script)
            except StopIteration:
                self._script = None
        return HandCommand(view.time, self._pose, self._closure)

    def script(self, view: SceneView) -> Script:
        """The person's behaviour; the default stays where it is."""
        return iter(())

    def wait_until(self, condition: Callable[[], bool], timeout: float = float("inf")) -> Script:
        """Hold still until ``condition`` holds (or ``timeout`` seconds pass)."""
        view = self._require_view()
        start = view.time
        while not condition() and view.time - start < timeout:
            yield

    def pause(self, seconds: float) -> Script:
        """Hold still for ``seconds``."""
        view = self._require_view()
        start = view.time
        while view.time - start < seconds:
            yield

    def reach(self, goal: Callable[[], Pose], speed: float) -> Script:
        """Move the hand to ``goal`` (re-read every tick, so a moving goal is tracked) on a minimum-jerk path."""
        view = self._require_view()
        start_pose, start_time = self._pose, view.time
        duration = max(start_pose.distance_to(goal()) / (0.53 * speed), 0.3)
        while True:
            fraction = _min_jerk((view.time - start_time) / duration)
            target = goal()
            position = start_pose.position + fraction * (target.position - start_pose.position)
            self._pose = Pose(position, slerp(start_pose.quaternion, target.quaternion, fraction))
            if fraction >= 1.0:
                return
            yield

    def grip(self, closure: float, seconds: float = 0.3) -> Script:
        """Close (or open) the fingers to ``closure`` over ``seconds``."""
        view = self._require_view()
        start_closure, start_time = self._closure, view.time
        while True:
            fraction = min((view.time - start_time) / seconds, 1.0)
            self._closure = start_closure + fraction * (closure - start_closure)
            if fraction >= 1.0:
                return
            yield

    def _require_view(self) -> SceneView:
        if self._view is None:
            raise RuntimeError(f"participant {self.name!r} was used before start()")
        return self._view

    def receive(self, view: SceneView) -> Script:
        """Take the object the robot offers and pull it away."""
        t = self.timing
        yield from self.wait_until(lambda: view.signal_level() > 0.0)
        yield from self.pause(t.reaction)
        yield from self.reach(lambda: far_end_grasp(view), t.reach_speed)
        yield from self.grip(1.0)
        yield from self.wait_until(view.holding, timeout=1.0)
        rest = view.rest_pose
        yield from self.reach(lambda: rest, t.pull_speed)

    def give(self, view: SceneView) -> Script:
        """Bring the object into the open gripper and let go once the gripper has closed on it."""
        t = self.timing
        yield from self.wait_until(lambda: view.signal_level() > 0.0 and view.gripper_aperture() >= GRIPPER_OPEN)
        yield from self.pause(t.reaction)
        yield from self.reach(lambda: placement(view), t.reach_speed)
        yield from self.wait_until(view.robot_holding)
        yield from self.pause(t.let_go_delay)
        yield from self.grip(0.0)
        yield from self.wait_until(lambda: not view.holding(), timeout=1.0)
        rest = view.rest_pose
        yield from self.reach(lambda: rest, t.reach_speed)


class Receiver(ScriptedParticipant):
    """The default receiver of robot-to-human."""

    name = "receiver"
    description = "reaches for the offered object once signalled, grasps it and pulls it away"

    @override
    def script(self, view: SceneView) -> Script:
        yield from self.receive(view)


class Giver(ScriptedParticipant):
    """The default giver of human-to-robot."""

    name = "giver"
    description = "brings the object into the open gripper and lets go once the gripper has closed"

    @override
    def script(self, view: SceneView) -> Script:
        yield from self.give(view)


class WithdrawingGiver(ScriptedParticipant):
    """A giver whose first offer fails: the robot's failed-grasp detection and retry."""

    name = "withdrawing-giver"
    description = "offers the object, pulls it back as the gripper closes, and gives it when signalled again"

    @override
    def script(self, view: SceneView) -> Script:
        t = self.timing
        yield from self.wait_until(lambda: view.signal_level() > 0.0 and view.gripper_aperture() >= GRIPPER_OPEN)
        yield from self.pause(t.reaction)
        yield from self.reach(lambda: placement(view), t.reach_speed)
        yield from self.wait_until(lambda: view.gripper_aperture() < GRIPPER_CLOSING)
        offered = self._pose
        back = Pose(offered.position + 0.5 * (view.rest_pose.position - offered.position), offered.quaternion)
        yield from self.reach(lambda: back, 0.8)
        yield from self.wait_until(lambda: view.signal_level() == 0.0)
        yield from self.give(view)


class Absent(ScriptedParticipant):
    """The person who never comes: the robot times out."""

    name = "absent"
    description = "never comes: the hand stays at rest (holding the object if it started with it)"


class Partner(ScriptedParticipant):
    """The default person of the collaborative task."""

    name = "partner"
    description = "the collaborative task's person: gives the object, then takes it back"

    @override
    def script(self, view: SceneView) -> Script:
        yield from self.give(view)
        yield from self.wait_until(lambda: view.signal_level() == 0.0)
        yield from self.receive(view)


PARTICIPANTS: dict[str, type[ScriptedParticipant]] = {
    cls.name: cls for cls in (Receiver, Giver, WithdrawingGiver, Absent, Partner)
}
