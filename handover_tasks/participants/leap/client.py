"""A live person: the simulated hand follows a hand tracked over the Leap Motion WebSocket protocol.

How live frames meet simulated ticks. The episode still runs on simulated time
alone; the tracker's own timestamps say which frame belongs to which tick:

* the first frame is anchored to the tick at which it is used, and from then
  on a frame stamped ``s`` seconds after it belongs to simulated time ``s``
  after that tick;
* each tick uses the newest frame stamped at or before its time, and waits
  (up to ``LiveTiming.frame_timeout`` of wall time) for the frame that comes
  after it. A live tracker sends frames as they happen, so this paces the
  simulation to the person; frames recorded and sent faster than real time
  are all used in order, so a recorded stream plays the same episode every time;
* when the simulation trails the newest frame by more than ``max_lag`` while
  that frame is no further ahead of the wall clock (a live tracker and a slow
  machine, or a viewer), it skips to the newest frame and re-anchors, so the
  person's hand never lags behind the person. Frames stamped ahead of the
  wall clock (a recorded stream sent as fast as possible) are never skipped:
  they are paced by their timestamps, all used in order (None never skips).

Lost tracking, when frames stop coming (a stall or a dead connection) or come
without a hand, holds the simulated hand where it was, fingers as they were,
and is logged (``logging`` warnings, and ``report`` in the run's summary).
The handover then waits and times out as for a person who walked away; while
no frames come the episode is paced by the wall clock, so that the person has
the robot's timeout in real seconds to come back. A connection that drops is
retried after ``reconnect_interval`` seconds, the wait doubling up to ``reconnect_max``
while connections drop within ``HEALTHY_CONNECTION_S`` of opening (a server sending only
messages over the size limit, which close the connection). A message that is not a frame
is counted and skipped, and a frame stamped no later than the one before it (a device clock
that stands still or went back) ends a tick's wait at once.
"""

from __future__ import annotations

import contextlib
import enum
import json
import logging
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from typing_extensions import override
from websockets.exceptions import ConnectionClosed, WebSocketException
from websockets.sync.client import ClientConnection, connect
from websockets.uri import parse_uri

from fsmcore.engine.interfaces import HandCommand
from fsmcore.episode.hand_source import HandSource, HandSourceError, SceneView
from fsmcore.errors import ConfigError
from fsmcore.geometry import Pose
from fsmcore.inputs import MAX_LINE_CHARS
from handover_tasks.participants.leap.calibration import TrackerCalibration
from handover_tasks.participants.leap.protocol import (
    CLIENT_GREETING,
    DEFAULT_URL,
    TrackedFrame,
    TrackedHand,
    parse_message,
)

LOG = logging.getLogger(__name__)
HEALTHY_CONNECTION_S = 5.0
"""A connection that lasted this long (wall s) was a working one: after it drops, retries start afresh."""


@dataclass(frozen=True)
class LiveTiming:
    """How live frames are waited for (wall-clock seconds) and mapped onto simulated time."""

    frame_timeout: float = 0.5
    """Wall time to wait for the next frame before the stream counts as stalled."""
    max_lag: float | None = 0.1
    """Simulated time the episode may trail the newest frame before skipping to it, when that frame is not ahead
    of the wall clock by more than this either (a live tracker, not a recording sent fast); None never skips."""
    pace_when_lost: bool = True
    """Pace the episode to the wall clock while no frames come."""
    connect_timeout: float = 3.0
    reconnect_interval: float = 1.0
    """Wall time before the first retry of a dropped connection; each drop without a frame doubles it ..."""
    reconnect_max: float = 30.0
    """... up to this: a server that only sends what the client refuses is not hammered."""


class Tracking(enum.Enum):
    """What the last tick had to go on."""

    TRACKED = "tracked"
    NO_HAND = "no hand in view"
    STALLED = "no frames from the tracker"
    DISCONNECTED = "the tracker connection is closed"


class _FrameQueue:
    """Frames received by the reader thread, waiting to be used; guarded by one condition.

    Each frame carries its stream's number: a new stream starts on every
    connection and whenever the device clock goes back, and the client
    anchors each stream's clock afresh.
    """

    def __init__(self) -> None:
        self.ready = threading.Condition()
        self.frames: deque[tuple[int, TrackedFrame]] = deque()
        self.connected = False
        self.received = 0
        self.malformed = 0
        self._stream = 0
        self._fresh = True
        self._last = 0

    def put(self, frame: TrackedFrame) -> None:
        with self.ready:
            if self._fresh or frame.timestamp < self._last:
                self._stream += 1
                self._fresh = False
            self._last = frame.timestamp
            self.frames.append((self._stream, frame))
            self.received += 1
            self.ready.notify_all()

    def set_connected(self, connected: bool) -> None:
        with self.ready:
            self.connected = connected
            self._fresh = self._fresh or connected
            self.ready.notify_all()


