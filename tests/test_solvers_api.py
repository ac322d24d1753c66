"""The solver API: shapes, batching, validation, and one core per method.

These tests hold for any correct solver: they check the plumbing (shapes,
broadcasting, errors, purity, equivalence of the two entry points), not the
avoidance behaviour, which each method's own tests cover.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import iavoid

KW: dict[str, Any] = dict(
    radius=0.5, max_speed=2.0, neighbor_dist=15.0, max_neighbors=10, time_horizon=10.0, dt=0.25
)
WORLD_METHODS = {"orca": iavoid.orca, "vo": iavoid.vo, "rvo": iavoid.rvo, "hrvo": iavoid.hrvo}


def ring(n: int, d: int = 2, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    pos = rng.uniform(-8, 8, size=(n, d))
    vel = rng.uniform(-1, 1, size=(n, d))
    pref = -pos / np.maximum(np.linalg.norm(pos, axis=1, keepdims=True), 1e-9)
    return pos, vel, pref


def exact_observations(
    pos: np.ndarray, vel: np.ndarray, pref: np.ndarray, k: int, nd: float = 15.0
) -> iavoid.Observations:
    """Observations built in numpy from the true state (independent of Rust's gather)."""
    nb = iavoid.neighbors(pos, nd, k)
    mask = nb >= 0
    j = np.where(mask, nb, 0)
    rel_p = pos[j] - pos[:, None, :]
    rel_v = vel[j] - vel[:, None, :]
    return iavoid.Observations.exact(
        velocity=vel,
        pref_velocity=pref,
        rel_position=rel_p,
        rel_velocity=rel_v,
        neighbor_radius=np.full(mask.shape, 0.5),
        mask=mask,
        position=pos,
    )


def test_neighbors_nearest_first_and_padded() -> None:
    pos = np.array([[0.0, 0.0], [3.0, 0.0], [1.0, 0.0], [20.0, 0.0]])
    nb = iavoid.neighbors(pos, 15.0, 3)
    assert nb.dtype == np.int64 and nb.shape == (4, 3)
    assert nb[0].tolist() == [2, 1, -1]
    assert nb[3].tolist() == [-1, -1, -1]


def test_neighbors_batched_equals_per_world() -> None:
    worlds = np.stack([ring(30, seed=s)[0] for s in range(3)])
    nb = iavoid.neighbors(worlds, 6.0, 4)
    for w in range(3):
        assert np.array_equal(nb[w], iavoid.neighbors(worlds[w], 6.0, 4))


@pytest.mark.parametrize("name", sorted(WORLD_METHODS))
def test_batched_equals_per_world(name: str) -> None:
    solve = WORLD_METHODS[name]
    states = [ring(12, seed=s) for s in range(4)]
    pos, vel, pref = (np.stack([s[i] for s in states]) for i in range(3))
    out = solve(pos, vel, pref, **KW)
    assert out.shape == pos.shape
    for w in range(4):
        assert np.array_equal(out[w], solve(pos[w], vel[w], pref[w], **KW))


@pytest.mark.parametrize("name", sorted(WORLD_METHODS))
def test_world_path_equals_observation_path(name: str) -> None:
    pos, vel, pref = ring(20, seed=3)
    obs = exact_observations(pos, vel, pref, k=KW["max_neighbors"])
    v_world = WORLD_METHODS[name](pos, vel, pref, **KW)
    params = {"time_horizon": 10.0} if name == "orca" else {}
    v_obs, info = iavoid.avoid(name, obs, radius=0.5, max_speed=2.0, dt=0.25, **params)
    assert np.array_equal(v_world, v_obs)
    assert set(info) == {"threats", "threats_skipped", "region_empty"}
    assert info["threats"].shape == (20,) and info["region_empty"].dtype == bool


def test_inputs_are_not_written_and_readonly_noncontiguous_work() -> None:
    pos, vel, pref = ring(16, seed=5)
    big = np.zeros((16, 4))
    big[:, ::2] = pos  # a non-contiguous view
    view = big[:, ::2]
    copies = [a.copy() for a in (pos, vel, pref)]
    for a in (vel, pref):
        a.setflags(write=False)
    out = iavoid.orca(view, vel, pref, **KW)
    assert np.array_equal(out, iavoid.orca(pos, vel, pref, **KW))
    for a, c in zip((pos, vel, pref), copies):
        assert np.array_equal(a, c)


def test_integer_inputs_convert() -> None:
    pos = np.array([[0, 0], [10, 0]])
    vel = np.array([[1, 0], [-1, 0]])
    out = iavoid.orca(pos, vel, vel, **KW)
    assert out.dtype == np.float64


def test_per_agent_radius_and_speed_broadcast() -> None:
    pos, vel, pref = ring(10, seed=1)
    kw = dict(KW)
    scalar = iavoid.orca(pos, vel, pref, **kw)
    kw.update(radius=np.full(10, 0.5), max_speed=np.full(10, 2.0))
    assert np.array_equal(scalar, iavoid.orca(pos, vel, pref, **kw))
    b = np.stack([pos, pos])
    kw.update(radius=np.full((2, 10), 0.5), max_speed=np.full((2, 10), 2.0))
    assert np.array_equal(
        iavoid.orca(b, np.stack([vel] * 2), np.stack([pref] * 2), **kw)[1], scalar
    )


def test_empty_worlds_give_empty_results() -> None:
    empty = np.zeros((0, 2))
    assert iavoid.orca(empty, empty, empty, **KW).shape == (0, 2)
    assert iavoid.neighbors(np.zeros((3, 0, 3)), 1.0, 2).shape == (3, 0, 2)
    pos, vel, pref = ring(4)
    assert iavoid.neighbors(pos, 5.0, 0).shape == (4, 0)


BAD_WORLD = [
    ("positions", dict(positions=np.zeros((2, 4)))),
    ("positions", dict(positions=np.zeros(3))),
    ("positions", dict(positions=np.array([["a", "b"], ["c", "d"]]))),
    ("positions", dict(positions=np.array([[np.nan, 0.0], [1.0, 0.0]]))),
    ("velocities", dict(velocities=np.array([[np.inf, 0.0], [1.0, 0.0]]))),
    ("velocities", dict(velocities=np.zeros((3, 2)))),
    ("pref_velocities", dict(pref_velocities=np.zeros((2, 3)))),
    ("radius", dict(radius=-0.5)),
    ("radius", dict(radius=0.0)),
    ("radius", dict(radius=np.zeros(5))),
    ("max_speed", dict(max_speed=-1.0)),
    ("max_speed", dict(max_speed=np.nan)),
    ("neighbor_dist", dict(neighbor_dist=-1.0)),
    ("max_neighbors", dict(max_neighbors=-1)),
    ("max_neighbors", dict(max_neighbors=2.5)),
    ("time_horizon", dict(time_horizon=0.0)),
    ("time_horizon_obst", dict(time_horizon_obst=-1.0)),
    ("dt", dict(dt=0.0)),
    ("dt", dict(dt="fast")),
]


@pytest.mark.parametrize(
    "argument,change", BAD_WORLD, ids=[f"{a}-{i}" for i, (a, _) in enumerate(BAD_WORLD)]
)
def test_bad_world_input_names_argument(argument: str, change: dict[str, Any]) -> None:
    pos = np.array([[0.0, 0.0], [5.0, 0.0]])
    vel = np.array([[1.0, 0.0], [-1.0, 0.0]])
    args: dict[str, Any] = dict(positions=pos, velocities=vel, pref_velocities=vel, **KW)
    args.update(change)
    with pytest.raises(iavoid.InvalidArgumentError) as e:
        iavoid.orca(
            args.pop("positions"), args.pop("velocities"), args.pop("pref_velocities"), **args
        )
    assert e.value.argument == argument
    assert argument in str(e.value)


def test_bad_index_points_at_first_bad_element() -> None:
    pos = np.zeros((2, 3, 2))
    pos[1, 2, 0] = np.nan
    with pytest.raises(iavoid.InvalidArgumentError) as e:
        iavoid.neighbors(pos, 1.0, 1)
    assert e.value.argument == "positions" and e.value.index == [1, 2, 0]
    with pytest.raises(iavoid.InvalidArgumentError) as e:
        iavoid.neighbors(pos[1], 1.0, 1)
    assert e.value.index == [2, 0]


def test_rvo_and_hrvo_are_2d_only() -> None:
    pos, vel, pref = ring(5, d=3)
    assert iavoid.vo(pos, vel, pref, **KW).shape == (5, 3)
    with pytest.raises(iavoid.InvalidArgumentError, match="2D only") as e:
        iavoid.hrvo(pos, vel, pref, **KW)
    assert e.value.argument == "method"


def _obs(**change: Any) -> iavoid.Observations:
    base: dict[str, Any] = dict(
        velocity=np.zeros((1, 2, 2, 2)),
        pref_velocity=np.zeros((1, 2, 2)),
        rel_position=np.ones((1, 2, 1, 2, 2)),
        rel_velocity=np.zeros((1, 2, 1, 2, 2)),
        neighbor_radius=np.full((1, 2, 1, 2), 0.5),
        mask=np.ones((1, 2, 1), bool),
    )
    base.update(change)
    return iavoid.Observations(**base)


def _lower_above_upper() -> np.ndarray:
    a = np.ones((1, 2, 1, 2, 2))
    a[0, 1, 0, 1] = [2.0, 1.0]
    return a


BAD_OBS = [
    ("velocity", dict(velocity=np.zeros((1, 2, 2, 3)))),
    ("velocity", dict(velocity=np.zeros((1, 2, 4, 2)))),
    ("pref_velocity", dict(pref_velocity=np.zeros((1, 3, 2)))),
    ("mask", dict(mask=np.ones((1, 3, 1), bool))),
    ("mask", dict(mask=np.full((1, 2, 1), "yes"))),
    ("rel_position", dict(rel_position=np.ones((1, 2, 2, 2, 2)))),
    ("rel_position", dict(rel_position=_lower_above_upper())),
    ("rel_velocity", dict(rel_velocity=np.full((1, 2, 1, 2, 2), np.nan))),
    ("neighbor_radius", dict(neighbor_radius=np.full((1, 2, 1, 2), -1.0))),
    ("neighbor_radius", dict(neighbor_radius=np.zeros((1, 2, 2)))),
]


@pytest.mark.parametrize(
    "argument,change", BAD_OBS, ids=[f"{a}-{i}" for i, (a, _) in enumerate(BAD_OBS)]
)
@pytest.mark.parametrize("method", iavoid.METHODS)
def test_bad_observations_name_argument(method: str, argument: str, change: dict[str, Any]) -> None:
    with pytest.raises(iavoid.InvalidArgumentError) as e:
        iavoid.avoid(method, _obs(**change), radius=0.5, max_speed=1.0, dt=0.25)
    assert e.value.argument == argument


def test_lower_above_upper_index() -> None:
    with pytest.raises(iavoid.InvalidArgumentError) as e:
        iavoid.avoid(
            "ia", _obs(rel_position=_lower_above_upper()), radius=0.5, max_speed=1.0, dt=0.25
        )
    assert e.value.index == [0, 1, 0, 1, 0]


def test_unmasked_slots_are_never_read() -> None:
    rp = np.ones((1, 2, 1, 2, 2))
    garbage = rp.copy()
    garbage[..., :, :] = np.nan
    mask = np.zeros((1, 2, 1), bool)
    for m in iavoid.METHODS:
        a, _ = iavoid.avoid(
            m, _obs(rel_position=garbage, mask=mask), radius=0.5, max_speed=1.0, dt=0.25
        )
        assert np.all(np.isfinite(a))


def test_unknown_method_and_parameter() -> None:
    with pytest.raises(iavoid.InvalidArgumentError) as e:
        iavoid.avoid("rrt", _obs(), radius=0.5, max_speed=1.0, dt=0.25)
    assert e.value.argument == "method"
    with pytest.raises(iavoid.InvalidArgumentError) as e:
        iavoid.avoid("orca", _obs(), radius=0.5, max_speed=1.0, dt=0.25, horizon=3.0)
    assert e.value.argument == "horizon"


_SQUARE = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
_TETRA = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]


