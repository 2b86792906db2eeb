"""The framework's invariants, checked at every control tick of every episode.

Each invariant is a runtime monitor (``fsmcore.episode.runner.Monitor``): the runner
calls ``check`` once per tick, after the machine has stepped and the robot's
controller has run, and a violation ends the episode as ``aborted`` with the
invariant's name, recorded in the trace as an ``abort`` event. They are the
runner's default monitors, with the hand-force limit (``HandForceLimit``: the
person's hand is never loaded beyond ISO/TS 15066's 140 N).

They watch what happened, not what the sequence says: the events the
primitives record (read incrementally, so a tick with no new event costs one
comparison) and a few cheap reads of the robot and gripper. A sequence that
passes ``fsmcore.machine.validation`` keeps them by construction; the monitors also
hold user code, a sequence built without validation and a primitive that does
something else than its tags say. Each check costs well under ten
microseconds (``benchmarks/monitor_cost.py``).

* ``ic_on_in_transfer``: IC is on at every signal, release and grasp check;
* ``ic_off_to_move``: IC is off whenever the robot starts to fly;
* ``ic_alternates``: impedance control switches strictly alternate on, off, and
  the robot's controller agrees with the last switch (nothing left IC
  silently, e.g. a hold);
* ``release_condition``: the gripper opens on a gripped object (aperture above
  beta) only while the end-effector is faster than alpha; the paper's rule,
  which a stricter release rule (speed and a sensed pull) implies; or, between
  two robots, once the receiving robot has confirmed its grasp
  (``peer_grasp_confirmed``, the declared hand-over message);
* ``regrasp_order``: after a failed grasp check, the gripper re-opens and the
  person is signalled again before the gripper closes again in that transfer
  (switching IC off ends the transfer, and the retry with it);
* ``retry_limit``: no retry counter exceeds its limit;
* ``declared_state``: the machine is in a declared leaf or terminal;
* ``arm_limits``: Astrobee's arm (``--arm astrobee``) stays within its joints'
  ranges and below their speed limit, whatever drives it (its servos deploying
  and stowing, whole-body impedance control, a person's pull, user code).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import ClassVar

from fsmcore.geometry import norm
from fsmcore.machine.compiler import CompiledSequence
from fsmcore.machine.context import Episode
from fsmcore.machine.events import Event, EventEntry
from fsmcore.machine.primitives import peer_grasp_confirmed_since

ISO_TS_15066_HAND_LIMIT = 140.0
"""Maximum permissible quasi-static contact force on hands and fingers (N), ISO/TS 15066."""


@dataclass(frozen=True)
class HandForceLimit:
    """Abort when the person's hand is loaded beyond what ISO/TS 15066 permits."""

    limit: float = ISO_TS_15066_HAND_LIMIT
    name: str = "hand_force_limit"

    def check(self, episode: Episode) -> str | None:
        """The hand's force when above the limit; reads only the hand's force."""
        force = norm(episode.world.hand.force())
        if force > self.limit:
            return f"force on the hand {force:.1f} N exceeds {self.limit:.0f} N"
        return None


TRANSFER_EVENTS = frozenset({Event.SIGNAL, Event.RELEASE, Event.GRASP_OK, Event.GRASP_FAILED})
"""Events of the transfer that need impedance control on."""


class EventInvariant:
    """A monitor that reads the events recorded since its last tick; subclasses fill ``on_event``.

    ``check`` is the driver (do not override): it hands each new event to
    ``on_event`` in order, then calls ``on_tick``. Both must only read.
    """

    name: ClassVar[str]

    def __init__(self) -> None:
        self._seen = 0

    def check(self, episode: Episode) -> str | None:
        """The first violation among the new events and this tick, or None.

        A partner's episode shares the first robot's log: it judges its own events alone, their
        prefix (``Episode.prefix``) taken off, so that each robot's invariants read as one robot's.
        """
        events = episode.log.events
        prefix = episode.prefix
        while self._seen < len(events):
            entry = events[self._seen]
            self._seen += 1
            if prefix:
                if not entry.event.startswith(prefix):
                    continue
                entry = EventEntry(entry.t, entry.event.removeprefix(prefix), entry.detail)
            violation = self.on_event(entry, episode)
            if violation is not None:
                return violation
        return self.on_tick(episode)

    def on_event(self, entry: EventEntry, episode: Episode) -> str | None:
        """Called for each new event; returns a violation or None."""
        return None

    def on_tick(self, episode: Episode) -> str | None:
        """Called once per tick after the new events; returns a violation or None."""
        return None


