"""The `iavoid` command line.

``iavoid run SCENARIO --method ia --sensing representative --seed 3 --plot out.png``
simulates and prints the metrics (``--preset thesis`` flies IA exactly as the thesis has it,
``iavoid.presets``); ``iavoid scenarios`` lists the scenarios;
``iavoid demo`` runs the 2D direct collision with every method under representative
sensing and prints them side by side; ``iavoid mc`` runs Monte-Carlo experiments
(:mod:`iavoid.montecarlo`) and ``iavoid reproduce`` the thesis's tables
(:mod:`iavoid.report`). Every command's arguments are parsed here, and only here.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Dict, List, Optional

import numpy as np

import iavoid
from iavoid import montecarlo as _montecarlo
from iavoid import plots as _plots
from iavoid import presets as _presets
from iavoid import report as _report
from iavoid import scenarios as _scenarios
from iavoid.agents import GUIDANCE
from iavoid.metrics import METRICS
from iavoid.sensors import VELOCITY_MODELS
from iavoid.simulate import Result
from iavoid.solvers import METHODS

#: Metric labels for the printed tables.
LABELS = {
    "collisions": "collisions (agents)",
    "collision_pairs": "collision pairs",
    "min_separation": "min separation (m)",
    "max_separation": "max separation (m)",
    "waypoints": "waypoints reached",
    "agents_done": "agents done",
    "time_to_goal": "time to goal (s)",
    "path_ratio": "path length ratio",
    "deadlocked": "deadlocked agents",
    "solver_ms_mean": "solver ms/agent mean",
    "solver_ms_min": "solver ms/agent min",
    "solver_ms_max": "solver ms/agent max",
    "threats": "threats (agent-steps)",
    "threats_skipped": "threats skipped",
    "region_empty": "empty regions",
}


def _fmt(x: float) -> str:
    if math.isnan(x):
        return "-"
    if x == int(x) and abs(x) < 1e9:
        return str(int(x))
    if abs(x) < 0.01:
        return f"{x:.2e}"
    return f"{x:.4f}"


def format_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A plain text table, first column left-aligned, the others right-aligned.

    >>> print(format_table(["a", "b"], [["x", "1"], ["yy", "22"]]))
    a    b
    --  --
    x    1
    yy  22
    """
    widths = [max(len(str(r[c])) for r in [header, *rows]) for c in range(len(header))]

    def line(r: Sequence[str]) -> str:
        cells = [str(r[0]).ljust(widths[0])] + [str(v).rjust(w) for v, w in zip(r[1:], widths[1:])]
        return "  ".join(cells).rstrip()

    return "\n".join([line(header), line(["-" * w for w in widths]), *[line(r) for r in rows]])


def metrics_table(result: Result) -> str:
    """Per-metric values of one run, or mean / min / max over several runs."""
    if result.runs == 1:
        rows = [[LABELS[k], _fmt(float(result.metrics[k][0]))] for k in METRICS]
        return format_table(["metric", "value"], rows)
    rows = []
    for k in METRICS:
        v = result.metrics[k]
        finite = v[~np.isnan(v)]
        if finite.size:
            rows.append(
                [
                    LABELS[k],
                    _fmt(float(finite.mean())),
                    _fmt(float(finite.min())),
                    _fmt(float(finite.max())),
                ]
            )
        else:
            rows.append([LABELS[k], "-", "-", "-"])
    return format_table([f"metric ({result.runs} runs)", "mean", "min", "max"], rows)


def comparison_table(results: Dict[str, Result]) -> str:
    """Mean of each metric per method, methods side by side."""
    means = {m: r.mean() for m, r in results.items()}
    rows = [[LABELS[k]] + [_fmt(means[m][k]) for m in results] for k in METRICS]
    runs = next(iter(results.values())).runs
    return format_table([f"mean over {runs} runs"] + list(results), rows)


def _param(text: str) -> tuple[str, Any]:
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"expected key=value, got {text!r}")
    key, raw = text.split("=", 1)
    value: Any
    if raw.lower() in ("true", "false"):
        value = raw.lower() == "true"
    else:
        try:
            value = int(raw)
        except ValueError:
            try:
                value = float(raw)
            except ValueError:
                value = raw
    return key.strip(), value


def _sensing(scenario: _scenarios.Scenario, args: argparse.Namespace) -> Any:
    model = scenario.sensor(args.sensing)
    changes: Dict[str, Any] = {}
    for flag in ("sigma_angle", "sigma_range", "sigma_velocity", "sigma_position", "confidence"):
        value = getattr(args, flag)
        if value is not None:
            changes[flag] = value
    if args.velocity_model is not None:
        changes["velocity_model"] = args.velocity_model
    if not changes:
        return args.sensing
    return model.replace(**changes)