@pytest.mark.parametrize(
    ("method", "dim", "obstacles"),
    [
        ("ia", 3, [_SQUARE]),  # a polygon in 3D
        ("orca", 3, [_SQUARE]),
        ("vo", 2, [_TETRA]),  # a convex body in 2D
        ("orca", 2, [[0.0, 1.0, 2.0]]),  # not (M, 2)
        ("orca", 2, "square"),  # not a sequence
    ],
)
def test_check_params_refuses_obstacles_as_a_solver_call_does(
    method: str, dim: int, obstacles: Any
) -> None:
    """check_params raises for the obstacles a solver call refuses, with its message."""
    with pytest.raises(iavoid.InvalidArgumentError) as checked:
        iavoid.check_params(method, dim, obstacles=obstacles)
    assert checked.value.argument == "obstacles"
    n = 2
    obs = iavoid.Observations.exact(
        velocity=np.zeros((n, dim)),
        pref_velocity=np.ones((n, dim)),
        rel_position=np.zeros((n, 0, dim)),
        rel_velocity=np.zeros((n, 0, dim)),
        neighbor_radius=np.zeros((n, 0)),
        mask=np.zeros((n, 0), dtype=bool),
        position=np.zeros((n, dim)),
    )
    with pytest.raises(iavoid.InvalidArgumentError) as called:
        iavoid.avoid(method, obs, radius=0.5, max_speed=1.0, dt=0.25, obstacles=obstacles)
    assert str(checked.value) == str(called.value)