class _TracksImpedance(EventInvariant):
    """Follows the IC switches the events record."""

    def __init__(self) -> None:
        super().__init__()
        self.ic_on = False

    def on_event(self, entry: EventEntry, episode: Episode) -> str | None:
        violation = self.seen(entry)
        if entry.event == Event.IC_ON:
            self.ic_on = True
        elif entry.event == Event.IC_OFF:
            self.ic_on = False
        return violation

    def seen(self, entry: EventEntry) -> str | None:
        """Judge ``entry`` with the IC state before it."""
        return None


class ImpedanceAlternates(_TracksImpedance):
    """IC switches strictly alternate on, off, and the controller agrees with the last one."""

    name = "ic_alternates"

    def seen(self, entry: EventEntry) -> str | None:
        """A second switch on, or off, in a row."""
        if entry.event == Event.IC_ON and self.ic_on:
            return f"impedance control switched on at {entry.t:.3f} s while already on"
        if entry.event == Event.IC_OFF and not self.ic_on:
            return f"impedance control switched off at {entry.t:.3f} s while already off"
        return None

    def on_tick(self, episode: Episode) -> str | None:
        """The robot's controller left IC, or entered it, without a switch."""
        if episode.robot.impedance_active != self.ic_on:
            actual = "on" if episode.robot.impedance_active else "off"
            return f"impedance control is {actual} in {episode.state} although no switch made it so"
        return None


class ImpedanceOnInTransfer(_TracksImpedance):
    """IC is on at every signal, release and grasp check."""

    name = "ic_on_in_transfer"

    def seen(self, entry: EventEntry) -> str | None:
        """A transfer event with IC off."""
        if entry.event in TRANSFER_EVENTS and not self.ic_on:
            return f"{entry.event} at {entry.t:.3f} s with impedance control off"
        return None


class ImpedanceOffToMove(_TracksImpedance):
    """IC is off whenever the robot starts to fly."""

    name = "ic_off_to_move"

    def seen(self, entry: EventEntry) -> str | None:
        """A move with IC on."""
        if entry.event == Event.MOVE and self.ic_on:
            return f"the robot flew to {entry.detail or 'a target'} at {entry.t:.3f} s with impedance control on"
        return None


class RegraspOrder(EventInvariant):
    """After a failed grasp check: re-open, then signal, before the gripper closes again."""

    name = "regrasp_order"

    def __init__(self) -> None:
        super().__init__()
        self.pending = False
        self.reopened = False
        self.signalled = False

    def on_event(self, entry: EventEntry, episode: Episode) -> str | None:
        """Follow re-open and signal after each failed check; judge the next close."""
        if entry.event == Event.GRASP_FAILED:
            self.pending, self.reopened, self.signalled = True, False, False
        elif entry.event == Event.IC_OFF:
            self.pending = False
        elif not self.pending:
            return None
        elif entry.event == Event.GRIPPER_OPEN:
            self.reopened = True
        elif entry.event == Event.SIGNAL:
            self.signalled = self.reopened
        elif entry.event == Event.GRIPPER_CLOSE:
            self.pending = False
            if not self.reopened:
                return f"the gripper closed again at {entry.t:.3f} s without re-opening after the failed grasp"
            if not self.signalled:
                return f"the gripper closed again at {entry.t:.3f} s without signalling the person after re-opening"
        return None


class ReleaseCondition:
    """The gripper opens on a gripped object only while the end-effector is faster than alpha."""

    name = "release_condition"

    def __init__(self) -> None:
        self.closed: bool | None = None

    def check(self, episode: Episode) -> str | None:
        """Judge the tick at which the gripper's command turns from closed to open; must only read."""
        gripper = episode.gripper
        closed = gripper.commanded_closed()
        opening = self.closed is True and not closed
        self.closed = closed
        if not opening:
            return None
        thresholds = episode.thresholds
        aperture = gripper.aperture()
        # Not ``<= beta``: a missing reading (NaN, ``fsmcore.episode.safeguards``) shows no grip; no guard used it.
        if not aperture > thresholds.beta:
            return None
        speed = episode.robot.plant.ee_twist().speed
        signalled = next(
            (entry.t for entry in reversed(episode.log.events) if entry.event == episode.prefix + Event.SIGNAL), None
        )
        if speed > thresholds.alpha or (signalled is not None and peer_grasp_confirmed_since(episode, signalled)):
            return None
        return (
            f"the gripper opened on the object (aperture {aperture:.2f} > beta {thresholds.beta:g}) in {episode.state}"
            f" with the end-effector at {speed:.3f} m/s, not above alpha {thresholds.alpha:g} m/s"
        )


