"""The study database: one SQLite file in the study folder, its schema versioned, every change logged.

The schema (version ``SCHEMA_VERSION``; ``docs/study.md`` documents every column):

* ``meta``: ``schema_version``, ``protocol`` (the protocol file's text at the study's start),
  ``protocol_sha256`` and ``created_at``;
* ``participants``: one row per participant id, with the hand that ran them and when they enrolled;
* ``sessions``: one row per ``handover study run`` of a participant (a resume is a new session);
* ``rounds``: the participant's schedule, one row per round, planned at enrolment; a round goes
  ``planned`` -> ``running`` -> ``done``, and when done holds its run folder, outcome, cause, reason,
  the run's ``metrics`` (JSON, as ``summary.json`` has them) and its simulated time;
* ``answers``: one row per round and questionnaire item;
* ``invalidations``: a round the experimenter marked invalid, why, and the round that repeats it;
* ``log``: append-only (triggers refuse UPDATE and DELETE): what happened when.

The file runs in WAL mode, so an experimenter (or a test) can read it while a session writes. Every
change is one ``BEGIN IMMEDIATE`` transaction: a finished round, its answers and its log line are
committed together, so a session killed at any moment leaves either the whole round or none of it.
A round found ``running`` when a session starts was interrupted (``handover_tasks.study.lock`` keeps
a second session of the participant from starting while one lives): it goes back to ``planned`` and
is run again. A round begins only when ``planned`` and is finished, once, only by the session that
began it; any other change to it is refused and rolled back. Wall-clock times here are UTC ISO
8601; they are outside any episode.
"""

from __future__ import annotations

import datetime
import hashlib
import json
import os
import sqlite3
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fsmcore.errors import HandoverError
from handover_tasks.study.schedule import PlannedRound

SCHEMA_VERSION = 1
FILE_NAME = "study.sqlite"
COMMIT_PAUSE_VARIABLE = "HANDOVER_STUDY_TEST_COMMIT_PAUSE"
"""Test hook, unset in real use: seconds every transaction waits, open, just before its ``COMMIT``.

The kill test (``tests/handover_tasks/study/test_kills.py``) sets it to SIGKILL a session inside a
database write reliably (a write lasts microseconds otherwise). Each pause is announced on standard
error, ``study test hook: NAME open``, and its end, ``study test hook: NAME committed``, so the test
knows where the session was when it killed it.
"""

_SCHEMA = """
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE participants (
    participant_id TEXT PRIMARY KEY,
    hand TEXT NOT NULL,
    enrolled_at TEXT NOT NULL
);
CREATE TABLE sessions (
    session_id INTEGER PRIMARY KEY,
    participant_id TEXT NOT NULL REFERENCES participants,
    hand TEXT NOT NULL,
    questionnaire TEXT NOT NULL,
    resumed INTEGER NOT NULL,
    started_at TEXT NOT NULL,
    ended_at TEXT
);
CREATE TABLE rounds (
    participant_id TEXT NOT NULL REFERENCES participants,
    round INTEGER NOT NULL,
    task TEXT NOT NULL,
    behavior TEXT NOT NULL,
    repetition INTEGER NOT NULL,
    label TEXT NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('planned', 'running', 'done')),
    repeats INTEGER,
    session_id INTEGER REFERENCES sessions,
    run_dir TEXT,
    outcome TEXT,
    cause TEXT,
    reason TEXT,
    metrics TEXT,
    sim_time_s REAL,
    started_at TEXT,
    finished_at TEXT,
    valid INTEGER NOT NULL DEFAULT 1,
    PRIMARY KEY (participant_id, round)
);
CREATE TABLE answers (
    participant_id TEXT NOT NULL,
    round INTEGER NOT NULL,
    item TEXT NOT NULL,
    value INTEGER NOT NULL,
    PRIMARY KEY (participant_id, round, item),
    FOREIGN KEY (participant_id, round) REFERENCES rounds
);
CREATE TABLE invalidations (
    participant_id TEXT NOT NULL,
    round INTEGER NOT NULL,
    reason TEXT NOT NULL,
    repeated_as INTEGER NOT NULL,
    at TEXT NOT NULL,
    PRIMARY KEY (participant_id, round),
    FOREIGN KEY (participant_id, round) REFERENCES rounds
);
CREATE TABLE log (
    seq INTEGER PRIMARY KEY AUTOINCREMENT,
    at TEXT NOT NULL,
    participant_id TEXT,
    session_id INTEGER,
    round INTEGER,
    event TEXT NOT NULL,
    detail TEXT NOT NULL DEFAULT ''
);
CREATE TRIGGER log_append_only_update BEFORE UPDATE ON log BEGIN SELECT RAISE(ABORT, 'the log is append-only'); END;
CREATE TRIGGER log_append_only_delete BEFORE DELETE ON log BEGIN SELECT RAISE(ABORT, 'the log is append-only'); END;
"""


