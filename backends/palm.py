"""The palm's placement sensor, the same for every engine: does the object reach into the space between the fingers?

The sensor looks out of the palm face over the palm's whole area, as an array
of proximity cells would, to the fingers' reach (``Model.range_reach``): a box
in the gripper's frame. It sees the object when the object's box overlaps it
(a separating-axis test of the two oriented boxes), so an object offered off
the gripper's centre is seen as long as any part of it is in front of the palm,
where one ray along the axis would miss it.
"""

from __future__ import annotations

import numpy as np

from backends.model import EE_SITE, GRIPPER, RANGE_SITE, Model
from fsmcore.engine.scene import SceneSpec
from fsmcore.geometry import Pose


class PalmSensor:
    """The sensing box in front of the palm, and the object's box, from the model and the scene.

    Args:
        model: the engine-neutral model (the gripper's sites and the sensor's reach).
        spec: the scene (the palm's and the object's sizes).
    """

    def __init__(self, model: Model, spec: SceneSpec) -> None:
        reach = model.range_reach
        face = model.site(GRIPPER, RANGE_SITE)[0] - model.site(GRIPPER, EE_SITE)[0]
        _, half_y, half_z = spec.robot.gripper.palm_half_size
        self._center = np.array([face + 0.5 * reach, 0.0, 0.0])
        """The box's centre in the end-effector's frame (m)."""
        self._half = np.array([0.5 * reach, half_y, half_z])
        self._object_half = np.array(spec.object.extent)

    def sees(self, ee: Pose, obj: Pose) -> bool:
        """The object at ``obj`` overlaps the sensing box of a gripper whose end-effector is at ``ee``."""
        rotation = ee.rotation
        relative = rotation.T @ obj.rotation
        offset = rotation.T @ (obj.position - ee.position) - self._center
        # Candidate separating axes in the sensor's frame: its 3 axes, the object's 3, and their 9 cross products.
        axes = np.vstack((np.eye(3), relative.T, np.cross(np.eye(3)[:, None, :], relative.T[None, :, :]).reshape(9, 3)))
        reach_sensor = np.abs(axes) @ self._half
        reach_object = np.abs(axes @ relative) @ self._object_half
        return not bool(np.any(np.abs(axes @ offset) > reach_sensor + reach_object))
