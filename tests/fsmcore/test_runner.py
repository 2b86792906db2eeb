"""The episode runner on the scripted double: clocks, retries, budgets, aborts and outcomes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fsmcore.control.robot import Robot
from fsmcore.engine.interfaces import Holder, LatchChange, LatchEvent, World
from fsmcore.episode.causes import Cause
from fsmcore.episode.monitors import HandForceLimit
from fsmcore.episode.runner import EpisodeResult, EpisodeRunner, Outcome, RunConfig, Verdict
from fsmcore.episode.trace import COLUMNS, HOLDER_CODES, Trace
from fsmcore.geometry import Pose
from fsmcore.machine.compiler import CompiledSequence
from fsmcore.machine.context import Episode, Thresholds
from fsmcore.machine.declaration import Exit, Phase, Retry, SequenceSpec, State, Terminal, TerminalKind, Timeout, call
from tests.doubles import STIFF, FlagWorld, ScriptedWorld, StillHand, flag_catalog

PASS = Verdict(True, ("ok",))


def run(
    sequence: SequenceSpec,
    world: FlagWorld | None = None,
    verdict: Verdict = PASS,
    budget: float = 10.0,
    monitors: tuple[HandForceLimit, ...] = (HandForceLimit(),),
) -> tuple[EpisodeResult, FlagWorld]:
    world = world or FlagWorld()
    compiled = CompiledSequence(sequence, flag_catalog())
    episode = Episode(world, Robot(world.robot), STIFF, Thresholds(), {"here": lambda e: (Pose(),)})

    def judge(_world: World, _trace: Trace) -> Verdict:
        return verdict

    runner = EpisodeRunner(
        world, compiled, episode, StillHand(), judge, Pose(), RunConfig(time_budget=budget), monitors=monitors
    )
    return runner.run(), world


def flag_state(name: str, flag: str, target: str, timeout: Timeout | None = None) -> State:
    return State(name, (), (Exit(call("flag", name=flag), target),), timeout)


def one_phase(*states: State) -> SequenceSpec:
    return SequenceSpec("test", (Phase("p", states),))


def test_a_state_timeout_counts_simulated_time() -> None:
    result, world = run(one_phase(flag_state("wait", "never", "done", Timeout(1.5, "done"))))
    timeout = result.trace.first("timeout")
    assert timeout is not None
    assert timeout.t == pytest.approx(1.5, abs=0.016 + 1e-9)
    assert world.steps_taken == round(timeout.t / world.timestep)


def test_a_timed_out_state_is_no_success_even_when_the_criterion_holds() -> None:
    result, _ = run(one_phase(flag_state("wait", "never", "done", Timeout(0.5, "done"))))
    assert (result.outcome, result.cause) == (Outcome.TIMEOUT, Cause.TIMEOUT)
    assert result.reason == "timed out in p.wait after 0.5 s"


def test_a_timeout_without_success_is_a_timeout_outcome() -> None:
    result, _ = run(one_phase(flag_state("wait", "never", "done", Timeout(0.5, "done"))), verdict=Verdict(False))
    assert result.outcome is Outcome.TIMEOUT
    assert "p.wait" in result.reason


def test_the_episode_budget_ends_an_episode_that_never_finishes() -> None:
    result, world = run(one_phase(flag_state("wait", "never", "done")), budget=2.0)
    assert result.outcome is Outcome.TIMEOUT
    assert world.time == pytest.approx(2.0, abs=0.02)
    assert result.trace.event_names()[-1] == "timeout"


def test_retries_stop_at_the_limit_and_take_the_exhausted_exit() -> None:
    loop = State(
        "check",
        (),
        (Exit(call("always"), "check_again", emit=("grasp_failed",), retry=Retry("grasp", 2, "gave_up")),),
    )
    again = State("check_again", (), (Exit(call("always"), "check"),))
    gave_up = State("gave_up", (), (Exit(call("always"), "done"),))
    result, _ = run(one_phase(loop, again, gave_up), verdict=Verdict(False, ("nothing held",)))
    names = result.trace.event_names()
    assert names.count("retry") == 2
    assert names.count("grasp_failed") == 3
    assert names[-1] == "retry_limit"
    assert result.retries == 2
    assert [entry.state for entry in result.trace.timeline][-2:] == ["gave_up", "done"]
    assert (result.outcome, result.cause) == (Outcome.FAILED, Cause.SEQUENCE_INCOMPLETE)


def test_an_aborted_terminal_aborts() -> None:
    result, _ = run(one_phase(flag_state("go", "never", "done", Timeout(0.1, "aborted"))))
    assert result.outcome is Outcome.ABORTED
    assert "aborted" in result.reason


def test_a_guard_that_meets_a_missing_reading_takes_no_exit_and_no_later_exit_in_its_place() -> None:
    """The aperture reads NaN until 0.5 s: ``gripper_open`` is undecided, so the exit after it is not taken."""
    world = FlagWorld()
    world.flags["ready"] = True
    world.gripper.open()
    world.gripper.value = math.nan

    def sensor_back(world: ScriptedWorld) -> None:
        if world.time >= 0.5 and math.isnan(world.gripper.value):
            world.gripper.value = 1.0

    world.script = sensor_back
    state = State("wait", (), (Exit(call("gripper_open"), "done"), Exit(call("flag", name="ready"), "aborted")))
    result, _ = run(one_phase(state), world=world)
    assert result.outcome is Outcome.SUCCESS, result.reason
    assert result.sim_time == pytest.approx(0.5, abs=0.016 + 1e-9)


def test_an_unstable_world_aborts_with_the_reason() -> None:
    world = FlagWorld()
    world.unstable_at = 0.5
    result, _ = run(one_phase(flag_state("wait", "never", "done")), world=world)
    assert result.outcome is Outcome.ABORTED
    assert "unstable" in result.reason
    assert result.sim_time == pytest.approx(0.5, abs=0.02)


def test_a_monitor_violation_aborts_with_the_monitor_name() -> None:
    world = FlagWorld()
    world.hand_force = np.array([0.0, 150.0, 0.0])
    result, _ = run(one_phase(flag_state("wait", "never", "done")), world=world)
    assert result.outcome is Outcome.ABORTED
    assert result.reason.startswith("hand_force_limit")
    assert result.ticks == 1


def test_a_finished_sequence_is_judged_by_the_criterion() -> None:
    world = FlagWorld()
    world.flags["ready"] = True
    success, _ = run(one_phase(flag_state("go", "ready", "done")), world=world)
    assert (success.outcome, success.cause) == (Outcome.SUCCESS, Cause.SUCCESS)
    failed, _ = run(one_phase(flag_state("go", "ready", "done")), world=world, verdict=Verdict(False, ("no",)))
    assert failed.outcome is Outcome.FAILED
    assert failed.reason == "no"


def test_entry_actions_run_once_per_entry() -> None:
    world = FlagWorld()
    world.flags["ready"] = True
    sequence = SequenceSpec(
        "test",
        (Phase("p", (State("light", (call("signal"),), (Exit(call("flag", name="ready"), "done"),)),)),),
        (Terminal("done"), Terminal("aborted", TerminalKind.ABORTED)),
    )
    result, world = run(sequence, world=world)
    assert result.trace.event_names().count("signal") == 1
    assert world.robot.signal_level() == 1.0


@pytest.mark.parametrize("rate", [60.0, 0.3, 2000.0])
def test_a_control_rate_that_is_not_whole_physics_steps_is_refused(rate: float) -> None:
    with pytest.raises(ValueError, match="is not a whole number of 1 ms physics steps per tick"):
        RunConfig(control_rate=rate).steps_per_tick(0.001)


def test_the_default_rate_is_sixteen_steps_of_a_millisecond() -> None:
    assert RunConfig().steps_per_tick(0.001) == 16


@pytest.mark.parametrize(("field", "value"), [("control_rate", 0.0), ("time_budget", float("nan"))])
def test_bad_run_config_is_refused(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=field):
        RunConfig(**{field: value})


def test_each_tick_records_one_row_whose_columns_hold_their_readings() -> None:
    result, world = run(one_phase(flag_state("wait", "never", "done")), budget=0.5)
    trace = result.trace
    assert len(COLUMNS) == len(set(COLUMNS)) == trace.series.shape[1]
    assert len(trace.series) == result.ticks
    assert trace.column("t") == pytest.approx([tick / 62.5 for tick in range(result.ticks)])
    last = dict(zip(COLUMNS, trace.series[-1], strict=True))
    rest = world.spec.layout.hand
    assert [last[f"hand_target_{axis}"] for axis in ("x", "y", "z")] == pytest.approx(rest.position)
    assert [last[f"hand_target_{axis}"] for axis in ("qw", "qx", "qy", "qz")] == pytest.approx(rest.quaternion)
    assert last["hand_target_closure"] == 0.0
    assert np.isnan([last[f"ic_error_{axis}"] for axis in ("x", "y", "z", "roll", "pitch", "yaw")]).all()
    assert last["holder"] == HOLDER_CODES[world.holder().value]
    assert last["gripper_aperture"] == world.gripper.aperture()


def retry_then(verdict: Verdict) -> EpisodeResult:
    loop = State("check", (), (Exit(call("always"), "check", retry=Retry("grasp", 1, "done")),))
    return run(one_phase(loop), verdict=verdict)[0]


def test_a_sequence_that_ran_out_of_retries_is_incomplete_even_when_the_criterion_holds() -> None:
    result = retry_then(PASS)
    assert (result.outcome, result.cause) == (Outcome.FAILED, Cause.SEQUENCE_INCOMPLETE)
    assert result.reason == "gave up: grasp tried 1 times; ok"


def ready_world(holder: Holder) -> FlagWorld:
    world = FlagWorld()
    world.flags["ready"] = True
    world.holder_value = holder
    return world


@pytest.mark.parametrize(
    ("holder", "cause"),
    [(Holder.ROBOT, Cause.WRONG_HOLDER), (Holder.HUMAN, Cause.CRITERION_FAILED), (Holder.NONE, Cause.OBJECT_LOST)],
)
def test_a_finished_sequence_that_fails_its_criterion_names_why(holder: Holder, cause: Cause) -> None:
    verdict = Verdict(False, ("FAILED object held by robot",), wanted_holder=Holder.HUMAN)
    result, _ = run(one_phase(flag_state("go", "ready", "done")), world=ready_world(holder), verdict=verdict)
    assert (result.outcome, result.cause) == (Outcome.FAILED, cause)
    assert result.reason == "FAILED object held by robot"
    assert result.object_lost is (cause is Cause.OBJECT_LOST)


def grip_then_break(*actions: str, regrip: bool = False) -> EpisodeResult:
    """Close the gripper, then after 0.5 s run ``actions`` while the world reports the grip breaking (and again)."""
    world = FlagWorld()

    def script(stepped: ScriptedWorld) -> None:
        if abs(stepped.time - 0.496) < 1e-9:
            world.flags["late"] = True
        if abs(stepped.time - 0.512) < 1e-9:
            world.latches.append(LatchEvent(stepped.time, LatchChange.BREAK, Holder.ROBOT, "a pad lost the object"))
        if regrip and abs(stepped.time - 0.56) < 1e-9:
            world.latches.append(LatchEvent(stepped.time, LatchChange.ENGAGE, Holder.ROBOT))

    world.script = script
    grip = State("grip", (call("close_gripper"),), (Exit(call("flag", name="late"), "late"),))
    late = State("late", tuple(call(action) for action in actions), (Exit(call("elapsed", seconds=0.1), "done"),))
    return run(one_phase(grip, late), world=world, verdict=PASS)[0]


def test_the_grip_changes_the_world_reports_join_the_event_log() -> None:
    result = grip_then_break()
    entry = result.trace.first("latch_break")
    assert entry is not None
    assert entry.t == pytest.approx(0.512)
    assert entry.detail == "robot: a pad lost the object"


def test_an_object_torn_from_a_gripper_never_commanded_open_is_a_forced_extraction() -> None:
    result = grip_then_break()
    assert (result.outcome, result.cause) == (Outcome.FAILED, Cause.FORCED_EXTRACTION)
    assert result.reason.startswith("the grip was torn open at 0.512 s (robot: a pad lost the object)")


def test_an_object_that_leaves_an_opened_gripper_is_no_forced_extraction() -> None:
    assert grip_then_break("open_gripper").cause is Cause.SUCCESS


def test_a_grip_torn_open_and_gripped_again_is_no_forced_extraction() -> None:
    assert grip_then_break(regrip=True).cause is Cause.SUCCESS
