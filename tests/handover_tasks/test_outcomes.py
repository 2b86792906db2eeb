"""Every episode names its cause, on every engine: the grips the physics broke count, not only the end state."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fsmcore.episode.causes import Cause
from fsmcore.episode.runner import EpisodeResult, Outcome
from fsmcore.machine.context import Thresholds
from handover_tasks.cli import main
from handover_tasks.sequences import SequenceOptions
from handover_tasks.session import HandoverRun, run_handover
from tests.engines import BACKENDS
from tests.episodes import PERSON_TASKS, episode


def grip_events(result: EpisodeResult, grasper: str) -> list[str]:
    return [entry.event for entry in result.trace.events if entry.detail.partition(":")[0] == grasper]


@pytest.mark.parametrize("backend", BACKENDS)
def test_an_object_torn_out_of_a_gripper_never_commanded_open_is_a_forced_extraction(backend: str) -> None:
    # alpha 100 m/s: the release rule never fires, so the receiver pulls the object out of the closed grip.
    result = run_handover(HandoverRun(backend=backend, thresholds=Thresholds(alpha=100.0)))
    assert (result.outcome, result.cause) == (Outcome.FAILED, Cause.FORCED_EXTRACTION), result.reason
    assert result.verdict.success  # the end state alone looks like a handover
    assert "latch_break" in grip_events(result, "robot")
    assert "release" not in result.trace.event_names()


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("task", PERSON_TASKS)
def test_the_default_handovers_succeed_and_record_their_grips(task: str, backend: str) -> None:
    result = episode(task, backend=backend)
    assert (result.outcome, result.cause) == (Outcome.SUCCESS, Cause.SUCCESS), result.reason
    assert grip_events(result, "robot")[0] == "latch_engage"
    assert "latch_engage" in grip_events(result, "human")


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_person_who_never_comes_is_a_timeout(backend: str) -> None:
    run = HandoverRun(backend=backend, participant="absent", options=SequenceOptions(wait_timeout=2.0))
    result = run_handover(run)
    assert (result.outcome, result.cause) == (Outcome.TIMEOUT, Cause.TIMEOUT), result.reason
    assert result.reason == "timed out in transfer.wait_for_receiver after 2 s"


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_move_that_gives_up_is_aborted(backend: str) -> None:
    result = run_handover(HandoverRun(backend=backend, options=SequenceOptions(move_timeout=0.5)))
    assert (result.outcome, result.cause) == (Outcome.ABORTED, Cause.ABORTED), result.reason
    assert result.reason.startswith("reached terminal aborted from approach.move_to_object on timeout")


def test_the_cli_prints_the_cause_and_exits_one_for_a_torn_out_object(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(["run", "--alpha", "100", "--quiet", "--out", str(tmp_path)])
    assert code == 1
    assert capsys.readouterr().out.startswith("outcome: failed, cause: forced_extraction (the grip was torn open at ")
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert (summary["outcome"], summary["cause"], summary["success"]) == ("failed", "forced_extraction", False)
