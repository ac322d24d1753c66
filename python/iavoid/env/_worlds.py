"""B independent copies of a 2D scenario stepped together: the engine behind
:mod:`iavoid.env`'s Gymnasium and PettingZoo environments.

Everything is iavoid's own model: the scenario's start, Monte-Carlo
perturbation and waypoints (:mod:`iavoid.scenarios`), its sensing condition
(:func:`iavoid.sensors.observe`: every agent's interval-box view of its K
nearest neighbours), its kinematics (:func:`iavoid.agents.step`: speed and
turn-rate limits) and, for agents that do not learn, an iavoid method on
those observations (:func:`iavoid.avoid`). World b draws everything from its
own generator, so a world's numbers do not depend on the others.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence, Union

import numpy as np

from iavoid import agents as _agents
from iavoid import sensors as _sensors
from iavoid._native import InvalidArgumentError
from iavoid.observations import Observations
from iavoid.scenarios import Scenario, get
from iavoid.sensors import SensorModel
from iavoid.solvers import METHODS, avoid, neighbors

__all__ = ["REWARD", "Worlds", "commands", "invalid", "obs_size"]

#: Reward terms (per agent per step): ``progress`` × metres gained towards the goal,
#: ``goal`` once on reaching it, ``collision`` for each step overlapping another agent.
REWARD = {"progress": 0.1, "goal": 1.0, "collision": -0.25}


def invalid(argument: str, message: str, index: Optional[int] = None) -> InvalidArgumentError:
    """iavoid's validation error (a ValueError) naming ``argument`` (and ``index``).

    >>> invalid("actions", "must be finite", 2).index
    [2]
    """
    e = InvalidArgumentError(f"{argument}: {message}")
    e.argument = argument
    e.index = None if index is None else [index]
    return e


def commands(actions: Any, count: int, name: str = "actions") -> np.ndarray:
    """``actions`` as ``count`` (x, y) velocity commands, a (count, 2) float64
    array: any shape holding count × 2 finite reals, else a named error
    (``index``: the first bad command in row-major order).

    >>> commands([[1, 2], [3, 4]], 2).shape
    (2, 2)
    >>> commands([1.0, float("nan")], 1)
    Traceback (most recent call last):
    ...
    iavoid.InvalidArgumentError: actions: must be finite, got [ 1. nan]
    """
    try:
        a = np.asarray(actions, dtype=np.float64)
    except (TypeError, ValueError):
        raise invalid(name, f"must be real velocity commands, got {actions!r}") from None
    if a.size != 2 * count:
        raise invalid(name, f"must hold {count} (x, y) command(s), got shape {a.shape}")
    a = a.reshape(count, 2)
    bad = np.flatnonzero(~np.isfinite(a).all(axis=-1))
    if bad.size:
        raise invalid(name, f"must be finite, got {a[bad[0]]}", int(bad[0]))
    return a


def obs_size(k: int) -> int:
    """Length of one agent's observation vector with ``k`` neighbour slots.

    Layout: goal relative to the own position estimate (2), own velocity box
    (2 × [lo, hi]), then per slot: relative position box (4), relative
    velocity box (4), radius interval (2), present flag (1).

    >>> obs_size(3)
    39
    """
    return 6 + 11 * k


class Worlds:
    """B worlds of one 2D scenario; agents listed in ``learners`` take their
    velocity from the caller, the others from ``method`` on their observations.

    >>> w = Worlds("concentric:4", batch=2, learners=[0], max_neighbors=2)
    >>> w.reset([np.random.default_rng(0), np.random.default_rng(1)])
    >>> w.observations().shape
    (2, 4, 28)
    >>> rewards, reached, collided = w.step(np.zeros((2, 1, 2)))
    >>> rewards.shape, reached.dtype.name
    ((2, 4), 'bool')
    """

    def __init__(
        self,
        scenario: Union[str, Scenario] = "concentric:10",
        *,
        batch: int = 1,
        learners: Optional[Sequence[int]] = None,
        sensing: Union[str, SensorModel] = "representative",
        method: str = "orca",
        max_neighbors: Optional[int] = None,
        perturb: bool = True,
        params: Optional[dict[str, Any]] = None,
    ) -> None:
        sc = get(scenario)
        if sc.dim != 2:
            raise invalid("scenario", f"the environments are 2D, {sc.name!r} is {sc.dim}D")
        if method not in METHODS:
            raise invalid("method", f"one of {', '.join(METHODS)}, got {method!r}")
        if batch < 1:
            raise invalid("batch", f"must be >= 1, got {batch}")
        self.scenario = sc
        self.batch = int(batch)
        self.n = sc.n_agents
        self.model = sc.sensor(sensing) if isinstance(sensing, str) else sensing
        self.method = method
        self.params = dict(sc.solver_params.get(method, {})) if params is None else dict(params)
        self.k = min(sc.max_neighbors if max_neighbors is None else int(max_neighbors), self.n - 1)
        if self.k < 0:
            raise invalid("max_neighbors", "must be >= 0")
        self.learners = np.arange(self.n) if learners is None else np.asarray(learners, int)
        if self.learners.size and not (0 <= self.learners.min() and self.learners.max() < self.n):
            raise invalid("learners", f"agent indices in [0, {self.n}), got {learners}")
        self.others = np.setdiff1d(np.arange(self.n), self.learners)
        self.perturb = perturb
        self.radius = np.broadcast_to(sc.radius, (self.batch, self.n)).copy()
        self.max_speed = np.broadcast_to(sc.max_speed, (self.batch, self.n)).copy()
        self.pref_speed = np.broadcast_to(sc.pref_speed, (self.batch, self.n)).copy()
        self.reach = np.broadcast_to(sc.reach_distance, (self.batch, self.n)).copy()
        self.counts = np.asarray(sc.waypoint_counts)
        self.rngs: list[np.random.Generator] = []

    # ---- episode -------------------------------------------------------------

    def reset(
        self,
        rngs: Optional[Sequence[np.random.Generator]] = None,
        rows: Optional[np.ndarray] = None,
    ) -> None:
        """Start worlds ``rows`` (default all) afresh; world b draws from ``rngs[b]``
        (default: its generator so far)."""
        sc, n, dim = self.scenario, self.n, 2
        if rngs is not None:
            for b, g in enumerate(rngs):
                if rows is None or b in rows:
                    if len(self.rngs) <= b:
                        self.rngs.append(g)
                    self.rngs[b] = g
        if rows is None:
            rows = np.arange(self.batch)
            self.state = _agents.AgentState.start(
                np.zeros((self.batch, n, dim)), np.zeros((self.batch, n, dim))
            )
            self.waypoints = np.zeros((self.batch, n, sc.waypoints.shape[1], dim))
            self.t = np.zeros(self.batch, dtype=np.int64)
            self.collided = np.zeros((self.batch, n), dtype=bool)
            self.ob: Optional[_sensors.Observation] = None
        w = sc.waypoints.shape[1]
        for row in rows:
            b = int(row)
            g = self.rngs[b]
            z = (g.standard_normal((1, n, dim)), g.standard_normal((1, n, w, dim)),
                 g.standard_normal((1, n, dim)))  # fmt: skip
            if self.perturb:
                p0, wps, v0 = sc.perturbed(*z)
            else:
                p0, wps, v0 = sc.positions[None], sc.waypoints[None], sc.velocities[None]
            start = _agents.AgentState.start(p0, v0)
            for name in ("position", "velocity", "yaw", "pitch", "waypoint_index", "done"):
                getattr(self.state, name)[b] = getattr(start, name)[0]
            self.waypoints[b] = wps[0]
            self.t[b] = 0
            self.collided[b] = False
        self._observe(rows, fresh=True)

    def goal(self) -> np.ndarray:
        """(B, N, 2) each agent's current waypoint."""
        return _agents.current_waypoint(self.waypoints, self.state.waypoint_index, self.counts)

    def _observe(self, rows: np.ndarray, fresh: bool = False) -> None:
        """Sense worlds ``rows`` as they are now (``fresh``: first sighting, no
        memory of a previous step); only their generators are drawn from."""
        n, k = self.n, self.k
        pos, vel = self.state.position[rows], self.state.velocity[rows]
        idx = (
            neighbors(pos, self.scenario.neighbor_dist, k)
            if k
            else np.zeros((len(rows), n, 0), dtype=np.int64)
        )
        m = _sensors.noise_size(2, k)
        noise = (
            np.zeros((len(rows), n, m))
            if self.model.is_ideal
            else np.stack([self.rngs[b].standard_normal((n, m)) for b in rows])
        )
        prev = self.ob
        memory = None
        if self.model.velocity_model == "differenced" and prev is not None and not fresh:
            assert prev.memory is not None
            memory = _sensors.SensorMemory(prev.memory.ids[rows], prev.memory.box[rows])
        ob = _sensors.observe(
            self.model, pos, vel, self.radius[rows], idx, noise,
            dt=self.scenario.dt, max_speed=self.max_speed[rows], memory=memory,
        )  # fmt: skip
        if prev is None or len(rows) == self.batch:
            if prev is not None and ob.memory is None and prev.memory is not None:
                ob.memory = prev.memory
            self.ob = ob
            return
        for name in ("velocity", "rel_position", "rel_velocity", "neighbor_radius", "mask",
                     "position_estimate"):  # fmt: skip
            getattr(prev, name)[rows] = getattr(ob, name)
        if prev.memory is not None and ob.memory is not None:
            prev.memory.ids[rows] = ob.memory.ids
            prev.memory.box[rows] = ob.memory.box

    def observations(self) -> np.ndarray:
        """(B, N, :func:`obs_size`) float32: every agent's view (see :func:`obs_size`)."""
        ob = self.ob
        assert ob is not None, "reset first"
        bsz, n, k = self.batch, self.n, self.k
        parts = [
            (self.goal() - ob.position_estimate),
            ob.velocity.reshape(bsz, n, 4),
            np.concatenate(
                [
                    ob.rel_position.reshape(bsz, n, k, 4),
                    ob.rel_velocity.reshape(bsz, n, k, 4),
                    ob.neighbor_radius.reshape(bsz, n, k, 2),
                    ob.mask[..., None].astype(np.float64),
                ],
                axis=-1,
            ).reshape(bsz, n, 11 * k),
        ]
        return np.concatenate(parts, axis=-1).astype(np.float32)

    def _method_velocities(self) -> np.ndarray:
        """(B, N, 2) what ``method`` commands every agent from its observation."""
        ob = self.ob
        assert ob is not None, "reset first"
        speed = _agents.guidance_speed(
            self.scenario.guidance, ob.position_estimate, self.goal(), self.state.yaw,
            self.state.pitch, self.pref_speed, self.scenario.turn_rate, self.reach,
        )  # fmt: skip
        pref = _agents.preferred_velocity(
            ob.position_estimate, self.goal(), speed, self.scenario.arrival_time
        )
        obs = Observations(
            velocity=ob.velocity, pref_velocity=pref, rel_position=ob.rel_position,
            rel_velocity=ob.rel_velocity, neighbor_radius=ob.neighbor_radius, mask=ob.mask,
        )  # fmt: skip
        v, _ = avoid(
            self.method, obs, radius=self.radius, max_speed=self.max_speed,
            dt=self.scenario.dt, **self.params,
        )  # fmt: skip
        return np.asarray(v)

    def commands(self, actions: Any, name: str = "actions") -> np.ndarray:
        """``actions`` as the learners' (B, L, 2) velocity commands (see :func:`commands`)."""
        shape = (self.batch, self.learners.size, 2)
        return commands(actions, shape[0] * shape[1], name).reshape(shape)

    def step(
        self, actions: Any, rows: Optional[np.ndarray] = None, name: str = "actions"
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Advance worlds ``rows`` (default all) one step; the learners command
        ``actions`` (B, L, 2) velocities (clipped to their speed limit, then the
        turn-rate limit applies; see :meth:`commands`). Returns (rewards (B, N),
        reached the last waypoint now (B, N), overlapping another agent now (B, N))."""
        bsz, n = self.batch, self.n
        rows = np.arange(bsz) if rows is None else rows
        a = self.commands(actions, name)
        command = np.zeros((bsz, n, 2))
        if self.others.size:
            command[:, self.others] = self._method_velocities()[:, self.others]
        vmax = self.max_speed[:, self.learners]
        norm = np.linalg.norm(a, axis=-1)
        scale = np.where(norm > vmax, vmax / np.where(norm > 0, norm, 1.0), 1.0)
        command[:, self.learners] = a * scale[..., None]
        goal_before = self.goal()
        gap_before = np.linalg.norm(self.state.position - goal_before, axis=-1)
        live = np.zeros(bsz, dtype=bool)
        live[rows] = True
        frozen = self.state.done | ~live[:, None]
        sc = self.scenario
        moved = _agents.step(
            self.state, command, max_speed=self.max_speed, turn_rate=sc.turn_rate, dt=sc.dt,
            frozen=frozen,
        )  # fmt: skip
        was_done = self.state.done.copy()
        moved, _ = _agents.advance_waypoints(
            moved, self.waypoints, self.counts, self.reach, stop=sc.idle_at_goal
        )
        moved.done = np.where(live[:, None], moved.done, was_done)
        self.state = moved
        gap_after = np.linalg.norm(self.state.position - goal_before, axis=-1)
        d = np.linalg.norm(
            self.state.position[:, :, None, :] - self.state.position[:, None, :, :], axis=-1
        )
        touch = d < (self.radius[:, :, None] + self.radius[:, None, :])
        touch &= ~np.eye(n, dtype=bool)[None]
        collided = touch.any(axis=2) & live[:, None]
        reached = self.state.done & ~was_done
        rewards = (
            REWARD["progress"] * np.where(was_done, 0.0, gap_before - gap_after)
            + REWARD["goal"] * reached
            + REWARD["collision"] * collided
        )
        rewards = np.where(live[:, None], rewards, 0.0)
        self.collided |= collided
        self.t[rows] += 1
        self._observe(rows)
        return rewards, reached, collided
