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
    return (
        f"{c['collisions']:.3f} ({c['collisions_worst']:.0f}) / "
        f"{100 * c['done']:.2f} % ({100 * c['done_worst']:.0f}) / "
        f"{c['min_sep']:.2f} ({c['min_sep_worst']:.2f}) / "
        f"{c['time_to_goal']:.1f} / {c['path_ratio']:.3f}"
    )


def print_tables(cells: Dict[Tuple[str, str, str, int], Dict[str, Any]]) -> None:
    print(
        "cells: collisions/run (worst run) / agents arrived (worst run) / "
        "min separation m (worst) / time to goal s (runs where all arrived) / path ratio"
    )
    methods = sorted({k[1] for k in cells}, key=lambda m: (m != "ia", m))
    for sensing in SENSINGS:
        rows = sorted(
            {(k[0], k[3]) for k in cells if k[2] == sensing},
            key=lambda r: (SETS["all"].index(r[0]) if r[0] in SETS["all"] else 999, r[1]),
        )
        if not rows:
            continue
        print(f"\n### {sensing} sensing\n")
        print("| scenario | runs | " + " | ".join(methods) + " |")
        print("|---" * (len(methods) + 2) + "|")
        for scenario, runs in rows:
            texts = [
                cell_text(cells[(scenario, m, sensing, runs)])
                if (scenario, m, sensing, runs) in cells
                else "–"
                for m in methods
            ]
            print(f"| {scenario} | {runs} | " + " | ".join(texts) + " |")
    worst = [c for c in cells.values() if c["method"] == "ia"]
    if worst:
        print("\nIA cells missing a target (0 collisions, >= 99 % arrived):")
        for c in worst:
            if c["collisions"] > 0 or c["done"] < 0.99:
                print(
                    f"- {c['scenario']} {c['sensing']} ({c['runs']} runs): "
                    f"{cell_text(c)}; worst seeds {c['collisions_worst_seed']} "
                    f"(collisions), {c['done_worst_seed']} (arrivals)"
                )


def main(argv: List[str]) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", choices=sorted(SETS), default="all")
    ap.add_argument("--scenarios", help="comma-separated scenarios (overrides --set)")
    ap.add_argument("--runs", type=int, help="runs per cell (default 1000 small, 200 sweep)")
    ap.add_argument("--methods", default="ia,orca,hrvo")
    ap.add_argument("--sensing", default="ideal,representative")
    ap.add_argument("--out", type=Path, default=Path("benches/out/ia_scale.jsonl"))
    ap.add_argument("--table", action="store_true", help="only print the stored tables")
    args = ap.parse_args(argv)
    cells = load(args.out)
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
            cell = run_cell(*key)
            cells[key] = cell
            with args.out.open("a") as f:
                f.write(json.dumps(cell) + "\n")
            print(
                f"[{i + 1}/{len(todo)}] {key[0]} {key[1]} {key[2]} x{key[3]}: "
                f"{cell_text(cell)} ({cell['seconds']:.0f} s)",
                file=sys.stderr,
                flush=True,
            )
    print_tables(cells)


if __name__ == "__main__":
    main(sys.argv[1:])
