"""The static-obstacle Monte-Carlo table (issue 17): every method in every obstacle
scenario under both sensing conditions, at the scenarios' step limits.

Runs ``iavoid mc`` once per group of cells (resumable: a finished chunk is not run
again), then writes one Markdown table of every finished chunk under ``--out`` (a run
measured in two directories counts once): per (scenario, method,
sensing) the runs, agent-obstacle contacts (summed over the runs), the runs with any,
the smallest obstacle clearance, the mean agents in an agent-agent collision per run,
the share of agents that arrived and the mean agents dead-locked (no progress for 20 s)
at the end.

    python benches/obstacles_mc.py --runs 1000 --out mc/obstacles [--table docs-table.md]
    python benches/obstacles_mc.py --summary mc/obstacles   # the table only

ORCA and IA (the issue's targets) run in all four scenarios (``--runs`` under ideal
sensing, ``--runs-representative`` under representative); VO, RVO, HRVO and VS in the
2D ones and VO, VS in the 3D ones (the methods with 3D obstacles) at ``--runs-others``;
``--groups`` picks groups; ``--blocks`` adds RVO2's Blocks (100 agents) for ORCA and IA
at ``--blocks-runs`` runs.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path
from typing import Dict, List, Sequence, Tuple

import pandas as pd

#: The cells, as groups run by one ``iavoid mc`` each: (scenarios, methods, sensing,
#: the runs-per-cell option that sets its count).
GROUPS: Dict[str, Tuple[Sequence[str], Sequence[str], str, str]] = {
    "ideal": (
        SCENARIOS := ("doorway", "corridor", "window3d", "pillars3d"),
        ("orca", "ia"),
        "ideal",
        "runs",
    ),
    "representative": (SCENARIOS, ("orca", "ia"), "representative", "runs_representative"),
    "others2d": (
        ("doorway", "corridor"),
        ("vo", "rvo", "hrvo", "vs"),
        "ideal,representative",
        "runs_others",
    ),
    "others3d": (("window3d", "pillars3d"), ("vo", "vs"), "ideal,representative", "runs_others"),
}
ORDER = ["doorway", "corridor", "window3d", "pillars3d", "rvo_blocks"]
METHODS = ["orca", "ia", "vo", "rvo", "hrvo", "vs"]


def run_group(
    out: Path,
    scenarios: Sequence[str],
    methods: Sequence[str],
    sensing: str,
    runs: int,
    seed: int,
    chunk: int,
) -> float:
    """``iavoid mc`` for the cells of one group; returns the wall-clock seconds."""
    cmd = [
        sys.executable,
        "-m",
        "iavoid",
        "mc",
        *scenarios,
        "--methods",
        ",".join(methods),
        "--sensing",
        sensing,
        "--runs",
        str(runs),
        "--chunk-size",
        str(chunk),
        "--seed",
        str(seed),
        "--quiet",
        "--out",
        str(out),
    ]
    print(" ".join(cmd[2:]), flush=True)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True)
    return time.perf_counter() - t0


def table(frames: List[pd.DataFrame]) -> str:
    """The Markdown table of the runs in ``frames``."""
    d = pd.concat(frames, ignore_index=True)
    # A run measured twice (two directories, two chunkings) counts once, the first kept.
    d = d.drop_duplicates(["scenario", "method", "sensing", "run"])
    agents = {"rvo_blocks": 100}
    rows = []
    for (sc, m, s), g in d.groupby(["scenario", "method", "sensing"]):
        n = agents.get(str(sc), 8)
        rows.append(
            (
                ORDER.index(str(sc)) if sc in ORDER else 99,
                METHODS.index(str(m)) if m in METHODS else 99,
                str(s),
                f"| {sc} | {m} | {s} | {len(g)} | {int(g.obstacle_contacts.sum())} "
                f"| {int((g.obstacle_contacts > 0).sum())} "
                f"| {g.min_obstacle_distance.min():.3f} | {g.collisions.mean():.2f} "
                f"| {100.0 * g.agents_done.mean() / n:.1f} | {g.deadlocked.mean():.2f} |",
            )
        )
    head = (
        "| scenario | method | sensing | runs | contacts | runs touched "
        "| min obst. dist (m) | collisions | arrived % | deadlocked |\n"
        "|---|---|---|---|---|---|---|---|---|---|"
    )
    return head + "\n" + "\n".join(r[3] for r in sorted(rows))


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="mc/obstacles")
    ap.add_argument("--runs", type=int, default=1000, help="ORCA and IA, ideal sensing")
    ap.add_argument("--runs-representative", type=int, default=1000, help="ORCA, IA")
    ap.add_argument("--runs-others", type=int, default=1000, help="VO, RVO, HRVO, VS")
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--chunk-size", type=int, default=250)
    ap.add_argument("--groups", default=",".join(GROUPS), help="comma-separated, of GROUPS")
    ap.add_argument("--blocks", action="store_true", help="add RVO2's Blocks (ORCA, IA)")
    ap.add_argument("--blocks-runs", type=int, default=10)
    ap.add_argument("--summary", metavar="DIR", help="only print the table of DIR's results")
    ap.add_argument("--table", metavar="FILE", help="also write the table to FILE")
    a = ap.parse_args(argv)
    root = Path(a.summary or a.out)
    if not a.summary:
        for name in a.groups.split(","):
            scenarios, methods, sensing, key = GROUPS[name]
            runs = getattr(a, key)
            secs = run_group(root / name, scenarios, methods, sensing, runs, a.seed, a.chunk_size)
            print(f"{name}: {secs:.0f} s", flush=True)
        if a.blocks:
            secs = run_group(
                root / "blocks",
                ("rvo_blocks",),
                ("orca", "ia"),
                "ideal,representative",
                a.blocks_runs,
                a.seed,
                10,
            )
            print(f"blocks: {secs:.0f} s", flush=True)
    # Every finished chunk under the directory (a group cut short keeps its chunks).
    frames = [pd.read_parquet(p) for p in sorted(root.glob("*/chunks/*.parquet"))]
    if not frames:
        raise SystemExit(f"no results under {root}")
    text = table(frames)
    print(text)
    if a.table:
        Path(a.table).write_text(text + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
