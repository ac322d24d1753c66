"""Scenarios: initial conditions, waypoints and parameters of the thesis's experiments.

Built in (``names()``):

========================  ================================================================
``direct2d``              Table 6.3, 2D head-on (its "-20.0" is a typo for -2.0)
``four_agent``            Table 6.5, 2D four-way intersection
``ten_agent``             Table 6.7, 2D ten-agent concentric collision (as printed)
``concentric:N``          N agents on a 10 m ring, antipodal waypoints on a 20 m ring
``overlap3d``             Table 7.3, 3D overlapping flight paths
``direct3d``              Table 7.4, 3D head-on
``three_agent3d``         Table 7.5, 3D three-agent concentric conflict
``sphere:N``              N agents spread evenly on a 10 m sphere, antipodal waypoints at 15 m
``rvo_circle``            RVO2's Circle example: 250 agents on a 200 m circle
``rvo_sphere``            RVO2-3D's Sphere example: ~800 agents on a 100 m sphere
``crowd:N``               N agents placed uniformly at a fixed density (2D), random goals
``crowd3d:N``             the same in 3D
``doorway``               2D, two groups swap sides through a 2.4 m doorway (obstacles)
``corridor``              2D, oncoming traffic between two walls 4 m apart (obstacles)
``rvo_blocks``            RVO2's Blocks example: 100 agents cross between four blocks
``window3d``              3D, two groups swap through a 3 m window in a wall (obstacles)
``pillars3d``             3D, eight agents cross a field of 16 pillars (obstacles)
========================  ================================================================

The fixed thesis scenarios are TOML files in this package (``iavoid/scenarios/*.toml``,
the numbers exactly as the tables print them, corrections commented); any user file
of the same form loads with :func:`load` (a clear :class:`ScenarioError` names the
field of anything wrong; nothing in the file is executed).

Static obstacles are ``[[obstacles]]`` tables, each with a ``type``: ``"polygon"``
(``vertices``, counter-clockwise, RVO2's convention), ``"wall"`` (``vertices`` of an open
polyline) in 2D; ``"box"`` (``min``, ``max``), ``"hull"`` (``points``) and ``"polyhedron"``
(``vertices``, ``faces``, checked convex) in 3D. They are validated by
:mod:`iavoid.obstacles`, whose errors are :class:`ScenarioError` subclasses naming the
field (``obstacles[2].vertices``).

Thesis conventions: 2D agents use Table 6.1 (v_max 4, v_pref 2, turn rate 0.25 rad/s,
r 0.5, neighbour horizon 15 m, dt 0.25 s, ring 10 m, waypoint ring 20 m, iota 1e-3,
1000 cycles); 3D ones Table 7.2 (dt 0.2 s).  The ring convention of the thesis's code
(OpenMAS ``planarRing``): agent k of N sits at ``R (-cos t_k, sin t_k)``,
``t_k = 2 pi k / N``, and its waypoint at the antipodal angle on the waypoint ring.
A waypoint is reached within ``r_i + waypoint_radius - iota`` (OpenMAS waypoints have
radius 0.1 m).

Monte-Carlo perturbation (:meth:`Scenario.perturbed`): agent and waypoint positions
with sigma_p in 2D (section 6.4.3, ``N(chi, I sigma_p^2)``; it also breaks the symmetry
that causes deadlock), positions with sigma_p and initial velocities with sigma_v in
3D (section 7.6.5).

>>> s = get("direct2d")
>>> s.n_agents, s.dim, s.positions.tolist()
(2, 2, [[-10.0, 0.0], [10.0, 0.0]])
>>> get("concentric:4").n_agents
4
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from iavoid._errors import ScenarioError
from iavoid._native import InvalidArgumentError
from iavoid.agents import GUIDANCE
from iavoid.obstacles import Obstacle, box, from_table, hull, polygon, wall
from iavoid.sensors import (
    IDEAL,
    REFERENCE_CODE,
    REPRESENTATIVE_2D,
    REPRESENTATIVE_3D,
    VELOCITY_MODELS,
    SensorModel,
)
from iavoid.solvers import METHODS, check_params

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python < 3.11 only
    try:
        import tomli as tomllib
    except ImportError:
        tomllib = None

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = [
    "Scenario",
    "ScenarioError",
    "concentric",
    "corridor",
    "doorway",
    "from_dict",
    "get",
    "load",
    "names",
    "pillars3d",
    "rvo_blocks",
    "rvo_circle",
    "rvo_sphere",
    "sphere",
    "window3d",
]


def _frozen(a: Any, dtype: Any = np.float64) -> Any:
    arr = np.array(a, dtype=dtype)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class Scenario:
    """One experiment: agents, waypoints, parameters, sensing conditions.

    Arrays are read-only.  Per-agent parameters are ``(N,)`` arrays.

    Attributes:
        name, description, source: labels (``source`` cites the thesis table).
        dim: 2 or 3.
        positions, velocities: ``(N, D)`` initial states.
        waypoints: ``(N, W, D)``; agent i uses ``waypoints[i, :waypoint_counts[i]]``
            in order (unused rows repeat the last waypoint).
        waypoint_counts: ``(N,)`` number of waypoints of each agent (>= 1).
        radius, max_speed, pref_speed: ``(N,)``.
        agent_names: one label per agent.
        dt: time step (s); max_steps: cycle limit.
        neighbor_dist, max_neighbors: detection range and neighbour cap.
        turn_rate: heading (and pitch) rate limit in rad/s; ``inf`` = holonomic.
        waypoint_radius: waypoint radius r_wp (m); tolerance: iota (m), used for both
            the waypoint test ``||p - w|| < r_i + r_wp - iota`` and the collision test
            ``||p_i - p_j|| < r_i + r_j - iota``.
        arrival_time: None for the thesis's constant preferred speed (eq. 6.4); a
            time in s makes the preferred speed ``min(v_pref, distance / arrival_time)``.
        guidance: waypoint guidance law (``iavoid.agents.GUIDANCE``): ``"direct"``
            (eq. 6.4, the thesis's) or ``"fit_turn"`` (the preferred speed capped so
            that the waypoint lies outside the turning circle).
        idle_at_goal: True (the thesis): an agent at its last waypoint stops and goes
            idle; False (RVO2): it keeps steering to its goal and avoiding others.
        perturb_position, perturb_velocity: Monte-Carlo sigmas (m, m/s).
        sensing: named sensing conditions (at least ``ideal`` and ``representative``).
        solver_params: per-method keyword arguments for ``iavoid.avoid``.
        obstacles: static obstacles (``iavoid.obstacles``): 2D polygons and walls, or
            3D convex bodies; shared by every run.
    """

    name: str
    description: str
    source: str
    dim: int
    positions: FloatArray
    velocities: FloatArray
    waypoints: FloatArray
    waypoint_counts: IntArray
    radius: FloatArray
    max_speed: FloatArray
    pref_speed: FloatArray
    agent_names: Tuple[str, ...]
    dt: float = 0.25
    max_steps: int = 1000
    neighbor_dist: float = 15.0
    max_neighbors: int = 10
    turn_rate: float = 0.25
    waypoint_radius: float = 0.1
    tolerance: float = 1e-3
    arrival_time: Optional[float] = None
    guidance: str = "direct"
    idle_at_goal: bool = True
    perturb_position: float = 0.0
    perturb_velocity: float = 0.0
    sensing: Mapping[str, SensorModel] = field(default_factory=dict)
    solver_params: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    obstacles: Tuple[Obstacle, ...] = ()

    @property
    def n_agents(self) -> int:
        """Number of agents N."""
        return int(self.positions.shape[0])

    @property
    def reach_distance(self) -> FloatArray:
        """``r_i + r_wp - iota`` per agent: a waypoint closer than this is reached."""
        return np.asarray(self.radius + self.waypoint_radius - self.tolerance)

    def sensor(self, name: str) -> SensorModel:
        """The sensing condition called ``name``.

        >>> get("direct2d").sensor("representative").sigma_range
        0.5
        """
        try:
            return self.sensing[name]
        except KeyError:
            known = ", ".join(sorted(self.sensing))
            raise ValueError(
                f"scenario {self.name!r} has no sensing condition {name!r} (known: {known})"
            ) from None

    def with_params(self, **changes: Any) -> Scenario:
        """A copy with scalar parameters changed (e.g. ``turn_rate=0.5``), validated.

        >>> get("direct2d").with_params(turn_rate=0.5).turn_rate
        0.5
        """
        unknown = set(changes) - _SCALAR_FIELDS
        if unknown:
            raise ValueError(f"unknown scenario parameter(s): {', '.join(sorted(unknown))}")
        for key, value in changes.items():
            _check_scalar(key, value, self.name)
        return replace(self, **changes)

    def perturbed(
        self, z_position: FloatArray, z_waypoint: FloatArray, z_velocity: FloatArray
    ) -> Tuple[FloatArray, FloatArray, FloatArray]:
        """Monte-Carlo initial conditions from standard normal deviates.

        ``z_position`` ``(B, N, D)``, ``z_waypoint`` ``(B, N, W, D)``, ``z_velocity``
        ``(B, N, D)`` -> (positions, waypoints, velocities) with shapes ``(B, N, D)``,
        ``(B, N, W, D)``, ``(B, N, D)``.  Waypoints move with sigma_p in 2D and 3D
        (OpenMAS perturbs every object, section 7.6.5); velocities with sigma_v.
        """
        sp, sv = self.perturb_position, self.perturb_velocity
        return (
            self.positions + sp * z_position,
            self.waypoints + sp * z_waypoint,
            self.velocities + sv * z_velocity,
        )


_SCALAR_FIELDS = {
    "dt",
    "max_steps",
    "neighbor_dist",
    "max_neighbors",
    "turn_rate",
    "waypoint_radius",
    "tolerance",
    "arrival_time",
    "guidance",
    "perturb_position",
    "perturb_velocity",
}


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


#: The largest magnitude a scenario's coordinates, lengths, speeds, times and noise levels
#: may have (and ``dt`` times the fastest speed): beyond it, the differences and products
#: of a simulation step overflow to inf and NaN. Loading rejects larger values, naming them.
MAX_MAGNITUDE = 1e300


def _too_large(value: float) -> bool:
    return abs(value) > MAX_MAGNITUDE


def _check_scalar(key: str, value: Any, source: str = "") -> None:
    """Validate one scalar parameter; raise ScenarioError naming it."""
    if key in ("max_steps", "max_neighbors"):
        if not isinstance(value, int) or isinstance(value, bool) or value < 1:
            raise ScenarioError(key, f"must be an integer >= 1, got {value!r}", source)
        return
    if key == "arrival_time" and value is None:
        return
    if key == "guidance":
        if value not in GUIDANCE:
            raise ScenarioError(key, f"must be one of {', '.join(GUIDANCE)}, got {value!r}", source)
        return
    if not _is_number(value) or math.isnan(value):
        raise ScenarioError(key, f"must be a number, got {value!r}", source)
    if key == "turn_rate":
        if not value > 0:
            raise ScenarioError(key, f"must be > 0 (inf for no limit), got {value!r}", source)
        return
    if not math.isfinite(value):
        raise ScenarioError(key, f"must be finite, got {value!r}", source)
    if _too_large(value):
        raise ScenarioError(key, f"must be at most {MAX_MAGNITUDE:g}, got {value!r}", source)
    if key in ("dt", "neighbor_dist", "arrival_time") and not value > 0:
        raise ScenarioError(key, f"must be > 0, got {value!r}", source)
    if value < 0:
        raise ScenarioError(key, f"must be >= 0, got {value!r}", source)


def _check_solver_params(scenario: Scenario, source: str) -> None:
    """Solver parameters of the built-in methods are checked at load time, naming the
    field (:func:`iavoid.solvers.check_params`, the check every solver call makes). Tables
    of other names are kept for custom solvers (``iavoid.run`` looks them up by name)."""
    for method, params in scenario.solver_params.items():
        if method not in METHODS:
            continue
        try:
            check_params(method, scenario.dim, params, dt=scenario.dt)
        except InvalidArgumentError as e:
            message = str(e).split(": ", 1)[-1]
            raise ScenarioError(f"solver.{method}.{e.argument}", message, source) from None


def _default_sensing(dim: int) -> Dict[str, SensorModel]:
    return {
        "ideal": IDEAL,
        "representative": REPRESENTATIVE_2D if dim == 2 else REPRESENTATIVE_3D,
        "code": REFERENCE_CODE,
        "code-2018": REFERENCE_CODE.replace(noise_model="gaussian", velocity_model="differenced"),
        "exact-velocity": (REPRESENTATIVE_2D if dim == 2 else REPRESENTATIVE_3D).replace(
            sigma_velocity=0.0
        ),
    }


# ---------------------------------------------------------------------------------------
# From a mapping (the parsed TOML), validated field by field.

_TOP_KEYS = _SCALAR_FIELDS | {
    "name",
    "description",
    "source",
    "dim",
    "idle_at_goal",
    "radius",
    "max_speed",
    "pref_speed",
    "perturbation",
    "sensing",
    "solver",
    "agents",
    "obstacles",
}
_AGENT_KEYS = {"name", "position", "velocity", "waypoints", "radius", "max_speed", "pref_speed"}
_SENSOR_KEYS = {
    "angle": "sigma_angle",
    "range": "sigma_range",
    "velocity": "sigma_velocity",
    "position": "sigma_position",
    "confidence": "confidence",
    "velocity_model": "velocity_model",
}


def _vector(value: Any, dim: int, path: str, src: str) -> List[float]:
    if not isinstance(value, list) or len(value) != dim:
        raise ScenarioError(path, f"expected a list of {dim} numbers, got {value!r}", src)
    for i, x in enumerate(value):
        if not _is_number(x) or not math.isfinite(x):
            raise ScenarioError(f"{path}[{i}]", f"expected a finite number, got {x!r}", src)
        if _too_large(float(x)):
            raise ScenarioError(
                f"{path}[{i}]", f"must be at most {MAX_MAGNITUDE:g} in magnitude, got {x!r}", src
            )
    return [float(x) for x in value]


def _positive(value: Any, path: str, src: str, allow_zero: bool = False) -> float:
    if (
        not _is_number(value)
        or not math.isfinite(value)
        or value < 0
        or (value == 0 and not allow_zero)
    ):
        bound = ">= 0" if allow_zero else "> 0"
        raise ScenarioError(path, f"must be a finite number {bound}, got {value!r}", src)
    if _too_large(float(value)):
        raise ScenarioError(path, f"must be at most {MAX_MAGNITUDE:g}, got {value!r}", src)
    return float(value)


def from_dict(data: Mapping[str, Any], source: str = "") -> Scenario:
    """Build and validate a :class:`Scenario` from a mapping shaped like the TOML files.

    Required: ``name``, ``dim``, ``agents`` (each with ``position`` and ``waypoints``);
    everything else has the defaults of :class:`Scenario` (``radius`` 0.5, ``max_speed``
    4, ``pref_speed`` 2 unless given at the top or per agent).

    >>> s = from_dict({"name": "x", "dim": 2, "agents": [
    ...     {"position": [0, 0], "waypoints": [[5, 0]]}]})
    >>> s.radius.tolist(), s.sensing["representative"].sigma_range
    ([0.5], 0.5)
    >>> try:
    ...     from_dict({"name": "x", "dim": 2, "agents": [{"position": [0, 0, 1]}]})
    ... except ScenarioError as e:
    ...     print(e.field)
    agents[0].position
    """
    src = source
    if not isinstance(data, Mapping):
        raise ScenarioError("<top>", "a scenario must be a table of fields", src)
    unknown = set(data) - _TOP_KEYS
    if unknown:
        raise ScenarioError(
            sorted(unknown)[0], f"unknown field (known: {', '.join(sorted(_TOP_KEYS))})", src
        )
    name = data.get("name")
    if not isinstance(name, str) or not name:
        raise ScenarioError("name", f"must be a non-empty string, got {name!r}", src)
    src = src or name
    for key in ("description", "source"):
        if key in data and not isinstance(data[key], str):
            raise ScenarioError(key, f"must be a string, got {data[key]!r}", src)
    dim = data.get("dim")
    if dim not in (2, 3) or isinstance(dim, bool):
        raise ScenarioError("dim", f"must be 2 or 3, got {dim!r}", src)
    scalars: Dict[str, Any] = {}
    for key in _SCALAR_FIELDS - {"perturb_position", "perturb_velocity"}:
        if key in data:
            _check_scalar(key, data[key], src)
            keep = key in ("max_steps", "max_neighbors", "guidance")
            scalars[key] = data[key] if keep else float(data[key])
    if "idle_at_goal" in data:
        if not isinstance(data["idle_at_goal"], bool):
            raise ScenarioError(
                "idle_at_goal", f"must be true or false, got {data['idle_at_goal']!r}", src
            )
        scalars["idle_at_goal"] = data["idle_at_goal"]
    defaults = {"radius": 0.5, "max_speed": 4.0, "pref_speed": 2.0}
    for key in defaults:
        if key in data:
            defaults[key] = _positive(data[key], key, src)

    pert = data.get("perturbation", {})
    if not isinstance(pert, Mapping):
        raise ScenarioError("perturbation", "must be a table", src)
    for key in pert:
        if key not in ("position", "velocity"):
            raise ScenarioError(
                f"perturbation.{key}", "unknown field (known: position, velocity)", src
            )
    p_pos = _positive(pert.get("position", 0.0), "perturbation.position", src, allow_zero=True)
    p_vel = _positive(pert.get("velocity", 0.0), "perturbation.velocity", src, allow_zero=True)

    agents = data.get("agents")
    if not isinstance(agents, list) or not agents:
        raise ScenarioError("agents", "must be a non-empty array of tables ([[agents]])", src)
    positions: List[List[float]] = []
    velocities: List[List[float]] = []
    wps: List[List[List[float]]] = []
    names_: List[str] = []
    per: Dict[str, List[float]] = {k: [] for k in defaults}
    for i, agent in enumerate(agents):
        path = f"agents[{i}]"
        if not isinstance(agent, Mapping):
            raise ScenarioError(path, "must be a table", src)
        bad = set(agent) - _AGENT_KEYS
        if bad:
            raise ScenarioError(
                f"{path}.{sorted(bad)[0]}",
                f"unknown field (known: {', '.join(sorted(_AGENT_KEYS))})",
                src,
            )
        if "position" not in agent:
            raise ScenarioError(f"{path}.position", "missing", src)
        positions.append(_vector(agent["position"], dim, f"{path}.position", src))
        velocities.append(_vector(agent.get("velocity", [0.0] * dim), dim, f"{path}.velocity", src))
        w = agent.get("waypoints")
        if not isinstance(w, list) or not w:
            raise ScenarioError(
                f"{path}.waypoints", f"expected a non-empty list of points, got {w!r}", src
            )
        wps.append([_vector(p, dim, f"{path}.waypoints[{j}]", src) for j, p in enumerate(w)])
        nm = agent.get("name", f"agent{i + 1}")
        if not isinstance(nm, str):
            raise ScenarioError(f"{path}.name", f"must be a string, got {nm!r}", src)
        names_.append(nm)
        for key, default in defaults.items():
            per[key].append(
                _positive(agent[key], f"{path}.{key}", src) if key in agent else default
            )

    sensing = _default_sensing(dim)
    raw_sensing = data.get("sensing", {})
    if not isinstance(raw_sensing, Mapping):
        raise ScenarioError("sensing", "must be a table of sensing conditions", src)
    for cond, table in raw_sensing.items():
        path = f"sensing.{cond}"
        if not isinstance(table, Mapping):
            raise ScenarioError(path, "must be a table", src)
        kwargs: Dict[str, Any] = {}
        for key, value in table.items():
            if key not in _SENSOR_KEYS:
                raise ScenarioError(
                    f"{path}.{key}", f"unknown field (known: {', '.join(_SENSOR_KEYS)})", src
                )
            if key == "velocity_model":
                if value not in VELOCITY_MODELS:
                    raise ScenarioError(
                        f"{path}.{key}",
                        f"must be one of {', '.join(VELOCITY_MODELS)}, got {value!r}",
                        src,
                    )
                kwargs["velocity_model"] = value
            else:
                kwargs[_SENSOR_KEYS[key]] = _positive(
                    value, f"{path}.{key}", src, allow_zero=key != "confidence"
                )
        base = sensing.get(cond, IDEAL)
        sensing[cond] = base.replace(**kwargs)

    solver: Dict[str, Dict[str, Any]] = {}
    raw_solver = data.get("solver", {})
    if not isinstance(raw_solver, Mapping):
        raise ScenarioError("solver", "must be a table of per-method tables", src)
    for method, table in raw_solver.items():
        if not isinstance(table, Mapping):
            raise ScenarioError(f"solver.{method}", "must be a table of parameters", src)
        for key, value in table.items():
            if not (_is_number(value) or isinstance(value, (str, bool))):
                raise ScenarioError(
                    f"solver.{method}.{key}",
                    f"must be a number, string or boolean, got {value!r}",
                    src,
                )
        solver[str(method)] = dict(table)

    raw_obstacles = data.get("obstacles", [])
    if not isinstance(raw_obstacles, list):
        raise ScenarioError("obstacles", "must be an array of tables ([[obstacles]])", src)
    obstacles = tuple(
        from_table(t, int(dim), f"obstacles[{i}]", src) for i, t in enumerate(raw_obstacles)
    )

    dt = float(scalars.get("dt", Scenario.__dataclass_fields__["dt"].default))
    fastest = max(max(per["max_speed"]), max(per["pref_speed"]))
    if _too_large(dt * fastest):
        raise ScenarioError(
            "dt",
            f"dt x the fastest speed must be at most {MAX_MAGNITUDE:g} "
            f"(a step's displacement), got {dt!r} x {fastest!r}",
            src,
        )
    scenario = _assemble(
        name=name,
        description=str(data.get("description", "")),
        source=str(data.get("source", "")),
        dim=int(dim),
        positions=positions,
        velocities=velocities,
        waypoints=wps,
        agent_names=names_,
        radius=per["radius"],
        max_speed=per["max_speed"],
        pref_speed=per["pref_speed"],
        perturb_position=p_pos,
        perturb_velocity=p_vel,
        sensing=sensing,
        solver_params=solver,
        obstacles=obstacles,
        **scalars,
    )
    _check_solver_params(scenario, src)
    return scenario


def _assemble(
    *,
    positions: Any,
    velocities: Any,
    waypoints: Union[List[List[List[float]]], FloatArray],
    radius: Any,
    max_speed: Any,
    pref_speed: Any,
    agent_names: Optional[List[str]] = None,
    sensing: Optional[Dict[str, SensorModel]] = None,
    **kwargs: Any,
) -> Scenario:
    """Pad waypoint lists to a common length and freeze the arrays (an ``(N, W, D)``
    array of waypoints is taken as it is, every agent using all W)."""
    n = len(waypoints)
    dim = int(kwargs["dim"])
    counts: Any
    if isinstance(waypoints, np.ndarray):
        counts = np.full(n, waypoints.shape[1], dtype=np.int64)
        padded_array = np.asarray(waypoints, dtype=np.float64)
    else:
        counts = [len(w) for w in waypoints]
        width = max(counts)
        padded = [list(w) + [w[-1]] * (width - len(w)) for w in waypoints]
        padded_array = np.array(padded, dtype=np.float64).reshape(n, width, dim)
    names_ = agent_names if agent_names is not None else [f"agent{i + 1}" for i in range(n)]
    return Scenario(
        positions=_frozen(positions),
        velocities=_frozen(velocities),
        waypoints=_frozen(padded_array),
        waypoint_counts=_frozen(counts, np.int64),
        radius=_frozen(np.broadcast_to(np.asarray(radius, dtype=np.float64), (n,))),
        max_speed=_frozen(np.broadcast_to(np.asarray(max_speed, dtype=np.float64), (n,))),
        pref_speed=_frozen(np.broadcast_to(np.asarray(pref_speed, dtype=np.float64), (n,))),
        agent_names=tuple(names_),
        sensing=sensing if sensing is not None else _default_sensing(dim),
        **kwargs,
    )


def loads(text: str, source: str = "") -> Scenario:
    """Parse and validate a scenario from TOML text (see :func:`from_dict`)."""
    if tomllib is None:  # pragma: no cover - Python < 3.11 without tomli
        raise ImportError("reading TOML on Python < 3.11 needs tomli: pip install 'iavoid[sim]'")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError("<toml>", f"not valid TOML: {exc}", source) from None
    except RecursionError:
        raise ScenarioError("<toml>", "not valid TOML: nested too deeply", source) from None
    try:
        return from_dict(data, source)
    except RecursionError:  # pragma: no cover - parsed data is checked level by level
        raise ScenarioError("<toml>", "nested too deeply", source) from None


def load(path: Union[str, Path]) -> Scenario:
    """Load and validate a scenario TOML file.

    >>> import tempfile, os
    >>> with tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False) as f:
    ...     _ = f.write('name = "x"\\ndim = 2\\ndt = -1\\n[[agents]]\\nposition = [0, 0]\\n'
    ...                 'waypoints = [[1, 0]]\\n')
    >>> try:
    ...     load(f.name)
    ... except ScenarioError as e:
    ...     print(e.field)
    dt
    >>> os.unlink(f.name)
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError("<file>", f"not UTF-8 text: {exc}", str(p)) from None
    return loads(text, source=str(p))


