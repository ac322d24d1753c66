"""Issue 18, item 6: the VO family is scale-invariant. A world whose lengths and speeds
are all multiplied by one factor (time unchanged) gets the velocities multiplied by it:
the solvers' tolerances are relative to the problem's scale, not absolute."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import iavoid

SCALES = [1e-150, 1e-30, 1e-9, 1.0, 1e9, 1e150]
METHODS = {"vo": iavoid.vo, "rvo": iavoid.rvo, "hrvo": iavoid.hrvo, "orca": iavoid.orca}


def _head_on(scale: float, steps: int, method: str) -> tuple[float, np.ndarray]:
    """A head-on pair flown for ``steps`` steps: (minimum separation / combined radius,
    the first step's new velocities / scale)."""
    pos = np.array([[-5.0, 0.0], [5.0, 0.0]]) * scale
    goal = -pos
    vel = np.array([[2.0, 0.0], [-2.0, 0.0]]) * scale
    kw: dict[str, Any] = dict(
        radius=0.5 * scale,
        max_speed=2.0 * scale,
        neighbor_dist=15.0 * scale,
        max_neighbors=1,
        dt=0.25,
    )
    if method == "orca":
        kw["time_horizon"] = 2.0
    first = None
    worst = np.inf
    for _ in range(steps):
        to_goal = goal - pos
        dist = np.linalg.norm(to_goal / scale, axis=1, keepdims=True) * scale
        pref = np.where(dist > 0, to_goal / np.where(dist > 0, dist, 1) * 2.0 * scale, 0.0)
        vel = METHODS[method](pos, vel, pref, **kw)
        if first is None:
            first = vel / scale
        pos = pos + vel * 0.25
        worst = min(worst, float(np.linalg.norm((pos[0] - pos[1]) / scale)) / 1.0)
    assert first is not None
    return worst, first


@pytest.mark.parametrize("method", list(METHODS))
@pytest.mark.parametrize("scale", SCALES)
def test_a_scaled_head_on_pair_avoids_as_at_unit_scale(method: str, scale: float) -> None:
    ref_sep, ref_first = _head_on(1.0, 40, method)
    sep, first = _head_on(scale, 40, method)
    assert sep >= 0.99 * ref_sep and ref_sep > 0.95, (sep, ref_sep)
    if method != "orca":  # ORCA's first step is checked by its own tests
        np.testing.assert_allclose(first, ref_first, rtol=1e-9, atol=1e-12)
        assert abs(first[0, 1]) > 0.1  # it turned: not the preferred velocity


def _at_a_wall(scale: float, method: str) -> tuple[float, np.ndarray]:
    """An agent flying at a wall, beside a second agent, among static obstacles:
    (closest approach to the wall's line / radius, the first step's velocities / scale)."""
    pos = np.array([[-4.0, 0.0], [-4.0, 3.0]]) * scale
    vel = np.array([[2.0, 0.0], [2.0, 0.0]]) * scale
    wall = np.array([[0.0, -2.0], [0.0, 1.5]]) * scale
    kw: dict[str, Any] = dict(
        radius=0.5 * scale,
        max_speed=2.0 * scale,
        neighbor_dist=15.0 * scale,
        max_neighbors=1,
        dt=0.25,
        obstacles=[wall],
    )
    _orca_horizons(method, kw)
    first = None
    closest = np.inf
    for _ in range(30):
        vel = METHODS[method](pos, vel, vel, **kw)
        if first is None:
            first = vel / scale
        pos = pos + vel * 0.25
        if abs(pos[0, 1] / scale) < 1.5:  # level with the wall
            closest = min(closest, abs(pos[0, 0] / scale) / 0.5)
    assert first is not None
    return closest, first


OBSTACLE_SCALES = [1e-150, 1e-9, 1e9, 1e60, 1e150]


def _orca_horizons(method: str, kw: dict[str, Any]) -> dict[str, Any]:
    if method == "orca":
        kw["time_horizon"] = 2.0
    return kw


@pytest.mark.parametrize("method", list(METHODS))
@pytest.mark.parametrize("scale", OBSTACLE_SCALES)
def test_a_scaled_world_with_a_wall_avoids_as_at_unit_scale(method: str, scale: float) -> None:
    # The obstacles' cones are built in metres and only their apexes change units;
    # ORCA's obstacle lines are built in the agent's units. (Before, the tree query
    # squared an area: beyond ~1e77 m it overflowed and the wall was not seen.)
    ref_close, ref_first = _at_a_wall(1.0, method)
    close, first = _at_a_wall(scale, method)
    np.testing.assert_allclose(first, ref_first, rtol=1e-9, atol=1e-12)
    assert close >= 0.99 * ref_close and ref_close > 0.9, (close, ref_close)


def _square(x: float, y: float) -> np.ndarray:
    return np.array([[x, y], [x + 1.0, y], [x + 1.0, y + 1.0], [x, y + 1.0]])


def _among_blocks(scale: float, method: str, obstacles: bool = True) -> np.ndarray:
    """Three agents crossing a 3 x 3 field of unit blocks above a floor, 40 steps:
    their positions / scale after each step."""
    pos = np.array([[-6.0, -5.5], [-6.0, 5.0], [5.0, -6.0]]) * scale
    goal = np.array([[6.0, 5.5], [6.0, -5.0], [-5.0, 6.0]]) * scale
    blocks = [_square(x, y) for x in (-3.5, -0.5, 2.5) for y in (-3.5, -0.5, 2.5)]
    blocks.append(np.array([[-8.0, -8.0], [8.0, -8.0]]))
    kw = _orca_horizons(
        method,
        dict(
            radius=0.4 * scale,
            max_speed=1.5 * scale,
            neighbor_dist=6.0 * scale,
            max_neighbors=2,
            dt=0.25,
            obstacles=[b * scale for b in blocks] if obstacles else None,
        ),
    )
    vel = np.zeros_like(pos)
    path = []
    for _ in range(40):
        to_goal = (goal - pos) / scale
        dist = np.linalg.norm(to_goal, axis=1, keepdims=True)
        pref = np.where(dist > 0.1, to_goal / np.maximum(dist, 0.1) * 1.5, 0.0) * scale
        vel = METHODS[method](pos, vel, pref, **kw)
        pos = pos + vel * 0.25
        path.append(pos / scale)
    return np.array(path)


@pytest.mark.parametrize("method", list(METHODS))
@pytest.mark.parametrize("scale", OBSTACLE_SCALES)
def test_a_scaled_field_of_blocks_is_crossed_as_at_unit_scale(method: str, scale: float) -> None:
    # Many polygons: the obstacle tree's build tolerance (RVO2's 1e-5 m², an area)
    # is relative to the map's extent far from metre scale; with the fixed value
    # every edge of the map scaled by 1e-9 was "on both sides" of every other and
    # the tree lost edges (paths 0.8 to 4.7 m off, in units of the scale).
    ref = _among_blocks(1.0, method)
    assert np.abs(ref - _among_blocks(1.0, method, obstacles=False)).max() > 0.5
    np.testing.assert_allclose(_among_blocks(scale, method), ref, rtol=0, atol=1e-9)


def _box(lo: tuple[float, ...], hi: tuple[float, ...]) -> np.ndarray:
    return np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )


