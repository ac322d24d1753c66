"""The solvers: world-state entry points and the observation API.

Every method has one implementation in Rust. ``orca``/``vo``/``rvo``/``hrvo``
take the true world state, search neighbours in Rust and feed exact
observations to the same solver core that ``avoid`` runs on per-agent
observations. All calls release the GIL and run in parallel over every agent of
every world; results never depend on agent order or thread count.
``RAYON_NUM_THREADS`` sets the thread count. After a short world step (under
8192 agents) the pool threads spin for up to 1 ms waiting for the next call,
instead of sleeping: waking a sleeping thread costs more than the whole step
would gain in a simulation loop.

``METHODS`` is the method list of the Rust core (``Method::ALL``), in the order
reports list them; :func:`method_params` names each method's parameters and
:func:`check_params` is the one check of them that runs before any work.
"""

from __future__ import annotations

from typing import Any, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike

from iavoid._native import METHODS as _METHODS
from iavoid._native import avoid as _avoid
from iavoid._native import avoid_world as _avoid_world
from iavoid._native import check_params as _check_params
from iavoid._native import ia_explain as _ia_explain
from iavoid._native import method_params as _method_params
from iavoid._native import neighbors as _neighbors
from iavoid.observations import Observations

__all__ = [
    "METHODS",
    "avoid",
    "check_params",
    "hrvo",
    "ia_explain",
    "method_params",
    "neighbors",
    "orca",
    "rvo",
    "vo",
]

METHODS: Tuple[str, ...] = tuple(_METHODS)
"""Every method's name, from the Rust core's list (``Method::ALL``), in report order."""

Param = Union[float, int, str, bool]


def method_params(method: str) -> Tuple[str, ...]:
    """The parameter names ``method`` accepts (keyword arguments of :func:`avoid`).

    >>> method_params("orca")
    ('time_horizon', 'time_horizon_obst', 'dt')
    >>> "share" in method_params("ia")
    True
    """
    return tuple(_method_params(method))


def check_params(
    method: str,
    dim: int,
    params: Optional[Mapping[str, Param]] = None,
    *,
    dt: Optional[float] = None,
    obstacles: Optional[Sequence[ArrayLike]] = None,
) -> None:
    """Check ``method``'s parameters in dimension ``dim`` as a solver call would (names,
    types and ranges; ``dt`` is passed on to methods that have one), without solving.
    ``obstacles`` (the solver's argument: ``(M, 2)`` polygons or ``(M, 3)`` convex-body
    points) are checked too: their shapes, and that the method avoids them in ``dim``.

    Raises:
        iavoid.InvalidArgumentError: naming the parameter (``.argument``), or
            ``obstacles``.

    >>> check_params("orca", 2, {"time_horizon": 5.0})
    >>> try:
    ...     check_params("orca", 2, {"horizon": 5.0})
    ... except ValueError as e:
    ...     print(e.argument)
    horizon
    >>> square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    >>> check_params("orca", 2, obstacles=[square])
    >>> try:
    ...     check_params("orca", 3, obstacles=[square])  # a polygon in 3D
    ... except ValueError as e:
    ...     print(e.argument)
    obstacles
    """
    _check_params(method, dim, dict(params or {}), dt, obstacles)


def neighbors(
    positions: ArrayLike,
    neighbor_dist: float,
    max_neighbors: int,
    mask: Optional[ArrayLike] = None,
) -> np.ndarray:
    """Indices of each agent's ``max_neighbors`` nearest others within ``neighbor_dist``.

    ``positions`` is ``(N, D)`` or ``(B, N, D)``; the result is ``(N, K)`` or
    ``(B, N, K)`` int64 with ``K = max_neighbors``, nearest first, padded with -1.
    A neighbour is strictly closer than ``neighbor_dist`` (RVO2's rule); equal
    distances go to the smaller index. ``mask`` (``(N,)`` or ``(B, N)`` bool): only
    the agents it marks True can be listed (e.g. hide idle agents); every agent
    still gets its row.

    >>> import numpy as np
    >>> p = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    >>> neighbors(p, 5.0, 2).tolist()
    [[1, 2], [0, 2], [1, 0]]
    >>> neighbors(p, 5.0, 2, mask=[True, False, True]).tolist()
    [[2, -1], [0, 2], [0, -1]]
    """
    return _neighbors(positions, neighbor_dist, max_neighbors, mask)