# ---------------------------------------------------------------------------------------
# Generated scenarios.


#: ORCA as the thesis ran it: the RVO2 port with a 10 s time horizon (docs/reproduction.md).
_THESIS_ORCA = {"time_horizon": 10.0}


def _thesis_agents() -> Dict[str, Any]:
    """Agent and run parameters shared by the generated thesis scenarios (Tables 6.1, 7.2)."""
    return {
        "radius": 0.5,
        "max_speed": 4.0,
        "pref_speed": 2.0,
        "max_steps": 1000,
        "neighbor_dist": 15.0,
        "turn_rate": 0.25,
        "waypoint_radius": 0.1,
        "tolerance": 1e-3,
        "perturb_position": 0.5,
        "solver_params": {"orca": dict(_THESIS_ORCA)},
    }


def _ring_angles(n: int) -> FloatArray:
    return np.asarray(2.0 * np.pi * np.arange(n) / n)


def concentric(
    n: int,
    *,
    radius: float = 10.0,
    waypoint_radius: float = 20.0,
    speed: float = 2.0,
) -> Scenario:
    """N agents on a ring, flying to antipodal waypoints on a larger ring (section 6.4).

    Agent k sits at ``radius (-cos t_k, sin t_k)``, ``t_k = 2 pi k / n`` (the thesis's
    ring convention, which puts agent 1 at (-10, 0)), starts at ``speed`` toward the
    centre, and aims at ``waypoint_radius (cos t_k, -sin t_k)``.  Parameters of Table 6.1.

    >>> s = concentric(10)
    >>> s.positions[1].round(2).tolist(), s.waypoints[1, 0].round(2).tolist()
    ([-8.09, 5.88], [16.18, -11.76])
    """
    if not isinstance(n, int) or isinstance(n, bool) or n < 2:
        raise ScenarioError("n", f"concentric needs an integer number of agents >= 2, got {n!r}")
    t = _ring_angles(n)
    unit = np.stack([-np.cos(t), np.sin(t)], axis=-1)
    return _assemble(
        name=f"concentric:{n}",
        description=f"2D concentric collision: {n} agents on a {radius:g} m ring",
        source="Douthwaite 2020, section 6.4 / Table 6.7 (parameters Table 6.1)",
        dim=2,
        positions=radius * unit,
        velocities=-speed * unit,
        waypoints=(-waypoint_radius * unit)[:, None, :],
        dt=0.25,
        max_neighbors=n - 1,
        perturb_velocity=0.0,
        **_thesis_agents(),
    )


