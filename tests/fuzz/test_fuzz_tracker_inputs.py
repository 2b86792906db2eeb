"""The live tracker's inputs, fuzzed: calibration files and Leap Motion frames.

A calibration file is accepted or refused with one line naming the file; a frame message
(text or bytes, as the WebSocket delivers it) is a frame, not a frame, or a ``ProtocolError``
in one line: the live client counts that frame as bad and reads on.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from handover_tasks.participants.leap.calibration import CalibrationError, TrackerCalibration
from handover_tasks.participants.leap.protocol import (
    ProtocolError,
    TrackedFrame,
    TrackedHand,
    frame_message,
    parse_message,
)
from tests.fuzz.hostile import FUZZ, exhausting, mutated, numbers_as_text, verdict

FRAME = frame_message(
    TrackedFrame(
        3_120_045_123,
        (TrackedHand(np.array([10.0, 250.0, 80.0]), np.array([0.0, -1.0, 0.0]), np.array([0.0, 0.0, -1.0]), 0.4),),
    )
)
CALIBRATION = json.dumps(
    {"rotation": [[0, 0, 1], [1, 0, 0], [0, 1, 0]], "scale": 0.002, "tracker_origin": [0, 250, 100]}
)

json_values = st.recursive(
    st.none() | st.booleans() | st.floats() | st.integers() | st.text(max_size=8),
    lambda children: st.lists(children, max_size=4) | st.dictionaries(st.text(max_size=8), children, max_size=4),
    max_leaves=20,
)


@st.composite
def frames(draw: st.DrawFn) -> str | bytes:
    """A frame message: the real one mutated, one with any field replaced, an exhausting one, or any bytes."""
    kind = draw(st.sampled_from(("mutated", "field", "exhausting", "bytes")))
    if kind == "mutated":
        return draw(mutated(st.just(FRAME)))
    if kind == "field":
        message = json.loads(FRAME)
        hand = message["hands"][0]
        target = draw(st.sampled_from((message, hand)))
        key = draw(st.sampled_from(sorted(target)))
        target[key] = draw(json_values)
        return json.dumps(message)
    if kind == "exhausting":
        return draw(exhausting('{"timestamp": 1, "hands": {value}}'))
    return draw(st.binary(max_size=300))


@FUZZ
@given(frames())
def test_a_frame_message_is_a_frame_or_refused_in_one_line(message: str | bytes) -> None:
    result = verdict(lambda: parse_message(message))
    assert result is None or isinstance(result, TrackedFrame | ProtocolError)
    if isinstance(result, TrackedFrame):
        for hand in result.hands:
            assert np.all(np.isfinite(hand.palm_position))
            assert 0.0 <= hand.grab_strength <= 1.0


@st.composite
def calibrations(draw: st.DrawFn) -> str | bytes:
    kind = draw(st.sampled_from(("mutated", "field", "numbers", "exhausting", "bytes")))
    if kind == "mutated":
        return draw(mutated(st.just(CALIBRATION)))
    if kind == "field":
        values = json.loads(CALIBRATION)
        values[draw(st.sampled_from(("rotation", "scale", "tracker_origin", "rest", "other")))] = draw(json_values)
        return json.dumps(values)
    if kind == "numbers":
        return '{"scale": ' + draw(numbers_as_text()) + ', "rest": [' + draw(numbers_as_text()) + ", 0, 0]}"
    if kind == "exhausting":
        return draw(exhausting('{"rotation": {value}}'))
    return draw(st.binary(max_size=300))


@FUZZ
@given(calibrations())
def test_a_calibration_file_is_read_or_refused_in_one_line(
    tmp_path_factory: pytest.TempPathFactory, content: str | bytes
) -> None:
    path = tmp_path_factory.mktemp("calibration") / "tracker.json"
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    result = verdict(lambda: TrackerCalibration.from_file(path))
    assert isinstance(result, TrackerCalibration | CalibrationError)
    if isinstance(result, CalibrationError):
        assert str(result).startswith(f"tracker calibration {path}: ")
