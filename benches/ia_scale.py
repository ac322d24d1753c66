"""Issue 14's Monte-Carlo tables: default IA beside ORCA and HRVO, small scenarios and sweeps.

Not a test: a script.  Each cell runs ``iavoid.run(scenario, method, sensing=...)`` over
seeds ``SEED0 .. SEED0 + runs - 1`` (seeds the defaults were never tuned on) with the
scenario's own noise, perturbations and turn limit, and stores one JSON line per cell
in ``--out``; a rerun skips the cells already there, so an interrupted job resumes
without losing finished work.  At the end it prints the Markdown tables: mean
collisions per run (the worst run's count and seed in brackets), the fraction of
agents at their last waypoint (worst run), mean minimum separation (worst), mean time
to goal over the runs where every agent arrived, and the mean path-length ratio.

    .venv/bin/python benches/ia_scale.py                     # everything (hours)
    .venv/bin/python benches/ia_scale.py --set small --runs 1000
    .venv/bin/python benches/ia_scale.py --set sweep --runs 200 --methods ia
    .venv/bin/python benches/ia_scale.py --table              # print what is stored
    .venv/bin/python benches/ia_scale.py --table --plot curves.png  # and the sweep curves
    .venv/bin/python benches/ia_scale.py --table --summary    # the compact table of the docs
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any, Dict, List, Tuple

import numpy as np

import iavoid

SEED0 = 100_000
SMALL = ["direct2d", "four_agent", "ten_agent", "overlap3d", "direct3d", "three_agent3d"]
SWEEP = [f"concentric:{n}" for n in range(2, 21)] + [f"sphere:{n}" for n in range(2, 31)]
SETS = {"small": SMALL, "sweep": SWEEP, "all": SMALL + SWEEP}
SENSINGS = ("ideal", "representative")


def start_collisions(scenario: str, runs: int) -> float:
    """Agents already overlapping in the perturbed start states of the cell's seeds,
    summed over the runs: collisions no method can avoid (the same for every method
    and sensing condition)."""
    seeds = list(range(SEED0, SEED0 + runs))
    res = iavoid.run(scenario, "orca", sensing="ideal", seed=seeds, steps=0, record=False)
    return float(np.asarray(res.metrics["collisions"]).sum())


def run_cell(scenario: str, method: str, sensing: str, runs: int) -> Dict[str, Any]:
    """One cell's summary (the runs go in batches so memory stays bounded)."""
    started = time.perf_counter()
    parts: List[Dict[str, np.ndarray]] = []
    batch = 200
    n_agents = 0
    for first in range(0, runs, batch):
        seeds = list(range(SEED0 + first, SEED0 + min(runs, first + batch)))
        res = iavoid.run(scenario, method, sensing=sensing, seed=seeds, record=False)
        n_agents = res.scenario.n_agents
        parts.append({k: np.asarray(v) for k, v in res.metrics.items()})
    m = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    done = m["agents_done"] / n_agents
    arrived = np.isfinite(m["time_to_goal"])
    worst_c = int(np.argmax(m["collisions"]))
    worst_d = int(np.argmin(done))
    return {
        "scenario": scenario,
        "method": method,
        "sensing": sensing,
        "runs": runs,
        "agents": n_agents,
        "collisions": float(m["collisions"].mean()),
        "collisions_worst": float(m["collisions"][worst_c]),
        "collisions_worst_seed": SEED0 + worst_c,
        "done": float(done.mean()),
        "done_worst": float(done[worst_d]),
        "done_worst_seed": SEED0 + worst_d,
        "min_sep": float(m["min_separation"].mean()),
        "min_sep_worst": float(m["min_separation"].min()),
        "time_to_goal": float(m["time_to_goal"][arrived].mean()) if arrived.any() else math.nan,
        "all_arrived_runs": int(arrived.sum()),
        "path_ratio": float(np.nanmean(m["path_ratio"])),
        "deadlocked": float(m["deadlocked"].mean()),
        "start_collisions": start_collisions(scenario, runs),
        "seconds": time.perf_counter() - started,
    }