def fibonacci_sphere(n: int) -> FloatArray:
    """n unit vectors spread evenly over the sphere (golden-angle spiral), ``(n, 3)``.

    >>> p = fibonacci_sphere(50)
    >>> bool(np.allclose(np.linalg.norm(p, axis=1), 1.0)), bool(abs(p.mean(axis=0)).max() < 0.05)
    (True, True)
    """
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    r = np.sqrt(1.0 - z * z)
    phi = np.pi * (3.0 - np.sqrt(5.0)) * i
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=-1)


def sphere(
    n: int, *, radius: float = 10.0, waypoint_radius: float = 15.0, speed: float = 2.0
) -> Scenario:
    """N agents spread evenly on a sphere, flying through the centre to antipodal
    waypoints (the 3D analogue of :func:`concentric`, parameters of Table 7.2).

    The points are a golden-angle (Fibonacci) spiral, so they are evenly spread for
    any N; the waypoint of an agent at ``radius u`` is ``-waypoint_radius u``.

    >>> s = sphere(6)
    >>> s.dim, s.n_agents, bool(np.allclose(np.linalg.norm(s.positions, axis=1), 10.0))
    (3, 6, True)
    """
    if not isinstance(n, int) or isinstance(n, bool) or n < 2:
        raise ScenarioError("n", f"sphere needs an integer number of agents >= 2, got {n!r}")
    unit = fibonacci_sphere(n)
    return _assemble(
        name=f"sphere:{n}",
        description=f"3D concentric sphere: {n} agents on a {radius:g} m sphere",
        source="Douthwaite 2020, section 7.6.5 (parameters Table 7.2)",
        dim=3,
        positions=radius * unit,
        velocities=-speed * unit,
        waypoints=(-waypoint_radius * unit)[:, None, :],
        dt=0.2,
        max_neighbors=min(n - 1, 10),
        perturb_velocity=0.5,
        **_thesis_agents(),
    )