@pytest.mark.parametrize(
    ("method", "dim", "obstacles"),
    [
        ("orca", 2, [_SQUARE]),
        ("hrvo", 2, [_SQUARE]),
        ("vs", 2, [_SQUARE]),
        ("vs", 3, [_TETRA]),
        ("orca", 3, [_TETRA]),
        ("vo", 3, [_TETRA]),
        ("ia", 2, []),
    ],
)
def test_check_params_accepts_obstacles_a_solver_avoids(
    method: str, dim: int, obstacles: Any
) -> None:
    iavoid.check_params(method, dim, {}, dt=0.25, obstacles=obstacles)


def test_ia_explain_shapes() -> None:
    ex = iavoid.ia_explain(_obs(), radius=0.5, max_speed=1.0, dt=0.25)
    assert ex["tau"].shape == (1, 2, 1, 2)
    assert ex["miss"].shape == (1, 2, 1, 2, 2)
    assert ex["region"].shape == (1, 2, 1, 2, 2)
    assert ex["threat"].dtype == bool and ex["priority"].dtype == np.int64
    assert ex["final_region"].shape == (1, 2, 2, 2)
    assert ex["feasible_region"].shape == (1, 2, 2, 2)
    assert ex["correction"].shape == (1, 2, 1, 2, 2) and ex["held"].dtype == bool
    v, _ = iavoid.avoid("ia", _obs(), radius=0.5, max_speed=1.0, dt=0.25)
    assert np.array_equal(ex["velocity"], v)
    assert np.array_equal(ex["selected"], v)


