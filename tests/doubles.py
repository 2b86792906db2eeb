"""A light scripted double of the backend interfaces, for fast state-machine and runner tests.

Nothing here is physics: the robot is a point mass that integrates the wrench it
is given, the gripper's aperture ramps to its command, and whatever a test
wants to control (sensor readings, instability) is a plain attribute. End-to-end
tests never use it; they run the real engines.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
from typing_extensions import override

from fsmcore.control.impedance import ImpedanceBehavior
from fsmcore.engine.interfaces import FreeFlyer, Gripper, Hand, HandCommand, Holder, LatchEvent, World
from fsmcore.engine.scene import SceneSpec
from fsmcore.episode.hand_source import HandSource, SceneView
from fsmcore.geometry import Pose, Twist, Vector
from fsmcore.machine.catalog import Catalog
from fsmcore.machine.context import Target
from fsmcore.machine.primitives import CATALOG

EE_OFFSET = np.array([0.35, 0.0, 0.0])

STIFF = ImpedanceBehavior("stiff", np.diag([200.0, 200.0, 200.0, 20.0, 20.0, 20.0]))
"""A stiff, critically damped impedance behavior for episodes on the doubles."""

HANDOVER = Pose.of((0.95, 0.0, 0.0))
"""Where the double's handovers happen."""

TARGETS: Mapping[str, Target] = {
    "object": lambda episode: (episode.world.object_pose(),),
    "pregrasp": lambda episode: (episode.world.object_pose().compose(Pose.of((-0.08, 0.0, 0.0))),),
    "handover": lambda _episode: (HANDOVER,),
    "retreat": lambda _episode: (HANDOVER.compose(Pose.of((-0.4, 0.0, 0.0))),),
}
"""The targets ``move_to`` may name on the double (the names ``tests.declarations`` uses)."""


class StillHand(HandSource):
    """Keeps the hand at rest, open."""

    def command(self, view: SceneView) -> HandCommand:
        """Rest, whatever happens."""
        return HandCommand(view.time, view.rest_pose, 0.0)


class PointMassFlyer(FreeFlyer):
    """A 9.6 kg point mass with the end-effector rigidly ahead of it; no rotation.

    Attributes:
        stray_force: a force (N, world) added to every wrench applied, unknown to the robot (a stuck nozzle).
    """

    def __init__(self, world: ScriptedWorld) -> None:
        self._world = world
        self.position = np.zeros(3)
        self.velocity = np.zeros(3)
        self.force = np.zeros(3)
        self.stray_force = np.zeros(3)
        self.mass = 9.584
        self._signal = 0.0

    def integrate(self, dt: float) -> None:
        self.velocity = self.velocity + (self.force + self.stray_force) / self.mass * dt
        self.position = self.position + self.velocity * dt

    @override
    def base_pose(self) -> Pose:
        return Pose(self.position.copy())

    @override
    def base_twist(self) -> Twist:
        return Twist(self.velocity.copy())

    @override
    def ee_pose(self) -> Pose:
        return Pose(self.position + EE_OFFSET)

    @override
    def ee_twist(self) -> Twist:
        return Twist(self.velocity.copy() + self._world.ee_velocity_bias)

    @override
    def arm_joint_positions(self) -> Vector:
        return np.zeros(2)

    @override
    def jacobian(self) -> Vector:
        jac = np.zeros((6, 8))
        jac[:3, :3] = np.eye(3)
        jac[:3, 3:6] = -np.array(
            [[0.0, -EE_OFFSET[2], EE_OFFSET[1]], [EE_OFFSET[2], 0.0, -EE_OFFSET[0]], [-EE_OFFSET[1], EE_OFFSET[0], 0.0]]
        )
        jac[3:6, 3:6] = np.eye(3)
        return jac

    @override
    def mass_matrix(self) -> Vector:
        return np.diag([self.mass] * 3 + [0.15] * 3 + [0.01, 0.01])

    @override
    def bias_forces(self) -> Vector:
        return np.zeros(8)

    @override
    def generalized_velocity(self) -> Vector:
        return np.concatenate((self.velocity, np.zeros(5)))

    @override
    def apply_base_wrench(self, force: Vector, torque: Vector) -> None:
        self.force = np.asarray(force, dtype=float).copy()

    @override
    def apply_ee_disturbance(self, force: Vector, torque: Vector) -> None:
        raise NotImplementedError("the point-mass double has no end-effector dynamics")

    @override
    def set_arm_locked(self, locked: bool) -> None:
        raise NotImplementedError("the point-mass double has no arm joints to free")

    @override
    def apply_arm_torques(self, torques: Vector) -> None:
        raise NotImplementedError("the point-mass double has no arm joints to drive")

    @override
    def drive_arm(self, rates: Vector) -> None:
        raise NotImplementedError("the point-mass double has no arm joints to drive")

    @override
    def arm_servo_torques(self) -> Vector:
        return np.zeros(0)

    @override
    def set_signal(self, level: float) -> None:
        self._signal = level

    @override
    def signal_level(self) -> float:
        return self._signal


