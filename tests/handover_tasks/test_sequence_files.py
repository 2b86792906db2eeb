"""Sequence files of the handover tasks: their run settings, and the ``handover`` command's run, draw, check, export."""

from __future__ import annotations

import json
import shutil
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

import fsmcore.machine.validation
from fsmcore.machine.compiler import CompiledSequence
from fsmcore.machine.diagrams import DiagramFormat, diagram
from fsmcore.machine.files import SequenceDocument, dumps, read_text
from fsmcore.machine.validation import Problem, SequenceError, validate
from handover_tasks.cli import main
from handover_tasks.cli.export import write_all
from handover_tasks.run_settings import RunSettings, RunSettingsKeys
from handover_tasks.sequence_files import TARGET_NAMES, load
from handover_tasks.sequences import SequenceOptions, collaborative, human_to_robot, robot_to_human
from handover_tasks.tasks import TASKS

PROJECT = Path(__file__).resolve().parents[2]
SHIPPED = PROJECT / "sequences"
needs_dot = pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz's 'dot' program is not installed")


def exit_code(arguments: list[str]) -> int | str | None:
    try:
        return main(arguments)
    except SystemExit as exited:
        return exited.code


def one_error_line(capsys: pytest.CaptureFixture[str]) -> str:
    error = capsys.readouterr().err.strip().splitlines()
    assert len(error) == 1, error
    return error[0]


SETTINGS = """\
sequence: tiny
task: robot-to-human
thresholds: {alpha: 0.08}
impedance: {stiffness: [100, 10], damping_ratio: 0.9}
phases:
  - {phase: wait, children: [{state: dwell, exits: [{guard: {elapsed: {seconds: 1}}, target: done}]}]}
terminals: {done: finished}
"""


def refused(text: str) -> list[Problem]:
    with pytest.raises(SequenceError) as error:
        read_text(text, "seq.yaml", extension=RunSettingsKeys())
    return list(error.value.problems)


@pytest.mark.parametrize("options", [SequenceOptions(), SequenceOptions(wait_timeout=1.0, grasp_retries=0)])
def test_the_shipped_sequences_are_valid(options: SequenceOptions) -> None:
    for sequence in (robot_to_human(options), human_to_robot(options), collaborative(options)):
        assert validate(sequence, targets=TARGET_NAMES) == []


def test_a_file_reads_its_run_settings() -> None:
    keys = RunSettingsKeys()
    document = read_text(SETTINGS, extension=keys)
    assert keys.settings == RunSettings("robot-to-human", {"alpha": 0.08}, (100.0, 10.0), 0.9)
    assert document.line("task") == 2
    assert document.line("impedance") == 4
    assert document.problems() == []


@pytest.mark.parametrize("build", [robot_to_human, human_to_robot, collaborative])
def test_a_shipped_sequence_exports_and_reads_back_to_the_same_machine(build: object) -> None:
    sequence = build(SequenceOptions(wait_timeout=7.5, grasp_retries=2))  # type: ignore[operator]
    settings = RunSettings("some-task", {"beta": 0.2}, (50.0, 5.0), 0.8)
    text = dumps(SequenceDocument(sequence), extension=RunSettingsKeys(settings))
    keys = RunSettingsKeys()
    back = read_text(text, extension=keys)
    assert back.sequence == sequence
    assert keys.settings == settings
    original, reread = CompiledSequence(sequence), CompiledSequence(back.sequence)
    assert reread.transitions == original.transitions
    assert diagram(reread, DiagramFormat.DOT) == diagram(original, DiagramFormat.DOT)
    assert dumps(back, extension=keys) == text


@pytest.mark.parametrize(
    ("setting", "line", "fragment"),
    [
        ("thresholds: {beta: 1.5}", 2, "threshold 'beta': threshold beta is an aperture and must be below 1, got 1.5"),
        ("thresholds: {alpha: 5e-2}", 2, "must be a number, got '5e-2' (YAML reads 5e-2 as a string"),
        ("thresholds:\n  gamma: 1", 3, "'thresholds': unknown key 'gamma'; valid keys: alpha, beta, open_aperture"),
        ("thresholds: {settle_time: 0}", 2, "threshold settle_time must be a positive finite number, got 0"),
        ("impedance: {stiffness: [200, -20]}", 2, "each stiffness must be a positive finite number, got -20"),
        ("impedance: {stiffness: [200]}", 2, "'stiffness' must be [LINEAR, ANGULAR] (N/m, N m/rad)"),
        ("impedance: {stiffness: 200}", 2, "'impedance': 'stiffness' must be a list, got '200'"),
        ("impedance: {damping_ratio: .nan}", 2, "'damping_ratio' must be a positive finite number, got nan"),
        ("task: [a, b]", 2, "'task' must be a string, got a list"),
        (
            "tasks: a",
            2,
            "unknown key 'tasks' (did you mean 'task'?); valid keys: sequence, description, task, catalog,",
        ),
    ],
)
def test_bad_run_settings_are_refused_at_their_line(setting: str, line: int, fragment: str) -> None:
    problems = refused(f"sequence: x\n{setting}\nphases: []\nterminals: {{}}\n")
    assert any(problem.line == line and fragment in f"{problem.subject}: {problem.message}" for problem in problems), (
        problems
    )


