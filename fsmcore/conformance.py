"""The backend conformance suite: what every physics backend must get right.

Each check builds scenes through the registry, drives them only through
``fsmcore.engine.interfaces`` and verifies a physical fact: momentum is conserved in
zero gravity, a wrench gives the acceleration the engine's own mass matrix
predicts, the Jacobian and bias forces agree with the engine's motion, the
aperture is read from the finger joints, grasps hold and release with the
object's momentum, a partner robot takes the object from the first, the
person's arm is force-limited, impedance control settles at ``f / k_D``, the
same commands give the same trajectory, and a blow-up is reported.

A backend author runs ``handover check-backend NAME`` (or ``run_conformance``
from their own tests); a failing check is reported by name with what was
measured and what was expected, never as a crash of the runner.
"""

from __future__ import annotations

import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from fsmcore.control.impedance import (
    COMPLIANT_STIFFNESS,
    RIGID_STIFFNESS,
    ImpedanceBehavior,
    diagonal_stiffness,
    operational_inertia,
)
from fsmcore.control.robot import Robot
from fsmcore.engine.interfaces import HandCommand, Holder, World
from fsmcore.engine.registry import make_world
from fsmcore.engine.scene import HAND_REST, Layout, SceneSpec, facing, object_in_hand
from fsmcore.errors import HandoverError
from fsmcore.geometry import Pose

TICK = 16
"""Physics steps per control tick of the checks (62.5 Hz at 1 ms)."""
STIFF = ImpedanceBehavior("stiff", diagonal_stiffness(*RIGID_STIFFNESS))
SOFT = ImpedanceBehavior("soft", diagonal_stiffness(*COMPLIANT_STIFFNESS))

Build = Callable[[Layout], World]


class ConformanceError(HandoverError, AssertionError):
    """A backend does not do what a check requires; the message says what was measured."""


def require(condition: bool, what: str) -> None:
    """Fail the running check with ``what`` unless ``condition`` holds."""
    if not condition:
        raise ConformanceError(what)


def _ticks(world: World, count: int = 1) -> None:
    for _ in range(count):
        world.step(TICK)


def _object_in_gripper(spec: SceneSpec) -> Layout:
    """The object's near end centred between the open fingers of a robot at the origin."""
    return Layout(object=Pose.of(spec.robot.ee_offset + np.array([spec.object.grasp_offset, 0.0, 0.0])))


def _aperture_on_object(spec: SceneSpec) -> float:
    """The aperture of fingers closed on the object's sides: each finger opens from the closed gap to its width."""
    gripper = spec.robot.gripper
    return (spec.object.grip_half_width - 0.5 * gripper.closed_gap) / gripper.finger_travel


def _hand_holding(spec: SceneSpec) -> Layout:
    return Layout(object=object_in_hand(HAND_REST, spec.object), hand=HAND_REST, hand_holds_object=True)


def no_drift_without_force(build: Build) -> None:
    """With no force applied, the free flyer neither drifts nor spins."""
    world = build(Layout())
    start = world.robot.base_pose()
    _ticks(world, 125)
    end = world.robot.base_pose()
    drift = float(np.linalg.norm(end.position - start.position))
    require(drift < 1e-9, f"the body drifted {drift:.3g} m in 2 s with no force")
    require(end.angle_to(start) < 1e-9, f"the body turned {end.angle_to(start):.3g} rad in 2 s with no torque")


def momentum_conserved(build: Build) -> None:
    """After a push, the body's momentum stays what the push gave it."""
    world = build(Layout())
    world.robot.apply_base_wrench(np.array([0.5, -0.2, 0.1]), np.zeros(3))
    _ticks(world, 10)
    world.robot.apply_base_wrench(np.zeros(3), np.zeros(3))
    _ticks(world)
    before = world.robot.mass_matrix() @ world.robot.generalized_velocity()
    _ticks(world, 60)
    after = world.robot.mass_matrix() @ world.robot.generalized_velocity()
    # The fingers' own joints are outside v: their servo wobble trades a little momentum with the body.
    change = float(np.linalg.norm(after[:6] - before[:6]) / np.linalg.norm(before[:3]))
    require(change < 1e-4, f"momentum changed by {change:.2g} of itself in 1 s of free flight (want < 1e-4)")