def orca(
    positions: ArrayLike,
    velocities: ArrayLike,
    pref_velocities: ArrayLike,
    *,
    radius: ArrayLike,
    max_speed: ArrayLike,
    neighbor_dist: float,
    max_neighbors: int,
    time_horizon: float,
    time_horizon_obst: Optional[float] = None,
    dt: float,
    obstacles: Optional[Sequence[ArrayLike]] = None,
    out: Optional[np.ndarray] = None,
) -> np.ndarray:
    """ORCA (RVO2 semantics): new velocities for every agent, same shape as ``positions``.

    Args:
        positions, velocities, pref_velocities: ``(N, D)`` or ``(B, N, D)``, D = 2 or 3.
        radius, max_speed: scalar, ``(N,)`` or ``(B, N)``.
        neighbor_dist, max_neighbors: neighbour search (RVO2's meaning).
        time_horizon: τ for agents; ``time_horizon_obst`` for obstacles
            (defaults to ``time_horizon``).
        dt: the time step (used when agents already overlap).
        obstacles: shared by all worlds; in 2D a sequence (list, tuple) of ``(M, 2)``
            polygons, counter-clockwise like RVO2's ``addObstacle``; in 3D a sequence of
            ``(M, 3)`` point sets, each a convex body (their hull; ``iavoid.obstacles``).
        out: where to write the result (no new array per call): a writeable,
            C-contiguous float64 array of the shape of ``positions`` that shares no
            memory with any input. It is returned.

    Inputs are copied once into Rust-owned buffers (pooled across calls; a
    second copy only where numpy must first convert a dtype or layout); the
    GIL is then released. The result is moved into a new array without a copy,
    or copied into ``out``.

    Raises:
        iavoid.InvalidArgumentError: a ValueError naming the bad argument.

    >>> import numpy as np
    >>> p = np.array([[-5.0, 0.0], [5.0, 0.0]]); v = np.array([[1.0, 0.0], [-1.0, 0.0]])
    >>> new = orca(p, v, v, radius=0.5, max_speed=2.0, neighbor_dist=15.0,
    ...            max_neighbors=10, time_horizon=10.0, dt=0.25)
    >>> new.shape
    (2, 2)
    >>> buf = np.empty((2, 2))
    >>> orca(p, v, v, radius=0.5, max_speed=2.0, neighbor_dist=15.0, max_neighbors=10,
    ...      time_horizon=10.0, dt=0.25, out=buf) is buf
    True
    >>> bool(np.array_equal(buf, new))
    True
    """
    v, _ = _avoid_world(
        "orca",
        positions,
        velocities,
        pref_velocities,
        radius,
        max_speed,
        neighbor_dist,
        max_neighbors,
        dt,
        time_horizon,
        time_horizon_obst,
        obstacles,
        with_info=False,
        out=out,
    )
    return v


def _vo_family(method: str, doc: str) -> Any:
    def solve(
        positions: ArrayLike,
        velocities: ArrayLike,
        pref_velocities: ArrayLike,
        *,
        radius: ArrayLike,
        max_speed: ArrayLike,
        neighbor_dist: float,
        max_neighbors: int,
        time_horizon: Optional[float] = None,
        time_horizon_obst: Optional[float] = None,
        dt: float,
        obstacles: Optional[Sequence[ArrayLike]] = None,
        out: Optional[np.ndarray] = None,
        **params: Param,
    ) -> np.ndarray:
        v, _ = _avoid_world(
            method,
            positions,
            velocities,
            pref_velocities,
            radius,
            max_speed,
            neighbor_dist,
            max_neighbors,
            dt,
            time_horizon,
            time_horizon_obst,
            obstacles,
            params,
            with_info=False,
            out=out,
        )
        return v

    solve.__name__ = solve.__qualname__ = method
    solve.__doc__ = doc
    return solve


_VO_DOC = """{title}: new velocities for every agent, same shape as ``positions``.

Same arguments as :func:`orca` (``obstacles`` and ``out`` included); {dims}.
A static obstacle is an untruncated velocity obstacle with apex 0 (one cone per
polygon edge in 2D, a conservative circular cone per cell of a convex body's
surface in 3D) when it is nearer than 5 s at the speed limit
(``OBSTACLE_HORIZON`` in the Rust crate).
The time horizons and ``dt`` are passed on when the method has such
parameters and ignored otherwise; further keyword arguments are the method's
own parameters.

>>> import numpy as np
>>> p = np.array([[-5.0, 0.0], [5.0, 0.0]]); v = np.array([[1.0, 0.0], [-1.0, 0.0]])
>>> {name}(p, v, v, radius=0.5, max_speed=2.0, neighbor_dist=15.0, max_neighbors=10,
...     dt=0.25).shape
(2, 2)
>>> buf = np.empty((2, 2))
>>> {name}(p, v, v, radius=0.5, max_speed=2.0, neighbor_dist=15.0, max_neighbors=10,
...     dt=0.25, out=buf) is buf
True
"""

vo = _vo_family("vo", _VO_DOC.format(title="Velocity Obstacle", dims="2D or 3D", name="vo"))
rvo = _vo_family(
    "rvo", _VO_DOC.format(title="Reciprocal Velocity Obstacle", dims="2D only", name="rvo")
)
hrvo = _vo_family(
    "hrvo",
    _VO_DOC.format(title="Hybrid Reciprocal Velocity Obstacle", dims="2D only", name="hrvo"),
)