#: ORCA parameters of the RVO2 examples (time horizons, s).  Passed to ``iavoid.avoid``
#: for ``method="orca"``; names follow the solver API.
_RVO_ORCA = {"time_horizon": 10.0}


def rvo_circle() -> Scenario:
    """RVO2's ``Circle`` example: 250 agents on a 200 m circle swap to the antipode.

    dt 0.25 s, radius 1.5 m, max speed 2 m/s, neighbour distance 15 m, 10 neighbours,
    ORCA time horizon 10 s; the preferred velocity is the goal direction at 1 m/s,
    slowing over the last metre (``arrival_time = 1``); an agent is at its goal within
    its radius (``waypoint_radius = iota``) and, as in RVO2, keeps avoiding the others
    there (``idle_at_goal = False``).  Holonomic (no turn limit).
    """
    n = 250
    t = 2.0 * np.pi * np.arange(n) / n
    p = 200.0 * np.stack([np.cos(t), np.sin(t)], axis=-1)
    return _assemble(
        name="rvo_circle",
        description="RVO2 Circle benchmark: 250 agents on a 200 m circle, antipodal goals",
        source="RVO2 Library 2.0, examples/Circle.cpp",
        dim=2,
        positions=p,
        velocities=np.zeros_like(p),
        waypoints=[[list(-q)] for q in p],
        radius=1.5,
        max_speed=2.0,
        pref_speed=1.0,
        dt=0.25,
        max_steps=4000,
        neighbor_dist=15.0,
        max_neighbors=10,
        turn_rate=math.inf,
        waypoint_radius=1e-3,
        tolerance=1e-3,
        arrival_time=1.0,
        idle_at_goal=False,
        solver_params={"orca": dict(_RVO_ORCA)},
    )