def load(out: Path) -> Dict[Tuple[str, str, str, int], Dict[str, Any]]:
    cells: Dict[Tuple[str, str, str, int], Dict[str, Any]] = {}
    if out.exists():
        for line in out.read_text().splitlines():
            if line.strip():
                c = json.loads(line)
                cells[(c["scenario"], c["method"], c["sensing"], c["runs"])] = c
    return cells


def cell_text(c: Dict[str, Any]) -> str:
    at_start = c["start_collisions"] / c["runs"]
    start = f" [{at_start:.3f} at start]" if at_start > 0 else ""
    return (
        f"{c['collisions']:.3f} ({c['collisions_worst']:.0f}){start} / "
        f"{100 * c['done']:.2f} % ({100 * c['done_worst']:.0f}) / "
        f"{c['min_sep']:.2f} ({c['min_sep_worst']:.2f}) / "
        f"{c['time_to_goal']:.1f} / {c['path_ratio']:.3f}"
    )


def print_tables(cells: Dict[Tuple[str, str, str, int], Dict[str, Any]]) -> None:
    print(
        "cells: collisions/run (worst run) / agents arrived (worst run) / "
        "min separation m (worst) / time to goal s (runs where all arrived) / path ratio "
        "/ runs; [at start]: agents overlapping in the perturbed start state, per run"
    )
    methods = sorted({k[1] for k in cells}, key=lambda m: (m != "ia", m))
    # Per (scenario, method, sensing) the cell with the most runs.
    best: Dict[Tuple[str, str, str], Dict[str, Any]] = {}
    for (scenario, method, sensing, runs), c in cells.items():
        key = (scenario, method, sensing)
        if key not in best or runs > best[key]["runs"]:
            best[key] = c
    order = SETS["all"]
    for sensing in SENSINGS:
        rows = sorted(
            {k[0] for k in best if k[2] == sensing},
            key=lambda r: order.index(r) if r in order else len(order),
        )
        if not rows:
            continue
        print(f"\n### {sensing} sensing\n")
        print("| scenario | " + " | ".join(methods) + " |")
        print("|---" * (len(methods) + 1) + "|")
        for scenario in rows:
            found = [best.get((scenario, m, sensing)) for m in methods]
            texts = [cell_text(c) + f" / {c['runs']}" if c else "–" for c in found]
            print(f"| {scenario} | " + " | ".join(texts) + " |")
    ia_cells = [c for c in best.values() if c["method"] == "ia"]
    if ia_cells:
        missing = [
            c
            for c in ia_cells
            if c["collisions"] > c["start_collisions"] / c["runs"] or c["done"] < 0.99
        ]
        print(
            f"\nIA cells missing a target (0 collisions after the start, >= 99 % arrived): "
            f"{len(missing)} of {len(ia_cells)}"
        )
        for c in missing:
            print(
                f"- {c['scenario']} {c['sensing']} ({c['runs']} runs): "
                f"{cell_text(c)}; worst seeds {c['collisions_worst_seed']} "
                f"(collisions), {c['done_worst_seed']} (arrivals)"
            )


def print_summary(cells: Dict[Tuple[str, str, str, int], Dict[str, Any]]) -> None:
    """One compact table for the docs: per scenario and sensing, IA's collisions
    after the start, arrivals, worst separation, time to goal and path ratio, beside
    ORCA's and HRVO's collisions per run and time to goal."""
    best: Dict[Tuple[str, str, str], Dict[str, Any]] = {}
    for (scenario, method, sensing, runs), c in cells.items():
        key = (scenario, method, sensing)
        if key not in best or runs > best[key]["runs"]:
            best[key] = c
    print(
        "| scenario | sensing | IA runs | IA collisions | IA arrived (worst run) "
        "| IA min sep (worst) | IA / ORCA / HRVO time to goal (s) | IA path ratio "
        "| ORCA collisions | HRVO collisions |"
    )
    print("|---" * 10 + "|")
    order = SETS["all"]
    for scenario in sorted({k[0] for k in best}, key=order.index):
        for sensing in SENSINGS:
            ia = best.get((scenario, "ia", sensing))
            if ia is None:
                continue
            peers = [best.get((scenario, m, sensing)) for m in ("orca", "hrvo")]
            after = ia["collisions"] - ia["start_collisions"] / ia["runs"]
            start = ia["start_collisions"] / ia["runs"]
            ttg = " / ".join(f"{c['time_to_goal']:.1f}" if c else "–" for c in [ia, *peers])
            coll = [f"{c['collisions']:.2f} ({c['runs']})" if c else "–" for c in peers]
            print(
                f"| {scenario} | {sensing} | {ia['runs']} | {after:.3f}"
                + (f" (+{start:.3f} at start)" if start else "")
                + f" | {100 * ia['done']:.2f} % ({100 * ia['done_worst']:.0f} %)"
                f" | {ia['min_sep']:.2f} ({ia['min_sep_worst']:.2f}) | {ttg}"
                f" | {ia['path_ratio']:.2f} | {coll[0]} | {coll[1]} |"
            )