class StudyDatabaseError(HandoverError, ValueError):
    """The database cannot be used as asked: another schema, another protocol, an unknown participant."""


@dataclass(frozen=True)
class RoundResult:
    """What a finished round stores, taken from its run's ``summary.json``.

    Attributes:
        run_dir: the run folder, relative to the study folder.
        outcome: ``success``, ``failed``, ``timeout`` or ``aborted``.
        cause: the summary's ``cause``, when it has one.
        reason: the summary's ``reason``.
        metrics: the summary's ``metrics``, when it has them.
        sim_time_s: the episode's simulated time.
    """

    run_dir: str
    outcome: str
    cause: str | None
    reason: str
    metrics: Mapping[str, Any] | None
    sim_time_s: float


def _commit_pause() -> float:
    """The ``COMMIT_PAUSE_VARIABLE`` test hook's seconds (0 when unset).

    Raises:
        StudyDatabaseError: the value is not a number of seconds >= 0.
    """
    text = os.environ.get(COMMIT_PAUSE_VARIABLE, "0")
    try:
        seconds = float(text)
    except ValueError:
        seconds = -1.0
    if not 0.0 <= seconds < float("inf"):
        raise StudyDatabaseError(f"{COMMIT_PAUSE_VARIABLE} must be a number of seconds >= 0, got {text!r}")
    return seconds


def _owned(cursor: sqlite3.Cursor, participant_id: str, round_index: int, session_id: int, expected: str) -> None:
    """Refuse (and so roll back) a round change whose UPDATE matched no row: the round was not ``expected``.

    Raises:
        StudyDatabaseError: naming the round's state.
    """
    if cursor.rowcount == 1:
        return
    row = cursor.execute(
        "SELECT status, session_id FROM rounds WHERE participant_id = ? AND round = ?", (participant_id, round_index)
    ).fetchone()
    if row is None:
        state = "not in the schedule"
    else:
        state = row["status"] if row["session_id"] is None else f"{row['status']} in session {row['session_id']}"
    raise StudyDatabaseError(
        f"round {round_index} of {participant_id} is {state}, not {expected}; session {session_id} stores nothing of it"
    )


def _now() -> str:
    return datetime.datetime.now(datetime.UTC).isoformat(timespec="milliseconds")


