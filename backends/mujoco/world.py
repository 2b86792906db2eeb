"""The handover scene in MuJoCo: the ``fsmcore.engine.interfaces`` implemented on ``mujoco``.

Stepping follows MuJoCo's split step so that every reading made at a control
tick is current: between two calls of ``MujocoWorld.step`` the data has been
through ``mj_step1`` (positions, velocities, contacts, sensors), and the
commands set at the tick take effect in the ``mj_step2`` that opens the next
call.
"""

from __future__ import annotations

import mujoco
import numpy as np
from typing_extensions import override

from backends import model as names
from backends.hand import ServoHand
from backends.mujoco import mjcf
from backends.mujoco.view import MujocoFrameRenderer, MujocoLiveView
from backends.world import EngineWorld
from fsmcore.engine.interfaces import FreeFlyer, Gripper, Partner
from fsmcore.engine.scene import partner_name
from fsmcore.engine.view import Camera, FrameRenderer, LiveView
from fsmcore.errors import ConfigError
from fsmcore.geometry import (
    Pose,
    Twist,
    Vector,
    as_vector,
    cross,
    mat_to_quat,
    norm,
    quat_to_mat,
)

_EQUALITY_ROWS = {
    int(mujoco.mjtEq.mjEQ_CONNECT): 3,
    int(mujoco.mjtEq.mjEQ_WELD): 6,
    int(mujoco.mjtEq.mjEQ_JOINT): 1,
}
"""Constraint rows each kind of active equality adds, at the start of MuJoCo's rows."""


def _site_pose(data: mujoco.MjData, site: int) -> Pose:
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, data.site_xmat[site])
    return Pose(data.site_xpos[site].copy(), quat)


def _site_twist(model: mujoco.MjModel, data: mujoco.MjData, site: int) -> Twist:
    velocity = np.empty(6)
    mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_SITE, site, velocity, 0)
    return Twist(velocity[3:], velocity[:3])


def _name_id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    index = int(mujoco.mj_name2id(model, kind, name))
    if index < 0:
        raise KeyError(f"the generated MuJoCo model has no {kind.name} named {name!r}")
    return index


_UNSTABLE_WARNINGS = (
    (mujoco.mjtWarning.mjWARN_BADQACC, "a bad acceleration and reset the state"),
    (mujoco.mjtWarning.mjWARN_BADQPOS, "a bad joint position and reset the state"),
    (mujoco.mjtWarning.mjWARN_BADQVEL, "a bad joint velocity and reset the state"),
    (mujoco.mjtWarning.mjWARN_BADCTRL, "a bad control and zeroed every actuator"),
)
"""MuJoCo's warnings (``data.warning`` counters) after which the state is not the physics any more."""


