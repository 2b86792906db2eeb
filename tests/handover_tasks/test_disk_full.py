"""A full disk while a video or the impedance report is written: one line, exit 2, nothing that looks finished."""

from __future__ import annotations

import errno
import os
from pathlib import Path
from typing import Any

import pytest
from PIL import Image

from handover_tasks.cli import main
from handover_tasks.viewing import video

FULL = OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def _one_line(capsys: pytest.CaptureFixture[str], option: str) -> None:
    error = capsys.readouterr().err.strip().splitlines()
    assert len(error) == 1, error
    assert option in error[0]
    assert "No space left on device" in error[0]
    assert "Traceback" not in error[0]


def _fills_the_disk(monkeypatch: pytest.MonkeyPatch, kind: str) -> None:
    """Pillow's save of ``kind`` writes a few bytes of its file, then finds the disk full."""
    save = Image.Image.save

    def full_save(self: Image.Image, fp: Any, format: str | None = None, **options: Any) -> None:
        if format != kind:
            save(self, fp, format, **options)
            return
        Path(fp).write_bytes(b"GIF89a")
        raise FULL

    monkeypatch.setattr(Image.Image, "save", full_save)


def test_a_full_disk_while_the_video_is_written_is_one_line_and_leaves_no_video(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    gif, out = tmp_path / "run.gif", tmp_path / "run"
    gif.write_bytes(b"an earlier run's video")
    _fills_the_disk(monkeypatch, "GIF")
    assert main(["run", "--quiet", "--video", str(gif), "--video-speed", "8", "--out", str(out)]) == 2
    _one_line(capsys, f"--video {gif}")
    assert sorted(path.name for path in tmp_path.iterdir()) == [".run.lock", "run.incomplete"]
    assert not (out / "summary.json").exists()


def test_a_full_disk_while_frames_are_spooled_ends_the_run_in_one_line(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spooled: list[int] = []
    append = video._FrameSpool.append

    def filling(self: Any, image: Image.Image) -> None:
        if len(spooled) == 20:
            raise FULL
        spooled.append(1)
        append(self, image)

    monkeypatch.setattr(video._FrameSpool, "append", filling)
    gif, out = tmp_path / "run.gif", tmp_path / "run"
    assert main(["run", "--quiet", "--video", str(gif), "--video-speed", "8", "--out", str(out)]) == 2
    _one_line(capsys, f"--video {gif}")
    assert len(spooled) == 20
    assert not gif.exists()
    assert not (out / "summary.json").exists()


@pytest.mark.parametrize("failing", ["series", "summary"])
def test_a_full_disk_while_the_impedance_report_is_written_is_one_line_and_no_finished_report(
    failing: str, monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "validation.json").write_text("{}\n")  # an earlier report's
    if failing == "series":

        def savetxt(path: Path, *_: object, **__: object) -> None:
            Path(path).write_text("time,")
            raise FULL

        monkeypatch.setattr("handover_tasks.impedance_report.np.savetxt", savetxt)
    else:
        write_text = Path.write_text

        def full_text(self: Path, text: str, *args: Any, **kwargs: Any) -> int:
            if self.name.startswith("validation.json"):
                write_text(self, text[:10])
                raise FULL
            return write_text(self, text, *args, **kwargs)

        monkeypatch.setattr(Path, "write_text", full_text)
    code = main(["validate-impedance", "--behavior", "rigid", "--duration", "2.5", "--out", str(tmp_path)])
    assert code == 2
    _one_line(capsys, "--out")
    assert not any(path.name.startswith("validation.json") for path in tmp_path.iterdir())


def test_a_full_disk_while_the_campaign_tally_is_written_is_one_error_and_leaves_no_stale_tally(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    from handover_tasks.outputs import OutputError
    from handover_tasks.sweeps import campaign

    earlier = tmp_path / campaign.CAMPAIGN_JSON
    earlier.write_text('{"episodes": 1, "runs": []}\n', encoding="utf-8")
    write_text = Path.write_text

    def full(self: Path, data: str, **options: Any) -> int:
        write_text(self, data[:10], **options)
        raise FULL

    monkeypatch.setattr(Path, "write_text", full)
    with pytest.raises(OutputError) as raised:
        campaign.write(tmp_path, campaign.summarise([], []))
    message = str(raised.value)
    assert "\n" not in message
    assert campaign.CAMPAIGN_JSON in message
    assert "No space left on device" in message
    assert list(tmp_path.iterdir()) == []  # neither the earlier tally nor a cut-short one
