"""Success of a handover, read from the physics at the end of an episode.

Nothing here looks at the state machine: who holds the object comes from the
contacts (a grasper holds it when both its pads touch it), the aperture from
the finger joints, and "moved away" from the end-effector's position. Each
criterion takes the handover pose and the run's thresholds, whether it reads
them or not, so that every task's ``judge`` is called alike.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from fsmcore.engine.interfaces import Holder, World
from fsmcore.engine.scene import ObjectSpec, facing
from fsmcore.episode.runner import Verdict
from fsmcore.episode.trace import HOLDER_CODES, Trace
from fsmcore.geometry import Pose, quat_mul
from fsmcore.machine.context import Thresholds

MOVED_AWAY = 0.25
"""The end-effector must end at least this far (m) from the handover location."""


def _moved_away(world: World, handover: Pose) -> tuple[bool, str]:
    distance = world.robot.ee_pose().distance_to(handover)
    return distance >= MOVED_AWAY, f"end-effector {distance:.3f} m from the handover location (need >= {MOVED_AWAY})"


def _holder(world: World, wanted: Holder) -> tuple[bool, str]:
    holder = world.holder()
    return holder is wanted, f"object held by {holder.value} (need {wanted.value} alone)"


def _verdict(checks: list[tuple[bool, str]], wanted: Holder) -> Verdict:
    """All checks must pass; each reason says what was measured and what was needed; ``wanted`` should hold it."""
    passed = all(ok for ok, _ in checks)
    return Verdict(passed, tuple(text if ok else f"FAILED {text}" for ok, text in checks), wanted)


def _given_checks(world: World, handover: Pose) -> list[tuple[bool, str]]:
    return [_holder(world, Holder.HUMAN), _moved_away(world, handover)]


def robot_to_human(handover: Pose, thresholds: Thresholds) -> Callable[[World, Trace], Verdict]:
    """The hand holds the object, the gripper does not, the robot has moved away."""

    def judge(world: World, trace: Trace) -> Verdict:
        return _verdict(_given_checks(world, handover), Holder.HUMAN)

    return judge


def human_to_robot(handover: Pose, thresholds: Thresholds) -> Callable[[World, Trace], Verdict]:
    """The object is between the fingers with the aperture above beta, the hand has let go, the robot moved away."""
    beta = thresholds.beta

    def judge(world: World, trace: Trace) -> Verdict:
        aperture = world.gripper.aperture()
        return _verdict(
            [
                _holder(world, Holder.ROBOT),
                (aperture > beta, f"gripper aperture {aperture:.3f} (need > beta = {beta:g})"),
                _moved_away(world, handover),
            ],
            Holder.ROBOT,
        )

    return judge


def collaborative(handover: Pose, thresholds: Thresholds) -> Callable[[World, Trace], Verdict]:
    """The robot held the object alone at some point, and the episode ends as robot-to-human succeeds."""

    def judge(world: World, trace: Trace) -> Verdict:
        received = bool(np.any(trace.column("holder") == HOLDER_CODES["robot"]))
        return _verdict(
            [(received, "the robot held the object alone during the episode"), *_given_checks(world, handover)],
            Holder.HUMAN,
        )

    return judge


def robot_to_robot(handover: Pose, thresholds: Thresholds) -> Callable[[World, Trace], Verdict]:
    """The receiving robot (the first partner) alone holds the object, closed above beta, and both robots moved apart.

    Each robot's end-effector must end ``MOVED_AWAY`` from where it met the other: the giver's from
    ``handover``, the receiver's from its own meeting point (``receiver_handover``).
    """
    beta = thresholds.beta

    def judge(world: World, trace: Trace) -> Verdict:
        receiver = world.partners[0]
        holding = world.holding()
        meeting = receiver_handover(handover, world.spec.object)
        apart = receiver.robot.ee_pose().distance_to(meeting)
        aperture = receiver.gripper.aperture()
        held_by = ", ".join(sorted(holding)) or "nobody"
        return _verdict(
            [
                (holding == {receiver.name}, f"object held by {held_by} (need {receiver.name} alone)"),
                (aperture > beta, f"{receiver.name} gripper aperture {aperture:.3f} (need > beta = {beta:g})"),
                _moved_away(world, handover),
                (
                    apart >= MOVED_AWAY,
                    f"{receiver.name} end-effector {apart:.3f} m from its meeting point (need >= {MOVED_AWAY})",
                ),
            ],
            Holder.ROBOT,
        )

    return judge


def receiver_handover(handover: Pose, obj: ObjectSpec) -> Pose:
    """Where the receiving robot's grasp centre meets the giver's: on the object's far end, facing the giver.

    The giver holds the object's near end at ``handover`` (its grasp centre ``grasp_offset`` from the
    object's centre), so the far end's grasp point is twice that further along the giver's x axis.
    """
    far = handover.compose(Pose.of((2.0 * obj.grasp_offset, 0.0, 0.0)))
    return Pose(far.position, quat_mul(handover.quaternion, facing(np.pi)))
