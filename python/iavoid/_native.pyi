"""Type stubs for the Rust extension `iavoid._native`."""

from typing import Any, Optional, Sequence, Union

import numpy as np
from numpy.typing import ArrayLike

__version__: str

class InvalidArgumentError(ValueError):
    """An argument failed validation; `.argument` names it, `.index` is the first bad element."""

    argument: str
    index: list[int] | None

class InternalError(RuntimeError):
    """A bug inside iavoid (a caught panic)."""

_Param = Union[float, int, str, bool]

METHODS: tuple[str, ...]
"""Every method's name, in the Rust core's order (``Method::ALL``)."""

def method_params(method: str) -> tuple[str, ...]:
    """The parameter names ``method`` accepts."""

def check_params(
    method: str,
    dim: int,
    params: Optional[dict[str, _Param]] = None,
    dt: Optional[float] = None,
    obstacles: Optional[Sequence[ArrayLike]] = None,
) -> None:
    """Check a method's parameters and obstacles as a solver call would, without solving."""

def neighbors(
    positions: ArrayLike,
    neighbor_dist: Any,
    max_neighbors: Any,
    mask: Optional[ArrayLike] = None,
) -> np.ndarray:
    """K nearest others strictly within range, nearest first, -1 padded; only the
    agents ``mask`` marks True are listed."""

