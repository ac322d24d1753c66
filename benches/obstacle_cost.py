"""Per-agent decision cost with static obstacles nearby against the cost without
(issue 17's speed target: 4 nearby obstacle edges at most 2x), each method, through
the observation API (``iavoid.avoid``), one thread.

B worlds of one deciding agent at the origin with K neighbours each (random, 2-8 m
away, closing); with obstacles: in 2D four walls 2-4 m around it (four facing edges),
in 3D four boxes. The time per agent is the best of ``--repeat`` calls over B agents.

    python benches/obstacle_cost.py [--worlds 4000] [--neighbors 10] [--repeat 5]
"""

from __future__ import annotations

import argparse
import os
import time
from typing import Any, Dict, List

import numpy as np

os.environ.setdefault("RAYON_NUM_THREADS", "1")

import iavoid  # noqa: E402

WALLS_2D: List[np.ndarray] = [
    np.array([[2.0, -1.5], [2.0, 1.5]]),
    np.array([[-2.5, 1.0], [-2.5, -1.0]]),
    np.array([[-1.0, 3.0], [1.0, 3.0]]),
    np.array([[1.5, -4.0], [-1.5, -4.0]]),
]
BOXES_3D: List[np.ndarray] = []
for lo, hi in (
    ((2.0, -1.5, -1.0), (2.4, 1.5, 1.0)),
    ((-2.9, -1.0, -1.0), (-2.5, 1.0, 1.0)),
    ((-1.0, 3.0, -1.0), (1.0, 3.4, 1.0)),
    ((-1.5, -4.4, -1.0), (1.5, -4.0, 1.0)),
):
    xs, ys, zs = (lo[0], hi[0]), (lo[1], hi[1]), (lo[2], hi[2])
    BOXES_3D.append(np.array([[x, y, z] for x in xs for y in ys for z in zs]))


def observations(b: int, k: int, dim: int, seed: int = 0) -> Dict[str, Any]:
    rng = np.random.default_rng(seed)
    direction = rng.normal(size=(b, 1, k, dim))
    direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
    rel_p = direction * rng.uniform(2.0, 8.0, size=(b, 1, k, 1))
    rel_v = -rel_p / 4.0 + rng.normal(scale=0.3, size=rel_p.shape)
    v = np.zeros((b, 1, dim))
    v[..., 0] = 1.0
    box = lambda a: np.stack([a, a], axis=-1)  # noqa: E731
    return {
        "velocity": box(v),
        "pref_velocity": v.copy(),
        "rel_position": box(rel_p),
        "rel_velocity": box(rel_v),
        "neighbor_radius": box(np.full((b, 1, k), 0.5)),
        "mask": np.ones((b, 1, k), dtype=bool),
        "position": np.zeros((b, 1, dim)),
    }


def per_agent(method: str, obs: Dict[str, Any], obstacles: Any, repeat: int) -> float:
    o = iavoid.Observations(**obs)
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        iavoid.avoid(method, o, radius=0.5, max_speed=2.0, dt=0.25, obstacles=obstacles)
        best = min(best, time.perf_counter() - t0)
    return best / obs["velocity"].shape[0]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worlds", type=int, default=4000)
    ap.add_argument("--neighbors", type=int, default=10)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    print("| dim | method | without (us/agent) | with 4 obstacles (us/agent) | ratio |")
    print("|---|---|---|---|---|")
    for dim, obstacles in ((2, WALLS_2D), (3, BOXES_3D)):
        obs = observations(args.worlds, args.neighbors, dim)
        for method in iavoid.METHODS:
            if dim == 3 and method in ("rvo", "hrvo"):
                continue
            try:
                bare = per_agent(method, obs, None, args.repeat)
                walled = per_agent(method, obs, obstacles, args.repeat)
            except iavoid.InvalidArgumentError as e:
                print(f"| {dim}D | {method} | - | {e} | - |")
                continue
            print(
                f"| {dim}D | {method} | {1e6 * bare:.2f} | {1e6 * walled:.2f} "
                f"| {walled / bare:.2f} |"
            )


if __name__ == "__main__":
    main()
