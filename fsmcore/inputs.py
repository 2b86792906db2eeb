"""Bounded reading of the files and messages a user or a device hands in: YAML, JSON and CSV.

Every input format of the project (sequence files, study protocols, sweep
specs, hand recordings, tracker calibrations, Leap Motion frames) is parsed
through this module, so that one set of limits keeps a hostile or broken input
from exhausting the machine, and one error says what is wrong:

* a data file is at most ``MAX_FILE_BYTES`` long, a YAML file ``MAX_YAML_BYTES``, and is UTF-8 (a leading byte order
  mark is dropped);
* structures nest at most ``MAX_DEPTH`` deep (YAML and JSON);
* a number is written in at most ``MAX_NUMBER_CHARS`` characters, and a JSON
  number is finite (``NaN``, ``Infinity`` and ``1e999`` are refused);
* YAML aliases (``*name``) are refused: no format of the project needs them,
  and an alias tower is how a 3 KB file grows to gigabytes;
* a JSON message, a JSON Lines line or a CSV line is at most
  ``MAX_LINE_CHARS`` characters, and a CSV file has at most ``MAX_ROWS`` rows.

The limits sit far above what any real input of the project holds
(``docs/inputs.md`` lists them with the sizes of real files). A refusal is an
``BadInputError``: a ``HandoverError`` whose ``reason`` and ``line`` each
reader puts into its own one-line, ``FILE:LINE:`` message.
"""

from __future__ import annotations

import csv
import json
import math
import re
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import yaml

from fsmcore.errors import HandoverError

MAX_FILE_BYTES = 64 * 1024 * 1024
"""The largest data file read (64 MiB: a ten-minute recording at 100 Hz is about 6 MB)."""
MAX_YAML_BYTES = 1024 * 1024
"""The largest YAML file read (1 MiB: the largest shipped one, a sequence file, is under 10 KB)."""
MAX_DEPTH = 64
"""The deepest nesting of lists and mappings (the deepest shipped sequence file nests 9)."""
MAX_NUMBER_CHARS = 64
"""The longest number, in characters (a double needs 25)."""
MAX_LINE_CHARS = 64 * 1024
"""The longest JSON message, JSON Lines line or CSV line (a Leap frame with two hands is about 2 KB)."""
MAX_ROWS = 1_000_000
"""The most rows of a CSV file."""

_BRACKET_RUN = re.compile(r"[\[{](?:\s*[\[{]){" + str(MAX_DEPTH) + "}")
_NUMBER_TAGS = ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float")
BOM = "\ufeff"


class BadInputError(HandoverError, ValueError):
    """An input beyond one of the limits, or not parseable at all.

    Attributes:
        reason: what is wrong and what would be right, without the place.
        line: the 1-based line, where one is known.
    """

    def __init__(self, reason: str, line: int | None = None) -> None:
        self.reason = reason
        self.line = line
        super().__init__(f"line {line}: {reason}" if line is not None else reason)


def read_text(path: Path, limit: int = MAX_FILE_BYTES) -> str:
    """The UTF-8 text of the file at ``path``, at most ``limit`` bytes, without a leading byte order mark.

    Raises:
        BadInputError: the file cannot be read, is too large or is not UTF-8.
    """
    try:
        with path.open("rb") as handle:
            data = handle.read(limit + 1)
    except OSError as error:
        raise BadInputError(f"cannot be read: {error.strerror or error}") from None
    if len(data) > limit:
        raise BadInputError(f"is larger than {limit} bytes; no input of this format is that large")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data[: error.start].count(b"\n") + 1
        raise BadInputError(f"is not UTF-8 text (byte {error.start})", line) from None
    return text.removeprefix(BOM)


# --- YAML ----------------------------------------------------------------------------------------


