"""The transfer-phase impedance controller of Eq. 13, in the paper's coordinates.

``u = J^T (-k_B x_dot + k_D x_tilde)`` with ``x_tilde = x_d - x`` and the set-point
fixed during the transfer (``x_d_dot = x_d_ddot = 0``). As in the paper's
implementation the arm joints are fixed (Eq. 16), so ``J`` is the square block of
the body's six coordinates and ``u`` acts on the body only: it is what the
thrusters produce.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fsmcore.geometry import Pose, Vector
from fsmcore.interfaces import FreeFlyer
from fsmcore.kinematics import (
    paper_jacobian,
    physical_force,
    rpy_from_matrix,
    task_map,
    velocity_map,
    wrap_angles,
)


def check_gain_matrix(matrix: object, name: str) -> Vector:
    """Return ``matrix`` as a 6 x 6 float array if it is symmetric positive definite.

    Raises:
        ValueError: naming ``name`` and saying which property fails.
    """
    gains = np.asarray(matrix, dtype=float)
    if gains.shape != (6, 6):
        raise ValueError(f"{name} must be a 6 x 6 matrix, got shape {gains.shape}")
    if not np.all(np.isfinite(gains)):
        raise ValueError(f"{name} must be finite; it has NaN or infinite entries")
    if not np.allclose(gains, gains.T, rtol=1e-9, atol=1e-12):
        worst = float(np.max(np.abs(gains - gains.T)))
        raise ValueError(f"{name} must be symmetric; it differs from its transpose by up to {worst:g}")
    smallest = float(np.linalg.eigvalsh(gains).min())
    if smallest <= 0.0:
        raise ValueError(f"{name} must be positive definite; its smallest eigenvalue is {smallest:g}")
    return gains


@dataclass(frozen=True)
class ImpedanceGains:
    """Stiffness ``k_D`` and damping ``k_B`` of Eq. 13 (6 x 6, symmetric positive definite).

    Rows and columns follow ``x = [p_e, phi_e]``: N/m and N s/m on position,
    N m/rad and N m s/rad on the roll-pitch-yaw angles.
    """

    stiffness: Vector
    damping: Vector

    def __post_init__(self) -> None:
        object.__setattr__(self, "stiffness", check_gain_matrix(self.stiffness, "stiffness k_D"))
        object.__setattr__(self, "damping", check_gain_matrix(self.damping, "damping k_B"))

    @staticmethod
    def diagonal(
        linear_stiffness: float, angular_stiffness: float, linear_damping: float, angular_damping: float
    ) -> ImpedanceGains:
        """Gains that treat the three positions alike and the three angles alike."""
        return ImpedanceGains(
            np.diag([linear_stiffness] * 3 + [angular_stiffness] * 3),
            np.diag([linear_damping] * 3 + [angular_damping] * 3),
        )


def critically_damped(stiffness: Vector, inertia: Vector, ratio: float = 1.0) -> Vector:
    """Damping ``k_B`` that gives every mode of ``B_x x_ddot + k_B x_dot + k_D x = 0`` the damping ``ratio``.

    Uses the double diagonalisation of ``B_x`` and ``k_D``: with ``B_x = Q^T Q`` and
    ``k_D = Q^T Lambda Q``, ``k_B = Q^T (2 ratio sqrt(Lambda)) Q``. A diagonal
    ``k_B`` would not do: the body's rotation couples the end-effector's
    lateral and angular motion, and its lateral effective mass is a fraction of
    the robot's.
    """
    if not (np.isfinite(ratio) and ratio > 0.0):
        raise ValueError(f"damping ratio must be a positive finite number, got {ratio!r}")
    lower = np.linalg.cholesky(inertia)
    lower_inv = np.linalg.inv(lower)
    eigenvalues, eigenvectors = np.linalg.eigh(lower_inv @ stiffness @ lower_inv.T)
    q = eigenvectors.T @ lower.T
    damping = q.T @ np.diag(2.0 * ratio * np.sqrt(eigenvalues)) @ q
    return np.asarray(0.5 * (damping + damping.T))


def operational_inertia(plant: FreeFlyer) -> Vector:
    """``B_x = J^-T B J^-1`` of Eq. 15a with the arm fixed (Eq. 16), in the paper's coordinates."""
    base_rpy = rpy_from_matrix(plant.base_pose().rotation)
    ee_rpy = rpy_from_matrix(plant.ee_pose().rotation)
    jacobian = paper_jacobian(plant.jacobian()[:, :6], base_rpy, ee_rpy)
    velocity = velocity_map(base_rpy, 0)
    inertia = velocity.T @ plant.mass_matrix()[:6, :6] @ velocity
    jacobian_inv = np.linalg.inv(jacobian)
    result = jacobian_inv.T @ inertia @ jacobian_inv
    return np.asarray(0.5 * (result + result.T))


