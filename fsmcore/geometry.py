"""Rigid-body geometry: poses, unit quaternions and rotation helpers.

Quaternions are scalar-first ``(w, x, y, z)``, as in MuJoCo; backends whose
engine uses another order convert at their boundary. Every function takes and
returns plain ``numpy`` arrays. They run at every control tick on 3- and
4-vectors, where numpy's per-operation cost dominates, so the arithmetic is
done on Python floats (``tolist``) and only the result is an array: about a
third of the time of the same formula on numpy scalars.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from fsmcore.errors import ConfigError

Vector = NDArray[np.float64]
"""A float64 array: 3-vectors, quaternions, 6-vectors and matrices alike."""

IDENTITY_QUAT: Vector = np.array([1.0, 0.0, 0.0, 0.0])


def as_vector(values: object, size: int, name: str) -> Vector:
    """Convert ``values`` to a finite float vector of ``size`` entries.

    Raises:
        ValueError: naming ``name`` when the shape is wrong or an entry is not finite.
    """
    array = np.asarray(values, dtype=float).reshape(-1)
    if array.shape != (size,):
        raise ConfigError(f"{name} must have {size} entries, got {array.size}")
    if not np.all(np.isfinite(array)):
        raise ConfigError(f"{name} must be finite, got {array.tolist()}")
    return array


def normalize_quat(quat: Vector) -> Vector:
    """Return ``quat`` scaled to unit length with a non-negative scalar part."""
    length = norm(quat)
    if length < 1e-12:
        raise ConfigError("a rotation quaternion must not be zero")
    unit = quat / length
    return unit if unit[0] >= 0.0 else -unit


def quat_mul(a: Vector, b: Vector) -> Vector:
    """Hamilton product ``a * b`` (apply ``b`` first, then ``a``)."""
    aw, ax, ay, az = a.tolist()
    bw, bx, by, bz = b.tolist()
    return np.array(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    )


def quat_conj(quat: Vector) -> Vector:
    """Conjugate, the inverse of a unit quaternion."""
    w, x, y, z = quat.tolist()
    return np.array([w, -x, -y, -z])


def quat_to_mat(quat: Vector) -> Vector:
    """Rotation matrix of a unit quaternion."""
    w, x, y, z = quat.tolist()
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def mat_to_quat(mat: Vector) -> Vector:
    """Unit quaternion of a rotation matrix (Shepperd's method)."""
    trace = mat[0, 0] + mat[1, 1] + mat[2, 2]
    if trace > 0.0:
        s = 2.0 * math.sqrt(trace + 1.0)
        quat = [0.25 * s, (mat[2, 1] - mat[1, 2]) / s, (mat[0, 2] - mat[2, 0]) / s, (mat[1, 0] - mat[0, 1]) / s]
    elif mat[0, 0] > mat[1, 1] and mat[0, 0] > mat[2, 2]:
        s = 2.0 * math.sqrt(1.0 + mat[0, 0] - mat[1, 1] - mat[2, 2])
        quat = [(mat[2, 1] - mat[1, 2]) / s, 0.25 * s, (mat[0, 1] + mat[1, 0]) / s, (mat[0, 2] + mat[2, 0]) / s]
    elif mat[1, 1] > mat[2, 2]:
        s = 2.0 * math.sqrt(1.0 + mat[1, 1] - mat[0, 0] - mat[2, 2])
        quat = [(mat[0, 2] - mat[2, 0]) / s, (mat[0, 1] + mat[1, 0]) / s, 0.25 * s, (mat[1, 2] + mat[2, 1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + mat[2, 2] - mat[0, 0] - mat[1, 1])
        quat = [(mat[1, 0] - mat[0, 1]) / s, (mat[0, 2] + mat[2, 0]) / s, (mat[1, 2] + mat[2, 1]) / s, 0.25 * s]
    return normalize_quat(np.array(quat))


def quat_from_axis_angle(axis: Vector, angle: float) -> Vector:
    """Rotation of ``angle`` radians about ``axis`` (normalised here)."""
    x, y, z = np.asarray(axis, dtype=float).tolist()
    scale = math.sin(0.5 * angle) / math.sqrt(x * x + y * y + z * z)
    return np.array([math.cos(0.5 * angle), x * scale, y * scale, z * scale])


def rotation_vector(quat: Vector) -> Vector:
    """Axis times angle (radians, in [0, pi]) of a unit quaternion."""
    w, x, y, z = quat.tolist()
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    sin_half = math.sqrt(x * x + y * y + z * z)
    scale = 2.0 if sin_half < 1e-12 else 2.0 * math.atan2(sin_half, w) / sin_half
    return np.array([x * scale, y * scale, z * scale])


def orientation_error(target: Vector, current: Vector) -> Vector:
    """World-frame rotation vector that turns ``current`` into ``target``."""
    return rotation_vector(quat_mul(target, quat_conj(current)))


def slerp(a: Vector, b: Vector, fraction: float) -> Vector:
    """Spherical interpolation from ``a`` (fraction 0) to ``b`` (fraction 1)."""
    rotvec = orientation_error(b, a) * fraction
    angle = norm(rotvec)
    if angle < 1e-12:
        return a.copy()
    return normalize_quat(quat_mul(quat_from_axis_angle(rotvec, angle), a))


def frame_quat(x_direction: Vector, z_hint: Vector) -> Vector:
    """Orientation whose x axis points along ``x_direction``, its z axis ``z_hint`` made orthogonal to that."""
    x_axis = x_direction / norm(x_direction)
    z_axis = z_hint - float(z_hint @ x_axis) * x_axis
    z_axis = z_axis / norm(z_axis)
    return mat_to_quat(np.column_stack((x_axis, cross(z_axis, x_axis), z_axis)))


def norm(v: Vector) -> float:
    """Euclidean length of a vector (faster than ``numpy.linalg.norm`` on a few entries)."""
    return math.sqrt(float(v.dot(v)))


def cross(a: Vector, b: Vector) -> Vector:
    """Cross product of two 3-vectors (``numpy.cross`` costs tens of microseconds)."""
    a0, a1, a2 = a.tolist()
    b0, b1, b2 = b.tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


Rows = list[list[float]]
"""A 3 x 3 matrix as nested lists of floats (``ndarray.tolist()``), for arithmetic at every tick."""


def times(rows: Rows, vector: Sequence[float]) -> tuple[float, float, float]:
    """``M v`` of a 3 x 3 matrix given by its rows, on floats: a few times faster than numpy's product."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = rows
    x, y, z = vector
    return m00 * x + m01 * y + m02 * z, m10 * x + m11 * y + m12 * z, m20 * x + m21 * y + m22 * z


def transposed_times(rows: Rows, vector: Sequence[float]) -> tuple[float, float, float]:
    """``M^T v`` of a 3 x 3 matrix given by its rows, on floats (a rotation's inverse, for a rotation)."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = rows
    x, y, z = vector
    return m00 * x + m10 * y + m20 * z, m01 * x + m11 * y + m21 * z, m02 * x + m12 * y + m22 * z


@dataclass(frozen=True)
class Pose:
    """A position (m) and an orientation (unit quaternion, w first) in one frame."""

    position: Vector = field(default_factory=lambda: np.zeros(3))
    quaternion: Vector = field(default_factory=lambda: IDENTITY_QUAT.copy())

    @staticmethod
    def of(position: object, quaternion: object = (1.0, 0.0, 0.0, 0.0)) -> Pose:
        """Build a pose from any sequences, validating sizes and finiteness."""
        return Pose(as_vector(position, 3, "position"), normalize_quat(as_vector(quaternion, 4, "quaternion")))

    @cached_property
    def rotation(self) -> Vector:
        """The orientation as a 3x3 rotation matrix, read-only (computed once: a pose is read several times a tick)."""
        matrix = quat_to_mat(self.quaternion)
        matrix.flags.writeable = False
        return matrix

    def compose(self, other: Pose) -> Pose:
        """``self * other``: ``other`` expressed in this pose's frame, mapped out of it."""
        return Pose(
            self.position + self.rotation @ other.position,
            normalize_quat(quat_mul(self.quaternion, other.quaternion)),
        )

    def inverse(self) -> Pose:
        """The pose of the parent frame seen from this one."""
        conj = quat_conj(self.quaternion)
        return Pose(-(quat_to_mat(conj) @ self.position), conj)

    def translated(self, offset: object) -> Pose:
        """The same orientation, moved by a world-frame ``offset``."""
        return Pose(self.position + as_vector(offset, 3, "offset"), self.quaternion)

    def distance_to(self, other: Pose) -> float:
        """Euclidean distance between the two positions (m)."""
        return norm(self.position - other.position)

    def angle_to(self, other: Pose) -> float:
        """Rotation angle between the two orientations (rad)."""
        return norm(orientation_error(other.quaternion, self.quaternion))

    def to_list(self) -> list[float]:
        """``[x, y, z, qw, qx, qy, qz]`` for JSON and CSV output."""
        return [*self.position.tolist(), *self.quaternion.tolist()]


@dataclass(frozen=True)
class Twist:
    """Linear (m/s) and angular (rad/s) velocity, both in the world frame."""

    linear: Vector = field(default_factory=lambda: np.zeros(3))
    angular: Vector = field(default_factory=lambda: np.zeros(3))

    @property
    def speed(self) -> float:
        """Magnitude of the linear velocity (m/s)."""
        return norm(self.linear)

    def as_vector(self) -> Vector:
        """``[v, omega]`` as one 6-vector."""
        return np.concatenate((self.linear, self.angular))
