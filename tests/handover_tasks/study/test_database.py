import sqlite3
from pathlib import Path
from typing import Any

import pytest

from handover_tasks.study.database import RoundResult, StudyDatabase, StudyDatabaseError, open_study
from handover_tasks.study.protocol import read
from handover_tasks.study.schedule import schedule

PAPER = read(Path(__file__).parents[3] / "studies" / "paper.yaml")
RESULT = RoundResult("runs/P01/round-01", "success", None, "held", {"handovers": []}, 12.5)


@pytest.fixture
def database(tmp_path):
    with open_study(tmp_path) as opened:
        opened.enroll("P01", "person:1", schedule(PAPER, "P01"))
        yield opened


def test_a_schema_of_another_version_is_refused(tmp_path):
    open_study(tmp_path).close()
    with sqlite3.connect(tmp_path / "study.sqlite") as raw:
        raw.execute("UPDATE meta SET value = '99' WHERE key = 'schema_version'")
    with pytest.raises(StudyDatabaseError, match="schema version 99; this version reads 1"):
        StudyDatabase(tmp_path / "study.sqlite")


def test_the_file_runs_in_wal_mode(database):
    assert database.connection.execute("PRAGMA journal_mode").fetchone()[0] == "wal"


def test_a_changed_protocol_is_refused(database):
    database.bind_protocol(PAPER.text, "protocol.yaml")
    database.bind_protocol(PAPER.text, "protocol.yaml")
    with pytest.raises(StudyDatabaseError, match="differs from the protocol this study started with"):
        database.bind_protocol(PAPER.text + "# edited\n", "protocol.yaml")


def test_a_finished_round_is_stored_with_its_answers(database):
    session = database.start_session("P01", "person:1", "terminal", resumed=False)
    first = database.next_round("P01")
    assert first is not None
    assert first["round"] == 1
    database.begin_round("P01", 1, session)
    database.finish_round("P01", 1, session, RESULT, {"S1": 7, "S2": 8, "S3": 6})
    assert database.next_round("P01")["round"] == 2
    rows = database.rows("SELECT item, value FROM answers WHERE round = 1 ORDER BY item")
    assert rows == [{"item": "S1", "value": 7}, {"item": "S2", "value": 8}, {"item": "S3", "value": 6}]
    (stored,) = database.rows("SELECT status, outcome, metrics, sim_time_s FROM rounds WHERE round = 1")
    assert stored == {"status": "done", "outcome": "success", "metrics": '{"handovers": []}', "sim_time_s": 12.5}


def test_a_failed_commit_leaves_neither_round_nor_answers(database):
    session = database.start_session("P01", "person:1", "terminal", resumed=False)
    database.begin_round("P01", 1, session)
    broken: dict[str, Any] = {"S1": 7, "S2": None}  # the NOT NULL on answers.value refuses S2 after the UPDATE
    with pytest.raises(sqlite3.IntegrityError):
        database.finish_round("P01", 1, session, RESULT, broken)
    assert database.rows("SELECT COUNT(*) AS n FROM answers") == [{"n": 0}]
    assert database.rows("SELECT status FROM rounds WHERE round = 1") == [{"status": "running"}]


def test_a_round_is_finished_once_and_only_by_the_session_that_began_it(database):
    first = database.start_session("P01", "person:1", "terminal", resumed=False)
    database.begin_round("P01", 1, first)
    database.finish_round("P01", 1, first, RESULT, {"S1": 7})
    with pytest.raises(StudyDatabaseError, match="round 1 of P01 is done in session 1, not running in session 1"):
        database.finish_round("P01", 1, first, RESULT, {"S2": 3})
    database.begin_round("P01", 2, first)
    second = database.start_session("P01", "person:1", "terminal", resumed=True)  # round 2: planned again
    database.begin_round("P01", 2, second)
    with pytest.raises(StudyDatabaseError, match="round 2 of P01 is running in session 2, not running in session 1"):
        database.finish_round("P01", 2, first, RESULT, {"S1": 1})
    with pytest.raises(StudyDatabaseError, match="round 2 of P01 is running in session 2, not planned"):
        database.begin_round("P01", 2, first)
    database.finish_round("P01", 2, second, RESULT, {"S1": 4})
    assert database.rows("SELECT round, item, value FROM answers ORDER BY round") == [
        {"round": 1, "item": "S1", "value": 7},
        {"round": 2, "item": "S1", "value": 4},
    ]
    finished = database.rows("SELECT round, session_id FROM log WHERE event = 'round_finished' ORDER BY seq")
    assert finished == [{"round": 1, "session_id": first}, {"round": 2, "session_id": second}]


def test_a_round_left_running_is_planned_again_by_the_next_session(database):
    session = database.start_session("P01", "person:1", "none", resumed=False)
    database.begin_round("P01", 1, session)
    later = database.start_session("P01", "person:1", "none", resumed=True)
    assert database.next_round("P01")["round"] == 1
    events = [row["event"] for row in database.rows("SELECT event FROM log WHERE session_id = ?", (later,))]
    assert events == ["session_started", "round_interrupted"]


def test_an_invalid_round_is_kept_and_repeated_at_the_end(database):
    session = database.start_session("P01", "person:1", "none", resumed=False)
    database.begin_round("P01", 3, session)
    database.finish_round("P01", 3, session, RESULT, {})
    assert database.invalidate("P01", 3, "the participant sneezed") == 13
    (kept,) = database.rows("SELECT valid, status FROM rounds WHERE round = 3")
    assert kept == {"valid": 0, "status": "done"}
    (repeat,) = database.rows("SELECT task, behavior, repetition, status, repeats FROM rounds WHERE round = 13")
    (original,) = database.rows("SELECT task, behavior, repetition FROM rounds WHERE round = 3")
    assert repeat == {**original, "status": "planned", "repeats": 3}
    assert database.total_rounds("P01") == 13
    with pytest.raises(StudyDatabaseError, match="is invalid"):
        database.invalidate("P01", 3, "again")
    with pytest.raises(StudyDatabaseError, match="is not finished"):
        database.invalidate("P01", 4, "not run yet")


def test_the_log_is_append_only(database):
    with pytest.raises(sqlite3.IntegrityError, match="append-only"):
        database.connection.execute("DELETE FROM log")
    with pytest.raises(sqlite3.IntegrityError, match="append-only"):
        database.connection.execute("UPDATE log SET event = 'x'")
