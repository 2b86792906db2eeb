"""benchmarks/table_one.py end to end: a real sweep on a local Dask cluster, its table read from the dataset."""

from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path
from types import ModuleType

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from handover_tasks.sweeps import dataset

PROJECT = Path(__file__).resolve().parents[2]


def _script() -> ModuleType:
    spec = importlib.util.spec_from_file_location("table_one", PROJECT / "benchmarks" / "table_one.py")
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


TABLE_ONE = _script()


def hand_fisher(a: int, b: int, c: int, d: int) -> float:
    """Two-sided Fisher exact p of [[a, b], [c, d]] by summing hypergeometric terms no likelier than the observed."""
    rows, column, total = a + b, a + c, a + b + c + d

    def term(k: int) -> float:
        return math.comb(rows, k) * math.comb(total - rows, column - k) / math.comb(total, column)

    observed = term(a)
    low, high = max(0, column - (total - rows)), min(rows, column)
    return sum(term(k) for k in range(low, high + 1) if term(k) <= observed * (1 + 1e-7))


@pytest.mark.parametrize(("a", "b", "c", "d"), [(3, 7, 0, 10), (3, 7, 3, 7), (0, 2, 2, 0), (5, 195, 17, 183)])
def test_fisher_is_the_two_sided_exact_test(a: int, b: int, c: int, d: int) -> None:
    rigid, compliant = TABLE_ONE.Cell(a + b, a, 0, {}), TABLE_ONE.Cell(c + d, c, 0, {})
    assert TABLE_ONE.fisher(rigid, compliant) == pytest.approx(hand_fisher(a, b, c, d), rel=1e-9)


def test_the_paper_s_robot_to_human_counts_give_the_hand_computed_p() -> None:
    # 3 of 10 against 0 of 10: the hypergeometric terms are 120, 450, 450, 120 of 1140; two-sided p = 240 / 1140.
    p = TABLE_ONE.fisher(TABLE_ONE.Cell(10, 3, 0, {}), TABLE_ONE.Cell(10, 0, 0, {}))
    assert p == pytest.approx(240 / 1140)


def test_the_table_runs_a_real_sweep_and_counts_what_its_dataset_holds(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "table"
    arguments = ["--people", "2", "--tasks", "human-to-robot", "--propulsions", "ideal", "--workers", "1"]
    TABLE_ONE.main([*arguments, "--out", str(out), "--json", str(tmp_path / "table.json")])
    assert "4 episodes; 0 already in" in capsys.readouterr().out
    rows = dataset.read(out).to_pylist()
    assert len(rows) == 4
    assert all(row["error"] is None for row in rows)
    found = json.loads((tmp_path / "table.json").read_text(encoding="utf-8"))["ideal"]["human-to-robot"]
    for behavior in ("rigid", "compliant"):
        mine = [row for row in rows if row["behavior"] == behavior]
        failed = sum(not row["success"] for row in mine)
        assert found[behavior]["people"] == len(mine) == 2
        assert found[behavior]["failed"] == failed
        assert found[behavior]["rounds_failed"] == 2 * failed

    # The same command again runs nothing: the sweep resumes from the dataset.
    TABLE_ONE.main([*arguments, "--out", str(out)])
    assert "4 episodes; 4 already in" in capsys.readouterr().out

    # A dataset whose rigid rows all failed (and one compliant row): the table follows the rows, not the physics.
    table = dataset.read(out).to_pylist()
    first_compliant = next(row["key"] for row in table if row["behavior"] == "compliant")
    for row in table:
        if row["behavior"] == "rigid" or row["key"] == first_compliant:
            row.update(success=False, cause="timeout")
    doctored = tmp_path / "doctored"
    dataset.episodes_folder(doctored).mkdir(parents=True)
    pq.write_table(
        pa.Table.from_pylist(table, schema=dataset.SCHEMA), dataset.episodes_folder(doctored) / "part-0.parquet"
    )
    TABLE_ONE.main([*arguments, "--out", str(doctored), "--report-only", "--json", str(tmp_path / "doctored.json")])
    found = json.loads((tmp_path / "doctored.json").read_text(encoding="utf-8"))["ideal"]["human-to-robot"]
    compliant = [row for row in table if row["behavior"] == "compliant"]
    compliant_failed = sum(not row["success"] for row in compliant)  # the doctored one, and the other if it failed
    assert found["rigid"]["failed"] == 2
    assert found["rigid"]["causes"] == {"timeout": 2}
    assert found["compliant"]["failed"] == compliant_failed
    assert found["fisher_p"] == pytest.approx(hand_fisher(2, 0, compliant_failed, 2 - compliant_failed))
    assert f"2/{compliant_failed} of 2" in capsys.readouterr().out
