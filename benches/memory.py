"""Memory of an ORCA 2D world step beyond the caller's arrays, in bytes per agent.

Seeded uniform worlds (5 m spacing, RVO2's Circle parameters, as in
``python_overhead.py``). The peak resident set size (``ru_maxrss``) is read
after everything is loaded and the inputs exist, then after a few calls with
``out=`` (no result array) and a few without: the growth divided by N is
what a step costs on top of the inputs: the Rust copies of the inputs (a
process-wide pool), the neighbour index, neighbour lists, per-thread scratch
and, in the second figure, the 16 B/agent result array. The issue's target:
at most 200 B/agent at 100 000 agents. Each N runs in a fresh process (peak
RSS never shrinks). Prints a table and ``memory_bytes_per_agent_max X``.

Usage: python benches/memory.py [--agents 100000,1000000]
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys

import numpy as np

KW = dict(
    radius=1.5, max_speed=2.0, neighbor_dist=15.0, max_neighbors=10, time_horizon=10.0, dt=0.25
)


def peak_kib() -> int:
    """Peak resident set size of this process so far (KiB on Linux)."""
    return int(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)


def worker(n: int) -> dict[str, float]:
    import iavoid

    rng = np.random.default_rng(7)
    side = 5.0 * np.sqrt(n)
    pos = rng.uniform(0.0, side, size=(n, 2))
    ang = rng.uniform(0.0, 2 * np.pi, size=n)
    vel = np.stack([np.cos(ang), np.sin(ang)], axis=-1) * rng.uniform(0.0, 2.0, size=n)[:, None]
    pref = np.stack([np.cos(ang + 1.0), np.sin(ang + 1.0)], axis=-1)
    out = np.empty_like(pos)
    iavoid.orca(pos[:10], vel[:10], pref[:10], **KW)  # the extension and its pool loaded
    before = peak_kib()
    for _ in range(3):
        iavoid.orca(pos, vel, pref, out=out, **KW)
    with_out = peak_kib()
    for _ in range(3):
        iavoid.orca(pos, vel, pref, **KW)
    with_result = peak_kib()
    return {
        "with_out": (with_out - before) * 1024 / n,
        "with_result": (with_result - before) * 1024 / n,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--agents", default="100000")
    ap.add_argument("--worker", type=int, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker is not None:
        print(json.dumps(worker(args.worker)))
        return
    print(f"{'agents':>8} {'B/agent (out=)':>15} {'B/agent (+result)':>18}")
    worst = 0.0
    for n in (int(a) for a in args.agents.split(",")):
        cmd = [sys.executable, __file__, "--worker", str(n)]
        res = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
        worst = max(worst, res["with_result"])
        print(f"{n:>8} {res['with_out']:>15.0f} {res['with_result']:>18.0f}")
    print(f"memory_bytes_per_agent_max {worst:.0f}")


if __name__ == "__main__":
    main()
