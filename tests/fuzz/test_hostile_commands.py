"""A handful of hostile inputs through the real ``handover`` command in a subprocess: exit 2 and one
line, no traceback; and runs that are interrupted (SIGINT, SIGKILL) or that collide in one folder.

The fuzzers call the parsers in process; these check what a user sees end to end: the exit code,
the whole of standard error, and what is left on disk.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from handover_tasks.outputs import INCOMPLETE_SUFFIX, OutputError, RunFolderWriter

COMMAND = [sys.executable, "-c", "import sys; from handover_tasks.cli import main; sys.exit(main())"]


def handover(*arguments: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*COMMAND, *arguments], capture_output=True, text=True, timeout=300, cwd=cwd, check=False)


def hostile_files(folder: Path) -> dict[str, Path]:
    tower = "\n".join(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 12))
    files = {
        "alias.yaml": f"a0: &a0 [x]\n{tower}\nsequence: x\n",
        "deep.jsonl": '{"t": 0, "position": ' + "[" * 200_000 + "]" * 200_000 + "}\n",
        "number.yaml": "sequence: x\nphases: " + "9" * 5000 + "\n",
        "field.csv": "t,x,y,z,qw,qx,qy,qz,closure\n" + "1" * (200 * 1024) + "\n",
    }
    for name, text in files.items():
        (folder / name).write_text(text)
    return {name: folder / name for name in files}


@pytest.mark.parametrize(
    ("arguments", "expected"),
    [
        (["check", "{alias.yaml}"], "alias.yaml:2: the file: uses an alias"),
        (["check", "{number.yaml}"], "number.yaml:2: the file: has a number longer than 64 characters"),
        (["run", "--participant", "replay:{deep.jsonl}", "--out", "{out}"], "line 1: not a JSON object"),
        (["run", "--participant", "replay:{field.csv}", "--out", "{out}"], "line 2: is longer than 65536"),
        (["run", "--out", "{alias.yaml}"], "argument --out: "),
    ],
)
def test_a_hostile_input_exits_two_with_its_problem_and_no_traceback(
    tmp_path: Path, arguments: list[str], expected: str
) -> None:
    places = {name: str(path) for name, path in hostile_files(tmp_path).items()} | {"out": str(tmp_path / "run")}

    def placed(argument: str) -> str:
        for name, path in places.items():
            argument = argument.replace("{" + name + "}", path)
        return argument

    result = handover(*(placed(argument) for argument in arguments), cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert expected in result.stderr
    assert len(result.stderr.strip().split("\n")) <= 2  # a sequence file's refusal: its header, then its problem
    assert not (tmp_path / "run" / "summary.json").exists()


def _started(out: Path) -> subprocess.Popen[str]:
    process = subprocess.Popen(
        [*COMMAND, "run", "--quiet", "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    stage = out.with_name(out.name + INCOMPLETE_SUFFIX)
    deadline = time.monotonic() + 120.0
    while not stage.exists() and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(1.0)  # into the episode: the scene is built after the folder is locked and marked
    return process


def test_sigint_ends_the_run_as_aborted_with_its_files_written(tmp_path: Path) -> None:
    out = tmp_path / "run"
    process = _started(out)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=300)
    assert process.returncode == 130, err
    assert "Traceback" not in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["outcome"] == "aborted"
    assert summary["reason"].startswith("interrupted: by SIGINT")
    rows = (out / "trace.csv").read_text().splitlines()
    assert len(rows) > 2
    assert not out.with_name(out.name + INCOMPLETE_SUFFIX).exists()


def test_a_killed_run_leaves_a_folder_marked_incomplete_and_none_that_looks_finished(tmp_path: Path) -> None:
    out = tmp_path / "run"
    process = _started(out)
    os.kill(process.pid, signal.SIGKILL)
    process.communicate(timeout=60)
    assert not (out / "summary.json").exists()
    note = (out.with_name(out.name + INCOMPLETE_SUFFIX) / "INCOMPLETE").read_text()
    assert "has not finished" in note

    # The next run into the folder takes over: the lock died with the killed process.
    def write(folder: Path) -> list[Path]:
        (folder / "summary.json").write_text("{}")
        return [folder / "summary.json"]

    with RunFolderWriter(out) as writer:
        assert writer.commit(write) == [out / "summary.json"]
    assert not out.with_name(out.name + INCOMPLETE_SUFFIX).exists()


def test_a_second_run_into_a_locked_folder_is_refused_at_once(tmp_path: Path) -> None:
    out = tmp_path / "run"
    with RunFolderWriter(out), pytest.raises(OutputError, match="another run is writing it"):
        RunFolderWriter(out).acquire()
    RunFolderWriter(out).acquire()  # released: free again