@dataclass(frozen=True)
class ImpedanceBehavior:
    """A choice of impedance: the stiffness ``k_D`` and how to damp it.

    ``damping`` gives ``k_B`` outright; when it is None, ``k_B`` is computed when
    impedance control switches on, critically damped (``damping_ratio``) for the
    robot's end-effector inertia at that moment.
    """

    name: str
    stiffness: Vector
    damping: Vector | None = None
    damping_ratio: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "stiffness", check_gain_matrix(self.stiffness, f"{self.name} stiffness k_D"))
        if self.damping is not None:
            object.__setattr__(self, "damping", check_gain_matrix(self.damping, f"{self.name} damping k_B"))
        if not (np.isfinite(self.damping_ratio) and self.damping_ratio > 0.0):
            raise ValueError(f"{self.name} damping ratio must be a positive finite number, got {self.damping_ratio!r}")

    def gains(self, inertia: Vector) -> ImpedanceGains:
        """The gains to use on a robot whose end-effector inertia is ``inertia`` (``B_x``)."""
        damping = (
            self.damping if self.damping is not None else critically_damped(self.stiffness, inertia, self.damping_ratio)
        )
        return ImpedanceGains(self.stiffness, damping)


@dataclass(frozen=True)
class ImpedanceState:
    """What one evaluation of the law saw and produced, for the trace."""

    error: Vector
    """``x_tilde = x_d - x`` (m, rad)."""
    velocity: Vector
    """``x_dot`` in the paper's coordinates (m/s, rad/s)."""
    generalized_force: Vector
    """``u`` on the body's ``[p_b, phi_b]`` coordinates."""
    wrench: Vector
    """The same as a physical force and world-frame torque on the body."""


class ImpedanceController:
    """Eq. 13 about a fixed end-effector set-point."""

    def __init__(self, gains: ImpedanceGains, setpoint: Pose) -> None:
        self.gains = gains
        self.setpoint = setpoint
        self._setpoint_rpy = rpy_from_matrix(setpoint.rotation)

    def error(self, ee_pose: Pose) -> Vector:
        """``x_tilde = x_d - x`` with the angle differences wrapped to (-pi, pi]."""
        return np.concatenate(
            (
                self.setpoint.position - ee_pose.position,
                wrap_angles(self._setpoint_rpy - rpy_from_matrix(ee_pose.rotation)),
            )
        )

    def evaluate(self, plant: FreeFlyer) -> ImpedanceState:
        """Evaluate the law on the plant's current state.

        Raises:
            fsmcore.kinematics.RpySingularityError: at pitch = +-90 deg of the body or end-effector.
        """
        ee = plant.ee_pose()
        base_rpy = rpy_from_matrix(plant.base_pose().rotation)
        ee_rpy = rpy_from_matrix(ee.rotation)
        jacobian = paper_jacobian(plant.jacobian()[:, :6], base_rpy, ee_rpy)
        velocity = task_map(ee_rpy) @ plant.ee_twist().as_vector()
        error = self.error(ee)
        force = jacobian.T @ (self.gains.stiffness @ error - self.gains.damping @ velocity)
        return ImpedanceState(error, velocity, force, physical_force(force, base_rpy))