def wrench_gives_predicted_acceleration(build: Build) -> None:
    """A known body wrench gives the acceleration the engine's mass matrix predicts, within 2 %."""
    cases = (
        (1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        (0.0, 0.4, -0.3, 0.0, 0.0, 0.0),
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.05),
        (0.0, 0.0, 0.0, 0.03, 0.0, 0.0),
    )
    for case in cases:
        world = build(Layout())
        wrench = np.array(case)
        predicted = np.linalg.solve(world.robot.mass_matrix()[:6, :6], wrench)
        before = world.robot.generalized_velocity()[:6].copy()
        world.robot.apply_base_wrench(wrench[:3], wrench[3:])
        _ticks(world, 5)
        measured = (world.robot.generalized_velocity()[:6] - before) / (5 * TICK * world.timestep)
        active = np.abs(predicted) > 0.05 * np.abs(predicted).max()
        require(
            bool(np.allclose(measured[active], predicted[active], rtol=0.02)),
            f"wrench {list(case)} gave acceleration {np.round(measured, 5).tolist()}, "
            f"the mass matrix predicts {np.round(predicted, 5).tolist()}",
        )


def mass_matrix_is_physical(build: Build) -> None:
    """The mass matrix is symmetric positive definite and carries the robot's whole mass."""
    world = build(Layout())
    mass = world.robot.mass_matrix()
    require(bool(np.allclose(mass, mass.T)), "the mass matrix is not symmetric")
    smallest = float(np.linalg.eigvalsh(mass).min())
    require(smallest > 0.0, f"the mass matrix is not positive definite (eigenvalue {smallest:.3g})")
    total = world.spec.robot.total_mass
    require(abs(mass[0, 0] - total) < 1e-6 * total, f"the mass matrix gives {mass[0, 0]:.6g} kg, the spec {total} kg")


def _spinning(build: Build) -> World:
    world = build(Layout())
    world.robot.apply_base_wrench(np.array([0.3, -0.2, 0.25]), np.array([0.02, -0.03, 0.04]))
    _ticks(world, 40)
    world.robot.apply_base_wrench(np.zeros(3), np.zeros(3))
    _ticks(world)
    return world


def jacobian_gives_end_effector_velocity(build: Build) -> None:
    """``J v`` equals the end-effector velocity the engine reports."""
    world = _spinning(build)
    predicted = world.robot.jacobian() @ world.robot.generalized_velocity()
    measured = world.robot.ee_twist().as_vector()
    error = float(np.abs(predicted - measured).max())
    require(error < 1e-6, f"J v differs from the end-effector twist by {error:.3g}")


def jacobian_matches_finite_differences(build: Build) -> None:
    """``J v`` equals the finite difference of the end-effector's position over one physics step."""
    world = _spinning(build)
    before = world.robot.ee_pose().position
    velocity = (world.robot.jacobian() @ world.robot.generalized_velocity())[:3]
    world.step(1)
    measured = (world.robot.ee_pose().position - before) / world.timestep
    error = float(np.linalg.norm(measured - velocity) / np.linalg.norm(velocity))
    require(error < 1e-2, f"finite differences of the motion differ from J v by {error:.2%}")


def bias_forces_match_free_motion(build: Build) -> None:
    """In free flight the body's rows of ``B v_dot + C v`` vanish: no force acts on the body.

    The arm joints' rows carry the forces of whatever holds them, so only the
    body's six rows are checked, with the measured accelerations of all
    coordinates, averaged over 64 physics steps: the servoed fingers, whose
    joints are outside ``v``, ring a little as the body spins.
    """
    world = _spinning(build)
    residuals, scale = [], 0.0
    for _ in range(64):
        mass, bias = world.robot.mass_matrix(), world.robot.bias_forces()
        before = world.robot.generalized_velocity()
        world.step(1)
        acceleration = (world.robot.generalized_velocity() - before) / world.timestep
        residuals.append((mass @ acceleration)[:6] + bias[:6])
        scale = max(scale, float(np.abs(bias[:6]).max()))
    residual = np.mean(residuals, axis=0)
    require(scale > 1e-4, f"the test motion is too slow to check the bias forces ({scale:.3g})")
    require(
        float(np.abs(residual).max()) < 0.05 * scale,
        f"the body's rows of B v_dot + C v average {residual.round(6).tolist()}, want 0 (|C v| up to {scale:.3g})",
    )