class StudyDatabase:
    """The study's SQLite file, opened (and created with the current schema if missing).

    Args:
        path: the file.

    Raises:
        StudyDatabaseError: the file has another schema version.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self._commit_pause = _commit_pause()
        self.connection = sqlite3.connect(path, isolation_level=None, timeout=30.0)
        self.connection.row_factory = sqlite3.Row
        self.connection.execute("PRAGMA journal_mode=WAL")
        self.connection.execute("PRAGMA foreign_keys=ON")
        self.connection.execute("PRAGMA synchronous=FULL")
        if not self.connection.execute("SELECT 1 FROM sqlite_master WHERE name = 'meta'").fetchone():
            # executescript commits any open transaction first, so the script carries its own
            self.connection.executescript(
                f"BEGIN IMMEDIATE; {_SCHEMA} INSERT INTO meta VALUES ('schema_version', '{SCHEMA_VERSION}'); "
                f"INSERT INTO meta VALUES ('created_at', '{_now()}'); COMMIT;"
            )
        version = self.meta("schema_version")
        if version != str(SCHEMA_VERSION):
            self.close()
            raise StudyDatabaseError(f"{path} has schema version {version}; this version reads {SCHEMA_VERSION}")

    def close(self) -> None:
        """Close the connection."""
        self.connection.close()

    def __enter__(self) -> StudyDatabase:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()

    @contextmanager
    def transaction(self, name: str) -> Iterator[sqlite3.Cursor]:
        """One ``BEGIN IMMEDIATE`` .. ``COMMIT``; rolled back if the block raises.

        Args:
            name: what the transaction does, for the ``COMMIT_PAUSE_VARIABLE`` test hook's lines.
        """
        cursor = self.connection.cursor()
        cursor.execute("BEGIN IMMEDIATE")
        try:
            yield cursor
            if self._commit_pause:
                print(f"study test hook: {name} open", file=sys.stderr, flush=True)
                time.sleep(self._commit_pause)
        except BaseException:
            cursor.execute("ROLLBACK")
            raise
        cursor.execute("COMMIT")
        if self._commit_pause:
            print(f"study test hook: {name} committed", file=sys.stderr, flush=True)

    def meta(self, key: str) -> str | None:
        """A ``meta`` value."""
        row = self.connection.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        return None if row is None else str(row["value"])

    @staticmethod
    def _log(
        cursor: sqlite3.Cursor,
        event: str,
        detail: str = "",
        participant_id: str | None = None,
        session_id: int | None = None,
        round_index: int | None = None,
    ) -> None:
        cursor.execute(
            "INSERT INTO log (at, participant_id, session_id, round, event, detail) VALUES (?, ?, ?, ?, ?, ?)",
            (_now(), participant_id, session_id, round_index, event, detail),
        )

    def bind_protocol(self, text: str, file: str) -> None:
        """Store the protocol at the study's first run; later, refuse a protocol that changed.

        Raises:
            StudyDatabaseError: the protocol differs from the one the study started with.
        """
        digest = hashlib.sha256(text.encode()).hexdigest()
        with self.transaction("bind_protocol") as cursor:
            stored = cursor.execute("SELECT value FROM meta WHERE key = 'protocol_sha256'").fetchone()
            if stored is None:
                cursor.executemany("INSERT INTO meta VALUES (?, ?)", [("protocol", text), ("protocol_sha256", digest)])
                self._log(cursor, "protocol_bound", f"{file} sha256 {digest}")
                return
        if stored["value"] != digest:
            raise StudyDatabaseError(
                f"{file} differs from the protocol this study started with (sha256 {stored['value'][:12]}); "
                "restore it (the database keeps its text in meta.protocol) or start a new study folder"
            )

    def has_participant(self, participant_id: str) -> bool:
        """The participant is enrolled."""
        query = "SELECT 1 FROM participants WHERE participant_id = ?"
        return self.connection.execute(query, (participant_id,)).fetchone() is not None

    def enroll(self, participant_id: str, hand: str, rounds: Sequence[PlannedRound]) -> None:
        """Add the participant and their planned rounds, in one transaction."""
        with self.transaction("enroll") as cursor:
            cursor.execute("INSERT INTO participants VALUES (?, ?, ?)", (participant_id, hand, _now()))
            cursor.executemany(
                "INSERT INTO rounds (participant_id, round, task, behavior, repetition, label, status) "
                "VALUES (?, ?, ?, ?, ?, ?, 'planned')",
                [
                    (participant_id, r.index, r.condition.task, r.condition.behavior, r.repetition, r.label)
                    for r in rounds
                ],
            )
            self._log(cursor, "enrolled", f"{len(rounds)} rounds, hand {hand}", participant_id)

    def start_session(self, participant_id: str, hand: str, questionnaire: str, resumed: bool) -> int:
        """Open a session; a round left ``running`` by a killed session goes back to ``planned``."""
        with self.transaction("start_session") as cursor:
            cursor.execute(
                "INSERT INTO sessions (participant_id, hand, questionnaire, resumed, started_at) "
                "VALUES (?, ?, ?, ?, ?)",
                (participant_id, hand, questionnaire, int(resumed), _now()),
            )
            session_id = int(cursor.lastrowid or 0)
            self._log(cursor, "session_started", "resumed" if resumed else "new", participant_id, session_id)
            interrupted = cursor.execute(
                "SELECT round FROM rounds WHERE participant_id = ? AND status = 'running'", (participant_id,)
            ).fetchall()
            for row in interrupted:
                cursor.execute(
                    "UPDATE rounds SET status = 'planned', session_id = NULL, started_at = NULL "
                    "WHERE participant_id = ? AND round = ?",
                    (participant_id, row["round"]),
                )
                self._log(cursor, "round_interrupted", "run again", participant_id, session_id, row["round"])
        return session_id

    def end_session(self, session_id: int, participant_id: str, how: str) -> None:
        """Close a session: ``how`` says whether it completed or stopped."""
        with self.transaction("end_session") as cursor:
            cursor.execute("UPDATE sessions SET ended_at = ? WHERE session_id = ?", (_now(), session_id))
            self._log(cursor, "session_ended", how, participant_id, session_id)

    def next_round(self, participant_id: str) -> sqlite3.Row | None:
        """The first planned round of the participant, or None when the schedule is done."""
        row: sqlite3.Row | None = self.connection.execute(
            "SELECT * FROM rounds WHERE participant_id = ? AND status = 'planned' ORDER BY round LIMIT 1",
            (participant_id,),
        ).fetchone()
        return row

    def unfinished_rounds(self, participant_id: str) -> int:
        """Rounds of the participant not yet done (planned, or left running by a killed session)."""
        query = "SELECT COUNT(*) FROM rounds WHERE participant_id = ? AND status != 'done'"
        return int(self.connection.execute(query, (participant_id,)).fetchone()[0])

    def total_rounds(self, participant_id: str) -> int:
        """Rounds in the participant's schedule, repeats included."""
        query = "SELECT COUNT(*) FROM rounds WHERE participant_id = ?"
        return int(self.connection.execute(query, (participant_id,)).fetchone()[0])

    def begin_round(self, participant_id: str, round_index: int, session_id: int) -> None:
        """Mark a planned round ``running`` in the session.

        Raises:
            StudyDatabaseError: the round is not planned (another session took it, or it is done).
        """
        with self.transaction("begin_round") as cursor:
            cursor.execute(
                "UPDATE rounds SET status = 'running', session_id = ?, started_at = ? "
                "WHERE participant_id = ? AND round = ? AND status = 'planned'",
                (session_id, _now(), participant_id, round_index),
            )
            _owned(cursor, participant_id, round_index, session_id, "planned")
            self._log(cursor, "round_started", "", participant_id, session_id, round_index)

    def finish_round(
        self,
        participant_id: str,
        round_index: int,
        session_id: int,
        result: RoundResult,
        answers: Mapping[str, int],
    ) -> None:
        """Store the round's result and its answers, with the log line, in one transaction.

        Only the session that began the round finishes it, once: a round that session no longer
        holds (finished, or taken over by another session) stores nothing.

        Raises:
            StudyDatabaseError: the round is not ``running`` in ``session_id``.
        """
        with self.transaction("finish_round") as cursor:
            cursor.execute(
                "UPDATE rounds SET status = 'done', run_dir = ?, outcome = ?, cause = ?, reason = ?, metrics = ?, "
                "sim_time_s = ?, finished_at = ? "
                "WHERE participant_id = ? AND round = ? AND status = 'running' AND session_id = ?",
                (
                    result.run_dir,
                    result.outcome,
                    result.cause,
                    result.reason,
                    None if result.metrics is None else json.dumps(result.metrics),
                    result.sim_time_s,
                    _now(),
                    participant_id,
                    round_index,
                    session_id,
                ),
            )
            _owned(cursor, participant_id, round_index, session_id, f"running in session {session_id}")
            cursor.executemany(
                "INSERT INTO answers VALUES (?, ?, ?, ?)",
                [(participant_id, round_index, item, value) for item, value in answers.items()],
            )
            detail = f"{result.outcome}; {len(answers)} answers"
            self._log(cursor, "round_finished", detail, participant_id, session_id, round_index)

    def invalidate(self, participant_id: str, round_index: int, reason: str) -> int:
        """Mark a done round invalid (kept, excluded from analysis) and plan its repeat at the end; return it.

        Raises:
            StudyDatabaseError: no such done round, or it is already invalid.
        """
        with self.transaction("invalidate") as cursor:
            row = cursor.execute(
                "SELECT * FROM rounds WHERE participant_id = ? AND round = ?", (participant_id, round_index)
            ).fetchone()
            if row is None or row["status"] != "done" or not row["valid"]:
                state = "no such round" if row is None else ("not finished" if row["status"] != "done" else "invalid")
                raise StudyDatabaseError(
                    f"round {round_index} of {participant_id} is {state}; "
                    "only a finished, valid round can be invalidated"
                )
            last = cursor.execute("SELECT MAX(round) FROM rounds WHERE participant_id = ?", (participant_id,))
            repeat = int(last.fetchone()[0]) + 1
            cursor.execute(
                "INSERT INTO rounds (participant_id, round, task, behavior, repetition, label, status, repeats) "
                "VALUES (?, ?, ?, ?, ?, ?, 'planned', ?)",
                (participant_id, repeat, row["task"], row["behavior"], row["repetition"], row["label"], round_index),
            )
            cursor.execute(
                "UPDATE rounds SET valid = 0 WHERE participant_id = ? AND round = ?", (participant_id, round_index)
            )
            cursor.execute(
                "INSERT INTO invalidations VALUES (?, ?, ?, ?, ?)",
                (participant_id, round_index, reason, repeat, _now()),
            )
            self._log(
                cursor, "round_invalidated", f"{reason}; repeated as round {repeat}", participant_id, None, round_index
            )
        return repeat

    def rows(self, query: str, parameters: Sequence[object] = ()) -> list[dict[str, Any]]:
        """The rows of a read-only query, as dictionaries."""
        return [dict(row) for row in self.connection.execute(query, parameters).fetchall()]


def open_study(folder: Path) -> StudyDatabase:
    """The database of the study in ``folder`` (the folder and the file are made if missing)."""
    folder.mkdir(parents=True, exist_ok=True)
    return StudyDatabase(folder / FILE_NAME)
