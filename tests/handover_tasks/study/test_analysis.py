"""The analysis on datasets built here: test data only, never results of a study."""

import json
from typing import Any

import numpy as np
import pytest
from scipy import stats

from handover_tasks.cli import main
from handover_tasks.study.analysis import analyze
from handover_tasks.study.database import RoundResult, open_study
from handover_tasks.study.objective import round_metrics
from handover_tasks.study.protocol import Protocol, parse
from handover_tasks.study.report import markdown
from handover_tasks.study.schedule import schedule

SMALL = """\
study: hand-checked
tasks: [robot-to-human]
behaviors: {rigid: {label: A}, compliant: {label: B}}
repetitions: 2
questionnaire:
  items:
    - {id: S1, text: Fluent.}
    - {id: W, text: Workload., better: low}
"""
PAPER_LIKE = """\
study: paper-like
tasks: [robot-to-human, human-to-robot, collaborative]
behaviors: {rigid: {label: A}, compliant: {label: B}}
repetitions: 2
questionnaire:
  items:
    - {id: S1, text: Fluent.}
    - {id: S2, text: Satisfied.}
    - {id: S3, text: Committed.}
"""


def _round(
    pid: str,
    number: int,
    behavior: str,
    outcome: str = "success",
    cause: str | None = None,
    valid: int = 1,
    task: str = "robot-to-human",
    metrics: dict[str, Any] | None = None,
) -> dict[str, Any]:
    return {
        "participant_id": pid,
        "round": number,
        "task": task,
        "behavior": behavior,
        "status": "done",
        "valid": valid,
        "outcome": outcome,
        "cause": cause,
        "metrics": None if metrics is None else json.dumps(metrics),
    }


def _hand_checked() -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Three participants, two repetitions; P02's round 5 was invalidated."""
    rounds = [
        _round("P01", 1, "rigid"),
        _round("P01", 2, "rigid"),
        _round("P01", 3, "compliant", "timeout"),
        _round("P01", 4, "compliant"),
        _round("P02", 1, "rigid"),
        _round("P02", 2, "rigid"),
        _round("P02", 3, "compliant"),
        _round("P02", 4, "compliant", "aborted", "hand_force_limit"),
        _round("P02", 5, "rigid", "failed", "dropped", valid=0),
        _round("P03", 1, "rigid"),
        _round("P03", 2, "rigid", "failed", "receiver_never_pulled"),
        _round("P03", 3, "compliant"),
        _round("P03", 4, "compliant"),
    ]
    s1 = {("P01", 1): 7, ("P01", 2): 9, ("P01", 3): 4, ("P01", 4): 6}
    s1 |= {("P02", 1): 6, ("P02", 2): 6, ("P02", 3): 5, ("P02", 4): 7, ("P02", 5): 1}
    s1 |= {("P03", 1): 8, ("P03", 2): 9, ("P03", 3): 3, ("P03", 4): 4}
    answers = [{"participant_id": p, "round": r, "item": "S1", "value": v} for (p, r), v in s1.items()]
    return rounds, answers