class MujocoFreeFlyer(FreeFlyer):
    """A robot's body, arm and flashlight, read from and commanded through ``MjData``.

    Args:
        world: the world being built.
        robot: which robot: ``robot`` (the first) or a partner's name; its readings are cached under it.
    """

    def __init__(self, world: MujocoWorld, robot: str = "robot") -> None:
        model = world.model
        start = names.prefix(robot)
        self._model = model
        self._data = world.data
        self._readings = world.readings.scoped(start)
        self._body = _name_id(model, mujoco.mjtObj.mjOBJ_BODY, start + names.ROBOT)
        self._site = _name_id(model, mujoco.mjtObj.mjOBJ_SITE, start + names.EE_SITE)
        self._flashlight = _name_id(model, mujoco.mjtObj.mjOBJ_SITE, start + names.FLASHLIGHT)
        free = int(model.body_jntadr[self._body])
        self._qpos = int(model.jnt_qposadr[free])
        dof = int(model.jnt_dofadr[free])
        joints = [start + name for name in names.ARM_JOINTS]
        arm = [_name_id(model, mujoco.mjtObj.mjOBJ_JOINT, name) for name in joints]
        self._arm_qpos = np.array([model.jnt_qposadr[j] for j in arm])
        self._dofs = np.concatenate((np.arange(dof, dof + 6), [model.jnt_dofadr[j] for j in arm]))
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))
        self._mass = np.zeros((model.nv, model.nv))
        self._signal = 0.0
        self._gripper = _name_id(model, mujoco.mjtObj.mjOBJ_BODY, start + names.GRIPPER)
        self._disturbance: tuple[Vector, Vector] | None = None
        self._locks = [_name_id(model, mujoco.mjtObj.mjOBJ_EQUALITY, mjcf.arm_lock(name)) for name in joints]
        self._arm_motors = [_name_id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, mjcf.arm_motor(name)) for name in joints]
        servos = {drive.joint: drive.gain for drive in world.neutral.arm_servos}
        self._servos = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, mjcf.arm_servo(name)) for name in joints]
        self._servo_gains = [servos.get(name, 0.0) for name in joints]
        self._set_servo_gains(0.0)

    def _body_rotation(self) -> Vector:
        return self._data.xmat[self._body].reshape(3, 3)

    def _to_world_rates(self, rows: Vector) -> Vector:
        """Rows of the free joint's body-frame angular velocity re-expressed in the world frame (a copy).

        ``qvel[dofs] = P v`` with ``P`` the identity but for ``R^T`` on the
        rotation: the forces and rows of ``P^T (...)`` turn by ``R``.
        """
        result = np.array(rows, dtype=float)
        result[3:6] = self._body_rotation() @ result[3:6]
        return result

    @override
    def base_pose(self) -> Pose:
        data = self._data
        return self._readings.get_or(
            "base_pose", lambda: Pose(data.xpos[self._body].copy(), data.xquat[self._body].copy())
        )

    def _base_twist(self) -> Twist:
        qvel = self._data.qvel
        start = int(self._dofs[0])
        return Twist(qvel[start : start + 3].copy(), self._body_rotation() @ qvel[start + 3 : start + 6])

    @override
    def base_twist(self) -> Twist:
        return self._readings.get_or("base_twist", self._base_twist)

    @override
    def ee_pose(self) -> Pose:
        return self._readings.get_or("ee_pose", lambda: _site_pose(self._data, self._site))

    @override
    def ee_twist(self) -> Twist:
        return self._readings.get_or("ee_twist", lambda: _site_twist(self._model, self._data, self._site))

    @override
    def arm_joint_positions(self) -> Vector:
        return self._data.qpos[self._arm_qpos].copy()

    def _jacobian(self) -> Vector:
        mujoco.mj_jacSite(self._model, self._data, self._jacp, self._jacr, self._site)
        jac = np.vstack((self._jacp[:, self._dofs], self._jacr[:, self._dofs]))
        return self._to_world_rates(jac.T).T

    @override
    def jacobian(self) -> Vector:
        return self._readings.array("jacobian", self._jacobian)

    def _mass_matrix(self) -> Vector:
        mujoco.mj_fullM(self._model, self._data, self._mass)
        rows = self._to_world_rates(self._mass[np.ix_(self._dofs, self._dofs)])
        return self._to_world_rates(rows.T).T

    @override
    def mass_matrix(self) -> Vector:
        return self._readings.array("mass_matrix", self._mass_matrix)

    @override
    def bias_forces(self) -> Vector:
        return self._readings.array("bias_forces", lambda: self._to_world_rates(self._data.qfrc_bias[self._dofs]))

    @override
    def generalized_velocity(self) -> Vector:
        return self._readings.array("velocity", lambda: self._to_world_rates(self._data.qvel[self._dofs]))

    @override
    def apply_base_wrench(self, force: Vector, torque: Vector) -> None:
        applied = self._data.xfrc_applied[self._body]
        applied[:3] = force
        applied[3:] = torque

    @override
    def apply_ee_disturbance(self, force: Vector, torque: Vector) -> None:
        wrench = (np.array(force, dtype=float), np.array(torque, dtype=float))
        self._disturbance = wrench if np.any(wrench[0]) or np.any(wrench[1]) else None
        self._data.xfrc_applied[self._gripper] = 0.0
        self.refresh_disturbance()

    def refresh_disturbance(self) -> None:
        """Re-express the end-effector disturbance at the gripper's centre of mass, which has moved since."""
        if self._disturbance is None:
            return
        force, torque = self._disturbance
        arm = self._data.site_xpos[self._site] - self._data.xipos[self._gripper]
        applied = self._data.xfrc_applied[self._gripper]
        applied[:3] = force
        applied[3:] = torque + cross(arm, force)

    @override
    def set_arm_locked(self, locked: bool) -> None:
        """Switch the joint equalities that hold the arm; locking re-targets them to the angles of now.

        ``mj_step1`` has already built this step's constraint rows: it runs again
        (positions and velocities are unchanged) so that the change holds from this step.
        """
        if self._servos_on:
            self._set_servo_gains(0.0)
        self._set_locks(locked)

    def _set_locks(self, locked: bool) -> None:
        for lock, address in zip(self._locks, self._arm_qpos, strict=True):
            if locked:
                # A one-joint equality holds q - qpos0 at its first polynomial coefficient.
                self._model.eq_data[lock, 0] = self._data.qpos[address] - self._model.qpos0[address]
            self._data.eq_active[lock] = int(locked)
        mujoco.mj_step1(self._model, self._data)

    def _set_servo_gains(self, scale: float) -> None:
        """Switch the velocity servos on (1) or off (0): off, a velocity actuator at rate 0 would still damp."""
        for actuator, gain in zip(self._servos, self._servo_gains, strict=True):
            if actuator >= 0:
                self._model.actuator_gainprm[actuator, 0] = scale * gain
                self._model.actuator_biasprm[actuator, 2] = -scale * gain
        self._servos_on = scale > 0.0

    @override
    def apply_arm_torques(self, torques: Vector) -> None:
        self._data.ctrl[self._arm_motors] = as_vector(torques, len(self._arm_motors), "arm torques")

    @override
    def drive_arm(self, rates: Vector) -> None:
        if min(self._servos) < 0:
            raise ConfigError("the paper's arm has no servos to drive; Astrobee's has (--arm astrobee)")
        self._data.ctrl[self._servos] = as_vector(rates, len(self._servos), "arm rates")
        if not self._servos_on:
            self._set_servo_gains(1.0)
            self._set_locks(False)

    @override
    def arm_servo_torques(self) -> Vector:
        if not self._servos_on:
            return np.zeros(len(self._servos))
        return self._data.actuator_force[self._servos].copy()

    @override
    def set_signal(self, level: float) -> None:
        self._signal = float(min(max(level, 0.0), 1.0))
        self._model.site_rgba[self._flashlight] = (0.2 + 0.8 * self._signal, 0.2 + 0.8 * self._signal, 0.1, 1.0)

    @override
    def signal_level(self) -> float:
        return self._signal


