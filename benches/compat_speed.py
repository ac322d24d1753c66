"""The compatibility shims and the vectorised environment: agent-steps/s.

1. RVO2's Circle with 250 agents through pyrvo's API, the same code on real
   pyrvo 0.4.3 and on ``iavoid.compat.pyrvo`` (and on ``iavoid.compat.rvo2``
   through Python-RVO2's names): per step, one ``set_agent_pref_velocity``
   and one ``get_agent_position`` per agent plus ``do_step``, all timed (the
   per-agent Python calls bound both). Then the shim's batch extras
   (``set_agent_pref_velocities(array)``, ``positions``): what is left once
   the per-agent calls are gone. Engines alternate over ``--rounds`` rounds;
   each one's fastest counts (timeit's rule).
2. ``iavoid.env.CrowdVectorEnv`` with B = 64 worlds x 10 agents
   (``concentric:10``, ORCA, representative sensing), random actions:
   vector steps/s and agent-steps/s.

Prints one ``ratio`` line per shim (shim agent-steps/s / pyrvo's).
Times are wall clock, or with ``--clock cpu`` the process's CPU time (on a
loaded machine the steadier figure; with several threads it sums them, so
set RAYON_NUM_THREADS=1 to compare with single-threaded pyrvo).
Usage: python benches/compat_speed.py [--steps 300] [--rounds 3] [--worlds 64]
       [--clock wall|cpu]
"""

from __future__ import annotations

import argparse
import time
from typing import Any, Callable

import numpy as np

N, DT = 250, 0.25

#: The clock every case reads (``--clock``).
clock: Callable[[], float] = time.perf_counter


def goals_of(sim: Any, n: int) -> np.ndarray:
    a = 2.0 * np.pi * np.arange(n) / n
    ring = 200.0 * np.stack([np.cos(a), np.sin(a)], axis=1)
    for p in ring:
        sim.add_agent(tuple(p))
    return -ring


def per_agent(module: Any, steps: int) -> float:
    """Agent-steps/s of Circle through pyrvo's per-agent calls."""
    sim = module.RVOSimulator()
    sim.set_time_step(DT)
    sim.set_agent_defaults(15.0, 10, 10.0, 10.0, 1.5, 2.0)
    goals = goals_of(sim, N)
    gx, gy = goals[:, 0].tolist(), goals[:, 1].tolist()
    pos = [sim.get_agent_position(i) for i in range(N)]
    t0 = clock()
    for _ in range(steps):
        for i in range(N):
            p = pos[i]
            dx, dy = gx[i] - p.x, gy[i] - p.y
            d = (dx * dx + dy * dy) ** 0.5
            if d > 1.0:
                dx, dy = dx / d, dy / d
            sim.set_agent_pref_velocity(i, (dx, dy))
        sim.do_step()
        pos = [sim.get_agent_position(i) for i in range(N)]
    return N * steps / (clock() - t0)


def per_agent_rvo2(steps: int) -> float:
    """The same through Python-RVO2's names (tuples instead of Vector2)."""
    import iavoid.compat.rvo2 as rvo2

    sim = rvo2.PyRVOSimulator(DT, 15.0, 10, 10.0, 10.0, 1.5, 2.0)
    a = 2.0 * np.pi * np.arange(N) / N
    ring = 200.0 * np.stack([np.cos(a), np.sin(a)], axis=1)
    for p in ring:
        sim.addAgent(tuple(p))
    gx, gy = (-ring[:, 0]).tolist(), (-ring[:, 1]).tolist()
    pos = [sim.getAgentPosition(i) for i in range(N)]
    t0 = clock()
    for _ in range(steps):
        for i in range(N):
            x, y = pos[i]
            dx, dy = gx[i] - x, gy[i] - y
            d = (dx * dx + dy * dy) ** 0.5
            if d > 1.0:
                dx, dy = dx / d, dy / d
            sim.setAgentPrefVelocity(i, (dx, dy))
        sim.doStep()
        pos = [sim.getAgentPosition(i) for i in range(N)]
    return N * steps / (clock() - t0)


def batch(steps: int) -> float:
    """The shim's batch extras: one array in, one array out per step."""
    import iavoid.compat.pyrvo as shim

    sim = shim.RVOSimulator()
    sim.set_time_step(DT)
    sim.set_agent_defaults(15.0, 10, 10.0, 10.0, 1.5, 2.0)
    goals = goals_of(sim, N)
    pos = sim.positions
    t0 = clock()
    for _ in range(steps):
        g = goals - pos
        d = np.sqrt(np.einsum("ij,ij->i", g, g))[:, None]
        sim.set_agent_pref_velocities(np.where(d > 1.0, g / np.maximum(d, 1e-300), g))
        sim.do_step()
        pos = sim.positions
    return N * steps / (clock() - t0)


def vector_env(worlds: int, steps: int) -> tuple[float, float]:
    from iavoid.env import CrowdVectorEnv

    env = CrowdVectorEnv(worlds, "concentric:10", method="orca", max_steps=10**9)
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(steps)]
    t0 = clock()
    for a in actions:
        env.step(a)
    rate = steps / (clock() - t0)
    return rate, rate * worlds * env.worlds.n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--worlds", type=int, default=64)
    ap.add_argument("--clock", choices=("wall", "cpu"), default="wall")
    args = ap.parse_args()
    global clock
    clock = time.process_time if args.clock == "cpu" else time.perf_counter
    import pyrvo

    import iavoid.compat.pyrvo as shim

    engines: dict[str, Callable[[], float]] = {
        "pyrvo 0.4.3 (per-agent calls)": lambda: per_agent(pyrvo, args.steps),
        "iavoid.compat.pyrvo (per-agent calls)": lambda: per_agent(shim, args.steps),
        "iavoid.compat.rvo2 (per-agent calls)": lambda: per_agent_rvo2(args.steps),
        "iavoid.compat.pyrvo (batch extras)": lambda: batch(args.steps),
    }
    best = dict.fromkeys(engines, 0.0)
    for _ in range(args.rounds):
        for name, fn in engines.items():
            best[name] = max(best[name], fn())
    print(
        f"Circle {N} agents, {args.steps} steps, best of {args.rounds} rounds "
        f"({args.clock} clock, agent-steps/s):"
    )
    for name, rate in best.items():
        print(f"  {name:40s} {rate:12,.0f}")
    base = best["pyrvo 0.4.3 (per-agent calls)"]
    for name in list(engines)[1:]:
        print(f"ratio {name} / pyrvo: {best[name] / base:.2f}x")
    steps = max(20, args.steps // 5)
    vec, agents = max((vector_env(args.worlds, steps) for _ in range(args.rounds)))
    print(
        f"CrowdVectorEnv B={args.worlds} x 10 agents: {vec:,.1f} vector steps/s, "
        f"{agents:,.0f} agent-steps/s"
    )


if __name__ == "__main__":
    main()
