"""The built-in actions and guards, registered into ``CATALOG``.

The paper's primitives (gripper, flashlight, impedance control switches,
moves to the task's targets) and the guards its transitions wait on (grasp
aperture against beta, the release speed against alpha, arrival), plus a few a
simulation needs. ``fsmcore.machine.catalog`` describes what an entry carries
and how to register one.
"""

from __future__ import annotations

import math

import numpy as np

from fsmcore.control.impedance import operational_inertia
from fsmcore.control.motion import FrameReading
from fsmcore.engine.scene import PerchingArm
from fsmcore.errors import ConfigError
from fsmcore.geometry import norm
from fsmcore.machine.catalog import Catalog
from fsmcore.machine.context import Episode
from fsmcore.machine.declaration import SEPARATOR
from fsmcore.machine.events import Event

ARM_AT_GOAL = 0.01
"""The arm counts as deployed or stowed within this angle (rad) of each joint's goal."""

CATALOG = Catalog()
"""The framework's built-in primitives."""


@CATALOG.action()
def open_gripper(episode: Episode) -> None:
    """Open the gripper."""
    episode.gripper.open()
    episode.emit(Event.GRIPPER_OPEN)


@CATALOG.action()
def close_gripper(episode: Episode) -> None:
    """Close the gripper on whatever is between the fingers."""
    episode.gripper.close()
    episode.emit(Event.GRIPPER_CLOSE)


@CATALOG.action(needs_ic=True)
def release(episode: Episode) -> None:
    """Open the gripper to let the receiver take the object."""
    episode.gripper.open()
    episode.emit(Event.RELEASE)
    episode.emit(Event.GRIPPER_OPEN)


@CATALOG.action(moves_robot=True, target_params=("target",))
def move_to(episode: Episode, target: str) -> None:
    """Fly the end-effector to a named target of the task."""
    episode.robot.move_ee_through(episode.waypoints(target), episode.now)
    episode.emit(Event.MOVE, target)


def _object_frame(episode: Episode) -> FrameReading:
    """The floating object's pose and twist, read from the world whenever called."""
    world = episode.world
    return lambda: (world.object_pose(), world.object_twist())


@CATALOG.action(moves_robot=True, target_params=("target",))
def follow_object(episode: Episode, target: str) -> None:
    """Fly the end-effector to a named target carried by the floating object as it drifts and turns.

    The target's waypoints are read in the object's frame when the state is entered; the robot
    then follows that frame with the object's pose and velocity at every tick, matching the
    object's motion as it closes in, and holds the last waypoint on the object
    (``Robot.follow_ee_through``).
    """
    into_object = episode.world.object_pose().inverse()
    waypoints = [into_object.compose(waypoint) for waypoint in episode.waypoints(target)]
    episode.robot.follow_ee_through(waypoints, _object_frame(episode), episode.now)
    episode.emit(Event.MOVE, f"{target} on the object")


@CATALOG.action(moves_robot=True)
def hold(episode: Episode) -> None:
    """Keep the robot where it is (this leaves impedance control, so it must run with IC off)."""
    episode.robot.hold()


@CATALOG.action(switches_ic=True)
def impedance_on(episode: Episode) -> None:
    """Switch impedance control on about the current end-effector pose, with the run's behavior."""
    whole_body = None if episode.whole_body is None else episode.whole_body.on_arm(episode.world.spec.robot.perching)
    gains = episode.behavior.gains(operational_inertia(episode.robot.plant, whole_body=whole_body is not None))
    episode.robot.impedance_on(gains, whole_body=whole_body)
    episode.emit(Event.IC_ON, episode.behavior.name)


def perching_arm(episode: Episode) -> PerchingArm:
    """The scene's perching arm.

    Raises:
        ConfigError: the scene has the paper's fixed arm, which does not deploy or stow.
    """
    perching = episode.world.spec.robot.perching
    if perching is None:
        raise ConfigError(
            "deploy_arm, stow_arm and their guards need Astrobee's arm in the scene (handover run --arm astrobee); "
            "the paper's arm is fixed"
        )
    return perching


def _move_arm(episode: Episode, goal: tuple[float, float], event: Event) -> None:
    perching = perching_arm(episode)
    episode.robot.move_arm(np.array(goal), perching.servo_speed, perching.servo_bandwidth)
    episode.emit(event)


def _arm_at(episode: Episode, goal: tuple[float, float]) -> bool:
    robot = episode.robot
    return not robot.arm_moving and bool(np.all(np.abs(robot.plant.arm_joint_positions() - goal) <= ARM_AT_GOAL))


@CATALOG.action(moves_robot=True)
def deploy_arm(episode: Episode) -> None:
    """Unfold Astrobee's arm from its bay, its joints within their speed limit."""
    _move_arm(episode, perching_arm(episode).deployed, Event.ARM_DEPLOY)


