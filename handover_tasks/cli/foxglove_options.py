"""The options of ``handover run`` that log for robotics tools: ``--mcap`` and ``--live-foxglove``."""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path

from fsmcore.episode.runner import TickObserver
from handover_tasks.arguments import InputError, number_in, output_file, port
from handover_tasks.logs import DEFAULT_PORT, FoxgloveRecorder, LiveServerError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--mcap``, ``--live-foxglove`` and ``--live-speed`` to ``parser``."""
    parser.add_argument(
        "--mcap", type=output_file, metavar="FILE", help="log the run as FILE.mcap for Foxglove and PlotJuggler"
    )
    parser.add_argument(
        "--live-foxglove",
        type=port,
        nargs="?",
        const=DEFAULT_PORT,
        metavar="PORT",
        help=f"serve the run live to Foxglove on ws://127.0.0.1:PORT (default {DEFAULT_PORT}), paced in real time",
    )
    parser.add_argument(
        "--live-speed",
        type=number_in(0.0, 1000.0),
        default=1.0,
        help="simulated seconds per wall second live (default 1)",
    )


def observers(arguments: argparse.Namespace, stack: contextlib.ExitStack) -> list[TickObserver]:
    """The recorder the options ask for, entered into ``stack`` (which finishes the file and stops the server).

    Raises:
        InputError: for a log file not named ``.mcap``, or a port that cannot be served.
    """
    mcap: Path | None = arguments.mcap
    if mcap is None and arguments.live_foxglove is None:
        return []
    if mcap is not None and mcap.suffix != ".mcap":
        raise InputError(f"--mcap {mcap}: name the log FILE.mcap")
    try:
        recorder = FoxgloveRecorder(mcap, arguments.live_foxglove, arguments.live_speed)
    except LiveServerError as error:
        raise InputError(f"--live-foxglove: {error}") from None
    if recorder.server is not None and not arguments.quiet:
        print(f"serving the run live to Foxglove on ws://127.0.0.1:{recorder.server.port}", flush=True)
    return [stack.enter_context(recorder)]
