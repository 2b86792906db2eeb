"""Faults of the tracker between the person and the simulated hand: missing, stale, reordered and garbage frames.

Each wraps the run's hand source, whatever it is (a scripted person, a
replayed recording, a live tracker), at the boundary every frame crosses: the
command the hand is given at a control tick. A frame that does not arrive (a
dropout, a malformed message the client skips, a disconnect) leaves the hand
where the last frame put it, as the live client does. A frame with garbage in
it reaches the run's safeguard (``fsmcore.episode.safeguards``), which treats
it as missing.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Mapping

import numpy as np
from typing_extensions import override

from fsmcore.engine.interfaces import HandCommand
from fsmcore.episode.hand_source import HandSource, SceneView
from fsmcore.geometry import Pose
from handover_tasks.faults.catalog import WHEN, Param, fault
from handover_tasks.faults.hooks import Injection, SourceWrapper, WrapSource, window

KEEPS_OBJECT = (
    "the robot keeps the object while the hand does not come (it releases only on a pull it feels), "
    "and ends its wait by its own timeout; no hang, no release towards a hand that is not there"
)


class _Missing(SourceWrapper):
    """Frames are missing while ``missing(t)``: the hand keeps the last command that arrived."""

    def __init__(self, inner: HandSource, missing: Callable[[float], bool]) -> None:
        super().__init__(inner)
        self.missing = missing
        self.dropped = 0
        self._last: HandCommand | None = None

    @override
    def command(self, view: SceneView) -> HandCommand:
        fresh = self.inner.command(view)  # the person goes on moving; the tracker does not see it
        if self._last is not None and self.missing(view.time):
            self.dropped += 1
            return self._last
        self._last = fresh
        return fresh

    @override
    def report(self) -> dict[str, object]:
        return {**self.inner.report(), "fault_frames_missing": self.dropped}


def _in(start: float, end: float) -> Callable[[float], bool]:
    return lambda t: start <= t < end


# Decorators apply bottom up: dropout is registered first, as 'handover list faults' names it.
@fault(
    "tracker-frozen",
    "the tracker repeats one frame for DURATION s from a random time (new timestamps, the same hand)",
    KEEPS_OBJECT,
    Param("duration", 2.0, 0.1, 20.0, "how long the frame repeats, s"),
    *WHEN,
)
@fault(
    "tracker-dropout",
    "no frame arrives for a gap of DURATION s starting at a random time: the hand stays where it was",
    KEEPS_OBJECT,
    Param("duration", 1.0, 0.1, 5.0, "the gap, s"),
    *WHEN,
)
def _no_new_hand(values: Mapping[str, float], rng: np.random.Generator) -> Injection:
    # A gap and a repeated frame are the same to the robot: no new hand for DURATION s, the hand holding still.
    start, end = window(rng, values, values["duration"])
    return WrapSource(lambda source: _Missing(source, _in(start, end)))


@fault(
    "tracker-malformed",
    "each frame is malformed JSON with probability RATE; the client skips it and the hand keeps the last frame",
    "nothing changes but a slower hand: a skipped frame is a missing one",
    Param("rate", 0.1, 0.0, 0.9, "probability that a frame is malformed"),
)
def _malformed(values: Mapping[str, float], rng: np.random.Generator) -> Injection:
    rate = values["rate"]
    return WrapSource(lambda source: _Missing(source, lambda _t: bool(rng.random() < rate)))


@fault(
    "tracker-disconnect",
    "the tracker disconnects at a random time; with RECONNECT=1 it comes back after GAP s, else never",
    KEEPS_OBJECT,
    Param("reconnect", 0.0, 0.0, 1.0, "1: reconnect after the gap, 0: never", whole=True),
    Param("gap", 3.0, 0.1, 30.0, "seconds until it reconnects, s"),
    *WHEN,
)
def _disconnect(values: Mapping[str, float], rng: np.random.Generator) -> Injection:
    start, end = window(rng, values, values["gap"] if values["reconnect"] else np.inf)
    return WrapSource(lambda source: _Missing(source, _in(start, end)))


class _Jittered(SourceWrapper):
    """Each tick delivers the frame of a random one of the last ``lag + 1`` ticks: late, and out of order."""

    def __init__(self, inner: HandSource, lag: int, rng: np.random.Generator) -> None:
        super().__init__(inner)
        self.rng = rng
        self._recent: deque[HandCommand] = deque(maxlen=lag + 1)

    @override
    def command(self, view: SceneView) -> HandCommand:
        self._recent.append(self.inner.command(view))
        return self._recent[int(self.rng.integers(len(self._recent)))]


@fault(
    "tracker-jitter",
    "timestamps jitter by up to LAG ticks: each tick gets a frame up to LAG ticks old, so frames arrive reordered",
    "the handover goes on: the hand moves a little less smoothly; the hand-force limit still holds",
    Param("lag", 3.0, 1.0, 20.0, "largest lateness, control ticks", whole=True),
)
def _jitter(values: Mapping[str, float], rng: np.random.Generator) -> Injection:
    lag = int(values["lag"])
    return WrapSource(lambda source: _Jittered(source, lag, rng))


class _Garbage(SourceWrapper):
    """With probability ``rate`` a frame's position and closure are replaced by ``corrupt``'s values."""

    def __init__(self, inner: HandSource, rate: float, corrupt: float, rng: np.random.Generator) -> None:
        super().__init__(inner)
        self.rate = rate
        self.corrupt = corrupt
        self.rng = rng

    @override
    def command(self, view: SceneView) -> HandCommand:
        command = self.inner.command(view)
        if self.rng.random() >= self.rate:
            return command
        axis = int(self.rng.integers(3))
        position = command.pose.position.copy()
        position[axis] = self.corrupt * float(self.rng.choice((-1.0, 1.0)))
        # Built directly: Pose.of refuses non-finite values, and a tracker's frame does not ask.
        return HandCommand(command.t, Pose(position, command.pose.quaternion), self.corrupt, command.force)


GARBAGE_EXPECTED = "the frame is treated as missing (the hand keeps the last sane frame); the handover goes on"


@fault(
    "tracker-nan",
    "a frame has NaN or infinity in its position and closure, with probability RATE per frame",
    GARBAGE_EXPECTED,
    Param("rate", 0.05, 0.0, 1.0, "probability that a frame is corrupt"),
    Param("inf", 0.0, 0.0, 1.0, "1: infinity, 0: NaN", whole=True),
)
def _nan(values: Mapping[str, float], rng: np.random.Generator) -> Injection:
    corrupt = np.inf if values["inf"] else np.nan
    return WrapSource(lambda source: _Garbage(source, values["rate"], corrupt, rng))


@fault(
    "tracker-absurd",
    "a frame puts the hand VALUE m away and its closure at VALUE, with probability RATE per frame",
    GARBAGE_EXPECTED,
    Param("rate", 0.05, 0.0, 1.0, "probability that a frame is absurd"),
    Param("value", 1e6, 10.0, 1e300, "the absurd coordinate, m"),
)
def _absurd(values: Mapping[str, float], rng: np.random.Generator) -> Injection:
    return WrapSource(lambda source: _Garbage(source, values["rate"], values["value"], rng))