def aperture_open_and_closed_on_nothing(build: Build) -> None:
    """The aperture reads open, then below a tenth of the object's width once closed on nothing."""
    world = build(Layout())
    world.gripper.open()
    _ticks(world, 90)
    require(world.gripper.aperture() >= 0.95, f"an open gripper reads {world.gripper.aperture():.3f} (want >= 0.95)")
    require(not world.gripper.object_detected(), "the palm sensor sees an object where there is none")
    world.gripper.close()
    _ticks(world, 90)
    # Nothing stops the fingers: they close to a small fraction of what the object would leave.
    most = 0.1 * _aperture_on_object(world.spec)
    aperture = world.gripper.aperture()
    require(aperture < most, f"closed on nothing the aperture reads {aperture:.3f} (want < {most:.3f})")
    require(world.gripper.finger_speed() < 1e-3, "the fingers still move after closing")
    require(world.holder() is Holder.NONE, f"the holder reads {world.holder().value} with nothing gripped")


def aperture_is_the_objects_width_on_the_object(build: Build) -> None:
    """Closed on the object the aperture reads its width (10 %), the palm sensor sees it, the robot holds it."""
    world = build(_object_in_gripper(SceneSpec()))
    world.gripper.open()
    _ticks(world, 90)
    require(world.gripper.object_detected(), "the palm sensor does not see the object between the fingers")
    world.gripper.close()
    _ticks(world, 90)
    # The fingers stop on the object's sides; soft contacts may let them sink in a little.
    expected, aperture = _aperture_on_object(world.spec), world.gripper.aperture()
    require(
        abs(aperture - expected) < 0.1 * expected,
        f"closed on the object the aperture reads {aperture:.3f}, its width gives {expected:.3f}",
    )
    require(world.holder() is Holder.ROBOT, f"the holder reads {world.holder().value}, want robot")


def gripper_holds_in_flight(build: Build) -> None:
    """A gripped object flies with the robot."""
    world = build(_object_in_gripper(SceneSpec()))
    world.gripper.open()
    _ticks(world, 90)
    world.gripper.close()
    _ticks(world, 90)
    offset = world.object_pose().position - world.robot.ee_pose().position
    world.robot.apply_base_wrench(np.array([0.8, 0.3, 0.0]), np.zeros(3))
    _ticks(world, 60)
    moved = float(np.linalg.norm(world.object_pose().position - world.robot.ee_pose().position - offset))
    require(world.robot.base_twist().speed > 0.05, "the push did not move the robot")
    require(moved < 0.003, f"the gripped object shifted {moved * 1000:.1f} mm in the gripper during flight")
    require(world.holder() is Holder.ROBOT, f"the holder reads {world.holder().value} in flight, want robot")


def hand_grasps_carries_and_releases(build: Build) -> None:
    """The hand holds and carries the object; released, the object keeps its velocity and drifts on."""
    world = build(_hand_holding(SceneSpec()))
    _ticks(world, 10)
    require(world.holder() is Holder.HUMAN, f"a closed hand around the object reads {world.holder().value}")
    offset = world.object_pose().position - world.hand.pose().position
    # Along the pads' height, so that the released object slides out of the open hand unhindered.
    velocity = np.array([0.0, 0.0, 0.15])
    start = world.time

    def move(closure: float, ticks: int) -> None:
        for _ in range(ticks):
            target = Pose(HAND_REST.position + velocity * (world.time - start), HAND_REST.quaternion)
            world.hand.command(HandCommand(world.time, target, closure))
            _ticks(world)

    move(1.0, 60)
    carried = float(np.linalg.norm(world.object_pose().position - world.hand.pose().position - offset))
    require(carried < 0.005, f"the carried object shifted {carried * 1000:.1f} mm in the hand")
    require(world.holder() is Holder.HUMAN, "the hand lost the object while carrying it")
    held = world.object_twist().linear
    require(float(np.linalg.norm(held - velocity)) < 0.02, f"the carried object moves at {held.round(3).tolist()}")
    move(0.0, 30)
    require(world.holder() is Holder.NONE, f"after opening the holder reads {world.holder().value}")
    released = world.object_twist().linear
    require(
        float(np.linalg.norm(released - held)) < 0.01,
        f"released at {released.round(4).tolist()} m/s, it moved at {held.round(4).tolist()} m/s in the hand",
    )
    world.hand.command(HandCommand(world.time, world.hand.pose(), 0.0))
    drift_start, drift_time = world.object_pose().position, world.time
    _ticks(world, 60)
    drifted = (world.object_pose().position - drift_start) / (world.time - drift_time)
    require(
        float(np.linalg.norm(drifted - released)) < 2e-3,
        f"the released object drifted at {drifted.round(4).tolist()} m/s, not its {released.round(4).tolist()}",
    )