def plot_sweeps(cells: Dict[Tuple[str, str, str, int], Dict[str, Any]], path: Path) -> None:
    """Collisions per run and agents arrived against N, per family, method and sensing."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex="col")
    for col, family in enumerate(("concentric", "sphere")):
        for method, sensing in sorted({(k[1], k[2]) for k in cells}):
            style = {
                "color": {"ia": "C0", "orca": "C1", "hrvo": "C2"}.get(method, "C3"),
                "linestyle": "-" if sensing == "representative" else "--",
                "marker": "o" if method == "ia" else ".",
            }
            pts = sorted(
                (int(k[0].split(":")[1]), c)
                for k, c in cells.items()
                if k[0].startswith(family + ":") and k[1] == method and k[2] == sensing
            )
            if not pts:
                continue
            n = [p[0] for p in pts]
            label = f"{method} {sensing}"
            axes[0, col].plot(n, [p[1]["collisions"] for p in pts], label=label, **style)
            axes[1, col].plot(n, [100 * p[1]["done"] for p in pts], label=label, **style)
        axes[0, col].set_title(f"{family}:N")
        axes[0, col].set_ylabel("collisions per run")
        axes[1, col].set_ylabel("agents arrived (%)")
        axes[1, col].set_xlabel("agents N")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv: List[str]) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", choices=sorted(SETS), default="all")
    ap.add_argument("--scenarios", help="comma-separated scenarios (overrides --set)")
    ap.add_argument("--runs", type=int, help="runs per cell (default 1000 small, 200 sweep)")
    ap.add_argument("--methods", default="ia,orca,hrvo")
    ap.add_argument("--sensing", default="ideal,representative")
    ap.add_argument("--out", type=Path, default=Path("benches/out/ia_scale.jsonl"))
    ap.add_argument("--table", action="store_true", help="only print the stored tables")
    ap.add_argument("--plot", type=Path, help="write the sweep curves to this PNG")
    ap.add_argument("--summary", action="store_true", help="print the compact docs table")
    args = ap.parse_args(argv)
    cells = load(args.out)
    for c in cells.values():  # cells stored before the start count was kept
        if "start_collisions" not in c:
            c["start_collisions"] = start_collisions(c["scenario"], c["runs"])
    if not args.table:
        scenarios = args.scenarios.split(",") if args.scenarios else SETS[args.set]
        args.out.parent.mkdir(parents=True, exist_ok=True)
        todo = [
            (s, m, sens, args.runs or (1000 if s in SMALL else 200))
            for s in scenarios
            for sens in args.sensing.split(",")
            for m in args.methods.split(",")
        ]
        for i, key in enumerate(todo):
            if key in cells:
                continue
            try:
                cell = run_cell(*key)
            except ValueError as exc:  # e.g. a 2D-only method on a 3D scenario
                print(f"[{i + 1}/{len(todo)}] {key}: skipped ({exc})", file=sys.stderr)
                continue
            cells[key] = cell
            with args.out.open("a") as f:
                f.write(json.dumps(cell) + "\n")
            print(
                f"[{i + 1}/{len(todo)}] {key[0]} {key[1]} {key[2]} x{key[3]}: "
                f"{cell_text(cell)} ({cell['seconds']:.0f} s)",
                file=sys.stderr,
                flush=True,
            )
    if args.summary:
        print_summary(cells)
    else:
        print_tables(cells)
    if args.plot is not None:
        plot_sweeps(cells, args.plot)


if __name__ == "__main__":
    main(sys.argv[1:])