def rvo_sphere() -> Scenario:
    """RVO2-3D's ``Sphere`` example: agents on a 100 m sphere swap to the antipode.

    The C++ loops ``for (float a = 0; a < M_PI; a += 0.1f)`` over rings of radius
    ``100 sin a`` at height ``100 cos a``, with ``ceil(r / 2.5)`` agents per ring; this
    reproduces it in float32 as the C++ does.  dt 0.125 s, radius 1.5 m, max speed 2,
    neighbour distance 15 m, 10 neighbours, time horizon 10 s; goal reached within
    twice the radius; preferred speed 1 m/s slowing over the last metre; agents keep
    avoiding at their goals; holonomic.
    """
    pts: List[List[float]] = []
    a = np.float32(0.0)
    f32 = np.float32
    while a < f32(np.pi):
        z = f32(100.0) * f32(np.cos(a))
        r = f32(100.0) * f32(np.sin(a))
        count = r / f32(2.5)
        i = 0
        while f32(i) < count:
            ang = f32(i) * f32(2.0) * f32(np.pi) / count
            pts.append([float(r * f32(np.cos(ang))), float(r * f32(np.sin(ang))), float(z)])
            i += 1
        a = f32(a + f32(0.1))
    p = np.array(pts)
    return _assemble(
        name="rvo_sphere",
        description=f"RVO2-3D Sphere benchmark: {len(p)} agents on a 100 m sphere, antipodal goals",
        source="RVO2-3D Library 1.0, examples/Sphere.cpp",
        dim=3,
        positions=p,
        velocities=np.zeros_like(p),
        waypoints=[[list(-q)] for q in p],
        radius=1.5,
        max_speed=2.0,
        pref_speed=1.0,
        dt=0.125,
        max_steps=8000,
        neighbor_dist=15.0,
        max_neighbors=10,
        turn_rate=math.inf,
        waypoint_radius=1.5 + 1e-3,
        tolerance=1e-3,
        arrival_time=1.0,
        idle_at_goal=False,
        solver_params={"orca": dict(_RVO_ORCA)},
    )


