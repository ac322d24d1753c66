"""The simulation loop: ``iavoid.run(scenario, method, ...)``.

Each step is two-phase, as in the thesis's OpenMAS loop: every agent observes the
world as it is (sensors), then every agent decides (one batched ``iavoid.avoid`` call
over all worlds and agents), then every agent moves (kinematics).  A run stops when all
its agents have reached their last waypoint, or after the scenario's cycle limit.

Batching: the ``runs`` independent Monte-Carlo runs are the B axis of every array and
of every solver call; only the time loop is a Python loop.  A finished run leaves the
batch (its agents are done and stay frozen) while the others go on, so later steps
cost only what the remaining runs need, and each run's numbers are what it would give
alone.  Solver time per agent is each call's wall time divided by the agents in the
call; every run in a call is charged the same.

Randomness: run r draws everything (the initial perturbation, then every step's
sensor noise) from its own ``numpy.random.Generator(PCG64(SeedSequence([seed, r])))``.
With ``seed`` a sequence of integers instead, run r uses ``SeedSequence([seed[r], 0])``
-- so ``run(..., seed=[s])`` replays run 0 of ``run(..., seed=s, runs=R)`` and any
single run of a batch built from explicit seeds can be replayed alone.  Same seed,
same numbers (the sensor-noise layout per step is fixed, see
``iavoid.sensors.noise_layout``; under ideal sensing no step noise is drawn).

Idle agents: in the thesis's scenarios an agent at its last waypoint stops and goes
idle (``Scenario.idle_at_goal``; RVO2's examples keep their agents avoiding at the
goal instead).  With ``ignore_idle=True`` (default) an idle agent is no longer seen by
the others (a mask to the native neighbour search, ``iavoid.neighbors``), so it cannot
become an obstacle the others orbit (docs/reproduction.md, "Idle agents"); collisions
with it still count in the metrics.
"""

from __future__ import annotations

import importlib
import os
import time
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from iavoid import agents as _agents
from iavoid import obstacle_contacts as _contacts
from iavoid import obstacle_sensing as _obstacle_sensing
from iavoid import presets as _presets
from iavoid import sensors as _sensors
from iavoid import solvers as _solvers
from iavoid._native import agents_step as _agents_step
from iavoid._native import avoid_world as _avoid_world
from iavoid._native import preferred_velocity as _preferred_velocity
from iavoid._norm import norm as _norm
from iavoid.animate import animate as _animate
from iavoid.metrics import METRICS, MetricsAccumulator
from iavoid.observations import Observations
from iavoid.scenarios import Scenario, get
from iavoid.sensors import SensorModel

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

#: A solver: ``f(obs, *, radius, max_speed, dt, **params) -> (velocities, info)`` where
#: ``obs`` maps the observation-API field names to arrays.  Strings name native methods.
Solver = Callable[..., Tuple[Any, Mapping[str, Any]]]

#: Sensor-noise buffer size target (floats) per refill, and the most steps per refill.
_NOISE_BUDGET = 1 << 22
_NOISE_MAX_CHUNK = 64
#: Observer rows (runs x agents) per observation block of a native solver's step.
_BLOCK_ROWS = 8192
#: ... but never fewer agents than this per block (many runs of a few agents: one call).
_MIN_BLOCK = 1024
#: Idle agents neither observe nor decide (False: they do, and are frozen after).
_SKIP_IDLE = True


def _native_solver(method: str) -> Solver:
    def solve(obs: Mapping[str, Any], **kwargs: Any) -> Tuple[Any, Mapping[str, Any]]:
        return _solvers.avoid(method, Observations(**obs), **kwargs)

    return solve


def _integer(name: str, value: Any) -> int:
    """``value`` as an int if it is an integer (not a bool, float or string)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    return int(value)


#: Bytes one run's random generator and seed take at least (numpy Generator objects).
_BYTES_PER_RUN = 2048


def _check_batch_memory(runs: int, per_run: int = _BYTES_PER_RUN) -> None:
    """A ``MemoryError`` up front when ``runs`` runs of ``per_run`` bytes cannot fit in
    this machine's memory (instead of filling it slowly); many runs belong in
    :mod:`iavoid.montecarlo`, whose memory does not grow with them."""
    try:
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # pragma: no cover - non-POSIX
        return
    if runs * per_run > total:
        raise MemoryError(
            f"runs={runs}: one batch needs ~{runs * per_run / 2**30:.3g} GiB, more than this "
            f"machine's {total / 2**30:.3g} GiB; use iavoid.montecarlo for many runs"
        )


def _generators(
    seed: Union[int, Sequence[int]], runs: Optional[int]
) -> Tuple[List[np.random.Generator], IntArray]:
    if runs is not None:
        runs = _integer("runs", runs)
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
        count = 1 if runs is None else runs
        if count < 1:
            raise ValueError(f"runs must be >= 1, got {count}")
        if not 0 <= seed < 2**63:
            raise ValueError(f"seed must be an integer in [0, 2**63), got {int(seed)}")
        _check_batch_memory(count)
        gens = [np.random.default_rng(np.random.SeedSequence([int(seed), r])) for r in range(count)]
        return gens, np.full(count, int(seed), dtype=np.int64)
    if isinstance(seed, bool):
        raise ValueError("seed must be an integer or a sequence of integers, got a bool")
    bad = f"seed must be an integer or a sequence of integers, got {seed!r}"
    if isinstance(seed, (str, bytes)):
        raise ValueError(bad)
    try:
        items = list(seed)
    except TypeError:
        raise ValueError(bad) from None
    seeds = [_integer("seed", s) for s in items]
    if not seeds:
        raise ValueError("seed: an empty sequence of seeds")
    if runs is not None and runs != len(seeds):
        raise ValueError(f"runs={runs} but {len(seeds)} seeds were given")
    for i, s in enumerate(seeds):
        if not 0 <= s < 2**63:
            raise ValueError(f"seed[{i}] must be an integer in [0, 2**63), got {s}")
    _check_batch_memory(len(seeds))
    gens = [np.random.default_rng(np.random.SeedSequence([s, 0])) for s in seeds]
    return gens, np.array(seeds, dtype=np.int64)


def _threads() -> int:
    """The threads this process may use: ``RAYON_NUM_THREADS`` when set (as the
    solvers' pool), else the CPUs it may run on."""
    try:
        n = int(os.environ.get("RAYON_NUM_THREADS", "0"))
    except ValueError:
        n = 0
    if n > 0:
        return n
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - non-Linux
        return os.cpu_count() or 1


#: The one background thread that draws sensor noise ahead (created on first use).
_DRAWER: Optional[ThreadPoolExecutor] = None


def _drawer() -> ThreadPoolExecutor:
    global _DRAWER
    if _DRAWER is None:
        _DRAWER = ThreadPoolExecutor(max_workers=1, thread_name_prefix="iavoid-noise")
    return _DRAWER


def _forget_drawer() -> None:
    """A forked child has no copy of the parent's thread: it starts its own."""
    global _DRAWER
    _DRAWER = None


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_drawer)


