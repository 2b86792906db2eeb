"""A participant's session on the real MuJoCo engine, as the experimenter runs it: the CLI in a subprocess."""

import dataclasses
import os
import signal
import sqlite3
import subprocess
import time
from collections import Counter
from pathlib import Path

import pytest

from fsmcore.machine import Event
from handover_tasks.participants import make_hand_source
from handover_tasks.session import run_handover
from handover_tasks.study.protocol import read
from handover_tasks.study.runner import PRACTICE_TASK, parse_hand, practice_sequence, round_run
from handover_tasks.study.schedule import schedule
from tests.handover_tasks.study.study_helpers import (
    PAPER,
    TWO_ROUNDS,
    command,
    handover,
    recording,
    rows,
    study_folder,
)


def _running_round(study: Path, after: int, deadline: float) -> int:
    """Wait until a round later than ``after`` is in progress; return it."""
    while time.monotonic() < deadline:
        try:
            running = rows(study, "SELECT round FROM rounds WHERE status = 'running' AND round > ?", (after,))
        except sqlite3.OperationalError:  # the session has not created the database (or its tables) yet
            running = []
        if running:
            return int(running[0]["round"])
        time.sleep(0.1)
    raise AssertionError("no round started in time")


def test_a_simulated_participant_killed_mid_round_resumes_without_losing_or_repeating_rounds(tmp_path):
    study = study_folder(tmp_path, PAPER.read_text())
    arguments = ("study", "run", "--study-dir", study, "--participant-id", "P03", "--hand", "person:3")
    session = subprocess.Popen(
        command(*arguments, "--practice-seconds", "0"), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
    )
    try:
        killed = _running_round(study, 2, time.monotonic() + 120.0)
        time.sleep(0.5)  # inside the episode, before its files are written
        os.kill(session.pid, signal.SIGKILL)
        session.wait(timeout=30)
    finally:
        session.kill()
    assert rows(study, "SELECT status FROM rounds WHERE round = ?", (killed,)) == [{"status": "running"}]
    assert len(rows(study, "SELECT round FROM rounds WHERE status = 'done'")) == killed - 1

    refused = handover(*arguments, "--practice-seconds", "0")
    assert refused.returncode == 2
    assert refused.stderr.strip().splitlines() == [
        f"handover study: error: participant P03 is already in {study / 'study.sqlite'}; "
        "continue their session with --resume, or choose another id"
    ]

    resumed = handover(*arguments, "--resume")
    assert resumed.returncode == 0, resumed.stderr
    assert f"{13 - killed} rounds run" in resumed.stdout

    done = rows(study, "SELECT * FROM rounds ORDER BY round")
    assert [row["status"] for row in done] == ["done"] * 12
    protocol = read(study / "protocol.yaml")
    planned = schedule(protocol, "P03")
    assert [(row["task"], row["behavior"], row["repetition"]) for row in done] == [
        (r.condition.task, r.condition.behavior, r.repetition) for r in planned
    ]
    assert set(Counter((row["task"], row["behavior"]) for row in done).values()) == {2}
    assert all(row["outcome"] in ("success", "failed", "timeout", "aborted") for row in done)
    assert all((study / row["run_dir"] / "summary.json").is_file() for row in done)
    assert not list((study / "runs" / "P03").glob(".*partial"))
    finished = Counter(row["round"] for row in rows(study, "SELECT round FROM log WHERE event = 'round_finished'"))
    assert finished == Counter(range(1, 13))
    started = Counter(row["round"] for row in rows(study, "SELECT round FROM log WHERE event = 'round_started'"))
    assert started[killed] == 2
    assert rows(study, "SELECT round FROM log WHERE event = 'round_interrupted'") == [{"round": killed}]
    assert rows(study, "SELECT COUNT(*) AS n FROM answers") == [{"n": 0}]  # a simulated person answers nothing