def test_every_problem_of_the_run_settings_is_listed_with_the_sequence_s() -> None:
    text = "sequence: x\ndescriptoin: y\nthresholds: {beta: 2}\nphases: {}\nterminals: {done: finished}\n"
    assert [problem.line for problem in refused(text)] == [2, 3, 4]


def test_shipped_sequence_files_are_up_to_date(tmp_path: Path) -> None:
    for path in write_all(tmp_path):
        shipped = SHIPPED / path.name
        assert shipped.exists(), f"{shipped} is missing: run 'handover export --all sequences'"
        assert shipped.read_text() == path.read_text(), f"{shipped} is stale: run 'handover export --all sequences'"


@pytest.mark.parametrize("task", list(TASKS))
def test_a_shipped_sequence_file_is_the_same_machine_as_the_task(task: str) -> None:
    loaded = load(SHIPPED / f"{task}.yaml")
    declared = TASKS[task].build(SequenceOptions())
    assert loaded.task == task
    assert loaded.sequence == declared
    assert CompiledSequence(loaded.sequence).transitions == CompiledSequence(declared).transitions


def count_calls(monkeypatch: pytest.MonkeyPatch, function: Callable[..., Any], holders: list[object]) -> list[int]:
    """Count the calls of ``function`` under every name ``holders`` (modules, classes) keep it by: a one-item list."""
    calls = [0]

    def counted(*args: Any, **kwargs: Any) -> Any:
        calls[0] += 1
        return function(*args, **kwargs)

    for holder in holders:
        for name, value in list(vars(holder).items()):
            if value is function:
                monkeypatch.setattr(holder, name, counted)
    return calls


