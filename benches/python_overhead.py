"""Python overhead of an ORCA 2D ``(B, N)`` batch call against the Rust-side time.

For each configuration, seeded random worlds (B worlds of N agents, uniform
at 5 m spacing, random velocities within the speed limit, unit preferred
velocities; RVO2's Circle parameters) are written to a raw file, and the
very same arrays are stepped

* from Rust, by ``benches/examples/step_time.rs`` (``avoid_world`` on slices,
  timed inside the binary: no Python, no copies of the inputs), and
* from Python, by ``iavoid.orca`` on the numpy arrays (argument checks,
  copies into Rust buffers, GIL release, result arrays).

Prints the median time of each, the overhead ``python / rust - 1`` (the
issue's target: at most 5 % for N >= 1000) and the median minor page faults per
call on each side (``getrusage(RUSAGE_THREAD)``: fresh memory faulting in page
by page was the cause of the overhead at 100 000 agents; the binding now copies
inputs into pooled, already-mapped buffers), then ``python_overhead_max X``.
Both use the same ``RAYON_NUM_THREADS``. With one thread the whole call runs
on the calling thread, and both sides are timed by that thread's CPU time
(what a loaded machine distorts least); otherwise by the wall clock. Rounds
alternate between the two sides and the smallest median is kept.

Usage: python benches/python_overhead.py [--configs 1:1000,4:1000,1:10000,1:100000] [--reps 30]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

DT, RADIUS, MAX_SPEED, NEIGHBOR_DIST, MAX_NEIGHBORS, TAU = 0.25, 1.5, 2.0, 15.0, 10, 10.0
ROOT = Path(__file__).resolve().parent.parent


def worlds(b: int, n: int, seed: int = 7) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Seeded (B, N, 2) positions, velocities and preferred velocities."""
    rng = np.random.default_rng(seed)
    side = 5.0 * np.sqrt(n)
    pos = rng.uniform(0.0, side, size=(b, n, 2))
    ang = rng.uniform(0.0, 2 * np.pi, size=(b, n))
    speed = rng.uniform(0.0, MAX_SPEED, size=(b, n))
    vel = np.stack([np.cos(ang), np.sin(ang)], axis=-1) * speed[..., None]
    ang = rng.uniform(0.0, 2 * np.pi, size=(b, n))
    pref = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    return pos, vel, pref


def minor_faults() -> int:
    """Minor page faults of the calling thread so far."""
    return resource.getrusage(resource.RUSAGE_THREAD).ru_minflt


def python_time(
    pos: np.ndarray, vel: np.ndarray, pref: np.ndarray, reps: int, cpu: bool
) -> tuple[float, float]:
    """Median seconds and minor faults of one ``iavoid.orca`` call."""
    import iavoid

    clock = time.thread_time if cpu else time.perf_counter
    times, faults = [], []
    for _ in range(reps):
        f0, t0 = minor_faults(), clock()
        iavoid.orca(
            pos, vel, pref, radius=RADIUS, max_speed=MAX_SPEED, neighbor_dist=NEIGHBOR_DIST,
            max_neighbors=MAX_NEIGHBORS, time_horizon=TAU, time_horizon_obst=TAU, dt=DT,
        )  # fmt: skip
        times.append(clock() - t0)
        faults.append(minor_faults() - f0)
    return float(np.median(times)), float(np.median(faults))


def rust_time(
    binary: Path, data: Path, b: int, n: int, reps: int, cpu: bool
) -> tuple[float, float]:
    """Median seconds and minor faults of one ``avoid_world`` call in Rust."""
    cmd = [str(binary), str(data), str(b), str(n), str(reps)]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    row = json.loads(out.strip().splitlines()[-1])
    faults = float(row.get("median_minor_faults", np.nan))  # older step_time: absent
    return float(row["median_cpu" if cpu else "median"]), faults


def build() -> Path:
    cmd = ["cargo", "build", "--release", "-q", "-p", "iavoid-benches", "--example", "step_time"]
    subprocess.run(cmd, check=True, cwd=ROOT)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return target / "release" / "examples" / "step_time"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--configs", default="1:1000,4:1000,1:10000,1:100000")
    ap.add_argument("--reps", type=int, default=30)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--binary", type=Path, help="a prebuilt step_time (default: cargo build)")
    args = ap.parse_args()
    binary = args.binary or build()
    threads = os.environ.get("RAYON_NUM_THREADS", "default")
    cpu = threads == "1"
    print(f"RAYON_NUM_THREADS={threads}, clock: {'thread CPU time' if cpu else 'wall'}")
    print(
        f"{'worlds':>6} {'agents':>7} {'rust ms':>9} {'python ms':>10} {'overhead':>9}"
        f" {'rust faults':>12} {'py faults':>10}"
    )
    worst = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for cfg in args.configs.split(","):
            b, n = (int(x) for x in cfg.split(":"))
            pos, vel, pref = worlds(b, n)
            data = Path(tmp) / f"world_{b}_{n}.f64"
            np.concatenate([pos.ravel(), vel.ravel(), pref.ravel()]).astype("<f8").tofile(data)
            python_time(pos, vel, pref, 3, cpu)  # warm-up: import, thread pool
            rust, py = (np.inf, np.inf), (np.inf, np.inf)
            for _ in range(args.rounds):
                rust = min(rust, rust_time(binary, data, b, n, args.reps, cpu))
                py = min(py, python_time(pos, vel, pref, args.reps, cpu))
            overhead = py[0] / rust[0] - 1.0
            if n >= 1000:
                worst = max(worst, overhead)
            print(
                f"{b:>6} {n:>7} {1e3 * rust[0]:>9.3f} {1e3 * py[0]:>10.3f} {100 * overhead:>8.1f}%"
                f" {rust[1]:>12.0f} {py[1]:>10.0f}",
                flush=True,
            )
    print(f"python_overhead_max {worst:.3f}")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
