"""The JSON messages of the Leap Motion WebSocket protocol, version 6, as far as a hand needs them.

On connecting to ``/v6.json`` the server sends ``{"serviceVersion": ..., "version": 6}``,
then one message per tracking frame::

    {"id": 8713, "timestamp": 3120045123, "currentFrameRate": 110.2,
     "hands": [{"id": 12, "type": "right", "confidence": 0.98,
                "palmPosition": [x, y, z], "palmNormal": [x, y, z], "direction": [x, y, z],
                "grabStrength": 0.0, "pinchStrength": 0.0, ...}],
     "pointables": [...], ...}

``timestamp`` is the device's clock in microseconds; positions are millimetres
in the tracker's frame (origin at the device, y up, z towards the user, x to
the user's right); ``palmNormal`` points out of the palm, ``direction`` from
the palm towards the fingers; ``grabStrength`` is 0 for an open hand and 1 for
a fist. Messages without ``hands`` (the version message, device events) are
not frames. A client may send ``{"background": true}`` to receive frames while
another application has the focus.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from fsmcore import inputs
from fsmcore.errors import HandoverError
from fsmcore.geometry import Vector

VERSION = 6
DEFAULT_URL = f"ws://localhost:6437/v{VERSION}.json"
CLIENT_GREETING = ({"background": True}, {"enableGestures": False})
"""What the client sends after connecting: frames also without focus, no gestures."""


class ProtocolError(HandoverError, ValueError):
    """A message that claims to be a frame but is not a valid one."""


@dataclass(frozen=True)
class TrackedHand:
    """One hand of a frame, in the tracker's frame and units."""

    palm_position: Vector
    """mm."""
    palm_normal: Vector
    """Unit vector out of the palm."""
    direction: Vector
    """Unit vector from the palm towards the fingers."""
    grab_strength: float
    """0 open .. 1 fist."""
    hand_id: int = 0
    side: str = "right"


@dataclass(frozen=True)
class TrackedFrame:
    """One tracking frame."""

    timestamp: int
    """Device clock (microseconds)."""
    hands: tuple[TrackedHand, ...]

    @property
    def seconds(self) -> float:
        """The timestamp in seconds."""
        return self.timestamp * 1e-6


def _vector(hand: dict[str, object], key: str) -> Vector:
    value = hand.get(key)
    if (
        not isinstance(value, list)
        or len(value) != 3
        or not all(isinstance(item, int | float) and not isinstance(item, bool) for item in value)
    ):
        raise ProtocolError(f"hand field {key!r} must be a list of 3 numbers, got {value!r}")
    array = np.array(value, dtype=float)
    if not np.all(np.isfinite(array)):
        raise ProtocolError(f"hand field {key!r} must be finite, got {value!r}")
    return array


def _hand(hand: object) -> TrackedHand:
    if not isinstance(hand, dict):
        raise ProtocolError(f"a hand must be a JSON object, got {hand!r}")
    grab = hand.get("grabStrength")
    if isinstance(grab, bool) or not isinstance(grab, int | float) or not math.isfinite(grab):
        raise ProtocolError(f"hand field 'grabStrength' must be a number, got {grab!r}")
    hand_id = hand.get("id", 0)
    return TrackedHand(
        _vector(hand, "palmPosition"),
        _vector(hand, "palmNormal"),
        _vector(hand, "direction"),
        float(min(max(grab, 0.0), 1.0)),
        hand_id if isinstance(hand_id, int) else 0,
        str(hand.get("type", "right")),
    )


def parse_message(text: str | bytes) -> TrackedFrame | None:
    """The frame in ``text``, or None for a message that is not a frame.

    Raises:
        ProtocolError: for text that is not JSON, or a frame whose fields are wrong.
    """
    try:
        message = inputs.loads_json(text)
    except inputs.BadInputError as refused:
        raise ProtocolError(f"a message that {refused.reason}") from None
    if not isinstance(message, dict) or "hands" not in message:
        return None
    timestamp, hands = message.get("timestamp"), message["hands"]
    if isinstance(timestamp, bool) or not isinstance(timestamp, int | float) or not math.isfinite(timestamp):
        raise ProtocolError(f"frame field 'timestamp' must be a number of microseconds, got {timestamp!r}")
    if not isinstance(hands, list):
        raise ProtocolError(f"frame field 'hands' must be a list, got {hands!r}")
    return TrackedFrame(int(timestamp), tuple(_hand(hand) for hand in hands))


def frame_message(frame: TrackedFrame, frame_id: int = 0) -> str:
    """``frame`` as the server would send it (the fields a client of this project reads, and a few more)."""
    return json.dumps(
        {
            "id": frame_id,
            "timestamp": frame.timestamp,
            "currentFrameRate": 0.0,
            "hands": [
                {
                    "id": hand.hand_id,
                    "type": hand.side,
                    "confidence": 1.0,
                    "palmPosition": hand.palm_position.tolist(),
                    "palmNormal": hand.palm_normal.tolist(),
                    "direction": hand.direction.tolist(),
                    "grabStrength": hand.grab_strength,
                    "pinchStrength": 0.0,
                }
                for hand in frame.hands
            ],
            "pointables": [],
        }
    )


def version_message() -> str:
    """The first message of a v6 server."""
    return json.dumps({"serviceVersion": "space-handover playback", "version": VERSION})
