"""Seeing the scene: offscreen frames on the CPU, videos of an episode, the live window's pacing."""

from __future__ import annotations

import functools
from contextlib import closing
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from fsmcore.registry import make_world
from fsmcore.scene import SceneSpec
from fsmcore.view import Camera, LiveView, ViewUnavailableError, frame_renderer
from handover_tasks.cli import main
from handover_tasks.session import HandoverRun, run_handover
from handover_tasks.tasks import TASKS
from handover_tasks.viewing import LiveWindow, VideoRecorder, scene_camera
from tests.doubles import ScriptedWorld

ORANGE = np.array([242, 140, 25])
SKIN = np.array([237, 194, 158])


def share_near(image: np.ndarray, colour: np.ndarray, tolerance: float = 60.0) -> float:
    """Share of pixels within ``tolerance`` of ``colour`` (allowing for shading: compared by direction and level)."""
    pixels = image.reshape(-1, 3).astype(float)
    scale = np.clip(pixels.sum(axis=1, keepdims=True) / colour.sum(), 0.3, 1.5)
    return float(np.mean(np.linalg.norm(pixels - scale * colour, axis=1) < tolerance))


@functools.cache
def first_frames() -> tuple[np.ndarray, np.ndarray]:
    """The robot-to-human scene at the start from the default camera, flashlight off then on."""
    spec = SceneSpec()
    world = make_world("mujoco", spec.with_layout(TASKS["robot-to-human"].layout(spec.object)))
    renderer = frame_renderer(world, 320, 180, scene_camera())
    off = renderer.render()
    world.robot.set_signal(1.0)
    on = renderer.render()
    renderer.close()
    world.close()
    return off, on


def test_a_frame_shows_the_robot_the_object_and_the_hand() -> None:
    off, _ = first_frames()
    assert off.shape == (180, 320, 3)
    assert off.dtype == np.uint8
    assert share_near(off, ORANGE, 40.0) > 0.002, "the object is not in view"
    assert share_near(off, SKIN, 30.0) > 0.001, "the hand is not in view"
    assert float(np.mean(off.min(axis=2) > 170)) > 0.015, "the robot's light body is not in view"


def test_the_flashlight_shows_as_a_small_bright_yellow_spot() -> None:
    off, on = first_frames()
    changed = np.abs(on.astype(int) - off.astype(int)).sum(axis=2) > 60
    assert 5 < changed.sum() < 0.01 * changed.size
    lit = on[changed].astype(float).mean(axis=0)
    assert lit[0] > 200
    assert lit[1] > 200
    assert lit[2] < 120


def test_a_world_without_the_capability_says_which_backend_cannot_render() -> None:
    with pytest.raises(ViewUnavailableError, match="the ScriptedWorld backend cannot render frames"):
        frame_renderer(ScriptedWorld(), 64, 64, scene_camera())


def test_an_episode_is_saved_as_an_animation_a_video_and_a_strip(tmp_path: Path) -> None:
    gif, mp4, strip = tmp_path / "run.gif", tmp_path / "run.mp4", tmp_path / "run.png"
    with (
        closing(VideoRecorder(gif, speed=8.0, size=(160, 96))) as animation,
        closing(VideoRecorder(mp4, speed=20.0, size=(160, 96))) as video,
        closing(VideoRecorder(strip, size=(160, 96))) as stills,
    ):
        result = run_handover(HandoverRun(task="human-to-robot"), observers=[animation, video, stills])
    frames = int(result.sim_time / 0.8) + 1
    with Image.open(gif) as written:
        assert written.size == (160, 96)
        assert getattr(written, "n_frames", 1) == pytest.approx(frames, abs=1)
        assert written.info["duration"] == 100
    import imageio_ffmpeg

    assert imageio_ffmpeg.count_frames_and_secs(str(mp4))[0] == pytest.approx(result.sim_time / 2.0, abs=1)
    panels = len(result.trace.timeline)
    with Image.open(strip) as written:
        assert written.size == (4 * 160, -(-panels // 4) * 96)


@pytest.mark.parametrize(("suffix", "message"), [(".avi", "unknown video format '.avi'; use one of .gif")])
def test_a_video_format_nobody_writes_is_one_line_and_exit_two(
    suffix: str, message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["run", "--video", str(tmp_path / f"run{suffix}"), "--out", str(tmp_path)]) == 2
    error = capsys.readouterr().err.strip().splitlines()
    assert len(error) == 1
    assert message in error[0]
    assert not (tmp_path / "summary.json").exists()


def test_view_without_a_display_says_so_in_one_line(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    assert main(["run", "--view", "--out", str(tmp_path)]) == 2
    assert capsys.readouterr().err.strip().splitlines() == [
        "handover run: error: --view needs a display and DISPLAY is not set; save the episode with --video FILE"
    ]


class RecordingView(LiveView):
    def __init__(self, open_for: int) -> None:
        self.syncs = 0
        self.open_for = open_for
        self.closed = False

    def sync(self) -> None:
        self.syncs += 1

    def is_running(self) -> bool:
        return self.syncs < self.open_for

    def close(self) -> None:
        self.closed = True


class ViewableWorld(ScriptedWorld):
    def __init__(self, view: RecordingView) -> None:
        super().__init__()
        self.view = view

    def frame_renderer(self, width: int, height: int, camera: Camera) -> object:
        raise AssertionError("not used")

    def live_view(self, camera: Camera) -> LiveView:
        return self.view


def test_the_live_window_paces_the_episode_to_the_wall_clock_and_lets_it_go_on_when_closed() -> None:
    view = RecordingView(open_for=50)
    world = ViewableWorld(view)
    wall = [100.0]
    slept: list[float] = []

    def sleep(seconds: float) -> None:
        slept.append(seconds)
        wall[0] += seconds

    class Tick:
        def __init__(self) -> None:
            self.world = world
            self.now = 0.0

    tick = Tick()
    with closing(LiveWindow(clock=lambda: wall[0], sleep=sleep)) as window:
        for index in range(80):
            tick.now = index / 62.5
            window.on_tick(tick)  # type: ignore[arg-type]
    assert view.syncs == 50
    assert view.closed
    assert sum(slept) == pytest.approx(49 / 62.5)
