"""Sequence files, fuzzed: the shipped ones mutated, exhausting inputs, any text and any bytes.

Each is read as ``handover run --sequence`` reads it (with the run settings' keys and the
shipped targets) and, when it reads, compiled: accepted, or refused with every problem at
``<fuzz>:LINE``; never another exception, never a hang.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from fsmcore.machine.files import read_text
from fsmcore.machine.files.document import SequenceDocument
from fsmcore.machine.validation import SequenceError
from handover_tasks.run_settings import RunSettingsKeys
from handover_tasks.sequence_files import TARGET_NAMES, load
from tests.fuzz.hostile import FUZZ, exhausting, mutated, verdict

PROJECT = Path(__file__).resolve().parents[2]
SHIPPED = sorted((PROJECT / "sequences").glob("*.yaml")) + sorted((PROJECT / "examples").glob("*.yaml"))
TEXTS = [path.read_text() for path in SHIPPED if not path.name.startswith("sweep")]
SEQUENCE = TEXTS[0]


def read_and_compile(text: str) -> object:
    document: SequenceDocument = read_text(text, "<fuzz>", PROJECT / "examples", RunSettingsKeys(), TARGET_NAMES)
    return document.compile(TARGET_NAMES)


@FUZZ
@given(mutated(st.sampled_from(TEXTS)))
def test_a_mutated_sequence_file_is_read_or_refused_at_its_lines(text: str) -> None:
    verdict(lambda: read_and_compile(text), "<fuzz>")


@FUZZ
@given(
    st.one_of(
        exhausting("sequence: x\nphases: {value}\nterminals: {done: finished}\n"),
        exhausting(
            "sequence: x\nphases:\n  - state: a\n    actions: [{move_to: {target: {value}}}]\n"
            "terminals: {done: finished}\n"
        ),
        st.text(max_size=400),
    )
)
def test_an_exhausting_or_random_sequence_file_is_refused_in_bounds(text: str) -> None:
    result = verdict(lambda: read_and_compile(text), "<fuzz>")
    if "*a" in text or "[[[[" * 20 in text or "9" * 65 in text:
        assert isinstance(result, SequenceError)


@FUZZ
@given(st.binary(max_size=300), st.sampled_from([b"", b"\xef\xbb\xbf", SEQUENCE.encode()[:80]]))
def test_a_file_of_any_bytes_is_read_or_refused(
    tmp_path_factory: pytest.TempPathFactory, data: bytes, head: bytes
) -> None:
    path = tmp_path_factory.mktemp("seq") / "file.yaml"
    path.write_bytes(head + data)
    verdict(lambda: load(path), str(path))


def test_the_alias_tower_of_the_issue_is_refused_at_its_line() -> None:
    tower = "\n".join(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 10))
    text = f"a0: &a0 [x]\n{tower}\nsequence: x\n"
    with pytest.raises(SequenceError) as refused:
        read_text(text, "<fuzz>")
    assert str(refused.value.problems[0]) == (
        "<fuzz>:2: the file: uses an alias (*name); write the value out, aliases are not read"
    )


def test_a_catalog_that_calls_sys_exit_on_import_is_the_files_problem(tmp_path: Path) -> None:
    (tmp_path / "quitter.py").write_text("import sys\nsys.exit(0)\n")
    path = tmp_path / "sequence.yaml"
    path.write_text(SEQUENCE.replace("\nsequence: ", "\ncatalog: quitter:CATALOG\nsequence: ", 1))
    with pytest.raises(SequenceError) as refused:
        load(path)
    assert [problem.message for problem in refused.value.problems if problem.subject == "'catalog'"] == [
        "cannot import 'quitter': it called sys.exit(0) while being imported"
    ]
