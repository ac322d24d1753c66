"""Per-run metrics, accumulated step by step over ``(B worlds, N agents)``.

The simulation feeds a :class:`MetricsAccumulator` after every step, so nothing needs
the whole trajectory (memory stays flat in the number of steps); :func:`evaluate`
runs the same accumulator over a recorded trajectory, which is how the metrics are
tested on hand-built paths.

Per run (arrays of shape ``(B,)``):

``collisions``
    distinct agents that at some step were closer than ``r_i + r_j - iota`` to another
    agent (centre to centre, iota = the scenario tolerance, 1e-3 m in the thesis;
    this is the thesis's count: 3.94 collisions among ten agents is its "39.4 %").
``collision_pairs``
    distinct pairs that ever collided.
``min_separation`` / ``max_separation``
    the smallest / largest centre-to-centre distance between any two agents over the run.
``waypoints``
    waypoints reached, summed over agents.
``agents_done``
    agents that reached their last waypoint.
``time_to_goal``
    time (s) at which the last agent reached its last waypoint; NaN if some never did.
``path_ratio``
    mean over the agents that finished of (distance flown) / (start -> waypoints polyline
    length); NaN if none finished.
``deadlocked``
    agents not done at the end whose distance to their current waypoint has not
    improved by ``progress`` metres for ``deadlock_time`` seconds.
``solver_ms_mean`` / ``solver_ms_min`` / ``solver_ms_max``
    wall time of the avoidance call divided by the agents in the call (ms per agent
    decision); all worlds of a batched call share it.
``threats`` / ``threats_skipped`` / ``region_empty``
    the solver's diagnostics summed over the agent-steps of the run (agents not yet
    done).

>>> import numpy as np
>>> traj = np.array([[[[0.0, 0.0], [3.0, 0.0]], [[0.0, 0.0], [0.9, 0.0]]]])  # (B, T, N, D)
>>> m = evaluate(traj, radius=0.5, dt=1.0)
>>> int(m["collisions"][0]), float(m["min_separation"][0])
(2, 0.9)
"""

from __future__ import annotations

import math
from typing import Dict, Optional, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from iavoid._native import metrics_step as _metrics_step
from iavoid._native import proximity as _proximity
from iavoid._norm import norm as _norm

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

#: Column order of :meth:`MetricsAccumulator.result` (and of ``Result.summary()``).
METRICS = (
    "collisions",
    "collision_pairs",
    "min_separation",
    "max_separation",
    "waypoints",
    "agents_done",
    "time_to_goal",
    "path_ratio",
    "deadlocked",
    "solver_ms_mean",
    "solver_ms_min",
    "solver_ms_max",
    "threats",
    "threats_skipped",
    "region_empty",
)


def pair_distances(positions: FloatArray) -> FloatArray:
    """Centre-to-centre distances ``(B, N, N)`` of positions ``(B, N, D)``; inf on the diagonal.

    The O(N^2) reference: the accumulator uses :func:`proximity` instead.

    >>> float(pair_distances(np.array([[[0.0, 0.0], [3.0, 4.0]]]))[0, 0, 1])
    5.0
    """
    diff = positions[:, :, None, :] - positions[:, None, :, :]
    dist = _norm(diff)
    n = positions.shape[1]
    dist[:, np.arange(n), np.arange(n)] = np.inf
    return np.asarray(dist, dtype=np.float64)


def proximity(
    positions: FloatArray,
    radius: ArrayLike,
    tolerance: float,
    at_least: Optional[FloatArray] = None,
) -> Tuple[IntArray, FloatArray, FloatArray]:
    """Colliding pairs and separations of worlds ``(B, N, D)``, from one k-d tree per world.

    Returns ``(pairs, min_sep, max_sep)``: ``pairs`` (P, 3) rows ``(world, i, j)``, ``i < j``,
    of every pair closer than ``r_i + r_j - tolerance`` (centre to centre); ``min_sep`` /
    ``max_sep`` (B,) the smallest / largest pair distance (inf / NaN for fewer than two
    agents).  The same numbers as :func:`pair_distances`, in O(N log N).  With
    ``at_least`` (B,) (a running maximum; NaN: none) ``max_sep`` is ``max(at_least,
    largest pair distance)``, the same number found faster when the largest distance is
    below it.

    >>> pairs, lo, hi = proximity(np.array([[[0.0, 0.0], [0.9, 0.0], [5.0, 0.0]]]), 0.5, 1e-3)
    >>> pairs.tolist(), lo.tolist(), hi.tolist()
    ([[0, 0, 1]], [0.9], [5.0])
    """
    # The index works with squared distances, which overflow beyond ~1.3e154 and
    # underflow below ~1e-154: such worlds are scaled by a power of two (exact).
    top = float(np.abs(positions).max(initial=0.0))
    scale = 1.0
    if np.isfinite(top) and (top > 2.0**500 or 0.0 < top < 2.0**-500):
        scale = math.ldexp(1.0, -math.frexp(top)[1])
    if scale == 1.0:
        out = _proximity(positions, radius, tolerance, at_least)
        return out["pairs"], out["min_separation"], out["max_separation"]
    r = np.asarray(radius, dtype=np.float64) * scale
    floor = None
    if at_least is not None:
        floor = np.asarray(at_least, dtype=np.float64) * scale
        floor = np.where(np.isfinite(floor), floor, np.nan)  # (no floor past overflow)
    out = _proximity(np.asarray(positions) * scale, r, tolerance * scale, floor)
    return out["pairs"], out["min_separation"] / scale, out["max_separation"] / scale