def crowd(n: int, *, dim: int = 2, spacing: Optional[float] = None) -> Scenario:
    """N agents placed uniformly at a fixed density, each flying to a random goal.

    The agents fill a square (2D) or cube (3D) lattice of pitch ``spacing`` (default
    4 m in 2D, 5 m in 3D: the density does not change with N), each jittered by up to
    +-30 % of the pitch (so no two start closer than 40 % of it), with goals drawn
    uniformly over the same region; the draws are fixed by N (``SeedSequence([N, dim])``).
    Agents as in RVO2's examples (radius 0.5 m, max speed 2 m/s, preferred 1.5 m/s
    slowing over the last metre, neighbour distance 10 m, 10 neighbours, holonomic,
    avoiding on at their goals); a benchmark world for large N (``crowd:100000``).

    >>> s = crowd(9)
    >>> s.n_agents, s.dim, float(s.positions.max() - s.positions.min()) < 12.0 + 2.5
    (9, 2, True)
    >>> crowd(27, dim=3).waypoints.shape
    (27, 1, 3)
    """
    if not isinstance(n, int) or isinstance(n, bool) or n < 2:
        raise ScenarioError("n", f"crowd needs an integer number of agents >= 2, got {n!r}")
    if dim not in (2, 3):
        raise ScenarioError("dim", f"crowd exists in 2D and 3D, got {dim!r}")
    pitch = float(spacing if spacing is not None else (4.0 if dim == 2 else 5.0))
    rng = np.random.default_rng(np.random.SeedSequence([n, dim]))
    side = int(math.ceil(n ** (1.0 / dim) - 1e-9))
    while side**dim < n:
        side += 1
    grid = np.stack(np.unravel_index(np.arange(n), (side,) * dim), axis=-1).astype(np.float64)
    centre = 0.5 * (side - 1)
    positions = (grid - centre) * pitch + rng.uniform(-0.3, 0.3, (n, dim)) * pitch
    half = (centre + 0.3) * pitch
    goals = rng.uniform(-half, half, (n, 1, dim))
    return _assemble(
        name=f"crowd:{n}" if dim == 2 else f"crowd3d:{n}",
        description=f"{dim}D crowd: {n} agents at one per {pitch:g} m lattice cell, random goals",
        source="iavoid benchmark world (uniform density, random goals)",
        dim=dim,
        positions=positions,
        velocities=np.zeros((n, dim)),
        waypoints=goals,
        radius=0.5,
        max_speed=2.0,
        pref_speed=1.5,
        dt=0.25 if dim == 2 else 0.2,
        max_steps=2000,
        neighbor_dist=10.0,
        max_neighbors=min(n - 1, 10),
        turn_rate=math.inf,
        waypoint_radius=1e-3,
        tolerance=1e-3,
        arrival_time=1.0,
        idle_at_goal=False,
        solver_params={"orca": dict(_RVO_ORCA)},
    )


def _crowd3d(n: int) -> Scenario:
    return crowd(n, dim=3)


# ---------------------------------------------------------------------------------------
# Scenarios with static obstacles: doorway, corridor, RVO2's Blocks, a 3D wall
# with a window, a 3D pillar field. Agents are holonomic and, as in RVO2's examples, steer
# to their waypoints at the preferred speed, slowing over the last metre (arrival_time
# 1 s), and keep avoiding at their goals (idle_at_goal False). The 2D ones have Table
# 6.1's agents (r 0.5 m, dt 0.25 s) except Blocks (RVO2's own), the 3D ones Table 7.2's
# (dt 0.2 s). ORCA's obstacle horizon is set per scenario.

_ORCA_2D = {"time_horizon": 5.0, "time_horizon_obst": 2.0}
_ORCA_3D = {"time_horizon": 5.0, "time_horizon_obst": 2.0}