def check_outputs(outputs: Dict[str, Optional[str]], formats: Sequence[str] = ()) -> None:
    """Output files, checked before any work: each names a file (not a folder) in an
    existing, writable folder, no two the same file; ``formats`` are the file suffixes
    the ``--plot`` writer accepts (none: not checked).

    >>> check_outputs({"--plot": "x.png", "--csv": "./x.png"})
    Traceback (most recent call last):
    ...
    ValueError: --csv and --plot name the same file ./x.png
    """
    seen: Dict[str, str] = {}
    for flag, name in outputs.items():
        if name is None:
            continue
        path = Path(name)
        if path.is_dir():
            raise ValueError(f"{flag} {name}: is a folder, not a file")
        folder = path.parent if str(path.parent) else Path(".")
        if not folder.is_dir():
            raise ValueError(f"{flag} {name}: no folder {folder}")
        if not os.access(folder, os.W_OK) or (path.exists() and not os.access(path, os.W_OK)):
            raise ValueError(f"{flag} {name}: not writable")
        if flag == "--plot" and formats and path.suffix.lower().lstrip(".") not in formats:
            raise ValueError(
                f"--plot {name}: unknown figure format {path.suffix!r} "
                f"(known: {', '.join('.' + f for f in sorted(formats))})"
            )
        key = os.path.normcase(os.path.realpath(path))
        if key in seen:
            first, second = sorted((seen[key], flag))
            raise ValueError(f"{first} and {second} name the same file {name}")
        seen[key] = flag


def _cmd_run(args: argparse.Namespace) -> int:
    # Everything that can be checked is checked before the simulation runs.
    if args.plot is not None and args.runs >= 1 and not 0 <= args.plot_run < args.runs:
        raise ValueError(f"--plot-run must be in [0, {args.runs}), got {args.plot_run}")
    if args.plot is not None or args.animate is not None:
        _montecarlo.require("matplotlib", "sim")
    if args.animate is not None and not args.animate.lower().endswith((".gif", ".mp4")):
        raise ValueError(f"--animate must name a .gif or .mp4 file, got {args.animate}")
    if args.csv is not None:
        _montecarlo.require("pandas", "sim")
    formats: Sequence[str] = ()
    if args.plot is not None:
        from matplotlib.figure import Figure

        formats = list(Figure().canvas.get_supported_filetypes())
    check_outputs({"--plot": args.plot, "--animate": args.animate, "--csv": args.csv}, formats)
    scenario = _scenarios.get(args.scenario)
    params: Dict[str, Any] = {}
    guidance = args.guidance
    hidden = True
    if args.preset is not None and args.method != "ia":
        raise ValueError(f"--preset {args.preset} is for --method ia, got {args.method}")
    if args.method == "ia":
        chosen = _presets.preset(args.preset or "default")
        params, guidance, hidden = chosen.resolve(guidance)
    params.update(dict(args.param))  # --param entries override the preset's
    result = iavoid.run(
        scenario,
        args.method,
        sensing=_sensing(scenario, args),
        seed=args.seed,
        runs=args.runs,
        steps=args.steps,
        record=args.plot is not None or args.animate is not None,
        perturb=not args.no_perturb,
        ignore_idle=hidden and not args.keep_idle,
        turn_rate=args.turn_rate,
        params=params,
        guidance=guidance,
    )
    print(
        f"{scenario.name}: {scenario.n_agents} agents, method {result.method}, "
        f"{result.sensing_name} sensing, seed {args.seed}, {result.steps} steps of {result.dt:g} s"
    )
    print(metrics_table(result))
    if args.plot is not None:
        _plots.trajectory_figure(result, run=args.plot_run, path=args.plot)
        print(f"figure written to {args.plot}")
    if args.animate is not None:
        result.animate(args.animate, run=args.plot_run, boxes=args.animate_boxes)
        print(f"animation written to {args.animate}")
    if args.csv is not None:
        result.summary().to_csv(args.csv, index=False)
        print(f"per-run metrics written to {args.csv}")
    return 0


