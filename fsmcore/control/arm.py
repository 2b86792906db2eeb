"""Position-driven arm joints: Astrobee's perching arm deploying and stowing at its servos' speed.

Astrobee's arm driver takes joint positions only, and each joint moves at most
0.12 rad/s. ``ArmServo`` plays that driver at the control rate on a freed arm:
each joint's set-point travels from where the joint was towards its goal at
``speed`` (below the hardware's limit) and stops there, and a critically damped
servo pulls the joint onto it with a torque ``tau = k_p (q_ref - q) - k_d q_dot``.
The damping acts on the measured rate alone, so the joint follows its set-point
without overshooting its speed (a damping on the error rate would overshoot a
ramp's start by 13 %). The gains come from the joint's own inertia at the start,
``k_p = I w^2`` and ``k_d = 2 I w``: at Astrobee's 62.5 Hz and w = 8 rad/s the
sampled servo is far inside its stability bound (w T = 0.13).

It commands torques only: ``fsmcore.control.robot.Robot`` frees the arm, applies
them at every tick and locks the arm where the servo finishes.
"""

from __future__ import annotations

import numpy as np

from fsmcore.checks import require_positive_finite
from fsmcore.geometry import Vector

SETTLED_ANGLE = 1e-3
"""A joint within this angle (rad) of its goal ..."""
SETTLED_RATE = 1e-3
"""... and slower than this (rad/s) has arrived."""


class ArmServo:
    """Drive the arm joints from ``start`` to ``goal``, the set-points at ``speed``.

    Args:
        start: the joint angles now (rad), proximal first.
        goal: where the joints go (rad).
        speed: how fast each set-point travels (rad/s).
        inertia: each joint's inertia about its axis (kg m^2), the diagonal of the arm's mass matrix.
        bandwidth: the servos' natural frequency ``w`` (rad/s).
        now: simulated time of the start (s).
    """

    def __init__(
        self, start: Vector, goal: Vector, speed: float, inertia: Vector, bandwidth: float, now: float
    ) -> None:
        require_positive_finite(speed, "arm servo speed", unit="rad/s")
        require_positive_finite(bandwidth, "arm servo bandwidth", unit="rad/s")
        self.start = np.array(start, dtype=float)
        self.goal = np.array(goal, dtype=float)
        self.speed = speed
        self.stiffness = np.asarray(inertia, dtype=float) * bandwidth**2
        self.damping = 2.0 * np.asarray(inertia, dtype=float) * bandwidth
        self.started = now

    def setpoint(self, now: float) -> Vector:
        """Each joint's set-point at ``now``: on its way from start to goal at ``speed``, then at the goal."""
        travel = self.speed * max(now - self.started, 0.0)
        remaining = self.goal - self.start
        # Exactly the goal once reached: start + (goal - start) need not round to it.
        return np.where(np.abs(remaining) <= travel, self.goal, self.start + np.sign(remaining) * travel)

    def torques(self, now: float, angles: Vector, rates: Vector) -> Vector:
        """The servos' torques (N m) on joints at ``angles`` (rad) turning at ``rates`` (rad/s)."""
        return np.asarray(self.stiffness * (self.setpoint(now) - angles) - self.damping * rates)

    def arrived(self, now: float, angles: Vector, rates: Vector) -> bool:
        """Every set-point is at its goal and every joint has settled on it."""
        return bool(
            np.array_equal(self.setpoint(now), self.goal)
            and np.all(np.abs(angles - self.goal) <= SETTLED_ANGLE)
            and np.all(np.abs(rates) <= SETTLED_RATE)
        )
