"""The simulation layer against the bare solver loop, measured in the same run.

Each case times a peer and the simulation on the same world, in alternating rounds
(the fastest round of each counts: a shared machine only ever adds time), and prints
the ratio ``simulation / peer`` with the issue's target:

* ``circle_orca_ideal``: ``iavoid.Simulation("rvo_circle", "orca", "ideal")`` stepping
  S steps against a bare numpy loop calling ``iavoid.orca`` (the world step: neighbour
  search and decisions in Rust) and integrating ``p += dt v`` on the same 250 agents
  (target <= 3x);
* ``circle_ia_representative``: the same with IA and representative sensing against
  the same bare ``iavoid.orca`` loop (target <= 8x);
* ``crowd``: one step of ``crowd:N`` (default N = 100 000) with ORCA and representative
  sensing against one bare ``iavoid.orca`` world step on the same positions (target
  <= 2x);
* ``scale``: the step time of ``crowd:N`` with ORCA and representative sensing over N
  (``--scale 1000,10000,100000,1000000``), with the resident memory the simulation
  added per agent (unrecorded state: the target is <= 1 kB per agent, and a step of
  10^6 agents <= 2 s on 2 cores) and the peak of one step's numpy temporaries per agent
  (tracemalloc); each row also gives the step's process CPU time and the calling
  thread's (the Python layer and numpy run on it alone, the solvers on the pool).

The thread count is RAYON_NUM_THREADS (the issue's first two targets are for 1 thread).
Times are wall clock (``time.perf_counter``), or with ``--clock cpu`` the process's CPU
time (``time.process_time``: on one thread the same as wall clock on an idle machine,
and far less disturbed on a shared one; not meaningful for several threads).  The
simulation cases also print the share of their time spent in the solver call itself
(``solver`` x: the solver's time over the peer's; wall clock only), which bounds what
the Python layer can reach.

Usage: RAYON_NUM_THREADS=1 python benches/simulation.py [--steps 200] [--rounds 3]
       [--crowd 100000] [--scale 1000,10000,100000] [--only circle,crowd,scale]
       [--clock wall|cpu]
"""

from __future__ import annotations

import argparse
import gc
import os
import time
import tracemalloc
from typing import Callable, Dict, List

import numpy as np

import iavoid
from iavoid import scenarios

#: The clock every case reads (``--clock``).
clock: Callable[[], float] = time.perf_counter

#: Seconds spent in the solver call by the latest simulation round of each case.
SOLVER: Dict[str, float] = {}


def bare_orca_loop(name: str, steps: int) -> Callable[[], float]:
    """A bare loop: ``iavoid.orca`` world steps on the scenario, ``p += dt v``."""
    sc = scenarios.get(name)
    params = dict(sc.solver_params.get("orca", {}))

    def go() -> float:
        p = np.array(sc.positions, dtype=np.float64)
        v = np.zeros_like(p)
        goal = sc.waypoints[:, 0]
        out = np.empty_like(p)
        t0 = clock()
        for _ in range(steps):
            to_goal = goal - p
            dist = np.sqrt(np.sum(to_goal * to_goal, axis=-1, keepdims=True))
            pref = np.where(dist > 1.0, to_goal / np.maximum(dist, 1e-300), to_goal)
            pref *= sc.pref_speed[:, None]
            iavoid.orca(
                p,
                v,
                pref,
                radius=sc.radius,
                max_speed=sc.max_speed,
                neighbor_dist=sc.neighbor_dist,
                max_neighbors=sc.max_neighbors,
                dt=sc.dt,
                out=out,
                **params,
            )
            v, out = out, v
            p += sc.dt * v
        return clock() - t0

    return go


def solver_seconds(sim: iavoid.Simulation) -> float:
    """Wall time the simulation spent in its solver calls so far."""
    m = sim.result().metrics
    calls = sim.steps
    return float(m["solver_ms_mean"][0]) * 1e-3 * sim.positions.shape[1] * calls


def simulation_loop(name: str, method: str, sensing: str, steps: int) -> Callable[[], float]:
    def go() -> float:
        sim = iavoid.Simulation(name, method, sensing, seed=0, record=False, steps=steps)
        t0 = clock()
        sim.step(steps)
        t = clock() - t0
        SOLVER[f"{name}/{method}/{sensing}"] = solver_seconds(sim)
        return t

    return go


def best_of(fns: Dict[str, Callable[[], float]], rounds: int) -> Dict[str, float]:
    """Each function's fastest time over ``rounds`` alternating rounds."""
    best = {k: float("inf") for k in fns}
    for _ in range(rounds):
        for k, f in fns.items():
            gc.collect()
            best[k] = min(best[k], f())
    return best