def test_terminal_answers_piped_on_stdin_reach_the_database_and_off_scale_ones_are_asked_again(tmp_path):
    study = study_folder(tmp_path, TWO_ROUNDS)
    replay = recording(tmp_path)
    answers = "5\n12\nx\n7\n0\n3\n9\n"
    arguments = ("study", "run", "--study-dir", study, "--participant-id", "P01", "--hand", f"replay:{replay}")
    result = handover(*arguments, "--questionnaire", "terminal", "--practice-seconds", "0", stdin=answers)
    assert result.returncode == 0, result.stderr
    assert result.stdout.count("refused:") == 3
    assert "S2: answer a whole number from 1 to 9, got '12'" in result.stdout
    stored = rows(study, "SELECT round, item, value FROM answers ORDER BY round, item")
    assert [(row["round"], row["item"], row["value"]) for row in stored] == [
        (1, "S1", 5),
        (1, "S2", 7),
        (2, "S1", 3),
        (2, "S2", 9),
    ]


def test_answers_that_end_early_store_nothing_of_the_round(tmp_path):
    study = study_folder(tmp_path, TWO_ROUNDS)
    replay = recording(tmp_path)
    arguments = ("study", "run", "--study-dir", study, "--participant-id", "P01", "--hand", f"replay:{replay}")
    result = handover(*arguments, "--questionnaire", "terminal", "--practice-seconds", "0", stdin="4\n")
    assert result.returncode == 2
    assert "the answers ended before S2 of round 1" in result.stderr
    assert rows(study, "SELECT status FROM rounds WHERE round = 1") == [{"status": "running"}]
    assert rows(study, "SELECT COUNT(*) AS n FROM answers") == [{"n": 0}]


def test_the_practice_holds_station_with_impedance_control_on() -> None:
    hand = parse_hand("person:2")
    run = dataclasses.replace(round_run(read(PAPER), PRACTICE_TASK, "rigid", hand), sequence=practice_sequence(2.0))
    result = run_handover(run, make_hand_source(run.participant_name))
    events = [(entry.t, entry.event) for entry in result.trace.events]
    on = next(t for t, event in events if event == Event.IC_ON)
    off = next(t for t, event in events if event == Event.IC_OFF)
    assert off - on == pytest.approx(2.0, abs=0.05)
    assert result.sim_time < 3.0


def test_a_second_session_of_a_participant_whose_session_still_runs_is_refused(tmp_path):
    """``--resume`` beside a live session (its participant slow to answer, not a dead process) runs nothing."""
    study = study_folder(tmp_path, TWO_ROUNDS)
    replay = recording(tmp_path)
    arguments = ("study", "run", "--study-dir", study, "--participant-id", "P01", "--hand", f"replay:{replay}")
    first = subprocess.Popen(
        command(*arguments, "--questionnaire", "terminal", "--practice-seconds", "0"),
        stdin=subprocess.PIPE,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        _running_round(study, 0, time.monotonic() + 120.0)  # then it waits for answers nobody gives yet
        second = handover(*arguments, "--questionnaire", "terminal", "--resume", stdin="5\n" * 4)
        _, first_errors = first.communicate(input="5\n6\n7\n8\n", timeout=300)
    finally:
        first.kill()
    assert second.returncode == 2
    assert second.stderr.strip().splitlines() == [
        f"handover study: error: participant P01 has a session running in another process "
        f"(it holds {study / 'runs' / 'P01' / '.session.lock'}); let it end, or stop it, before starting another"
    ]
    assert first.returncode == 0, first_errors
    finished = Counter(row["round"] for row in rows(study, "SELECT round FROM log WHERE event = 'round_finished'"))
    assert finished == Counter({1: 1, 2: 1})
    assert [row["value"] for row in rows(study, "SELECT value FROM answers ORDER BY round, item")] == [5, 6, 7, 8]
    assert len(rows(study, "SELECT * FROM sessions")) == 1
