"""The person's hand as every engine drives it: one force-limited servo per joint of its arm chain and pads.

The arm's three slides are one spring-damper on the hand's position whose force
is limited on its magnitude, at the command's budget (``HandCommand.force``).
An engine's servos are limited per joint, so at every command the budget is
shared out between the three slides (``slide_limits``): the shares add up in
quadrature to the budget, so the force's magnitude cannot exceed it in any
physics step, and they follow the direction the servo pulls in, so a hand
pulling or pushing along one line gets nearly all of it.
"""

from __future__ import annotations

import math
from abc import abstractmethod
from collections.abc import Iterable

import numpy as np
from typing_extensions import override

from backends.model import hand_joint_targets
from fsmcore.engine.interfaces import Hand, HandCommand
from fsmcore.engine.scene import HAND_REACH, HandSpec
from fsmcore.geometry import Pose

_SHARE_FLOOR = 1.0 / 3.0
"""Each slide's share of the budget is never below what this fraction of the budget, on every axis, would give:
a hand moving freely along one axis can still correct the others within the tick."""


def reachable(target: Pose, rest: Pose, current: Pose) -> Pose:
    """``target`` within ``HAND_REACH`` of ``rest``; a non-finite position or orientation keeps ``current``'s."""
    position, quaternion = target.position, target.quaternion
    # The common case, a finite target within reach, is decided on floats: numpy costs more per call on 3-vectors.
    coordinates = position.tolist()
    if not all(math.isfinite(value) for value in coordinates):
        position = current.position
        coordinates = position.tolist()
    largest = max(abs(value - origin) for value, origin in zip(coordinates, rest.position.tolist(), strict=True))
    if largest > HAND_REACH / 2.0:  # scaled first, so that the length of a 1e300 m offset does not overflow
        direction = (position - rest.position) / largest
        distance = largest * float(np.linalg.norm(direction))
        if distance > HAND_REACH:
            position = rest.position + direction * (HAND_REACH / float(np.linalg.norm(direction)))
    rotation = quaternion.tolist()
    if not all(math.isfinite(value) for value in rotation) or not math.sqrt(sum(v * v for v in rotation)) > 1e-9:
        quaternion = current.quaternion
    return Pose(position, quaternion)


def slide_limits(demand: Iterable[float], budget: float) -> list[float]:
    """Per-slide force limits (N) whose root sum of squares is ``budget``, shared after ``demand``'s direction.

    Args:
        demand: the force (N) the servo asks for now, from its position error and velocity.
        budget: the most force (N) the hand may exert, on the magnitude.
    """
    floor = (_SHARE_FLOOR * budget) ** 2
    squares = [value * value + floor for value in demand]
    total = sum(squares)
    return [budget * math.sqrt(square / total) for square in squares]


class ServoHand(Hand):
    """A hand whose command becomes the set-points of its servos, three slides, three hinges, two pads.

    Args:
        rest: the hand's rest pose, from which the arm chain's set-points are measured.
        spec: the hand: the pads' stroke, the arm's gains and force limit.
    """

    def __init__(self, rest: Pose, spec: HandSpec) -> None:
        self._rest = rest
        self._spec = spec
        self._closure_command = 0.0

    @override
    def command(self, command: HandCommand) -> None:
        spec = self._spec
        current = self.pose()
        target = reachable(command.pose, self._rest, current)
        if math.isfinite(command.closure):  # a NaN closure keeps the fingers as they were
            self._closure_command = min(max(float(command.closure), 0.0), 1.0)
        opening = (1.0 - self._closure_command) * spec.pad_travel
        budget = spec.max_force if command.force is None else min(command.force, spec.max_force)
        # On floats: three numpy operations on 3-vectors would cost more than the whole law.
        gain, damping = spec.position_gain, spec.position_damping
        demand = [
            gain * (goal - position) - damping * speed
            for goal, position, speed in zip(
                target.position.tolist(), current.position.tolist(), self.twist().linear.tolist(), strict=True
            )
        ]
        self._set_targets([*hand_joint_targets(target, self._rest), opening, opening], slide_limits(demand, budget))

    def commanded_closure(self) -> float:
        """The finger closure last commanded: the hand squeezes while it is above 0."""
        return self._closure_command

    @override
    def closure(self) -> float:
        return min(max(1.0 - self._pad_opening() / self._spec.pad_travel, 0.0), 1.0)

    @abstractmethod
    def _set_targets(self, targets: list[float], slide_limits: list[float]) -> None:
        """Hold the servos at ``targets``, the three slides' forces limited to ``slide_limits`` (N).

        ``targets`` are the arm chain's (``backends.model.hand_joint_targets``), then both pads'.

        Runs at every ``command``. May set the engine's servo set-points and the slides' force limits only.
        """

    @abstractmethod
    def _pad_opening(self) -> float:
        """The mean of the two pad joints' positions (m), read from the engine."""
