"""The robot's answer to propulsion that does not produce what it planned: a momentum-residual observer.

While nothing but the robot acts on it, ``PropulsionWatch`` compares the change
of the robot's momentum over each ``INTERVAL`` with the impulse the robot
believes its propulsion applied over it (``fsmcore.control.momentum``), and
accounts for an object it carries alone by the object's declared mass. A
residual averaged over ``SMOOTHING`` that stays above ``FORCE_LIMIT`` or
``TORQUE_LIMIT`` for ``PERSISTENCE`` seconds of simulated time is a propulsion
fault (a nozzle stuck open or closed, a dead impeller): the runner ends the
episode as ``aborted``, the gripper left as it is, with a reason naming the
residual. It is the robot's correct answer to a fault, not a broken invariant.

"Nothing but the robot" means: no impedance control (the person interacts
then), the person's hand and every other robot's gripper farther than
``CLEARANCE`` from the robot's gripper and body, and the object either held by
this robot alone or that far away too. A person in contact pushes or pulls with
2-30 N, far above a nozzle's stray thrust, so those ticks are not judged. Any
tick not judged restarts the average and the persistence. What the robot
believes it applied is what its propulsion's model planned (``Thrust.believed``):
a fault changes what the nozzles produce, never what the model plans. The limits and their margins over nominal and
faulted runs are in ``docs/faults.md``.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from fsmcore.control.momentum import unexplained_wrench
from fsmcore.engine.interfaces import FreeFlyer, World
from fsmcore.geometry import Vector, cross, norm
from fsmcore.machine.context import Episode

FORCE_LIMIT = 0.1
"""Unexplained force (N), averaged over ``SMOOTHING``, above which the propulsion is suspect."""

TORQUE_LIMIT = 0.02
"""Unexplained torque (N m) about the body's centre, averaged over ``SMOOTHING``, above which it is suspect."""

SMOOTHING = 0.5
"""The residual is the momentum change over this long (s) less the believed impulse, per second."""

PERSISTENCE = 2.0
"""How long (s, simulated) the averaged residual must stay above a limit: a bump lasts a fraction of this."""

CLEARANCE = 0.3
"""Nothing else (the hand, another robot's gripper, a free object) within this distance (m) of the robot."""

INTERVAL = 0.06
"""The momentum balance is taken over at least this long (s, simulated; 4 ticks at 62.5 Hz), not at every tick.

The body's rows of the mass matrix and the bias forces change little over it, so the
residual averaged over ``SMOOTHING`` is the same; reading them every tick cost a sixth
of the whole tick's time.
"""


class PropulsionWatch:
    """Watches one robot's propulsion; ``check`` once per control tick, after the robot's controller ran.

    It keeps its own record of the last judged tick (velocities, the wrench then commanded) and
    the running average; it reads the episode and never changes the world, the robot or the log.
    """

    name = "propulsion fault"

    def __init__(self) -> None:
        self._start: tuple[float, Vector, Vector] | None = None
        """Time, generalised velocity and object velocity at the start of the interval being watched."""
        self._believed = np.zeros(6)
        """The sum of the wrenches believed applied at each tick of the interval so far."""
        self._ticks = 0
        """Ticks of the interval so far, whose wrenches ``_believed`` holds."""
        self._window: deque[tuple[float, Vector]] = deque()
        self._since: float | None = None
        self._started = 0.0
        """When the window's first residual was judged."""
        self._sum = np.zeros(6)
        """The sum of the window's residuals (kept, not summed again at every tick)."""
        self.residual = np.zeros(6)
        """The averaged residual (force, torque; world) at the last judged interval (zero before any)."""

    def check(self, episode: Episode) -> str | None:
        """The fault's description once the residual has stayed above a limit for ``PERSISTENCE`` s, else None.

        Called by the runner once per tick, after the monitors; the runner records the abort.
        """
        robot, world, now = episode.robot, episode.world, episode.now
        carried = _carried(episode)
        if carried is None:
            self._restart()
            return None
        start = self._start
        found = None
        if start is None or now - start[0] >= INTERVAL:
            plant = robot.plant
            velocity, object_velocity = plant.generalized_velocity(), world.object_twist().linear
            if start is not None:
                then, before, object_before = start
                dt = now - then
                residual = unexplained_wrench(plant, before, dt, self._believed / self._ticks)
                if carried:
                    # The object, held alone, is pushed along by the gripper: its reaction is no fault.
                    push = world.spec.object.mass * (object_velocity - object_before) / dt
                    residual[:3] += push
                    residual[3:] += cross(world.object_pose().position - plant.base_pose().position, push)
                found = self._judge(now, residual)
            self._start = (now, velocity, object_velocity)
            self._believed = np.zeros(6)
            self._ticks = 0
        elif now <= start[0]:
            return None  # the same instant again: nothing has moved
        self._believed += robot.last_thrust.believed  # applied from now until the next tick
        self._ticks += 1
        return found

    def _judge(self, now: float, residual: Vector) -> str | None:
        window = self._window
        if not window:
            self._started = now
        window.append((now, residual))
        self._sum += residual
        while now - window[0][0] > SMOOTHING:
            self._sum -= window.popleft()[1]
        if now - self._started < SMOOTHING:
            return None  # the average needs a whole window: a few ticks' differences are noise
        self.residual = self._sum / len(window)
        force, torque = norm(self.residual[:3]), norm(self.residual[3:])
        if force <= FORCE_LIMIT and torque <= TORQUE_LIMIT:
            self._since = None
            return None
        if self._since is None:
            self._since = now
        lasted = now - self._since
        if lasted < PERSISTENCE:
            return None
        return f"{force:.2f} N unexplained force and {torque:.3f} N m torque for {lasted:.1f} s"

    def _restart(self) -> None:
        self._start = None
        self._window.clear()
        self._sum = np.zeros(6)
        self._since = None


def _carried(episode: Episode) -> bool | None:
    """Whether the robot carries the object alone (True) or is clear of it (False); None while anything touches it."""
    robot, world = episode.robot, episode.world
    if robot.impedance_active:
        return None
    plant = robot.plant
    # On floats: a dozen numpy norms of 3-vectors cost more than the whole judgement.
    near = (plant.ee_pose().position.tolist(), plant.base_pose().position.tolist())
    others = [world.hand.pose().position, *(other.ee_pose().position for other in _other_robots(episode))]
    if any(math.dist(other.tolist(), point) < CLEARANCE for other in others for point in near):
        return None
    if world.holding() == {episode.name or "robot"}:
        return True
    free = world.object_pose().position.tolist()
    if any(math.dist(free, point) < CLEARANCE for point in near):
        return None
    return False


def _other_robots(episode: Episode) -> list[FreeFlyer]:
    """The scene's robots but the episode's own (the first robot's episode has no name)."""
    world: World = episode.world
    robots = [("", world.robot), *((partner.name, partner.robot) for partner in world.partners)]
    return [plant for name, plant in robots if name != episode.name]
