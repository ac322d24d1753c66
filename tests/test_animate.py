"""Animations: Result.animate() and `iavoid run ... --animate`."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

import iavoid
from iavoid import animate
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
    for call, argument in [
        (lambda: r.animate(tmp_path / "x.avi"), "path"),
        (lambda: r.animate(tmp_path / "x.gif", run=3), "run"),
        (lambda: r.animate(tmp_path / "x.gif", every=0), "every"),
        (lambda: r.animate(tmp_path / "x.gif", fps=0), "fps"),
        (lambda: iavoid.run("direct2d", "orca", steps=3, record=False).animate(tmp_path / "x.gif"),
         "result"),
    ]:  # fmt: skip
        with pytest.raises(iavoid.InvalidArgumentError) as e:
            call()
        assert e.value.argument == argument
    if animate._ffmpeg() is None:
        with pytest.raises(iavoid.InvalidArgumentError, match="ffmpeg"):
            r.animate(tmp_path / "x.mp4")


@pytest.mark.skipif(animate._ffmpeg() is None, reason="no ffmpeg (PATH or imageio-ffmpeg)")
def test_result_animate_writes_an_mp4(tmp_path: pathlib.Path) -> None:
    r = iavoid.run("direct2d", "ia", sensing="representative", seed=0, steps=10)
    out = r.animate(tmp_path / "run.mp4", boxes=True)
    head = out.read_bytes()[:12]
    assert head[4:8] == b"ftyp" and out.stat().st_size > 1000


def test_cli_animate(tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "cli.gif"
    assert main(["run", "direct2d", "--method", "ia", "--steps", "6", "--animate", str(out)]) == 0
    assert "animation written" in capsys.readouterr().out
    with Image.open(out) as gif:
        assert getattr(gif, "n_frames", 1) == 7
    with pytest.raises((ValueError, SystemExit)):
        main(["run", "direct2d", "--steps", "2", "--animate", str(tmp_path / "x.png")])
