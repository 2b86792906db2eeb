"""The robot's answer to garbage in its inputs: a reading or a frame that cannot be true is treated as missing.

Every run passes its hand source and its gripper through these (``session.run_handover``):

* ``CheckedHandSource``: a hand command whose pose or closure is not finite,
  whose closure is outside 0..1, or whose target is farther than
  ``HAND_REACH`` from the hand's rest pose (no person reaches that far) is
  refused; the hand keeps the last sane command (at the start, it stays where
  it is, open). Refused commands are counted in the summary.
* ``CheckedGripper``: a non-finite aperture reading is replaced by the last
  finite one (before any, by the commanded state: open 1, closed 0), so a guard
  comparing it with beta never sees NaN, for which every comparison is false
  and every exit would stay shut until a timeout.
"""

from __future__ import annotations

import math

import numpy as np
from typing_extensions import override

from fsmcore.engine.interfaces import Gripper, GripperProxy, HandCommand
from fsmcore.engine.scene import HAND_REACH
from fsmcore.episode.hand_source import HandSource, SceneView


class CheckedHandSource(HandSource):
    """``inner``'s commands, each that cannot be a person's replaced by the last one that can.

    Args:
        inner: the run's hand source (with any fault injected).
    """

    def __init__(self, inner: HandSource) -> None:
        self.inner = inner
        self.name = inner.name
        self.refused = 0
        self._last: HandCommand | None = None

    @override
    def start(self, view: SceneView, rng: np.random.Generator) -> None:
        self.inner.start(view, rng)

    @override
    def command(self, view: SceneView) -> HandCommand:
        command = self.inner.command(view)
        if _sane(command, view):
            self._last = command
            return command
        self.refused += 1
        if self._last is None:
            self._last = HandCommand(view.time, view.hand_pose(), 0.0)
        return self._last

    @override
    def stop(self) -> None:
        self.inner.stop()

    @override
    def report(self) -> dict[str, object]:
        report = self.inner.report()
        return {**report, "hand_commands_refused": self.refused} if self.refused else report


def _sane(command: HandCommand, view: SceneView) -> bool:
    pose = command.pose
    # On floats: numpy's cost per call on 3- and 4-vectors is several times the arithmetic.
    offset = [a - b for a, b in zip(pose.position.tolist(), view.rest_pose.position.tolist(), strict=True)]
    quaternion = pose.quaternion.tolist()
    # Each coordinate first (a NaN fails it too): the length of an absurd offset (1e300 m) would overflow.
    return (
        all(abs(value) <= HAND_REACH for value in offset)
        and math.sqrt(sum(value * value for value in offset)) <= HAND_REACH
        and all(math.isfinite(value) for value in quaternion)
        and sum(value * value for value in quaternion) > 0.5
        and math.isfinite(command.closure)
        and 0.0 <= command.closure <= 1.0
    )


class CheckedGripper(GripperProxy):
    """``inner``, its non-finite aperture readings replaced by the last finite one.

    Args:
        inner: the world's gripper (with any fault injected).
    """

    def __init__(self, inner: Gripper) -> None:
        super().__init__(inner)
        self._last: float | None = None

    @override
    def aperture(self) -> float:
        reading = self.inner.aperture()
        if math.isfinite(reading):
            self._last = reading
            return reading
        if self._last is None:
            return 0.0 if self.inner.commanded_closed() else 1.0
        return self._last