class _BoundedLoader(yaml.SafeLoader):
    """The safe loader, composing no alias, nothing deeper than ``MAX_DEPTH`` and no over-long number."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent: yaml.Node | None, index: int) -> yaml.Node | None:
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()  # type: ignore[no-untyped-call]
            raise _refused_at(event.start_mark, "uses an alias (*name); write the value out, aliases are not read")
        self._depth += 1
        if self._depth > MAX_DEPTH:
            mark = self.peek_event().start_mark  # type: ignore[no-untyped-call]
            raise _refused_at(mark, f"nests deeper than {MAX_DEPTH} levels")
        try:
            node = super().compose_node(parent, index)
        finally:
            self._depth -= 1
        if isinstance(node, yaml.ScalarNode) and node.tag in _NUMBER_TAGS and len(str(node.value)) > MAX_NUMBER_CHARS:
            raise _refused_at(node.start_mark, f"has a number longer than {MAX_NUMBER_CHARS} characters")
        return node


def _refused_at(mark: yaml.Mark | None, reason: str) -> BadInputError:
    return BadInputError(reason, mark.line + 1 if mark is not None else None)


def compose_yaml(text: str, limit: int = MAX_YAML_BYTES) -> yaml.Node | None:
    """The composed YAML tree of ``text`` (None for an empty document), every node with its line.

    Raises:
        BadInputError: the text is not YAML, or goes beyond a limit.
    """
    if len(text) > limit:
        raise BadInputError(f"is longer than {limit} characters; no input of this format is that large")
    text = text.removeprefix(BOM)
    # PyYAML's scanner looks ahead up to 1024 characters over every open bracket (quadratic work)
    # before the composer sees the depth: a run of opening brackets is refused before it starts.
    tower = _BRACKET_RUN.search(text)
    if tower is not None:
        raise BadInputError(f"nests deeper than {MAX_DEPTH} levels", text.count("\n", 0, tower.start()) + 1)
    try:
        loader = _BoundedLoader(text)  # reads the whole text first: a character YAML forbids is refused here
    except yaml.reader.ReaderError as error:
        line = text.count("\n", 0, error.position) + 1
        raise BadInputError(f"is not valid YAML: character {error.character:#x} is not allowed", line) from None
    try:
        return loader.get_single_node()
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        raise _refused_at(mark, f"is not valid YAML: {error.problem or error.context}") from None
    except yaml.YAMLError as error:
        raise BadInputError(f"is not valid YAML: {str(error).splitlines()[0]}") from None
    finally:
        loader.dispose()


# --- JSON ----------------------------------------------------------------------------------------


def _json_number(text: str, kind: type[int] | type[float]) -> int | float:
    if len(text) > MAX_NUMBER_CHARS:
        raise BadInputError(f"has a number longer than {MAX_NUMBER_CHARS} characters")
    number = kind(text)
    if not math.isfinite(number):
        raise BadInputError(f"has a number too large to be finite ({text})")
    return number


def _json_constant(text: str) -> float:
    raise BadInputError(f"has {text}, which is not a JSON number; write a finite number")


def _depth(value: Any) -> int:
    """How deep ``value`` nests (walked without recursion)."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, dict | list):
            deepest = max(deepest, depth)
            stack.extend((child, depth + 1) for child in (item.values() if isinstance(item, dict) else item))
    return deepest


def loads_json(text: str | bytes, limit: int = MAX_LINE_CHARS) -> Any:
    """The JSON value in ``text``: at most ``limit`` characters, ``MAX_DEPTH`` deep, finite numbers only.

    Raises:
        BadInputError: the text is not JSON, or goes beyond a limit.
    """
    if len(text) > limit:
        raise BadInputError(f"is longer than {limit} characters")
    if isinstance(text, bytes):
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError as error:
            raise BadInputError(f"is not UTF-8 text (byte {error.start})") from None
    text = text.removeprefix(BOM)
    try:
        value = json.loads(
            text,
            parse_int=lambda digits: _json_number(digits, int),
            parse_float=lambda digits: _json_number(digits, float),
            parse_constant=_json_constant,
        )
    except json.JSONDecodeError as error:
        raise BadInputError(f"is not JSON ({error.msg})", error.lineno) from None
    except RecursionError:
        raise BadInputError(f"nests deeper than {MAX_DEPTH} levels") from None
    # Cheap first: a text with fewer brackets than the limit cannot nest deeper than it.
    if text.count("[") + text.count("{") > MAX_DEPTH and _depth(value) > MAX_DEPTH:
        raise BadInputError(f"nests deeper than {MAX_DEPTH} levels")
    return value


# --- CSV -----------------------------------------------------------------------------------------


def csv_rows(lines: Sequence[str]) -> Iterator[tuple[int, list[str]]]:
    """The rows of CSV ``lines``, each with its 1-based line, within ``MAX_LINE_CHARS`` and ``MAX_ROWS``.

    Each line is one row (no field of the project's CSV files spans lines), so a quote left open
    is a problem of its line rather than a field that swallows the rest of the file.

    Raises:
        BadInputError: a line too long, too many rows, or a line CSV cannot read.
    """
    if len(lines) > MAX_ROWS:
        raise BadInputError(f"has more than {MAX_ROWS} rows")
    for number, line in enumerate(lines, start=1):
        if len(line) > MAX_LINE_CHARS:
            raise BadInputError(f"is longer than {MAX_LINE_CHARS} characters", number)
        try:
            rows = list(csv.reader([line], strict=True))
        except csv.Error as error:
            raise BadInputError(f"is not a CSV row ({error})", number) from None
        yield number, rows[0] if rows else []
