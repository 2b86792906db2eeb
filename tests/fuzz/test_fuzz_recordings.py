"""Hand recordings, fuzzed: CSV and JSON Lines, written by a run then mutated, exhausting or random.

``read_recording`` accepts a file or refuses it with one line naming the file (and, for bad
content, the line and field); never another exception, never a hang.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fsmcore.geometry import Pose
from handover_tasks.participants.recording import HandSample, RecordingError, read_recording, write_recording
from tests.fuzz.hostile import FUZZ, exhausting, mutated, numbers_as_text, verdict

SAMPLES = [
    HandSample(0.01 * index, Pose(np.array([0.5, 0.1 * index, 1.0]), np.array([1.0, 0.0, 0.0, 0.0])), 0.1 * index)
    for index in range(4)
]


def _written(tmp_path_factory: pytest.TempPathFactory, suffix: str) -> str:
    path = tmp_path_factory.mktemp("rec") / f"hand{suffix}"
    write_recording(path, SAMPLES)
    return path.read_text()


@pytest.fixture(scope="module")
def texts(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    return {suffix: _written(tmp_path_factory, suffix) for suffix in (".csv", ".jsonl")}


def _read(tmp_path_factory: pytest.TempPathFactory, suffix: str, content: str | bytes) -> object:
    path = tmp_path_factory.mktemp("rec") / f"hand{suffix}"
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8", errors="surrogatepass")
    return verdict(lambda: read_recording(path), f"hand recording {path}")


def _check(result: object, path_hint: str) -> None:
    if isinstance(result, RecordingError):
        assert str(result).startswith("hand recording "), str(result)


@FUZZ
@given(st.sampled_from((".csv", ".jsonl")), st.data())
def test_a_mutated_recording_is_read_or_refused_in_one_line(
    tmp_path_factory: pytest.TempPathFactory, texts: dict[str, str], suffix: str, data: st.DataObject
) -> None:
    text = data.draw(mutated(st.just(texts[suffix])))
    _check(_read(tmp_path_factory, suffix, text), suffix)


@FUZZ
@given(
    st.one_of(
        exhausting("t,x,y,z,qw,qx,qy,qz,closure\n0,{value},0,0,1,0,0,0,0\n"),
        exhausting('{"t": 0, "position": {value}, "orientation": [1, 0, 0, 0], "closure": 0}\n'),
        st.builds(
            lambda values: "t,x,y,z,qw,qx,qy,qz,closure\n" + ",".join(values) + "\n",
            st.lists(numbers_as_text(), min_size=9, max_size=9),
        ),
        st.builds(
            lambda t, p, q, c: json.dumps({"t": t, "position": p, "orientation": q, "closure": c}) + "\n",
            st.floats(),
            st.lists(st.floats(), max_size=4),
            st.lists(st.floats(), max_size=5),
            st.one_of(st.floats(), st.text(max_size=3), st.none()),
        ),
        st.text(max_size=300),
    ),
    st.sampled_from((".csv", ".jsonl")),
    st.sampled_from(("", "\ufeff")),
)
def test_an_exhausting_or_random_recording_is_refused_in_bounds(
    tmp_path_factory: pytest.TempPathFactory, text: str, suffix: str, bom: str
) -> None:
    _check(_read(tmp_path_factory, suffix, bom + text), suffix)


@FUZZ
@given(st.binary(max_size=400), st.sampled_from((".csv", ".jsonl", ".txt")))
def test_a_recording_of_any_bytes_is_read_or_refused(
    tmp_path_factory: pytest.TempPathFactory, data: bytes, suffix: str
) -> None:
    _check(_read(tmp_path_factory, suffix, data), suffix)


def test_a_bom_before_the_header_is_read(tmp_path: Path, texts: dict[str, str]) -> None:
    path = tmp_path / "hand.csv"
    path.write_text("\ufeff" + texts[".csv"], encoding="utf-8")
    assert len(read_recording(path)) == len(SAMPLES)


def test_a_csv_field_over_128_kib_is_refused_at_its_line(tmp_path: Path, texts: dict[str, str]) -> None:
    path = tmp_path / "hand.csv"
    path.write_text(texts[".csv"] + "1" * (200 * 1024) + "\n")
    with pytest.raises(RecordingError, match=r"line 6: is longer than 65536 characters"):
        read_recording(path)
