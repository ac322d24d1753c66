"""Results never depend on thread count or agent order (two-phase batch)."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import iavoid

KW = {
    "radius": 0.5,
    "max_speed": 2.0,
    "neighbor_dist": 6.0,
    "max_neighbors": 8,
    "time_horizon": 5.0,
    "dt": 0.25,
}
SOLVERS = {"orca": iavoid.orca, "vo": iavoid.vo, "rvo": iavoid.rvo, "hrvo": iavoid.hrvo}

_CHILD = """
import sys, numpy as np, iavoid
rng = np.random.default_rng(7)
pos = rng.uniform(-30, 30, (3, 700, 2)); vel = rng.uniform(-1, 1, (3, 700, 2))
pref = rng.uniform(-1, 1, (3, 700, 2))
kw = dict(radius=0.5, max_speed=2.0, neighbor_dist=6.0, max_neighbors=8, time_horizon=5.0, dt=0.25)
out = [getattr(iavoid, m)(pos, vel, pref, **kw) for m in ("orca", "vo", "rvo", "hrvo")]
out.append(iavoid.neighbors(pos, 6.0, 8).astype(float))
# One world large enough for the parallel gather back to index order.
big = rng.uniform(0, 1000, (40000, 2)); bvel = rng.uniform(-1, 1, (40000, 2))
out.append(iavoid.orca(big, bvel, -bvel, **kw))
sys.stdout.buffer.write(np.concatenate([o.ravel() for o in out]).tobytes())
"""


def _run_with_threads(n: int) -> bytes:
    env = dict(os.environ, RAYON_NUM_THREADS=str(n))
    return subprocess.run(
        [sys.executable, "-c", _CHILD], env=env, check=True, capture_output=True
    ).stdout


def test_bitwise_identical_for_one_and_two_threads() -> None:
    one = _run_with_threads(1)
    assert len(one) > 0
    for n in (2, 3):
        assert _run_with_threads(n) == one, f"{n} threads"


@settings(max_examples=30, deadline=None)
@given(
    n=st.integers(min_value=2, max_value=40),
    seed=st.integers(min_value=0, max_value=2**32 - 1),
    method=st.sampled_from(sorted(SOLVERS)),
)
def test_permuting_agents_permutes_output(n: int, seed: int, method: str) -> None:
    rng = np.random.default_rng(seed)
    pos = rng.uniform(-10, 10, (n, 2))
    vel = rng.uniform(-1, 1, (n, 2))
    pref = rng.uniform(-1, 1, (n, 2))
    perm = rng.permutation(n)
    solve = SOLVERS[method]
    out = solve(pos, vel, pref, **KW)
    out_p = solve(pos[perm], vel[perm], pref[perm], **KW)
    # Random real coordinates make equal neighbour distances (the only
    # order-dependent tie-break) a probability-zero event.
    assert np.array_equal(out[perm], out_p)