@CATALOG.action(moves_robot=True)
def stow_arm(episode: Episode) -> None:
    """Fold Astrobee's arm back into its bay, its joints within their speed limit."""
    _move_arm(episode, perching_arm(episode).stowed, Event.ARM_STOW)


@CATALOG.guard()
def arm_deployed(episode: Episode) -> bool:
    """Astrobee's arm has unfolded and its joints are locked."""
    return _arm_at(episode, perching_arm(episode).deployed)


@CATALOG.guard()
def arm_stowed(episode: Episode) -> bool:
    """Astrobee's arm is folded in its bay and its joints are locked."""
    return _arm_at(episode, perching_arm(episode).stowed)


@CATALOG.action(switches_ic=False)
def impedance_off(episode: Episode) -> None:
    """Switch impedance control off; the robot holds where it is."""
    episode.robot.impedance_off()
    episode.emit(Event.IC_OFF)


@CATALOG.action(needs_ic=True, bounds={"level": (0.0, 1.0)})
def signal(episode: Episode, level: float = 1.0) -> None:
    """Switch the flashlight on: the robot is ready for the person."""
    episode.robot.signal(level)
    episode.emit(Event.SIGNAL)


@CATALOG.action()
def signal_off(episode: Episode) -> None:
    """Switch the flashlight off."""
    episode.robot.signal(0.0)
    episode.emit(Event.SIGNAL_OFF)


@CATALOG.guard()
def always(episode: Episode) -> bool:
    """Immediately."""
    return True


@CATALOG.guard(bounds={"seconds": (0.0, math.inf)})
def elapsed(episode: Episode, seconds: float) -> bool:
    """After a fixed time in the state."""
    return episode.time_in_state >= seconds


@CATALOG.guard()
def gripper_open(episode: Episode) -> bool:
    """The gripper reads open."""
    return episode.aperture() >= episode.thresholds.open_aperture


def _gripper_settled(episode: Episode) -> bool:
    """Closing, and the fingers have been still for the settle time (a brush against an edge is no stop)."""
    gripper = episode.gripper
    still = gripper.commanded_closed() and gripper.finger_speed() < episode.thresholds.settle_speed
    return episode.held_for("fingers_still", still) >= episode.thresholds.settle_time


@CATALOG.guard()
def gripper_closed(episode: Episode) -> bool:
    """The closing fingers have stopped, on the object or on nothing."""
    return _gripper_settled(episode)


@CATALOG.guard()
def grasp_held(episode: Episode) -> bool:
    """The closing fingers have stopped with the aperture above beta: the object is gripped."""
    return _gripper_settled(episode) and episode.aperture() > episode.thresholds.beta


@CATALOG.guard()
def closed_empty(episode: Episode) -> bool:
    """The closing fingers have stopped at or below beta: they closed on nothing."""
    return _gripper_settled(episode) and episode.aperture() <= episode.thresholds.beta


@CATALOG.guard(bounds={"radius": (0.0, math.inf)})
def object_out_of_reach(episode: Episode, radius: float = 2.0) -> bool:
    """The floating object is beyond a fetch: it drifts or turns too fast to close in on, or has left the workspace.

    Too fast: faster than the robot can follow within its flight limits (``Robot.can_follow``:
    more than ``fsmcore.control.motion.FOLLOW_SHARE`` of its speed or turn-rate limit). The
    workspace: within ``radius`` m of the scene's origin, where the robot starts.
    """
    far = norm(episode.world.object_pose().position) > radius
    return far or not episode.robot.can_follow(_object_frame(episode))


@CATALOG.guard(bounds={"radius": (0.0, math.inf)})
def missed_within_reach(episode: Episode, radius: float = 2.0) -> bool:
    """The fingers closed on nothing (``closed_empty``) and the object is within reach (``object_out_of_reach``)."""
    return closed_empty(episode) and not object_out_of_reach(episode, radius)


@CATALOG.guard(needs_ic=True)
def grasp_ok(episode: Episode) -> bool:
    """The grasp check passes: aperture above beta."""
    return episode.aperture() > episode.thresholds.beta


@CATALOG.guard(needs_ic=True)
def grasp_failed(episode: Episode) -> bool:
    """The grasp check fails: aperture at or below beta."""
    return episode.aperture() <= episode.thresholds.beta


@CATALOG.guard()
def arrived(episode: Episode) -> bool:
    """The robot has reached the end of its move and settled."""
    return episode.robot.arrived(episode.now)


@CATALOG.guard()
def ic_on(episode: Episode) -> bool:
    """Impedance control drives the robot."""
    return episode.robot.impedance_active


@CATALOG.guard()
def ic_off(episode: Episode) -> bool:
    """Impedance control is off."""
    return not episode.robot.impedance_active


@CATALOG.guard()
def signalled(episode: Episode) -> bool:
    """The flashlight is on."""
    return episode.robot.plant.signal_level() > 0.0