class RetryLimit:
    """No retry counter exceeds its declared limit."""

    name = "retry_limit"

    def __init__(self, limits: Mapping[str, int]) -> None:
        self.limits = dict(limits)

    def check(self, episode: Episode) -> str | None:
        """A counter above its limit; must only read."""
        for counter, count in episode.counters.items():
            limit = self.limits.get(counter)
            if limit is not None and count > limit:
                return f"retry counter {counter!r} at {count}, above its limit {limit}"
        return None


class DeclaredState:
    """The machine is in a declared leaf or terminal."""

    name = "declared_state"

    def __init__(self, states: frozenset[str]) -> None:
        self.states = states

    def check(self, episode: Episode) -> str | None:
        """The episode's state when it is not declared; must only read."""
        if episode.state not in self.states:
            return f"the machine is in {episode.state!r}, which the sequence does not declare"
        return None


ARM_RANGE_TOLERANCE = 0.005
"""How far (rad) a joint may pass its range's end before ``arm_limits`` fires: the engines' joint limits and
locks are stiff but not rigid, and Astrobee's arm stows at the end of its proximal range."""


class ArmLimits:
    """Astrobee's arm never leaves its joints' ranges, passes their speed limit or overloads a servo (``PerchingArm``).

    A servo that needed more than its torque limit to hold its rate is being backdriven: PyBullet's
    motors stop at the limit, MuJoCo's stiff velocity actuators are not clamped (``backends.mujoco.mjcf``),
    so this is where the limit holds on both.
    """

    name = "arm_limits"
    joints = ("tilt", "pan")

    def check(self, episode: Episode) -> str | None:
        """The first joint out of its range or too fast; reads the arm's angles and rates (nothing for the paper's)."""
        robot = episode.world.spec.robot
        perching = robot.perching
        if perching is None:
            return None
        plant = episode.robot.plant
        angles, rates = plant.arm_joint_positions(), plant.generalized_velocity()[6:]
        ranges = (robot.tilt_range, robot.pan_range)
        for joint, angle, rate, (low, high) in zip(self.joints, angles.tolist(), rates.tolist(), ranges, strict=True):
            if not low - ARM_RANGE_TOLERANCE <= angle <= high + ARM_RANGE_TOLERANCE:
                return f"arm joint {joint} at {angle:.4f} rad in {episode.state}, outside its range {low:g} .. {high:g}"
            if abs(rate) > perching.joint_speed:
                return (
                    f"arm joint {joint} turning at {abs(rate):.4f} rad/s in {episode.state}, "
                    f"above its speed limit {perching.joint_speed:g} rad/s"
                )
        for joint, torque in zip(self.joints, plant.arm_servo_torques().tolist(), strict=True):
            if abs(torque) > perching.servo_torque:
                return (
                    f"arm joint {joint}'s servo needed {abs(torque):.2f} N m in {episode.state}, "
                    f"above its torque limit {perching.servo_torque:g} N m: the joint is being backdriven"
                )
        return None


Invariant = (
    ImpedanceAlternates
    | ImpedanceOnInTransfer
    | ImpedanceOffToMove
    | RegraspOrder
    | ReleaseCondition
    | RetryLimit
    | DeclaredState
    | ArmLimits
)


def retry_limits(sequence: CompiledSequence) -> dict[str, int]:
    """The limit of every retry counter (the largest, if exits share a counter)."""
    limits: dict[str, int] = {}
    for state in sequence.states.values():
        for exit_ in state.exits:
            if exit_.retry is not None:
                counter = exit_.retry.counter
                limits[counter] = max(limits.get(counter, 0), exit_.retry.limit)
    return limits


def invariants(sequence: CompiledSequence) -> tuple[Invariant, ...]:
    """Fresh monitors of every invariant, for one episode of ``sequence`` (they keep state: never share them)."""
    return (
        ImpedanceOnInTransfer(),
        ImpedanceOffToMove(),
        ImpedanceAlternates(),
        ReleaseCondition(),
        RegraspOrder(),
        RetryLimit(retry_limits(sequence)),
        DeclaredState(frozenset(sequence.states)),
        ArmLimits(),
    )