class MujocoGripper(Gripper):
    """A robot's two fingers' integrated-velocity drives, and its palm's sensor (``backends.palm``).

    Args:
        world: the world being built.
        robot: the free flyer the gripper is on (its name prefixes the fingers' names).
        name: that robot's name: ``robot`` (the first) or a partner's.
    """

    def __init__(self, world: MujocoWorld, robot: MujocoFreeFlyer, name: str = "robot") -> None:
        model = world.model
        spec = world.spec.robot.gripper
        self._data = world.data
        self._travel = spec.finger_travel
        self._speed = spec.finger_speed
        self._world = world
        self._robot = robot
        fingers = [names.prefix(name) + finger for finger in names.FINGERS]
        joints = [_name_id(model, mujoco.mjtObj.mjOBJ_JOINT, finger) for finger in fingers]
        self._qpos = [int(model.jnt_qposadr[j]) for j in joints]
        self._dofs = [int(model.jnt_dofadr[j]) for j in joints]
        self._actuators = np.array([_name_id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, finger) for finger in fingers])
        self._closed = True

    @override
    def open(self) -> None:
        self._closed = False
        self._data.ctrl[self._actuators] = self._speed

    @override
    def close(self) -> None:
        self._closed = True
        self._data.ctrl[self._actuators] = -self._speed

    @override
    def commanded_closed(self) -> bool:
        return self._closed

    @override
    def aperture(self) -> float:
        qpos = self._data.qpos
        opening = 0.5 * (qpos[self._qpos[0]] + qpos[self._qpos[1]]) / self._travel
        return min(max(float(opening), 0.0), 1.0)

    @override
    def finger_speed(self) -> float:
        qvel = self._data.qvel
        return max(abs(float(qvel[self._dofs[0]])), abs(float(qvel[self._dofs[1]])))

    @override
    def object_detected(self) -> bool:
        return self._world.object_in_palm(self._robot)


