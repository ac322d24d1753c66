"""crowd:N / crowd3d:N: uniform density whatever N, random goals, deterministic."""

from __future__ import annotations

import numpy as np
import pytest

import iavoid
from iavoid import scenarios
from iavoid.metrics import pair_distances


@pytest.mark.parametrize("name, dim, pitch", [("crowd", 2, 4.0), ("crowd3d", 3, 5.0)])
def test_crowd_density_spacing_and_goals(name: str, dim: int, pitch: float) -> None:
    for n in (2, 50, 700):
        sc = scenarios.get(f"{name}:{n}")
        assert (sc.n_agents, sc.dim) == (n, dim)
        p = sc.positions
        # Lattice pitch jittered by at most 30 %: never closer than 40 % of the pitch.
        assert pair_distances(p[None]).min() >= 0.4 * pitch - 1e-9
        # Fixed density: the bounding box holds about one lattice cell per agent.
        side = int(np.ceil(n ** (1 / dim) - 1e-9))
        while side**dim < n:
            side += 1
        extent = p.max(axis=0) - p.min(axis=0)
        assert np.all(extent <= (side - 1 + 0.6) * pitch + 1e-9)
        half = (0.5 * (side - 1) + 0.3) * pitch
        goals = sc.waypoints[:, 0]
        assert np.all(np.abs(goals) <= half) and sc.waypoint_counts.tolist() == [1] * n
        assert np.all(sc.velocities == 0.0)
    # Deterministic per N; different N are different worlds.
    a, b = scenarios.crowd(30, dim=dim), scenarios.crowd(30, dim=dim)
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.waypoints, b.waypoints)
    assert not np.array_equal(scenarios.crowd(31, dim=dim).positions[:30], a.positions)


def test_crowd_runs_and_rejects_bad_sizes() -> None:
    r = iavoid.run("crowd:200", "orca", sensing="ideal", steps=20, seed=1)
    # Dense random-goal traffic: ORCA's contacts stay shallow (radius 0.5 m each).
    assert r.steps == 20 and r.metrics["min_separation"][0] > 0.9
    r3 = iavoid.run("crowd3d:64", "vo", sensing="representative", steps=5, seed=1)
    assert r3.trajectories is not None and r3.trajectories.shape == (1, 6, 64, 3)
    assert "crowd:N" in scenarios.names() and "crowd3d:N" in scenarios.names()
    for bad in ("crowd:1", "crowd:x"):
        with pytest.raises(ValueError):
            scenarios.get(bad)
    with pytest.raises(ValueError, match="dim"):
        scenarios.crowd(10, dim=4)