def test_a_hand_checked_example_pins_table_i_the_means_and_the_test():
    protocol = parse(SMALL)
    analysis = analyze(protocol, *_hand_checked())
    assert analysis.rounds == 12
    assert analysis.excluded == 1
    assert analysis.table1 == {
        "robot-to-human": {
            "rigid": {"failed": 1, "rounds": 6, "causes": {"receiver_never_pulled": 1}},
            "compliant": {"failed": 2, "rounds": 6, "causes": {"hand_force_limit": 1, "timeout": 1}},
        }
    }
    bars = {(d.item, d.behavior): d for d in analysis.descriptives}
    # rigid S1: 7 9 6 6 8 9 (P02's invalid 1 left out): mean 45/6, squared deviations sum to 9.5 over 5
    assert bars[("S1", "rigid")].n == 6
    assert bars[("S1", "rigid")].mean == pytest.approx(7.5)
    assert bars[("S1", "rigid")].sd == pytest.approx(np.sqrt(9.5 / 5))
    assert bars[("S1", "compliant")].mean == pytest.approx(29 / 6)
    assert bars[("W", "rigid")].mean is None
    s1 = next(t for t in analysis.tests if t.item == "S1")
    # participant means rigid 8, 6, 8.5 vs compliant 5, 6, 3.5: differences 3, 0, 5; the zero is dropped
    assert s1.n == 3
    assert s1.first_mean == pytest.approx(22.5 / 3)
    assert s1.statistic == 0.0
    assert s1.p == pytest.approx(0.5)
    assert s1.effect_size == 1.0
    success = next(t for t in analysis.tests if t.item == "success")
    assert success.first_mean == pytest.approx(5 / 6)
    assert success.second_mean == pytest.approx(4 / 6)
    assert analysis.h1[0]["verdict"] == "not supported"  # p = 0.5
    assert analysis.h1[1]["verdict"] == "untested: no answers"
    assert analysis.h2 == [
        {
            "task": "robot-to-human",
            "failed_rigid": 1,
            "failed_compliant": 2,
            "p": success.p,
            "verdict": "fewer failures, not significant",
        }
    ]
    report = markdown(protocol, analysis)
    assert "| robot-to-human | 1 of 6 | 2 of 6 |" in report
    assert "| robot-to-human | S1 | 7.50 ± 1.38 (6) | 4.83 ± 1.47 (6) |" in report


def _paper_like(seed: int = 7, participants: int = 8) -> tuple[Protocol, list[dict[str, Any]], list[dict[str, Any]]]:
    rng = np.random.default_rng(seed)
    protocol = parse(PAPER_LIKE)
    rounds: list[dict[str, Any]] = []
    answers: list[dict[str, Any]] = []
    for number in range(1, participants + 1):
        pid = f"P{number:02d}"
        for planned in schedule(protocol, pid):
            task, behavior = planned.condition.task, planned.condition.behavior
            outcome = "success" if rng.random() < (0.85 if behavior == "rigid" else 0.7) else "failed"
            metrics = {"handovers": [{"transfer_time_s": float(rng.uniform(1, 3)), "peak_interaction_force_n": 5.0}]}
            rounds.append(_round(pid, planned.index, behavior, outcome, task=task, metrics=metrics))
            for item in ("S1", "S2", "S3"):
                value = int(np.clip(rng.normal(7 if behavior == "rigid" else 5, 1.5), 1, 9))
                answers.append({"participant_id": pid, "round": planned.index, "item": item, "value": value})
    return protocol, rounds, answers


def test_p_values_equal_scipys_on_the_same_numbers():
    protocol, rounds, answers = _paper_like()
    analysis = analyze(protocol, rounds, answers)
    keyed = {(r["participant_id"], r["round"]): r for r in rounds}
    checked = 0
    for test in analysis.tests:
        if test.kind != "questionnaire":
            continue
        means: dict[str, list[float]] = {}
        for behavior in ("rigid", "compliant"):
            for pid in sorted({r["participant_id"] for r in rounds}):
                values = [
                    a["value"]
                    for a in answers
                    if a["item"] == test.item
                    and a["participant_id"] == pid
                    and keyed[(pid, a["round"])]["task"] == test.task
                    and keyed[(pid, a["round"])]["behavior"] == behavior
                ]
                means.setdefault(behavior, []).append(np.mean(values))
        expected = stats.wilcoxon(means["rigid"], means["compliant"])
        assert test.n == 8
        assert test.p == expected.pvalue
        assert test.statistic == expected.statistic
        checked += 1
    assert checked == 9


def test_h1_holds_where_the_first_behavior_scores_better_at_the_protocols_alpha():
    protocol = parse(SMALL)
    rounds, answers = [], []
    for number, lift in enumerate((1, 2, 3, 4, 5, 6), start=1):  # six positive differences: exact p = 2/64
        pid = f"P{number:02d}"
        for index, (behavior, value) in enumerate((("rigid", 2 + lift), ("compliant", 2)), start=1):
            rounds.append(_round(pid, index, behavior))
            answers += [{"participant_id": pid, "round": index, "item": item, "value": value} for item in ("S1", "W")]
    analysis = analyze(protocol, rounds, answers)
    s1 = next(t for t in analysis.tests if t.item == "S1")
    assert s1.p == pytest.approx(2 / 64)
    assert [h["verdict"] for h in analysis.h1] == ["supported", "not supported"]  # W: lower is better
    assert analysis.h2[0]["verdict"] == "not supported (as many failures)"


