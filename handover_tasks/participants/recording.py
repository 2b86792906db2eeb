"""Hand recordings: the file format that replays a person's hand, from a run or from any tracker.

A recording is a sequence of samples, each the hand's target at one time:
``t`` (s), the grasp centre's position ``x, y, z`` (m, world frame), its
orientation as a unit quaternion ``qw, qx, qy, qz`` (scalar first) and the
finger ``closure`` (0 open .. 1 closed), and optionally the arm's ``force``
budget (N, ``HandCommand.force``; left out or empty: the hand's own limit). Two
encodings, chosen by the file's suffix:

* ``.csv``: a header line ``t,x,y,z,qw,qx,qy,qz,closure`` (or with ``,force``
  after it) then one sample per line;
* ``.jsonl``: one JSON object per line,
  ``{"t": 0.016, "position": [x, y, z], "orientation": [qw, qx, qy, qz], "closure": 0.0}``
  and an optional ``"force"`` (other keys are ignored).

Times must increase from line to line; they are played relative to the first
sample, which plays at the episode's start. Quaternions need not be unit (they
are normalised on reading) but must not be zero. Blank lines are skipped. A
file that breaks any rule is refused with its line and field.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fsmcore import inputs
from fsmcore.episode.trace import COLUMNS, Trace
from fsmcore.errors import HandoverError
from fsmcore.geometry import Pose, Vector

FIELDS = ("t", "x", "y", "z", "qw", "qx", "qy", "qz", "closure")
"""The CSV header's required fields, in order ..."""
FORCE = "force"
"""... and the optional one after them."""
SUFFIXES = (".csv", ".jsonl")


class RecordingError(HandoverError, ValueError):
    """A recording cannot be used; the message names the file, the line and the field."""


@dataclass(frozen=True)
class HandSample:
    """The hand's target at one time of a recording."""

    t: float
    pose: Pose
    closure: float
    force: float | None = None
    """The arm's force budget (N) from this sample to the next; None: the hand's own limit."""


def _problem(path: Path, line: int, field: str | None, message: str) -> RecordingError:
    where = f"line {line}" + (f", field {field}" if field else "")
    return RecordingError(f"hand recording {path}: {where}: {message}")


