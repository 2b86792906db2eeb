"""Physics fed absurd commands: a hand target far beyond reach or not finite, and an engine that warns.

The hand's target is clamped to ``HAND_REACH`` around its rest (a non-finite one holds the hand),
so no engine is handed set-points it refuses; and a MuJoCo warning that it reset the state or
zeroed its actuators is an instability, so such an episode ends at once as unstable instead of
sitting in its state until the time budget is spent.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from backends.hand import reachable
from fsmcore.engine.interfaces import HandCommand
from fsmcore.engine.registry import make_world
from fsmcore.engine.scene import HAND_REACH, SceneSpec
from fsmcore.geometry import Pose
from tests.engines import BACKENDS

REST = Pose(np.array([0.6, 0.0, 1.0]))
HERE = Pose(np.array([0.7, 0.1, 1.1]))

coordinates = st.floats(allow_nan=True, allow_infinity=True) | st.sampled_from([1e300, -1e300, 1e-300, 0.0])


@settings(max_examples=200, deadline=None)
@given(st.lists(coordinates, min_size=3, max_size=3), st.lists(coordinates, min_size=4, max_size=4))
def test_any_target_becomes_a_finite_one_within_reach(position: list[float], quaternion: list[float]) -> None:
    target = reachable(Pose(np.array(position), np.array(quaternion)), REST, HERE)
    assert np.all(np.isfinite(target.position))
    assert np.linalg.norm(target.position - REST.position) <= HAND_REACH * (1 + 1e-9)
    assert np.all(np.isfinite(target.quaternion))
    if all(math.isfinite(value) for value in position) and np.linalg.norm(np.array(position) - REST.position) < 1.0:
        assert np.allclose(target.position, position)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("position", [(1e300, 0.0, 0.0), (math.nan, 0.0, 1.0), (-1e12, 1e12, 1e12)])
def test_an_absurd_hand_target_leaves_the_physics_stable(backend: str, position: tuple[float, float, float]) -> None:
    world = make_world(backend, SceneSpec())
    try:
        rest = world.hand.pose()
        for _ in range(50):
            world.hand.command(HandCommand(world.time, Pose(np.array(position), rest.quaternion), math.nan))
            world.step(10)
        assert world.instability() is None
        assert np.linalg.norm(world.hand.pose().position - rest.position) <= HAND_REACH + 0.1
    finally:
        world.close()


def test_a_mujoco_warning_that_zeroes_the_actuators_is_an_instability() -> None:
    world = make_world("mujoco", SceneSpec())
    try:
        world.step(1)
        assert world.instability() is None
        world.data.ctrl[:] = 1e300  # type: ignore[attr-defined]  # what an unclamped target would become
        world.step(1)
        assert world.instability() == f"MuJoCo reported a bad control and zeroed every actuator at t={world.time:.3f} s"
    finally:
        world.close()