def _cmd_scenarios(args: argparse.Namespace) -> int:
    rows: List[List[str]] = []
    for name in _scenarios.names():
        s = _scenarios.get(name.replace(":N", ":10"))
        agents = "N" if name.endswith(":N") else str(s.n_agents)
        rows.append([name, f"{s.dim}D", agents, f"{s.dt:g}", s.source])
    print(format_table(["scenario", "dim", "agents", "dt (s)", "source"], rows))
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    results = {}
    for method in METHODS:
        results[method] = iavoid.run(
            "direct2d", method, sensing=args.sensing, seed=args.seed, runs=args.runs, record=False
        )
    print(
        f"direct2d (Douthwaite 2020, Table 6.3): two agents head-on, {args.sensing} sensing, "
        f"{args.runs} Monte-Carlo runs, seed {args.seed}"
    )
    print(comparison_table(results))
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the `iavoid` command."""
    parser = argparse.ArgumentParser(
        prog="iavoid",
        description="Collision avoidance for multi-agent robotics: VO, RVO, HRVO, ORCA, "
        "Vector Sharing and Interval Avoidance in 2D and 3D.",
    )
    parser.add_argument("--version", action="store_true", help="print the version")
    sub = parser.add_subparsers(dest="command")

    demo = sub.add_parser("demo", help="the direct collision with every method, side by side")
    demo.add_argument("--runs", type=int, default=20, help="Monte-Carlo runs per method (20)")
    demo.add_argument("--seed", type=int, default=0)
    demo.add_argument("--sensing", default="representative", help="ideal or representative")

    run = sub.add_parser("run", help="simulate one scenario with one method, print metrics")
    run.add_argument(
        "scenario", help="a name from `iavoid scenarios` (concentric:N, sphere:N) or a .toml file"
    )
    run.add_argument("--method", default="ia", choices=METHODS)
    run.add_argument("--sensing", default="representative", help="ideal or representative")
    run.add_argument("--seed", type=int, default=0)
    run.add_argument("--runs", type=int, default=1)
    run.add_argument("--steps", type=int, default=None, help="cycle limit (scenario default)")
    run.add_argument("--plot", default=None, metavar="PNG", help="write a trajectory figure")
    run.add_argument("--plot-run", type=int, default=0, help="which run to plot/animate (0)")
    run.add_argument(
        "--animate", default=None, metavar="GIF|MP4", help="write an animation (.mp4: ffmpeg)"
    )
    run.add_argument(
        "--animate-boxes", action="store_true", help="draw the sensing boxes in the animation"
    )
    run.add_argument("--csv", default=None, help="write the per-run metrics (needs pandas)")
    run.add_argument("--turn-rate", type=float, default=None, help="heading-rate limit, rad/s")
    run.add_argument("--no-perturb", action="store_true", help="exact table initial conditions")
    run.add_argument("--keep-idle", action="store_true", help="agents at their goal stay visible")
    run.add_argument("--velocity-model", choices=VELOCITY_MODELS, default=None)
    run.add_argument(
        "--preset",
        choices=sorted(_presets.PRESETS),
        default=None,
        help="named IA configuration (iavoid.presets; --param entries override it)",
    )
    run.add_argument(
        "--guidance",
        choices=GUIDANCE,
        default=None,
        help="waypoint guidance (scenario default, or the preset's)",
    )
    for flag in ("angle", "range", "velocity", "position"):
        run.add_argument(f"--sigma-{flag}", type=float, default=None, help=f"override sigma_{flag}")
    run.add_argument("--confidence", type=float, default=None, help="box half-width in sigmas")
    run.add_argument(
        "--param",
        type=_param,
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="solver parameter, repeatable (e.g. --param time_horizon=5)",
    )
    sub.add_parser("scenarios", help="list the scenarios")
    _add_mc(sub)
    _add_reproduce(sub)
    return parser


# --- iavoid mc ------------------------------------------------------------------------


def _parse_value(text: str) -> Any:
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return text


def parse_params(items: Sequence[str]) -> Dict[str, Any]:
    """``["share=0.5", "selection=mid"]`` → ``{"share": 0.5, "selection": "mid"}``.

    >>> parse_params(["share=0.5", "selection=mid", "horizon=8"])
    {'share': 0.5, 'selection': 'mid', 'horizon': 8}
    """
    out: Dict[str, Any] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--param expects key=value, got {item!r}")
        out[key.strip()] = _parse_value(value.strip())
    return out


def _add_execution_arguments(parser: argparse.ArgumentParser) -> None:
    """The options shared by ``iavoid mc`` and ``iavoid reproduce``."""
    parser.add_argument("--runs", type=int, default=1000, help="runs per cell (default 1000)")
    parser.add_argument("--seed", type=int, default=0, help="base seed (default 0)")
    parser.add_argument(
        "--chunk-size",
        type=int,
        default=_montecarlo.DEFAULT_CHUNK_SIZE,
        help=f"runs per batched call and per chunk file (default {_montecarlo.DEFAULT_CHUNK_SIZE})",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument(
        "--scheduler", metavar="ADDRESS", help="dask.distributed scheduler, e.g. tcp://host:8786"
    )
    parser.add_argument("--dask", choices=["local"], help="run the chunks on a local dask cluster")
    parser.add_argument(
        "--workers", type=int, default=2, help="workers of --dask local (default 2)"
    )


def _add_mc(sub: Any) -> None:
    """Register ``iavoid mc`` on an ``argparse`` subparsers object."""
    p = sub.add_parser(
        "mc",
        help="Monte-Carlo runs of scenarios x methods x sensing to Parquet",
        description="Monte-Carlo runs of every (scenario, method, sensing) combination, "
        "batched, resumable, one Parquet row per run.",
    )
    p.add_argument("scenarios", nargs="+", help="scenario names or TOML files")
    p.add_argument("--methods", default="vo,rvo,hrvo,orca,vs,ia", help="comma-separated")
    p.add_argument("--sensing", default="ideal,representative", help="comma-separated")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--steps", type=int, default=None, help="cycle limit (default: scenario's)")
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="solver parameter (repeatable)",
    )
    p.add_argument(
        "--option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="keyword of iavoid.run, e.g. turn_rate=0.5, ignore_idle=false, "
        "stop_when_stuck=true (repeatable)",
    )
    _add_execution_arguments(p)
    p.set_defaults(func=_cmd_mc)


def _cmd_mc(args: argparse.Namespace) -> int:
    options: Dict[str, Any] = parse_params(args.option)
    if "params" in options:
        raise ValueError("--option params=...: give solver parameters with --param")
    params = parse_params(args.param)
    if params:
        options["params"] = params
    started = time.perf_counter()
    path = _montecarlo.monte_carlo(
        args.scenarios,
        args.methods,
        args.sensing,
        args.runs,
        args.out,
        seed=args.seed,
        chunk_size=args.chunk_size,
        steps=args.steps,
        options=options,
        scheduler=args.scheduler,
        dask=args.dask,
        workers=args.workers,
        quiet=args.quiet,
    )
    frame = _montecarlo.load(args.out)
    cols = [
        c for c in ("collisions", "waypoints", "min_separation", "solver_ms_mean") if c in frame
    ]
    means = frame.groupby(["scenario", "method", "sensing"], sort=False)[cols].mean()
    print(means.to_string(float_format=lambda x: f"{x:.4f}"))
    print(f"{len(frame)} runs -> {path} ({time.perf_counter() - started:.1f} s)")
    return 0


# --- iavoid reproduce ------------------------------------------------------------------


def _add_reproduce(sub: Any) -> None:
    """Register ``iavoid reproduce`` on an ``argparse`` subparsers object."""
    p = sub.add_parser(
        "reproduce",
        help="run the thesis's Monte-Carlo tables and write a side-by-side report",
        description="Run Tables 6.2, 6.4, 6.6, 6.8 and 7.6 (and the scalability sweeps) "
        "and write <out>/README.md with the thesis's numbers beside ours.",
    )
    p.add_argument("--out", default="report", help="report directory (default report/)")
    p.add_argument("--tables", default=None, help="comma-separated table numbers (default all)")
    p.add_argument("--no-scalability", action="store_true", help="skip the agent-count sweeps")
    p.add_argument(
        "--scalability-runs", type=int, default=None, help="runs per sweep point (min(runs, 100))"
    )
    p.add_argument("--steps", type=int, default=None, help="cycle limit (quick checks only)")
    p.add_argument("--no-figures", action="store_true", help="no matplotlib figures")
    p.add_argument(
        "--no-experiments", action="store_true", help="skip the reference-code experiments"
    )
    p.add_argument(
        "--experiment-runs", type=int, default=None, help="runs per experiment cell (--runs)"
    )
    _add_execution_arguments(p)
    p.set_defaults(func=_cmd_reproduce)


def _cmd_reproduce(args: argparse.Namespace) -> int:
    readme = _report.reproduce(
        args.runs,
        args.out,
        seed=args.seed,
        tables=None if args.tables is None else [t.strip() for t in args.tables.split(",")],
        scalability=not args.no_scalability,
        scalability_runs=args.scalability_runs,
        steps=args.steps,
        chunk_size=args.chunk_size,
        figures=not args.no_figures,
        experiments=not args.no_experiments,
        experiment_runs=args.experiment_runs,
        scheduler=args.scheduler,
        dask=args.dask,
        workers=args.workers,
        quiet=args.quiet,
    )
    print(f"report written to {readme}")
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Parse `argv` and run the chosen command; returns the exit status.

    >>> main(["--version"])  # doctest: +ELLIPSIS
    iavoid ...
    0
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.version or args.command is None:
        print(f"iavoid {iavoid.__version__}")
        return 0
    try:
        if hasattr(args, "func"):
            return int(args.func(args))
        if args.command == "demo":
            return _cmd_demo(args)
        if args.command == "run":
            return _cmd_run(args)
        if args.command == "scenarios":
            return _cmd_scenarios(args)
    except (ValueError, ImportError, RuntimeError, OSError) as exc:
        parser.exit(2, f"iavoid: error: {exc}\n")
    return 0
