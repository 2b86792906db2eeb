"""The ``handover`` command: exit codes, one-line errors, outputs and diagrams."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fsmcore.errors import ConfigError
from handover_tasks.cli import listing, main
from handover_tasks.cli.diagram import write_all
from tests.handover_tasks.cli_helpers import bad_input_error

PROJECT = Path(__file__).resolve().parents[2]


def test_default_run_succeeds_and_writes_the_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["run", "--out", str(tmp_path)])
    printed = capsys.readouterr().out
    assert code == 0
    assert "transfer" in printed
    assert "wait_for_receiver" in printed
    assert "outcome: success" in printed
    summary = json.loads((tmp_path / "summary.json").read_text())
    expected = {
        "task": "robot-to-human",
        "backend": "mujoco",
        "behavior": "rigid",
        "participant": "receiver",
        "seed": 0,
        "outcome": "success",
        "cause": "success",
        "success": True,
        "retries": 0,
        "object_holder_at_end": "human",
        "object_lost": False,
        "propulsion": "ideal",
        "thrust_saturated_fraction": 0.0,
    }
    assert expected.items() <= summary.items()
    for key in ("sim_time_s", "wall_time_s", "timeline", "events", "max_hand_force_n", "peak_thrust_n"):
        assert key in summary
    assert {"t", "phase", "state"} <= summary["timeline"][0].keys()
    events = {entry["event"] for entry in summary["events"]}
    assert {"ic_on", "ic_off", "gripper_open", "gripper_close", "signal", "release", "latch_engage"} <= events
    header = (tmp_path / "trace.csv").read_text().splitlines()[0]
    assert header.startswith("t,ic_error_x")
    assert header.endswith("thrust_tx,thrust_ty,thrust_tz,saturated")


def test_a_handover_that_does_not_succeed_exits_one(tmp_path: Path) -> None:
    code = main(
        [
            "run",
            "--task",
            "robot-to-human",
            "--participant",
            "absent",
            "--wait-timeout",
            "2",
            "--quiet",
            "--out",
            str(tmp_path),
        ]
    )
    assert code == 1
    assert json.loads((tmp_path / "summary.json").read_text())["outcome"] == "timeout"


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (
            ["--task", "juggling"],
            "unknown task 'juggling'; valid tasks: collaborative, human-to-robot, robot-to-human, robot-to-robot",
        ),
        (["--backend", "havok"], "unknown backend 'havok'; valid backends: mujoco"),
        (["--behavior", "floppy"], "unknown behavior 'floppy'; valid behaviors: compliant, rigid"),
        (["--participant", "ghost"], "unknown participant 'ghost'; valid participants: absent, bumper, early-let-go"),
        (["--seed", "-1"], "argument --seed: must be a whole number >= 0, got '-1'"),
        (["--alpha", "nan"], "argument --alpha: must be a number above 0 up to 1000 m/s, got 'nan'"),
        (["--beta", "0"], "argument --beta: must be a number between 0 and 1 (exclusive), got '0'"),
        (["--stiffness", "200,-5"], "argument --stiffness: must be a number above 0 up to 1e+06, got '-5'"),
        (["--stiffness", "inf,20"], "argument --stiffness: must be a number above 0 up to 1e+06, got 'inf'"),
        (["--stiffness", "-5,2"], "argument --stiffness: must be a number above 0 up to 1e+06, got '-5'"),
        (["--alpha", "-1e3"], "argument --alpha: must be a number above 0 up to 1000 m/s, got '-1e3'"),
        (["--stiffness=1e6,1e6"], "rigid stiffness 1e+06 N/m cannot be stable at 62.5 Hz control"),
        (["--damping-ratio", "-1"], "argument --damping-ratio: must be a number above 0 up to 100"),
        (["--propulsion", "warp"], "unknown propulsion 'warp'; valid propulsions: astrobee, ideal"),
    ],
)
def test_bad_input_exits_two_with_one_line(
    arguments: list[str], message: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    assert message in bad_input_error(["run", *arguments, "--out", str(tmp_path)], capsys)
    assert not (tmp_path / "summary.json").exists()


@pytest.mark.parametrize("form", ["mermaid", "dot"])
def test_diagram_prints_the_task(form: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["diagram", "--task", "human-to-robot", "--format", form]) == 0
    printed = capsys.readouterr().out
    assert "check_grasp" in printed
    assert "reopen_gripper" in printed


def test_diagram_refuses_an_unknown_format(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["diagram", "--task", "human-to-robot", "--format", "jpeg"]) == 2
    assert "unknown format 'jpeg'; valid formats: mermaid, dot, svg, png" in capsys.readouterr().err


def test_shipped_diagrams_are_up_to_date(tmp_path: Path) -> None:
    fresh = write_all(tmp_path)
    for path in fresh:
        shipped = PROJECT / "diagrams" / path.name
        assert shipped.exists(), f"{shipped} is missing: run 'handover diagram --all diagrams'"
        assert shipped.read_text() == path.read_text(), f"{shipped} is stale: run 'handover diagram --all diagrams'"


def test_any_project_error_is_one_line_and_exit_two_and_other_errors_are_not_hidden(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def refuse() -> dict[str, dict[str, str]]:
        raise ConfigError("the widget must be blue, got 'red'")

    monkeypatch.setattr(listing, "sections", refuse)
    assert bad_input_error(["list"], capsys) == "handover list: error: the widget must be blue, got 'red'\n"

    def crash() -> dict[str, dict[str, str]]:
        raise RuntimeError("a bug, not bad input")

    monkeypatch.setattr(listing, "sections", crash)
    with pytest.raises(RuntimeError, match="a bug"):
        main(["list"])
