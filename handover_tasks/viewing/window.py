"""The interactive window for the person in the loop, paced to the wall clock."""

from __future__ import annotations

import logging
import time
from collections.abc import Callable

from fsmcore.engine.view import Camera, LiveView, live_view
from fsmcore.machine.context import Episode
from handover_tasks.viewing.camera import scene_camera

LOG = logging.getLogger(__name__)


class LiveWindow:
    """Shows the episode in the backend's interactive viewer, one sync per control tick.

    The simulation runs many times faster than real time; a person watching
    needs it at their pace, so each tick waits until the wall clock has caught
    up with simulated time (a live tracker paces the episode the same way).
    Closing the window lets the episode run on without it.

    Args:
        camera: where the view starts from (default: ``scene_camera`` of the world's robots); the person can turn it.
        realtime: pace the episode to the wall clock.
        clock: wall clock (s), replaceable in tests.
        sleep: sleeps (s), replaceable in tests.
    """

    def __init__(
        self,
        camera: Camera | None = None,
        *,
        realtime: bool = True,
        clock: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        self.camera = camera
        self.realtime = realtime
        self._clock = clock
        self._sleep = sleep
        self._view: LiveView | None = None
        self._started: tuple[float, float] | None = None
        self._open = True

    def on_tick(self, episode: Episode) -> None:
        """Open the window at the first tick, then show every tick at its time.

        Raises:
            ViewUnavailableError: when the window cannot be opened.
        """
        if not self._open:
            return
        if self._view is None:
            self._view = live_view(episode.world, self.camera or scene_camera(len(episode.world.partners)))
            self._started = (episode.now, self._clock())
        if not self._view.is_running():
            LOG.warning("the viewer was closed at t=%.3f s; the episode goes on without it", episode.now)
            self._open = False
            return
        self._view.sync()
        if self.realtime and self._started is not None:
            ahead = (episode.now - self._started[0]) - (self._clock() - self._started[1])
            if ahead > 0.0:
                self._sleep(ahead)

    def close(self) -> None:
        """Close the window if it is open."""
        if self._view is not None:
            self._view.close()
            self._view = None
