"""Where the default camera looks from: over the person's shoulder, at the handover location."""

from __future__ import annotations

import numpy as np

from fsmcore.engine.view import Camera
from handover_tasks.tasks import HANDOVER_POSE

LOOK_AT = np.array([-0.05, -0.05, -0.02])
"""The camera's target, from the handover location (m): a little towards the robot."""
EYE = np.array([0.85, -0.95, 0.47])
"""The eye, from the target (m): on the person's side, to their right and above, so that the
robot's front face with its flashlight, the gripper, the object and the hand are all in view."""


MEETING_LOOK_AT = np.array([0.15, 0.0, -0.05])
"""With two robots, the camera's target from the handover location (m): between the two robots."""
MEETING_EYE = np.array([0.3, -1.75, 0.65])
"""With two robots, the eye from that target (m): beside the pair, so both bodies and the object are in view."""


def scene_camera(partners: int = 0) -> Camera:
    """The camera of the shipped tasks' scene; with partner robots (robot-to-robot) it looks from beside the pair."""
    if partners:
        target = HANDOVER_POSE.position + MEETING_LOOK_AT
        return Camera(target + MEETING_EYE, target, fov=45.0)
    target = HANDOVER_POSE.position + LOOK_AT
    return Camera(target + EYE, target, fov=40.0)