def report(
    case: str, peer: str, t_peer: float, t_sim: float, target: float, solver: float = 0.0
) -> None:
    ratio = t_sim / t_peer
    verdict = "ok" if ratio <= target else "over"
    # The solver's share is timed by the simulation's wall clock: shown against a
    # wall-clock peer only.
    share = f"; solver {solver / t_peer:.2f}x" if clock is time.perf_counter else ""
    print(
        f"{case:28s} peer {peer} {t_peer * 1e3:9.1f} ms  simulation {t_sim * 1e3:9.1f} ms  "
        f"ratio {ratio:6.2f}x  (target <= {target:g}x: {verdict}{share})",
        flush=True,
    )


def crowd_step(n: int) -> Dict[str, Callable[[], float]]:
    """One representative ORCA step of crowd:n and one bare iavoid.orca world step."""
    sc = scenarios.get(f"crowd:{n}")
    sim = iavoid.Simulation(sc, "orca", "representative", seed=0, record=False)
    sim.step()  # the first step pays one-off set-up (buffers, caches)
    p = np.array(sim.positions)
    v = np.array(sim.velocities)
    pref = np.broadcast_to(sc.pref_speed[:, None], p.shape) * 0.7
    out = np.empty_like(p)
    params = dict(sc.solver_params.get("orca", {}))

    def bare() -> float:
        t0 = clock()
        iavoid.orca(
            p,
            v,
            pref,
            radius=sc.radius,
            max_speed=sc.max_speed,
            neighbor_dist=sc.neighbor_dist,
            max_neighbors=sc.max_neighbors,
            dt=sc.dt,
            out=out,
            **params,
        )
        return clock() - t0

    def step() -> float:
        before = solver_seconds(sim)
        t0 = clock()
        sim.step()
        t = clock() - t0
        SOLVER["crowd"] = solver_seconds(sim) - before
        return t

    return {"bare": bare, "step": step}


def rss_kib() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") // 1024


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--crowd", type=int, default=100_000)
    ap.add_argument("--scale", default="1000,10000,100000")
    ap.add_argument("--only", default="circle,crowd,scale")
    ap.add_argument("--clock", choices=("wall", "cpu"), default="wall")
    args = ap.parse_args()
    global clock
    clock = time.process_time if args.clock == "cpu" else time.perf_counter
    only = set(args.only.split(","))
    threads = os.environ.get("RAYON_NUM_THREADS", "all")
    print(
        f"RAYON_NUM_THREADS={threads}, {args.rounds} alternating rounds, best counts, "
        f"{args.clock} clock, load average {os.getloadavg()[0]:.1f}"
    )
    if "circle" in only:
        t = best_of(
            {
                "bare": bare_orca_loop("rvo_circle", args.steps),
                "orca": simulation_loop("rvo_circle", "orca", "ideal", args.steps),
                "ia": simulation_loop("rvo_circle", "ia", "representative", args.steps),
            },
            args.rounds,
        )
        peer = f"(bare iavoid.orca loop, {args.steps} steps)"
        solver = SOLVER["rvo_circle/orca/ideal"], SOLVER["rvo_circle/ia/representative"]
        report("circle_orca_ideal", peer, t["bare"], t["orca"], 3.0, solver[0])
        report("circle_ia_representative", peer, t["bare"], t["ia"], 8.0, solver[1])
    if "crowd" in only:
        fns = crowd_step(args.crowd)
        t = best_of(fns, args.rounds)
        peer = "(bare iavoid.orca step)"
        report(f"crowd:{args.crowd} step", peer, t["bare"], t["step"], 2.0, SOLVER["crowd"])
    if "scale" in only:
        rows: List[str] = []
        for n in [int(x) for x in args.scale.split(",") if x]:
            gc.collect()
            before = rss_kib()
            sc = scenarios.get(f"crowd:{n}")
            sim = iavoid.Simulation(sc, "orca", "representative", seed=0, record=False)
            sim.step()
            times, cpu, main = [], [], []
            for _ in range(args.rounds):
                t0, c0, m0 = clock(), time.process_time(), time.thread_time()
                sim.step()
                times.append(clock() - t0)
                cpu.append(time.process_time() - c0)
                main.append(time.thread_time() - m0)
            per_agent = (rss_kib() - before) * 1024 / n
            # The peak of one step's numpy temporaries (traced apart from the timing).
            tracemalloc.start()
            base = tracemalloc.get_traced_memory()[0]
            sim.step()
            peak = (tracemalloc.get_traced_memory()[1] - base) / n
            tracemalloc.stop()
            step = min(times)
            # On a shared machine the CPU times bound what the step costs on idle cores:
            # the calling thread's (numpy, the Python layer) runs alone, the solver
            # pool's (the rest of the process) is spread over the threads.
            rows.append(
                f"crowd:{n:<8d} step {step * 1e3:9.1f} ms  {step / n * 1e9:7.0f} ns/agent  "
                f"cpu {min(cpu) * 1e3:9.1f} ms (calling thread {min(main) * 1e3:9.1f} ms)  "
                f"resident {per_agent:7.0f} B/agent  step peak {peak:7.0f} B/agent"
            )
            print(rows[-1], flush=True)
            del sim, sc
            scenarios._CACHE.clear()


if __name__ == "__main__":
    main()
