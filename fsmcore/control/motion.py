"""Free-flight motion outside the transfer: straight-line trajectories and their tracking.

A move goes through one or more poses of the body. Each leg is a straight line
with a trapezoidal speed profile (a triangle when the leg is short), limited in
linear and angular speed and acceleration; translation and rotation share one
timing so that both arrive together. A move may be given in a frame that moves
(a drifting object's, ``FrameReading``): its legs are straight lines in that
frame, and ``carried`` adds the frame's motion to their reference, so the robot
matches the frame's velocity as it closes in. The tracker turns the reference
into a body wrench with a feed-forward on the reference acceleration and a
critically damped correction.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from fsmcore.checks import require_positive_finite
from fsmcore.geometry import (
    Pose,
    Twist,
    Vector,
    cross,
    norm,
    normalize_quat,
    orientation_error,
    quat_from_axis_angle,
    quat_mul,
    times,
    transposed_times,
)


@dataclass(frozen=True)
class MotionLimits:
    """Speed and acceleration limits of free flight.

    Defaults are Astrobee's nominal flight mode (``astrobee/config/mobility``):
    0.20 m/s, 0.0175 m/s^2, 0.1745 rad/s, 0.1745 rad/s^2.
    """

    speed: float = 0.20
    acceleration: float = 0.0175
    angular_speed: float = 0.1745
    angular_acceleration: float = 0.1745

    def __post_init__(self) -> None:
        for name in ("speed", "acceleration", "angular_speed", "angular_acceleration"):
            require_positive_finite(getattr(self, name), f"MotionLimits.{name}")

    def following(self, drift: float, spin: float) -> MotionLimits | None:
        """The limits of a move relative to a frame drifting at ``drift`` m/s and turning at ``spin`` rad/s.

        What the frame's own motion leaves of the speed limits, so that the move seen from the
        world keeps within these; None when the frame moves faster than ``FOLLOW_SHARE`` of a
        limit, too fast for the robot to close in on it.
        """
        if drift > FOLLOW_SHARE * self.speed or spin > FOLLOW_SHARE * self.angular_speed:
            return None
        return replace(self, speed=self.speed - drift, angular_speed=self.angular_speed - spin)


FOLLOW_SHARE = 0.5
"""A moving frame the robot follows may take at most this share of each speed limit; the rest closes in."""


def _profile_duration(distance: float, speed: float, acceleration: float) -> float:
    """Shortest time over ``distance`` from rest to rest under the limits."""
    if distance <= 0.0:
        return 0.0
    ramp = speed / acceleration
    if acceleration * ramp * ramp >= distance:
        return 2.0 * math.sqrt(distance / acceleration)
    return distance / speed + ramp


@dataclass(frozen=True)
class _Profile:
    """A rest-to-rest trapezoid of the path fraction ``s`` in [0, 1] over ``duration``."""

    duration: float
    ramp: float

    @staticmethod
    def fitting(duration: float, ramp_fraction: float) -> _Profile:
        return _Profile(duration, ramp_fraction * duration)

    def sample(self, t: float) -> tuple[float, float, float]:
        """Path fraction, its rate and its second derivative at ``t``."""
        total, ramp = self.duration, self.ramp
        if total <= 0.0:
            return 1.0, 0.0, 0.0
        peak = 1.0 / (total - ramp)
        accel = peak / ramp
        if t <= 0.0:
            return 0.0, 0.0, 0.0
        if t >= total:
            return 1.0, 0.0, 0.0
        if t < ramp:
            return 0.5 * accel * t * t, accel * t, accel
        if t <= total - ramp:
            return 0.5 * accel * ramp * ramp + peak * (t - ramp), peak, 0.0
        left = total - t
        return 1.0 - 0.5 * accel * left * left, accel * left, -accel


@dataclass(frozen=True)
class Reference:
    """Where the body should be at one instant, and how it should be moving."""

    pose: Pose
    twist: Twist
    linear_acceleration: Vector
    angular_acceleration: Vector

    @classmethod
    def at_rest(cls, pose: Pose) -> Reference:
        """Holding ``pose``: no velocity, no acceleration."""
        return cls(pose, Twist(), np.zeros(3), np.zeros(3))


FrameReading = Callable[[], tuple[Pose, Twist]]
"""The current pose of a frame that moves and its twist (world frame; the linear velocity of its origin)."""


def carried(reference: Reference, frame: Pose, motion: Twist) -> Reference:
    """``reference``, given in ``frame``, seen from the world while the frame moves with ``motion``.

    The frame's acceleration is taken as zero (a free-floating object between contacts), and so
    are the centripetal and Coriolis terms of its turn (the robot follows only slow turns).
    """
    rotation = frame.rotation
    arm = rotation @ reference.pose.position
    linear = motion.linear + cross(motion.angular, arm) + rotation @ reference.twist.linear
    return Reference(
        frame.compose(reference.pose),
        Twist(linear, motion.angular + rotation @ reference.twist.angular),
        rotation @ reference.linear_acceleration,
        rotation @ reference.angular_acceleration,
    )


class StraightLine:
    """One leg of a move: from a start pose to a goal pose of the body."""

    def __init__(self, start: Pose, goal: Pose, limits: MotionLimits, start_time: float) -> None:
        self.start = start
        self.goal = goal
        self.start_time = start_time
        self._delta = goal.position - start.position
        self._rotation = orientation_error(goal.quaternion, start.quaternion)
        distance = norm(self._delta)
        angle = norm(self._rotation)
        self._angle = angle
        self._axis = self._rotation / angle if angle > 1e-12 else np.array([0.0, 0.0, 1.0])
        linear = _profile_duration(distance, limits.speed, limits.acceleration)
        angular = _profile_duration(angle, limits.angular_speed, limits.angular_acceleration)
        if linear >= angular:
            ramp = min(0.5, (limits.speed / limits.acceleration) / linear) if linear > 0 else 0.5
        else:
            ramp = min(0.5, (limits.angular_speed / limits.angular_acceleration) / angular)
        self._profile = _Profile.fitting(max(linear, angular), ramp)

    @property
    def end_time(self) -> float:
        """Simulated time at which the reference reaches the goal."""
        return self.start_time + self._profile.duration

    def reference(self, now: float) -> Reference:
        """The reference at simulated time ``now``."""
        s, s_dot, s_ddot = self._profile.sample(now - self.start_time)
        turn = quat_from_axis_angle(self._axis, s * self._angle)
        # On floats, each array made once: the same products as on arrays, without numpy's cost per operation.
        delta, rotation = self._delta.tolist(), self._rotation.tolist()
        position = [start + s * step for start, step in zip(self.start.position.tolist(), delta, strict=True)]
        pose = Pose(np.array(position), normalize_quat(quat_mul(turn, self.start.quaternion)))
        return Reference(
            pose,
            Twist(np.array([s_dot * step for step in delta]), np.array([s_dot * step for step in rotation])),
            np.array([s_ddot * step for step in delta]),
            np.array([s_ddot * step for step in rotation]),
        )


@dataclass(frozen=True)
class TrackingGains:
    """Natural frequencies (rad/s) of the critically damped tracking of position and attitude."""

    linear_frequency: float = 1.2
    angular_frequency: float = 1.5


class PoseTracker:
    """Computed-wrench tracking of a body reference: ``w = M (a_ref + Kp e + Kd e_dot)``."""

    def __init__(self, mass: float, body_inertia: Vector, gains: TrackingGains) -> None:
        self._mass = mass
        linear, angular = gains.linear_frequency, gains.angular_frequency
        self._gains = (linear**2, 2.0 * linear, angular**2, 2.0 * angular)
        """Stiffness and damping of translation, then of rotation, that weigh the error and its rate."""
        self._inertia_rows = np.asarray(body_inertia, dtype=float).tolist()

    def wrench(self, reference: Reference, pose: Pose, twist: Twist) -> tuple[Vector, Vector]:
        """Body force and world-frame torque that steer ``pose``/``twist`` onto ``reference``.

        Runs at every control tick on 3-vectors, where each numpy operation costs
        about a microsecond, several times the arithmetic: it is done on floats.
        """
        kp, kd, kp_angular, kd_angular = self._gains
        mass = self._mass
        force = [
            mass * (acceleration + kp * (target - position) + kd * (target_rate - rate))
            for acceleration, target, position, target_rate, rate in zip(
                reference.linear_acceleration.tolist(),
                reference.pose.position.tolist(),
                pose.position.tolist(),
                reference.twist.linear.tolist(),
                twist.linear.tolist(),
                strict=True,
            )
        ]
        omega = twist.angular.tolist()
        alpha = [
            acceleration + kp_angular * error + kd_angular * (target_rate - rate)
            for acceleration, error, target_rate, rate in zip(
                reference.angular_acceleration.tolist(),
                orientation_error(reference.pose.quaternion, pose.quaternion).tolist(),
                reference.twist.angular.tolist(),
                omega,
                strict=True,
            )
        ]
        # I_world = R I_body R^T on both alpha and omega; the torque is I alpha + omega x (I omega).
        rotation, inertia = pose.rotation.tolist(), self._inertia_rows
        a0, a1, a2 = times(rotation, times(inertia, transposed_times(rotation, alpha)))
        m0, m1, m2 = times(rotation, times(inertia, transposed_times(rotation, omega)))
        w0, w1, w2 = omega
        torque = [a0 + w1 * m2 - w2 * m1, a1 + w2 * m0 - w0 * m2, a2 + w0 * m1 - w1 * m0]
        return np.array(force), np.array(torque)
