"""The saturation-aware impedance law: a behavior's share of the thrust, its wrench kept in direction (no engine)."""

from __future__ import annotations

import numpy as np
import pytest

from fsmcore.control.impedance import (
    COMPLIANT_STIFFNESS,
    RIGID_STIFFNESS,
    ImpedanceBehavior,
    ImpedanceGains,
    diagonal_stiffness,
    operational_inertia,
)
from fsmcore.control.propulsion import SATURATION_TOLERANCE, AstrobeePropulsion, IdealPropulsion
from fsmcore.control.robot import Robot
from fsmcore.control.thrust_share import share_of, shared_scale
from fsmcore.errors import ConfigError
from fsmcore.geometry import Pose, quat_to_mat
from tests.doubles import ScriptedWorld

ROTATIONS = [np.eye(3), quat_to_mat(np.array([0.9, 0.1, -0.3, 0.2]) / np.linalg.norm([0.9, 0.1, -0.3, 0.2]))]


def _made(propulsion: AstrobeePropulsion, wrench: np.ndarray, rotation: np.ndarray) -> bool:
    return not propulsion.produce(wrench[:3], wrench[3:], rotation).saturated


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("rotation", ROTATIONS)
def test_the_largest_scale_is_made_and_a_little_more_is_not(seed: int, rotation: np.ndarray) -> None:
    propulsion = AstrobeePropulsion()
    direction = np.random.default_rng(seed).normal(size=6) * np.array([1.0, 1.0, 1.0, 0.1, 0.1, 0.1])
    wrench = 5.0 * direction / np.linalg.norm(direction[:3])  # 5 N: beyond reach on any axis
    scale = propulsion.largest_scale(wrench[:3], wrench[3:], rotation, up_to=1.0)
    assert 0.0 < scale < 1.0
    produced = propulsion.produce(scale * wrench[:3], scale * wrench[3:], rotation)
    assert not produced.saturated
    np.testing.assert_allclose(produced.world, scale * wrench, atol=2 * SATURATION_TOLERANCE)
    assert not _made(propulsion, 1.01 * scale * wrench, rotation)


def test_a_command_within_reach_is_left_as_it_is() -> None:
    propulsion = AstrobeePropulsion()
    force, torque = np.array([0.05, -0.02, 0.01]), np.array([0.001, 0.0, -0.002])
    assert propulsion.largest_scale(force, torque, np.eye(3), up_to=1.0) == 1.0
    assert shared_scale(propulsion, force, torque, np.eye(3), 1.0) == 1.0
    assert shared_scale(IdealPropulsion(), 1e3 * force, torque, np.eye(3), 0.1) == 1.0


def test_a_share_gives_that_share_of_the_most_the_nozzles_make_along_the_command() -> None:
    propulsion = AstrobeePropulsion()
    force, torque = np.array([-4.0, 1.0, 0.5]), np.array([0.02, -0.01, 0.0])
    most = propulsion.largest_scale(force, torque, np.eye(3), up_to=1.0)
    assert shared_scale(propulsion, force, torque, np.eye(3), 0.1) == pytest.approx(0.1 * most, rel=1e-3)
    assert shared_scale(propulsion, force, torque, np.eye(3), 1.0) == pytest.approx(most)


def test_the_share_follows_the_stiffness_up_to_the_rigid_behaviors() -> None:
    assert share_of(RIGID_STIFFNESS[0]) == 1.0
    assert share_of(COMPLIANT_STIFFNESS[0]) == pytest.approx(COMPLIANT_STIFFNESS[0] / RIGID_STIFFNESS[0])
    assert share_of(4 * RIGID_STIFFNESS[0]) == 1.0


@pytest.mark.parametrize("share", [0.0, -0.5, 1.5, float("nan")])
def test_a_share_outside_zero_to_one_is_refused(share: float) -> None:
    with pytest.raises(ConfigError, match="thrust share"):
        ImpedanceGains(np.eye(6), np.eye(6), share)
    with pytest.raises(ConfigError, match="thrust share"):
        ImpedanceBehavior("soft", np.eye(6), thrust_share=share)


def _push_back(stiffness: tuple[float, float], share: float | None) -> tuple[np.ndarray, np.ndarray, bool]:
    """Impedance control 0.2 m from its set-point on Astrobee's nozzles: the law's wrench, the produced, saturated."""
    world = ScriptedWorld()
    robot = Robot(world.robot, propulsion=AstrobeePropulsion())
    behavior = ImpedanceBehavior("b", diagonal_stiffness(*stiffness), thrust_share=share)
    setpoint = Pose(world.robot.ee_pose().position + np.array([0.2, 0.05, 0.0]))
    robot.impedance_on(behavior.gains(operational_inertia(world.robot)), setpoint)
    robot.tick(0.0)
    assert robot.last_impedance is not None
    return robot.last_impedance.wrench, robot.last_thrust.world, robot.last_thrust.saturated


def test_under_the_law_the_compliant_robot_pushes_back_a_tenth_as_hard_as_the_rigid_one() -> None:
    rigid_law, rigid, rigid_saturated = _push_back(RIGID_STIFFNESS, share_of(RIGID_STIFFNESS[0]))
    compliant_law, compliant, compliant_saturated = _push_back(COMPLIANT_STIFFNESS, share_of(COMPLIANT_STIFFNESS[0]))
    assert not rigid_saturated
    assert not compliant_saturated
    for law, produced in ((rigid_law, rigid), (compliant_law, compliant)):  # the law's direction kept
        cosine = law @ produced / (np.linalg.norm(law) * np.linalg.norm(produced))
        assert cosine == pytest.approx(1.0, abs=1e-6)
    assert np.linalg.norm(compliant[:3]) < 0.15 * np.linalg.norm(rigid[:3])


def test_without_the_law_both_behaviors_push_at_the_nozzles_most() -> None:
    _, rigid, rigid_saturated = _push_back(RIGID_STIFFNESS, None)
    _, compliant, compliant_saturated = _push_back(COMPLIANT_STIFFNESS, None)
    assert rigid_saturated
    assert compliant_saturated
    assert np.linalg.norm(compliant[:3]) > 0.9 * np.linalg.norm(rigid[:3])