class RampGripper(Gripper):
    """Aperture ramps at 1 per second towards 1 (open) or ``world.closed_aperture`` (closed)."""

    def __init__(self, world: ScriptedWorld) -> None:
        self._world = world
        self._closed = True
        self.value = 0.0
        self.speed = 0.0

    def advance(self, dt: float) -> None:
        goal = self._world.closed_aperture if self._closed else 1.0
        step = float(np.clip(goal - self.value, -dt, dt))
        self.value += step
        self.speed = abs(step) / dt if dt > 0 else 0.0

    @override
    def open(self) -> None:
        self._closed = False

    @override
    def close(self) -> None:
        self._closed = True

    @override
    def commanded_closed(self) -> bool:
        return self._closed

    @override
    def aperture(self) -> float:
        return self.value

    @override
    def finger_speed(self) -> float:
        return self.speed * 0.035

    @override
    def object_detected(self) -> bool:
        return self._world.object_detected


class EchoHand(Hand):
    """Goes exactly where it is told; its force is whatever the test sets."""

    def __init__(self, world: ScriptedWorld) -> None:
        self._world = world
        self.last = HandCommand(0.0, world.spec.layout.hand, 0.0)

    @override
    def command(self, command: HandCommand) -> None:
        self.last = command

    @override
    def pose(self) -> Pose:
        return self.last.pose

    @override
    def twist(self) -> Twist:
        return Twist()

    @override
    def closure(self) -> float:
        return self.last.closure

    @override
    def force(self) -> Vector:
        return self._world.hand_force.copy()


class ScriptedWorld(World):
    """A world whose sensors the test scripts.

    Attributes:
        object_detected: what the gripper's palm sensor reports.
        closed_aperture: where a closing gripper stops (0 on nothing, ~0.4 on the object).
        ee_velocity_bias: added to the end-effector velocity (a person pulling).
        hand_force: the force on the hand.
        unstable_at: simulated time from which ``instability`` reports a blow-up.
        holder_value: what ``holder`` returns.
        latches: the grip changes the next ``step`` reports (``latch_events``); the step then empties it.
        script: called with the new time after every step, to change any of the above.
    """

    def __init__(self, spec: SceneSpec | None = None) -> None:
        self.spec = spec or SceneSpec()
        self._time = 0.0
        self.object_detected = False
        self.closed_aperture = 0.0
        self.ee_velocity_bias = np.zeros(3)
        self.hand_force = np.zeros(3)
        self.unstable_at = float("inf")
        self.holder_value = Holder.NONE
        self.latches: list[LatchEvent] = []
        self._stepped_latches: tuple[LatchEvent, ...] = ()
        self.steps_taken = 0
        self.script: Callable[[ScriptedWorld], None] = lambda world: None
        self.robot: PointMassFlyer = PointMassFlyer(self)
        self.gripper: RampGripper = RampGripper(self)
        self.hand: EchoHand = EchoHand(self)

    @property
    @override
    def time(self) -> float:
        return self._time

    @property
    @override
    def timestep(self) -> float:
        return self.spec.timestep

    @override
    def step(self, steps: int) -> None:
        dt = steps * self.spec.timestep
        self._stepped_latches, self.latches = tuple(self.latches), []
        self.robot.integrate(dt)
        self.gripper.advance(dt)
        self._time += dt
        self.steps_taken += steps
        self.script(self)

    @override
    def object_pose(self) -> Pose:
        return self.spec.layout.object

    @override
    def object_twist(self) -> Twist:
        return Twist()

    @override
    def holder(self) -> Holder:
        return self.holder_value

    @override
    def latch_events(self) -> tuple[LatchEvent, ...]:
        return self._stepped_latches

    @override
    def instability(self) -> str | None:
        return "scripted blow-up" if self._time >= self.unstable_at else None

    @override
    def close(self) -> None:
        """Nothing to release."""


def flag_catalog() -> Catalog:
    """The built-in catalog plus ``flag(name)``: a guard that reads ``episode.world.flags[name]``."""
    catalog = CATALOG.copy()

    @catalog.guard()
    def flag(episode: object, name: str) -> bool:
        """A flag the test sets on the world."""
        flags: dict[str, bool] = getattr(episode, "world").flags  # noqa: B009
        return flags.get(name, False)

    return catalog


class FlagWorld(ScriptedWorld):
    """A scripted world with named boolean flags for the ``flag`` guard."""

    def __init__(self, spec: SceneSpec | None = None) -> None:
        super().__init__(spec)
        self.flags: dict[str, bool] = {}
