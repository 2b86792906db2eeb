"""The robot as the handover sees it: moves, holds, impedance control and the signal.

``Robot`` wraps a backend's ``FreeFlyer`` with the engine-free controllers. Its
command methods only choose what to do; ``tick`` runs once per control tick,
evaluates the active controller, has the propulsion produce its wrench
(``propulsion``: exactly, or as Astrobee's nozzles can) and applies what is
produced (and, in whole-body impedance control, the arm's torques or rates), which
then holds until the next tick. The arm is locked except during whole-body
impedance control and while its joints move to a goal (``move_arm``, as
Astrobee's perching arm deploys and stows). Astrobee's arm is driven through its
velocity servos only, by one path (``_drive_arm``): the goal's position loop or
the whole-body law's admittance choose the rates (``fsmcore.control.arm``).
"""

from __future__ import annotations

import enum
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from fsmcore.control.arm import Admittance, ArmGoal
from fsmcore.control.impedance import ImpedanceController, ImpedanceGains, ImpedanceState, WholeBody
from fsmcore.control.motion import (
    FOLLOW_SHARE,
    FrameReading,
    MotionLimits,
    PoseTracker,
    Reference,
    StraightLine,
    TrackingGains,
    carried,
)
from fsmcore.control.propulsion import IdealPropulsion, Propulsion, Thrust
from fsmcore.control.thrust_share import shared_scale
from fsmcore.engine.interfaces import FreeFlyer
from fsmcore.errors import ConfigError
from fsmcore.geometry import Pose, Twist, Vector, as_vector, cross, norm


class RobotMode(enum.Enum):
    """Which controller drives the thrusters."""

    HOLD = "hold"
    MOVE = "move"
    IMPEDANCE = "impedance"


@dataclass(frozen=True)
class Arrival:
    """Tolerances for "arrived": position (m), speed (m/s), angle (rad)."""

    position: float = 0.005
    speed: float = 0.005
    angle: float = 0.02