def test_ia_explain_head_on_numbers() -> None:
    # Agent at the origin flying +x at 1 m/s; neighbour 10 m ahead flying -x:
    # relative position (10, 0), relative velocity (-2, 0), so τ = 10·2/4 = 5 s
    # and the miss distance is 0 (a direct hit): a threat, processed first.
    obs = iavoid.Observations.exact(
        velocity=[[1.0, 0.0]],
        pref_velocity=[[1.0, 0.0]],
        rel_position=[[[10.0, 0.0]]],
        rel_velocity=[[[-2.0, 0.0]]],
        neighbor_radius=[[0.5]],
        mask=[[True]],
    )
    ex = iavoid.ia_explain(obs, radius=0.5, max_speed=2.0, dt=0.25)
    lo, hi = ex["tau"][0, 0]
    assert lo <= 5.0 <= hi and hi - lo < 1e-9
    assert ex["threat"][0, 0] and ex["priority"][0, 0] == 0
    assert ex["resolution"][0, 0, 1] > 0
    v, info = iavoid.avoid("ia", obs, radius=0.5, max_speed=2.0, dt=0.25)
    assert np.array_equal(v, ex["velocity"]) and info["threats"][0] == 1
    assert abs(v[0, 1]) > 0  # it deviates sideways


@pytest.mark.parametrize("method", ["orca", "vs", "ia"])
def test_a_run_checks_its_solver_arguments_once_and_solves_nothing_to_check(
    monkeypatch: pytest.MonkeyPatch, method: str
) -> None:
    """iavoid.run validates the solver's parameters and obstacles with one
    check_params call, before any work, and runs no solver to validate them."""
    checked: list[str] = []
    solved: list[str] = []
    real_check = iavoid.solvers.check_params

    def check(method: str, *args: Any, **kwargs: Any) -> None:
        checked.append(method)
        real_check(method, *args, **kwargs)

    def avoid(method: str, *args: Any, **kwargs: Any) -> Any:
        solved.append(method)
        raise AssertionError("a solver ran")

    monkeypatch.setattr(iavoid.solvers, "check_params", check)
    monkeypatch.setattr(iavoid.solvers, "avoid", avoid)
    scenario = "doorway" if method != "ia" else "four_agent"
    iavoid.run(scenario, method, "representative", steps=0)
    assert checked == [method] and solved == []
    with pytest.raises(iavoid.InvalidArgumentError):
        iavoid.run(scenario, method, "representative", steps=0, params={"no_such": 1.0})
    assert checked == [method, method] and solved == []
