"""Generate the MuJoCo model (MJCF) of a handover scene from its ``SceneSpec``.

Every dimension, mass, limit and gain comes from the spec; this module only
decides how MuJoCo expresses them. Names of bodies, joints, geoms, sites and
actuators are the constants below, which ``backends.mujoco.world`` looks up.

The scene, in microgravity (gravity zero):

* ``robot``: a free body (the cube), with the arm ``tilt`` (about y) and ``pan``
  (about z) hinges held at their set-point by joint equality constraints, as the
  paper fixes them, and a gripper whose two slide fingers are driven by
  integrated-velocity servos (constant finger speed, force-limited grip).
* ``object``: a free bar.
* ``hand``: a wrist on three world-axis slides and three hinges (the person's
  arm), each a force-limited position servo, carrying a palm with two slide pads.
* Two weld constraints, inactive at first, hold the object in the gripper or in
  the hand once both pads of that grasper touch it (see ``grasping``).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from fsmcore.geometry import Pose
from fsmcore.scene import GRASP_SITE_DEPTH, SceneSpec

ROBOT = "robot"
GRIPPER = "gripper"
FINGERS = ("finger_left", "finger_right")
ARM_JOINTS = ("tilt", "pan")
ARM_LOCKS = ("lock_tilt", "lock_pan")
EE_SITE = "ee"
RANGE_SENSOR = "palm_range"
OBJECT = "object"
HAND_WRIST = "hand_wrist"
HAND_PALM = "hand_palm"
HAND_SITE = "hand_grasp"
HAND_PADS = ("pad_thumb", "pad_fingers")
HAND_SLIDES = ("hand_x", "hand_y", "hand_z")
HAND_HINGES = ("hand_yaw", "hand_pitch", "hand_roll")
GRASP_WELDS = {"robot": "grasp_robot", "human": "grasp_hand"}

_ROBOT_RGBA = "0.80 0.82 0.85 1"
_ARM_RGBA = "0.25 0.28 0.32 1"
_OBJECT_RGBA = "0.95 0.55 0.10 1"
_HAND_RGBA = "0.93 0.76 0.62 1"


def _fmt(values: object) -> str:
    return " ".join(f"{float(v):.9g}" for v in np.asarray(values, dtype=float).reshape(-1))


def _sub(parent: ET.Element, tag: str, **attrs: object) -> ET.Element:
    return ET.SubElement(
        parent, tag, {key: value if isinstance(value, str) else _fmt(value) for key, value in attrs.items()}
    )


def _pose_attrs(pose: Pose) -> dict[str, object]:
    return {"pos": pose.position, "quat": pose.quaternion}


def _add_pads(
    body: ET.Element,
    names: tuple[str, str],
    *,
    length: float,
    thickness: float,
    height: float,
    mass: float,
    travel: float,
    closed_gap: float,
    rgba: str,
    friction: float,
) -> None:
    """Two opposed slide pads in front of a palm face at local x = 0, opening along +-y."""
    for name, side in zip(names, (1.0, -1.0), strict=True):
        pad = _sub(body, "body", name=name)
        _sub(pad, "joint", name=name, type="slide", axis=(0.0, side, 0.0), range=(0.0, travel), damping=0.5)
        _sub(
            pad,
            "geom",
            name=name,
            type="box",
            pos=(0.005 + 0.5 * length, side * (0.5 * closed_gap + 0.5 * thickness), 0.0),
            size=(0.5 * length, 0.5 * thickness, 0.5 * height),
            mass=mass,
            rgba=rgba,
            friction=(friction, 0.01, 0.001),
        )


def _robot(world: ET.Element, spec: SceneSpec) -> None:
    robot = spec.robot
    grip = robot.gripper
    half = 0.5 * robot.base_size
    body = _sub(world, "body", name=ROBOT, **_pose_attrs(spec.layout.robot_base))
    _sub(body, "freejoint", name="robot_free")
    _sub(body, "inertial", pos=(0, 0, 0), mass=robot.base_mass, diaginertia=robot.base_inertia)
    _sub(body, "geom", name="robot_body", type="box", size=(half, half, half), mass=0, rgba=_ROBOT_RGBA)
    _sub(
        body,
        "site",
        name="flashlight",
        type="cylinder",
        pos=(half + 0.001, 0.09, 0.09),
        size=(0.03, 0.002),
        zaxis=(1, 0, 0),
        material="flashlight",
        rgba="0.2 0.2 0.1 1",
    )
    proximal = _sub(body, "body", name="proximal", pos=robot.arm_mount)
    _sub(proximal, "joint", name=ARM_JOINTS[0], type="hinge", axis=(0, 1, 0), range=robot.tilt_range, armature=0.01)
    _sub(
        proximal,
        "geom",
        name="proximal",
        type="capsule",
        fromto=(0, 0, 0, robot.proximal_length, 0, 0),
        size=(robot.link_radius,),
        mass=robot.proximal_mass,
        rgba=_ARM_RGBA,
    )
    distal = _sub(proximal, "body", name="distal", pos=(robot.proximal_length, 0, 0))
    _sub(distal, "joint", name=ARM_JOINTS[1], type="hinge", axis=(0, 0, 1), range=robot.pan_range, armature=0.01)
    _sub(
        distal,
        "geom",
        name="distal",
        type="capsule",
        fromto=(0, 0, 0, robot.distal_length, 0, 0),
        size=(robot.link_radius,),
        mass=robot.distal_mass,
        rgba=_ARM_RGBA,
    )
    palm_x = grip.palm_half_size[0]
    gripper = _sub(distal, "body", name=GRIPPER, pos=(robot.distal_length + palm_x, 0, 0))
    _sub(
        gripper, "geom", name="gripper_palm", type="box", size=grip.palm_half_size, mass=grip.palm_mass, rgba=_ARM_RGBA
    )
    _sub(gripper, "site", name=EE_SITE, pos=(palm_x + GRASP_SITE_DEPTH, 0, 0), size=(0.004,), rgba="1 0 0 0.6")
    _sub(gripper, "site", name=RANGE_SENSOR, pos=(palm_x, 0, 0), zaxis=(1, 0, 0), size=(0.002,))
    fingers = _sub(gripper, "body", name="fingers", pos=(palm_x, 0, 0))
    _add_pads(
        fingers,
        FINGERS,
        length=grip.finger_length,
        thickness=grip.finger_thickness,
        height=grip.finger_height,
        mass=grip.finger_mass,
        travel=grip.finger_travel,
        closed_gap=grip.closed_gap,
        rgba=_ARM_RGBA,
        friction=grip.friction,
    )


def _object(world: ET.Element, spec: SceneSpec) -> None:
    obj = spec.object
    body = _sub(world, "body", name=OBJECT, **_pose_attrs(spec.layout.object))
    _sub(body, "freejoint", name="object_free")
    _sub(
        body,
        "geom",
        name=OBJECT,
        type="box",
        size=obj.half_size,
        mass=obj.mass,
        rgba=_OBJECT_RGBA,
        friction=(obj.friction, 0.01, 0.001),
    )


def _hand(world: ET.Element, spec: SceneSpec) -> None:
    hand = spec.hand
    rest = spec.layout.hand
    wrist = _sub(world, "body", name=HAND_WRIST, pos=rest.position)
    for name, axis in zip(HAND_SLIDES, np.eye(3), strict=True):
        _sub(wrist, "joint", name=name, type="slide", axis=axis)
    for name, axis in zip(HAND_HINGES, np.eye(3)[::-1], strict=True):
        _sub(wrist, "joint", name=name, type="hinge", axis=axis)
    _sub(wrist, "inertial", pos=(0, 0, 0), mass=0.05, diaginertia=(1e-4, 1e-4, 1e-4))
    palm = _sub(wrist, "body", name=HAND_PALM, quat=rest.quaternion)
    _sub(palm, "site", name=HAND_SITE, size=(0.004,), rgba="0 0 1 0.6")
    palm_x = hand.palm_half_size[0]
    _sub(
        palm,
        "geom",
        name=HAND_PALM,
        type="box",
        pos=(-GRASP_SITE_DEPTH - palm_x, 0, 0),
        size=hand.palm_half_size,
        mass=hand.palm_mass,
        rgba=_HAND_RGBA,
        friction=(hand.friction, 0.01, 0.001),
    )
    pads = _sub(palm, "body", name="hand_pads", pos=(-GRASP_SITE_DEPTH, 0, 0))
    _add_pads(
        pads,
        HAND_PADS,
        length=hand.pad_length,
        thickness=hand.pad_thickness,
        height=hand.pad_height,
        mass=hand.pad_mass,
        travel=hand.pad_travel,
        closed_gap=hand.closed_gap,
        rgba=_HAND_RGBA,
        friction=hand.friction,
    )


def _actuators(root: ET.Element, spec: SceneSpec) -> None:
    grip = spec.robot.gripper
    hand = spec.hand
    actuators = _sub(root, "actuator")
    for name in FINGERS:
        _sub(
            actuators,
            "intvelocity",
            name=name,
            joint=name,
            kp=grip.servo_gain,
            kv=2.0 * np.sqrt(grip.servo_gain * grip.finger_mass),
            actrange=(0.0, grip.finger_travel),
            ctrlrange=(-grip.finger_speed, grip.finger_speed),
            forcerange=(-grip.grip_force, grip.grip_force),
        )
    for name in HAND_SLIDES:
        _sub(
            actuators,
            "position",
            name=name,
            joint=name,
            kp=hand.position_gain,
            kv=hand.position_damping,
            forcerange=(-hand.max_force, hand.max_force),
        )
    for name in HAND_HINGES:
        _sub(
            actuators,
            "position",
            name=name,
            joint=name,
            kp=hand.rotation_gain,
            kv=hand.rotation_damping,
            forcerange=(-hand.max_torque, hand.max_torque),
        )
    for name in HAND_PADS:
        _sub(
            actuators,
            "position",
            name=name,
            joint=name,
            kp=hand.pad_gain,
            kv=2.0 * np.sqrt(hand.pad_gain * hand.pad_mass),
            forcerange=(-hand.grip_force, hand.grip_force),
            ctrlrange=(0.0, hand.pad_travel),
        )


def _equalities(root: ET.Element) -> None:
    equality = _sub(root, "equality")
    for lock, joint in zip(ARM_LOCKS, ARM_JOINTS, strict=True):
        _sub(
            equality,
            "joint",
            name=lock,
            joint1=joint,
            polycoef=(0, 1, 0, 0, 0),
            solref=(0.004, 1.0),
            solimp=(0.99, 0.999, 0.001),
        )
    _sub(equality, "weld", name=GRASP_WELDS["robot"], body1=GRIPPER, body2=OBJECT, active="false", solref=(0.01, 1.0))
    _sub(equality, "weld", name=GRASP_WELDS["human"], body1=HAND_PALM, body2=OBJECT, active="false", solref=(0.01, 1.0))


def scene_xml(spec: SceneSpec) -> str:
    """The MJCF text of ``spec``'s scene."""
    root = ET.Element("mujoco", model="handover")
    _sub(root, "compiler", angle="radian", autolimits="true")
    _sub(
        root,
        "option",
        timestep=spec.timestep,
        gravity=(0, 0, 0),
        integrator="implicitfast",
        cone="elliptic",
        impratio=10,
    )
    assets = _sub(root, "asset")
    _sub(assets, "material", name="flashlight", emission=0.8)
    _sub(
        assets,
        "texture",
        name="backdrop",
        type="skybox",
        builtin="gradient",
        rgb1=(0.42, 0.47, 0.55),
        rgb2=(0.08, 0.09, 0.12),
        width=256,
        height=256,
    )
    visual = _sub(root, "visual")
    _sub(visual, "global", offwidth=1280, offheight=720)
    _sub(visual, "headlight", ambient=(0.35, 0.35, 0.35), diffuse=(0.6, 0.6, 0.6))
    world = _sub(root, "worldbody")
    _sub(world, "light", name="key", pos=(0.5, -1.5, 2.5), dir=(0.0, 0.5, -1.0), directional="true")
    _robot(world, spec)
    _object(world, spec)
    _hand(world, spec)
    _actuators(root, spec)
    _equalities(root)
    _sub(_sub(root, "sensor"), "rangefinder", name=RANGE_SENSOR, site=RANGE_SENSOR)
    return ET.tostring(root, encoding="unicode")
