"""What every physics backend must get right, checked on the real engine.

Each test builds a scene through the registry, drives it only through
``fsmcore.interfaces`` and checks a physical fact: conservation of momentum in
zero gravity, Newton's second law against the engine's own mass matrix,
apertures read from the finger joints, grasps that hold and release, the
impedance law's steady state and the Jacobian against measured motion.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from fsmcore.controllers.impedance import ImpedanceBehavior, operational_inertia
from fsmcore.episode import Thresholds
from fsmcore.geometry import IDENTITY_QUAT, Pose
from fsmcore.interfaces import HandCommand, Holder, World
from fsmcore.registry import make_world
from fsmcore.robot import Robot
from fsmcore.scene import Layout, SceneSpec
from handover_tasks.behaviors import COMPLIANT, RIGID
from handover_tasks.tasks import HAND_REST, object_in_hand

BACKENDS = ["mujoco", "pybullet"]
TICK = 16
BETA = Thresholds().beta


@pytest.fixture(params=BACKENDS)
def backend(request: pytest.FixtureRequest) -> str:
    return str(request.param)


def _build(backend: str, layout: Layout | None = None) -> World:
    return make_world(backend, SceneSpec(layout=layout or Layout()))


@pytest.fixture
def world(backend: str) -> Iterator[World]:
    built = _build(backend)
    yield built
    built.close()


def _object_in_gripper(spec: SceneSpec) -> Layout:
    """The object's near end centred between the open fingers of a robot at the origin."""
    ee = spec.robot.ee_offset
    return Layout(object=Pose.of(ee + np.array([spec.object.grasp_offset, 0.0, 0.0])))


def _tick(world: World, count: int = 1) -> None:
    for _ in range(count):
        world.step(TICK)


def test_free_flyer_neither_drifts_nor_spins_without_force(world: World) -> None:
    start = world.robot.base_pose()
    _tick(world, 125)
    end = world.robot.base_pose()
    assert np.linalg.norm(end.position - start.position) < 1e-9
    assert end.angle_to(start) < 1e-9
    assert world.robot.base_twist().speed < 1e-9


def test_momentum_is_conserved_after_a_push(world: World) -> None:
    world.robot.apply_base_wrench(np.array([0.5, -0.2, 0.1]), np.zeros(3))
    _tick(world, 10)
    world.robot.apply_base_wrench(np.zeros(3), np.zeros(3))
    _tick(world)
    momentum = world.robot.mass_matrix() @ world.robot.generalized_velocity()
    _tick(world, 60)
    later = world.robot.mass_matrix() @ world.robot.generalized_velocity()
    # The fingers' own joints are outside v: their servo wobble trades a little momentum with the body.
    assert np.linalg.norm(later[:3] - momentum[:3]) < 1e-4 * np.linalg.norm(momentum[:3])
    assert np.linalg.norm(later[3:6] - momentum[3:6]) < 1e-4 * np.linalg.norm(momentum[:3])


@pytest.mark.parametrize(
    ("force", "torque"),
    [
        ((1.0, 0.0, 0.0), (0, 0, 0)),
        ((0, 0.4, -0.3), (0, 0, 0)),
        ((0, 0, 0), (0.0, 0.0, 0.05)),
        ((0, 0, 0), (0.03, 0.0, 0.0)),
    ],
)
def test_a_known_wrench_gives_the_acceleration_the_mass_matrix_predicts(
    world: World, force: tuple[float, ...], torque: tuple[float, ...]
) -> None:
    wrench = np.array([*force, *torque])
    predicted = np.linalg.solve(world.robot.mass_matrix()[:6, :6], wrench)
    before = world.robot.generalized_velocity()[:6].copy()
    world.robot.apply_base_wrench(wrench[:3], wrench[3:])
    _tick(world, 5)
    measured = (world.robot.generalized_velocity()[:6] - before) / (5 * TICK * world.timestep)
    active = np.abs(predicted) > 0.05 * np.abs(predicted).max()
    assert np.allclose(measured[active], predicted[active], rtol=0.02)


def test_mass_matrix_is_symmetric_positive_definite(world: World) -> None:
    mass = world.robot.mass_matrix()
    assert np.allclose(mass, mass.T)
    assert np.linalg.eigvalsh(mass).min() > 0.0
    assert mass[0, 0] == pytest.approx(world.spec.robot.total_mass, rel=1e-6)


def test_jacobian_maps_generalized_velocity_to_measured_end_effector_velocity(world: World) -> None:
    world.robot.apply_base_wrench(np.array([0.3, -0.2, 0.25]), np.array([0.02, -0.03, 0.04]))
    _tick(world, 40)
    predicted = world.robot.jacobian() @ world.robot.generalized_velocity()
    measured = world.robot.ee_twist().as_vector()
    assert np.linalg.norm(measured) > 0.01
    assert np.allclose(predicted, measured, atol=1e-6)


def test_jacobian_agrees_with_finite_differences_of_the_motion(world: World) -> None:
    world.robot.apply_base_wrench(np.zeros(3), np.array([0.0, 0.0, 0.05]))
    _tick(world, 30)
    world.robot.apply_base_wrench(np.zeros(3), np.zeros(3))
    before = world.robot.ee_pose()
    velocity = world.robot.jacobian() @ world.robot.generalized_velocity()
    world.step(1)
    after = world.robot.ee_pose()
    measured = (after.position - before.position) / world.timestep
    assert np.allclose(measured, velocity[:3], rtol=1e-2, atol=1e-6)


