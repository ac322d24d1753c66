"""Animations: Result.animate() and `iavoid run ... --animate`."""

from __future__ import annotations

import pathlib
import shutil

import numpy as np
import pytest

import iavoid
from iavoid.cli import main

pytest.importorskip("matplotlib", reason="animations need the sim extra")
Image = pytest.importorskip("PIL.Image", reason="GIFs are written by Pillow (with matplotlib)")


def test_result_animate_writes_a_gif(tmp_path: pathlib.Path) -> None:
    r = iavoid.run("four_agent", "orca", sensing="representative", seed=1, steps=12)
    out = r.animate(tmp_path / "run.gif", boxes=True, every=2)
    with Image.open(out) as gif:
        frames = getattr(gif, "n_frames", 1)
        first = np.asarray(gif.convert("RGB"))
    assert frames == len(range(0, r.steps + 1, 2))
    assert first.std() > 0


def test_animate_rejects_bad_input(tmp_path: pathlib.Path) -> None:
    r = iavoid.run("direct2d", "orca", steps=3)
    with pytest.raises(ValueError, match=".gif or .mp4"):
        r.animate(tmp_path / "x.avi")
    with pytest.raises(ValueError, match="run must be"):
        r.animate(tmp_path / "x.gif", run=3)
    unrecorded = iavoid.run("direct2d", "orca", steps=3, record=False)
    with pytest.raises(ValueError, match="record=True"):
        unrecorded.animate(tmp_path / "x.gif")
    if shutil.which("ffmpeg") is None:
        with pytest.raises(ValueError, match="ffmpeg"):
            r.animate(tmp_path / "x.mp4")


def test_cli_animate(tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "cli.gif"
    assert main(["run", "direct2d", "--method", "ia", "--steps", "6", "--animate", str(out)]) == 0
    assert "animation written" in capsys.readouterr().out
    with Image.open(out) as gif:
        assert getattr(gif, "n_frames", 1) == 7
    with pytest.raises((ValueError, SystemExit)):
        main(["run", "direct2d", "--steps", "2", "--animate", str(tmp_path / "x.png")])
