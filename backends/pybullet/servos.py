"""The model's servos as explicit joint torques, evaluated before every PyBullet step.

Bullet's own joint motors are velocity constraints whose position error is
corrected at the position level, so a motor-driven joint moves faster than its
reported velocity and carries momentum it should not; ``PD_CONTROL`` would be
exact but costs about 0.3 ms to set per joint. The servos of the model are
simple (``f = clip(kp (target - q) - kv q_dot, +-limit)``), so they are
evaluated here, the same law as MuJoCo's position actuators, with the damping
term taken implicitly as MuJoCo's implicit-fast integrator does: with a
joint's own inertia ``m``, ``f = (kp e - kv q_dot) / (1 + kv dt / m)``. An
explicit damping term would make the person's wrist (0.8 N m s/rad on less than
1e-3 kg m^2) ring at the 1 ms step.
"""

from __future__ import annotations

from collections.abc import Sequence

from backends.model import FingerDrive, Servo
from backends.pybullet.bodies import Body
from backends.pybullet.engine import pb


class ServoBank:
    """Force-limited spring-damper servos on some joints of one body.

    Attributes:
        targets: each joint's set-point, changed by the owner between steps.
        limits: each servo's force or torque limit, the model's unless the owner changes it between steps.
        forces: the force or torque each servo applied in the last step.
    """

    def __init__(
        self,
        body: Body,
        servos: Sequence[Servo | FingerDrive],
        inertia: Sequence[float],
        timestep: float,
    ) -> None:
        """Servos on ``body``'s joints.

        Args:
            body: the multibody.
            servos: the model's servos (joint, gains, force limit).
            inertia: each joint's inertia, the diagonal of the mass matrix.
            timestep: the physics step (s).
        """
        self._body = body
        self._joints = [body.joints[servo.joint] for servo in servos]
        self._gains = [
            (servo.kp, servo.kv, 1.0 + servo.kv * timestep / mass) for servo, mass in zip(servos, inertia, strict=True)
        ]
        self.limits = [servo.limit for servo in servos]
        self.targets = [0.0] * len(servos)
        self.forces = [0.0] * len(servos)

    def compute(self) -> list[float]:
        """The force or torque of each servo for the next physics step, from the joints' state now."""
        states = pb.getJointStates(self._body.id, self._joints, physicsClientId=self._body.client)
        # Runs for every physics step: one comprehension, and plain comparisons clip where min() and max() would
        # cost two calls (the same values, NaN included).
        forces = [
            limit
            if (force := (kp * (target - state[0]) - kv * state[1]) / implicit) > limit
            else -limit
            if force < -limit
            else force
            for (kp, kv, implicit), limit, target, state in zip(
                self._gains, self.limits, self.targets, states, strict=True
            )
        ]
        self.forces = forces
        return forces

    def apply(self) -> None:
        """Compute and set the torques of the next physics step."""
        pb.setJointMotorControlArray(
            self._body.id, self._joints, pb.TORQUE_CONTROL, forces=self.compute(), physicsClientId=self._body.client
        )


class FingerBank(ServoBank):
    """Finger servos whose common set-point moves at the finger speed between open and closed."""

    def __init__(self, body: Body, drives: Sequence[FingerDrive], inertia: Sequence[float], timestep: float) -> None:
        super().__init__(body, drives, inertia, timestep)
        self._speed = drives[0].speed
        self._travel = drives[0].travel
        self.closing = True

    def advance(self, seconds: float) -> None:
        """Move the set-point by the finger speed over ``seconds`` (one physics step)."""
        step = self._speed * seconds
        current = self.targets[0] - step if self.closing else self.targets[0] + step
        setpoint = min(max(current, 0.0), self._travel)
        self.targets = [setpoint] * len(self.targets)