def avoid(
    method: str,
    obs: Observations,
    *,
    radius: ArrayLike,
    max_speed: ArrayLike,
    dt: float,
    obstacles: Optional[Sequence[ArrayLike]] = None,
    out: Optional[np.ndarray] = None,
    **params: Param,
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Run ``method`` from per-agent observations.

    ``method`` is one of :data:`METHODS`. Point methods (VO, RVO, HRVO, ORCA,
    VS) use midpoints, obstacles grown by a position box; IA boxes. ``params`` are the method's
    own parameters (e.g. ``time_horizon`` for ORCA, ``share`` for IA); unknown
    names are errors. IA without parameters runs iavoid's tested configuration
    (its regions, then the interval cell guard: ``docs/ia-options.md``); the
    thesis's exact method is ``**iavoid.IA_THESIS``. Give IA ``obs.heading`` and
    ``turn_rate`` and the guard flies only headings reachable this step.

    Returns ``(v_new, info)``: ``v_new`` is ``(B, N, D)`` (or ``(N, D)``);
    ``info`` maps ``threats``, ``threats_skipped`` (int64) and
    ``region_empty`` (bool) to ``(B, N)`` arrays. With ``out`` (a writeable,
    C-contiguous float64 array of ``v_new``'s shape sharing no memory with an
    input), ``v_new`` is written there and ``out`` itself returned.

    >>> import numpy as np
    >>> obs = Observations.exact(
    ...     velocity=[[1.0, 0.0], [-1.0, 0.0]], pref_velocity=[[1.0, 0.0], [-1.0, 0.0]],
    ...     rel_position=[[[10.0, 0.0]], [[-10.0, 0.0]]],
    ...     rel_velocity=[[[-2.0, 0.0]], [[2.0, 0.0]]],
    ...     neighbor_radius=[[0.5], [0.5]], mask=[[True], [True]])
    >>> v, info = avoid("orca", obs, radius=0.5, max_speed=2.0, dt=0.25, time_horizon=10.0)
    >>> v.shape, sorted(info)
    ((2, 2), ['region_empty', 'threats', 'threats_skipped'])
    >>> buf = np.empty((2, 2))
    >>> avoid("orca", obs, radius=0.5, max_speed=2.0, dt=0.25, time_horizon=10.0,
    ...       out=buf)[0] is buf
    True
    """
    return _avoid(
        method,
        obs.velocity,
        obs.pref_velocity,
        obs.rel_position,
        obs.rel_velocity,
        obs.neighbor_radius,
        obs.mask,
        radius,
        max_speed,
        dt,
        obs.position,
        obstacles,
        dict(params),
        out=out,
        heading=obs.heading,
    )


def ia_explain(
    obs: Observations,
    *,
    radius: ArrayLike,
    max_speed: ArrayLike,
    dt: float,
    **params: Param,
) -> dict[str, np.ndarray]:
    """Interval Avoidance's working, the same numbers ``avoid("ia", ...)`` uses.

    Per ``(B, N, K)``: ``tau`` ([τ]) and ``resolution`` ([r_res]) as ``[..., 2]``
    intervals; ``miss`` ([r_m]), ``correction`` ([r_vsi], eq. 6.16) and
    ``region`` ([U_j], eq. 6.17) as ``[..., D, 2]`` boxes; the flags ``threat``,
    ``held`` (a threat kept on course by the hold rule) and ``skipped`` (its
    intersection would have been empty); ``priority`` (processing rank, -1 for
    non-threats). Per ``(B, N)``: ``final_region`` ([U*]) and
    ``feasible_region`` (after the actuator limits) as ``[..., D, 2]``,
    ``selected`` and ``velocity`` (``[..., D]``), and the ``info`` arrays of
    :func:`avoid`. Slots without a neighbour hold NaN; an empty interval is
    ``[inf, -inf]``; ``miss`` is empty for non-threats.

    >>> import numpy as np
    >>> obs = Observations.exact(
    ...     velocity=[[1.0, 0.0]], pref_velocity=[[1.0, 0.0]],
    ...     rel_position=[[[10.0, 0.0]]], rel_velocity=[[[-2.0, 0.0]]],
    ...     neighbor_radius=[[0.5]], mask=[[True]])
    >>> ia_explain(obs, radius=0.5, max_speed=2.0, dt=0.25)["tau"].shape
    (1, 1, 2)
    """
    return _ia_explain(
        obs.velocity,
        obs.pref_velocity,
        obs.rel_position,
        obs.rel_velocity,
        obs.neighbor_radius,
        obs.mask,
        radius,
        max_speed,
        dt,
        dict(params),
        heading=obs.heading,
    )
