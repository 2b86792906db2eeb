"""A study session killed with SIGKILL at seeded random moments, resumed each time, loses and repeats nothing.

The session is the real one (``handover study run`` in a subprocess, the MuJoCo engine, a recorded
hand, the terminal questionnaire answered through a pipe as a scripted participant would). Each
attempt is killed in one of three phases, chosen at random with a random moment inside it:

* ``round``: while the episode runs or its run folder is written;
* ``questionnaire``: while the session waits for an answer (the test answers slowly then);
* ``write``: inside a database transaction, between its statements and its ``COMMIT``. A write lasts
  microseconds, so random kills would almost never land there: the test sets the database's test
  hook ``COMMIT_PAUSE_VARIABLE``, which holds every transaction open for ``PAUSE`` seconds and
  announces it, and kills inside that pause (in ``finish_round``, ``begin_round`` or
  ``start_session``).

Where the session really was when it died is read afterwards from everything it printed (its last
progress line or hook line), not assumed from the plan. Then ``--resume`` runs it again, until the
kills are spent and a last session completes the schedule. The database must pass
``PRAGMA integrity_check`` and hold every scheduled round exactly once, each with the answers the
session that finished it was given; its append-only log must tell the same story; every kept run
folder must be complete.

``HANDOVER_STUDY_KILLS`` sets the number of kills (default ``DEFAULT_KILLS``, for CI); the long run
of ``docs/study.md`` sets 50. The numbers (kills per phase, resumes, time) are printed (``pytest -s``).
"""

from __future__ import annotations

import contextlib
import csv
import json
import os
import random
import re
import signal
import sqlite3
import subprocess
import threading
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from handover_tasks.study.database import COMMIT_PAUSE_VARIABLE
from handover_tasks.study.lock import LOCK_NAME
from handover_tasks.study.protocol import read
from handover_tasks.study.schedule import schedule
from tests.handover_tasks.study.study_helpers import command, recording, rows, study_folder

DEFAULT_KILLS = 12
KILLS = int(os.environ.get("HANDOVER_STUDY_KILLS", str(DEFAULT_KILLS)))
PAUSE = 0.3
"""Seconds each transaction is held open before its COMMIT (the test hook)."""
ANSWER_DELAY = 0.25
"""Seconds the scripted participant takes per answer while a questionnaire kill is due."""
ATTEMPT_TIMEOUT = 180.0
"""A session that neither ends nor reaches its kill in this long is a hang."""
PID = "P01"
ITEMS = ("S1", "S2")
PHASES = ("round", "questionnaire", "write")
WRITES = ("finish_round", "finish_round", "finish_round", "begin_round", "start_session")
"""The transactions a ``write`` kill targets; the round's commit most often."""


def protocol(repetitions: int) -> str:
    """The quickest honest study: human-to-robot, both behaviors, a short practice, two items."""
    return f"""\
study: kills
tasks: [human-to-robot]
behaviors: {{rigid: {{label: A}}, compliant: {{label: B}}}}
repetitions: {repetitions}
ordering: {{scheme: random, seed: 1}}
practice: {{seconds: 2}}
questionnaire:
  items:
    - {{id: S1, text: The robot contributed for the fluency of the interaction.}}
    - {{id: S2, text: I was satisfied with the interaction.}}
"""


@dataclass(frozen=True)
class Plan:
    """Where to kill one attempt: a phase, at the first round >= ``round`` (and, for writes, which one)."""

    phase: str
    round: int
    write: str = "finish_round"


MARKERS = re.compile(
    r"(?P<practice>^practice: )"
    r"|(?P<running>^\S+ round (?P<running_round>\d+) of \d+ · .* · running$)"
    r"|(?P<finished>^\S+ round \d+ of \d+ · .* · (success|failed|timeout|aborted)$)"
    r"|(?P<questionnaire>Questionnaire for round (?P<questionnaire_round>\d+))"
    r"|(?P<open>^study test hook: (?P<open_name>\w+) open$)"
    r"|(?P<committed>^study test hook: (?P<committed_name>\w+) committed$)",
    re.MULTILINE,
)