@CATALOG.guard()
def peer_signalled(episode: Episode) -> bool:
    """Another robot of the scene (``World.partners``, or the first robot for a partner) has its flashlight on.

    The hand-over signal between two robots: the giver's flashlight tells the receiver the object is offered.
    """
    world = episode.world
    robots = (world.robot, *(partner.robot for partner in world.partners))
    return any(robot.signal_level() > 0.0 for robot in robots if robot is not episode.robot.plant)


def peer_grasp_confirmed_since(episode: Episode, since: float) -> bool:
    """Another robot has recorded its ``grasp_ok`` at or after ``since`` (s), in the log a partner's episode shares."""
    for entry in reversed(episode.log.events):
        if entry.t < since:
            return False
        robot, _, event = entry.event.rpartition(SEPARATOR)
        if event == Event.GRASP_OK and (f"{robot}{SEPARATOR}" if robot else "") != episode.prefix:
            return True
    return False


@CATALOG.guard()
def peer_grasp_confirmed(episode: Episode) -> bool:
    """Another robot has confirmed its grasp of the object (its ``grasp_ok``) since this state was entered.

    The hand-over message between two robots: the receiver's grasp check passed, so the giver may let go.
    """
    return peer_grasp_confirmed_since(episode, episode.entered_at)


@CATALOG.guard(needs_ic=True)
def receiver_pulling(episode: Episode) -> bool:
    """The paper's release rule: gripping (aperture above beta) and end-effector speed above alpha."""
    thresholds = episode.thresholds
    return episode.aperture() > thresholds.beta and episode.robot.plant.ee_twist().speed > thresholds.alpha


@CATALOG.guard(needs_ic=True)
def object_placed(episode: Episode) -> bool:
    """The palm sensor has seen the object between the fingers for the placement dwell."""
    seen = episode.held_for("object_detected", episode.gripper.object_detected())
    return seen >= episode.thresholds.placed_dwell


def _arrived_closed(episode: Episode) -> bool:
    """The robot has arrived (``Robot.arrived``) with its gripper commanded closed."""
    return episode.robot.arrived(episode.now) and episode.gripper.commanded_closed()


@CATALOG.guard()
def arrived_empty(episode: Episode) -> bool:
    """The robot has arrived with the gripper closed on nothing: the aperture at or below beta."""
    return _arrived_closed(episode) and episode.aperture() <= episode.thresholds.beta


@CATALOG.guard()
def arrived_holding(episode: Episode) -> bool:
    """The robot has arrived with the gripper closed on something wider than beta."""
    return _arrived_closed(episode) and episode.aperture() > episode.thresholds.beta


def estimated_pull(episode: Episode) -> float:
    """External force (N) on the robot along the gripper's forward axis, away from the robot.

    Read from the robot's change of momentum since its last control tick: the
    whole robot's linear momentum changes only by the thrust it applied (held
    over the tick) and by external forces, ``f_ext = m a_c - f_thrust``. The
    gripper's forward axis runs through the centre of mass (the arm is fixed
    and straight), so along it the centre's acceleration ``a_c`` is the
    end-effector's less its centripetal acceleration about the centre,
    ``-d |omega_perp|^2`` (``d`` the end-effector's distance from the body's
    centre, ``omega_perp`` the turn rate across the axis). Zero before the
    robot's first tick; after it, the error of the robot's thrust belief
    (``Episode.pull_error``) is part of the estimate.
    """
    robot = episode.robot
    if robot.last_tick is None or episode.now <= robot.last_tick:
        return 0.0
    plant = robot.plant
    ee = plant.ee_pose()
    twist = plant.ee_twist()
    forward = ee.rotation[:, 0]
    along = float(forward @ ((twist.linear - robot.last_ee_velocity) / (episode.now - robot.last_tick)))
    turn = twist.angular - float(forward @ twist.angular) * forward
    reach = ee.position - plant.base_pose().position
    centripetal = float((reach @ reach) ** 0.5) * float(turn @ turn)
    thrust = float(forward @ robot.last_wrench[:3])
    mass = float(plant.mass_matrix()[0, 0])
    return mass * (along + centripetal) - thrust + episode.pull_error()


@CATALOG.guard(needs_ic=True)
def receiver_pulling_away(episode: Episode, force: float = 2.0, dwell: float = 0.3) -> bool:
    """Safer release: the paper's rule (gripping, faster than alpha) once a pull above ``force`` N lasted ``dwell`` s.

    The pull is ``estimated_pull``: the external force on the end-effector
    pointing away from the robot. A bump pushes towards the robot or sideways,
    and a person who lets go stops pulling at once, so neither opens the
    gripper; a receiver taking the object pulls it away for longer than the dwell.
    """
    gripping = episode.aperture() > episode.thresholds.beta
    pulled = episode.held_for("receiver_pulling_away", gripping and estimated_pull(episode) > force)
    return pulled >= dwell and receiver_pulling(episode)
