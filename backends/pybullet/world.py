"""The handover scene in PyBullet: the ``fsmcore.engine.interfaces`` implemented on ``pybullet``.

Each world is its own physics client (DIRECT by default, GUI on request), so a
fresh world is a fresh simulation: PyBullet's ``restoreState`` does not restore
contact caches. The bodies come from ``backends.model`` through URDF.

What PyBullet needs that MuJoCo does not:

* external forces are cleared after every ``stepSimulation``, so the thruster
  wrench (and any end-effector disturbance) is applied again before each step,
  and so are the servo torques (``backends.pybullet.servos``);
* the arm joints are held at their set-point by stiff joint motors;
* the mass matrix and Jacobian come in the body's frame with the body's angular
  coordinates first, and inverse dynamics returns the body's forces with the
  linear part first; they are rotated into the world frame and reordered here.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
from typing_extensions import override

from backends import model as names
from backends.hand import ServoHand
from backends.pybullet.bodies import Body, load, wxyz, xyzw
from backends.pybullet.engine import pb
from backends.pybullet.servos import FingerBank, ServoBank
from backends.pybullet.view import PybulletFrameRenderer, PybulletLiveView, ViewHandles
from backends.world import EngineWorld
from fsmcore.engine.interfaces import FreeFlyer, Gripper, Partner
from fsmcore.engine.scene import SceneSpec, partner_name
from fsmcore.engine.view import Camera, FrameRenderer, LiveView
from fsmcore.errors import ConfigError
from fsmcore.geometry import Pose, Twist, Vector, as_vector, cross, norm, quat_to_mat

_TOUCH_DISTANCE = 5e-4
"""Contact points closer than this (m) count as touching; PyBullet also reports nearby ones."""
_LOCK_TORQUE = 100.0
"""Torque limit (N m) of the zero-velocity motors that lock the arm joints."""
_MAX_GRASP_FORCE = 1000.0
"""Force limit (N) of a grasp constraint; the grasp latch breaks it far below this."""


class PybulletFreeFlyer(FreeFlyer):
    """A robot's body, arm and flashlight in PyBullet.

    Args:
        world: the world being built.
        body: the robot's multibody (the first robot's, or a partner's).
        robot: its name, ``robot`` or a partner's: it prefixes the names of its links and its readings.
    """

    def __init__(self, world: PybulletWorld, body: Body, robot: str = "robot") -> None:
        start = names.prefix(robot)
        self._readings = world.readings.scoped(start)
        self._client = world.client
        self._body = body
        self._gripper = body.links[start + names.GRIPPER]
        self._ee_offset = np.array(world.neutral.site(names.GRIPPER, names.EE_SITE))
        self._arm = [body.joints[start + name] for name in names.ARM_JOINTS]
        self._v_index = [body.movable.index(joint) + 6 for joint in self._arm]
        self._arm_selection = np.zeros((6 + len(body.movable), 6 + len(self._arm)))
        """``_selection``'s arm columns, which never change (its body block is filled in every tick)."""
        for column, index in enumerate(self._v_index):
            self._arm_selection[index, 6 + column] = 1.0
        self._signal = 0.0
        self._disturbance: tuple[Vector, Vector] | None = None
        self.wrench = ([0.0] * 3, [0.0] * 3)
        """The thruster force and torque (world frame) applied before every physics step, as lists for PyBullet."""
        self._arm_torques = [0.0] * len(self._arm)
        servos = {drive.joint: drive for drive in world.neutral.arm_servos}
        self._servos = [servos.get(start + name) for name in names.ARM_JOINTS]
        self._arm_driven = False
        self._arm_locked = False
        self.set_arm_locked(True)

    @property
    def body(self) -> Body:
        """The robot's multibody."""
        return self._body

    def _rotation(self) -> Vector:
        # The pose's own cached matrix: whoever else reads the base's rotation this tick shares it.
        return self.base_pose().rotation

    @override
    def base_pose(self) -> Pose:
        return self._readings.get_or("base_pose", self._body.base_pose)

    @override
    def base_twist(self) -> Twist:
        return self._readings.get_or("base_twist", self._body.base_twist)

    def gripper_link_state(self) -> tuple[Vector, Vector, Vector, Vector, Vector]:
        """The gripper link's centre of mass, velocities and frame (``Body.link_state``)."""
        return self._readings.get_or("gripper_state", lambda: self._body.link_state(self._gripper))

    @override
    def ee_pose(self) -> Pose:
        def read() -> Pose:
            _, _, _, position, orientation = self.gripper_link_state()
            return Pose(position + quat_to_mat(orientation) @ self._ee_offset, orientation)

        return self._readings.get_or("ee_pose", read)

    @override
    def ee_twist(self) -> Twist:
        def read() -> Twist:
            com, linear, angular, _, _ = self.gripper_link_state()
            return Twist(linear + cross(angular, self.ee_pose().position - com), angular)

        return self._readings.get_or("ee_twist", read)

    @override
    def arm_joint_positions(self) -> Vector:
        positions, _ = self.movable_joint_states()
        return np.array([positions[index - 6] for index in self._v_index])

    def movable_joint_states(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Positions and velocities of every movable joint (arm and fingers), in PyBullet's order."""

        def read() -> tuple[tuple[float, ...], tuple[float, ...]]:
            positions, velocities, _, _ = zip(
                *pb.getJointStates(self._body.id, self._body.movable, physicsClientId=self._client), strict=True
            )
            return positions, velocities

        return self._readings.get_or("joints", read)

    def _body_map(self) -> Vector:
        """``W`` with ``[omega_b^b; v_b^b] = W [v; omega]``: PyBullet's body coordinates from the world's."""

        def build() -> Vector:
            rotation_t = self._rotation().T
            transform = np.zeros((6, 6))
            transform[:3, 3:] = rotation_t
            transform[3:, :3] = rotation_t
            return transform

        return self._readings.array("body_map", build)

    def _selection(self) -> Vector:
        """``P`` with PyBullet's generalised velocity ``= P v`` (``v``: body and arm; the fingers' columns are 0)."""

        def build() -> Vector:
            selection = self._arm_selection.copy()
            selection[:6, :6] = self._body_map()
            return selection

        return self._readings.array("selection", build)

    @override
    def jacobian(self) -> Vector:
        return self._readings.array("jacobian", self._jacobian)

    def _jacobian(self) -> Vector:
        positions, _ = self.movable_joint_states()
        zeros = [0.0] * len(positions)
        linear, angular = pb.calculateJacobian(
            self._body.id,
            self._gripper,
            self._ee_offset.tolist(),
            positions,
            zeros,
            zeros,
            physicsClientId=self._client,
        )
        rotation = self._rotation()
        return np.vstack((rotation @ np.array(linear), rotation @ np.array(angular))) @ self._selection()

    @override
    def mass_matrix(self) -> Vector:
        return self._readings.array("mass_matrix", self._mass_matrix)

    def _mass_matrix(self) -> Vector:
        positions, _ = self.movable_joint_states()
        mass = np.array(pb.calculateMassMatrix(self._body.id, positions, physicsClientId=self._client))
        selection = self._selection()
        return np.asarray(selection.T @ mass @ selection)

    @override
    def bias_forces(self) -> Vector:
        return self._readings.array("bias_forces", self._bias_forces)

    def _bias_forces(self) -> Vector:
        positions, velocities = self.movable_joint_states()
        pose, twist = self.base_pose(), self.base_twist()
        q = [*pose.position.tolist(), *xyzw(pose.quaternion), *positions]
        qdot = [*(self._body_map() @ twist.as_vector()).tolist(), *velocities]
        forces = np.array(
            pb.calculateInverseDynamics(self._body.id, q, qdot, [0.0] * len(qdot), physicsClientId=self._client)
        )
        rotation = self._rotation()
        return np.concatenate((rotation @ forces[:3], rotation @ forces[3:6], forces[self._v_index]))

    @override
    def generalized_velocity(self) -> Vector:
        def read() -> Vector:
            _, velocities = self.movable_joint_states()
            twist = self.base_twist()
            return np.concatenate((twist.linear, twist.angular, [velocities[index - 6] for index in self._v_index]))

        return self._readings.array("velocity", read)

    @override
    def apply_base_wrench(self, force: Vector, torque: Vector) -> None:
        self.wrench = (np.asarray(force, dtype=float).tolist(), np.asarray(torque, dtype=float).tolist())

    @override
    def apply_ee_disturbance(self, force: Vector, torque: Vector) -> None:
        wrench = (np.array(force, dtype=float), np.array(torque, dtype=float))
        self._disturbance = wrench if np.any(wrench[0]) or np.any(wrench[1]) else None

    def apply_forces(self) -> None:
        """Apply the thruster wrench and any disturbance for the next physics step.

        Runs before every physics step, so the client is passed by position (PyBullet parses that faster).
        The force acts at the base's centre of mass read now: Bullet takes its lever from that very point,
        exactly zero.
        """
        body, client = self._body.id, self._client
        position, _ = pb.getBasePositionAndOrientation(body, client)
        force, torque = self.wrench
        pb.applyExternalForce(body, -1, force, position, pb.WORLD_FRAME, client)
        pb.applyExternalTorque(body, -1, torque, pb.WORLD_FRAME, client)
        if not (self._arm_locked or self._arm_driven):
            # Locked or driven, the joints' motors hold them and absorb any torque; a joint has one control mode.
            pb.setJointMotorControlArray(
                body, self._arm, pb.TORQUE_CONTROL, forces=self._arm_torques, physicsClientId=client
            )
        if self._disturbance is not None:
            push, twist = self._disturbance
            point = self.ee_pose().position
            pb.applyExternalForce(
                body, self._gripper, push.tolist(), point.tolist(), pb.WORLD_FRAME, physicsClientId=client
            )
            pb.applyExternalTorque(body, self._gripper, twist.tolist(), pb.WORLD_FRAME, physicsClientId=client)

    @override
    def set_arm_locked(self, locked: bool) -> None:
        """Hold the arm joints still with zero-velocity motors, or switch the motors off.

        A velocity motor is a velocity constraint with a force limit: it locks a
        joint where it is, rigidly. (A position motor would also pull the joint
        back to a set-point, by position-level corrections that move it without
        momentum, and Eq. 14 would no longer hold.)
        """
        pb.setJointMotorControlArray(
            self._body.id,
            self._arm,
            pb.VELOCITY_CONTROL,
            targetVelocities=[0.0] * len(self._arm),
            forces=[_LOCK_TORQUE if locked else 0.0] * len(self._arm),
            physicsClientId=self._client,
        )
        self._arm_locked = locked
        self._arm_driven = False

    @override
    def apply_arm_torques(self, torques: Vector) -> None:
        self._arm_torques = as_vector(torques, len(self._arm), "arm torques").tolist()

    @override
    def drive_arm(self, rates: Vector) -> None:
        """The same velocity motors as the lock, at the commanded rates (clamped) and the servos' torque limit."""
        commanded = as_vector(rates, len(self._arm), "arm rates")
        servos = [servo for servo in self._servos if servo is not None]
        if len(servos) != len(self._arm):
            raise ConfigError("the paper's arm has no servos to drive; Astrobee's has (--arm astrobee)")
        pb.setJointMotorControlArray(
            self._body.id,
            self._arm,
            pb.VELOCITY_CONTROL,
            targetVelocities=[
                min(max(rate, -servo.speed), servo.speed) for rate, servo in zip(commanded, servos, strict=True)
            ],
            forces=[servo.limit for servo in servos],
            physicsClientId=self._client,
        )
        self._arm_locked = False
        self._arm_driven = True

    @override
    def arm_servo_torques(self) -> Vector:
        if not self._arm_driven:
            return np.zeros(len(self._arm))
        states = pb.getJointStates(self._body.id, self._arm, physicsClientId=self._client)
        return np.array([state[3] for state in states])

    @override
    def set_signal(self, level: float) -> None:
        self._signal = float(min(max(level, 0.0), 1.0))

    @override
    def signal_level(self) -> float:
        return self._signal


class PybulletGripper(Gripper):
    """A robot's two fingers whose set-point moves at the finger speed, and its palm's sensor (``backends.palm``).

    Args:
        world: the world being built.
        robot: the free flyer the gripper is on (its readings are the gripper's).
    """

    def __init__(self, world: PybulletWorld, robot: PybulletFreeFlyer) -> None:
        body = robot.body
        drives = [drive for drive in world.neutral.fingers if drive.joint in body.joints]
        joints = [body.joints[drive.joint] for drive in drives]
        self._in_movable = [body.movable.index(joint) for joint in joints]
        """Where each finger is in the robot's movable joints, whose states the robot reads once a tick."""
        self.drives = FingerBank(body, drives, body.joint_inertia(joints), world.spec.timestep)
        self._travel = drives[0].travel
        self._world = world
        self._robot = robot

    @override
    def open(self) -> None:
        self.drives.closing = False

    @override
    def close(self) -> None:
        self.drives.closing = True

    @override
    def commanded_closed(self) -> bool:
        return self.drives.closing

    def _finger_states(self) -> tuple[list[float], list[float]]:
        """The fingers' positions and velocities, picked from the robot's reading of all its joints (one query)."""
        positions, velocities = self._robot.movable_joint_states()
        return [positions[index] for index in self._in_movable], [velocities[index] for index in self._in_movable]

    @override
    def aperture(self) -> float:
        left, right = self._finger_states()[0]
        return min(max(0.5 * (left + right) / self._travel, 0.0), 1.0)

    @override
    def finger_speed(self) -> float:
        return max(abs(velocity) for velocity in self._finger_states()[1])

    @override
    def object_detected(self) -> bool:
        return self._world.object_in_palm(self._robot)


class PybulletHand(ServoHand):
    """The person's arm chain and pads, each joint one of the model's force-limited servos."""

    def __init__(self, world: PybulletWorld) -> None:
        super().__init__(world.spec.layout.hand, world.spec.hand)
        self._readings = world.readings
        self._body = world.hand_body
        joints = [self._body.joints[servo.joint] for servo in world.neutral.servos]
        self.servos = ServoBank(self._body, world.neutral.servos, self._body.joint_inertia(joints), world.spec.timestep)
        self.pads = [self._body.joints[name] for name in names.HAND_PADS]
        """The pad joints' indices."""
        self._palm = self._body.links[names.HAND_PALM]

    @override
    def _set_targets(self, targets: list[float], slide_limits: list[float]) -> None:
        self.servos.command(targets, slide_limits)

    @override
    def _pad_opening(self) -> float:
        (left, _), (right, _) = self._body.joint_states(self.pads)
        return 0.5 * (left + right)

    def _palm_state(self) -> tuple[Vector, Vector, Vector, Vector, Vector]:
        return self._readings.get_or("palm_state", lambda: self._body.link_state(self._palm))

    @override
    def pose(self) -> Pose:
        def read() -> Pose:
            _, _, _, position, orientation = self._palm_state()
            return Pose(position, orientation)

        # One pose a tick, so that its rotation matrix (cached on it) is computed once for all its readers.
        return self._readings.get_or("palm_pose", read)

    @override
    def twist(self) -> Twist:
        def read() -> Twist:
            com, linear, angular, position, _ = self._palm_state()
            return Twist(linear + cross(angular, position - com), angular)

        return self._readings.get_or("palm_twist", read)

    @override
    def force(self) -> Vector:
        return np.array(self.servos.forces[:3])


class PybulletWorld(EngineWorld):
    """A handover scene built in PyBullet from a ``SceneSpec``.

    Args:
        spec: the scene.
        gui: open PyBullet's GUI window instead of running headless (DIRECT).
    """

    robot: PybulletFreeFlyer
    gripper: PybulletGripper
    hand: PybulletHand
    speeds_of = "a body"

    def __init__(self, spec: SceneSpec, gui: bool = False) -> None:
        self._gui = gui
        super().__init__(spec)

    @override
    def _build(self) -> None:
        self.client = pb.connect(pb.GUI if self._gui else pb.DIRECT)
        client = self.client
        pb.setGravity(0.0, 0.0, 0.0, physicsClientId=client)
        pb.setPhysicsEngineParameter(
            fixedTimeStep=self.spec.timestep, numSubSteps=0, deterministicOverlappingPairs=1, physicsClientId=client
        )
        with tempfile.TemporaryDirectory() as folder:
            self.robot_body = load(client, Path(folder), self.neutral.robot, fixed=False)
            self.object_body = load(client, Path(folder), self.neutral.object, fixed=False)
            self.hand_body = load(client, Path(folder), self.neutral.hand, fixed=True)
            partner_bodies = [load(client, Path(folder), partner, fixed=False) for partner in self.neutral.partners]
        self._time = 0.0
        for body in (self.robot_body, *partner_bodies):
            for joint, angle in self.neutral.start.items():
                if joint in body.joints:  # a partner's joints carry its prefix, so each lands on its own body
                    pb.resetJointState(body.id, body.joints[joint], angle, physicsClientId=client)
        partner_names = [partner_name(index) for index in range(len(partner_bodies))]
        owners = {
            "robot": self.robot_body,
            "human": self.hand_body,
            **dict(zip(partner_names, partner_bodies, strict=True)),
        }
        self._pads = {
            (owners[grasper].id, owners[grasper].links[pad]): pad
            for pad, grasper in names.pad_graspers(self.spec).items()
        }
        self._grasper = {
            holder: (owners[holder].id, owners[holder].links[link]) for holder, link in self.neutral.grasp_links.items()
        }
        self._constraints: dict[str, int] = {}
        self.robot = PybulletFreeFlyer(self, self.robot_body)
        self.gripper = PybulletGripper(self, self.robot)
        self.hand = PybulletHand(self)
        self.partner_bodies = partner_bodies
        self._crew: list[tuple[PybulletGripper, PybulletFreeFlyer]] = []
        """Each partner's gripper and robot, as this engine built them."""
        for name, body in zip(partner_names, partner_bodies, strict=True):
            robot = PybulletFreeFlyer(self, body, name)
            self._crew.append((PybulletGripper(self, robot), robot))
        self.partners = tuple(
            Partner(name, robot, gripper) for name, (gripper, robot) in zip(partner_names, self._crew, strict=True)
        )

    @override
    def _place_pads(self, opening: float) -> None:
        for joint in self.hand.pads:
            pb.resetJointState(self.hand_body.id, joint, opening, physicsClientId=self.client)
        pb.performCollisionDetection(physicsClientId=self.client)

    @property
    @override
    def time(self) -> float:
        return self._time

    @override
    def _touching_pads(self) -> frozenset[str]:
        touching = set()
        for contact in pb.getContactPoints(bodyA=self.object_body.id, physicsClientId=self.client):
            if contact[8] <= _TOUCH_DISTANCE:
                pad = self._pads.get((contact[2], contact[4]))
                if pad is not None:
                    touching.add(pad)
        return frozenset(touching)

    @override
    def _engage(self, grasper: str) -> None:
        """Fix the object to the grasper where it is now (constraint frames are centre-of-mass frames)."""
        body, link = self._grasper[grasper]
        state = pb.getLinkState(body, link, computeForwardKinematics=1, physicsClientId=self.client)
        relative = Pose(np.array(state[0]), wxyz(state[1])).inverse().compose(self.object_body.com_pose())
        constraint = pb.createConstraint(
            body,
            link,
            self.object_body.id,
            -1,
            pb.JOINT_FIXED,
            [0.0, 0.0, 0.0],
            relative.position.tolist(),
            [0.0, 0.0, 0.0],
            xyzw(relative.quaternion),
            [0.0, 0.0, 0.0, 1.0],
            physicsClientId=self.client,
        )
        pb.changeConstraint(constraint, maxForce=_MAX_GRASP_FORCE, physicsClientId=self.client)
        self._constraints[grasper] = constraint

    @override
    def _disengage(self, grasper: str) -> None:
        pb.removeConstraint(self._constraints.pop(grasper), physicsClientId=self.client)

    @override
    def _advance(self, steps: int) -> None:
        """Apply the drives, servos and forces again before each step: Bullet clears them after one."""
        client, dt = self.client, self.spec.timestep
        # The bound methods, looked up once per tick rather than once per physics step (still at every call, so
        # a profiler's wrapper on ``pb.stepSimulation``, as benchmarks/episode_speed.py installs, is seen).
        fingers, servos = self.gripper.drives, self.hand.servos
        move_fingers, drive_fingers, drive_hand, push_robot = (
            fingers.advance,
            fingers.apply,
            servos.apply,
            self.robot.apply_forces,
        )
        partners = [(gripper.drives.advance, gripper.drives.apply, robot.apply_forces) for gripper, robot in self._crew]
        step = pb.stepSimulation
        for _ in range(steps):
            move_fingers(dt)
            drive_fingers()
            drive_hand()
            push_robot()
            for move_partner, drive_partner, push_partner in partners:
                move_partner(dt)
                drive_partner()
                push_partner()
            step(client)
        self._time += steps * dt

    @override
    def _grasp_load(self, grasper: str) -> float:
        forces = pb.getConstraintState(self._constraints[grasper], physicsClientId=self.client)
        return norm(np.array(forces[:3])) if forces else 0.0

    @override
    def _speeds(self) -> Vector:
        robot, obj = self.robot.base_twist(), self.object_twist()
        _, joints = self.robot.movable_joint_states()
        speeds: list[Vector | tuple[float, ...]] = [robot.linear, robot.angular, obj.linear, obj.angular, joints]
        for _, partner in self._crew:
            twist = partner.base_twist()
            speeds.extend((twist.linear, twist.angular, partner.movable_joint_states()[1]))
        return np.concatenate(speeds)

    @override
    def object_pose(self) -> Pose:
        return self.readings.get_or("object_pose", self.object_body.base_pose)

    @override
    def object_twist(self) -> Twist:
        return self.readings.get_or("object_twist", self.object_body.base_twist)

    @override
    def close(self) -> None:
        if pb.isConnected(physicsClientId=self.client):
            pb.disconnect(physicsClientId=self.client)

    def frame_renderer(self, width: int, height: int, camera: Camera) -> FrameRenderer:
        """TinyRenderer frames of this world (``fsmcore.engine.view.Viewable``)."""
        return PybulletFrameRenderer(self._view_handles(), width, height, camera)

    def live_view(self, camera: Camera) -> LiveView:
        """PyBullet's GUI on a mirror of this world (``fsmcore.engine.view.Viewable``)."""
        return PybulletLiveView(self._view_handles(), camera)

    def _view_handles(self) -> ViewHandles:
        return ViewHandles(
            self.client,
            self.robot,
            (
                (self.robot_body, self.neutral.robot),
                (self.object_body, self.neutral.object),
                (self.hand_body, self.neutral.hand),
                *zip(self.partner_bodies, self.neutral.partners, strict=True),
            ),
            self.neutral.site(names.ROBOT, names.FLASHLIGHT),
        )
