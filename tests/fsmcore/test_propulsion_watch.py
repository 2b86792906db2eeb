"""The propulsion watch on the point-mass double: a stray force the robot does not know of, held or brief."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from fsmcore.control.momentum import unexplained_wrench
from fsmcore.control.robot import Robot
from fsmcore.engine.interfaces import HandCommand
from fsmcore.episode.propulsion_watch import FORCE_LIMIT, INTERVAL, PERSISTENCE, SMOOTHING, PropulsionWatch
from fsmcore.machine.context import Episode, Thresholds
from tests.doubles import STIFF, ScriptedWorld

TICK_STEPS = 16


def watched(
    world: ScriptedWorld, stray: Callable[[float], tuple[float, float, float]], seconds: float
) -> tuple[str | None, float, PropulsionWatch]:
    """Hold the double still for ``seconds`` while ``stray(t)`` pushes it; the first fault reported and when."""
    robot = Robot(world.robot)
    episode = Episode(world, robot, STIFF, Thresholds(), {})
    watch = PropulsionWatch()
    robot.hold()
    while world.time < seconds:
        world.robot.stray_force = np.array(stray(world.time))
        robot.tick(world.time)
        found = watch.check(episode)
        if found is not None:
            return found, world.time, watch
        world.step(TICK_STEPS)
    return None, world.time, watch


def test_the_residual_is_the_force_the_robot_did_not_apply() -> None:
    world = ScriptedWorld()
    before = world.robot.generalized_velocity()
    world.robot.apply_base_wrench(np.array([0.5, 0.0, 0.0]), np.zeros(3))
    world.robot.stray_force = np.array([0.0, 0.2, 0.0])
    world.step(TICK_STEPS)
    residual = unexplained_wrench(world.robot, before, TICK_STEPS * world.timestep, np.array([0.5, 0, 0, 0, 0, 0]))
    np.testing.assert_allclose(residual, [0.0, 0.2, 0.0, 0.0, 0.0, 0.0], atol=1e-12)


def test_a_held_stray_force_is_reported_after_the_persistence() -> None:
    found, at, _ = watched(ScriptedWorld(), lambda t: (0.0, 2.0 * FORCE_LIMIT, 0.0), 10.0)
    assert found is not None
    assert found.startswith(f"{2.0 * FORCE_LIMIT:.2f} N unexplained force")
    # The first balance ends an interval in, the average needs a whole window, then the residual must persist;
    # both waits end on an interval's end (INTERVAL rounded up to whole ticks, so 1.5 intervals at most each).
    assert SMOOTHING + PERSISTENCE <= at <= SMOOTHING + PERSISTENCE + 4 * INTERVAL


@pytest.mark.parametrize("force", [0.0, 0.5 * FORCE_LIMIT])
def test_a_small_or_no_stray_force_is_never_reported(force: float) -> None:
    found, _, watch = watched(ScriptedWorld(), lambda t: (force, 0.0, 0.0), 10.0)
    assert found is None
    assert np.linalg.norm(watch.residual[:3]) == pytest.approx(force, abs=1e-9)


def test_a_bump_is_too_short_to_be_a_fault() -> None:
    found, _, _ = watched(ScriptedWorld(), lambda t: (30.0, 0.0, 0.0) if 3.0 <= t < 3.1 else (0.0, 0.0, 0.0), 10.0)
    assert found is None


def test_nothing_is_judged_while_the_hand_is_at_the_robot() -> None:
    world = ScriptedWorld()
    world.hand.command(HandCommand(0.0, world.robot.ee_pose(), 0.0))
    found, _, _ = watched(world, lambda t: (0.0, 5.0 * FORCE_LIMIT, 0.0), 10.0)
    assert found is None