def phase_of(output: str) -> str:
    """Where a session was when it died, from the last line that says so in what it printed."""
    found = list(MARKERS.finditer(output))
    if not found:
        return "startup"
    last = found[-1]
    if last["open"]:
        return "write"
    if last["questionnaire"]:
        return "questionnaire"
    if last["running"] or (last["committed"] and last["committed_name"] == "begin_round"):
        return "round"
    if last["practice"]:
        return "practice"
    if last["committed"] and last["committed_name"] in ("bind_protocol", "enroll", "start_session"):
        return "startup"
    return "between"  # a round committed, its line printed or the next not yet begun


@dataclass
class Attempt:
    """One ``handover study run`` process, its output read as it comes, its questionnaire answered."""

    process: subprocess.Popen[bytes]
    output: list[str] = field(default_factory=list)
    sent: dict[int, list[int]] = field(default_factory=dict)
    """The answers given in this attempt, per round."""
    episodes: list[float] = field(default_factory=list)
    """Wall-clock seconds of this attempt's round episodes (a round's commit to its questionnaire)."""

    def __post_init__(self) -> None:
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self) -> None:
        assert self.process.stdout is not None
        while chunk := os.read(self.process.stdout.fileno(), 65536):
            self.output.append(chunk.decode(errors="replace"))

    def text(self) -> str:
        return "".join(self.output)

    def answer(self, values: list[int], rng: random.Random) -> None:
        """Give one answer (to the prompt waiting); remembers it under the questionnaire's round."""
        value = rng.randint(1, 9)
        assert self.process.stdin is not None
        try:
            self.process.stdin.write(f"{value}\n".encode())
            self.process.stdin.flush()
        except BrokenPipeError:  # the session died between its prompt and this answer
            return
        values.append(value)

    def finish(self) -> str:
        """Wait for the process and for the last of its output."""
        self.process.wait(timeout=60)
        self.reader.join(timeout=60)
        if self.process.stdin is not None:
            with contextlib.suppress(BrokenPipeError):
                self.process.stdin.close()
        return self.text()


def enrolled(study: Path) -> bool:
    try:
        return bool(rows(study, "SELECT 1 FROM participants WHERE participant_id = ?", (PID,)))
    except sqlite3.OperationalError:  # no database yet, or no tables in it
        return False


def run_attempt(study: Path, replay: Path, plan: Plan | None, rng: random.Random, episode: float) -> Attempt:
    """Run a session until its planned kill (or its end when ``plan`` is None); answer each prompt it shows.

    ``episode`` is the shortest round episode seen so far (wall-clock seconds), for the round kills;
    the attempt's own episodes are measured into ``Attempt.episodes``.
    """
    arguments: list[str | Path] = [
        "study",
        "run",
        "--study-dir",
        study,
        "--participant-id",
        PID,
        "--hand",
        f"replay:{replay}",
    ]
    arguments += ["--questionnaire", "terminal", *(["--resume"] if enrolled(study) else [])]
    env = {**os.environ, "PYTHONUNBUFFERED": "1", COMMIT_PAUSE_VARIABLE: str(PAUSE)}
    process = subprocess.Popen(
        command(*arguments), stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env
    )
    attempt = Attempt(process)
    deadline = time.monotonic() + ATTEMPT_TIMEOUT
    kill_at: float | None = None
    began: float | None = None
    asked: float | None = None  # when the prompt waiting is answered
    try:
        while process.poll() is None:
            now = time.monotonic()
            assert now < deadline, f"the session hung: {attempt.text()[-2000:]}"
            if kill_at is not None and now >= kill_at:
                os.kill(process.pid, signal.SIGKILL)
                break
            text = attempt.text()
            last = list(MARKERS.finditer(text))[-1:]
            if last and last[0]["committed_name"] == "begin_round" and began is None:
                began = now
            if last and last[0]["questionnaire"] and began is not None:
                attempt.episodes.append(now - began)
                began = None
            if kill_at is None and plan is not None:
                kill_at = _kill_moment(plan, text, rng, episode)
            forms = [int(m[1]) for m in re.finditer(r"Questionnaire for round (\d+)", text)]
            waiting = len(re.findall(r"\]: ", text)) > sum(len(values) for values in attempt.sent.values())
            if waiting and asked is None:
                slow = plan is not None and plan.phase == "questionnaire" and kill_at is not None
                asked = now + (ANSWER_DELAY if slow else 0.0)  # a slow participant, so the kill lands mid-form
            if waiting and asked is not None and now >= asked:
                attempt.answer(attempt.sent.setdefault(forms[-1], []), rng)
                asked = None
            time.sleep(0.01)
    finally:
        if process.poll() is None and kill_at is None:
            process.kill()
        attempt.finish()
    return attempt


