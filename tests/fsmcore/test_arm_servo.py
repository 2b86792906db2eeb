"""The perching arm's position servo (``fsmcore.control.arm``) and its scene description, without an engine.

The servo is run on the exact motion of a joint of inertia ``I`` under the torque
it holds over each 16 ms control period (Astrobee's 62.5 Hz): it must arrive,
never turn faster than its set-point travels, and so stay under Astrobee's
0.12 rad/s limit.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcore.control.arm import SETTLED_ANGLE, ArmServo
from fsmcore.control.rate import ASTROBEE_CONTROL_RATE
from fsmcore.engine.scene import ASTROBEE_JOINT_SPEED, FreeFlyerSpec, PerchingArm
from fsmcore.errors import ConfigError

PERIOD = 1.0 / ASTROBEE_CONTROL_RATE


def _drive(servo: ArmServo, inertia: np.ndarray, angles: np.ndarray, seconds: float) -> tuple[np.ndarray, float, bool]:
    """Run the sampled servo on ``I q_ddot = tau`` (exact within a period); the end angles, peak rate, arrived."""
    rates = np.zeros_like(angles)
    peak = 0.0
    for tick in range(int(seconds / PERIOD)):
        now = tick * PERIOD
        if servo.arrived(now, angles, rates):
            return angles, peak, True
        acceleration = servo.torques(now, angles, rates) / inertia
        # The held torque over a period, split in fine steps to see the peak rate inside it.
        for _ in range(4):
            h = PERIOD / 4
            angles = angles + h * rates + 0.5 * h * h * acceleration
            rates = rates + h * acceleration
            peak = max(peak, float(np.abs(rates).max()))
    return angles, peak, False


@settings(max_examples=8, deadline=None)
@given(
    start=st.tuples(st.floats(-2.0, 1.5), st.floats(-1.5, 1.5)),
    goal=st.tuples(st.floats(-2.0, 1.5), st.floats(-1.5, 1.5)),
    inertia=st.tuples(st.floats(0.005, 0.05), st.floats(0.005, 0.05)),
)
def test_servo_arrives_without_exceeding_its_speed(
    start: tuple[float, float], goal: tuple[float, float], inertia: tuple[float, float]
) -> None:
    arm = PerchingArm()
    servo = ArmServo(np.array(start), np.array(goal), arm.servo_speed, np.array(inertia), arm.servo_bandwidth, 0.0)
    seconds = float(np.abs(np.subtract(goal, start)).max()) / arm.servo_speed + 5.0
    angles, peak, arrived = _drive(servo, np.array(inertia), np.array(start), seconds)
    assert arrived
    assert np.all(np.abs(angles - np.array(goal)) <= SETTLED_ANGLE)
    assert peak <= arm.servo_speed * 1.001 < ASTROBEE_JOINT_SPEED


def test_setpoint_travels_at_speed_and_stops_at_the_goal() -> None:
    servo = ArmServo(np.array([1.5708, 0.0]), np.array([0.0, 0.2]), 0.1, np.array([0.01, 0.01]), 8.0, 2.0)
    assert np.allclose(servo.setpoint(1.0), [1.5708, 0.0])
    assert np.allclose(servo.setpoint(3.0), [1.4708, 0.1])
    assert np.allclose(servo.setpoint(5.0), [1.2708, 0.2])
    assert np.allclose(servo.setpoint(100.0), [0.0, 0.2])
    assert np.allclose(servo.torques(100.0, np.array([0.0, 0.2]), np.zeros(2)), 0.0)


def test_a_servo_faster_than_its_set_point_overshoots_the_limit() -> None:
    """The same servo with damping on the error rate (not on the rate alone) overshoots a ramp: why it is not used."""
    inertia, bandwidth, speed = 0.02, 8.0, 0.108
    angle = rate = 0.0
    peak = 0.0
    h = PERIOD / 4
    for step in range(int(3.0 / h)):
        now = step * h
        torque = inertia * bandwidth**2 * (speed * now - angle) + 2 * inertia * bandwidth * (speed - rate)
        rate += h * torque / inertia
        angle += h * rate
        peak = max(peak, rate)
    assert peak > ASTROBEE_JOINT_SPEED


def test_perching_arm_refuses_a_servo_faster_than_the_joints() -> None:
    with pytest.raises(ConfigError, match="servo_speed"):
        PerchingArm(servo_speed=0.2)


def test_stowed_pose_outside_the_joint_ranges_is_refused() -> None:
    with pytest.raises(ConfigError, match="stowed"):
        FreeFlyerSpec(perching=PerchingArm(stowed=(2.0, 0.0)))


def test_deployed_end_effector_sits_aft_of_the_body() -> None:
    paper, astrobee = FreeFlyerSpec(), FreeFlyerSpec(perching=PerchingArm())
    assert paper.ee_offset[0] > 0.5 * paper.base_size
    assert astrobee.ee_offset[0] < -0.5 * astrobee.base_size - astrobee.perching.mount_standoff  # type: ignore[union-attr]
    assert np.isclose(astrobee.ee_offset[0] + paper.ee_offset[0], -astrobee.perching.mount_standoff)  # type: ignore[union-attr]
