"""ORCA 2D on RVO2's Circle benchmark: iavoid against pyrvo (RVO2 2.0), same run, same machine.

Both simulators step the same Circle (N agents on a ring, goals antipodal,
RVO2's parameters: dt 0.25, radius 1.5, max speed 2, neighbour distance 15,
10 neighbours, time horizons 10; ring radius 200·sqrt(N/250)). The preferred
velocity is RVO2's example rule (towards the goal, unit length beyond 1 m),
computed outside the timed region for both. Timed:

* pyrvo: ``do_step`` (neighbour search, ORCA, integration, in C++);
* iavoid: ``iavoid.orca`` on numpy arrays (neighbour search and ORCA in Rust)
  plus the numpy integration ``p += v·dt``.

Each configuration runs in its own process so ``RAYON_NUM_THREADS`` (and
``OMP_NUM_THREADS`` for pyrvo) take effect. Prints a table, then
``ratio_vs_pyrvo_1thread X`` (250 agents, one thread). With one thread both
step on the calling thread, so the table also gives the ratio of that
thread's CPU time (``cpu ratio``), which machine load distorts far less than
the wall-clock ratio. Each configuration runs ``--rounds`` times, the two
engines alternating, and each engine's fastest round counts (timeit's rule:
other work on the machine can only slow a run down, never speed it up).

Usage: python benches/compare_pyrvo.py [--quick] [--rounds 3] [--configs 250:1,2000:2,10000:2]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from typing import Any

import numpy as np

DT, RADIUS, MAX_SPEED, NEIGHBOR_DIST, MAX_NEIGHBORS, TAU = 0.25, 1.5, 2.0, 15.0, 10, 10.0


def circle(n: int) -> tuple[np.ndarray, np.ndarray]:
    """RVO2's Circle: n agents on a ring of radius 200·sqrt(n/250), goals antipodal."""
    ring = 200.0 * np.sqrt(n / 250.0)
    a = 2.0 * np.pi * np.arange(n) / n
    pos = ring * np.stack([np.cos(a), np.sin(a)], axis=1)
    return pos, -pos


def pref_velocity(pos: np.ndarray, goal: np.ndarray) -> np.ndarray:
    g = goal - pos
    d2 = np.einsum("ij,ij->i", g, g)
    scale = np.where(d2 > 1.0, 1.0 / np.sqrt(np.maximum(d2, 1e-300)), 1.0)
    return g * scale[:, None]


def reached(pos: np.ndarray, goal: np.ndarray) -> bool:
    return bool(np.all(np.einsum("ij,ij->i", pos - goal, pos - goal) <= RADIUS * RADIUS))


def overlap(pos: np.ndarray) -> float:
    """Largest pairwise overlap 2r − ‖Δp‖ (0 when none)."""
    import iavoid

    nb = iavoid.neighbors(pos, 2 * RADIUS, 4)
    j = np.where(nb >= 0, nb, np.arange(len(pos))[:, None])
    d = np.linalg.norm(pos[j] - pos[:, None, :], axis=-1)
    d = np.where(nb >= 0, d, np.inf)
    return float(max(0.0, 2 * RADIUS - d.min())) if len(pos) > 1 else 0.0


def run_iavoid(n: int, steps: int, complete: bool) -> dict[str, Any]:
    import iavoid

    pos, goal = circle(n)
    vel = np.zeros_like(pos)
    timed, cpu, done_at, worst, k = 0.0, 0.0, None, 0.0, 0
    while k < steps:
        pref = pref_velocity(pos, goal)
        t0, c0 = time.perf_counter(), time.thread_time()
        vel = iavoid.orca(
            pos, vel, pref, radius=RADIUS, max_speed=MAX_SPEED, neighbor_dist=NEIGHBOR_DIST,
            max_neighbors=MAX_NEIGHBORS, time_horizon=TAU, time_horizon_obst=TAU, dt=DT,
        )  # fmt: skip
        pos = pos + vel * DT
        timed += time.perf_counter() - t0
        cpu += time.thread_time() - c0
        k += 1
        if complete:
            worst = max(worst, overlap(pos))
            if reached(pos, goal):
                done_at = k
                break
    return {"steps": k, "seconds": timed, "cpu": cpu, "done_at": done_at, "max_overlap": worst}