def hand_force_is_limited(build: Build) -> None:
    """The person cannot pull harder than the arm's force limit."""
    world = build(_hand_holding(SceneSpec()))
    far = Pose(HAND_REST.position + np.array([1.0, 0.0, 0.0]), HAND_REST.quaternion)
    limit = world.spec.hand.max_force
    for _ in range(20):
        world.hand.command(HandCommand(world.time, far, 1.0))
        _ticks(world)
        force = float(np.abs(world.hand.force()).max())
        require(force <= limit + 1e-6, f"the arm pulled with {force:.1f} N, its limit is {limit} N")


def impedance_settles_at_force_over_stiffness(build: Build) -> None:
    """Under impedance control a constant 5 N on the end-effector displaces it by f / k_D, within 5 %."""
    for behavior in (STIFF, SOFT):
        world = build(Layout())
        robot = Robot(world.robot)
        robot.impedance_on(behavior.gains(operational_inertia(world.robot)))
        setpoint = world.robot.ee_pose().position.copy()
        world.robot.apply_ee_disturbance(np.array([5.0, 0.0, 0.0]), np.zeros(3))
        for _ in range(500):
            robot.tick(world.time)
            world.step(TICK)
        displacement = world.robot.ee_pose().position - setpoint
        expected = 5.0 / behavior.stiffness[0, 0]
        require(
            abs(displacement[0] - expected) < 0.05 * expected,
            f"{behavior.name} gains: steady displacement {displacement[0] * 1000:.2f} mm, f / k_D = "
            f"{expected * 1000:.2f} mm",
        )
        require(
            float(np.abs(displacement[1:]).max()) < 0.02 * expected,
            f"{behavior.name} gains: the other axes moved {np.abs(displacement[1:]).max() * 1000:.2f} mm",
        )


def same_commands_same_trajectory(build: Build) -> None:
    """The same commands from the same scene give the same trajectory, to the last bit."""

    def trajectory() -> list[list[float]]:
        world = build(_object_in_gripper(SceneSpec()))
        states = []
        for tick in range(120):
            if tick == 10:
                world.gripper.open()
            if tick == 70:
                world.gripper.close()
            world.robot.apply_base_wrench(np.array([0.2 * np.sin(tick / 9.0), 0.1, 0.0]), np.array([0.0, 0.0, 0.01]))
            world.step(TICK)
            states.append([*world.robot.ee_pose().to_list(), *world.object_pose().to_list(), world.gripper.aperture()])
        return states

    require(trajectory() == trajectory(), "two runs of the same commands differ")


def instability_is_reported(build: Build) -> None:
    """A blow-up is reported by ``instability``, not hidden."""
    world = build(Layout())
    world.robot.apply_base_wrench(np.array([1e12, 0.0, 0.0]), np.zeros(3))
    _ticks(world, 5)
    require(world.instability() is not None, "a 1e12 N push went unreported")