class MujocoHand(ServoHand):
    """The person's hand: world-anchored slides and hinges, each a force-limited position actuator."""

    def __init__(self, world: MujocoWorld) -> None:
        super().__init__(world.spec.layout.hand, world.spec.hand)
        model = world.model
        self._model = model
        self._data = world.data
        self._readings = world.readings
        self._site = _name_id(model, mujoco.mjtObj.mjOBJ_SITE, names.HAND_SITE)
        arm = [_name_id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name) for name in (*names.HAND_SLIDES, *names.HAND_HINGES)]
        pads = [_name_id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name) for name in names.HAND_PADS]
        if arm + pads != list(range(arm[0], arm[0] + len(arm) + len(pads))):
            raise RuntimeError("the hand's actuators must be consecutive in the generated model")
        self._actuators = slice(arm[0], arm[0] + len(arm) + len(pads))
        self._force = slice(arm[0], arm[0] + 3)
        pad_joints = [_name_id(model, mujoco.mjtObj.mjOBJ_JOINT, name) for name in names.HAND_PADS]
        self.pad_qpos = [int(model.jnt_qposadr[joint]) for joint in pad_joints]
        """The pad joints' addresses in ``qpos``."""

    @override
    def _set_targets(self, targets: list[float], slide_limits: list[float]) -> None:
        self._data.ctrl[self._actuators] = targets
        self._model.actuator_forcerange[self._force] = [[-limit, limit] for limit in slide_limits]

    @override
    def _pad_opening(self) -> float:
        qpos = self._data.qpos
        return float(0.5 * (qpos[self.pad_qpos[0]] + qpos[self.pad_qpos[1]]))

    @override
    def pose(self) -> Pose:
        return self._readings.get_or("hand_pose", lambda: _site_pose(self._data, self._site))

    @override
    def twist(self) -> Twist:
        return self._readings.get_or("hand_twist", lambda: _site_twist(self._model, self._data, self._site))

    @override
    def force(self) -> Vector:
        return self._data.actuator_force[self._force].copy()


