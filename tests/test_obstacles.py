"""Static obstacles (issue 17): validation with named errors, distances, the TOML
form, the simulation's hook and contact metrics, and ORCA on the obstacle scenarios."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import iavoid
from iavoid import obstacles as ob
from iavoid import scenarios
from iavoid.scenarios import ScenarioError

# ---- 2D polygons -------------------------------------------------------------------


def _star(n: int, radii: list[float], phase: float) -> np.ndarray:
    """A star-shaped (so simple) polygon, counter-clockwise."""
    a = phase + 2.0 * np.pi * np.arange(n) / n
    r = np.array(radii[:n])
    return np.stack([r * np.cos(a), r * np.sin(a)], axis=-1)


star = st.builds(
    _star,
    st.integers(3, 9),
    st.lists(st.floats(0.5, 3.0), min_size=9, max_size=9),
    st.floats(0.0, 6.28),
)


@given(star)
def test_simple_polygons_are_accepted_and_their_reverse_is_clockwise(v: np.ndarray) -> None:
    p = ob.polygon(v)
    assert p.closed and p.vertices.shape == v.shape
    with pytest.raises(ob.ClockwisePolygonError):
        ob.polygon(v[::-1])


def _convex(gaps: list[float], r: float) -> np.ndarray:
    """Points on a circle at increasing angles: a convex polygon, counter-clockwise."""
    a = np.cumsum(gaps) / np.sum(gaps) * 2.0 * np.pi
    return np.stack([r * np.cos(a), r * np.sin(a)], axis=-1)


convex = st.builds(
    _convex, st.lists(st.floats(0.2, 1.0), min_size=5, max_size=10), st.floats(0.5, 5.0)
)


@given(convex, st.data())
def test_swapping_vertices_two_apart_self_intersects(v: np.ndarray, data: st.DataObject) -> None:
    # On a convex outline, the chords v[i-1]-v[i+2] and v[i]-v[i+3] interleave.
    n = len(v)
    i = data.draw(st.integers(0, n - 1))
    j = (i + 2) % n
    w = v.copy()
    w[[i, j]] = w[[j, i]]
    with pytest.raises(ob.SelfIntersectingPolygonError):
        ob.polygon(w)


def test_bad_polygons_get_named_errors() -> None:
    with pytest.raises(ob.SelfIntersectingPolygonError, match="intersect"):
        ob.polygon([[0, 0], [1, 1], [1, 0], [0, 1]])  # bow tie
    with pytest.raises(ob.DegeneratePolygonError, match="zero-length"):
        ob.polygon([[0, 0], [1, 0], [1, 0], [0, 1]])
    with pytest.raises(ob.DegeneratePolygonError, match="at least 3"):
        ob.polygon([[0, 0], [1, 0]])
    with pytest.raises(ob.DegeneratePolygonError, match="finite"):
        ob.polygon([[0, 0], [1, math.nan], [0, 1]])
    with pytest.raises(ob.SelfIntersectingPolygonError, match="fold back"):
        ob.wall([[0, 0], [2, 0], [1, 0]])
    with pytest.raises(ob.SelfIntersectingPolygonError):
        ob.wall([[0, 0], [2, 0], [2, 1], [1, -1]])
    # Every one is a ScenarioError and a ValueError, naming the field.
    try:
        ob.polygon([[0, 0], [0, 1], [1, 1]], field="obstacles[3].vertices")
    except ScenarioError as e:
        assert isinstance(e, ValueError) and e.field == "obstacles[3].vertices"


@given(star, st.lists(st.tuples(st.floats(-4, 4), st.floats(-4, 4)), min_size=1, max_size=20))
def test_polygon_distance_matches_dense_boundary_samples(v: np.ndarray, pts: list) -> None:
    p = ob.polygon(v)
    q = np.array(pts)
    d = ob.signed_distance([p], q)
    seg = p.segments()
    t = np.linspace(0.0, 1.0, 2001)
    boundary = (seg[:, None, 0] + t[None, :, None] * (seg[:, None, 1] - seg[:, None, 0])).reshape(
        -1, 2
    )
    near = np.sqrt(((q[:, None] - boundary[None]) ** 2).sum(-1)).min(axis=1)
    step = np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1).max() / 2000
    assert np.all(np.abs(np.abs(d) - near) <= step + 1e-12)


def test_wall_is_solid_from_both_sides_and_splits_into_segments() -> None:
    w = ob.wall([[0, -1], [0, 1], [2, 1]])
    assert len(w.native()) == 2 and all(s.shape == (2, 2) for s in w.native())
    assert ob.signed_distance([w], [[-0.5, 0.0], [0.5, 0.0]]).tolist() == [0.5, 0.5]


# ---- 3D convex bodies ---------------------------------------------------------------


@settings(max_examples=50)
@given(st.lists(st.tuples(*[st.floats(-2, 2)] * 3), min_size=4, max_size=20))
def test_hull_encloses_its_points_and_keeps_only_corners(pts: list) -> None:
    p = np.array(pts)
    try:
        h = ob.hull(p)
    except ob.DegeneratePolyhedronError:
        return  # (near-)coplanar draws
    d = ob.signed_distance([h], p)
    assert np.all(d <= 1e-7)
    # Every hull vertex is one of the points and lies on the surface.
    assert all(np.any(np.all(p == v, axis=1)) for v in h.vertices)
    assert np.all(np.abs(ob.signed_distance([h], h.vertices)) <= 1e-7)


def test_box_and_polyhedron() -> None:
    cube = ob.box([0, 0, 0], [1, 1, 1])
    d = ob.signed_distance([cube], [[2.0, 0.5, 0.5], [0.5, 0.5, 0.9]])
    assert np.allclose(d, [1.0, -0.1], rtol=0, atol=1e-12)
    tet = ob.polyhedron(
        [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
    )
    assert tet.vertices.shape == (4, 3)


def test_bad_polyhedra_get_named_errors() -> None:
    with pytest.raises(ob.DegeneratePolyhedronError, match="one plane"):
        ob.hull([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [2, 3, 0]])
    with pytest.raises(ob.DegeneratePolyhedronError, match="at least 4"):
        ob.hull([[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    with pytest.raises(ob.DegeneratePolyhedronError, match="min < max"):
        ob.box([0, 0, 0], [1, 0, 1])
    tet_v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    with pytest.raises(ob.NonConvexPolyhedronError, match="outside"):
        # Faces listed clockwise (inward normals).
        ob.polyhedron(tet_v, [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])
    # A notched shape: the "roof" vertex is pushed inward, so it is not convex.
    roof = [[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0], [1, 1, -0.5]]
    faces = [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4], [0, 3, 2, 1]]
    with pytest.raises(ob.NonConvexPolyhedronError):
        ob.polyhedron(roof, faces)
    with pytest.raises(ob.NonConvexPolyhedronError, match="closed"):
        ob.polyhedron(tet_v, [[0, 2, 1], [0, 1, 3], [0, 3, 2], [0, 2, 1]])


# ---- scenario files ------------------------------------------------------------------

_HEAD = 'name = "x"\ndim = {dim}\n[[agents]]\nposition = {p}\nwaypoints = [{w}]\n'


def test_toml_obstacles_load_and_bad_ones_name_their_field() -> None:
    text = _HEAD.format(dim=2, p="[-5, 0]", w="[5, 0]") + (
        '[[obstacles]]\ntype = "polygon"\nvertices = [[0, 0], [1, 0], [1, 1], [0, 1]]\n'
        '[[obstacles]]\ntype = "wall"\nvertices = [[0, 3], [2, 3]]\n'
    )
    s = scenarios.loads(text)
    assert [o.closed for o in s.obstacles] == [True, False]
    bad = text.replace("[[0, 0], [1, 0], [1, 1], [0, 1]]", "[[0, 0], [0, 1], [1, 1], [1, 0]]")
    with pytest.raises(ob.ClockwisePolygonError) as e:
        scenarios.loads(bad, source="x.toml")
    assert e.value.field == "obstacles[0].vertices" and str(e.value).startswith("x.toml: ")
    with pytest.raises(ScenarioError, match="3D obstacle"):
        scenarios.loads(
            _HEAD.format(dim=2, p="[0, 0]", w="[1, 0]")
            + '[[obstacles]]\ntype = "box"\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n'
        )
    with pytest.raises(ScenarioError, match="obstacles\\[0\\].type"):
        scenarios.loads(_HEAD.format(dim=2, p="[0, 0]", w="[1, 0]") + "[[obstacles]]\n")
    s3 = scenarios.loads(
        _HEAD.format(dim=3, p="[0, 0, 0]", w="[1, 0, 0]")
        + '[[obstacles]]\ntype = "box"\nmin = [2, 0, 0]\nmax = [3, 1, 1]\n'
        + '[[obstacles]]\ntype = "hull"\npoints = [[0,0,5],[1,0,5],[0,1,5],[0,0,6]]\n'
    )
    assert len(s3.obstacles) == 2


# ---- simulation --------------------------------------------------------------------


@pytest.mark.parametrize("name", ["doorway", "corridor", "window3d"])
@pytest.mark.parametrize("sensing", ["ideal", "representative"])
def test_ia_never_touches_an_obstacle(name: str, sensing: str) -> None:
    # Under representative sensing too: the static guard on the sensed boxes (they hold
    # the truth while every deviate is within k = 3 sigma; these seeded runs stay inside).
    r = iavoid.run(name, "ia", sensing, seed=3, runs=2, steps=300, record=False)
    assert r.metrics["obstacle_contacts"].tolist() == [0.0, 0.0]
    assert np.all(r.metrics["min_obstacle_distance"] >= 0.0)


def test_ia_passes_the_doorway_under_ideal_sensing() -> None:
    # Most agents get through (a closed door would let none).
    r = iavoid.run("doorway", "ia", "ideal", seed=3, runs=2, record=False)
    assert r.metrics["agents_done"].sum() >= 12


def test_contacts_count_an_agent_driven_into_a_wall() -> None:
    def straight(obs, **kwargs):  # type: ignore[no-untyped-def]
        return np.asarray(obs["pref_velocity"]), {}

    s = scenarios.from_dict(
        {
            "name": "w",
            "dim": 2,
            "turn_rate": math.inf,
            "agents": [
                {"position": [-3, 0], "waypoints": [[3, 0]]},
                {"position": [-3, 5], "waypoints": [[3, 5]]},
            ],
            "obstacles": [{"type": "wall", "vertices": [[0, -1], [0, 1]]}],
        }
    )
    r = iavoid.run(s, straight, "ideal", steps=40, perturb=False)
    # The first agent flies straight through the wall, the second passes it by.
    assert r.metrics["obstacle_contacts"][0] == 1
    assert r.metrics["min_obstacle_distance"][0] < 0
    assert "obstacle_contacts" in r.rows()[0]


@pytest.mark.parametrize(
    "name, steps",
    [
        ("doorway", None),
        ("corridor", None),
        ("rvo_blocks", 800),
        ("window3d", None),
        ("pillars3d", None),
    ],
)
def test_orca_never_touches_an_obstacle_under_ideal_sensing(name: str, steps: int | None) -> None:
    # (Under representative sensing ORCA places the obstacles relative to its own
    # position estimate, sigma_p = 0.5 m, so nothing is guaranteed there.)
    r = iavoid.run(name, "orca", "ideal", seed=3, runs=2, steps=steps, record=False)
    assert r.metrics["obstacle_contacts"].tolist() == [0.0, 0.0]
    assert np.all(r.metrics["min_obstacle_distance"] >= -r.scenario.tolerance)


@pytest.mark.parametrize("method", ["vo", "rvo", "hrvo"])
@pytest.mark.parametrize("name", ["doorway", "corridor"])
def test_vo_family_never_touches_a_wall_under_ideal_sensing(method: str, name: str) -> None:
    r = iavoid.run(name, method, "ideal", seed=3, runs=2, steps=400, record=False)
    assert r.metrics["obstacle_contacts"].tolist() == [0.0, 0.0]


@pytest.mark.parametrize("name", ["window3d", "pillars3d"])
def test_vo_never_touches_a_body_under_ideal_sensing(name: str) -> None:
    r = iavoid.run(name, "vo", "ideal", seed=3, runs=2, steps=400, record=False)
    assert r.metrics["obstacle_contacts"].tolist() == [0.0, 0.0]


def test_vo_flies_through_the_window() -> None:
    # One cone per cell of each box, not one per box: the window stays open.
    r = iavoid.run("window3d", "vo", "ideal", seed=3, runs=1, record=False)
    assert r.metrics["agents_done"].tolist() == [8.0]


@pytest.mark.parametrize("name", ["doorway", "corridor", "window3d", "pillars3d"])
def test_vs_never_touches_an_obstacle_under_ideal_sensing(name: str) -> None:
    r = iavoid.run(name, "vs", "ideal", seed=3, runs=2, steps=400, record=False)
    assert r.metrics["obstacle_contacts"].tolist() == [0.0, 0.0]
    assert r.metrics["threats"].sum() > 0


def test_vs_world_step_takes_obstacles() -> None:
    wall = [np.array([[1.0, -2.0], [1.0, 2.0]])]
    obs = iavoid.Observations.exact(
        velocity=[[1.0, 0.0]],
        pref_velocity=[[1.0, 0.0]],
        rel_position=np.zeros((1, 0, 2)),
        rel_velocity=np.zeros((1, 0, 2)),
        neighbor_radius=np.zeros((1, 0)),
        mask=np.zeros((1, 0), bool),
        position=[[0.0, 0.0]],
    )
    free, _ = iavoid.avoid("vs", obs, radius=0.5, max_speed=2.0, dt=0.25)
    walled, info = iavoid.avoid("vs", obs, radius=0.5, max_speed=2.0, dt=0.25, obstacles=wall)
    assert free.tolist() == [[1.0, 0.0]]
    assert walled[0, 0] < 1.0 and info["threats"][0] >= 1


def test_vo_family_world_functions_take_obstacles() -> None:
    wall = [np.array([[1.0, -2.0], [1.0, 2.0]])]
    p = np.array([[0.0, 0.0]])
    v = np.array([[1.0, 0.0]])
    for f in (iavoid.vo, iavoid.rvo, iavoid.hrvo):
        free = f(p, v, v, radius=0.5, max_speed=2.0, neighbor_dist=10.0, max_neighbors=5, dt=0.25)
        walled = f(
            p,
            v,
            v,
            radius=0.5,
            max_speed=2.0,
            neighbor_dist=10.0,
            max_neighbors=5,
            dt=0.25,
            obstacles=wall,
        )
        assert free.tolist() == [[1.0, 0.0]] and walled[0, 0] < 1.0


def test_obstacle_scenarios_are_listed_with_their_source() -> None:
    for name in ("doorway", "corridor", "rvo_blocks", "window3d", "pillars3d"):
        assert name in scenarios.names()
        s = scenarios.get(name)
        assert s.obstacles and s.source
    assert scenarios.get("rvo_blocks").n_agents == 100
