"""The one RVO2-style simulator behind both shims (:mod:`iavoid.compat.pyrvo`,
:mod:`iavoid.compat.rvo2`).

State lives in numpy arrays (one row per agent); :meth:`OrcaCore.do_step`
is one :func:`iavoid.orca` call per distinct set of per-agent search
parameters (usually one), so every agent's new velocity is RVO2's ORCA in
float64. Scalar setters and getters go through flat memoryviews of those
arrays (a Python-level write costs a few tens of nanoseconds, not a numpy
item assignment). Bad input raises :class:`iavoid.InvalidArgumentError`
naming the argument.
"""

from __future__ import annotations

import math
import operator
from typing import Any, Iterable, Optional, Sequence

import numpy as np

import iavoid._native as _native
from iavoid._native import InvalidArgumentError
from iavoid.solvers import neighbors, orca

__all__ = ["OrcaCore", "invalid"]

_PARAMS = ("neighbor_dist", "max_neighbors", "time_horizon", "time_horizon_obst")


def invalid(argument: str, message: str, index: Optional[int] = None) -> InvalidArgumentError:
    """iavoid's validation error (a ValueError) naming ``argument`` (and ``index``).

    >>> invalid("agent_no", "no such agent", 3).argument
    'agent_no'
    """
    e = InvalidArgumentError(f"{argument}: {message}")
    e.argument = argument
    e.index = None if index is None else [index]
    return e


