"""The `iavoid` command: run, scenarios, demo."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Any, Dict, List

import pytest

import iavoid
from iavoid.cli import main


def test_scenarios_lists_every_scenario(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out
    for name in (
        "direct2d",
        "four_agent",
        "ten_agent",
        "concentric:N",
        "overlap3d",
        "direct3d",
        "three_agent3d",
        "sphere:N",
        "rvo_circle",
        "rvo_sphere",
    ):
        assert name in out
    assert "Table 6.3" in out


def test_run_prints_metrics_and_writes_a_plot(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    png = tmp_path / "out.png"
    csv = tmp_path / "runs.csv"
    code = main(
        [
            "run",
            "direct2d",
            "--method",
            "ia",
            "--sensing",
            "representative",
            "--seed",
            "3",
            "--plot",
            str(png),
            "--csv",
            str(csv),
        ]
    )
    assert code == 0
    out = capsys.readouterr().out
    assert "collisions (agents)" in out and "min separation (m)" in out and "seed 3" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    assert csv.read_text().splitlines()[0].startswith("scenario,method,sensing,run,seed")


def test_run_3d_plot_and_options(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    png = tmp_path / "o3.png"
    code = main(
        [
            "run",
            "three_agent3d",
            "--method",
            "vo",
            "--runs",
            "2",
            "--steps",
            "40",
            "--plot",
            str(png),
            "--plot-run",
            "1",
            "--turn-rate",
            "0.5",
            "--sigma-range",
            "0.2",
            "--velocity-model",
            "differenced",
            "--keep-idle",
        ]
    )
    assert code == 0 and png.exists()
    out = capsys.readouterr().out
    assert "2 runs" in out and "mean" in out


def test_run_param_and_errors(capsys: pytest.CaptureFixture[str]) -> None:
    assert (
        main(["run", "direct2d", "--method", "orca", "--steps", "10", "--param", "time_horizon=5"])
        == 0
    )
    with pytest.raises(SystemExit) as info:
        main(["run", "nowhere"])
    assert info.value.code == 2
    assert "unknown scenario" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["run", "direct2d", "--param", "novalue"])


def test_run_preset_and_guidance(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    seen: List[Dict[str, Any]] = []
    real_run = iavoid.run

    def spy(*args: Any, **kwargs: Any) -> Any:
        seen.append(kwargs)
        return real_run(*args, **kwargs)

    monkeypatch.setattr(iavoid, "run", spy)
    argv = ["run", "four_agent", "--steps", "5", "--preset", "robust"]
    assert main(argv + ["--param", "safety_factor=3"]) == 0
    expected = dict(iavoid.IA_ROBUST, safety_factor=3.0)
    assert seen[-1]["params"] == expected and seen[-1]["guidance"] == "fit_turn"
    assert main(argv + ["--guidance", "direct"]) == 0
    assert seen[-1]["params"] == dict(iavoid.IA_ROBUST) and seen[-1]["guidance"] == "direct"
    assert main(["run", "direct2d", "--steps", "5", "--guidance", "fit_turn"]) == 0
    assert seen[-1]["params"] == {} and seen[-1]["guidance"] == "fit_turn"
    capsys.readouterr()
    with pytest.raises(SystemExit) as info:
        main(["run", "direct2d", "--method", "orca", "--preset", "robust"])
    assert info.value.code == 2
    assert "--preset robust is for --method ia" in capsys.readouterr().err
    with pytest.raises(SystemExit) as info:
        main(["run", "direct2d", "--preset", "nonesuch"])
    assert info.value.code == 2


def test_demo_prints_every_method_side_by_side(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "--runs", "2"]) == 0
    out = capsys.readouterr().out
    header = [line for line in out.splitlines() if line.startswith("mean over")][0]
    assert header.split()[-6:] == ["vo", "rvo", "hrvo", "orca", "vs", "ia"]
    assert "collisions (agents)" in out


def test_python_dash_m() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "iavoid", "scenarios"], capture_output=True, text=True, check=True
    )
    assert "direct2d" in out.stdout


# --- issue 18: outputs checked before any work -------------------------------------------


def _no_simulation(monkeypatch: pytest.MonkeyPatch) -> None:
    def boom(*a: Any, **k: Any) -> None:
        raise AssertionError("the simulation ran before the outputs were checked")

    monkeypatch.setattr(iavoid, "run", boom)


@pytest.mark.parametrize(
    "flags, message",
    [
        (["--plot", "{d}/x.png", "--csv", "{d}/x.png"], "--csv and --plot name the same file"),
        (["--csv", "{d}/no/such/dir/x.csv"], "--csv {d}/no/such/dir/x.csv: no folder"),
        (["--plot", "{d}/no/x.png"], "--plot {d}/no/x.png: no folder"),
        (["--csv", "{d}"], "is a folder, not a file"),
        (["--plot", "{d}/x.nope"], "unknown figure format '.nope'"),
        (["--animate", "{d}/a.gif", "--plot", "{d}/a.gif"], "--animate and --plot name the same"),
    ],
)
def test_run_outputs_are_checked_before_the_simulation(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    flags: List[str],
    message: str,
) -> None:
    pytest.importorskip("matplotlib")
    _no_simulation(monkeypatch)
    args = ["run", "direct2d", "--method", "orca", *[f.format(d=tmp_path) for f in flags]]
    with pytest.raises(SystemExit) as e:
        main(args)
    assert e.value.code == 2
    assert message.format(d=tmp_path) in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("command", [["run", "direct2d"], ["mc", "direct2d", "--out", "{d}/o"]])
def test_a_seed_out_of_range_is_a_clear_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], command: List[str]
) -> None:
    args = [c.format(d=tmp_path) for c in command] + ["--seed", str(2**63)]
    with pytest.raises(SystemExit) as e:
        main(args)
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "seed must be an integer in [0, 2**63), got 9223372036854775808" in err
    assert "Traceback" not in err and not (tmp_path / "o").exists()