class LeapHandSource(HandSource):
    """The simulated hand follows the first hand the tracker sees.

    Args:
        url: the tracker's WebSocket (default ``ws://localhost:6437/v6.json``).
        calibration: the tracker's frame in the scene (default: a device on the desk, see ``calibration``).
        timing: waits and mapping of frames onto ticks.
        clock: wall clock (s) for waits and pacing; tests may replace it.
        sleep: sleeps (s) for pacing; tests may replace it.
    """

    name = "leap"

    def __init__(
        self,
        url: str = DEFAULT_URL,
        calibration: TrackerCalibration | None = None,
        timing: LiveTiming | None = None,
        clock: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        try:
            parse_uri(url)
        except (ValueError, WebSocketException) as error:
            raise ConfigError(
                f"the tracker address {url!r} is not a WebSocket URL ({error}); give ws://HOST:PORT/v6.json"
            ) from None
        self.url = url
        self.name = f"leap:{url}"
        self.calibration = calibration or TrackerCalibration()
        self.timing = timing or LiveTiming()
        self._clock = clock
        self._sleep = sleep
        self._queue = _FrameQueue()
        self._stopping = threading.Event()
        self._connection: ClientConnection | None = None
        self._connections = contextlib.ExitStack()
        self._reader: threading.Thread | None = None
        self._offset: float | None = None
        self._anchored = (0.0, 0.0)
        """The simulated and the wall time at which the current stream was anchored."""
        self._stream = 0
        self._current: TrackedFrame | None = None
        self._hand_id: int | None = None
        self._pose = Pose()
        self._closure = 0.0
        self.status = Tracking.TRACKED
        """The first tick waits for the first frame as any tick waits for the next."""
        self._lost_since: tuple[float, float] | None = None
        self.lost: list[dict[str, object]] = []
        self._skipped = 0

    def _connect(self) -> ClientConnection:
        # max_size: a message longer than any frame closes the connection (code 1009) before it is buffered.
        self._connections.close()  # one connection at a time: nothing of a dropped one is kept
        connection = self._connections.enter_context(
            connect(self.url, open_timeout=self.timing.connect_timeout, close_timeout=1.0, max_size=MAX_LINE_CHARS)
        )
        for greeting in CLIENT_GREETING:
            connection.send(json.dumps(greeting))
        return connection

    @override
    def start(self, view: SceneView, rng: np.random.Generator) -> None:
        self.calibration = self.calibration.placed_at(view.rest_pose.position)
        self._pose = view.hand_pose()
        self._closure = 1.0 if view.holding() else 0.0
        try:
            self._connection = self._connect()
        except (OSError, TimeoutError, WebSocketException) as error:
            raise HandSourceError(
                f"cannot connect to the hand tracker at {self.url} ({error or type(error).__name__}); "
                "start the Leap Motion service or the UltraleapTrackingWebSocket bridge, "
                "or give its address with --participant leap:ws://HOST:PORT/v6.json"
            ) from None
        LOG.info("connected to the hand tracker at %s", self.url)
        self._queue.set_connected(True)
        self._reader = threading.Thread(target=self._read, name="leap-reader", daemon=True)
        self._reader.start()

    def _read(self) -> None:
        """The reader thread: queue every frame, reconnect after a drop, until ``stop``."""
        connection = self._connection
        backoff = self.timing.reconnect_interval
        while not self._stopping.is_set():
            if connection is None:
                try:
                    connection = self._connect()
                except (OSError, TimeoutError, WebSocketException):
                    self._stopping.wait(backoff)
                    backoff = min(2.0 * backoff, self.timing.reconnect_max)
                    continue
                self._connection = connection
                self._queue.set_connected(True)
                LOG.info("reconnected to the hand tracker at %s", self.url)
            opened = self._clock()
            try:
                for message in connection:
                    self._receive(message)
            except (ConnectionClosed, OSError, WebSocketException):
                pass
            self._queue.set_connected(False)
            connection = None
            if self._clock() - opened >= HEALTHY_CONNECTION_S:
                backoff = self.timing.reconnect_interval
            else:  # a connection that drops at once (refused messages, a server that hangs up): wait longer each time
                self._stopping.wait(backoff)
                backoff = min(2.0 * backoff, self.timing.reconnect_max)

    def _receive(self, message: str | bytes) -> None:
        """Queue the frame in ``message``; a message that is not one is counted and skipped.

        Any exception is caught here, not only ``ProtocolError``: this runs on the reader thread,
        and a reader that died would leave every later frame unread.
        """
        try:
            frame = parse_message(message)
        except Exception as error:
            if self._queue.malformed == 0:
                LOG.warning("ignoring a malformed message from the hand tracker: %s", error)
            self._queue.malformed += 1
            return
        if frame is not None:
            self._queue.put(frame)

    def _frame_time(self, frame: TrackedFrame) -> float:
        assert self._offset is not None
        return frame.seconds - self._offset

    def _anchor(self, frame: TrackedFrame, now: float) -> None:
        """Map ``frame`` onto simulated time ``now``, and remember the wall time of it."""
        self._offset = frame.seconds - now
        self._anchored = (now, self._clock())

    def _catch_up(self, now: float) -> bool:
        """Skip to the newest frame when the episode trails it by more than ``max_lag`` (lock held).

        Only a frame the wall clock has caught up with counts: one stamped further ahead of the
        wall time since the anchor than ``max_lag`` comes from a stream sent faster than real time.
        """
        frames, lag = self._queue.frames, self.timing.max_lag
        if lag is None or frames[-1][0] != self._stream:
            return False
        newest = self._frame_time(frames[-1][1])
        since_sim, since_wall = self._anchored
        if newest <= now + lag or newest - since_sim > self._clock() - since_wall + lag:
            return False
        self._skipped += len(frames) - 1
        self._current = frames[-1][1]
        self._anchor(self._current, now)
        frames.clear()
        return True

    def _advance(self, now: float) -> Tracking:
        """Use every frame due by ``now``; wait for the one after it unless tracking is already lost.

        A frame used at this tick counts as tracked even when the one after it does not come in time.
        """
        queue = self._queue
        used = False
        waiting = self.status not in (Tracking.STALLED, Tracking.DISCONNECTED)
        deadline = self._clock() + (self.timing.frame_timeout if waiting else 0.0)
        with queue.ready:
            while True:
                if queue.frames:
                    stream, head = queue.frames[0]
                    if self._offset is None or stream != self._stream:
                        self._stream = stream
                        self._anchor(head, now)
                    used = self._catch_up(now) or used
                    frames = queue.frames
                    stale = False
                    while frames and frames[0][0] == self._stream and self._frame_time(frames[0][1]) <= now:
                        previous, self._current = self._current, frames.popleft()[1]
                        # A device clock that stands still (or went back, a new stream) stamps no frame after
                        # now: waiting for one would hold every tick for the whole timeout.
                        stale = stale or (previous is not None and self._current.timestamp <= previous.timestamp)
                        used = True
                    if frames or stale:
                        return Tracking.TRACKED
                if not queue.connected:
                    return Tracking.TRACKED if used else Tracking.DISCONNECTED
                remaining = deadline - self._clock()
                if remaining <= 0.0 or not queue.ready.wait(remaining):
                    return Tracking.TRACKED if used else Tracking.STALLED

    def _hand(self) -> TrackedHand | None:
        if self._current is None or not self._current.hands:
            return None
        hands = self._current.hands
        hand = next((hand for hand in hands if hand.hand_id == self._hand_id), hands[0])
        self._hand_id = hand.hand_id
        return hand

    def _note(self, now: float, status: Tracking) -> None:
        """Log the changes between tracked and lost, and keep the lost intervals for the report."""
        if status is Tracking.TRACKED and self._lost_since is not None:
            LOG.warning("hand tracking back at t=%.3f s", now)
            self.lost[-1]["to_s"] = round(now, 6)
            self._lost_since = None
        elif status is not Tracking.TRACKED and self._lost_since is None:
            LOG.warning("hand tracking lost at t=%.3f s: %s; the hand holds still", now, status.value)
            self.lost.append({"from_s": round(now, 6), "to_s": None, "why": status.value})
            self._lost_since = (now, self._clock())
        self.status = status

    def _pace(self, now: float) -> None:
        """While no frames come, let simulated time pass no faster than the wall clock."""
        if not self.timing.pace_when_lost or self._lost_since is None:
            return
        since_sim, since_wall = self._lost_since
        ahead = (now - since_sim) - (self._clock() - since_wall)
        if ahead > 0.0:
            self._sleep(ahead)

    @override
    def command(self, view: SceneView) -> HandCommand:
        now = view.time
        status = self._advance(now)
        hand = self._hand() if status is Tracking.TRACKED else None
        if status is Tracking.TRACKED and hand is None:
            status = Tracking.NO_HAND
        self._note(now, status)
        if hand is not None:
            self._pose = self.calibration.hand_pose(hand)
            self._closure = hand.grab_strength
        elif status in (Tracking.STALLED, Tracking.DISCONNECTED):
            self._offset = None
            self._pace(now)
        return HandCommand(now, self._pose, self._closure)

    @override
    def stop(self) -> None:
        self._stopping.set()
        if self._connection is not None:
            self._connection.close()
        if self._reader is not None:
            self._reader.join(timeout=5.0)
        self._connections.close()

    @override
    def report(self) -> dict[str, object]:
        return {
            "tracker": {
                "url": self.url,
                "frames_received": self._queue.received,
                "malformed_messages": self._queue.malformed,
                "frames_skipped_to_keep_up": self._skipped,
                "lost": self.lost,
            }
        }
