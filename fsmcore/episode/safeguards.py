"""The robot's answer to garbage in its inputs: a reading or a frame that cannot be true is treated as missing.

Every run passes its hand source and its gripper through these (``session.run_handover``):

* ``CheckedHandSource``: a hand command whose pose or closure is not finite,
  whose closure is outside 0..1, or whose target is farther than
  ``HAND_REACH`` from the hand's rest pose (no person reaches that far) is
  refused; the hand keeps the last sane command (at the start, it stays where
  it is, open). Refused commands are counted in the summary.
* ``CheckedGripper``: a non-finite aperture reading is missing. It is replaced
  by the last finite one only while that is fresh (read within ``APERTURE_HOLD``
  s, a sensor's zero-order hold over a dropped sample); otherwise the reading
  stays NaN. A guard reading it (``Episode.aperture``) raises
  ``MissingReadingError``, and the runner takes no exit at that tick: a grasp
  check neither passes nor fails, no rule releases, no later exit is taken in
  place of the undecided one, and the state waits for a reading (or its
  timeout). Never a value made up from the command
  or read long ago: a stale "open" passes a grasp check on nothing, a made-up
  "closed" fails one on the object and reopens the gripper in the person's hand.
* ``ApertureLoss``: a watch the runner checks at every tick (``EpisodeRunner``'s
  ``watches``): once the sequence has read no finite aperture for
  ``APERTURE_LOSS`` s, the sensor is lost and the episode aborts where it is,
  the gripper as it was, instead of waiting in its state until the time budget.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from typing_extensions import override

from fsmcore.engine.interfaces import Gripper, GripperProxy, HandCommand
from fsmcore.engine.scene import HAND_REACH
from fsmcore.episode.hand_source import HandSource, SceneView
from fsmcore.machine.context import Episode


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


APERTURE_HOLD = 0.05
"""How long (s) the last finite aperture reading stands in for missing ones: three control ticks
at 62.5 Hz. The fingers close at about 1 aperture/s, so the held value is off by 0.05 at most."""

APERTURE_LOSS = 1.0
"""How long (s) the aperture may read nothing finite before the sensor counts as lost: 62 ticks, which
a working sensor dropping one reading in ten misses by chance with odds of 1e-62."""


class CheckedGripper(GripperProxy):
    """``inner``, a non-finite aperture reading replaced by the last finite one if it is fresh, else NaN.

    Args:
        inner: the world's gripper (with any fault injected).
        clock: the simulated time, to date the readings.
    """

    def __init__(self, inner: Gripper, clock: Callable[[], float]) -> None:
        super().__init__(inner)
        self.clock = clock
        self._last: tuple[float, float] | None = None
        """When the last finite reading was taken, and its value."""
        self._missing: tuple[float, float] | None = None
        """When the current run of non-finite readings began, and when the last of them was read."""

    @override
    def aperture(self) -> float:
        reading = self.inner.aperture()
        now = self.clock()
        if math.isfinite(reading):
            self._last, self._missing = (now, reading), None
            return reading
        began = self._run_began(now)
        self._missing = (now if began is None else began, now)
        if self._last is not None and now - self._last[0] <= APERTURE_HOLD:
            return self._last[1]
        return math.nan

    def missing_for(self, now: float) -> float:
        """How long (s) every reading up to ``now`` has been non-finite; 0 after a finite one or a gap."""
        began = self._run_began(now)
        return 0.0 if began is None else now - began

    def _run_began(self, now: float) -> float | None:
        """When the run of non-finite readings still going on at ``now`` began; None if there is none.

        A gap in the reading (no guard asked for ``APERTURE_HOLD`` s) is no evidence of a loss: it ends the run.
        """
        if self._missing is None or now - self._missing[1] > APERTURE_HOLD:
            return None
        return self._missing[0]


class ApertureLoss:
    """Aborts once ``gripper`` has read nothing finite for ``APERTURE_LOSS`` s; a runner's watch.

    Args:
        gripper: the episode's checked gripper, whose readings the sequence's guards take.
    """

    name = "aperture sensor lost"

    def __init__(self, gripper: CheckedGripper) -> None:
        self.gripper = gripper

    def check(self, episode: Episode) -> str | None:
        """The loss, once it has lasted; called by the runner at every tick after the monitors; only reads."""
        missing = self.gripper.missing_for(episode.now)
        if missing < APERTURE_LOSS:
            return None
        return f"no finite aperture reading for {missing:.2f} s in {episode.state}: the robot stops, its gripper as is"