def _pair(value: Any, name: str) -> tuple[float, float]:
    """A finite 2-vector from a tuple, list, array or ``Vector2``."""
    try:
        x, y = value
        x, y = float(x), float(y)
    except (TypeError, ValueError):
        raise invalid(name, f"must be a pair of real numbers, got {value!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise invalid(name, f"must be finite, got ({x}, {y})")
    return x, y


def _real(value: Any, name: str, *, positive: bool) -> float:
    """A finite real > 0 (``positive``) or >= 0."""
    if isinstance(value, (bool, str)):
        raise invalid(name, f"must be a real number, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise invalid(name, f"must be a real number, got {value!r}") from None
    if not math.isfinite(x) or x < 0.0 or (positive and x == 0.0):
        raise invalid(name, f"must be finite and {'>' if positive else '>='} 0, got {x}")
    return x


def _count(value: Any, name: str) -> int:
    if isinstance(value, bool):
        raise invalid(name, f"must be a non-negative integer, got {value!r}")
    try:
        k = operator.index(value)
    except TypeError:
        raise invalid(name, f"must be a non-negative integer, got {value!r}") from None
    if not 0 <= k <= 2**31:
        raise invalid(name, f"must be a non-negative integer, got {k}")
    return k


def _agent_params(
    neighbor_dist: Any, max_neighbors: Any, time_horizon: Any, time_horizon_obst: Any,
    radius: Any, max_speed: Any,
) -> tuple[float, int, float, float, float, float]:  # fmt: skip
    return (
        _real(neighbor_dist, "neighbor_dist", positive=False),
        _count(max_neighbors, "max_neighbors"),
        _real(time_horizon, "time_horizon", positive=True),
        _real(time_horizon_obst, "time_horizon_obst", positive=True),
        _real(radius, "radius", positive=True),
        _real(max_speed, "max_speed", positive=False),
    )


class _Step:
    """The inputs of the last step, for the RVO2 queries about it (neighbours,
    ORCA lines), which RVO2 answers from what that step computed."""

    def __init__(self, core: OrcaCore, obstacles: Optional[tuple[np.ndarray, ...]]) -> None:
        n = core._n
        self.pos = core._pos[:n].copy()
        self.vel = core._vel[:n].copy()
        self.pref = core._pref[:n].copy()
        # The rarely set parameters: one copy shared by the steps until one changes.
        self.radius, self.max_speed, self.params = core._parameter_copy()
        self.dt = core._time_step
        self.obstacles = obstacles
        self._neighbors: dict[tuple[float, int], np.ndarray] = {}
        self._constraints: dict[int, tuple[np.ndarray, int, np.ndarray]] = {}

    def agent_neighbors(self, i: int) -> np.ndarray:
        """Agent i's neighbours, nearest first (RVO2's search, i's own range)."""
        key = (float(self.params["neighbor_dist"][i]), int(self.params["max_neighbors"][i]))
        table = self._neighbors.get(key)
        if table is None:
            table = neighbors(self.pos, key[0], key[1])
            self._neighbors[key] = table
        row: np.ndarray = table[i]
        return row[row >= 0]

    def constraints(self, i: int) -> tuple[np.ndarray, int, np.ndarray]:
        """(lines ``(L, 2, 2)`` as [direction, point], obstacle line count, obstacle edges)."""
        c = self._constraints.get(i)
        if c is None:
            nb = self.agent_neighbors(i)
            c = _native.orca2_constraints(
                self.pos[i], self.vel[i], self.pref[i], self.radius[i], self.max_speed[i],
                self.pos[nb] - self.pos[i], self.vel[nb] - self.vel[i], self.radius[nb],
                self.params["time_horizon"][i], self.params["time_horizon_obst"][i],
                self.dt, self.obstacles,
            )  # fmt: skip
            self._constraints[i] = c
        return c


class OrcaCore:
    """An RVO2 simulator (2D agents, static polygon obstacles) on iavoid's ORCA.

    Methods use pyrvo's snake_case names and return plain floats, ints and
    tuples; the shims rename them and wrap vectors. Agents are numbered from
    0 in order of addition. Obstacles take effect at :meth:`process_obstacles`
    (as in RVO2).

    >>> sim = OrcaCore()
    >>> sim.set_time_step(0.25)
    >>> sim.set_agent_defaults(15.0, 10, 10.0, 10.0, 0.5, 2.0)
    >>> a, b = sim.add_agent((-5.0, 0.0)), sim.add_agent((5.0, 0.0))
    >>> sim.set_agent_pref_velocities([[1.0, 0.0], [-1.0, 0.0]])
    >>> sim.do_step()
    >>> sim.get_global_time(), sim.positions.shape
    (0.25, (2, 2))
    """

    _pos: np.ndarray
    _vel: np.ndarray
    _pref: np.ndarray
    _radius: np.ndarray
    _max_speed: np.ndarray
    _neighbor_dist: np.ndarray
    _max_neighbors: np.ndarray
    _time_horizon: np.ndarray
    _time_horizon_obst: np.ndarray
    # Flat memoryviews of the arrays above (typed Any: typeshed's memoryview
    # only takes ints).
    _pos_m: Any
    _vel_m: Any
    _pref_m: Any
    _radius_m: Any
    _max_speed_m: Any
    _neighbor_dist_m: Any
    _max_neighbors_m: Any
    _time_horizon_m: Any
    _time_horizon_obst_m: Any

    def __init__(
        self,
        time_step: Any = None,
        neighbor_dist: Any = None,
        max_neighbors: Any = None,
        time_horizon: Any = None,
        time_horizon_obst: Any = None,
        radius: Any = None,
        max_speed: Any = None,
        velocity: Any = (0.0, 0.0),
    ) -> None:
        self._n = 0
        self._alloc(16)
        self._time_step = 0.0
        self._global_time = 0.0
        self._defaults: Optional[tuple[float, int, float, float, float, float, float, float]] = None
        self._polygons: list[np.ndarray] = []
        self._processed: Optional[tuple[np.ndarray, ...]] = None
        self._n_processed = 0
        self._vertices: Optional[tuple[np.ndarray, np.ndarray, np.ndarray]] = None
        self._last: Optional[_Step] = None
        # Caches of the per-agent parameters (None: to be recomputed): a copy for
        # _Step, and the search parameters when every agent has the same.
        self._params_copy: Optional[tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]] = None
        self._search: Optional[tuple[float, int, float, float]] = None
        given = [time_step, neighbor_dist, max_neighbors, time_horizon, time_horizon_obst,
                 radius, max_speed]  # fmt: skip
        if any(x is not None for x in given):
            if any(x is None for x in given):
                raise invalid("time_step", "pass all seven simulator parameters or none")
            self.set_time_step(time_step)
            self.set_agent_defaults(
                neighbor_dist, max_neighbors, time_horizon, time_horizon_obst, radius,
                max_speed, velocity,
            )  # fmt: skip

    # ---- storage -------------------------------------------------------------

    def _alloc(self, capacity: int) -> None:
        """(Re)allocate the per-agent arrays with room for ``capacity`` agents."""
        n = self._n
        old = getattr(self, "_pos", None)
        fields = {
            "_pos": (2, np.float64), "_vel": (2, np.float64), "_pref": (2, np.float64),
            "_radius": (0, np.float64), "_max_speed": (0, np.float64),
            "_neighbor_dist": (0, np.float64), "_max_neighbors": (0, np.int64),
            "_time_horizon": (0, np.float64), "_time_horizon_obst": (0, np.float64),
        }  # fmt: skip
        for name, (d, dtype) in fields.items():
            shape = (capacity, d) if d else (capacity,)
            new = np.zeros(shape, dtype=dtype)
            if old is not None:
                new[:n] = getattr(self, name)[:n]
            setattr(self, name, new)
        self._params_changed()
        # Flat views for fast scalar access from Python.
        self._pos_m = self._pos.reshape(-1).data
        self._vel_m = self._vel.reshape(-1).data
        self._pref_m = self._pref.reshape(-1).data
        self._radius_m = self._radius.data
        self._max_speed_m = self._max_speed.data
        self._neighbor_dist_m = self._neighbor_dist.data
        self._max_neighbors_m = self._max_neighbors.data
        self._time_horizon_m = self._time_horizon.data
        self._time_horizon_obst_m = self._time_horizon_obst.data

    def _params_changed(self) -> None:
        """Forget the parameter caches (an agent was added or a parameter set)."""
        self._params_copy = None
        self._search = None

    def _parameter_copy(self) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """Copies of every agent's radius, max speed and search parameters."""
        if self._params_copy is None:
            n = self._n
            self._params_copy = (
                self._radius[:n].copy(),
                self._max_speed[:n].copy(),
                {k: getattr(self, "_" + k)[:n].copy() for k in _PARAMS},
            )
        return self._params_copy

    def _agent(self, agent_no: Any) -> int:
        """``agent_no`` checked against the agents added so far."""
        if agent_no.__class__ is int and 0 <= agent_no < self._n:
            return int(agent_no)
        if isinstance(agent_no, bool):
            raise invalid("agent_no", f"must be an integer, got {agent_no!r}")
        try:
            i = operator.index(agent_no)
        except TypeError:
            raise invalid("agent_no", f"must be an integer, got {agent_no!r}") from None
        if not 0 <= i < self._n:
            raise invalid("agent_no", f"no agent {i} ({self._n} agents)", i)
        return i

    # ---- simulator parameters ------------------------------------------------

    def set_time_step(self, time_step: Any) -> None:
        """The step ``do_step`` advances by (s, > 0)."""
        self._time_step = _real(time_step, "time_step", positive=True)

    def get_time_step(self) -> float:
        return self._time_step

    def get_global_time(self) -> float:
        return self._global_time

    def set_agent_defaults(
        self, neighbor_dist: Any, max_neighbors: Any, time_horizon: Any,
        time_horizon_obst: Any, radius: Any, max_speed: Any, velocity: Any = (0.0, 0.0),
    ) -> None:  # fmt: skip
        """Parameters for agents added with a position only."""
        params = _agent_params(
            neighbor_dist, max_neighbors, time_horizon, time_horizon_obst, radius, max_speed
        )
        self._defaults = (*params, *_pair(velocity, "velocity"))

    # ---- agents --------------------------------------------------------------

    def add_agent(
        self, position: Any, neighbor_dist: Any = None, max_neighbors: Any = None,
        time_horizon: Any = None, time_horizon_obst: Any = None, radius: Any = None,
        max_speed: Any = None, velocity: Any = (0.0, 0.0),
    ) -> int:  # fmt: skip
        """Add an agent; its number. With a position only, the defaults apply."""
        x, y = _pair(position, "position")
        rest = [neighbor_dist, max_neighbors, time_horizon, time_horizon_obst, radius, max_speed]
        if all(a is None for a in rest):
            if self._defaults is None:
                raise invalid(
                    "position", "no agent defaults: call set_agent_defaults or pass parameters"
                )
            nd, k, tau, tau_o, r, vmax, vx, vy = self._defaults
        elif any(a is None for a in rest):
            raise invalid("neighbor_dist", "pass the position only, or all agent parameters")
        else:
            nd, k, tau, tau_o, r, vmax = _agent_params(*rest)
            vx, vy = _pair(velocity, "velocity")
        i = self._n
        if i == len(self._radius):
            self._alloc(2 * i)
        self._n = i + 1
        self._pos[i] = (x, y)
        self._vel[i] = (vx, vy)
        self._pref[i] = (0.0, 0.0)
        self._radius[i], self._max_speed[i] = r, vmax
        self._neighbor_dist[i], self._max_neighbors[i] = nd, k
        self._time_horizon[i], self._time_horizon_obst[i] = tau, tau_o
        self._params_changed()
        return i

    def clear_agents(self) -> None:
        """Remove every agent (obstacles, time step and global time stay)."""
        self._n = 0
        self._last = None
        self._params_changed()

    def get_num_agents(self) -> int:
        return self._n

    # The per-agent calls programs make every step, written out in full: an
    # int agent number in range and a tuple or list of two finite floats skip
    # the general checks (x - x == 0 only for finite x); anything else takes
    # them (and their named errors).

    def set_agent_position(self, agent_no: Any, position: Any) -> None:
        if agent_no.__class__ is int and 0 <= agent_no < self._n:
            i = agent_no + agent_no
        else:
            i = 2 * self._agent(agent_no)
        if (position.__class__ is tuple or position.__class__ is list) and len(position) == 2:
            x, y = position
            if x.__class__ is float and y.__class__ is float and x - x == 0.0 and y - y == 0.0:
                m = self._pos_m
                m[i] = x
                m[i + 1] = y
                return
        self._pos_m[i], self._pos_m[i + 1] = _pair(position, "position")

    def set_agent_velocity(self, agent_no: Any, velocity: Any) -> None:
        if agent_no.__class__ is int and 0 <= agent_no < self._n:
            i = agent_no + agent_no
        else:
            i = 2 * self._agent(agent_no)
        if (velocity.__class__ is tuple or velocity.__class__ is list) and len(velocity) == 2:
            x, y = velocity
            if x.__class__ is float and y.__class__ is float and x - x == 0.0 and y - y == 0.0:
                m = self._vel_m
                m[i] = x
                m[i + 1] = y
                return
        self._vel_m[i], self._vel_m[i + 1] = _pair(velocity, "velocity")

    def set_agent_pref_velocity(self, agent_no: Any, velocity: Any) -> None:
        if agent_no.__class__ is int and 0 <= agent_no < self._n:
            i = agent_no + agent_no
        else:
            i = 2 * self._agent(agent_no)
        if (velocity.__class__ is tuple or velocity.__class__ is list) and len(velocity) == 2:
            x, y = velocity
            if x.__class__ is float and y.__class__ is float and x - x == 0.0 and y - y == 0.0:
                m = self._pref_m
                m[i] = x
                m[i + 1] = y
                return
        self._pref_m[i], self._pref_m[i + 1] = _pair(velocity, "pref_velocity")

    def agent_position(self, agent_no: Any) -> tuple[float, float]:
        if agent_no.__class__ is int and 0 <= agent_no < self._n:
            i = agent_no + agent_no
        else:
            i = 2 * self._agent(agent_no)
        m = self._pos_m
        return m[i], m[i + 1]

    def agent_velocity(self, agent_no: Any) -> tuple[float, float]:
        if agent_no.__class__ is int and 0 <= agent_no < self._n:
            i = agent_no + agent_no
        else:
            i = 2 * self._agent(agent_no)
        m = self._vel_m
        return m[i], m[i + 1]

    def agent_pref_velocity(self, agent_no: Any) -> tuple[float, float]:
        if agent_no.__class__ is int and 0 <= agent_no < self._n:
            i = agent_no + agent_no
        else:
            i = 2 * self._agent(agent_no)
        m = self._pref_m
        return m[i], m[i + 1]

    def set_agent_radius(self, agent_no: Any, radius: Any) -> None:
        self._radius_m[self._agent(agent_no)] = _real(radius, "radius", positive=True)
        self._params_changed()

    def set_agent_max_speed(self, agent_no: Any, max_speed: Any) -> None:
        self._max_speed_m[self._agent(agent_no)] = _real(max_speed, "max_speed", positive=False)
        self._params_changed()

    def set_agent_neighbor_dist(self, agent_no: Any, neighbor_dist: Any) -> None:
        value = _real(neighbor_dist, "neighbor_dist", positive=False)
        self._neighbor_dist_m[self._agent(agent_no)] = value
        self._params_changed()

    def set_agent_max_neighbors(self, agent_no: Any, max_neighbors: Any) -> None:
        self._max_neighbors_m[self._agent(agent_no)] = _count(max_neighbors, "max_neighbors")
        self._params_changed()

    def set_agent_time_horizon(self, agent_no: Any, time_horizon: Any) -> None:
        value = _real(time_horizon, "time_horizon", positive=True)
        self._time_horizon_m[self._agent(agent_no)] = value
        self._params_changed()

    def set_agent_time_horizon_obst(self, agent_no: Any, time_horizon_obst: Any) -> None:
        value = _real(time_horizon_obst, "time_horizon_obst", positive=True)
        self._time_horizon_obst_m[self._agent(agent_no)] = value
        self._params_changed()

    def get_agent_radius(self, agent_no: Any) -> float:
        return float(self._radius_m[self._agent(agent_no)])

    def get_agent_max_speed(self, agent_no: Any) -> float:
        return float(self._max_speed_m[self._agent(agent_no)])

    def get_agent_neighbor_dist(self, agent_no: Any) -> float:
        return float(self._neighbor_dist_m[self._agent(agent_no)])

    def get_agent_max_neighbors(self, agent_no: Any) -> int:
        return int(self._max_neighbors_m[self._agent(agent_no)])

    def get_agent_time_horizon(self, agent_no: Any) -> float:
        return float(self._time_horizon_m[self._agent(agent_no)])

    def get_agent_time_horizon_obst(self, agent_no: Any) -> float:
        return float(self._time_horizon_obst_m[self._agent(agent_no)])

    # ---- batch extras --------------------------------------------------------

    def _rows(self, values: Any, name: str) -> np.ndarray:
        a = np.asarray(values, dtype=np.float64)
        if a.shape != (self._n, 2):
            raise invalid(name, f"must have shape ({self._n}, 2), got {a.shape}")
        bad = np.nonzero(~np.isfinite(a).all(axis=1))[0]
        if bad.size:
            raise invalid(name, "must be finite", int(bad[0]))
        return a

    def set_agent_pref_velocities(self, velocities: Any) -> None:
        """Every agent's preferred velocity at once, an ``(N, 2)`` array."""
        self._pref[: self._n] = self._rows(velocities, "pref_velocities")

    def set_agent_positions(self, positions: Any) -> None:
        """Every agent's position at once, an ``(N, 2)`` array."""
        self._pos[: self._n] = self._rows(positions, "positions")

    def set_agent_velocities(self, velocities: Any) -> None:
        """Every agent's velocity at once, an ``(N, 2)`` array."""
        self._vel[: self._n] = self._rows(velocities, "velocities")

    @property
    def positions(self) -> np.ndarray:
        """``(N, 2)`` copy of every agent's position."""
        return self._pos[: self._n].copy()

    @property
    def velocities(self) -> np.ndarray:
        """``(N, 2)`` copy of every agent's velocity."""
        return self._vel[: self._n].copy()

    @property
    def pref_velocities(self) -> np.ndarray:
        """``(N, 2)`` copy of every agent's preferred velocity."""
        return self._pref[: self._n].copy()

    # ---- stepping ------------------------------------------------------------

    def do_step(self) -> None:
        """Every agent's new velocity by ORCA, then position += velocity · time step."""
        if self._time_step <= 0.0:
            raise invalid("time_step", "not set: call set_time_step first")
        n, dt = self._n, self._time_step
        if n:
            self._last = _Step(self, self._processed)
            pos, vel = self._pos[:n], self._vel[:n]
            new = np.empty((n, 2))
            for rows, (nd, k, tau, tau_o) in self._groups():
                v = orca(
                    pos, vel, self._pref[:n], radius=self._radius[:n],
                    max_speed=self._max_speed[:n], neighbor_dist=nd, max_neighbors=k,
                    time_horizon=tau, time_horizon_obst=tau_o, dt=dt,
                    obstacles=self._processed,
                    out=new if rows is None else None,
                )  # fmt: skip
                if rows is not None:
                    new[rows] = v[rows]
            vel[...] = new
            pos += new * dt
        self._global_time += dt

    def _groups(self) -> Iterable[tuple[Optional[np.ndarray], tuple[float, int, float, float]]]:
        """Agents sharing their search parameters (rows None: all of them)."""
        if self._search is not None:
            yield None, self._search
            return
        n = self._n
        cols = [getattr(self, "_" + k)[:n] for k in _PARAMS]
        if all(c.min() == c.max() for c in cols):
            nd, k, tau, tau_o = (c[0] for c in cols)
            self._search = (float(nd), int(k), float(tau), float(tau_o))
            yield None, self._search
            return
        table = np.stack([c.astype(np.float64) for c in cols], axis=1)
        keys, inverse = np.unique(table, axis=0, return_inverse=True)
        for g, (nd, k, tau, tau_o) in enumerate(keys):
            yield np.nonzero(inverse.reshape(-1) == g)[0], (nd, int(k), tau, tau_o)

    # ---- what the last step computed -----------------------------------------

    def _step_of(self, agent_no: Any) -> Optional[_Step]:
        """The last step if agent ``agent_no`` took part in it."""
        i = self._agent(agent_no)
        last = self._last
        return last if last is not None and i < len(last.radius) else None

    def get_agent_num_agent_neighbors(self, agent_no: Any) -> int:
        last = self._step_of(agent_no)
        return 0 if last is None else len(last.agent_neighbors(int(agent_no)))

    def get_agent_agent_neighbor(self, agent_no: Any, neighbor_no: Any) -> int:
        last = self._step_of(agent_no)
        nb = np.empty(0, np.int64) if last is None else last.agent_neighbors(int(agent_no))
        return int(nb[self._within(neighbor_no, len(nb), "neighbor_no")])

    def get_agent_num_obstacle_neighbors(self, agent_no: Any) -> int:
        last = self._step_of(agent_no)
        return 0 if last is None else len(last.constraints(int(agent_no))[2])

    def get_agent_obstacle_neighbor(self, agent_no: Any, neighbor_no: Any) -> int:
        last = self._step_of(agent_no)
        edges = np.empty(0, np.int64) if last is None else last.constraints(int(agent_no))[2]
        return int(edges[self._within(neighbor_no, len(edges), "neighbor_no")])

    def get_agent_num_orca_lines(self, agent_no: Any) -> int:
        last = self._step_of(agent_no)
        return 0 if last is None else len(last.constraints(int(agent_no))[0])

    def orca_line(self, agent_no: Any, line_no: Any) -> tuple[tuple[float, float], ...]:
        """Line ``line_no`` of the agent's last step: ``((dx, dy), (px, py))``;
        allowed velocities lie left of the direction (obstacle lines first)."""
        last = self._step_of(agent_no)
        lines = np.empty((0, 2, 2)) if last is None else last.constraints(int(agent_no))[0]
        (dx, dy), (px, py) = lines[self._within(line_no, len(lines), "line_no")].tolist()
        return (dx, dy), (px, py)

    @staticmethod
    def _within(k: Any, count: int, name: str) -> int:
        j = _count(k, name)
        if j >= count:
            raise invalid(name, f"out of range ({count} available)", j)
        return j

    # ---- obstacles -----------------------------------------------------------

    def add_obstacle(self, vertices: Sequence[Any]) -> int:
        """Add a polygon (counter-clockwise; 2 vertices: a segment); the number
        of its first vertex. Agents see it after :meth:`process_obstacles`."""
        try:
            poly = np.array([_pair(v, "vertices") for v in vertices], dtype=np.float64)
        except TypeError:
            raise invalid("vertices", "must be a sequence of (x, y) pairs") from None
        if len(poly) < 2:
            raise invalid("vertices", f"an obstacle needs at least 2 vertices, got {len(poly)}")
        _native.obstacle_vertices([poly])  # validates (zero-length edges)
        first = self.get_num_obstacle_vertices()
        self._polygons.append(poly)
        self._vertices = None
        return first

    def process_obstacles(self) -> None:
        """Build the obstacle structure from every polygon added so far."""
        self._processed = tuple(self._polygons) if self._polygons else None
        self._n_processed = len(self._polygons)
        self._vertices = None

    def _vertex_table(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(points, next, prev): the processed outline (with RVO2's split points),
        then the polygons added since, numbered on."""
        if self._vertices is None:
            pts, nxt, prv = _native.obstacle_vertices(self._processed)
            parts = [(pts, nxt, prv)]
            base = len(pts)
            for poly in self._polygons[self._n_processed :]:
                m = len(poly)
                ids = np.arange(m)
                parts.append((poly, base + (ids + 1) % m, base + (ids - 1) % m))
                base += m
            self._vertices = (
                np.concatenate([p[0] for p in parts]).reshape(-1, 2),
                np.concatenate([p[1] for p in parts]).astype(np.int64),
                np.concatenate([p[2] for p in parts]).astype(np.int64),
            )
        return self._vertices

    def get_num_obstacle_vertices(self) -> int:
        return len(self._vertex_table()[0])

    def obstacle_vertex(self, vertex_no: Any) -> tuple[float, float]:
        pts = self._vertex_table()[0]
        x, y = pts[self._within(vertex_no, len(pts), "vertex_no")].tolist()
        return x, y

    def get_next_obstacle_vertex(self, vertex_no: Any) -> int:
        table = self._vertex_table()
        return int(table[1][self._within(vertex_no, len(table[1]), "vertex_no")])

    def get_prev_obstacle_vertex(self, vertex_no: Any) -> int:
        table = self._vertex_table()
        return int(table[2][self._within(vertex_no, len(table[2]), "vertex_no")])

    def query_visibility(self, point1: Any, point2: Any, radius: Any = 0.0) -> bool:
        """No processed obstacle comes within ``radius`` of the segment (RVO2's test)."""
        p, q = _pair(point1, "point1"), _pair(point2, "point2")
        r = _real(radius, "radius", positive=False)
        return bool(_native.obstacle_visible(self._processed, p, q, r))

    def clear_obstacles(self) -> None:
        """Remove every obstacle (agents no longer see any)."""
        self._polygons = []
        self.process_obstacles()

    def remove_obstacle(self, obstacle_no: Any) -> None:
        """Remove the polygon whose first vertex number :meth:`add_obstacle`
        returned; a processed one is gone at once (the rest are processed again)."""
        k = _count(obstacle_no, "obstacle_no")
        firsts = self._first_vertices()
        if k not in firsts:
            raise invalid("obstacle_no", f"no obstacle starts at vertex {k}", k)
        j = firsts.index(k)
        del self._polygons[j]
        if j < self._n_processed:
            self.process_obstacles()
        self._vertices = None

    def _first_vertices(self) -> list[int]:
        """The number of each polygon's first vertex in the vertex table: the
        processed ones' own vertices come first, then their split points, then
        the polygons added since."""
        firsts, base = [], 0
        for j, poly in enumerate(self._polygons):
            if j == self._n_processed:
                base = len(_native.obstacle_vertices(self._processed)[0])
            firsts.append(base)
            base += len(poly)
        return firsts