def _kill_moment(plan: Plan, text: str, rng: random.Random, episode: float) -> float | None:
    """When to kill, once the output shows the planned phase has begun in a round >= the plan's; None until then."""
    now = time.monotonic()
    if plan.phase == "write":
        opened = [m for m in re.finditer(r"^study test hook: (\w+) open$", text, re.M) if m[1] == plan.write]
        if not opened:
            return None
        current = [int(r) for r in re.findall(r"round (\d+) of \d+ · .* · running$", text[: opened[-1].start()], re.M)]
        if plan.write != "start_session" and (not current or current[-1] < plan.round):
            return None
        return now + rng.uniform(0.0, 0.8 * PAUSE)
    if plan.phase == "questionnaire":
        forms = [int(m[1]) for m in re.finditer(r"Questionnaire for round (\d+)", text)]
        if not forms or forms[-1] < plan.round:
            return None
        return now + rng.uniform(0.0, 0.8 * ANSWER_DELAY * len(ITEMS))
    started = [int(m[1]) for m in re.finditer(r"round (\d+) of \d+ · .* · running$", text, re.M)]
    if not started or started[-1] < plan.round:
        return None
    return now + PAUSE + rng.uniform(0.0, 0.9 * episode)


def plans(kills: int, total: int, rng: random.Random) -> list[Plan]:
    """``kills`` kills spread over the rounds (their targets ascending, so each is reachable), phases shuffled."""
    phases = [PHASES[i % len(PHASES)] for i in range(kills)]
    rng.shuffle(phases)
    targets = sorted(rng.randint(1, total) for _ in range(kills))
    return [Plan(phase, target, rng.choice(WRITES)) for phase, target in zip(phases, targets, strict=True)]


def check_run_folder(folder: Path, outcome: str) -> None:
    """The run folder is complete: its summary parses and agrees, its tables end where the episode ended."""
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["outcome"] == outcome
    for name in ("trace.csv", "hand.csv"):
        text = (folder / name).read_text()
        assert text.endswith("\n"), f"{folder / name} is cut short"
        table = list(csv.reader(text.splitlines()))
        assert len(table) > 1, f"{folder / name} has no rows"
        assert all(len(row) == len(table[0]) for row in table), f"{folder / name} is ragged"
    trace = list(csv.DictReader((folder / "trace.csv").read_text().splitlines()))
    assert abs(float(trace[-1]["t"]) - summary["sim_time_s"]) < 0.1, f"{folder} trace ends before its episode"