def _among_bodies(scale: float, method: str, obstacles: bool = True) -> np.ndarray:
    """Three agents in 3D past two convex bodies (a cube, a pillar), 40 steps: their
    positions / scale after each step."""
    pos = np.array([[-6.0, 0.2, 0.1], [-6.0, 2.5, -0.3], [0.3, -6.0, 0.0]]) * scale
    goal = np.array([[6.0, 0.0, 0.0], [6.0, -2.0, 0.5], [0.0, 6.0, 0.2]]) * scale
    bodies = [_box((-1, -1, -1), (1, 1, 1)), _box((2.5, 1.5, -2), (3.5, 2.5, 2))]
    kw = _orca_horizons(
        method,
        dict(
            radius=0.4 * scale,
            max_speed=1.5 * scale,
            neighbor_dist=6.0 * scale,
            max_neighbors=2,
            dt=0.25,
            obstacles=[b * scale for b in bodies] if obstacles else None,
        ),
    )
    vel = np.zeros_like(pos)
    path = []
    for _ in range(40):
        to_goal = (goal - pos) / scale
        dist = np.linalg.norm(to_goal, axis=1, keepdims=True)
        pref = np.where(dist > 0.1, to_goal / np.maximum(dist, 0.1) * 1.5, 0.0) * scale
        vel = METHODS[method](pos, vel, pref, **kw)
        pos = pos + vel * 0.25
        path.append(pos / scale)
    return np.array(path)


@pytest.mark.parametrize("method", ["vo", "orca"])
@pytest.mark.parametrize(
    "scale", [2.0**-500, 1e-150, 2.0**-30, 1e-9, 1e9, 2.0**30, 1e150, 2.0**500]
)
def test_a_scaled_3d_world_with_convex_bodies_is_crossed_as_at_unit_scale(
    method: str, scale: float
) -> None:
    # The 3D convex-body path: the hull (its normals are cross products, areas,
    # whose norms overflowed beyond ~1e150 m and underflowed below ~1e-150 m:
    # "the points lie in one plane"), the nearest point on a triangle (products of
    # dot products, areas squared), ORCA 3D's half-spaces (solved in metres, with
    # absolute tolerances: 0.66 m off at 2^±500 without obstacles).
    ref = _among_bodies(1.0, method)
    assert np.abs(ref - _among_bodies(1.0, method, obstacles=False)).max() > 0.5
    got = _among_bodies(scale, method)
    if np.log2(scale).is_integer():
        # An exact change of units: the same paths, bit for bit.
        np.testing.assert_array_equal(got, ref)
    else:
        # Inputs rounded differently; VO's choice among candidates amplifies
        # that (to ~1e-5 at 1e9 without obstacles), ORCA's does not.
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-4 if method == "vo" else 1e-12)
    # Clear of the cube (half-side 1) by the radius 0.4 at every step.
    clearance = np.linalg.norm(np.maximum(np.abs(got) - 1.0, 0.0), axis=2).min()
    assert clearance >= 0.4, clearance
