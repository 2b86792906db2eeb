"""Where the tracker sits in the scene: its axes, its scale and the point that maps to the hand's rest.

A tracked palm at ``p`` (mm, tracker frame) drives the simulated hand's grasp
centre to ``rest + scale * R (p - tracker_origin)``; its palm normal becomes
the hand's x axis (palm towards the pads) and its finger direction the hand's
z axis, both turned by ``R``; its grab strength is the finger closure.

The default suits a Leap Motion lying on the desk between the person and the
screen that shows the scene, the person facing the robot: the tracker's x (the
person's right) is the world's y, its y (up) the world's z, its z (towards the
person) the world's x. A palm 250 mm above the device and 100 mm towards the
person is the hand at rest; held facing the screen, fingers up, it is the
rest orientation. ``scale`` is 0.002 m/mm: the simulated hand moves twice as
far as the real one, so that the 35 cm reach from rest to the offered object
is 17.5 cm of real motion, well inside the tracker's field of view (set 0.001
for one to one).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fsmcore import inputs
from fsmcore.checks import require_positive_finite
from fsmcore.errors import ConfigError, HandoverError
from fsmcore.geometry import Pose, Vector, as_vector, frame_quat
from handover_tasks.participants.leap.protocol import TrackedHand

DESK_AXES = ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0))
"""Rows of ``R`` for the desk set-up: world = R @ tracker."""


class CalibrationError(HandoverError, ValueError):
    """A calibration file that cannot be used; the message names the file and the field."""


def _rotation(rows: object) -> Vector:
    matrix = np.asarray(rows, dtype=float)
    if matrix.shape != (3, 3) or not np.all(np.isfinite(matrix)):
        raise ConfigError(f"rotation must be 3 rows of 3 numbers, got {rows!r}")
    if not np.allclose(matrix @ matrix.T, np.eye(3), atol=1e-6) or np.linalg.det(matrix) < 0.0:
        raise ConfigError("rotation must be a proper rotation matrix (orthonormal rows, determinant +1)")
    return matrix


@dataclass(frozen=True)
class TrackerCalibration:
    """The tracker's frame in the scene.

    Attributes:
        rotation: ``R``, the tracker's axes in world coordinates (world = R @ tracker).
        scale: metres of simulated motion per tracked millimetre.
        tracker_origin: the tracked palm position (mm) that puts the hand at ``rest``.
        rest: the world position that ``tracker_origin`` maps to; None for the scene's hand rest.
    """

    rotation: Vector = field(default_factory=lambda: np.array(DESK_AXES))
    scale: float = 0.002
    tracker_origin: Vector = field(default_factory=lambda: np.array([0.0, 250.0, 100.0]))
    rest: Vector | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "rotation", _rotation(self.rotation))
        require_positive_finite(self.scale, "scale", unit="metres per millimetre")
        object.__setattr__(self, "tracker_origin", as_vector(self.tracker_origin, 3, "tracker_origin"))
        if self.rest is not None:
            object.__setattr__(self, "rest", as_vector(self.rest, 3, "rest"))

    def placed_at(self, rest: Vector) -> TrackerCalibration:
        """This calibration with ``rest`` as the world point of ``tracker_origin``, unless one is set."""
        if self.rest is not None:
            return self
        return TrackerCalibration(self.rotation, self.scale, self.tracker_origin, rest)

    def _rest(self) -> Vector:
        if self.rest is None:
            raise ConfigError("the calibration has no rest position yet: call placed_at(scene rest) first")
        return self.rest

    def hand_pose(self, hand: TrackedHand) -> Pose:
        """The simulated hand's target for a tracked hand."""
        position = self._rest() + self.scale * self.rotation @ (hand.palm_position - self.tracker_origin)
        return Pose(position, frame_quat(self.rotation @ hand.palm_normal, self.rotation @ hand.direction))

    def tracked_hand(self, pose: Pose, closure: float) -> TrackedHand:
        """The tracked hand that would put the simulated hand at ``pose`` (for recorded frames and tests)."""
        back = self.rotation.T
        palm = self.tracker_origin + back @ (pose.position - self._rest()) / self.scale
        axes = pose.rotation
        return TrackedHand(palm, back @ axes[:, 0], back @ axes[:, 2], float(closure))

    @staticmethod
    def from_file(path: Path) -> TrackerCalibration:
        """Read a JSON object with any of ``rotation`` (3 rows), ``scale``, ``tracker_origin``, ``rest``.

        Raises:
            CalibrationError: naming the file and what is wrong.
        """
        try:
            values = inputs.loads_json(inputs.read_text(path, inputs.MAX_LINE_CHARS), inputs.MAX_LINE_CHARS)
        except inputs.BadInputError as refused:
            raise CalibrationError(f"tracker calibration {path}: {refused}") from None
        known = {"rotation", "scale", "tracker_origin", "rest"}
        if not isinstance(values, dict) or not set(values) <= known:
            extra = sorted(set(values) - known) if isinstance(values, dict) else values
            raise CalibrationError(
                f"tracker calibration {path}: expected an object with {', '.join(sorted(known))}; got {extra!r}"
            )
        try:
            return TrackerCalibration(**values)
        except (ValueError, TypeError) as error:
            raise CalibrationError(f"tracker calibration {path}: {error}") from None