def run_pyrvo(n: int, steps: int, complete: bool) -> dict[str, Any]:
    import pyrvo

    pos0, goal = circle(n)
    sim = pyrvo.RVOSimulator(DT, NEIGHBOR_DIST, MAX_NEIGHBORS, TAU, TAU, RADIUS, MAX_SPEED)
    for p in pos0:
        sim.add_agent((float(p[0]), float(p[1])))
    pos = pos0.copy()
    timed, cpu, done_at, worst, k = 0.0, 0.0, None, 0.0, 0
    while k < steps:
        for i, v in enumerate(pref_velocity(pos, goal)):
            sim.set_agent_pref_velocity(i, (float(v[0]), float(v[1])))
        t0, c0 = time.perf_counter(), time.thread_time()
        sim.do_step()
        timed += time.perf_counter() - t0
        cpu += time.thread_time() - c0
        k += 1
        pos = np.array([(q.x, q.y) for q in map(sim.get_agent_position, range(n))])
        if complete:
            worst = max(worst, overlap(pos))
            if reached(pos, goal):
                done_at = k
                break
    return {"steps": k, "seconds": timed, "cpu": cpu, "done_at": done_at, "max_overlap": worst}


def worker(args: argparse.Namespace) -> None:
    run = run_iavoid if args.worker == "iavoid" else run_pyrvo
    print(json.dumps(run(args.agents, args.steps, args.complete)))


def measure(engine: str, n: int, threads: int, steps: int, complete: bool) -> dict[str, Any]:
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads), OMP_NUM_THREADS=str(threads))
    cmd = [sys.executable, __file__, "--worker", engine, "--agents", str(n), "--steps", str(steps)]
    if complete:
        cmd.append("--complete")
    out = subprocess.run(cmd, env=env, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--configs", default="250:1,2000:1,2000:2,10000:2")
    ap.add_argument("--quick", action="store_true", help="fewer steps, no run to completion")
    ap.add_argument("--rounds", type=int, default=3, help="alternating runs per engine (best kept)")
    ap.add_argument("--worker", choices=["iavoid", "pyrvo"], help=argparse.SUPPRESS)
    ap.add_argument("--agents", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--steps", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--complete", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.rounds < 1:
        ap.error(f"--rounds must be >= 1, got {args.rounds}")
    if args.worker:
        worker(args)
        return
    try:
        import pyrvo  # noqa: F401
    except ImportError:
        sys.exit("pyrvo is not installed (pip install pyrvo==0.4.3): nothing to compare against")
    rows = []
    print(
        f"{'agents':>7} {'threads':>7} {'pyrvo steps/s':>14} {'iavoid steps/s':>15} {'ratio':>6}"
        f" {'cpu ratio':>9} {'pyrvo done':>10} {'iavoid done':>11}"
        f" {'pyrvo ovl':>9} {'iavoid ovl':>10}"
    )
    for cfg in args.configs.split(","):
        n, threads = (int(x) for x in cfg.split(":"))
        complete = not args.quick and n <= 2000
        steps = 200 if args.quick else (6000 if complete else 300)
        runs: dict[str, list[dict[str, Any]]] = {"pyrvo": [], "iavoid": []}
        for _ in range(args.rounds):
            for engine, done in runs.items():
                done.append(measure(engine, n, threads, steps, complete))
        r, s = (min(done, key=lambda m: m["seconds"] / m["steps"]) for done in runs.values())
        rate_r = n * r["steps"] / r["seconds"]
        rate_s = n * s["steps"] / s["seconds"]
        rows.append((n, threads, rate_s / rate_r))
        # Per agent-step CPU time of the calling thread (meaningful with one thread).
        cpu_ratio = (r["cpu"] / r["steps"]) / (s["cpu"] / s["steps"]) if threads == 1 else None
        cpu_text = f"{cpu_ratio:.2f}" if cpu_ratio is not None else "-"
        print(
            f"{n:>7} {threads:>7} {rate_r:>14.3e} {rate_s:>15.3e} {rate_s / rate_r:>6.2f}"
            f" {cpu_text:>9} {str(r['done_at']):>10} {str(s['done_at']):>11}"
            f" {r['max_overlap']:>9.2e} {s['max_overlap']:>10.2e}",
            flush=True,
        )
    one = [ratio for n, t, ratio in rows if t == 1 and n == 250]
    if one:
        print(f"ratio_vs_pyrvo_1thread {one[0]:.2f}")


if __name__ == "__main__":
    main()