def _number(path: Path, line: int, field: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise _problem(path, line, field, f"{value!r} is not a number")
    try:
        number = float(value)
    except ValueError:
        raise _problem(path, line, field, f"{value!r} is not a number") from None
    if not math.isfinite(number):
        raise _problem(path, line, field, f"{value!r} is not a finite number")
    return number


def _quaternion(path: Path, line: int, field: str, values: Sequence[float]) -> Vector:
    quat = np.array(values, dtype=float)
    length = float(np.linalg.norm(quat))
    if not 1e-9 <= length < 1e9:
        raise _problem(
            path, line, field, "the orientation quaternion is zero or huge; it must be a rotation (w, x, y, z)"
        )
    return quat if abs(length - 1.0) < 1e-12 else quat / length


class _Samples:
    """Collects validated samples, refusing times that do not increase."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.samples: list[HandSample] = []

    def add(
        self, line: int, t: float, position: Sequence[float], quat: Vector, closure: float, force: float | None
    ) -> None:
        if not 0.0 <= closure <= 1.0:
            raise _problem(self.path, line, "closure", f"{closure:g} is outside 0 (open) .. 1 (closed)")
        if self.samples and t <= self.samples[-1].t:
            previous = self.samples[-1].t
            raise _problem(
                self.path, line, "t", f"{t:g} s is not after the previous sample's {previous:g} s (times must increase)"
            )
        if force is not None and not force > 0.0:
            raise _problem(self.path, line, FORCE, f"{force:g} N is not a force budget above zero")
        self.samples.append(HandSample(t, Pose(np.array(position, dtype=float), quat), closure, force))


def _read_csv(path: Path, lines: list[str]) -> list[HandSample]:
    collected = _Samples(path)
    rows = inputs.csv_rows(lines)
    header = tuple(name.strip() for name in next(rows, (1, []))[1])
    fields = (*FIELDS, FORCE)
    if header not in (FIELDS, fields):
        wanted = f"{','.join(FIELDS)} (then optionally ,{FORCE})"
        raise _problem(path, 1, None, f"the header must be {wanted}, got {','.join(header) or 'nothing'}")
    for index, row in rows:
        if not row or all(not cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise _problem(path, index, None, f"{len(row)} fields, need {len(header)} ({','.join(header)})")
        values = [_number(path, index, name, cell.strip()) for name, cell in zip(FIELDS, row, strict=False)]
        force = row[len(FIELDS)].strip() if len(row) > len(FIELDS) else ""
        collected.add(
            index,
            values[0],
            values[1:4],
            _quaternion(path, index, "qw..qz", values[4:8]),
            values[8],
            _number(path, index, FORCE, force) if force else None,
        )
    return collected.samples


def _vector(path: Path, line: int, record: dict[str, object], field: str, size: int) -> list[float]:
    value = record[field]
    if not isinstance(value, list) or len(value) != size:
        raise _problem(path, line, field, f"must be a list of {size} numbers, got {json.dumps(value)}")
    return [_number(path, line, field, item) for item in value]


def _read_jsonl(path: Path, lines: list[str]) -> list[HandSample]:
    collected = _Samples(path)
    for index, text in enumerate(lines, start=1):
        if not text.strip():
            continue
        try:
            record = inputs.loads_json(text)
        except inputs.BadInputError as refused:
            raise _problem(path, index, None, f"not a JSON object: it {refused.reason}") from None
        if not isinstance(record, dict):
            raise _problem(path, index, None, "not a JSON object")
        for field in ("t", "position", "orientation", "closure"):
            if field not in record:
                raise _problem(path, index, field, "missing")
        collected.add(
            index,
            _number(path, index, "t", record["t"]),
            _vector(path, index, record, "position", 3),
            _quaternion(path, index, "orientation", _vector(path, index, record, "orientation", 4)),
            _number(path, index, "closure", record["closure"]),
            None if record.get(FORCE) is None else _number(path, index, FORCE, record[FORCE]),
        )
    return collected.samples


def _suffix(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise RecordingError(f"hand recording {path}: unknown format {path.suffix!r}; use {' or '.join(SUFFIXES)}")
    return suffix


def read_recording(path: Path) -> list[HandSample]:
    """Read and validate a recording.

    Raises:
        RecordingError: naming the file and, for bad content, the line and field.
    """
    suffix = _suffix(path)
    try:
        lines = inputs.read_text(path).splitlines()
        samples = _read_csv(path, lines) if suffix == ".csv" else _read_jsonl(path, lines)
    except inputs.BadInputError as refused:
        where = f": line {refused.line}" if refused.line is not None else ""
        raise RecordingError(f"hand recording {path}{where}: {refused.reason}") from None
    if not samples:
        raise RecordingError(f"hand recording {path}: has no samples")
    return samples


def write_recording(path: Path, samples: Iterable[HandSample]) -> None:
    """Write ``samples`` in the format of ``path``'s suffix, with every digit a float has."""
    suffix = _suffix(path)
    with path.open("w", newline="") as handle:
        if suffix == ".csv":
            writer = csv.writer(handle)
            writer.writerow((*FIELDS, FORCE))
            for sample in samples:
                values = [repr(value) for value in (sample.t, *sample.pose.to_list(), sample.closure)]
                writer.writerow([*values, "" if sample.force is None else repr(sample.force)])
            return
        for sample in samples:
            record = {
                "t": sample.t,
                "position": sample.pose.position.tolist(),
                "orientation": sample.pose.quaternion.tolist(),
                "closure": sample.closure,
                FORCE: sample.force,
            }
            handle.write(json.dumps(record) + "\n")


def samples_from_trace(trace: Trace) -> list[HandSample]:
    """What the hand source commanded at every tick of an episode, as a recording."""
    start = COLUMNS.index("hand_target_x")
    force = COLUMNS.index("hand_target_force")
    rows = trace.series
    return [
        HandSample(
            float(row[0]),
            Pose(row[start : start + 3].copy(), row[start + 3 : start + 7].copy()),
            float(row[start + 7]),
            None if math.isnan(row[force]) else float(row[force]),
        )
        for row in rows
    ]
