"""``handover validate-impedance``: outputs, exit codes, one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from handover_tasks.cli import main
from handover_tasks.impedance_validation import AXES
from tests.handover_tasks.cli_helpers import bad_input_error


def test_a_short_rigid_validation_writes_json_csv_and_figure(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(["validate-impedance", "--behavior", "rigid", "--duration", "2.5", "--out", str(tmp_path)])
    printed = capsys.readouterr().out
    assert code == 0
    assert "5 N on x for 2.5 s" in printed
    assert "rigid" in printed
    summary = json.loads((tmp_path / "validation.json").read_text())
    assert summary["passed"] is True
    assert summary["experiment"]["control_rate_hz"] == 62.5
    assert summary["experiment"]["x_ddot"].startswith("forward difference")
    rigid = summary["behaviors"]["rigid"]
    assert set(rigid["axes"]) == set(AXES)
    for axis in rigid["axes"].values():
        assert {"nrmse", "steady_displacement", "expected_displacement", "settle_s", "coupling"} <= axis.keys()
    assert rigid["axes"]["x"]["expected_displacement"] == pytest.approx(0.025)
    assert rigid["gains"]["stiffness"][0][0] == 200.0
    assert len(rigid["gains"]["damping"]) == 6
    assert "stiffness_ratio" not in summary
    header = (tmp_path / "rigid.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["t", "at_tick", "x_tilde_x"]
    assert {"x_tilde_predicted_yaw", "x_ddot_x", "f_ext_x", "thrust_fx", "arm_q2"} <= set(header)
    assert (tmp_path / "fig2.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_saturated_push_runs_but_exits_one(tmp_path: Path) -> None:
    figure = tmp_path / "figures" / "astrobee.png"
    arguments = ["--behavior", "rigid", "--duration", "1", "--propulsion", "astrobee", "--figure", str(figure)]
    code = main(["validate-impedance", *arguments, "--out", str(tmp_path)])
    assert code == 1
    summary = json.loads((tmp_path / "validation.json").read_text())
    assert summary["experiment"]["propulsion"] == "astrobee"
    assert summary["passed"] is False
    assert figure.exists()
    assert not (tmp_path / "fig2.png").exists()


def test_a_push_that_blows_up_the_physics_ends_with_the_reason(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(["validate-impedance", "--force", "1e6", "--out", str(tmp_path)])
    assert code == 1
    assert "the record stopped early, no numbers: a joint moves faster than" in capsys.readouterr().out
    summary = json.loads((tmp_path / "validation.json").read_text())
    assert summary["behaviors"]["rigid"]["checks"] == {"record_complete": False}
    assert summary["passed"] is False
    assert "stiffness_ratio" not in summary
    assert not (tmp_path / "fig2.png").exists()


def test_a_push_through_the_rpy_singularity_ends_with_the_reason(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    arguments = ["--axis", "pitch", "--force", "100", "--behavior", "rigid", "--duration", "2"]
    assert main(["validate-impedance", *arguments, "--out", str(tmp_path)]) == 1
    assert "no numbers: at t=" in capsys.readouterr().out
    summary = json.loads((tmp_path / "validation.json").read_text())
    assert "within 1 deg of +-90 deg" in summary["behaviors"]["rigid"]["instability"]


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--behavior", "floppy"], "unknown behavior 'floppy'; valid behaviors: both, compliant, rigid"),
        (["--axis", "w"], "unknown axis 'w'; valid axes: pitch, roll, x, y, yaw, z"),
        (["--backend", "havok"], "unknown backend 'havok'; valid backends: mujoco"),
        (["--force", "0"], "argument --force: must be a number of size 0.001 to 1e+06 N (either sign), got '0'"),
        (["--force", "inf"], "argument --force: must be a number of size 0.001 to 1e+06 N (either sign), got 'inf'"),
        (["--duration", "-2"], "argument --duration: must be a number above 0.1 up to 600 s, got '-2'"),
        (["--control-rate", "300"], "--control-rate: control rate 300 Hz is not a whole number of 1 ms physics"),
    ],
)
def test_bad_input_exits_two_with_one_line(
    arguments: list[str], message: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    assert message in bad_input_error(["validate-impedance", *arguments, "--out", str(tmp_path)], capsys)
    assert not (tmp_path / "validation.json").exists()
