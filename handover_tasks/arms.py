"""The robot's arm (``--arm``) and how impedance control treats it (``--impedance``), by name.

``paper`` is the paper's arm: locked straight on the front face, the robot
facing the person. ``astrobee`` is Astrobee's perching arm in its aft bay
(``fsmcore.engine.scene.PerchingArm``): every robot then starts with its aft face
where the front would be (``aft_forward``), and the shipped sequences deploy the arm in the approach
and stow it in the retraction. ``fixed-arm`` impedance control is the paper's
Eq. 13 on the body's six coordinates, the arm locked (Eq. 16); ``whole-body``
frees the arm's joints and controls all 6 + 2 coordinates
(``fsmcore.control.impedance.WholeBody``). See ``docs/arm.md``.
"""

from __future__ import annotations

import math

import numpy as np

from fsmcore.control.impedance import WholeBody
from fsmcore.engine.scene import PerchingArm, facing
from fsmcore.geometry import Pose
from handover_tasks.registry import Registry

ARMS: Registry[PerchingArm | None] = Registry("arm")
"""Every arm ``--arm`` names: None for the paper's fixed arm."""
ARMS.add("paper", "the paper's arm: locked straight on the front face (default)", None)
ARMS.add("astrobee", "Astrobee's perching arm: aft bay, deployed and stowed at 0.12 rad/s", PerchingArm())

IMPEDANCE_LAWS: Registry[WholeBody | None] = Registry("impedance law")
"""Every law ``--impedance`` names: None for the paper's, with the arm fixed."""
IMPEDANCE_LAWS.add("fixed-arm", "the paper's Eq. 13 on the body, the arm locked (Eq. 16; default)", None)
IMPEDANCE_LAWS.add("whole-body", "Eq. 13 with the arm's joints free: the arm takes a pull before the body", WholeBody())

_ABOUT_TURN = Pose(np.zeros(3), facing(math.pi))


def aft_forward(start: Pose) -> Pose:
    """Where a robot with Astrobee's arm starts in place of one with the paper's arm at ``start``.

    The same place, turned half about its z axis: its aft bay, where the arm is, faces what the
    paper's front-mounted arm would face (the person, or the other robot in robot-to-robot). Every
    robot of a scene starts so, so targets written for the end-effector hold for either arm.
    """
    return start.compose(_ABOUT_TURN)
