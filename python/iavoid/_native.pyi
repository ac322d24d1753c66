"""Type stubs for the Rust extension `iavoid._native`."""

from typing import Any, Optional, Union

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

def neighbors(positions: ArrayLike, neighbor_dist: Any, max_neighbors: Any) -> np.ndarray:
    """K nearest others strictly within range, nearest first, -1 padded."""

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
    obstacles: Optional[list[ArrayLike]] = None,
    params: Optional[dict[str, _Param]] = None,
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Decide from the true world state (neighbour search in Rust)."""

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
    position: Optional[ArrayLike] = None,
    obstacles: Optional[list[ArrayLike]] = None,
    params: Optional[dict[str, _Param]] = None,
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Decide from per-agent observations."""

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
) -> dict[str, np.ndarray]:
    """Interval Avoidance's working per agent and neighbour."""
