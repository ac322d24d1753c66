"""A stand-in for ``iavoid.run`` with the same contract, for harness tests that must not
depend on the solvers: each run's metrics are a pure function of its seed (drawn from
``SeedSequence([seed, 0])``, as ``iavoid.run`` does), the timing columns are real
wall-clock measurements (so they differ between executions, like the real ones), and
each run costs ``delay`` seconds so a subprocess lives long enough to be killed."""

from __future__ import annotations

import time
from typing import Any, Optional, Sequence

import numpy as np
import pandas as pd

METRICS = (
    "collisions",
    "min_separation",
    "waypoints",
    "time_to_goal",
    "solver_ms_mean",
    "solver_ms_min",
    "solver_ms_max",
)

CALLS: list[int] = []


class _Result:
    def __init__(self, frame: pd.DataFrame) -> None:
        self.frame = frame

    def summary(self) -> pd.DataFrame:
        return self.frame


def run(
    scenario: str,
    method: str,
    sensing: str = "representative",
    seed: Sequence[int] = (0,),
    runs: Optional[int] = None,
    steps: Optional[int] = None,
    record: bool = True,
    delay: float = 0.0,
    **_: Any,
) -> _Result:
    CALLS.append(len(seed))
    rows = []
    for r, s in enumerate(seed):
        t0 = time.perf_counter()
        g = np.random.default_rng(np.random.SeedSequence([int(s), 0]))
        limit = 1000 if steps is None else steps
        rows.append(
            {
                "scenario": scenario,
                "method": method,
                "sensing": sensing,
                "run": r,
                "seed": int(s),
                "collisions": float(g.integers(0, 4)),
                "min_separation": float(g.random() * 3.0),
                "waypoints": float(g.integers(0, 5)),
                "time_to_goal": float(g.random() * limit) if g.random() > 0.2 else float("nan"),
            }
        )
        if delay:
            time.sleep(delay)
        ms = (time.perf_counter() - t0) * 1e3
        rows[-1].update({"solver_ms_mean": ms, "solver_ms_min": ms / 2, "solver_ms_max": ms * 2})
    return _Result(pd.DataFrame(rows))


def slow_run(*args: Any, **kwargs: Any) -> _Result:
    kwargs.setdefault("delay", 0.02)
    return run(*args, **kwargs)
