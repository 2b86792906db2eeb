"""Record an episode as an animated GIF or WebP, an MP4, or a strip of its key frames.

Frames are rendered offscreen through ``fsmcore.engine.view`` (on the CPU where no
GPU is) and captioned with the simulated time and the state. The file kind
follows the suffix:

* ``.gif`` / ``.webp``: an animation, one frame every ``speed / fps`` simulated
  seconds, played at ``fps`` (Pillow writes both);
* ``.mp4``: the same as H.264 video, through ``imageio-ffmpeg`` (the optional
  ``mp4`` extra, which ships its own ffmpeg);
* ``.png``: a strip of stills, one at the entry of each state (the terminal's
  is the end), four to a row: the docs' figures.
"""

from __future__ import annotations

import importlib
import importlib.util
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from fsmcore.checks import require_positive_finite
from fsmcore.engine.view import Camera, FrameRenderer, Pixels, frame_renderer
from fsmcore.errors import HandoverError
from fsmcore.machine.context import Episode
from handover_tasks.viewing.camera import scene_camera

VIDEO_SUFFIXES = (".gif", ".webp", ".mp4", ".png")
STRIP_COLUMNS = 4
_CAPTION_HEIGHT = 22


class VideoError(HandoverError, ValueError):
    """A video that cannot be written as asked; the message says what would work."""


def check_video_path(path: Path) -> None:
    """Refuse a suffix no writer handles, and MP4 without its extra.

    Raises:
        VideoError: naming the suffix or the missing package.
    """
    suffix = path.suffix.lower()
    if suffix not in VIDEO_SUFFIXES:
        raise VideoError(f"unknown video format {path.suffix or path.name!r}; use one of {', '.join(VIDEO_SUFFIXES)}")
    if suffix == ".mp4" and importlib.util.find_spec("imageio_ffmpeg") is None:
        raise VideoError("MP4 needs imageio-ffmpeg: pip install 'space-handover[mp4]' (or write a .gif)")


def _caption(frame: Pixels, text: str, font: ImageFont.ImageFont | ImageFont.FreeTypeFont) -> Image.Image:
    image = Image.fromarray(frame)
    draw = ImageDraw.Draw(image)
    draw.rectangle((0, image.height - _CAPTION_HEIGHT, image.width, image.height), fill=(16, 18, 24))
    draw.text((8, image.height - _CAPTION_HEIGHT + 3), text, fill=(235, 235, 235), font=font)
    return image


def _strip(images: list[Image.Image]) -> Image.Image:
    columns = min(STRIP_COLUMNS, len(images))
    rows = -(-len(images) // columns)
    width, height = images[0].size
    sheet = Image.new("RGB", (columns * width, rows * height), (16, 18, 24))
    for index, image in enumerate(images):
        sheet.paste(image, ((index % columns) * width, (index // columns) * height))
    return sheet


class VideoRecorder:
    """Renders frames of an episode while it runs and writes them on ``close``.

    Args:
        path: the file; its suffix picks the kind (see the module's docstring).
        fps: frames per second of the animation.
        speed: simulated seconds per second of animation (2 plays the episode twice as fast).
        size: width and height of each frame (pixels).
        camera: where the frames are seen from (default: ``scene_camera`` of the world's robots).
    """

    def __init__(
        self,
        path: Path,
        *,
        fps: float = 10.0,
        speed: float = 1.0,
        size: tuple[int, int] = (640, 360),
        camera: Camera | None = None,
    ) -> None:
        check_video_path(path)
        require_positive_finite(fps, "fps", error=VideoError)
        require_positive_finite(speed, "speed", error=VideoError)
        self.path = path
        self.fps = fps
        self.interval = speed / fps
        self.size = size
        self.camera = camera
        self.frames: list[Image.Image] = []
        self._renderer: FrameRenderer | None = None
        self._next = 0.0
        self._state = ""
        self._font = ImageFont.load_default(size=14)

    @property
    def strip(self) -> bool:
        """The file is a strip of stills rather than an animation."""
        return self.path.suffix.lower() == ".png"

    def on_tick(self, episode: Episode) -> None:
        """Render a frame when one is due: at the animation's rate, or at a state's entry for a strip."""
        if self._renderer is None:
            self._renderer = frame_renderer(
                episode.world, *self.size, self.camera or scene_camera(len(episode.world.partners))
            )
        # The last state entered by any robot's machine: a partner robot's too (``World.partners``).
        state = episode.log.timeline[-1].path if episode.log.timeline else episode.state
        entered = state != self._state
        self._state = state
        if not (entered if self.strip else episode.now + 1e-9 >= self._next):
            return
        world = episode.world
        robots = (world.robot, *(partner.robot for partner in world.partners))
        signal = "  ·  flashlight on" if any(robot.signal_level() > 0.0 for robot in robots) else ""
        text = f"t = {episode.now:6.2f} s   {state}{signal}"
        self.frames.append(_caption(self._renderer.render(), text, self._font))
        self._next += self.interval

    def close(self) -> None:
        """Write the file (nothing when no tick was seen) and release the renderer."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if not self.frames:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        suffix = self.path.suffix.lower()
        if suffix == ".png":
            _strip(self.frames).save(self.path)
        elif suffix == ".mp4":
            self._write_mp4()
        else:
            duration = round(1000.0 / self.fps)
            first, *rest = self.frames
            first.save(self.path, save_all=True, append_images=rest, duration=duration, loop=0)

    def _write_mp4(self) -> None:
        ffmpeg: Any = importlib.import_module("imageio_ffmpeg")
        writer = ffmpeg.write_frames(str(self.path), self.size, fps=self.fps, macro_block_size=8, quality=7)
        writer.send(None)
        for image in self.frames:
            writer.send(np.ascontiguousarray(np.asarray(image.convert("RGB"))))
        writer.close()
