"""Each runtime invariant ends a violating episode as aborted, with its name in the reason and the trace.

The sequences here are compiled without validation on purpose: the monitors
guard what validation cannot see (user code, primitives that do something
else than their tags say) and must catch a broken sequence on their own.
"""

from __future__ import annotations

import numpy as np
import pytest

from fsmcore.control.motion import MotionLimits
from fsmcore.control.robot import Robot
from fsmcore.episode.causes import Cause
from fsmcore.episode.monitors import ImpedanceAlternates, invariants
from fsmcore.episode.runner import EpisodeResult, EpisodeRunner, Outcome, RunConfig, Verdict
from fsmcore.geometry import Pose
from fsmcore.machine.catalog import Catalog
from fsmcore.machine.compiler import CompiledSequence
from fsmcore.machine.context import Episode, Thresholds
from fsmcore.machine.declaration import Call, Exit, Phase, Retry, SequenceSpec, State, Terminal, call
from fsmcore.machine.events import Event
from tests.doubles import STIFF, FlagWorld, StillHand, flag_catalog

FAST = MotionLimits(speed=2.0, acceleration=4.0, angular_speed=2.0, angular_acceleration=4.0)


def user_catalog() -> Catalog:
    """Primitives that break what their (absent) tags promise."""
    catalog = flag_catalog()

    @catalog.action()
    def bump_counter(episode: Episode) -> None:
        """Count a retry behind the runner's back."""
        episode.counters["grasp"] = episode.counters.get("grasp", 0) + 5

    @catalog.action()
    def lose_track(episode: Episode) -> None:
        """Corrupt the machine's bookkeeping."""
        episode.state = "nowhere"

    return catalog


def run(*states: State, world: FlagWorld | None = None) -> tuple[EpisodeResult, FlagWorld]:
    world = world or FlagWorld()
    sequence = SequenceSpec("broken", (Phase("p", states),), (Terminal("done"),))
    compiled = CompiledSequence(sequence, user_catalog())
    episode = Episode(world, Robot(world.robot, FAST), STIFF, Thresholds(), {"here": lambda e: (Pose(),)})
    runner = EpisodeRunner(
        world, compiled, episode, StillHand(), lambda _w, _t: Verdict(True, ("ok",)), Pose(), RunConfig(time_budget=20)
    )
    return runner.run(), world


NEVER = call("flag", name="never")


def step(name: str, *actions: Call, guard: str | Call = "always", target: str = "") -> State:
    return State(name, actions, (Exit(call(guard) if isinstance(guard, str) else guard, target or "done"),))


def aborted(result: EpisodeResult, invariant: str) -> str:
    assert result.outcome is Outcome.ABORTED, result.reason
    assert result.reason.startswith(f"{invariant}: "), result.reason
    abort = result.trace.first("abort")
    assert abort is not None
    assert abort.detail == result.reason
    return result.reason.removeprefix(f"{invariant}: ")


def test_a_valid_episode_keeps_every_invariant() -> None:
    world = FlagWorld()
    world.closed_aperture = 0.42
    world.ee_velocity_bias = np.array([0.2, 0.0, 0.0])
    result, _ = run(
        step("grip", call("close_gripper"), guard="grasp_held", target="on"),
        step("on", call("impedance_on"), target="light"),
        step("light", call("signal"), guard="receiver_pulling", target="give"),
        step("give", call("release"), guard="gripper_open", target="off"),
        step("off", call("impedance_off"), call("signal_off"), target="away"),
        step("away", call("move_to", target="here"), guard="arrived"),
        world=world,
    )
    assert result.outcome is Outcome.SUCCESS, result.reason


def test_a_release_with_impedance_control_off() -> None:
    result, _ = run(
        step("on", call("impedance_on"), target="off"),
        step("off", call("impedance_off"), target="give"),
        step("give", call("release")),
    )
    assert aborted(result, "ic_on_in_transfer").startswith("release at 0.0")


def test_a_signal_before_impedance_control() -> None:
    result, _ = run(step("light", call("signal")))
    assert aborted(result, "ic_on_in_transfer") == "signal at 0.000 s with impedance control off"


def test_a_move_with_impedance_control_on() -> None:
    result, _ = run(step("on", call("impedance_on"), target="away"), step("away", call("move_to", target="here")))
    assert aborted(result, "ic_off_to_move").startswith("the robot flew to here at 0.0")


def test_impedance_switched_on_twice() -> None:
    result, _ = run(step("on", call("impedance_on"), call("impedance_on")))
    assert aborted(result, "ic_alternates") == "impedance control switched on at 0.000 s while already on"


