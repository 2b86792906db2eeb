"""The options of ``handover run`` that show the scene: ``--view`` and ``--video``."""

from __future__ import annotations

import argparse
import contextlib

from fsmcore.engine.view import display_available
from fsmcore.episode.runner import TickObserver
from handover_tasks.arguments import InputError, number_in, output_file
from handover_tasks.viewing import VIDEO_SUFFIXES, LiveWindow, VideoRecorder


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--view``, ``--video`` and ``--video-speed`` to ``parser``."""
    parser.add_argument(
        "--view", action="store_true", help="watch the episode in the engine's interactive viewer, in real time"
    )
    parser.add_argument(
        "--video", type=output_file, help=f"save the episode: {', '.join(VIDEO_SUFFIXES)} (.png: a strip of key frames)"
    )
    parser.add_argument(
        "--video-speed",
        type=number_in(0.01, 1000.0, from_low=True),
        default=1.0,
        help="simulated seconds per video second (default 1)",
    )


def observers(arguments: argparse.Namespace, stack: contextlib.ExitStack) -> list[TickObserver]:
    """The observers the options ask for, entered into ``stack`` (which writes and closes them).

    Raises:
        InputError: for ``--view`` without a display.
        VideoError: for a video format that cannot be written.
    """
    chosen: list[TickObserver] = []
    if arguments.view:
        if not display_available():
            raise InputError("--view needs a display and DISPLAY is not set; save the episode with --video FILE")
        chosen.append(stack.enter_context(contextlib.closing(LiveWindow())))
    if arguments.video is not None:
        video = VideoRecorder(arguments.video, speed=arguments.video_speed)
        chosen.append(stack.enter_context(contextlib.closing(video)))
    return chosen