def _common(dim: int) -> Dict[str, Any]:
    return {
        "radius": 0.5,
        "max_speed": 2.0,
        "pref_speed": 1.5,
        "dt": 0.25 if dim == 2 else 0.2,
        "neighbor_dist": 10.0,
        "max_neighbors": 10,
        "turn_rate": math.inf,
        "waypoint_radius": 0.1,
        "tolerance": 1e-3,
        "arrival_time": 1.0,
        "idle_at_goal": False,
        "perturb_position": 0.1,
        "solver_params": {"orca": dict(_ORCA_2D if dim == 2 else _ORCA_3D)},
    }


def _rect(x0: float, y0: float, x1: float, y1: float) -> Obstacle:
    """A solid axis-aligned rectangle, counter-clockwise."""
    return polygon([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])


def doorway(gap: float = 2.4, per_side: int = 4) -> Scenario:
    """Two groups swap sides through a doorway a little wider than two agents.

    A 0.4 m thick wall along x = 0 (from y = -10 to 10) has a ``gap`` m opening
    centred on y = 0 (2.4 m: two 1 m agents abreast with 0.2 m each side). Each
    group of ``per_side`` agents starts 6 m from the wall and flies via the doorway
    (a waypoint 1.5 m before it and one 1.5 m past it) to the other group's start.
    """
    half = gap / 2.0
    obstacles = (_rect(-0.2, half, 0.2, 10.0), _rect(-0.2, -10.0, 0.2, -half))
    ys = 1.5 * (np.arange(per_side) - (per_side - 1) / 2.0)  # 1.5 m apart
    pos: List[List[float]] = []
    wps: List[List[List[float]]] = []
    for side in (-1.0, 1.0):
        for y in ys:
            pos.append([6.0 * side, float(y)])
            wps.append([[1.5 * side, 0.0], [-1.5 * side, 0.0], [-6.0 * side, float(y)]])
    common = _common(2)
    common["waypoint_radius"] = 0.6
    return _assemble(
        name="doorway",
        description=f"2D doorway: {2 * per_side} agents swap sides through a {gap:g} m gap",
        source="issue 17 (thesis section 8.1: doorways and walls); Table 6.1 agents",
        dim=2,
        positions=np.array(pos),
        velocities=np.zeros((len(pos), 2)),
        waypoints=wps,
        max_steps=1200,
        obstacles=obstacles,
        **common,
    )


def corridor(per_direction: int = 4, length: float = 20.0, width: float = 4.0) -> Scenario:
    """Oncoming traffic in a corridor: two walls ``width`` m apart and ``length`` m
    long between two open areas, ``per_direction`` agents each way (two lanes, ranks
    of two 2.5 m apart, the first rank 3 m outside the corridor's end) flying through
    it to the other group's start.

    Starts and goals lie outside the corridor: with them inside it (the first version,
    walls 30 m long, ranks 3 m from the ends) the first group to arrive, waiting at its
    goals two abreast, left a 1 m gap that the other group's pushed-back agents could
    not pass, and agents pushed round a wall's end had their goal right behind the
    wall, which straight-line guidance cannot leave (docs/obstacles.md)."""
    half_l, half_w = length / 2.0, width / 2.0
    obstacles = (
        wall([[-half_l, half_w], [half_l, half_w]]),
        wall([[-half_l, -half_w], [half_l, -half_w]]),
    )
    # Two lanes 2 m apart; each direction's agents in ranks of two, 2.5 m apart.
    lanes = (-1.0, 1.0)
    pos: List[List[float]] = []
    wps: List[List[List[float]]] = []
    start = half_l + 3.0
    for side in (-1.0, 1.0):
        for i in range(per_direction):
            x, y = start + 2.5 * (i // 2), lanes[i % 2]
            pos.append([-x * side, y])
            wps.append([[x * side, y]])
    return _assemble(
        name="corridor",
        description=f"2D corridor, {width:g} m wide: {per_direction} agents each way",
        source="issue 17 (oncoming traffic between walls); Table 6.1 agents",
        dim=2,
        positions=np.array(pos),
        velocities=np.zeros((len(pos), 2)),
        waypoints=wps,
        max_steps=1200,
        obstacles=obstacles,
        **_common(2),
    )


#: RVO2's Blocks example: four blocks, counter-clockwise.
BLOCKS = (
    ((-10.0, 40.0), (-40.0, 40.0), (-40.0, 10.0), (-10.0, 10.0)),
    ((10.0, 40.0), (10.0, 10.0), (40.0, 10.0), (40.0, 40.0)),
    ((10.0, -40.0), (40.0, -40.0), (40.0, -10.0), (10.0, -10.0)),
    ((-10.0, -40.0), (-10.0, -10.0), (-40.0, -10.0), (-40.0, -40.0)),
)


def rvo_blocks() -> Scenario:
    """RVO2's ``Blocks`` example: four groups of 25 agents cross between four blocks.

    Agents at ``(sx (55 + 10 i), sy (55 + 10 j))`` for i, j < 5 and the four sign
    pairs, each group's goal ``(-75 sx, -75 sy)``; dt 0.25 s, radius 2 m, max speed
    2 m/s, neighbour distance 15 m, 10 neighbours, time horizons 5 s (agents and
    obstacles); preferred velocity the goal direction at 1 m/s slowing over the last
    metre (RVO2's example adds a 1e-4 m/s random perturbation, left out here); a
    goal is reached within 20 m (RVO2's ``reachedGoal``), and agents keep avoiding
    there. Holonomic.
    """
    pos: List[List[float]] = []
    wps: List[List[List[float]]] = []
    for i in range(5):
        for j in range(5):
            for sx, sy in ((1, 1), (-1, 1), (1, -1), (-1, -1)):
                pos.append([sx * (55.0 + 10.0 * i), sy * (55.0 + 10.0 * j)])
                wps.append([[-sx * 75.0, -sy * 75.0]])
    p = np.array(pos)
    return _assemble(
        name="rvo_blocks",
        description="RVO2 Blocks benchmark: 100 agents in four groups cross between four blocks",
        source="RVO2 Library 2.0, examples/Blocks.cpp",
        dim=2,
        positions=p,
        velocities=np.zeros_like(p),
        waypoints=wps,
        radius=2.0,
        max_speed=2.0,
        pref_speed=1.0,
        dt=0.25,
        max_steps=2000,
        neighbor_dist=15.0,
        max_neighbors=10,
        turn_rate=math.inf,
        waypoint_radius=18.0 + 1e-3,
        tolerance=1e-3,
        arrival_time=1.0,
        idle_at_goal=False,
        solver_params={"orca": {"time_horizon": 5.0, "time_horizon_obst": 5.0}},
        obstacles=tuple(polygon(b) for b in BLOCKS),
    )


def window3d(per_side: int = 4, size: float = 3.0) -> Scenario:
    """A 3D wall with a square window: ``per_side`` agents each side swap through it.

    The wall is the plane x = 0 (0.4 m thick, y in [-8, 8], z in [0, 8]) built from
    four boxes around a ``size`` m window centred at (0, 0, 4); agents start 8 m from
    the wall on a small square around the window's axis and fly via a waypoint 1.5 m
    before the window and one 1.5 m past it to the other group's start.
    """
    h = size / 2.0
    t = 0.2
    zc = 4.0
    obstacles = (
        box([-t, -8.0, 0.0], [t, -h, 8.0]),
        box([-t, h, 0.0], [t, 8.0, 8.0]),
        box([-t, -h, 0.0], [t, h, zc - h]),
        box([-t, -h, zc + h], [t, h, 8.0]),
    )
    offsets = [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)][:per_side]
    pos: List[List[float]] = []
    wps: List[List[List[float]]] = []
    for side in (-1.0, 1.0):
        for dy, dz in offsets:
            start = [8.0 * side, dy, zc + dz]
            pos.append(start)
            wps.append([[1.5 * side, 0.0, zc], [-1.5 * side, 0.0, zc], [-start[0], dy, zc + dz]])
    common = _common(3)
    common["waypoint_radius"] = 0.6
    return _assemble(
        name="window3d",
        description=f"3D wall with a {size:g} m window: {2 * len(offsets)} agents swap through it",
        source="issue 17 (thesis section 8.1: walls); Table 7.2 agents",
        dim=3,
        positions=np.array(pos),
        velocities=np.zeros((len(pos), 3)),
        waypoints=wps,
        max_steps=1500,
        obstacles=obstacles,
        **common,
    )