def test_run_a_sequence_file_on_mujoco_with_a_live_diagram(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """The run validates and compiles the file once: the episode and the live diagram share the result."""
    validations = count_calls(monkeypatch, fsmcore.machine.validation.validate, list(sys.modules.values()))
    compilations = count_calls(monkeypatch, CompiledSequence.__init__, [CompiledSequence])
    live = tmp_path / "live.mmd"
    arguments = ["run", "--sequence", str(SHIPPED / "human-to-robot.yaml"), "--out", str(tmp_path), "--quiet"]
    assert main([*arguments, "--live-diagram", str(live)]) == 0
    assert (validations, compilations) == ([1], [1])
    assert "outcome: success" in capsys.readouterr().out
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["task"] == "human-to-robot"
    assert summary["sequence"] == "human-to-robot"
    text = live.read_text()
    assert 'state "done (active)" as done' in text
    assert "  Class done s_active" in text


def test_run_refuses_a_bad_file_listing_every_problem(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.yaml"
    text = (SHIPPED / "human-to-robot.yaml").read_text()
    bad.write_text(text.replace("target: check_grasp", "target: check_grsp").replace("[signal]", "[signall]"))
    assert exit_code(["run", "--sequence", str(bad), "--out", str(tmp_path)]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert lines[0] == f"handover run: error: {bad} has 4 problems:"
    # one line per problem: the file and line, then what is wrong
    expected = [(32, "unknown action 'signall'"), (44, "leads to unknown state 'check_grsp'")]
    # what the broken target leaves behind is reported too
    expected += [
        (45, "'transfer.check_grasp': cannot be reached"),
        (55, "'transfer.reopen_gripper': cannot be reached"),
    ]
    for line, (number, fragment) in zip(lines[1:], expected, strict=True):
        assert line.startswith(f"  {bad}:{number}: "), line
        assert fragment in line
    assert not (tmp_path / "summary.json").exists()


@pytest.mark.parametrize(
    ("edit", "extra", "message"),
    [
        (("task: human-to-robot\n", ""), [], "names no task; add 'task: NAME' or pass --task"),
        (
            ("task: human-to-robot", "task: human-to-rob"),
            [],
            ":5: 'task': unknown task 'human-to-rob' (did you mean 'human-to-robot'?)",
        ),
        (("", ""), ["--retries", "1"], "--wait-timeout and --retries apply to the shipped tasks"),
        (("", ""), ["--task", "juggling"], "unknown task 'juggling'; valid tasks:"),
    ],
)
def test_run_refuses_what_a_sequence_file_cannot_do(
    edit: tuple[str, str], extra: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "seq.yaml"
    text = (SHIPPED / "human-to-robot.yaml").read_text()
    path.write_text(text.replace(*edit) if edit[0] else text)
    assert exit_code(["run", "--sequence", str(path), "--out", str(tmp_path), *extra]) == 2
    assert message in capsys.readouterr().err


def test_diagram_of_a_file_with_the_active_nested_state(capsys: pytest.CaptureFixture[str]) -> None:
    file = str(SHIPPED / "collaborative.yaml")
    assert main(["diagram", "--sequence", file, "--active", "give.transfer.signal"]) == 0
    mermaid = capsys.readouterr().out
    assert 'state "signal (active)" as give.transfer.signal' in mermaid
    assert 'state "signal" as receive.transfer.signal' in mermaid
    assert "  Class give s_active" in mermaid
    assert "  Class receive s_default" in mermaid
    assert main(["diagram", "--sequence", file, "--format", "dot", "--active", "give.transfer.signal"]) == 0
    dot = capsys.readouterr().out
    active = [line for line in dot.splitlines() if "darksalmon" in line]
    assert len(active) == 1
    assert active[0].strip().startswith('"give.transfer.signal"')


def test_diagram_refuses_an_unknown_active_state(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["diagram", "--task", "human-to-robot", "--active", "transfer.dance"]) == 2
    assert one_error_line(capsys).startswith(
        "handover diagram: error: unknown state 'transfer.dance'; the states are: approach.open_gripper,"
    )


@needs_dot
@pytest.mark.parametrize(("form", "magic"), [("png", b"\x89PNG"), ("svg", b"<?xml")])
def test_diagram_renders_images_with_graphviz(form: str, magic: bytes, tmp_path: Path) -> None:
    out = tmp_path / f"h2r.{form}"
    assert main(["diagram", "--task", "human-to-robot", "--format", form, "--out", str(out)]) == 0
    assert out.read_bytes().startswith(magic)


def test_images_without_graphviz_are_one_clear_line(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(shutil, "which", lambda _name: None)
    assert main(["diagram", "--task", "human-to-robot", "--format", "svg"]) == 2
    assert one_error_line(capsys) == (
        "handover diagram: error: drawing SVG needs Graphviz's 'dot' program (Debian: apt-get install graphviz);"
        " the mermaid and dot formats need nothing"
    )
    assert exit_code(["run", "--live-diagram", str(tmp_path / "live.png"), "--out", str(tmp_path)]) == 2
    assert one_error_line(capsys) == (
        f"handover run: error: --live-diagram {tmp_path / 'live.png'}: drawing PNG needs Graphviz's 'dot' program"
        " (Debian: apt-get install graphviz); the mermaid and dot formats need nothing"
    )


def test_a_png_needs_a_file(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["diagram", "--task", "human-to-robot", "--format", "png"]) == 2
    assert one_error_line(capsys) == "handover diagram: error: png is binary: write it to a file with --out FILE"


def test_check_says_which_files_are_valid(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    good = str(SHIPPED / "robot-to-human.yaml")
    assert main(["check", good]) == 0
    assert capsys.readouterr().out == f"{good}: sequence 'robot-to-human' is valid (13 states, task robot-to-human)\n"
    bad = tmp_path / "bad.yaml"
    bad.write_text("sequence: x\n")
    assert main(["check", good, str(bad)]) == 2
    captured = capsys.readouterr()
    problems = captured.err.splitlines()[1:]
    assert [problem.startswith(f"  {bad}:1: the file: ") for problem in problems] == [True, True]
    assert "key 'phases' is missing" in problems[0]
    assert "key 'terminals' is missing" in problems[1]


def test_a_file_missing_its_terminals_lists_every_other_problem_too(tmp_path: Path) -> None:
    shipped = (SHIPPED / "robot-to-human.yaml").read_text()
    broken = tmp_path / "broken.yaml"
    broken.write_text(
        shipped.replace("terminals: {done: finished, aborted: aborted}\n", "")
        .replace("{guard: arrived, target: grasp_object}", "{guard: arived, target: grasp_object}")
        .replace("move_to: {target: retreat}", "move_to: {target: nowhere}")
    )
    with pytest.raises(SequenceError) as refused:
        load(broken)
    problems = [str(problem) for problem in refused.value.problems]
    assert problems[0] == f"{broken}:3: the file: key 'terminals' is missing"
    assert any("unknown guard 'arived' (did you mean 'arrived'?)" in problem for problem in problems)
    assert any("flies to unknown target 'nowhere'" in problem for problem in problems)
    unknown_terminals = [problem for problem in problems if "leads to unknown state 'aborted'" in problem]
    # The three moves' timeouts, the missed grasp's two ways out, and the refetch's three states' two each.
    assert len(unknown_terminals) == 11
    assert len(problems) == 16  # with the two mistyped guards (move_to_object's and close_in's)


def test_export_prints_a_task_as_a_file(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["export", "--task", "robot-to-human"]) == 0
    assert capsys.readouterr().out == (SHIPPED / "robot-to-human.yaml").read_text()