class MujocoWorld(EngineWorld):
    """A handover scene built in MuJoCo from a ``SceneSpec``; headless."""

    robot: MujocoFreeFlyer
    gripper: MujocoGripper
    hand: MujocoHand
    speeds_of = "a joint"

    @override
    def _build(self) -> None:
        self.model = mujoco.MjModel.from_xml_string(mjcf.scene_xml(self.neutral, self.spec.timestep))
        self.data = mujoco.MjData(self.model)
        model = self.model
        for joint, angle in self.neutral.start.items():
            self.data.qpos[model.jnt_qposadr[_name_id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)]] = angle
        self._object_body = _name_id(model, mujoco.mjtObj.mjOBJ_BODY, names.OBJECT)
        self._object_geoms = frozenset(
            _name_id(model, mujoco.mjtObj.mjOBJ_GEOM, shape.name) for shape in self.neutral.object.shapes
        )
        free = int(model.body_jntadr[self._object_body])
        self._object_dof = int(model.jnt_dofadr[free])
        self._pad_of_geom = {
            _name_id(model, mujoco.mjtObj.mjOBJ_GEOM, pad): pad for pad in names.pad_graspers(self.spec)
        }
        self._equality_rows = [_EQUALITY_ROWS.get(kind, 0) for kind in model.eq_type.tolist()]
        """Constraint rows of each equality while active, in the model's order (unknown kinds 0: the check fails)."""
        self._warnings = self.data.warning.number
        """MuJoCo's warning counters: a view of the data, read at every step."""
        self._unstable_warnings = [int(warning) for warning, _ in _UNSTABLE_WARNINGS]
        self._welds = {
            holder: _name_id(model, mujoco.mjtObj.mjOBJ_EQUALITY, mjcf.grasp_weld(holder))
            for holder in self.neutral.grasp_links
        }
        self._grasper_body = {
            holder: _name_id(model, mujoco.mjtObj.mjOBJ_BODY, link) for holder, link in self.neutral.grasp_links.items()
        }
        self.robot = MujocoFreeFlyer(self)
        self.gripper = MujocoGripper(self, self.robot)
        self.hand = MujocoHand(self)
        names_ = [partner_name(index) for index in range(len(self.spec.layout.partners))]
        self._partner_robots = [MujocoFreeFlyer(self, name) for name in names_]
        self.partners = tuple(
            Partner(name, robot, MujocoGripper(self, robot, name))
            for name, robot in zip(names_, self._partner_robots, strict=True)
        )

    @override
    def _place_pads(self, opening: float) -> None:
        self.data.qpos[self.hand.pad_qpos] = opening

    @override
    def _sync(self) -> None:
        """The first half of MuJoCo's split step: positions, velocities, contacts and sensors of now."""
        mujoco.mj_step1(self.model, self.data)

    @override
    @property
    def time(self) -> float:
        return float(self.data.time)

    @override
    def _touching_pads(self) -> frozenset[str]:
        touching = set()
        count = self.data.ncon
        if count:
            objects, pad_of_geom = self._object_geoms, self._pad_of_geom
            for first, second in self.data.contact.geom[:count].tolist():
                other = second if first in objects else first if second in objects else None
                if other is not None:
                    pad = pad_of_geom.get(other)
                    if pad is not None:
                        touching.add(pad)
        return frozenset(touching)

    @override
    def _grasp_load(self, grasper: str) -> float:
        """Force the weld carries in the constraint solution of the last full step.

        Only valid between that step's solver and the next ``mj_step1``, which
        rebuilds the constraint rows.
        """
        data, weld = self.data, self._welds[grasper]
        row = 0
        for active, rows in zip(data.eq_active[:weld].tolist(), self._equality_rows, strict=False):
            if active:
                row += rows
        if data.efc_id[row] != weld or data.efc_type[row] != mujoco.mjtConstraint.mjCNSTR_EQUALITY:
            raise RuntimeError("MuJoCo's constraint rows are not in the documented order (equalities first)")
        return norm(data.efc_force[row : row + 3])

    @override
    def _engage(self, grasper: str) -> None:
        """Weld the object to the grasper where it is now."""
        data = self.data
        body = self._grasper_body[grasper]
        rotation = data.xmat[body].reshape(3, 3)
        relative_position = rotation.T @ (data.xpos[self._object_body] - data.xpos[body])
        relative_rotation = rotation.T @ data.xmat[self._object_body].reshape(3, 3)
        weld = self._welds[grasper]
        self.model.eq_data[weld, 3:6] = relative_position
        self.model.eq_data[weld, 6:10] = mat_to_quat(relative_rotation)
        data.eq_active[weld] = 1

    @override
    def _disengage(self, grasper: str) -> None:
        self.data.eq_active[self._welds[grasper]] = 0

    @override
    def _advance(self, steps: int) -> None:
        """The second half of the split step, then whole steps; the next ``_sync`` opens the next step."""
        model, data = self.model, self.data
        self.robot.refresh_disturbance()
        for robot in self._partner_robots:
            robot.refresh_disturbance()
        mujoco.mj_step2(model, data)
        if steps > 1:
            mujoco.mj_step(model, data, nstep=steps - 1)

    @override
    def _engine_warning(self) -> str | None:
        if not self._warnings[self._unstable_warnings].any():
            return None  # one numpy read per tick instead of one per warning
        for warning, what in _UNSTABLE_WARNINGS:
            if self._warnings[int(warning)] > 0:
                return f"MuJoCo reported {what} at t={self.data.time:.3f} s"
        return None

    @override
    def _speeds(self) -> Vector:
        return self.data.qvel

    @override
    def object_pose(self) -> Pose:
        data, body = self.data, self._object_body
        return self.readings.get_or("object_pose", lambda: Pose(data.xpos[body].copy(), data.xquat[body].copy()))

    @override
    def object_twist(self) -> Twist:
        qvel = self.data.qvel
        start = self._object_dof
        rotation = quat_to_mat(self.data.xquat[self._object_body])
        return Twist(qvel[start : start + 3].copy(), rotation @ qvel[start + 3 : start + 6])

    @override
    def close(self) -> None:
        """Nothing to release: MuJoCo's model and data are freed with this object."""

    def frame_renderer(self, width: int, height: int, camera: Camera) -> FrameRenderer:
        """Offscreen frames of this world (``fsmcore.engine.view.Viewable``)."""
        return MujocoFrameRenderer(self.model, self.data, width, height, camera)

    def live_view(self, camera: Camera) -> LiveView:
        """MuJoCo's interactive viewer on this world (``fsmcore.engine.view.Viewable``)."""
        return MujocoLiveView(self.model, self.data, camera)