def min_pair_separation(positions: FloatArray) -> FloatArray:
    """The smallest distance between two agents of each world, ``(B,)`` (inf if N < 2)."""
    return proximity(positions, 0.0, 0.0)[1]


class MetricsAccumulator:
    """Running per-run metrics (see the module docstring for each one).

    Args:
        positions: (B, N, D) initial positions.
        waypoints: (B, N, W, D) waypoints; ``counts`` (N,) how many each agent uses.
        radius: (N,) or (B, N) agent radii.
        dt: the step (s).
        tolerance: iota (m).
        deadlock_time: seconds without progress that make a not-done agent deadlocked.
        progress: metres the waypoint distance must improve by to count as progress.
    """

    def __init__(
        self,
        positions: FloatArray,
        waypoints: FloatArray,
        counts: ArrayLike,
        radius: ArrayLike,
        dt: float,
        tolerance: float = 1e-3,
        deadlock_time: float = 20.0,
        progress: float = 0.1,
    ) -> None:
        bsz, n, _ = positions.shape
        self.dt = float(dt)
        self.deadlock_time = float(deadlock_time)
        self.progress = float(progress)
        self.counts = np.broadcast_to(np.asarray(counts, dtype=np.int64), (n,))
        self.radius = np.ascontiguousarray(
            np.broadcast_to(np.asarray(radius, dtype=np.float64), (bsz, n))
        )
        self.tolerance = float(tolerance)
        self.n = n
        self.time = 0.0
        self.step_count = 0
        self.last = np.array(positions, dtype=np.float64)
        self.path = np.zeros((bsz, n))
        w = np.asarray(waypoints, dtype=np.float64)
        # Straight-line reference: start -> waypoint 1 -> ... -> last used waypoint.
        legs = np.concatenate([positions[:, :, None, :], w], axis=2)
        seg = _norm(np.diff(legs, axis=2))  # (B, N, W)
        used = np.arange(w.shape[2])[None, None, :] < self.counts[None, :, None]
        self.reference = np.sum(np.where(used, seg, 0.0), axis=-1)
        # Pairs that ever collided, as sorted unique codes (run * N + i) * N + j, i < j.
        self.pair_codes = np.zeros(0, dtype=np.int64)
        pairs, self.min_sep, self.max_sep = proximity(positions, self.radius, self.tolerance)
        self._add_pairs(pairs, np.arange(bsz))
        #: (B,) the smallest pair distance of each run's latest step.
        self.separation = self.min_sep.copy()
        self.waypoints_reached = np.zeros((bsz, n), dtype=np.int64)
        self.done = np.zeros((bsz, n), dtype=bool)
        self.done_time = np.full((bsz, n), np.nan)
        self.best = np.full((bsz, n), np.inf)
        self.last_progress = np.zeros((bsz, n))
        self.solver_sum = np.zeros(bsz)
        self.solver_calls = np.zeros(bsz, dtype=np.int64)
        self.solver_min = np.full(bsz, np.inf)
        self.solver_max = np.full(bsz, -np.inf)
        self.threats = np.zeros(bsz, dtype=np.int64)
        self.threats_skipped = np.zeros(bsz, dtype=np.int64)
        self.region_empty = np.zeros(bsz, dtype=np.int64)
        self.end_time = np.zeros(bsz)

    def record_solver(
        self,
        seconds_per_agent: float,
        runs: Optional[IntArray] = None,
        info: Optional[Dict[str, NDArray[np.generic]]] = None,
        active_agents: Optional[BoolArray] = None,
    ) -> None:
        """Account one avoidance call: its time per agent and its diagnostics.

        ``runs`` (A,) are the indices of the runs in the call (default: all B, in
        order); ``info`` holds (A, N) arrays ``threats``, ``threats_skipped``,
        ``region_empty``; ``active_agents`` (A, N) the agents whose diagnostics count
        (those not done).
        """
        ms = 1e3 * float(seconds_per_agent)
        if runs is None:  # (every run: in place, without the gathers)
            self.solver_sum += ms
            self.solver_calls += 1
            np.minimum(self.solver_min, ms, out=self.solver_min)
            np.maximum(self.solver_max, ms, out=self.solver_max)
        else:
            r = np.asarray(runs)
            self.solver_sum[r] += ms
            self.solver_calls[r] += 1
            self.solver_min[r] = np.minimum(self.solver_min[r], ms)
            self.solver_max[r] = np.maximum(self.solver_max[r], ms)
        if info is None:
            return
        # (Every agent active: the sums without the masking passes.)
        every = active_agents is None or bool(np.asarray(active_agents).all())
        for key, total in (
            ("threats", self.threats),
            ("threats_skipped", self.threats_skipped),
            ("region_empty", self.region_empty),
        ):
            if key in info:
                values = np.asarray(info[key])
                if not every and active_agents is not None:
                    values = np.where(active_agents, values, 0)
                sums = np.add.reduce(values, axis=1, dtype=np.int64)
                if runs is None:
                    total += sums
                else:
                    total[r] += sums

    def update(
        self,
        positions: FloatArray,
        waypoint_index: IntArray,
        done: BoolArray,
        waypoint_distance: FloatArray,
        runs: Optional[IntArray] = None,
    ) -> None:
        """Account one step of the runs ``runs`` (A,) (default: all B, in order):
        positions after the move (A, N, D), the waypoint index (number reached so far)
        and done flags (A, N), and each agent's distance to its current waypoint (A, N).
        (The positions, indices and flags may also be every run's (B, ...) rows.)

        Runs left out are finished: their metrics stay as they are.
        """
        r: Union[slice, IntArray] = slice(None) if runs is None else np.asarray(runs)
        self.step_count += 1
        self.time = self.step_count * self.dt
        self.end_time[r] = self.time
        # Path length, waypoint progress and done times: one native pass over the
        # agents (the same operations as the numpy reference of the tests).
        # Progress toward the current waypoint is reset when a new one is taken.
        _metrics_step(
            np.ascontiguousarray(positions, dtype=np.float64),
            np.ascontiguousarray(waypoint_index, dtype=np.int64),
            np.ascontiguousarray(done, dtype=np.bool_),
            np.ascontiguousarray(waypoint_distance, dtype=np.float64),
            None if runs is None else np.asarray(runs, dtype=np.int64).tolist(),
            self.last,
            self.path,
            self.best,
            self.last_progress,
            self.waypoints_reached,
            self.done,
            self.done_time,
            self.time,
            self.progress,
        )
        # The state may hold every world's rows (B, ...): the proximity of the
        # active ones.
        if runs is not None and positions.shape[0] != len(runs):
            positions = positions[r]
        # The running maximum as the floor: the same numbers, the largest pair
        # distance found faster when it is below.
        at_least = self.max_sep[r] if self.n > 1 else None
        pairs, lo, hi = proximity(positions, self.radius[r], self.tolerance, at_least)
        self._add_pairs(pairs, runs)
        self.separation[r] = lo
        if self.n > 1:
            self.min_sep[r] = np.minimum(self.min_sep[r], lo)
            self.max_sep[r] = np.maximum(self.max_sep[r], hi)

    def _add_pairs(self, pairs: IntArray, runs: Optional[IntArray]) -> None:
        """Record colliding pairs (P, 3) ``(world in the call, i, j)`` of the runs ``runs``
        (None: all, in order)."""
        if pairs.shape[0] == 0:
            return
        n = np.int64(self.n)
        world = pairs[:, 0] if runs is None else np.asarray(runs, dtype=np.int64)[pairs[:, 0]]
        codes = (world * n + pairs[:, 1]) * n + pairs[:, 2]
        self.pair_codes = np.union1d(self.pair_codes, codes)

    def stuck(self) -> BoolArray:
        """(B, N) agents not done whose waypoint distance has not improved for
        ``deadlock_time`` seconds up to their run's last step."""
        return np.asarray(
            ~self.done & (self.end_time[:, None] - self.last_progress >= self.deadlock_time)
        )

    def result(self) -> Dict[str, FloatArray]:
        """The metrics so far, one ``(B,)`` array each, in the order of :data:`METRICS`."""
        bsz, n = self.done.shape
        run_of, rest = np.divmod(self.pair_codes, n * n)
        i, j = np.divmod(rest, n)
        agents = np.unique(np.concatenate([run_of * n + i, run_of * n + j]))
        collided = np.bincount(agents // n, minlength=bsz)
        pair_count = np.bincount(run_of, minlength=bsz)
        all_done = self.done.all(axis=1)
        ratio = np.where(
            self.reference > 0,
            self.path / np.where(self.reference > 0, self.reference, 1.0),
            np.nan,
        )
        n_done = self.done.sum(axis=1)
        ratio_sum = np.sum(np.where(self.done, ratio, 0.0), axis=1)
        stuck = self.stuck()
        calls = np.maximum(self.solver_calls, 1)
        has_calls = self.solver_calls > 0
        with np.errstate(invalid="ignore"):
            out = {
                "collisions": collided.astype(np.float64),
                "collision_pairs": pair_count.astype(np.float64),
                "min_separation": np.array(self.min_sep, dtype=np.float64),
                "max_separation": np.array(self.max_sep, dtype=np.float64),
                "waypoints": self.waypoints_reached.sum(axis=1).astype(np.float64),
                "agents_done": n_done.astype(np.float64),
                "time_to_goal": np.where(
                    all_done,
                    np.nanmax(np.where(self.done, self.done_time, -np.inf), axis=1),
                    np.nan,
                ),
                "path_ratio": np.where(n_done > 0, ratio_sum / np.maximum(n_done, 1), np.nan),
                "deadlocked": stuck.sum(axis=1).astype(np.float64),
                "solver_ms_mean": np.where(has_calls, self.solver_sum / calls, np.nan),
                "solver_ms_min": np.where(has_calls, self.solver_min, np.nan),
                "solver_ms_max": np.where(has_calls, self.solver_max, np.nan),
                "threats": self.threats.astype(np.float64),
                "threats_skipped": self.threats_skipped.astype(np.float64),
                "region_empty": self.region_empty.astype(np.float64),
            }
        return out


def evaluate(
    trajectory: FloatArray,
    *,
    radius: ArrayLike,
    dt: float,
    waypoints: Optional[FloatArray] = None,
    counts: Optional[ArrayLike] = None,
    reach_distance: Optional[ArrayLike] = None,
    tolerance: float = 1e-3,
    deadlock_time: float = 20.0,
    progress: float = 0.1,
) -> Dict[str, FloatArray]:
    """Metrics of recorded trajectories ``(B, T, N, D)`` (T includes the start).

    Waypoints ``(B, N, W, D)`` (or ``(N, W, D)``) are followed as the simulation does:
    the current one is reached when closer than ``reach_distance`` (default: the
    radius), after the last one an agent is done.  Without waypoints, each agent's
    final position is its only waypoint.

    >>> t = np.array([[[[0.0, 0.0]], [[1.0, 0.0]], [[1.0, 1.0]]]])
    >>> m = evaluate(t, radius=0.1, dt=1.0, waypoints=np.array([[[[1.0, 1.0]]]]))
    >>> round(float(m["path_ratio"][0]), 6), float(m["time_to_goal"][0])
    (1.414214, 2.0)
    """
    traj = np.asarray(trajectory, dtype=np.float64)
    bsz, steps, n, _ = traj.shape
    if waypoints is None:
        wp = traj[:, -1, :, None, :]
    else:
        wp = np.asarray(waypoints, dtype=np.float64)
        if wp.ndim == 3:
            wp = np.broadcast_to(wp, (bsz,) + wp.shape)
    cnt = np.broadcast_to(np.asarray(counts if counts is not None else wp.shape[2]), (n,))
    reach = np.broadcast_to(
        np.asarray(radius if reach_distance is None else reach_distance, dtype=np.float64), (bsz, n)
    )
    acc = MetricsAccumulator(traj[:, 0], wp, cnt, radius, dt, tolerance, deadlock_time, progress)
    index = np.zeros((bsz, n), dtype=np.int64)
    done = np.zeros((bsz, n), dtype=bool)
    for t in range(1, steps):
        p = traj[:, t]
        cur = np.take_along_axis(wp, np.minimum(index, cnt - 1)[:, :, None, None], axis=2)[:, :, 0]
        dist = _norm(p - cur)
        hit = (dist < reach) & ~done
        index = index + hit
        done = done | (index >= cnt)
        cur = np.take_along_axis(wp, np.minimum(index, cnt - 1)[:, :, None, None], axis=2)[:, :, 0]
        acc.update(p, index, done, _norm(p - cur))
    return acc.result()