class _NoiseStream:
    """Per-run standard normal deviates, drawn a chunk of steps at a time.

    Drawing (c1, ...) then (c2, ...) from a generator yields the same numbers as
    (c1 + c2, ...), so the chunk size never changes a run's numbers.  With a second
    thread to use and chunks of several steps, the next chunk is drawn by a background
    thread while the current one is consumed (numpy releases the GIL while it
    fills an array): each generator still draws its own numbers in order, so the
    numbers are the same.
    """

    def __init__(self, gens: List[np.random.Generator], shape: Tuple[int, ...]) -> None:
        self.gens = gens
        self.shape = shape
        per_step = len(gens) * int(np.prod(shape))
        self.chunk = int(max(1, min(_NOISE_MAX_CHUNK, _NOISE_BUDGET // max(per_step, 1))))
        #: (B, chunk, ...) so that each run's block is contiguous (drawn in place).
        self.buffer = np.empty((len(gens), 0) + shape)
        self.spare: Optional[FloatArray] = None
        self.ahead: Optional[Future[FloatArray]] = None
        self.prefetch = self.chunk > 1 and _threads() > 1
        self.pos = 0

    def _fill(self, buffer: FloatArray, runs: IntArray) -> FloatArray:
        for r in runs:
            self.gens[r].standard_normal(out=buffer[r])
        return buffer

    def next(self, runs: IntArray) -> FloatArray:
        """The next step's deviates of the runs ``runs`` (A, ...).

        Runs only ever drop out (a finished run never resumes), so the runs asked for
        have all consumed the same number of steps and share one read position; a
        refill draws for them alone (a chunk drawn ahead drew for the runs then going,
        a superset: the numbers of runs that finished since are never read).
        """
        if self.pos >= self.buffer.shape[1]:
            if self.ahead is not None:
                filled = self.ahead.result()
                self.ahead = None
                self.spare, self.buffer = (
                    (self.buffer if self.buffer.shape[1] else None),
                    filled,
                )
            else:
                if self.buffer.shape[1] == 0:
                    self.buffer = np.empty((len(self.gens), self.chunk) + self.shape)
                self._fill(self.buffer, runs)
            self.pos = 0
            if self.prefetch:
                spare = self.spare
                if spare is None:
                    spare = np.empty((len(self.gens), self.chunk) + self.shape)
                self.spare = None
                self.ahead = _drawer().submit(self._fill, spare, np.array(runs))
        out = self.buffer[runs, self.pos]
        self.pos += 1
        return np.asarray(out)


@dataclass
class Result:
    """What :func:`run` returns.

    Attributes:
        scenario, method, sensing_name, sensing: what ran.
        seeds: (B,) the seed of each run (see the module docstring).
        dt: the time step; steps: steps simulated (the longest run).
        metrics: per-run metrics, each a (B,) array (see ``iavoid.metrics``).
        trajectories: (B, T + 1, N, D) positions, T = ``steps`` (None unless recorded).
        velocities: (B, T + 1, N, D) velocity of each step's move, ``p[k] = p[k-1] + dt v[k]``
            (None unless recorded).
        done: (B, T + 1, N) whether each agent had finished (None unless recorded).
        separation: (B, T + 1) smallest distance between two agents at each step.
        waypoints: (B, N, W, D) the (perturbed) waypoints; waypoint_counts (N,).
    """

    scenario: Scenario
    method: str
    sensing_name: str
    sensing: SensorModel
    seeds: IntArray
    dt: float
    steps: int
    metrics: Dict[str, FloatArray]
    waypoints: FloatArray
    trajectories: Optional[FloatArray] = None
    velocities: Optional[FloatArray] = None
    done: Optional[BoolArray] = None
    separation: Optional[FloatArray] = None
    params: Dict[str, Any] = field(default_factory=dict)

    @property
    def runs(self) -> int:
        """Number of runs B."""
        return int(self.seeds.shape[0])

    @property
    def times(self) -> FloatArray:
        """(T + 1,) simulation time of each recorded step."""
        return np.arange(self.steps + 1, dtype=np.float64) * self.dt

    def rows(self) -> List[Dict[str, Any]]:
        """One dict per run: labels and every metric."""
        out = []
        for r in range(self.runs):
            row: Dict[str, Any] = {
                "scenario": self.scenario.name,
                "method": self.method,
                "sensing": self.sensing_name,
                "run": r,
                "seed": int(self.seeds[r]),
            }
            row.update({k: float(self.metrics[k][r]) for k in self._metric_names()})
            out.append(row)
        return out

    def summary(self) -> Any:
        """A pandas DataFrame, one row per run (needs pandas: ``pip install 'iavoid[sim]'``)."""
        try:
            pd = importlib.import_module("pandas")
        except ImportError:  # pragma: no cover - depends on the environment
            raise ImportError("Result.summary() needs pandas: pip install 'iavoid[sim]'") from None
        return pd.DataFrame(
            self.rows(),
            columns=["scenario", "method", "sensing", "run", "seed", *self._metric_names()],
        )

    def _metric_names(self) -> Tuple[str, ...]:
        """``METRICS``, then the obstacle metrics when the scenario has obstacles."""
        extra = tuple(k for k in _contacts.OBSTACLE_METRICS if k in self.metrics)
        return METRICS + extra

    def animate(self, path: Any, run: int = 0, **options: Any) -> Any:
        """Write run ``run`` as a GIF (or MP4 with ffmpeg); see :func:`iavoid.animate.animate`."""
        return _animate(self, path, run, **options)

    def mean(self) -> Dict[str, float]:
        """Each metric averaged over runs (NaNs ignored; NaN if all are NaN)."""
        out = {}
        for k in METRICS:
            v = self.metrics[k]
            finite = v[~np.isnan(v)]
            out[k] = float(finite.mean()) if finite.size else float("nan")
        return out


def _resolve_sensing(
    scenario: Scenario, sensing: Union[str, SensorModel]
) -> Tuple[str, SensorModel]:
    if isinstance(sensing, SensorModel):
        return ("ideal" if sensing.is_ideal else "custom"), sensing
    return sensing, scenario.sensor(sensing)


@dataclass
class _Setup:
    """A run's arguments resolved and checked: what :class:`Simulation` starts from."""

    sc: Scenario
    sensing_name: str
    model: SensorModel
    gens: List[np.random.Generator]
    seeds: IntArray
    limit: int
    k: int
    ignore_idle: bool
    method_name: str
    solver: Solver
    solver_params: Dict[str, Any]
    obstacle_args: Dict[str, Any]


def _setup(
    scenario: Union[str, Scenario],
    method: Union[str, Solver],
    sensing: Union[str, SensorModel],
    seed: Union[int, Sequence[int]],
    runs: Optional[int],
    params: Union[None, str, Mapping[str, Any]],
    guidance: Optional[str],
    *,
    steps: Optional[int],
    record: bool,
    ignore_idle: Optional[bool],
    turn_rate: Optional[float],
    scenario_params: Optional[Mapping[str, Any]],
    deadlock_time: float,
) -> _Setup:
    """The one place a run's arguments are checked (solver parameters through
    :func:`iavoid.solvers.check_params`): a bad one raises here, before any state is
    built; :class:`Simulation` and :func:`check_run` both call it once."""
    is_ia = method == "ia" or getattr(method, "__name__", None) == "ia"
    hidden = True
    if isinstance(params, str) and not is_ia:
        raise ValueError(f"params: preset {params!r} is for method 'ia', got {method!r}")
    if is_ia:
        chosen = _presets.preset(params if isinstance(params, str) else "default")
        base, guidance, hidden = chosen.resolve(guidance)
        if params is not None and not isinstance(params, str):
            base.update(params)
        params = base
    if ignore_idle is None:
        ignore_idle = hidden
    sc = get(scenario)
    if turn_rate is not None:
        sc = sc.with_params(turn_rate=turn_rate)
    if scenario_params:
        sc = sc.with_params(**dict(scenario_params))
    if guidance is not None:
        sc = sc.with_params(guidance=guidance)
    sensing_name, model = _resolve_sensing(sc, sensing)
    gens, seeds = _generators(seed, runs)
    bsz, n, dim = len(gens), sc.n_agents, sc.dim
    limit = sc.max_steps if steps is None else _integer("steps", steps)
    if not deadlock_time > 0:
        raise ValueError(f"deadlock_time must be > 0 (inf: never), got {deadlock_time!r}")
    if limit < 0:
        raise ValueError(f"steps must be >= 0, got {limit}")
    # More neighbour slots than other agents are always empty (the native API
    # clamps the same way); a huge max_neighbors must not size the arrays.
    k = min(sc.max_neighbors, max(n - 1, 1))
    per_run = n * (dim * 8 * 64 + k * (dim + 4) * 8 * 4)
    if record:
        per_run += (limit + 1) * n * (dim * 16 + 16)
    _check_batch_memory(bsz, per_run)
    if isinstance(method, str):
        if method not in _solvers.METHODS:
            raise ValueError(f"unknown method {method!r} (known: {', '.join(_solvers.METHODS)})")
        method_name = method
        solver = _native_solver(method)
    else:
        method_name = getattr(method, "__name__", "custom")
        solver = method
    solver_params: Dict[str, Any] = dict(sc.solver_params.get(method_name, {}))
    if params and not isinstance(params, str):
        solver_params.update(params)
    obstacle_args = _contacts.solver_arguments(sc.obstacles)
    if method_name == "ia" and isinstance(method, str):
        # IA's guard flies only what the agent's turn limit reaches.
        solver_params.setdefault("turn_rate", sc.turn_rate)
    if isinstance(method, str):
        # Bad solver parameters or obstacles (or a method that does not avoid
        # them) fail now, before any work, with the solver call's error.
        obstacles = obstacle_args.get("obstacles")
        _solvers.check_params(method_name, dim, solver_params, dt=sc.dt, obstacles=obstacles)
    return _Setup(
        sc, sensing_name, model, gens, seeds, limit, k, ignore_idle,
        method_name, solver, solver_params, obstacle_args,
    )  # fmt: skip


def check_run(
    scenario: Union[str, Scenario],
    method: Union[str, Solver],
    sensing: Union[str, SensorModel] = "representative",
    seed: Union[int, Sequence[int]] = 0,
    runs: Optional[int] = None,
    steps: Optional[int] = None,
    record: bool = True,
    *,
    perturb: bool = True,
    ignore_idle: Optional[bool] = None,
    turn_rate: Optional[float] = None,
    scenario_params: Optional[Mapping[str, Any]] = None,
    code_position_lag: bool = False,
    params: Union[None, str, Mapping[str, Any]] = None,
    guidance: Optional[str] = None,
    deadlock_time: float = 20.0,
    stop_when_stuck: bool = False,
) -> None:
    """Raise what :func:`run` with these arguments would raise for a bad one, without
    simulating: no initial state drawn, no solver called (``iavoid.montecarlo`` checks
    every cell of an experiment with it before any chunk runs).

    >>> check_run("four_agent", "orca", "ideal", params={"time_horizon": 5.0})
    >>> try:
    ...     check_run("four_agent", "orca", params={"horizon": 5.0})
    ... except ValueError as e:
    ...     print(e.argument)
    horizon
    """
    del perturb, code_position_lag, stop_when_stuck  # flags run takes as they are
    _setup(
        scenario, method, sensing, seed, runs, params, guidance,
        steps=steps, record=record, ignore_idle=ignore_idle, turn_rate=turn_rate,
        scenario_params=scenario_params, deadlock_time=deadlock_time,
    )  # fmt: skip


def run(
    scenario: Union[str, Scenario],
    method: Union[str, Solver],
    sensing: Union[str, SensorModel] = "representative",
    seed: Union[int, Sequence[int]] = 0,
    runs: Optional[int] = None,
    steps: Optional[int] = None,
    record: bool = True,
    *,
    perturb: bool = True,
    ignore_idle: Optional[bool] = None,
    turn_rate: Optional[float] = None,
    scenario_params: Optional[Mapping[str, Any]] = None,
    code_position_lag: bool = False,
    params: Union[None, str, Mapping[str, Any]] = None,
    guidance: Optional[str] = None,
    deadlock_time: float = 20.0,
    stop_when_stuck: bool = False,
) -> Result:
    """Simulate ``runs`` Monte-Carlo runs of ``scenario`` with one avoidance method.

    Args:
        scenario: a :class:`~iavoid.scenarios.Scenario`, a name (``iavoid.scenarios.names()``)
            or a TOML path.
        method: ``"vo" "rvo" "hrvo" "orca" "vs" "ia"`` (``iavoid.avoid``), or a callable
            ``f(obs, *, radius, max_speed, dt, **params) -> (velocities (B, N, D), info)``
            with ``obs`` a dict of the observation-API arrays.
        sensing: a sensing condition of the scenario (``"ideal"``, ``"representative"``)
            or a :class:`~iavoid.sensors.SensorModel`.
        seed: an integer (run r uses ``SeedSequence([seed, r])``) or one integer per run.
        runs: number of runs (default 1, or the number of seeds).
        steps: cycle limit (default: the scenario's, 1000 for the thesis's).
        record: keep the trajectories (B, T + 1, N, D); metrics are always computed.
        perturb: apply the scenario's Monte-Carlo perturbation of the initial
            conditions (the thesis's runs all do); False gives the table's exact start.
        ignore_idle: agents that are done are invisible to the others (see above);
            default: the preset's for IA (``False`` for its default configuration,
            ``True`` for ``"thesis"``), ``True`` for the other methods.
        turn_rate: override the scenario's heading-rate limit (rad/s; ``inf``: none).
        scenario_params: other scalar scenario parameters to override, as
            :meth:`~iavoid.scenarios.Scenario.with_params` (e.g. ``{"neighbor_dist": 10.0}``,
            the thesis's reference code's VO-family horizon).
        code_position_lag: move each agent with its previous step's velocity, as the
            thesis's reference code does (its position update uses the velocity before
            the new command): a one-step actuation delay (``Result.velocities`` keep
            the commanded velocities). Off by default.
        params: keyword parameters for the solver, over the scenario's defaults; or the
            name of a preset (``iavoid.presets.PRESETS``, e.g. ``"thesis"``, IA only),
            whose guidance and ``ignore_idle`` then apply unless given here. For IA a
            mapping changes the preset ``"default"`` (what IA runs without parameters):
            its guidance and idle rule still apply.
        guidance: override the scenario's waypoint guidance (``iavoid.agents.GUIDANCE``):
            ``"direct"`` (the thesis's, eq. 6.4, the default of every built-in scenario)
            or ``"fit_turn"``, which caps the preferred speed so that the waypoint lies
            outside the turning circle (``iavoid.agents.fit_turn_speed``): an agent
            that finishes an avoidance manoeuvre close to its waypoint slows down
            and reaches it instead of orbiting it under the turn-rate limit.
        deadlock_time: seconds without progress that make an agent "deadlocked".
        stop_when_stuck: end a run early once every agent is done or deadlocked
            (e.g. orbiting a waypoint it can no longer reach under the turn limit);
            off by default, the thesis runs to the cycle limit.

    Returns:
        A :class:`Result`.
    """
    sim = Simulation(
        scenario,
        method,
        sensing,
        seed,
        runs,
        params,
        guidance,
        steps=steps,
        record=record,
        perturb=perturb,
        ignore_idle=ignore_idle,
        turn_rate=turn_rate,
        scenario_params=scenario_params,
        code_position_lag=code_position_lag,
        deadlock_time=deadlock_time,
        stop_when_stuck=stop_when_stuck,
    )
    sim.step(sim.limit)
    return sim.result()


class Simulation:
    """A persistent simulation: :func:`run`'s state between steps.

    ``Simulation(scenario, method, sensing, seed, runs, params, guidance, **options)``
    takes :func:`run`'s arguments (the options are its keyword arguments); ``step(k)``
    advances ``k`` steps, ``result()`` gives the :class:`Result` so far.  The state
    arrays are updated in place (copied only when recording), and read-only views of
    them are exposed.  Stepping to the end gives exactly :func:`run`'s numbers.

    >>> sim = Simulation("four_agent", "orca", "ideal", seed=1, runs=2)
    >>> sim.step(10)
    10
    >>> sim.positions.shape, sim.steps
    ((2, 4, 2), 10)
    >>> sim.positions[0, 0, 0] = 1.0
    Traceback (most recent call last):
    ...
    ValueError: assignment destination is read-only
    >>> sim.step(sim.limit) > 0 and sim.finished
    True
    >>> r = sim.result()
    >>> r.steps == sim.steps and r.trajectories.shape[1] == sim.steps + 1
    True
    """

    def __init__(
        self,
        scenario: Union[str, Scenario],
        method: Union[str, Solver],
        sensing: Union[str, SensorModel] = "representative",
        seed: Union[int, Sequence[int]] = 0,
        runs: Optional[int] = None,
        params: Union[None, str, Mapping[str, Any]] = None,
        guidance: Optional[str] = None,
        *,
        steps: Optional[int] = None,
        record: bool = True,
        perturb: bool = True,
        ignore_idle: Optional[bool] = None,
        turn_rate: Optional[float] = None,
        scenario_params: Optional[Mapping[str, Any]] = None,
        code_position_lag: bool = False,
        deadlock_time: float = 20.0,
        stop_when_stuck: bool = False,
    ) -> None:
        s = _setup(
            scenario, method, sensing, seed, runs, params, guidance,
            steps=steps, record=record, ignore_idle=ignore_idle, turn_rate=turn_rate,
            scenario_params=scenario_params, deadlock_time=deadlock_time,
        )  # fmt: skip
        sc, sensing_name, model, gens, seeds = s.sc, s.sensing_name, s.model, s.gens, s.seeds
        limit, k, ignore_idle, obstacle_args = s.limit, s.k, s.ignore_idle, s.obstacle_args
        method_name, solver, solver_params = s.method_name, s.solver, s.solver_params
        bsz, n, dim = len(gens), sc.n_agents, sc.dim

        # Initial conditions (perturbation drawn first from each run's generator).
        w = sc.waypoints.shape[1]
        z = [
            (
                g.standard_normal((n, dim)),
                g.standard_normal((n, w, dim)),
                g.standard_normal((n, dim)),
            )
            for g in gens
        ]
        if perturb:
            zp = np.stack([a for a, _, _ in z])
            zw = np.stack([b for _, b, _ in z])
            zv = np.stack([c for _, _, c in z])
            pos0, wps, vel0 = sc.perturbed(zp, zw, zv)
        else:
            pos0 = np.broadcast_to(sc.positions, (bsz, n, dim)).copy()
            wps = np.broadcast_to(sc.waypoints, (bsz, n, w, dim)).copy()
            vel0 = np.broadcast_to(sc.velocities, (bsz, n, dim)).copy()
        counts = np.ascontiguousarray(sc.waypoint_counts, dtype=np.int64)
        wps = np.ascontiguousarray(wps, dtype=np.float64)
        radius = np.broadcast_to(sc.radius, (bsz, n)).copy()
        vmax = np.broadcast_to(np.asarray(sc.max_speed, dtype=np.float64), (bsz, n)).copy()
        vpref = np.broadcast_to(sc.pref_speed, (bsz, n)).copy()
        reach = np.broadcast_to(np.asarray(sc.reach_distance, dtype=np.float64), (bsz, n)).copy()
        noise = _NoiseStream(gens, (n, _sensors.noise_size(dim, k)))

        state = _agents.AgentState.start(pos0, vel0)
        acc = MetricsAccumulator(
            pos0, wps, counts, radius, sc.dt, sc.tolerance, deadlock_time=deadlock_time
        )
        contacts = _contacts.ContactAccumulator(sc.obstacles, pos0, radius, sc.tolerance)
        memory: Optional[_sensors.SensorMemory] = None
        if model.velocity_model == "differenced":
            memory = _sensors.SensorMemory(
                ids=np.full((bsz, n, k), -1, dtype=np.int64), box=np.zeros((bsz, n, k, dim, 2))
            )
        native_neighbors = _solvers.neighbors
        rec_p: List[FloatArray] = [state.position]
        rec_v: List[FloatArray] = [state.velocity]
        rec_d: List[BoolArray] = [state.done]
        rec_s: List[FloatArray] = [acc.separation.copy()]
        finished = np.zeros(bsz, dtype=bool)

        self.limit = limit
        self.record = record
        self._ignore_idle = ignore_idle
        self._stop_when_stuck = stop_when_stuck
        self._code_position_lag = code_position_lag
        self._sc, self._model, self._sensing_name = sc, model, sensing_name
        self._seeds, self._solver, self._method_name = seeds, solver, method_name
        self._solver_params = solver_params
        self._k, self._wps, self._counts = k, wps, counts
        self._radius, self._vmax, self._vpref, self._reach = radius, vmax, vpref, reach
        self._noise, self._state, self._acc, self._memory = noise, state, acc, memory
        self._contacts, self._obstacle_args = contacts, obstacle_args
        # Of the native methods only IA reads the heading (its guard's turn fan);
        # a custom solver gets it as part of the observation.
        self._pass_heading = not isinstance(method, str) or method_name == "ia"
        #: Sensed obstacles: the range/bearing deviates of each run (representative).
        self._obstacle_noise = (
            _obstacle_sensing.ObstacleNoise(gens, n, dim)
            if obstacle_args and not model.is_ideal
            else None
        )
        self._native_neighbors = native_neighbors
        self._no_idle = np.zeros((bsz, n), dtype=bool)
        self._method = method
        #: Agents per observation block (across the runs of a step).
        self._block = max(_BLOCK_ROWS // bsz, _MIN_BLOCK)
        self._world = _world_step(
            method, model, sc, k, solver_params, obstacle_args.get("obstacles")
        )
        self._rec = (rec_p, rec_v, rec_d, rec_s)
        self._finished = finished
        self._t = 0
        self._over = limit == 0

    @property
    def steps(self) -> int:
        """Steps simulated so far (the longest run)."""
        return self._t

    @property
    def finished(self) -> bool:
        """True once every run has finished or the cycle limit is reached."""
        return self._over

    @property
    def positions(self) -> FloatArray:
        """(B, N, D) true positions now (a read-only view)."""
        return _read_only(self._state.position)

    @property
    def velocities(self) -> FloatArray:
        """(B, N, D) true velocities now (a read-only view)."""
        return _read_only(self._state.velocity)

    @property
    def headings(self) -> FloatArray:
        """(B, N, 2) heading angles (yaw, pitch) now; pitch is 0 in 2D."""
        return _read_only(np.stack([self._state.yaw, self._state.pitch], axis=-1))

    def step(self, k: int = 1) -> int:
        """Advance up to ``k`` steps (fewer once every run is done or at the limit);
        returns how many were taken."""
        k = _integer("k", k)
        if k < 0:
            raise ValueError(f"k must be >= 0, got {k}")
        taken = 0
        while taken < k and not self._over:
            if not self._advance():
                break
            taken += 1
        return taken

    def _advance(self) -> bool:
        """One step of the runs still going; False (and nothing done) if none is."""
        sc, model, state, acc = self._sc, self._model, self._state, self._acc
        finished, memory, noise = self._finished, self._memory, self._noise
        k, n, dim = self._k, sc.n_agents, sc.dim
        solver, solver_params, method_name = self._solver, self._solver_params, self._method_name
        ignore_idle = self._ignore_idle
        finished |= state.done.all(axis=1)
        if self._stop_when_stuck:
            finished |= (state.done | acc.stuck()).all(axis=1)
        if finished.all():
            self._over = True
            return False
        self._t += 1
        step = self._t
        # Only the runs still going are simulated (finished runs stay frozen). While
        # every run goes on (always, for one run) the state is used as it is: no
        # gathered copies, and the runs' rows are a slice.
        a = np.flatnonzero(~finished)
        whole = a.size == finished.size
        rows: Union[slice, IntArray] = slice(None) if whole else a
        runs = None if whole else a
        if whole:
            sub = state
        else:
            sub = _agents.AgentState(
                position=state.position[a],
                velocity=state.velocity[a],
                yaw=state.yaw[a],
                pitch=state.pitch[a],
                waypoint_index=state.waypoint_index[a],
                done=state.done[a],
            )
        radius, vmax = self._radius[rows], self._vmax[rows]
        wps = self._wps[rows]
        idle = sub.done if sc.idle_at_goal else self._no_idle[rows]
        hide = ignore_idle and sc.idle_at_goal and bool(idle.any())
        goal = _agents.current_waypoint(wps, sub.waypoint_index, self._counts)
        decided = a.size * n  # agents in the solver calls
        if self._world is not None and not hide:
            # Ideal sensing: the observations are the true state, so the native world
            # step (neighbour search and decisions in one call) decides exactly as the
            # observation path would; nothing is drawn.
            pref = self._preferred(
                sub.yaw, sub.pitch, goal, sub.position, self._vpref[rows], self._reach[rows], idle
            )
            t0 = time.perf_counter()
            v_cmd, info = self._world(sub.position, sub.velocity, pref, radius, vmax)
            elapsed = time.perf_counter() - t0
        else:
            # Ideal sensing reads no noise: nothing is drawn (the numbers could not matter).
            zn = noise.next(a) if not model.is_ideal else np.zeros((a.size, n, noise.shape[1]))
            zo = None if self._obstacle_noise is None else self._obstacle_noise.next(a)
            # Hidden (idle) agents are left out by the native search itself.
            idx = np.asarray(
                self._native_neighbors(
                    sub.position, sc.neighbor_dist, k, ~idle if ignore_idle else None
                ),
                dtype=np.int64,
            )
            if ignore_idle:
                idx = np.where(idle[:, :, None], -1, idx)
            previous = None
            if memory is not None and step > 1:
                previous = memory if whole else _sensors.SensorMemory(memory.ids[a], memory.box[a])
            # Native solvers decide per agent: many agents observe and decide a block at
            # a time, so the (.., K, D, 2) observation arrays stay a block's size; and
            # idle agents (frozen, whatever they would decide) neither observe nor decide.
            block = self._block if isinstance(self._method, str) else n
            live = (
                _SKIP_IDLE
                and isinstance(self._method, str)
                and sc.idle_at_goal
                and bool(idle.any())
            )
            if live:
                v_cmd, info, elapsed, decided = self._decide_live(
                    sub, goal, idle, idx, zn, previous, radius, vmax, a, zo
                )
                block = n  # (nothing left to do below)
            parts = [slice(s, min(s + block, n)) for s in range(0, n, block)] or [slice(None)]
            if live:
                parts = []
            v_all: Optional[FloatArray] = np.empty((a.size, n, dim)) if len(parts) > 1 else None
            infos: List[Mapping[str, Any]] = []
            elapsed = 0.0
            for part in parts:
                ob = _sensors.observe(
                    model,
                    sub.position,
                    sub.velocity,
                    radius,
                    idx[:, part],
                    zn[:, part],
                    dt=sc.dt,
                    max_speed=vmax[:, part],
                    memory=None
                    if previous is None
                    else _sensors.SensorMemory(previous.ids[:, part], previous.box[:, part]),
                    observers=part,
                )
                if memory is not None and ob.memory is not None:
                    memory.ids[rows, part] = ob.memory.ids
                    memory.box[rows, part] = ob.memory.box
                pref = self._preferred(
                    sub.yaw[:, part],
                    sub.pitch[:, part],
                    goal[:, part],
                    ob.position_estimate,
                    self._vpref[rows][:, part] if len(parts) > 1 else self._vpref[rows],
                    self._reach[rows][:, part] if len(parts) > 1 else self._reach[rows],
                    idle[:, part],
                )
                obs = {
                    "velocity": ob.velocity,
                    "pref_velocity": pref,
                    "rel_position": ob.rel_position,
                    "rel_velocity": ob.rel_velocity,
                    "neighbor_radius": ob.neighbor_radius,
                    "mask": ob.mask,
                }
                if self._pass_heading:
                    obs["heading"] = _agents.direction_of(
                        sub.yaw[:, part], sub.pitch[:, part], sc.dim
                    )
                if self._obstacle_args:
                    obs["position"] = self._sensed_position(
                        sub.position[:, part], ob.position_estimate, zo, part
                    )
                t0 = time.perf_counter()
                v_part, info = solver(
                    obs,
                    radius=radius[:, part],
                    max_speed=vmax[:, part],
                    dt=sc.dt,
                    **solver_params,
                    **self._obstacle_args,
                )
                elapsed += time.perf_counter() - t0
                if v_all is None:
                    v_all = v_part
                else:
                    v_all[:, part] = v_part
                infos.append(info)
            if not live:
                assert v_all is not None
                v_cmd = v_all
                info = (
                    infos[0]
                    if len(infos) == 1
                    else {key: np.concatenate([i[key] for i in infos], axis=1) for key in infos[0]}
                )
        v_cmd = np.asarray(v_cmd, dtype=np.float64)
        if v_cmd.shape != (a.size, n, dim) or not np.all(np.isfinite(v_cmd)):
            raise RuntimeError(
                f"solver {method_name!r} returned velocities of shape {v_cmd.shape} "
                f"(expected {(a.size, n, dim)}) or non-finite values"
            )
        acc.record_solver(elapsed / max(decided, 1), runs, dict(info), ~idle)
        if self._code_position_lag:
            state = self._move_in_python(state, sub, v_cmd, idle, goal, rows, a, whole)
        else:
            state = self._move(state, v_cmd, a, whole)
        self._state = state
        if self._t >= self.limit:
            self._over = True
        return True

    def _move(
        self, state: _agents.AgentState, v_cmd: FloatArray, a: IntArray, whole: bool
    ) -> _agents.AgentState:
        """The agents' move and the metrics of the runs ``a`` under ``v_cmd`` (A, N, D):
        one native pass for the agents (``iavoid.agents``' limit_command, step and
        advance_waypoints, the same operations), one for the metrics.  Unrecorded, the
        state is updated in place (views handed out stay current); recorded, the new
        state is made of new arrays (recorded ones stay intact)."""
        sc, acc = self._sc, self._acc
        n, dim = sc.n_agents, sc.dim
        if self.record:
            state = _agents.AgentState(
                position=state.position.copy(),
                velocity=state.velocity.copy(),
                yaw=state.yaw.copy(),
                pitch=state.pitch.copy(),
                waypoint_index=state.waypoint_index.copy(),
                done=state.done.copy(),
            )
        gap = np.empty((a.size, n))
        moved = np.empty((a.size, n, dim)) if self.record else None
        runs = None if whole else a.tolist()
        _agents_step(
            state.position,
            state.velocity,
            state.yaw,
            state.pitch,
            state.waypoint_index,
            state.done,
            np.ascontiguousarray(v_cmd, dtype=np.float64),
            runs,
            self._vmax,
            self._wps,
            self._counts,
            self._reach,
            float(sc.turn_rate),
            float(sc.dt),
            bool(sc.idle_at_goal),
            gap,
            moved,
        )
        acc.update(state.position, state.waypoint_index, state.done, gap, runs=None if whole else a)
        self._contacts.update(state.position if whole else state.position[a], a)
        if self.record:
            assert moved is not None
            if not whole:
                full = np.zeros_like(state.velocity)
                full[a] = moved
                moved = full
            rec_p, rec_v, rec_d, rec_s = self._rec
            rec_p.append(state.position)
            rec_v.append(moved)
            rec_d.append(state.done)
            rec_s.append(acc.separation.copy())
        return state

    def _move_in_python(
        self,
        state: _agents.AgentState,
        sub: _agents.AgentState,
        v_cmd: FloatArray,
        idle: BoolArray,
        goal: FloatArray,
        rows: Union[slice, IntArray],
        a: IntArray,
        whole: bool,
    ) -> _agents.AgentState:
        """:meth:`_move` with the numpy agent model, for the reference code's position
        lag (an agent moves by its previous velocity, ``code_position_lag``)."""
        sc, acc = self._sc, self._acc
        runs = None if whole else a
        before = sub
        sub = _agents.step(
            sub, v_cmd, max_speed=self._vmax[rows], turn_rate=sc.turn_rate, dt=sc.dt, frozen=idle
        )
        lagged = np.where(idle[..., None], 0.0, before.velocity)
        sub = replace(sub, position=before.position + sc.dt * lagged)
        moved = sub.velocity  # recorded: the velocity of this step's move
        reach = self._reach[rows]
        wps = self._wps[rows]
        sub, hit = _agents.advance_waypoints(sub, wps, self._counts, reach, stop=sc.idle_at_goal)
        if hit.any():
            goal = _agents.current_waypoint(wps, sub.waypoint_index, self._counts)
        gap = _norm(sub.position - goal)
        acc.update(sub.position, sub.waypoint_index, sub.done, gap, runs=runs)
        self._contacts.update(sub.position, a)
        if self.record:
            # Recorded arrays stay intact: the new state is made of new arrays.
            if whole:
                state = sub
                moved_with = moved
            else:
                state = _agents.AgentState(
                    position=_put(state.position, a, sub.position),
                    velocity=_put(state.velocity, a, sub.velocity),
                    yaw=_put(state.yaw, a, sub.yaw),
                    pitch=_put(state.pitch, a, sub.pitch),
                    waypoint_index=_put(state.waypoint_index, a, sub.waypoint_index),
                    done=_put(state.done, a, sub.done),
                )
                moved_with = np.zeros_like(state.velocity)
                moved_with[a] = moved
            rec_p, rec_v, rec_d, rec_s = self._rec
            rec_p.append(state.position)
            rec_v.append(moved_with)
            rec_d.append(state.done)
            rec_s.append(acc.separation.copy())
        else:
            # Updated in place: views handed out stay current.
            for name in ("position", "velocity", "yaw", "pitch", "waypoint_index", "done"):
                getattr(state, name)[rows] = getattr(sub, name)
        return state

    def _decide_live(
        self,
        sub: _agents.AgentState,
        goal: FloatArray,
        idle: BoolArray,
        idx: IntArray,
        zn: FloatArray,
        previous: Optional[_sensors.SensorMemory],
        radius: FloatArray,
        vmax: FloatArray,
        a: IntArray,
        zo: Optional[FloatArray] = None,
    ) -> Tuple[FloatArray, Dict[str, Any], float, int]:
        """Observations and decisions of the agents not idle alone (P of them, a block
        of observer rows at a time, in one flat batch): ``(v_cmd, info, seconds, P)``
        with zero commands and diagnostics for the idle ones. Each agent's observation
        and decision is the one the whole batch would give it (idle agents are frozen,
        and their sensor memory is never read again: an idle agent stays idle)."""
        sc, memory = self._sc, self._memory
        worlds, agents = np.nonzero(~idle)
        total = worlds.size
        block = max(_BLOCK_ROWS, _MIN_BLOCK)
        v_cmd = np.zeros(sub.position.shape)
        info: Dict[str, Any] = {}
        elapsed = 0.0
        vpref, reach = self._vpref[a], self._reach[a]
        for start in range(0, total, block):
            w, g = worlds[start : start + block], agents[start : start + block]
            ob = _sensors.observe(
                self._model,
                sub.position,
                sub.velocity,
                radius,
                idx[w, g],
                zn[w, g],
                dt=sc.dt,
                max_speed=vmax[w, g],
                memory=None
                if previous is None
                else _sensors.SensorMemory(previous.ids[w, g], previous.box[w, g]),
                observers=(w, g),
            )
            if memory is not None and ob.memory is not None:
                memory.ids[a[w], g] = ob.memory.ids
                memory.box[a[w], g] = ob.memory.box
            pref = self._preferred(
                sub.yaw[w, g],
                sub.pitch[w, g],
                goal[w, g],
                ob.position_estimate,
                vpref[w, g],
                reach[w, g],
                idle[w, g],
            )
            obs = {
                "velocity": ob.velocity[None],
                "pref_velocity": pref[None],
                "rel_position": ob.rel_position[None],
                "rel_velocity": ob.rel_velocity[None],
                "neighbor_radius": ob.neighbor_radius[None],
                "mask": ob.mask[None],
            }
            if self._pass_heading:
                obs["heading"] = _agents.direction_of(sub.yaw[w, g], sub.pitch[w, g], sc.dim)[None]
            if self._obstacle_args:
                obs["position"] = self._sensed_position(
                    sub.position[w, g], ob.position_estimate, zo, (w, g)
                )[None]
            t0 = time.perf_counter()
            v_part, part_info = self._solver(
                obs,
                radius=radius[w, g][None],
                max_speed=vmax[w, g][None],
                dt=sc.dt,
                **self._solver_params,
                **self._obstacle_args,
            )
            elapsed += time.perf_counter() - t0
            v_cmd[w, g] = np.asarray(v_part)[0]
            for key, values in part_info.items():
                values = np.asarray(values)
                if key not in info:
                    info[key] = np.zeros(idle.shape, dtype=values.dtype)
                info[key][w, g] = values[0]
        return v_cmd, info, elapsed, total

    def _sensed_position(
        self,
        positions: FloatArray,
        estimate: FloatArray,
        zo: Optional[FloatArray],
        rows: Union[slice, Tuple[IntArray, IntArray]],
    ) -> FloatArray:
        """The obstacle part of the observation (``iavoid.obstacle_sensing``): the
        position estimate under ideal sensing, else the sensed position box."""
        if zo is None:
            return estimate
        z = zo[:, rows] if isinstance(rows, slice) else zo[rows]
        return _obstacle_sensing.position_box(
            self._model, self._sc.obstacles, positions, estimate, z
        )

    def _preferred(
        self,
        yaw: FloatArray,
        pitch: FloatArray,
        goal: FloatArray,
        estimate: FloatArray,
        vpref: FloatArray,
        reach: FloatArray,
        idle: BoolArray,
    ) -> FloatArray:
        """The preferred velocities (A, M, D) of M agents from their own position
        estimates (their headings, goals, speeds, reach distances, idle flags)."""
        sc = self._sc
        speed = _agents.guidance_speed(
            sc.guidance, estimate, goal, yaw, pitch, vpref, sc.turn_rate, reach
        )
        # Eq. 6.4 in one native pass (agents.preferred_velocity's operations).
        return _preferred_velocity(
            estimate, goal, speed, sc.arrival_time, idle if sc.idle_at_goal else None
        )

    def result(self) -> Result:
        """The :class:`Result` of the steps so far (metrics as of now)."""
        sc, acc, record, wps = self._sc, self._acc, self.record, self._wps
        seeds, model, sensing_name = self._seeds, self._model, self._sensing_name
        method_name, solver_params = self._method_name, self._solver_params
        rec_p, rec_v, rec_d, rec_s = self._rec

        result = Result(
            scenario=sc,
            method=method_name,
            sensing_name=sensing_name,
            sensing=model,
            seeds=seeds,
            dt=sc.dt,
            steps=self._t,
            metrics={**acc.result(), **self._contacts.result()},
            waypoints=wps,
            params=solver_params,
        )
        if record:
            result.trajectories = np.stack(rec_p, axis=1)
            result.velocities = np.stack(rec_v, axis=1)
            result.done = np.stack(rec_d, axis=1)
            result.separation = np.stack(rec_s, axis=1)
        return result


def _world_step(
    method: Union[str, Solver],
    model: SensorModel,
    sc: Scenario,
    k: int,
    solver_params: Mapping[str, Any],
    obstacles: Optional[Sequence[FloatArray]] = None,
) -> Optional[Callable[..., Tuple[FloatArray, Mapping[str, Any]]]]:
    """``f(positions, velocities, pref, radius, max_speed) -> (velocities, info)``: the
    native world step, where it decides exactly as the observation path does (a point
    method under ideal sensing: every box is the true value, every reading exact);
    else None."""
    exact = model.is_ideal and model.velocity_model == "measured"
    if not (isinstance(method, str) and method != "ia" and exact):
        return None
    params = dict(solver_params)
    horizon = params.pop("time_horizon", None)
    horizon_obst = params.pop("time_horizon_obst", None)
    name, dist, dt = method, sc.neighbor_dist, sc.dt

    def world(
        p: FloatArray, v: FloatArray, pref: FloatArray, radius: FloatArray, vmax: FloatArray
    ) -> Tuple[FloatArray, Mapping[str, Any]]:
        out, info = _avoid_world(
            name, p, v, pref, radius, vmax, dist, k, dt, horizon, horizon_obst, obstacles, params
        )
        return out, info

    return world


def _read_only(a: NDArray[Any]) -> NDArray[Any]:
    """A view of ``a`` that cannot be written through."""
    v = a.view()
    v.flags.writeable = False
    return v


def _put(full: NDArray[Any], rows: IntArray, values: NDArray[Any]) -> NDArray[Any]:
    """A copy of ``full`` with ``full[rows] = values`` (recorded arrays stay intact)."""
    out = full.copy()
    out[rows] = values
    return out
