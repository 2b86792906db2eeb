"""SIGINT (Ctrl-C) during a run: the episode ends as ``aborted`` at the next tick, and its outputs are written.

``Interruption`` is a context manager that, while entered, turns SIGINT into a
flag instead of a ``KeyboardInterrupt`` (which would escape from anywhere,
mid-file, as a traceback), and a ``Monitor`` that aborts the episode at the
first tick after the flag is set, with the reason ``interrupted (SIGINT)``. The
run then ends as every aborted run does: judged, its files written whole, and
the command exits with ``EXIT_INTERRUPTED`` (130, the shell's code for SIGINT).
"""

from __future__ import annotations

import signal
import threading
from types import FrameType

from fsmcore.machine.context import Episode

EXIT_INTERRUPTED = 130
"""The exit code of a command stopped by SIGINT (128 + the signal's number, as shells report it)."""


class Interruption:
    """While entered, SIGINT sets ``interrupted``; as a monitor, it aborts the episode once it is set."""

    name = "interrupted"

    def __init__(self) -> None:
        self.interrupted = False
        self._previous: object = None

    def _handle(self, _signal: int, _frame: FrameType | None) -> None:
        self.interrupted = True

    def check(self, episode: Episode) -> str | None:
        """``(SIGINT)`` once the signal has arrived: the runner aborts with ``interrupted: (SIGINT)``."""
        del episode  # the signal, not the episode, decides
        return "by SIGINT (Ctrl-C); the run's files are written as an aborted run" if self.interrupted else None

    def __enter__(self) -> Interruption:
        # Only the main thread receives signals; a run in another thread (a test, a server) keeps Python's default.
        if threading.current_thread() is threading.main_thread():
            self._previous = signal.signal(signal.SIGINT, self._handle)
        return self

    def __exit__(self, *_: object) -> None:
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)  # type: ignore[arg-type]
            self._previous = None
