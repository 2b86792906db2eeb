"""The context that a sequence's actions and guards act on during one episode."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields

from fsmcore.checks import require_positive_finite
from fsmcore.control.impedance import ImpedanceBehavior, WholeBody
from fsmcore.control.robot import Robot
from fsmcore.engine.interfaces import Gripper, World
from fsmcore.errors import ConfigError, HandoverError, UnknownNameError
from fsmcore.geometry import Pose
from fsmcore.machine.declaration import SEPARATOR
from fsmcore.machine.events import EventLog


@dataclass(frozen=True)
class Thresholds:
    """The decision thresholds of the paper, and the few more a simulation needs.

    The paper leaves alpha and beta open; these defaults are chosen for the
    default scene and documented in ``docs/parameters.md``.
    """

    alpha: float = 0.05
    """Release speed (m/s): with the object gripped, an end-effector faster than this
    is read as the receiver taking it (the paper's release rule, after Edsinger)."""
    beta: float = 0.15
    """Grasp aperture (0 closed .. 1 open): a settled closed gripper reading above this
    is wrapped around the object; a gripper closed on nothing reads about 0."""
    open_aperture: float = 0.95
    """The gripper counts as open above this aperture."""
    settle_speed: float = 0.002
    """Fingers slower than this (m/s) have stopped."""
    settle_time: float = 0.1
    """A closing gripper counts as closed once its fingers have been still this long (s)."""
    placed_dwell: float = 0.25
    """The palm sensor must see the object this long (s) before it counts as placed."""

    def __post_init__(self) -> None:
        for spec_field in fields(self):
            require_positive_finite(getattr(self, spec_field.name), f"threshold {spec_field.name}")
        for name in ("beta", "open_aperture"):
            if getattr(self, name) >= 1.0:
                raise ConfigError(f"threshold {name} is an aperture and must be below 1, got {getattr(self, name)!r}")


Target = Callable[["Episode"], Sequence[Pose]]
"""A named destination of ``move_to``: the end-effector waypoints to fly through."""


def _calibrated() -> float:
    """A calibrated robot's thrust belief: no error."""
    return 0.0


class MissingReadingError(HandoverError):
    """A guard met a sensor reading that is missing (not finite), so it can neither hold nor fail.

    Raised by ``Episode.aperture``. The runner catches it while it steps the machine and takes no
    exit at that tick: an exit listed after the undecided one is not taken in its place (a
    robot that cannot tell whether it holds the object does not take the exit for holding none).
    """


class Episode:
    """Everything a primitive may use: the world, the robot, the run's choices and the events so far.

    Actions may command the robot, gripper and hand's owners through
    ``robot`` and ``world.gripper`` and record events; guards must only read.
    The runner owns the episode and marks each state entered; the trace only
    records what happened (it shares ``log``, it is never read here).
    """

    def __init__(
        self,
        world: World,
        robot: Robot,
        behavior: ImpedanceBehavior,
        thresholds: Thresholds,
        targets: Mapping[str, Target],
        whole_body: WholeBody | None = None,
        *,
        gripper: Gripper | None = None,
        log: EventLog | None = None,
        name: str = "",
    ) -> None:
        """An episode of the first robot, or of a partner robot (``World.partners``).

        ``whole_body`` frees the arm's joints in the impedance law (None: the arm is fixed).
        ``gripper`` (default the world's), ``log`` (default a new one) and ``name`` serve a partner: its
        own gripper, the first robot's log, and its name, which prefixes every state path and event it
        records (``robot2.approach.open_gripper``, ``robot2.release``).
        """
        self.world = world
        self.whole_body = whole_body
        """Whole-body impedance control frees the arm's joints, with this null-space damping; None: the arm is fixed."""
        self.robot = robot
        self.gripper = gripper or world.gripper
        self.behavior = behavior
        self.thresholds = thresholds
        self.targets = targets
        self.log = log or EventLog()
        self.name = name
        self.prefix = f"{name}{SEPARATOR}" if name else ""
        self.state = ""
        self.entered_at = 0.0
        self.counters: dict[str, int] = {}
        self._since: dict[str, float] = {}
        self.pull_error: Callable[[], float] = _calibrated
        """The error (N) of the robot's pull estimate at the current tick, which ``estimated_pull`` adds.

        The estimate subtracts the thrust the robot believes it applied; this is what that belief
        misses of the thrust applied, along the gripper's axis. Zero for a calibrated robot; the
        episode's owner may set it before the run (``session.run_handover`` hands it to the run's faults).
        """

    @property
    def now(self) -> float:
        """Simulated time (s)."""
        return self.world.time

    @property
    def time_in_state(self) -> float:
        """Simulated time since the current state was entered (s)."""
        return self.world.time - self.entered_at

    def entered(self, path: str) -> None:
        """Mark the start of a state: logs it, resets its clock and its ``held_for`` memories."""
        self.log.enter(self.world.time, self.prefix + path)
        self.state = path
        self.entered_at = self.world.time
        self._since.clear()

    def emit(self, event: str, detail: str = "") -> None:
        """Record an event at the current time."""
        self.log.emit(self.world.time, self.prefix + event, detail)

    def aperture(self) -> float:
        """The gripper's aperture, as the guards read it.

        Raises:
            MissingReadingError: the reading is not finite (a missing one, ``fsmcore.episode.safeguards``).
        """
        reading = self.gripper.aperture()
        if not math.isfinite(reading):
            raise MissingReadingError(f"the gripper's aperture reads {reading} in {self.state}, not a number in 0..1")
        return reading

    def held_for(self, key: str, condition: bool) -> float:
        """How long (s) ``condition`` has held without a break in this state, under ``key``."""
        if not condition:
            self._since.pop(key, None)
            return 0.0
        start = self._since.setdefault(key, self.world.time)
        return self.world.time - start

    def waypoints(self, target: str) -> Sequence[Pose]:
        """The end-effector waypoints of a named target.

        Raises:
            KeyError: naming the target and the known ones.
        """
        if target not in self.targets:
            raise UnknownNameError(f"unknown target {target!r}; this task has {sorted(self.targets)}")
        return self.targets[target](self)
