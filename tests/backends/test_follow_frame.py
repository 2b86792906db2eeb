"""The robot follows a moving frame (``Robot.follow_ee_through``): it closes in and stays on it, at its velocity."""

from __future__ import annotations

import numpy as np
import pytest

from fsmcore.control.robot import Robot
from fsmcore.engine.registry import make_world
from fsmcore.engine.scene import SceneSpec
from fsmcore.episode.runner import RunConfig
from fsmcore.geometry import Pose, Twist
from tests.engines import BACKENDS


@pytest.mark.parametrize("backend", BACKENDS)
def test_the_gripper_closes_in_on_a_drifting_frame_and_settles_on_it_at_its_velocity(backend: str) -> None:
    world = make_world(backend, SceneSpec())
    robot = Robot(world.robot)
    velocity = np.array([0.0, 0.04, 0.01])  # sideways, away from the object and the hand
    origin, started = world.robot.ee_pose().translated((0.1, 0.05, 0.0)), world.time

    def frame() -> tuple[Pose, Twist]:
        return origin.translated(velocity * (world.time - started)), Twist(velocity, np.zeros(3))

    robot.follow_ee_through([Pose()], frame, world.time)
    steps = RunConfig().steps_per_tick(world.timestep)
    speeds = []
    while not robot.arrived(world.time) and world.time < 60.0:
        robot.tick(world.time)
        world.step(steps)
        speeds.append(world.robot.base_twist().speed)
    goal, _ = frame()
    ee, ee_velocity = world.robot.ee_pose(), world.robot.ee_twist().linear
    world.close()
    assert robot.arrived(world.time), f"not settled on the frame after {world.time:.1f} s"
    assert ee.distance_to(goal) <= 0.01
    assert ee.angle_to(goal) <= 0.02
    assert np.linalg.norm(ee_velocity - velocity) <= 0.005  # moving with the frame, not stopped where it was
    # The frame took 0.04 m/s of the 0.20 m/s limit; the closing-in kept to the rest (a little overshoot).
    assert max(speeds) <= robot.limits.speed * 1.05
