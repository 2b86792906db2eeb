"""Translate the engine-neutral ``backends.model`` links into URDF for PyBullet.

Each root link (the robot, the object, the person's arm) becomes one URDF
robot. A link's joint becomes the URDF joint to its parent; links without one
are fixed to their parent. Inertials are written as they are in the model (the
URDF must be loaded with ``URDF_USE_INERTIA_FROM_FILE``). URDF capsules lie along
z, so capsules along the model's x are turned by 90 degrees about y.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np

from backends.model import JointKind, Link, Shape
from fsmcore.kinematics import rpy_from_matrix

_KINDS = {JointKind.HINGE: "revolute", JointKind.SLIDE: "prismatic"}


def _fmt(values: object) -> str:
    return " ".join(f"{float(v):.9g}" for v in np.asarray(values, dtype=float).reshape(-1))


def _origin(parent: ET.Element, position: object, rpy: object = (0.0, 0.0, 0.0)) -> None:
    ET.SubElement(parent, "origin", xyz=_fmt(position), rpy=_fmt(rpy))


def _geometry(parent: ET.Element, shape: Shape) -> None:
    geometry = ET.SubElement(parent, "geometry")
    if shape.kind == "capsule":
        radius, half_length = shape.size
        ET.SubElement(geometry, "capsule", radius=_fmt(radius), length=_fmt(2.0 * half_length))
    else:
        ET.SubElement(geometry, "box", size=_fmt(2.0 * np.asarray(shape.size)))


def _shape(link: ET.Element, shape: Shape) -> None:
    rpy = (0.0, math.pi / 2.0, 0.0) if shape.kind == "capsule" else (0.0, 0.0, 0.0)
    for tag in ("visual", "collision"):
        element = ET.SubElement(link, tag, name=shape.name)
        _origin(element, shape.position, rpy)
        _geometry(element, shape)
        if tag == "visual":
            material = ET.SubElement(element, "material", name=f"{shape.name}_colour")
            ET.SubElement(material, "color", rgba=_fmt(shape.rgba))


def _link(robot: ET.Element, link: Link) -> None:
    element = ET.SubElement(robot, "link", name=link.name)
    inertial = ET.SubElement(element, "inertial")
    _origin(inertial, link.inertial.center)
    ET.SubElement(inertial, "mass", value=_fmt(link.inertial.mass))
    ixx, iyy, izz = link.inertial.diagonal
    ET.SubElement(inertial, "inertia", ixx=_fmt(ixx), iyy=_fmt(iyy), izz=_fmt(izz), ixy="0", ixz="0", iyz="0")
    for shape in link.shapes:
        _shape(element, shape)


def _joint(robot: ET.Element, parent: Link, child: Link) -> None:
    joint = child.joint
    kind = "fixed" if joint is None else _KINDS[joint.kind]
    element = ET.SubElement(robot, "joint", name=joint.name if joint else f"{child.name}_mount", type=kind)
    ET.SubElement(element, "parent", link=parent.name)
    ET.SubElement(element, "child", link=child.name)
    _origin(element, child.pose.position, rpy_from_matrix(child.pose.rotation))
    if joint is not None:
        ET.SubElement(element, "axis", xyz=_fmt(joint.axis))
        lower, upper = joint.limits if joint.limits is not None else (-1e3, 1e3)
        ET.SubElement(element, "limit", lower=_fmt(lower), upper=_fmt(upper), effort="1000", velocity="100")
        ET.SubElement(element, "dynamics", damping=_fmt(joint.damping), friction="0")


def _tree(robot: ET.Element, link: Link) -> None:
    _link(robot, link)
    for child in link.children:
        _joint(robot, link, child)
        _tree(robot, child)


def urdf(root: Link) -> str:
    """The URDF text of the tree under ``root``; the root's own pose is where it is loaded, not part of it."""
    robot = ET.Element("robot", name=root.name)
    _tree(robot, root)
    return ET.tostring(robot, encoding="unicode")
