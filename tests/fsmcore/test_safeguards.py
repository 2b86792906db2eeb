"""The safeguards treat a hand command or an aperture reading that cannot be true as missing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fsmcore.engine.interfaces import HandCommand
from fsmcore.engine.scene import HAND_REACH
from fsmcore.episode.hand_source import HandSource, SceneView
from fsmcore.episode.runner import RunConfig
from fsmcore.episode.safeguards import APERTURE_HOLD, CheckedGripper, CheckedHandSource
from fsmcore.geometry import Pose
from tests.doubles import HANDOVER, ScriptedWorld


class _Frames(HandSource):
    """Gives the commands of ``frames`` in turn, built from (position, closure) pairs."""

    def __init__(self, frames: list[tuple[list[float], float]]) -> None:
        self.frames = list(frames)

    def command(self, view: SceneView) -> HandCommand:
        position, closure = self.frames.pop(0)
        return HandCommand(view.time, Pose(np.array(position), np.array([1.0, 0.0, 0.0, 0.0])), closure)


def _view(world: ScriptedWorld) -> SceneView:
    return SceneView(world, HANDOVER)


@pytest.mark.parametrize(
    "garbage",
    [
        ([math.nan, 0.0, 0.0], 0.5),
        ([0.0, math.inf, 0.0], 0.5),
        ([1e300, 0.0, 0.0], 0.5),
        ([1.0, 0.0, 0.0], math.nan),
        ([1.0, 0.0, 0.0], 1e6),
        ([1.0, 0.0, 0.0], -0.5),
    ],
)
def test_a_command_that_cannot_be_a_persons_is_replaced_by_the_last_sane_one(
    garbage: tuple[list[float], float],
) -> None:
    world = ScriptedWorld()
    rest = world.spec.layout.hand.position.tolist()
    source = CheckedHandSource(_Frames([(rest, 0.2), garbage, (rest, 0.7)]))
    view = _view(world)
    first = source.command(view)
    assert source.command(view) is first
    assert source.command(view).closure == 0.7
    assert source.report() == {"hand_commands_refused": 1}


def test_garbage_before_any_sane_command_keeps_the_hand_where_it_is_open() -> None:
    world = ScriptedWorld()
    source = CheckedHandSource(_Frames([([math.nan, 0.0, 0.0], 1.0)]))
    command = source.command(_view(world))
    assert command.closure == 0.0
    assert command.pose.distance_to(world.hand.pose()) == 0.0


def test_a_target_just_within_reach_is_kept() -> None:
    world = ScriptedWorld()
    near = (world.spec.layout.hand.position + np.array([0.0, HAND_REACH * 0.99, 0.0])).tolist()
    source = CheckedHandSource(_Frames([(near, 0.0)]))
    assert source.command(_view(world)).pose.position.tolist() == near
    assert source.report() == {}


def test_a_non_finite_aperture_reads_as_the_last_finite_one_while_that_is_fresh() -> None:
    world = ScriptedWorld()
    gripper = CheckedGripper(world.gripper, lambda: world.time)
    world.gripper.value = 0.4
    assert gripper.aperture() == 0.4
    world.gripper.value = math.nan
    world.step(round(APERTURE_HOLD / world.timestep))
    assert gripper.aperture() == 0.4
    world.step(1)
    assert math.isnan(gripper.aperture())


@pytest.mark.parametrize("closed", [True, False])
def test_a_non_finite_aperture_before_any_reading_is_missing_whatever_the_command(closed: bool) -> None:
    """No value is made up from the command: a made-up "closed" fails a grasp check on the object."""
    world = ScriptedWorld()
    world.gripper.value = math.nan
    gripper = CheckedGripper(world.gripper, lambda: world.time)
    gripper.close() if closed else gripper.open()
    assert math.isnan(gripper.aperture())


def test_a_run_of_missing_readings_is_a_loss_only_while_the_sequence_keeps_reading() -> None:
    world = ScriptedWorld()
    world.gripper.value = math.nan
    gripper = CheckedGripper(world.gripper, lambda: world.time)
    tick = RunConfig().steps_per_tick(world.timestep)
    gripper.aperture()
    world.step(10 * tick)
    assert gripper.missing_for(world.time) == 0.0  # nothing read in between: no evidence
    gripper.aperture()
    for _ in range(3):
        world.step(tick)
        gripper.aperture()
    assert gripper.missing_for(world.time) == pytest.approx(3 * tick * world.timestep)
    world.gripper.value = 0.5
    gripper.aperture()
    assert gripper.missing_for(world.time) == 0.0