def test_objective_metrics_are_compared_when_the_rounds_have_them():
    protocol, rounds, answers = _paper_like()
    analysis = analyze(protocol, rounds, answers)
    items = {(t.task, t.item) for t in analysis.tests if t.kind == "metric"}
    assert items == {(task, m) for task in protocol.tasks for m in ("transfer_time_s", "peak_interaction_force_n")}
    force = next(t for t in analysis.tests if t.item == "peak_interaction_force_n")
    assert force.p is None
    assert force.note == "no participant differs between the behaviors"
    two = {
        "handovers": [
            {"transfer_time_s": 1.0, "peak_interaction_force_n": 3.0},
            {"transfer_time_s": 2.0, "peak_interaction_force_n": 7.5, "robot_idle_fraction": None},
        ]
    }
    assert round_metrics(two) == {
        "transfer_time_s": 1.5,
        "robot_idle_fraction": None,
        "human_idle_fraction": None,
        "peak_interaction_force_n": 7.5,
    }
    assert round_metrics(None) == dict.fromkeys(round_metrics(two))


def test_analyze_and_export_read_the_study_database(tmp_path, capsys):
    protocol = parse(SMALL)
    (tmp_path / "protocol.yaml").write_text(SMALL)
    rounds, answers = _hand_checked()
    with open_study(tmp_path) as database:
        database.bind_protocol(SMALL, "protocol.yaml")
        for pid in ("P01", "P02", "P03"):
            database.enroll(pid, "replay:test", schedule(protocol, pid))
            session = database.start_session(pid, "replay:test", "terminal", resumed=False)
            for row in database.rows("SELECT round FROM rounds WHERE participant_id = ?", (pid,)):
                source = next(r for r in rounds if (r["participant_id"], r["round"]) == (pid, row["round"]))
                database.connection.execute(
                    "UPDATE rounds SET behavior = ? WHERE participant_id = ? AND round = ?",
                    (source["behavior"], pid, row["round"]),
                )
                result = RoundResult(f"runs/{pid}", source["outcome"], source["cause"], "test", None, 1.0)
                given = {
                    a["item"]: a["value"] for a in answers if (a["participant_id"], a["round"]) == (pid, row["round"])
                }
                database.begin_round(pid, row["round"], session)
                database.finish_round(pid, row["round"], session, result, given)
    assert main(["study", "analyze", str(tmp_path), "--out", str(tmp_path / "report")]) == 0
    written = json.loads((tmp_path / "report" / "analysis.json").read_text())
    assert written["table1"]["robot-to-human"]["compliant"]["failed"] == 2
    s1 = next(t for t in written["tests"] if t["item"] == "S1")
    assert set(s1) >= {"task", "item", "n", "statistic", "p", "effect_size"}
    assert s1["p"] == pytest.approx(0.5)
    assert (tmp_path / "report" / "fig4.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["study", "export", str(tmp_path), "--format", "csv"]) == 0
    header = (tmp_path / "export" / "rounds.csv").read_text().splitlines()[0].split(",")
    assert header[:9] == [
        "participant_id",
        "round",
        "task",
        "behavior",
        "repetition",
        "label",
        "outcome",
        "cause",
        "valid",
    ]
    answers_csv = (tmp_path / "export" / "answers.csv").read_text().splitlines()
    assert answers_csv[0] == "participant_id,round,item,value"
    assert len(answers_csv) == 1 + 12
    assert main(["study", "export", str(tmp_path), "--format", "parquet"]) == 0
    import pyarrow.parquet as pq

    table = pq.read_table(tmp_path / "export" / "rounds.parquet")
    assert table.num_rows == 12
    assert table.schema.field("valid").type == "bool"
    assert capsys.readouterr().out.count("wrote ") == 7