def test_impedance_left_without_a_switch() -> None:
    result, _ = run(step("on", call("impedance_on"), target="still"), step("still", call("hold"), guard=NEVER))
    assert aborted(result, "ic_alternates").startswith("impedance control is off in p.still although no switch")


def test_the_gripper_opening_on_the_object_without_a_pull() -> None:
    world = FlagWorld()
    world.closed_aperture = 0.42
    result, _ = run(
        step("grip", call("close_gripper"), guard="grasp_held", target="on"),
        step("on", call("impedance_on"), target="give"),
        step("give", call("release"), guard="gripper_open"),
        world=world,
    )
    message = aborted(result, "release_condition")
    assert message.startswith("the gripper opened on the object (aperture 0.42 > beta 0.15) in p.give")
    assert message.endswith("m/s, not above alpha 0.05 m/s")


def test_opening_an_empty_gripper_is_not_a_release() -> None:
    result, _ = run(step("shut", call("close_gripper"), target="open"), step("open", call("open_gripper")))
    assert result.outcome is Outcome.SUCCESS, result.reason


def regrasp(*reopen: Call) -> tuple[State, ...]:
    return (
        step("on", call("impedance_on"), target="shut"),
        step("shut", call("close_gripper"), guard="gripper_closed", target="check"),
        State(
            "check",
            (),
            (Exit(call("grasp_failed"), "again", emit=("grasp_failed",), retry=Retry("grasp", 3, "done")),),
        ),
        step("again", *reopen, target="shut"),
    )


def test_closing_again_without_re_opening_after_a_failed_grasp() -> None:
    result, _ = run(*regrasp(call("signal")))
    assert aborted(result, "regrasp_order").endswith("without re-opening after the failed grasp")


def test_closing_again_without_signalling_after_re_opening() -> None:
    result, _ = run(*regrasp(call("open_gripper")))
    assert aborted(result, "regrasp_order").endswith("without signalling the person after re-opening")


def test_re_opening_and_signalling_keeps_the_order() -> None:
    states = regrasp(call("open_gripper"), call("signal_off"), call("signal"))
    again = State("again", states[-1].actions, (Exit(call("gripper_open"), "shut"),))
    result, _ = run(*states[:-1], again)
    assert result.cause is Cause.SEQUENCE_INCOMPLETE, result.reason  # ran out of retries, never aborted
    assert result.retries == 3


def test_a_counter_past_its_limit() -> None:
    states = regrasp(call("bump_counter"))
    result, _ = run(*states)
    assert aborted(result, "retry_limit").startswith("retry counter 'grasp' at")


def test_a_state_the_sequence_does_not_declare() -> None:
    result, _ = run(step("lost", call("lose_track"), guard=NEVER))
    assert aborted(result, "declared_state") == "the machine is in 'nowhere', which the sequence does not declare"


def test_every_runner_gets_fresh_invariants() -> None:
    sequence = CompiledSequence(SequenceSpec("s", (Phase("p", (step("a"),)),), (Terminal("done"),)))
    first, second = invariants(sequence), invariants(sequence)
    assert {monitor.name for monitor in first} == {
        "ic_alternates",
        "ic_on_in_transfer",
        "ic_off_to_move",
        "release_condition",
        "regrasp_order",
        "retry_limit",
        "declared_state",
        "arm_limits",
    }
    assert all(a is not b for a, b in zip(first, second, strict=True))


@pytest.mark.parametrize("monitors", [None, ()])
def test_the_invariants_are_on_unless_the_caller_chooses(monitors: tuple[()] | None) -> None:
    world = FlagWorld()
    compiled = CompiledSequence(SequenceSpec("s", (Phase("p", (step("light", call("signal")),)),), (Terminal("done"),)))
    episode = Episode(world, Robot(world.robot), STIFF, Thresholds(), {})
    runner = EpisodeRunner(
        world, compiled, episode, StillHand(), lambda _w, _t: Verdict(True), Pose(), monitors=monitors
    )
    assert (runner.run().outcome is Outcome.ABORTED) is (monitors is None)


def test_a_partners_event_invariants_judge_its_own_events_alone() -> None:
    world = FlagWorld()
    first = Episode(world, Robot(world.robot, FAST), STIFF, Thresholds(), {})
    partner = Episode(world, Robot(world.robot, FAST), STIFF, Thresholds(), {}, log=first.log, name="robot2")
    monitor = ImpedanceAlternates()
    first.emit(Event.IC_ON)  # the first robot's switch: not the partner's
    assert monitor.check(partner) is None
    partner.emit(Event.IC_OFF)  # the partner switching off what it never switched on
    violation = monitor.check(partner)
    assert violation is not None
    assert "off" in violation