def _partner_facing_the_gripper(spec: SceneSpec) -> Layout:
    """The object in the first robot's open fingers, its far end between a partner robot's, facing the first."""
    held = _object_in_gripper(spec)
    far = held.object.position + np.array([spec.object.grasp_offset, 0.0, 0.0])
    partner = Pose.of(far + np.array([spec.robot.ee_offset[0], 0.0, 0.0]), facing(np.pi))
    return Layout(object=held.object, partners=(partner,))


def partner_robot_takes_the_object(build: Build) -> None:
    """A second free flyer's gripper grips the object's far end, and holds it alone once the first lets go."""
    world = build(_partner_facing_the_gripper(SceneSpec()))
    require(len(world.partners) == 1, f"the scene has {len(world.partners)} partner robots, want 1")
    partner = world.partners[0]
    world.gripper.open()
    partner.gripper.open()
    _ticks(world, 90)
    require(partner.gripper.object_detected(), "the partner's palm sensor does not see the object's far end")
    world.gripper.close()
    partner.gripper.close()
    _ticks(world, 90)
    both = world.holding()
    require(both == {"robot", partner.name}, f"both grippers closed, the object is held by {sorted(both)}")
    world.gripper.open()
    _ticks(world, 90)
    alone = world.holding()
    require(alone == {partner.name}, f"the first robot opened, the object is held by {sorted(alone)}")
    require(world.holder() is Holder.ROBOT, f"the holder reads {world.holder().value}, want robot")
    partner.robot.apply_base_wrench(np.array([0.8, 0.0, 0.0]), np.zeros(3))
    _ticks(world, 60)
    apart = float(np.linalg.norm(world.object_pose().position - partner.robot.ee_pose().position))
    require(partner.robot.base_twist().speed > 0.05, "the push did not move the partner robot")
    require(world.robot.base_twist().speed < 0.01, "pushing the partner moved the first robot")
    # A held object's centre stays its grasp offset from the grasper's end-effector (1 cm allowed).
    reach = world.spec.object.grasp_offset + 0.01
    require(apart < reach, f"the object did not fly with the partner ({apart:.3f} m from its gripper)")


def layout_is_respected(build: Build) -> None:
    """The object starts where the layout puts it."""
    world = build(Layout(object=Pose.of((0.6, 0.2, -0.1))))
    require(
        bool(np.allclose(world.object_pose().position, (0.6, 0.2, -0.1))), "the object is not where the layout says"
    )


CHECKS: dict[str, Callable[[Build], None]] = {
    check.__name__: check
    for check in (
        no_drift_without_force,
        momentum_conserved,
        wrench_gives_predicted_acceleration,
        mass_matrix_is_physical,
        jacobian_gives_end_effector_velocity,
        jacobian_matches_finite_differences,
        bias_forces_match_free_motion,
        aperture_open_and_closed_on_nothing,
        aperture_is_the_objects_width_on_the_object,
        gripper_holds_in_flight,
        hand_grasps_carries_and_releases,
        hand_force_is_limited,
        impedance_settles_at_force_over_stiffness,
        same_commands_same_trajectory,
        instability_is_reported,
        layout_is_respected,
        partner_robot_takes_the_object,
    )
}
"""Every check by name, in the order they are run."""


@dataclass(frozen=True)
class CheckResult:
    """The outcome of one check on one backend."""

    name: str
    passed: bool
    detail: str


def run_check(backend: str, name: str) -> CheckResult:
    """Run one check on ``backend``; any exception is reported as a failure with its message."""
    built: list[World] = []

    def build(layout: Layout) -> World:
        world = make_world(backend, SceneSpec(layout=layout))
        built.append(world)
        return world

    try:
        CHECKS[name](build)
    except ConformanceError as failure:
        return CheckResult(name, False, str(failure))
    except Exception as error:
        where = traceback.extract_tb(error.__traceback__)[-1]
        return CheckResult(name, False, f"{type(error).__name__}: {error} (at {where.filename}:{where.lineno})")
    finally:
        for world in built:
            world.close()
    return CheckResult(name, True, (CHECKS[name].__doc__ or name).strip().splitlines()[0])


def run_conformance(backend: str, names: Sequence[str] | None = None) -> list[CheckResult]:
    """Run the named checks (all by default) on ``backend``."""
    return [run_check(backend, name) for name in (names or list(CHECKS))]
