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
        forces: the force or torque each servo applied in the last step.
    """

    def __init__(
        self,
        body: Body,
        servos: Sequence[Servo | FingerDrive],
        inertia: Sequence[float],
        timestep: float,
    ) -> None:
        """Servos on ``body``'s joints, each at the set-point 0 and with the model's force limit.

        Args:
            body: the multibody.
            servos: the model's servos (joint, gains, force limit).
            inertia: each joint's inertia, the diagonal of the mass matrix.
            timestep: the physics step (s).
        """
        self._id, self._client = body.id, body.client
        self._joints = [body.joints[servo.joint] for servo in servos]
        self._gains = [
            (servo.kp, servo.kv, 1.0 + servo.kv * timestep / mass) for servo, mass in zip(servos, inertia, strict=True)
        ]
        self._limits = [servo.limit for servo in servos]
        self.targets = [0.0] * len(servos)
        """Each joint's set-point (read only: ``command`` changes it)."""
        self._law = self._laws()
        self.forces = [0.0] * len(servos)

    def _laws(self) -> list[tuple[float, float, float, float, float]]:
        """Each servo's ``(kp, kv, implicit, limit, target)``: what ``apply`` reads, in one tuple per joint."""
        return [
            (kp, kv, implicit, limit, target)
            for (kp, kv, implicit), limit, target in zip(self._gains, self._limits, self.targets, strict=True)
        ]

    def command(self, targets: Sequence[float], limits: Sequence[float] = ()) -> None:
        """Hold the joints at ``targets`` from the next step on, the first servos limited to ``limits``.

        Runs between steps; the servos after the first ``len(limits)`` keep their limits.
        """
        self.targets = list(targets)
        self._limits[: len(limits)] = limits
        self._law = self._laws()

    def apply(self) -> None:
        """Compute, from the joints' state now, and set the torques of the next physics step.

        Runs before every physics step: the client is passed by position and the servo law is one
        comprehension over prepared tuples (plain comparisons clip where min() and max() would cost two
        calls; the same values, NaN included), since every call and lookup here is paid 16 times a tick.
        """
        body, joints, client = self._id, self._joints, self._client
        self.forces = forces = [
            limit
            if (force := (kp * (target - position) - kv * velocity) / implicit) > limit
            else -limit
            if force < -limit
            else force
            for (kp, kv, implicit, limit, target), (position, velocity, _, _) in zip(
                self._law, pb.getJointStates(body, joints, client), strict=True
            )
        ]
        pb.setJointMotorControlArray(body, joints, pb.TORQUE_CONTROL, forces=forces, physicsClientId=client)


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
        # Most steps the set-point rests at an end of its travel: the servos' law then stays as it is.
        if setpoint != self.targets[0]:
            self.command([setpoint] * len(self.targets))
