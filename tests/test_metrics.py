"""Metrics on hand-built trajectories, each number derived by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iavoid.metrics import METRICS, MetricsAccumulator, evaluate, pair_distances


def _line(start: list, velocity: list, steps: int, dt: float = 1.0) -> np.ndarray:
    t = np.arange(steps + 1)[:, None] * dt
    return np.asarray(start)[None, :] + t * np.asarray(velocity)[None, :]


def test_head_on_collision_counts_agents_and_pairs() -> None:
    # Two agents 10 m apart closing at 2 m/s: distances 10, 8, 6, 4, 2, 0 (coincide).
    a = _line([-5.0, 0.0], [1.0, 0.0], 5)
    b = _line([5.0, 0.0], [-1.0, 0.0], 5)
    c = _line([0.0, 50.0], [0.0, 0.0], 5)  # far away, never collides
    traj = np.stack([a, b, c], axis=1)[None]
    m = evaluate(traj, radius=0.5, dt=1.0)
    assert m["collisions"][0] == 2 and m["collision_pairs"][0] == 1
    assert m["min_separation"][0] == 0.0
    assert m["max_separation"][0] == pytest.approx(math.hypot(5.0, 50.0))


def test_collision_threshold_uses_iota() -> None:
    # Separation exactly r_i + r_j - iota is not a collision; a hair less is.
    r, iota = 0.5, 1e-3
    for sep, expected in ((2 * r - iota, 0), (2 * r - iota - 1e-9, 2), (0.9995, 0)):
        traj = np.array([[[[0.0, 0.0], [5.0, 0.0]], [[0.0, 0.0], [sep, 0.0]]]])
        m = evaluate(traj, radius=r, dt=1.0, tolerance=iota)
        assert m["collisions"][0] == expected, sep
    # Heterogeneous radii: 0.2 + 0.9 - iota.
    traj = np.array([[[[0.0, 0.0], [5.0, 0.0]], [[0.0, 0.0], [1.05, 0.0]]]])
    assert evaluate(traj, radius=np.array([0.2, 0.9]), dt=1.0)["collisions"][0] == 2


def test_distinct_agents_counted_once() -> None:
    # Agent 0 brushes agents 1 and 2 at different times; three agents collided, two pairs.
    p0 = np.array([[0.0, 0.0]] * 4)
    p1 = np.array([[5.0, 0.0], [0.5, 0.0], [5.0, 0.0], [5.0, 0.0]])
    p2 = np.array([[0.0, 5.0], [0.0, 5.0], [0.0, 0.5], [0.0, 0.5]])
    traj = np.stack([p0, p1, p2], axis=1)[None]
    m = evaluate(traj, radius=0.5, dt=1.0)
    assert m["collisions"][0] == 3 and m["collision_pairs"][0] == 2


def test_waypoints_time_to_goal_and_path_ratio() -> None:
    # Agent 0: a 3-4-5 dog-leg to (3, 4) via (3, 0): straight reference 5, flown 7.
    p0 = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.0], [3.0, 4.0]])
    # Agent 1: straight to (0, 10) in 2 steps, its only waypoint.
    p1 = np.array([[0.0, 20.0], [0.0, 15.0], [0.0, 10.0], [0.0, 10.0]])
    traj = np.stack([p0, p1], axis=1)[None]
    wps = np.array([[[[3.0, 4.0]], [[0.0, 10.0]]]])
    m = evaluate(traj, radius=0.5, dt=0.5, waypoints=wps, reach_distance=0.1)
    assert m["waypoints"][0] == 2 and m["agents_done"][0] == 2
    assert m["time_to_goal"][0] == pytest.approx(1.0)  # both done at step 2, dt 0.5
    assert m["path_ratio"][0] == pytest.approx((7.0 / 5.0 + 1.0) / 2.0)
    # Two waypoints for agent 0: reference is the polyline 3 + 4 = 7, ratio 1.
    wps2 = np.array([[[[3.0, 0.0], [3.0, 4.0]], [[0.0, 10.0], [0.0, 10.0]]]])
    m2 = evaluate(traj, radius=0.5, dt=0.5, waypoints=wps2, counts=[2, 1], reach_distance=0.1)
    assert m2["waypoints"][0] == 3
    assert m2["path_ratio"][0] == pytest.approx(1.0)


def test_unfinished_run_has_nan_time_and_counts_deadlock() -> None:
    # Agent 0 never moves toward its waypoint (deadlocked); agent 1 keeps closing in.
    steps = 30
    p0 = np.zeros((steps + 1, 2))
    p1 = _line([100.0, 0.0], [-1.0, 0.0], steps)
    traj = np.stack([p0, p1], axis=1)[None]
    wps = np.array([[[[50.0, 0.0]], [[0.0, 0.0]]]])
    m = evaluate(traj, radius=0.5, dt=1.0, waypoints=wps, reach_distance=0.1, deadlock_time=20.0)
    assert math.isnan(m["time_to_goal"][0]) and m["waypoints"][0] == 0
    assert m["deadlocked"][0] == 1  # only agent 0: no progress for 30 s >= 20 s
    assert math.isnan(m["path_ratio"][0])
    m = evaluate(traj, radius=0.5, dt=1.0, waypoints=wps, reach_distance=0.1, deadlock_time=40.0)
    assert m["deadlocked"][0] == 0


def test_orbiting_agent_is_deadlocked() -> None:
    # An agent circling 8 m around its waypoint never improves on its best distance.
    t = np.linspace(0, 4 * np.pi, 101)
    orbit = np.stack([8 * np.cos(t), 8 * np.sin(t)], axis=1)
    traj = orbit[None, :, None, :]
    m = evaluate(traj, radius=0.5, dt=1.0, waypoints=np.zeros((1, 1, 1, 2)), reach_distance=0.6)
    assert m["deadlocked"][0] == 1


def test_batch_axis_is_independent() -> None:
    a = np.stack([_line([-5.0, 0.0], [1.0, 0.0], 5), _line([5.0, 0.0], [-1.0, 0.0], 5)], axis=1)
    b = np.stack([_line([-5.0, 3.0], [1.0, 0.0], 5), _line([5.0, 0.0], [-1.0, 0.0], 5)], axis=1)
    both = evaluate(np.stack([a, b]), radius=0.5, dt=1.0)
    alone = evaluate(b[None], radius=0.5, dt=1.0)
    for k in METRICS:
        assert np.array_equal(both[k][1:], alone[k], equal_nan=True), k
    assert both["collisions"].tolist() == [2, 0]
    assert both["min_separation"][1] == pytest.approx(3.0)


def test_solver_time_and_diagnostics() -> None:
    acc = MetricsAccumulator(np.zeros((2, 2, 2)), np.zeros((2, 2, 1, 2)), [1, 1], 0.5, 0.25)
    info = {
        "threats": np.array([[1, 2], [3, 4]]),
        "threats_skipped": np.array([[0, 1], [0, 0]]),
        "region_empty": np.array([[1, 0], [0, 1]]),
    }
    acc.record_solver(2e-6, None, info, np.array([[True, True], [True, False]]))
    # Run 1 has finished: the next call holds run 0 only.
    first = {k: v[:1] for k, v in info.items()}
    acc.record_solver(4e-6, np.array([0]), first, np.ones((1, 2), dtype=bool))
    m = acc.result()
    assert m["solver_ms_mean"].tolist() == pytest.approx([3e-3, 2e-3])
    assert m["solver_ms_min"].tolist() == pytest.approx([2e-3, 2e-3])
    assert m["solver_ms_max"].tolist() == pytest.approx([4e-3, 2e-3])
    assert m["threats"].tolist() == [6, 3] and m["threats_skipped"].tolist() == [2, 0]
    assert m["region_empty"].tolist() == [2, 0]


def test_pair_distances_diagonal_is_inf() -> None:
    d = pair_distances(np.array([[[0.0, 0.0, 0.0], [1.0, 2.0, 2.0]]]))
    assert d[0, 0, 1] == 3.0 and math.isinf(d[0, 0, 0])


def _brute(traj: np.ndarray, radius: np.ndarray, tolerance: float) -> dict:
    """All-pairs reference over a trajectory (B, T, N, D): collided agents, pairs, extremes."""
    bsz, steps, n, _ = traj.shape
    hit = np.zeros((bsz, n, n), dtype=bool)
    lo = np.full(bsz, np.inf)
    hi = np.full(bsz, -np.inf)
    thr = radius[:, :, None] + radius[:, None, :] - tolerance
    for t in range(steps):
        d = pair_distances(traj[:, t])
        hit |= d < thr
        lo = np.minimum(lo, d.min(axis=(1, 2)))
        hi = np.maximum(hi, np.where(np.isfinite(d), d, -np.inf).max(axis=(1, 2)))
    return {
        "collisions": hit.any(axis=2).sum(axis=1),
        "collision_pairs": np.triu(hit, 1).sum(axis=(1, 2)),
        "min_separation": lo,
        "max_separation": hi,
    }


@settings(max_examples=60, deadline=None)
@given(
    st.integers(1, 3),
    st.integers(1, 40),
    st.sampled_from([2, 3]),
    st.integers(0, 2**32 - 1),
    st.floats(0.0, 0.9),
)
def test_collision_counts_equal_all_pairs_on_random_worlds(
    bsz: int, n: int, dim: int, seed: int, coincident: float
) -> None:
    """The spatial-index metrics against the O(N^2) all-pairs count, bit for bit, on
    random dense worlds with coincident agents (and some that never move: idle)."""
    rng = np.random.default_rng(seed)
    steps = 4
    traj = rng.integers(-6, 6, (bsz, steps, n, dim)).astype(np.float64) * 0.5
    if n > 1:
        dup = rng.random((bsz, n)) < coincident  # agents sitting on agent 0
        for b in range(bsz):
            traj[b][:, dup[b]] = traj[b][:, :1]
        idle = rng.random(n) < 0.3
        traj[:, :, idle] = traj[:, :1, idle]
    radius = rng.uniform(0.1, 0.6, (bsz, n))
    m = evaluate(traj, radius=radius, dt=1.0, tolerance=1e-3)
    want = _brute(traj, radius, 1e-3)
    assert np.array_equal(m["collisions"], want["collisions"])
    assert np.array_equal(m["collision_pairs"], want["collision_pairs"])
    if n > 1:
        assert np.array_equal(m["min_separation"], want["min_separation"])
        assert np.array_equal(m["max_separation"], want["max_separation"])
    else:
        assert np.isinf(m["min_separation"]).all() and np.isnan(m["max_separation"]).all()


def test_simulated_collisions_with_idle_agents_equal_all_pairs() -> None:
    """A real run (agents go idle at their goals): the metrics equal the all-pairs count
    over the recorded trajectory."""
    import iavoid

    res = iavoid.run("ten_agent", "vo", sensing="representative", seed=3, runs=2, steps=200)
    assert res.trajectories is not None and res.separation is not None
    radius = np.broadcast_to(res.scenario.radius, (2, res.scenario.n_agents))
    want = _brute(res.trajectories, np.asarray(radius, dtype=np.float64), res.scenario.tolerance)
    assert np.array_equal(res.metrics["collisions"], want["collisions"])
    assert np.array_equal(res.metrics["collision_pairs"], want["collision_pairs"])
    assert np.array_equal(res.metrics["min_separation"], want["min_separation"])
    per_step = np.stack(
        [
            pair_distances(res.trajectories[:, t]).min(axis=(1, 2))
            for t in range(res.trajectories.shape[1])
        ],
        axis=1,
    )
    assert np.array_equal(res.separation, per_step)


@pytest.mark.parametrize("scale", [1e-170, 1e-150, 1.0, 1e150, 1e160, 1e300])
def test_metrics_are_scale_invariant(scale: float) -> None:
    # Two overlapping agents passing a third: the same counts and ratios at every
    # scale, and separations that scale (squares overflow beyond ~1.3e154).
    t = np.array(
        [
            [
                [[0.0, 0.0], [1.5, 0.0], [10.0, 10.0]],
                [[1.0, 0.0], [2.0, 0.5], [10.0, 12.0]],
                [[2.0, 0.0], [2.5, 1.0], [10.0, 14.0]],
            ]
        ]
    )
    ref = evaluate(t, radius=1.0, dt=1.0, tolerance=1e-3)
    got = evaluate(t * scale, radius=1.0 * scale, dt=1.0, tolerance=1e-3 * scale)
    assert got["collisions"][0] == ref["collisions"][0] == 2
    for k in ("min_separation", "max_separation"):
        assert got[k][0] == pytest.approx(ref[k][0] * scale, rel=1e-12), k
    assert got["path_ratio"][0] == pytest.approx(ref["path_ratio"][0], rel=1e-12)
    d = pair_distances(np.array([[[0.0, 0.0], [3.0, 4.0]]]) * scale)
    assert d[0, 0, 1] == pytest.approx(5.0 * scale, rel=1e-15)


@pytest.mark.parametrize("dim", [2, 3])
def test_norm_exact_in_range_rescued_out_of_range(dim: int) -> None:
    """``_norm`` is sqrt-of-squares bit for bit wherever no square leaves the normal
    range, and the true norm (to rounding) where one over- or underflows; NaN and
    infinite components give NaN and inf."""
    import math

    from iavoid._norm import norm

    rng = np.random.default_rng(dim)
    pool = np.array([0.0, -0.0, 1e-200, -3e-170, 5e-160, 1.5, -2.0, 1e160, -7e200, 1e308])
    v = rng.choice(pool, (40, 9, dim)) * rng.uniform(0.5, 1.5, (40, 9, dim))
    v[0, 0] = 0.0
    v[1, 1, 0], v[2, 2, -1] = np.nan, np.inf
    d = norm(v)
    with np.errstate(over="ignore", under="ignore"):
        plain = np.sqrt(np.sum(v * v, axis=-1))
    for idx in np.ndindex(d.shape):
        x = v[idx]
        if np.isnan(x).any():
            assert np.isnan(d[idx])
        elif np.isinf(x).any():
            assert d[idx] == np.inf
        elif 1e-145 <= plain[idx] < np.inf:
            assert d[idx] == plain[idx]
        elif np.any(x != 0):
            m = np.max(np.abs(x))
            assert d[idx] == m * np.sqrt(np.sum((x / m) ** 2))  # the rescue's formula
            assert d[idx] == pytest.approx(math.hypot(*x), rel=1e-15, abs=0.0)
        else:
            assert d[idx] == 0.0
    # Leading shapes: one vector, empty batches; a longer axis takes numpy's path.
    assert norm(np.array([3.0, 4.0])).shape == () and float(norm(np.array([3.0, 4.0]))) == 5.0
    assert norm(np.zeros((0, 4, dim))).shape == (0, 4)
    long = rng.uniform(-1, 1, (6, 9))
    assert np.array_equal(norm(long), np.sqrt(np.sum(long * long, axis=-1)))


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([2, 3]))
def test_native_update_is_the_numpy_definition(seed: int, dim: int) -> None:
    """The per-agent part of ``update`` (one native pass) against its numpy
    definition: path length, progress toward the waypoint (reset on a new one),
    done times; some runs left out of some steps."""
    rng = np.random.default_rng(seed)
    b, n, w, steps, dt, progress = 3, 6, 3, 25, 0.5, 0.1
    p = rng.normal(0, 4, (b, n, dim))
    wps = rng.normal(0, 4, (b, n, w, dim))
    acc = MetricsAccumulator(p, wps, [w] * n, 0.3, dt, progress=progress)
    last, path = p.copy(), np.zeros((b, n))
    best, last_progress = np.full((b, n), np.inf), np.zeros((b, n))
    reached, done, done_time = (
        np.zeros((b, n), int),
        np.zeros((b, n), bool),
        np.full((b, n), np.nan),
    )
    index = np.zeros((b, n), dtype=np.int64)
    for t in range(1, steps + 1):
        runs = None if t % 3 else np.array([0, 2])
        r = slice(None) if runs is None else runs
        p = p + rng.normal(0, 0.5, p.shape)
        index = np.minimum(index + (rng.uniform(size=(b, n)) < 0.15), w)
        now_done = index >= w
        gap = rng.uniform(0, 10, (b, n))
        time = t * dt
        acc.update(p[r], index[r], now_done[r], gap[r], runs=runs)
        # The definition, in numpy.
        path[r] += np.sqrt(np.sum((p[r] - last[r]) ** 2, axis=-1))
        last[r] = p[r]
        new_wp = index[r] != reached[r]
        b0 = np.where(new_wp, np.inf, best[r])
        improved = (gap[r] < b0 - progress) | new_wp
        best[r] = np.where(improved, np.minimum(b0, gap[r]), b0)
        last_progress[r] = np.where(improved, time, last_progress[r])
        reached[r] = index[r]
        done_time[r] = np.where(now_done[r] & ~done[r], time, done_time[r])
        done[r] = now_done[r]
    for name, want in (
        ("path", path),
        ("best", best),
        ("last_progress", last_progress),
        ("waypoints_reached", reached),
        ("done", done),
        ("done_time", done_time),
        ("last", last),
    ):
        assert np.array_equal(getattr(acc, name), want, equal_nan=True), name