class Robot:
    """High-level commands on a backend's free flyer.

    Args:
        plant: the backend's robot.
        limits: free-flight speed and acceleration limits.
        propulsion: turns the commanded wrench into the produced one; None for ``IdealPropulsion`` (the paper's).
        tracking: tracking gains for moves and holds.
        arrival: tolerances of ``arrived``.
    """

    def __init__(
        self,
        plant: FreeFlyer,
        limits: MotionLimits | None = None,
        propulsion: Propulsion | None = None,
        tracking: TrackingGains | None = None,
        arrival: Arrival | None = None,
    ) -> None:
        self.plant = plant
        self.limits = limits or MotionLimits()
        self.propulsion = propulsion or IdealPropulsion()
        self.arrival = arrival or Arrival()
        inertia = plant.mass_matrix()[:6, :6]
        rotation = plant.base_pose().rotation
        self._tracker = PoseTracker(
            float(inertia[0, 0]), rotation.T @ inertia[3:6, 3:6] @ rotation, tracking or TrackingGains()
        )
        self.mode = RobotMode.HOLD
        self._legs: list[StraightLine] = []
        self._hold = plant.base_pose()
        self._frame: FrameReading | None = None
        """The moving frame the legs and the hold are given in (``follow_ee_through``); None: the world."""
        self._impedance: ImpedanceController | None = None
        self.last_wrench = np.zeros(6)
        """The wrench the controller commanded at the last ``tick`` (force, torque; world frame)."""
        self.last_thrust = Thrust(np.zeros(3), np.zeros(3), np.zeros(6), saturated=False)
        """What the propulsion produced at the last ``tick`` (nothing before the first)."""
        self.last_tick: float | None = None
        """Simulated time of the last ``tick`` (None before the first)."""
        self.last_ee_velocity = np.zeros(3)
        """End-effector linear velocity (m/s, world) read at the last ``tick``."""
        self.last_impedance: ImpedanceState | None = None
        self._arm: ArmGoal | None = None
        self._admittance: Admittance | None = None

    def _base_pose_for_ee(self, ee_target: Pose) -> Pose:
        """Body pose that puts the end-effector at ``ee_target``, the arm as it is now."""
        base_to_ee = self.plant.base_pose().inverse().compose(self.plant.ee_pose())
        return ee_target.compose(base_to_ee.inverse())

    def move_ee_through(self, waypoints: Sequence[Pose], now: float) -> None:
        """Fly the end-effector through ``waypoints`` in order, stopping at each."""
        self._plan(waypoints, now, self.plant.base_pose(), self.limits, None)

    def follow_ee_through(self, waypoints: Sequence[Pose], frame: FrameReading, now: float) -> None:
        """Fly the end-effector through ``waypoints`` given in a moving ``frame``, stopping at each in that frame.

        ``frame`` is read at every ``tick``: the legs are straight lines in it, carried by its motion
        (``fsmcore.control.motion.carried``), so the robot matches the frame's velocity while it closes
        in, and then holds the last waypoint as the frame moves on. The legs keep to what the frame's
        motion at the start leaves of the flight limits (``MotionLimits.following``); a frame faster
        than that gets what ``FOLLOW_SHARE`` keeps of them (whoever follows it should have checked
        ``can_follow``).
        """
        pose, motion = frame()
        drift, spin = self._frame_motion(pose, motion)
        slowest = replace(
            self.limits,
            speed=(1.0 - FOLLOW_SHARE) * self.limits.speed,
            angular_speed=(1.0 - FOLLOW_SHARE) * self.limits.angular_speed,
        )
        limits = self.limits.following(drift, spin) or slowest
        self._plan(waypoints, now, pose.inverse().compose(self.plant.base_pose()), limits, frame)

    def can_follow(self, frame: FrameReading) -> bool:
        """The frame moves slowly enough for the robot to close in on it within its flight limits."""
        pose, motion = frame()
        return self.limits.following(*self._frame_motion(pose, motion)) is not None

    def _frame_motion(self, pose: Pose, motion: Twist) -> tuple[float, float]:
        """How fast a frame at ``pose`` moving with ``motion`` carries the body along (m/s), and turns (rad/s)."""
        arm = self.plant.base_pose().position - pose.position
        return norm(motion.linear + cross(motion.angular, arm)), norm(motion.angular)

    def _plan(
        self, waypoints: Sequence[Pose], now: float, start: Pose, limits: MotionLimits, frame: FrameReading | None
    ) -> None:
        """Legs from the body's ``start`` through the body poses of ``waypoints``, in ``frame`` (None: the world)."""
        if not waypoints:
            raise ConfigError("a move needs at least one waypoint")
        self._end_impedance()
        self._legs = []
        leg_start = now
        for waypoint in waypoints:
            goal = self._base_pose_for_ee(waypoint)
            leg = StraightLine(start, goal, limits, leg_start)
            self._legs.append(leg)
            start, leg_start = goal, leg.end_time
        self._hold = self._legs[-1].goal
        self._frame = frame
        self.mode = RobotMode.MOVE

    def _end_impedance(self) -> None:
        """Drop the impedance controller; after whole-body control, stop the arm's motors or servos and lock it."""
        whole_body = None if self._impedance is None else self._impedance.whole_body
        if whole_body is not None:
            if whole_body.servo_speed is None:
                self.plant.apply_arm_torques(np.zeros(len(self.plant.arm_joint_positions())))
            self.plant.set_arm_locked(True)
        self._impedance = None
        self._admittance = None

    def hold(self) -> None:
        """Keep the body where it is now."""
        self._end_impedance()
        self._legs = []
        self._hold = self.plant.base_pose()
        self._frame = None
        self.mode = RobotMode.HOLD

    def impedance_on(
        self, gains: ImpedanceGains, setpoint: Pose | None = None, whole_body: WholeBody | None = None
    ) -> None:
        """Switch to impedance control (Eq. 13) about ``setpoint`` (default: where the end-effector is).

        With ``whole_body`` the arm is freed and driven too (by torques, or by its servos from the next
        ``tick``); otherwise it stays locked (Eq. 16). An arm still moving (``move_arm``) stops and
        locks where it is.
        """
        if self._arm is not None:
            self._stop_arm()
        self._end_impedance()
        self._legs = []
        self._frame = None
        target = setpoint or self.plant.ee_pose()
        if whole_body is not None:
            speed = whole_body.servo_speed
            if speed is None:  # a torque-driven arm: the law's torques move it freed
                self.plant.set_arm_locked(False)
            else:
                self._admittance = Admittance(whole_body.joint_damping, speed, whole_body.load_time_constant)
        self._impedance = ImpedanceController(gains, target, whole_body)
        self.mode = RobotMode.IMPEDANCE

    def move_arm(self, goal: Vector, speed: float, gain: float) -> None:
        """Drive the arm joints to ``goal`` (rad) through their velocity servos, at up to ``speed`` (rad/s).

        The rates come from a position loop of gain ``gain`` (1/s) at every ``tick``. Leaves
        impedance control first (whole-body control drives the same joints); the body keeps its
        current mode. The arm is locked where it arrives (``arm_moving`` turns False then), at a tick.
        """
        if self._impedance is not None:
            self.hold()
        self._arm = ArmGoal(np.asarray(goal, dtype=float), speed, gain)

    @property
    def arm_moving(self) -> bool:
        """The arm's servos are still driving it towards the last ``move_arm`` goal."""
        return self._arm is not None

    def _stop_arm(self) -> None:
        """Switch the arm's servos off and lock the arm where it is."""
        self.plant.set_arm_locked(True)
        self._arm = None

    def _arm_to_goal(self, now: float) -> None:
        """Command the position loop's rates, or stop the servos and lock the arm once the joints have arrived."""
        assert self._arm is not None
        plant = self.plant
        angles = plant.arm_joint_positions()
        if self._arm.arrived(angles, plant.generalized_velocity()[6:]):
            self._stop_arm()
        else:
            self._drive_arm(self._arm.rates(now, angles))

    def _drive_arm(self, rates: Vector) -> None:
        """The one way Astrobee's arm moves: its velocity servos at ``rates`` (rad/s)."""
        self.plant.drive_arm(rates)

    def _drive_arm_whole_body(self, state: ImpedanceState, now: float) -> None:
        """Apply the whole-body law's arm part: torques on a torque-driven arm, an admittance on servos."""
        if self._admittance is None:
            self.plant.apply_arm_torques(state.arm_torques)
        else:
            self._drive_arm(self._admittance.rates(now, state.arm_torques, self.plant.arm_servo_torques()))

    def impedance_off(self) -> None:
        """Leave impedance control and hold the body where it is."""
        self.hold()

    @property
    def impedance_active(self) -> bool:
        """Impedance control drives the thrusters."""
        return self.mode is RobotMode.IMPEDANCE

    @property
    def impedance(self) -> ImpedanceController | None:
        """The active impedance controller, if any."""
        return self._impedance

    def signal(self, level: float) -> None:
        """Set the flashlight, 0 (off) .. 1."""
        self.plant.set_signal(float(as_vector([level], 1, "signal level")[0]))

    def arrived(self, now: float) -> bool:
        """The last move's reference has ended and the body has settled on its goal.

        In a moving frame (``follow_ee_through``), on its goal there and at rest relative to it.
        """
        if self.mode is not RobotMode.MOVE or now < self._legs[-1].end_time:
            return False
        pose, twist = self.plant.base_pose(), self.plant.base_twist()
        goal = self._legs[-1].goal
        if self._frame is not None:
            held = carried(Reference.at_rest(goal), *self._frame())
            goal, twist = held.pose, Twist(twist.linear - held.twist.linear, twist.angular - held.twist.angular)
        return (
            pose.distance_to(goal) <= self.arrival.position
            and twist.speed <= self.arrival.speed
            and pose.angle_to(goal) <= self.arrival.angle
        )

    def _reference(self, now: float) -> Reference:
        reference = self._planned(now)
        return reference if self._frame is None else carried(reference, *self._frame())

    def _planned(self, now: float) -> Reference:
        """The reference of the legs or the hold, in the frame they are given in."""
        for leg in self._legs:
            if now < leg.end_time:
                return leg.reference(now)
        pose = self._hold
        return Reference.at_rest(pose)

    def tick(self, now: float) -> Vector:
        """Evaluate the active controller, apply the wrench its propulsion produces (and arm torques).

        Returns:
            The commanded wrench (``last_thrust`` holds the produced one).
        """
        plant = self.plant
        if self._impedance is not None:
            state = self._impedance.evaluate(plant)
            self.last_impedance = state
            force, torque = state.wrench[:3], state.wrench[3:6]
            share = self._impedance.gains.thrust_share
            if share is not None:  # the saturation-aware law: the command scaled within the behavior's share
                scale = shared_scale(self.propulsion, force, torque, plant.base_pose().rotation, share)
                force, torque = scale * force, scale * torque
        else:
            self.last_impedance = None
            force, torque = self._tracker.wrench(self._reference(now), plant.base_pose(), plant.base_twist())
        thrust = self.propulsion.produce(force, torque, plant.base_pose().rotation)
        plant.apply_base_wrench(thrust.force, thrust.torque)
        self.last_thrust = thrust
        if self.last_impedance is not None and self.last_impedance.arm_torques.size:
            self._drive_arm_whole_body(self.last_impedance, now)
        if self._arm is not None:
            self._arm_to_goal(now)
        self.last_wrench = np.concatenate((force, torque))
        self.last_tick = now
        self.last_ee_velocity = np.array(plant.ee_twist().linear)
        return self.last_wrench