def test_a_session_killed_at_random_moments_and_resumed_keeps_every_finished_round_exactly_once(tmp_path):
    started = time.monotonic()
    rng = random.Random(15)
    repetitions = max(2, KILLS // 8)
    study = study_folder(tmp_path, protocol(repetitions))
    replay = recording(tmp_path)
    planned = schedule(read(study / "protocol.yaml"), PID)
    episode = 2.0  # wall-clock seconds of a round's episode, measured below as rounds run
    kills: Counter[str] = Counter()
    writes: Counter[str] = Counter()
    kept: dict[int, list[int]] = {}  # the answers given in the attempt that finished each round
    attempts = 0
    for plan in [*plans(KILLS, len(planned), rng), None]:
        before = {row["round"] for row in _done(study)}
        attempt = run_attempt(study, replay, plan, rng, episode)
        attempts += 1
        output = attempt.text()
        if plan is None:
            assert attempt.process.returncode == 0, output[-3000:]
        else:
            assert attempt.process.returncode == -signal.SIGKILL, f"ended before its kill: {output[-3000:]}"
            phase = phase_of(output)
            kills[phase] += 1
            if phase == "write":
                writes[re.findall(r"^study test hook: (\w+) open$", output, re.M)[-1]] += 1
        episode = min([episode, *attempt.episodes])
        for row in _done(study):
            if row["round"] not in before:
                kept[row["round"]] = attempt.sent.get(row["round"], [])
    elapsed = time.monotonic() - started

    with sqlite3.connect(f"file:{study / 'study.sqlite'}?mode=ro", uri=True) as connection:
        assert connection.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
        assert connection.execute("PRAGMA foreign_key_check").fetchall() == []
    done = rows(study, "SELECT * FROM rounds ORDER BY round")
    assert [row["status"] for row in done] == ["done"] * len(planned)
    assert [(row["round"], row["task"], row["behavior"], row["repetition"]) for row in done] == [
        (r.index, r.condition.task, r.condition.behavior, r.repetition) for r in planned
    ]
    answers = rows(study, "SELECT round, item, value FROM answers ORDER BY round, item")
    assert {row["round"] for row in answers} <= {row["round"] for row in done}
    assert {r: [row["value"] for row in answers if row["round"] == r] for r in range(1, len(planned) + 1)} == kept, (
        "each round keeps the answers its finishing session was given, nothing else"
    )

    log = rows(study, "SELECT * FROM log ORDER BY seq")
    assert [row["seq"] for row in log] == list(range(1, len(log) + 1))
    events = Counter((row["event"], row["round"]) for row in log)
    sessions = rows(study, "SELECT * FROM sessions ORDER BY session_id")
    assert events[("session_started", None)] == len(sessions)
    assert events[("enrolled", None)] == 1
    for r in range(1, len(planned) + 1):
        assert events[("round_finished", r)] == 1, f"round {r} finished {events[('round_finished', r)]} times"
        assert events[("round_started", r)] == events[("round_interrupted", r)] + 1, f"round {r}: log disagrees"
    finished_by = {row["round"]: row["session_id"] for row in log if row["event"] == "round_finished"}
    assert finished_by == {row["round"]: row["session_id"] for row in done}
    assert sessions[-1]["ended_at"] is not None

    for row in done:
        check_run_folder(study / row["run_dir"], row["outcome"])
    runs = study / "runs" / PID
    assert sorted(path.name for path in runs.iterdir() if path.name not in ("practice", LOCK_NAME)) == [
        Path(row["run_dir"]).name for row in done
    ], "no partial or stray run folder is left"
    if (runs / "practice").exists():
        check_run_folder(runs / "practice", json.loads((runs / "practice" / "summary.json").read_text())["outcome"])

    print(
        f"\n{KILLS} kills ({dict(sorted(kills.items()))}; writes {dict(sorted(writes.items()))}), "
        f"{attempts - 1} resumes, {len(planned)} rounds, {len(sessions)} sessions in the database, "
        f"{elapsed:.0f} s"
    )
    assert sum(kills.values()) == KILLS


def _done(study: Path) -> list[dict[str, Any]]:
    try:
        return rows(study, "SELECT round FROM rounds WHERE status = 'done'")
    except sqlite3.OperationalError:
        return []