def _pillar(x: float, y: float, radius: float, height: float, sides: int = 8) -> Obstacle:
    """A vertical prism of ``sides`` sides around (x, y): the hull of its corners."""
    a = 2.0 * np.pi * (np.arange(sides) + 0.5) / sides
    ring = np.stack([x + radius * np.cos(a), y + radius * np.sin(a)], axis=-1)
    pts: List[List[float]] = [[*c, 0.0] for c in ring] + [[*c, height] for c in ring]
    return hull(pts)


def pillars3d(rows: int = 4, cols: int = 4, spacing: float = 4.0) -> Scenario:
    """A 3D pillar field: ``rows x cols`` octagonal pillars (0.5 m radius, 10 m tall)
    ``spacing`` m apart; eight agents cross it from opposite sides at two heights."""
    xs = (np.arange(cols) - (cols - 1) / 2.0) * spacing
    ys = (np.arange(rows) - (rows - 1) / 2.0) * spacing
    obstacles = tuple(_pillar(float(x), float(y), 0.5, 10.0) for x in xs for y in ys)
    reach = float(xs.max()) + spacing + 2.0
    pos: List[List[float]] = []
    wps: List[List[List[float]]] = []
    for side in (-1.0, 1.0):
        for y, z in ((-3.0, 3.0), (-1.0, 5.0), (1.0, 3.0), (3.0, 5.0)):
            pos.append([-reach * side, y * side, z])
            wps.append([[reach * side, y * side, z]])
    return _assemble(
        name="pillars3d",
        description=f"3D pillar field: {rows * cols} pillars, 8 agents cross it",
        source="issue 17 (MAVs among obstacles); Table 7.2 agents",
        dim=3,
        positions=np.array(pos),
        velocities=np.zeros((len(pos), 3)),
        waypoints=wps,
        max_steps=1500,
        obstacles=obstacles,
        **_common(3),
    )


# ---------------------------------------------------------------------------------------
# Registry.

_FILES = ("direct2d", "four_agent", "ten_agent", "overlap3d", "direct3d", "three_agent3d")
_PARAMETRIC: Dict[str, Callable[[int], Scenario]] = {
    "concentric": concentric,
    "sphere": sphere,
    "crowd": crowd,
    "crowd3d": _crowd3d,
}


_GENERATED: Dict[str, Callable[[], Scenario]] = {
    "rvo_circle": rvo_circle,
    "rvo_sphere": rvo_sphere,
    "doorway": doorway,
    "corridor": corridor,
    "rvo_blocks": rvo_blocks,
    "window3d": window3d,
    "pillars3d": pillars3d,
}
_CACHE: Dict[str, Scenario] = {}


def names() -> List[str]:
    """Names accepted by :func:`get` (the ``name:N`` ones take any N >= 2).

    >>> "direct2d" in names() and "concentric:N" in names()
    True
    """
    return list(_FILES) + [f"{k}:N" for k in _PARAMETRIC] + list(_GENERATED)


def _builtin_text(name: str) -> str:
    return (
        resources.files("iavoid").joinpath("scenarios", f"{name}.toml").read_text(encoding="utf-8")
    )


def get(name: Union[str, Path, Scenario]) -> Scenario:
    """A scenario by name (see :func:`names`), by TOML path, or passed through.

    >>> get("concentric:3").positions.round(2).tolist()
    [[-10.0, 0.0], [5.0, 8.66], [5.0, -8.66]]
    """
    if isinstance(name, Scenario):
        return name
    if isinstance(name, Path) or str(name).endswith(".toml"):
        return load(name)
    key = str(name)
    if key in _CACHE:
        return _CACHE[key]
    if key in _FILES:
        scenario = loads(_builtin_text(key), source=f"{key}.toml")
    elif key in _GENERATED:
        scenario = _GENERATED[key]()
    elif ":" in key and key.split(":", 1)[0] in _PARAMETRIC:
        base, count = key.split(":", 1)
        try:
            n = int(count)
        except ValueError:
            raise ValueError(
                f"scenario {key!r}: {base}:N needs an integer N, got {count!r}"
            ) from None
        scenario = _PARAMETRIC[base](n)
    else:
        raise ValueError(f"unknown scenario {key!r} (known: {', '.join(names())}, or a .toml path)")
    _CACHE[key] = scenario
    return scenario
