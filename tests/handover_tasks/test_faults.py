"""The fault catalog: every fault named, parameterised, range-checked, seeded, and injected where it says."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fsmcore.control.propulsion import AstrobeePropulsion
from fsmcore.engine.interfaces import HandCommand
from fsmcore.engine.scene import SceneSpec
from fsmcore.episode.hand_source import HandSource, SceneView
from fsmcore.episode.safeguards import APERTURE_LOSS
from fsmcore.geometry import Pose
from handover_tasks.cli import main
from handover_tasks.faults import FAULTS, FaultError, parse_fault
from handover_tasks.sequences import ReleaseRule, SequenceOptions
from handover_tasks.session import HandoverRun, run_handover
from handover_tasks.sweeps.spec import SpecError, read_text
from tests.doubles import HANDOVER, ScriptedWorld
from tests.handover_tasks.cli_helpers import bad_input_error


def test_handover_list_faults_prints_one_runnable_name_per_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["list", "faults"]) == 0
    names = capsys.readouterr().out.split()
    assert names == list(FAULTS)
    assert len(names) >= 19
    for name in names:
        assert parse_fault(name).text == name  # each runs with its defaults


@pytest.mark.parametrize("name", list(FAULTS))
def test_every_fault_says_what_it_does_and_what_the_robot_should_do_and_its_defaults_are_in_range(name: str) -> None:
    entry = FAULTS.entry(name)
    assert entry.description
    assert entry.value.expected
    for param in entry.value.params:
        assert param.low <= param.default <= param.high
        assert param.read(repr(param.default)) == param.default


def test_docs_faults_describes_every_fault() -> None:
    text = (Path(__file__).parents[2] / "docs" / "faults.md").read_text()
    assert all(f"| `{name}` |" in text for name in FAULTS)


def test_a_choice_written_canonically_reads_back_the_same() -> None:
    choice = parse_fault(" bump: duration=0.5 , low=10")
    assert choice.text == "bump:low=10,duration=0.5"
    assert parse_fault(choice.text) == choice
    assert choice.values["high"] == 30.0


@pytest.mark.parametrize(
    ("text", "says"),
    [
        ("no-such-fault", "unknown fault 'no-such-fault'; valid faults: aperture-nan"),
        ("bump:strength=3", "fault 'bump' has no parameter 'strength'; its parameters: low, high, duration"),
        ("bump:low=1000", "low must be a number in 0..100"),
        ("bump:low=nan", "low must be a number in 0..100"),
        ("nozzle-stuck:nozzle=1.5", "nozzle must be a whole number in 0..11"),
        ("bump:low", "'low' must be KEY=VALUE"),
        ("bump:low=1,low=2", "low is given twice"),
    ],
)
def test_a_bad_fault_is_refused_in_one_line(text: str, says: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(FaultError):
        parse_fault(text)
    assert says in bad_input_error(["run", "--fault", text], capsys)


def test_a_sweep_spec_checks_each_value_of_its_faults_axis_at_its_line() -> None:
    with pytest.raises(SpecError) as refused:
        read_text("grid:\n  faults:\n    - bump\n    - 'bump:low=1000'\n", "spec.yaml", Path.cwd())
    (problem,) = refused.value.problems
    assert problem.line == 4
    assert "low must be a number in 0..100" in problem.message


def test_the_object_mass_fault_scales_the_declared_mass() -> None:
    scene = parse_fault("object-mass:factor=3").injection(0, 0).scene(SceneSpec())
    assert scene.object.mass == pytest.approx(3 * SceneSpec().object.mass)


def test_a_stuck_open_nozzle_blows_when_nothing_is_asked_and_a_dead_module_blows_nothing() -> None:
    still = np.zeros(3), np.zeros(3), np.eye(3)
    healthy = AstrobeePropulsion().produce(*still)
    stuck = parse_fault("nozzle-stuck:nozzle=2,opening=1").injection(0, 0).propulsion(AstrobeePropulsion())
    assert np.abs(healthy.body).max() < 1e-6
    assert np.abs(stuck.produce(*still).body).max() > 0.05
    dead = parse_fault("impeller-off:module=1").injection(0, 0).propulsion(AstrobeePropulsion())
    push = np.array([0.0, -0.3, 0.0]), np.zeros(3), np.eye(3)
    made = AstrobeePropulsion().produce(*push)
    missed = dead.produce(*push)  # the allocator opens both modules' nozzles; the dead one's blow nothing
    assert np.allclose(made.force, push[0], atol=1e-6)
    assert not made.saturated
    assert missed.saturated
    assert not np.allclose(missed.force, push[0], atol=1e-3)


def test_sensing_noise_is_one_reading_per_tick_drawn_from_the_seed() -> None:
    def readings(seed: int) -> list[float]:
        world = ScriptedWorld()
        plant = parse_fault("velocity-noise:sigma=0.01").injection(seed, 0).plant(world.robot, lambda: world.time)
        values = []
        for _ in range(3):
            first, again = plant.ee_twist().linear, plant.ee_twist().linear
            assert (first == again).all()  # the guards and the monitors see one reading at a tick
            values.append(float(first[0]))
            world.step(1)
        return values

    assert readings(4) == readings(4)
    assert readings(4) != readings(5)
    assert len(set(readings(4))) == 3


class _Moving(HandSource):
    """A hand that moves 1 mm along x at every tick."""

    def command(self, view: SceneView) -> HandCommand:
        return HandCommand(view.time, view.rest_pose.translated((view.time * 1e-3, 0.0, 0.0)), 0.5)


def test_a_tracker_dropout_holds_the_hand_at_its_last_frame_for_the_gap_only() -> None:
    world = ScriptedWorld()
    view = SceneView(world, HANDOVER)
    source = parse_fault("tracker-dropout:duration=0.5,after=0.2,before=0.2").injection(0, 0).hand_source(_Moving())
    positions = []
    while world.time < 1.0:
        positions.append((world.time, source.command(view).pose.position[0]))
        world.step(16)
    before = [x for t, x in positions if t < 0.2]
    held = {x for t, x in positions if 0.2 <= t < 0.7}
    after = [x for t, x in positions if t >= 0.7]
    assert held == {before[-1]}  # the last frame before the gap, for the whole gap
    assert after
    assert min(after) > before[-1]  # and the hand follows the person again after it
    assert source.report()["fault_frames_missing"] == sum(1 for t, _ in positions if 0.2 <= t < 0.7)


def test_garbage_frames_are_refused_by_the_runs_safeguard_and_the_handover_still_succeeds() -> None:
    run = HandoverRun(faults=(parse_fault("tracker-nan:rate=0.2"), parse_fault("tracker-absurd:rate=0.2")))
    result = run_handover(run)
    assert int(str(result.extra["hand_commands_refused"])) > 100
    assert result.success, result.reason
    assert run.labels()["faults"] == ["tracker-nan:rate=0.2", "tracker-absurd:rate=0.2"]


@pytest.mark.parametrize(("task", "seed"), [("human-to-robot", 34), ("collaborative", 34), ("collaborative", 7)])
def test_a_missing_aperture_reading_decides_no_exit(task: str, seed: int) -> None:
    """Campaign finds. Person 34's grasp check meets a NaN: read as closed on nothing, it reopened in the person's hand.

    Person 7's retraction meets one on arrival: ``arrived_holding`` undecided, the next exit (``arrived``, to done)
    ended the collaborative task with the object still in the robot's gripper.
    """
    result = run_handover(
        HandoverRun(task=task, participant="person", seed=seed, faults=(parse_fault("aperture-nan"),))
    )
    assert result.success, result.reason
    assert result.retries == 0
    assert "grasp_failed" not in [entry.event for entry in result.trace.events]


def test_a_dead_aperture_sensor_aborts_the_episode_where_it_is_instead_of_waiting_for_the_budget() -> None:
    result = run_handover(HandoverRun(task="human-to-robot", faults=(parse_fault("aperture-nan:rate=1"),)))
    assert result.cause.value == "aborted"
    assert result.reason.startswith("aperture sensor lost: no finite aperture reading for 1."), result.reason
    assert result.sim_time < APERTURE_LOSS + 0.1


def test_a_fault_drawn_from_the_seed_makes_the_same_run_again_and_changes_the_run() -> None:
    bumped = HandoverRun(seed=2, faults=(parse_fault("bump:low=40,high=40,after=2,before=8"),))
    first, again = run_handover(bumped), run_handover(bumped)
    plain = run_handover(HandoverRun(seed=2))
    assert np.array_equal(first.trace.series, again.trace.series, equal_nan=True)
    assert first.trace.series.shape != plain.trace.series.shape or not np.array_equal(
        first.trace.series, plain.trace.series, equal_nan=True
    )


def test_pose_garbage_is_built_without_pose_of_checks() -> None:
    # The tracker faults build poses directly: Pose.of refuses them, as a frame from a tracker does not.
    with pytest.raises(ValueError, match="finite"):
        Pose.of((float("nan"), 0.0, 0.0))


@pytest.mark.parametrize(("rule", "success"), [(ReleaseRule.SPEED, True), (ReleaseRule.PULL, False)])
def test_a_pull_hidden_by_a_negative_bias_fools_the_pull_rule_only(rule: ReleaseRule, success: bool) -> None:
    """The speed rule reads no pull; the pull rule, shown 20 N less than the person pulls, never opens."""
    run = HandoverRun(options=SequenceOptions(release_rule=rule), faults=(parse_fault("pull-bias:bias=-20,sigma=0"),))
    result = run_handover(run)
    assert result.success is success, result.reason
    assert ("transfer.release" in [entry.path for entry in result.trace.timeline]) is success
    if not success:  # the gripper stayed shut: the person tears the object out, or the wait times out
        assert result.cause.value in {"forced_extraction", "timeout"}, result.reason


def test_an_object_knocked_off_the_closing_gripper_is_fetched_again_following_it_and_handed_over() -> None:
    """Person 1's bump (seeded) lands as the robot closes on the floating object: it backs off, opens, closes in."""
    result = run_handover(HandoverRun(participant="person", seed=1, faults=(parse_fault("bump"),)))
    paths = [entry.path for entry in result.trace.timeline]
    assert result.success, result.reason
    assert result.retries == 1
    missed = paths.index("approach.grasp_object")
    refetch = ["approach.back_off", "approach.reopen_gripper", "approach.close_in", "approach.grasp_object"]
    assert paths[missed + 1 : missed + 5] == refetch, paths
    assert "object_out_of_reach" not in [entry.event for entry in result.trace.events]


def test_an_object_knocked_away_faster_than_the_robot_may_fly_is_not_chased() -> None:
    """Person 8's bump sends the object off at about 0.7 m/s: the robot aborts where it missed, and says why."""
    result = run_handover(HandoverRun(participant="person", seed=8, faults=(parse_fault("bump"),)))
    paths = [entry.path for entry in result.trace.timeline]
    assert result.cause.value == "aborted"
    assert paths[-2:] == ["approach.grasp_object", "aborted"], paths
    assert result.reason.endswith("on object_out_of_reach"), result.reason
