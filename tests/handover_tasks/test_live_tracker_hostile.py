"""The live tracker against a hostile server on loopback: garbage between frames, clocks that stop or go
back, messages too large to read, a port out of range.

Each server plays a script of raw messages (text or bytes) to every client; the client must read
every valid frame however many bad ones come between (the reader thread never dies), never hold a
tick for the whole frame timeout because the device clock stopped, and back off from a server it
cannot read instead of reconnecting as fast as it can.
"""

from __future__ import annotations

import json
import threading
from collections.abc import Iterator, Sequence
from contextlib import contextmanager

import numpy as np
import pytest
from websockets.exceptions import ConnectionClosed
from websockets.sync.server import ServerConnection, serve

from fsmcore.engine.scene import Layout
from handover_tasks.cli import main
from handover_tasks.participants.leap.calibration import TrackerCalibration
from handover_tasks.participants.leap.client import LeapHandSource, LiveTiming
from handover_tasks.participants.leap.protocol import CLIENT_GREETING, TrackedFrame, frame_message, version_message
from tests.fuzz.hostile import time_limit
from tests.handover_tasks.test_live_tracker import FakeView

CALIBRATION = TrackerCalibration().placed_at(Layout().hand.position)
HAND = CALIBRATION.tracked_hand(Layout().hand, 0.0)


def frame(stamp_us: int) -> str:
    return frame_message(TrackedFrame(stamp_us, (HAND,)))


GARBAGE: tuple[str | bytes, ...] = (
    b"\xff\xfe\x00 not UTF-8",
    '{"timestamp": 1, "hands": ' + "[" * 5000 + "]" * 5000 + "}",
    '{"timestamp": ' + "9" * 5000 + ', "hands": []}',
    '{"timestamp": 1e999, "hands": []}',
    '{"timestamp": NaN, "hands": []}',
    '{"timestamp": 1, "hands": [{"palmPosition": [1e999, 0, 0]}]}',
    "{",
    "[]",
    "null",
    "",
)


@contextmanager
def scripted_server(
    script: Sequence[str | bytes], *, repeat: float = 0.0, keep_open: bool = True
) -> Iterator[dict[str, int]]:
    """A v6 server playing ``script`` to every client (again every ``repeat`` s if given); yields its counts."""
    counts = {"clients": 0}

    def play(connection: ServerConnection) -> None:
        counts["clients"] += 1
        try:
            connection.send(version_message())
            for _ in CLIENT_GREETING:  # the client's greetings first, as a tracker service reads them
                connection.recv(timeout=5.0)
            while True:
                for message in script:
                    connection.send(message)
                if not repeat:
                    break
                threading.Event().wait(repeat)
            if keep_open:
                for _ in connection:
                    pass
        except ConnectionClosed:
            pass

    server = serve(play, "127.0.0.1", 0, max_size=None)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    counts["port"] = server.socket.getsockname()[1]
    try:
        yield counts
    finally:
        server.shutdown()
        thread.join(timeout=5.0)


def url(counts: dict[str, int]) -> str:
    return f"ws://127.0.0.1:{counts['port']}/v6.json"


def start(source: LeapHandSource) -> FakeView:
    view = FakeView()
    source.start(view, np.random.default_rng(0))  # type: ignore[arg-type]
    return view


def test_every_valid_frame_is_read_whatever_comes_between_them() -> None:
    rng = np.random.default_rng(7)
    script: list[str | bytes] = []
    for index in range(40):
        script.extend(GARBAGE[int(i)] for i in rng.integers(0, len(GARBAGE), size=3))
        script.append(frame(1_000_000 + 10_000 * index))
    with scripted_server(script) as counts:
        source = LeapHandSource(url(counts), timing=LiveTiming(max_lag=None, pace_when_lost=False))
        view = start(source)
        try:
            with time_limit(30.0):
                for tick in range(40):
                    view.time = tick * 0.01
                    source.command(view)  # type: ignore[arg-type]
            assert source._reader is not None
            assert source._reader.is_alive()
        finally:
            source.stop()
    tracker = source.report()["tracker"]
    assert tracker["frames_received"] == 40  # type: ignore[index]
    assert tracker["malformed_messages"] == 120 - sum(1 for m in script if m in ("[]", "null"))  # type: ignore[index]


@pytest.mark.parametrize("stamps", ["frozen", "backwards"])
def test_a_device_clock_that_stops_or_goes_back_does_not_hold_the_ticks(stamps: str) -> None:
    """With a 30 s frame timeout, a tick that waited for a frame stamped after it would never end in time."""
    step = 0 if stamps == "frozen" else -1_000
    script = [frame(5_000_000 + step * index) for index in range(20)]
    with scripted_server(script, repeat=0.01) as counts:
        source = LeapHandSource(url(counts), timing=LiveTiming(frame_timeout=30.0, max_lag=None, pace_when_lost=False))
        view = start(source)
        try:
            with time_limit(20.0):
                for tick in range(30):
                    view.time = tick * 0.016
                    source.command(view)  # type: ignore[arg-type]
        finally:
            source.stop()
    assert source.report()["tracker"]["lost"] == []  # type: ignore[index]


def test_a_server_of_oversized_messages_is_backed_off_from() -> None:
    """Each message over the limit closes the connection; the retries wait longer each time."""
    script = [frame(1_000_000), json.dumps({"hands": [], "padding": "x" * (1 << 20)})]
    with scripted_server(script, keep_open=False) as counts:
        source = LeapHandSource(url(counts), timing=LiveTiming(frame_timeout=0.05, reconnect_interval=0.05))
        view = start(source)
        try:
            # 1.5 s of retries: every 0.05 s would be about 30 connections; doubling waits, at most 6.
            threading.Event().wait(1.5)
            view.time = 0.01
            source.command(view)  # type: ignore[arg-type]
        finally:
            source.stop()
    assert 2 <= counts["clients"] <= 7
    assert source.report()["tracker"]["frames_received"] >= 1  # type: ignore[index]


@pytest.mark.parametrize("address", ["ws://127.0.0.1:99999/v6.json", "ws://[::1/v6.json", "not a url"])
def test_a_tracker_address_that_cannot_be_reached_is_one_line_and_exit_two(
    address: str, capsys: pytest.CaptureFixture[str], tmp_path: object
) -> None:
    assert main(["run", "--participant", f"leap:{address}", "--out", str(tmp_path)]) == 2
    error = capsys.readouterr().err.strip().splitlines()
    assert len(error) == 1
    assert error[0].startswith("handover run: error: ")