def test_aperture_reads_open_and_closed_on_nothing(world: World) -> None:
    world.gripper.open()
    _tick(world, 90)
    assert world.gripper.aperture() >= 0.95
    world.gripper.close()
    _tick(world, 90)
    assert world.gripper.aperture() < BETA
    assert world.gripper.finger_speed() < 1e-3
    assert world.holder() is Holder.NONE


def test_aperture_reads_above_beta_when_closed_on_the_object(backend: str) -> None:
    spec = SceneSpec()
    world = _build(backend, _object_in_gripper(spec))
    world.gripper.open()
    _tick(world, 90)
    assert world.gripper.object_detected()
    world.gripper.close()
    _tick(world, 90)
    assert world.gripper.aperture() > BETA
    assert world.holder() is Holder.ROBOT


def test_gripper_holds_the_object_while_the_robot_flies(backend: str) -> None:
    spec = SceneSpec()
    world = _build(backend, _object_in_gripper(spec))
    world.gripper.open()
    _tick(world, 90)
    world.gripper.close()
    _tick(world, 90)
    offset = world.object_pose().position - world.robot.ee_pose().position
    world.robot.apply_base_wrench(np.array([0.8, 0.3, 0.0]), np.zeros(3))
    _tick(world, 60)
    moved = world.object_pose().position - world.robot.ee_pose().position
    assert world.robot.base_twist().speed > 0.05
    assert np.linalg.norm(moved - offset) < 0.003
    assert world.holder() is Holder.ROBOT


def _hand_holding(backend: str) -> World:
    spec = SceneSpec()
    return _build(
        backend, Layout(object=object_in_hand(HAND_REST, spec.object), hand=HAND_REST, hand_holds_object=True)
    )


def test_hand_grasps_carries_and_releases_with_momentum(backend: str) -> None:
    world = _hand_holding(backend)
    _tick(world, 10)
    assert world.holder() is Holder.HUMAN
    offset = world.object_pose().position - world.hand.pose().position
    # Along the pads' height, so that the released object slides out of the open hand unhindered.
    velocity = np.array([0.0, 0.0, 0.15])
    start = world.time

    def move(closure: float, ticks: int) -> None:
        for _ in range(ticks):
            target = Pose(HAND_REST.position + velocity * (world.time - start), HAND_REST.quaternion)
            world.hand.command(HandCommand(world.time, target, closure))
            _tick(world)

    move(1.0, 60)
    carried = world.object_pose().position - world.hand.pose().position
    assert np.linalg.norm(carried - offset) < 0.005
    assert world.holder() is Holder.HUMAN
    move(0.0, 30)
    assert world.holder() is Holder.NONE
    released = world.object_twist().linear
    assert np.allclose(released, velocity, atol=0.01)
    world.hand.command(HandCommand(world.time, world.hand.pose(), 0.0))
    drift_start, drift_time = world.object_pose().position, world.time
    _tick(world, 60)
    drifted = (world.object_pose().position - drift_start) / (world.time - drift_time)
    assert np.allclose(drifted, released, atol=2e-3)


def test_the_person_cannot_pull_harder_than_the_arm_limit(backend: str) -> None:
    world = _hand_holding(backend)
    far = Pose(HAND_REST.position + np.array([1.0, 0.0, 0.0]), HAND_REST.quaternion)
    for _ in range(20):
        world.hand.command(HandCommand(world.time, far, 1.0))
        _tick(world)
        assert np.abs(world.hand.force()).max() <= world.spec.hand.max_force + 1e-6


@pytest.mark.parametrize("behavior", [RIGID, COMPLIANT], ids=["rigid", "compliant"])
def test_impedance_steady_displacement_is_force_over_stiffness(world: World, behavior: ImpedanceBehavior) -> None:
    robot = Robot(world.robot)
    robot.impedance_on(behavior.gains(operational_inertia(world.robot)))
    setpoint = world.robot.ee_pose().position.copy()
    force = np.array([5.0, 0.0, 0.0])
    world.robot.apply_ee_disturbance(force, np.zeros(3))
    for _ in range(int(8.0 * 62.5)):
        robot.tick(world.time)
        world.step(TICK)
    displacement = world.robot.ee_pose().position - setpoint
    expected = force[0] / behavior.stiffness[0, 0]
    assert displacement[0] == pytest.approx(expected, rel=0.05)
    assert np.abs(displacement[1:]).max() < 0.02 * expected


def test_an_unstable_simulation_is_reported_not_hidden(world: World) -> None:
    world.robot.apply_base_wrench(np.array([1e12, 0.0, 0.0]), np.zeros(3))
    _tick(world, 5)
    assert world.instability() is not None


def test_object_starts_where_the_layout_says(backend: str) -> None:
    layout = Layout(object=Pose.of((0.6, 0.2, -0.1), IDENTITY_QUAT))
    world = _build(backend, layout)
    assert np.allclose(world.object_pose().position, (0.6, 0.2, -0.1))