def avoid_world(
    method: str,
    positions: ArrayLike,
    velocities: ArrayLike,
    pref_velocities: ArrayLike,
    radius: ArrayLike,
    max_speed: ArrayLike,
    neighbor_dist: Any,
    max_neighbors: Any,
    dt: Any,
    time_horizon: Optional[Any] = None,
    time_horizon_obst: Optional[Any] = None,
    obstacles: Optional[Sequence[ArrayLike]] = None,
    params: Optional[dict[str, _Param]] = None,
    with_info: bool = True,
    out: Optional[np.ndarray] = None,
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Decide from the true world state (neighbour search in Rust); ``info`` is empty
    without ``with_info``; with ``out`` (float64, C-contiguous, writeable, the shape of
    ``positions``, sharing no memory with an input) the result is written there."""

def avoid(
    method: str,
    velocity: ArrayLike,
    pref_velocity: ArrayLike,
    rel_position: ArrayLike,
    rel_velocity: ArrayLike,
    neighbor_radius: ArrayLike,
    mask: ArrayLike,
    radius: ArrayLike,
    max_speed: ArrayLike,
    dt: Any,
    position: Optional[ArrayLike] = None,  # (B, N, D) or sensed boxes (B, N, D, 2)
    obstacles: Optional[Sequence[ArrayLike]] = None,
    params: Optional[dict[str, _Param]] = None,
    out: Optional[np.ndarray] = None,
    heading: Optional[ArrayLike] = None,
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Decide from per-agent observations; ``out`` as for ``avoid_world``; ``heading``
    ``(B, N, D)`` feeds IA's turn-limited guard."""

def ia_explain(
    velocity: ArrayLike,
    pref_velocity: ArrayLike,
    rel_position: ArrayLike,
    rel_velocity: ArrayLike,
    neighbor_radius: ArrayLike,
    mask: ArrayLike,
    radius: ArrayLike,
    max_speed: ArrayLike,
    dt: Any,
    params: Optional[dict[str, _Param]] = None,
    heading: Optional[ArrayLike] = None,
) -> dict[str, np.ndarray]:
    """Interval Avoidance's working per agent and neighbour."""

# ---- iavoid.interval (crates/avoid/src/python/interval.rs) ----

_Real = Union[float, int]

class Interval:
    """A closed real interval [lo, hi] with outward-rounded arithmetic."""

    def __init__(self, lo: _Real, hi: Optional[_Real] = None) -> None: ...
    @staticmethod
    def empty() -> Interval: ...
    @staticmethod
    def entire() -> Interval: ...
    @property
    def inf(self) -> float: ...
    @property
    def sup(self) -> float: ...
    @property
    def mid(self) -> float: ...
    @property
    def rad(self) -> float: ...
    @property
    def wid(self) -> float: ...
    @property
    def mag(self) -> float: ...
    @property
    def mig(self) -> float: ...
    def is_empty(self) -> bool: ...
    def is_entire(self) -> bool: ...
    def contains(self, x: _Real) -> bool: ...
    def subset(self, other: Interval) -> bool: ...
    def interior(self, other: Interval) -> bool: ...
    def disjoint(self, other: Interval) -> bool: ...
    def hull(self, other: Interval) -> Interval: ...
    def intersection(self, other: Interval) -> Interval: ...
    def sqr(self) -> Interval: ...
    def sqrt(self) -> Interval: ...
    def exp(self) -> Interval: ...
    def log(self) -> Interval: ...
    def sin(self) -> Interval: ...
    def cos(self) -> Interval: ...
    def tan(self) -> Interval: ...
    def asin(self) -> Interval: ...
    def acos(self) -> Interval: ...
    def atan(self) -> Interval: ...
    def abs(self) -> Interval: ...
    def min(self, other: Union[Interval, _Real]) -> Interval: ...
    def max(self, other: Union[Interval, _Real]) -> Interval: ...
    def __add__(self, other: Union[Interval, _Real]) -> Interval: ...
    def __radd__(self, other: _Real) -> Interval: ...
    def __sub__(self, other: Union[Interval, _Real]) -> Interval: ...
    def __rsub__(self, other: _Real) -> Interval: ...
    def __mul__(self, other: Union[Interval, _Real]) -> Interval: ...
    def __rmul__(self, other: _Real) -> Interval: ...
    def __truediv__(self, other: Union[Interval, _Real]) -> Interval: ...
    def __rtruediv__(self, other: _Real) -> Interval: ...
    def __neg__(self) -> Interval: ...
    def __pos__(self) -> Interval: ...
    def __abs__(self) -> Interval: ...
    def __contains__(self, x: object) -> bool: ...
    def __eq__(self, other: object) -> bool: ...
    def __ne__(self, other: object) -> bool: ...
    def __hash__(self) -> int: ...

def interval_atan2(y: Interval, x: Interval) -> Interval:
    """atan2 over the box y × x (use iavoid.interval.atan2)."""

# ---- interval arrays (crates/avoid/src/python/interval_array.rs) ----

def interval_unary(op: str, a: Any, out: Optional[np.ndarray] = None) -> np.ndarray:
    """An elementwise function of an interval array (use iavoid.interval)."""

def interval_binary(op: str, a: Any, b: Any, out: Optional[np.ndarray] = None) -> np.ndarray:
    """An elementwise operation of two broadcast interval arrays (use iavoid.interval)."""

def interval_vector(
    op: str, a: Any, b: Optional[Any] = None, out: Optional[np.ndarray] = None
) -> np.ndarray:
    """norm or dot over the vector axis of interval arrays (use iavoid.interval)."""

# ---- iavoid.compat's ORCA internals (crates/avoid/src/python/compat.rs) ----

def orca2_constraints(
    position: ArrayLike,
    velocity: ArrayLike,
    pref_velocity: ArrayLike,
    radius: Any,
    max_speed: Any,
    rel_positions: ArrayLike,
    rel_velocities: ArrayLike,
    neighbor_radii: ArrayLike,
    time_horizon: Any,
    time_horizon_obst: Any,
    dt: Any,
    obstacles: Optional[Sequence[ArrayLike]] = None,
) -> tuple[np.ndarray, int, np.ndarray]:
    """One agent's ORCA lines ``(L, 2, 2)`` as [direction, point], obstacle lines
    first (their count), and the obstacle edges in range."""

def obstacle_vertices(
    obstacles: Optional[Sequence[ArrayLike]],
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The processed outline: points ``(M, 2)``, next and previous vertex numbers."""

def obstacle_visible(
    obstacles: Optional[Sequence[ArrayLike]], q1: ArrayLike, q2: ArrayLike, radius: Any
) -> bool:
    """RVO2's queryVisibility."""

# ---- 3D convex bodies (crates/avoid/src/python/obstacles.rs) ----

def convex_hull(points: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """The hull of (M, 3) points: vertices (V, 3) and outward triangles (T, 3) int64."""

def obstacle_distance(positions: ArrayLike, obstacles: Sequence[ArrayLike]) -> np.ndarray:
    """Signed distance (P,) from each (..., 3) point to the nearest convex body."""

# ---- world metrics (crates/avoid/src/python/world.rs) ----

def norm(v: ArrayLike) -> np.ndarray:
    """Euclidean norms over the last axis; squares out of range rescaled (iavoid._norm)."""
    ...

def proximity(
    positions: ArrayLike, radius: ArrayLike, tolerance: Any, at_least: Optional[ArrayLike] = None
) -> dict[str, np.ndarray]:
    """Colliding pairs (P, 3) (world, i, j) and min/max separations (B,) of (B, N, D) worlds
    (the max at least ``at_least``, a running maximum, when given)."""

def agents_step(
    position: np.ndarray,
    velocity: np.ndarray,
    yaw: np.ndarray,
    pitch: np.ndarray,
    waypoint_index: np.ndarray,
    done: np.ndarray,
    command: np.ndarray,
    runs: Optional[list[int]],
    max_speed: np.ndarray,
    waypoints: np.ndarray,
    counts: np.ndarray,
    reach: np.ndarray,
    turn_rate: float,
    dt: float,
    idle_at_goal: bool,
    gap: np.ndarray,
    moved: Optional[np.ndarray] = None,
) -> None:
    """One step of the agents (iavoid.agents' step and advance_waypoints) in place."""
    ...

def metrics_step(
    position: np.ndarray,
    waypoint_index: np.ndarray,
    done: np.ndarray,
    gap: np.ndarray,
    runs: Optional[list[int]],
    last: np.ndarray,
    path: np.ndarray,
    best: np.ndarray,
    last_progress: np.ndarray,
    reached: np.ndarray,
    was_done: np.ndarray,
    done_time: np.ndarray,
    time: float,
    progress: float,
) -> None:
    """The per-agent part of MetricsAccumulator.update in place."""
    ...

def preferred_velocity(
    position: ArrayLike,
    waypoint: ArrayLike,
    speed: ArrayLike,
    arrival_time: Optional[float] = None,
    idle: Optional[ArrayLike] = None,
) -> np.ndarray:
    """Eq. 6.4 (iavoid.agents.preferred_velocity), zero for the idle agents."""
    ...

def observe_boxes(
    positions: ArrayLike,
    velocities: ArrayLike,
    radii: ArrayLike,
    worlds: np.ndarray,
    agents: np.ndarray,
    neighbor_idx: np.ndarray,
    noise: ArrayLike,
    sigmas: tuple[float, float, float, float],
    half_widths: tuple[float, float, float],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The sensor boxes of P observers (iavoid.sensors.observe, measured velocities)."""
    ...
