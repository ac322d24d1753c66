"""The bad-input matrix over the public Python API (issue 6).

Every invalid case must raise a ``ValueError`` subclass that names the argument
(``iavoid.InvalidArgumentError.argument``; for scenario files
``ScenarioError.argument`` is the field's dotted path) and, where one element is
at fault, its index (``.index``, in the caller's own array shape); every valid
edge case must give finite output. Errors come before any work: nothing is
written by ``monte_carlo`` or the command line on error.

Functions covered: ``interval.Interval``, ``neighbors``, ``orca``/``vo``/``rvo``/``hrvo``,
``avoid`` (every method) with ``Observations``, ``ia_explain``, ``run``, scenario
loading (``scenarios.loads``/``load``/``get``), ``SensorModel``,
``montecarlo.monte_carlo`` and the ``python -m iavoid`` command line.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Callable, Optional

import numpy as np
import pytest

import iavoid
from iavoid import scenarios
from iavoid.interval import Interval, atan2

WORLD = {"orca": iavoid.orca, "vo": iavoid.vo, "rvo": iavoid.rvo, "hrvo": iavoid.hrvo}
WORLD_3D = ("orca", "vo")
METHODS = iavoid.METHODS
METHODS_3D = ("vo", "orca", "vs", "ia")
KW: dict[str, Any] = dict(
    radius=0.5, max_speed=2.0, neighbor_dist=15.0, max_neighbors=3, time_horizon=10.0, dt=0.25
)
N, K = 4, 3


# ---------------------------------------------------------------- inputs


def world(d: int = 2, n: int = N, b: Optional[int] = None) -> dict[str, np.ndarray]:
    """A small valid world: agents on a ring heading for the centre."""
    rng = np.random.default_rng(7)
    lead = (n,) if b is None else (b, n)
    pos = rng.uniform(-4, 4, size=lead + (d,))
    vel = rng.uniform(-1, 1, size=lead + (d,))
    return {"positions": pos, "velocities": vel, "pref_velocities": -0.3 * pos}


def call_world(method: str, args: dict[str, Any], **kw: Any) -> np.ndarray:
    merged = {**KW, **kw}
    return np.asarray(
        WORLD[method](args["positions"], args["velocities"], args["pref_velocities"], **merged)
    )


def obs_arrays(d: int = 2, n: int = N, k: int = K, b: Optional[int] = None) -> dict[str, Any]:
    """Valid observation arrays (boxes of width 0.2) for ``n`` agents, ``k`` slots."""
    rng = np.random.default_rng(11)
    lead = (n,) if b is None else (b, n)
    vel = rng.uniform(-1, 1, size=lead + (d,))
    rp = rng.uniform(-5, 5, size=lead + (k, d))
    rv = rng.uniform(-1, 1, size=lead + (k, d))

    def box(x: np.ndarray) -> np.ndarray:
        return np.stack([x - 0.1, x + 0.1], axis=-1)

    mask = np.ones(lead + (k,), bool)
    if k > 1:
        mask[..., -1] = False
    return {
        "velocity": box(vel),
        "pref_velocity": rng.uniform(-1, 1, size=lead + (d,)),
        "rel_position": box(rp),
        "rel_velocity": box(rv),
        "neighbor_radius": np.stack([np.full(lead + (k,), 0.4), np.full(lead + (k,), 0.6)], -1),
        "mask": mask,
    }


def call_avoid(method: str, arrays: dict[str, Any], **kw: Any) -> tuple[np.ndarray, dict]:
    merged = {"radius": 0.5, "max_speed": 2.0, "dt": 0.25, **kw}
    return iavoid.avoid(method, iavoid.Observations(**arrays), **merged)


def call_explain(arrays: dict[str, Any], **kw: Any) -> dict:
    merged = {"radius": 0.5, "max_speed": 2.0, "dt": 0.25, **kw}
    arrays = {k: v for k, v in arrays.items() if k != "position"}
    return iavoid.ia_explain(iavoid.Observations(**arrays), **merged)


def expect_invalid(
    f: Callable[[], Any], argument: str, index: Any = "any"
) -> iavoid.InvalidArgumentError:
    """``f()`` raises InvalidArgumentError for ``argument`` (and ``index`` unless "any")."""
    with pytest.raises(iavoid.InvalidArgumentError) as info:
        f()
    e = info.value
    assert isinstance(e, ValueError)
    assert e.argument == argument, f"named {e.argument!r}: {e}"
    assert argument in str(e)
    if index != "any":
        got = None if e.index is None else list(e.index)
        assert got == index, f"index {e.index} != {index}: {e}"
        if index is not None:
            assert str(list(index)) in str(e), str(e)
    return e


def assert_finite(*arrays: Any) -> None:
    for a in arrays:
        a = np.asarray(a)
        assert np.all(np.isfinite(a)), a


def speeds_ok(v: np.ndarray, max_speed: float = 2.0) -> None:
    assert_finite(v)
    assert np.all(np.linalg.norm(v, axis=-1) <= max_speed * (1 + 1e-12) + 1e-12)


# ------------------------------------------------- world-state API: invalid

BAD_VALUES = [np.nan, np.inf, -np.inf]
WORLD_ARRAYS = ("positions", "velocities", "pref_velocities")


@pytest.mark.parametrize("method", list(WORLD))
@pytest.mark.parametrize("name", WORLD_ARRAYS)
@pytest.mark.parametrize("bad", BAD_VALUES, ids=["nan", "inf", "-inf"])
def test_world_non_finite_named_with_index(method: str, name: str, bad: float) -> None:
    args = world()
    args[name] = args[name].copy()
    args[name][2, 1] = bad
    expect_invalid(lambda: call_world(method, args), name, [2, 1])


@pytest.mark.parametrize("method", WORLD_3D)
@pytest.mark.parametrize("name", WORLD_ARRAYS)
def test_world_non_finite_batched_index(method: str, name: str) -> None:
    args = world(d=3, b=2)
    args[name] = args[name].copy()
    args[name][1, 3, 2] = np.nan
    expect_invalid(lambda: call_world(method, args), name, [1, 3, 2])


@pytest.mark.parametrize("method", list(WORLD))
@pytest.mark.parametrize(
    "shape",
    [(N * 2,), (1, 1, N, 2), (N, 2, 1), ()],
    ids=["1d", "4d", "trailing", "scalar"],
)
def test_world_wrong_ndim(method: str, shape: tuple) -> None:
    args = world()
    args["positions"] = np.zeros(shape)
    expect_invalid(lambda: call_world(method, args), "positions", None)


@pytest.mark.parametrize("method", list(WORLD))
@pytest.mark.parametrize("name", ["velocities", "pref_velocities"])
@pytest.mark.parametrize("shape", [(N + 1, 2), (N, 3), (1, N, 2), (N,)])
def test_world_mismatched_shapes(method: str, name: str, shape: tuple) -> None:
    args = world()
    args[name] = np.zeros(shape)
    expect_invalid(lambda: call_world(method, args), name, None)


@pytest.mark.parametrize("method", list(WORLD))
@pytest.mark.parametrize("name", ["radius", "max_speed"])
@pytest.mark.parametrize("shape", [(N + 1,), (2, N), (N, 1)])
def test_world_per_agent_shape(method: str, name: str, shape: tuple) -> None:
    args = world()
    expect_invalid(lambda: call_world(method, args, **{name: np.ones(shape)}), name, None)


@pytest.mark.parametrize("method", list(WORLD))
@pytest.mark.parametrize("d", [1, 4, 0])
def test_world_dimension_not_2_or_3(method: str, d: int) -> None:
    args = world(d=2)
    for k in WORLD_ARRAYS:
        args[k] = np.zeros((N, d))
    expect_invalid(lambda: call_world(method, args), "positions", None)


@pytest.mark.parametrize("method", ["rvo", "hrvo"])
def test_world_3d_where_only_2d(method: str) -> None:
    expect_invalid(lambda: call_world(method, world(d=3)), "method", None)


def test_orca_obstacles_3d_rejected() -> None:
    square = [np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])]
    expect_invalid(lambda: call_world("orca", world(d=3), obstacles=square), "obstacles", None)


@pytest.mark.parametrize(
    "poly, index",
    [
        (np.array([[0.0, 0.0]]), [0]),  # one vertex
        (np.array([[0.0, 0.0], [np.nan, 1.0], [1.0, 1.0]]), [0, 1]),
        (np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]]), [0, 0]),  # zero-length edge
        (np.zeros((3, 3)), [0]),  # (M, 3)
        (np.array([["a", "b"], ["c", "d"]]), None),
    ],
    ids=["one-vertex", "nan", "zero-edge", "m3", "strings"],
)
def test_orca_bad_obstacles(poly: np.ndarray, index: Any) -> None:
    expect_invalid(lambda: call_world("orca", world(), obstacles=[poly]), "obstacles", index)


@pytest.mark.parametrize(
    "obstacles", [np.zeros((3, 2)), "abc", 3.0, {"a": np.zeros((3, 2))}], ids=repr
)
def test_orca_obstacles_not_a_sequence(obstacles: Any) -> None:
    expect_invalid(lambda: call_world("orca", world(), obstacles=obstacles), "obstacles")


def test_orca_obstacles_any_sequence() -> None:
    # A list, a tuple, of arrays or of nested lists: the same polygons.
    tri = np.array([[1.0, -0.5], [2.0, -0.5], [1.5, 0.5]])
    box = np.array([[-3.0, -3.0], [-2.0, -3.0], [-2.0, -2.0], [-3.0, -2.0]])
    ref = call_world("orca", world(), obstacles=[tri, box])
    assert not np.array_equal(ref, call_world("orca", world()))  # they matter
    for obstacles in ((tri, box), [tri.tolist(), box.tolist()], (tri.tolist(), box)):
        np.testing.assert_array_equal(call_world("orca", world(), obstacles=obstacles), ref)
    a = obs_arrays()
    a["position"] = world()["positions"]
    v1, _ = call_avoid("orca", a, obstacles=[tri, box])
    v2, _ = call_avoid("orca", a, obstacles=(tri, box))
    np.testing.assert_array_equal(v1, v2)


@pytest.mark.parametrize("method", list(WORLD))
@pytest.mark.parametrize(
    "name, value",
    [
        ("radius", 0.0),
        ("radius", -1.0),
        ("radius", np.nan),
        ("radius", np.inf),
        ("max_speed", -1.0),
        ("max_speed", np.nan),
        ("max_speed", np.inf),
    ],
)
def test_world_bad_per_agent_element(method: str, name: str, value: float) -> None:
    v = np.full(N, 0.5 if name == "radius" else 2.0)
    v[2] = value
    expect_invalid(lambda: call_world(method, world(), **{name: v}), name, [2])


@pytest.mark.parametrize("method", list(WORLD))
@pytest.mark.parametrize("name, value", [("radius", -1.0), ("max_speed", np.nan)])
def test_world_bad_per_agent_scalar(method: str, name: str, value: float) -> None:
    # A scalar has no element index.
    expect_invalid(lambda: call_world(method, world(), **{name: value}), name, None)


@pytest.mark.parametrize("method", list(WORLD))
@pytest.mark.parametrize(
    "name, value",
    [
        ("dt", 0.0),
        ("dt", -0.25),
        ("dt", np.nan),
        ("dt", np.inf),
        ("neighbor_dist", -1.0),
        ("neighbor_dist", np.nan),
        ("max_neighbors", -1),
        ("max_neighbors", 2.5),
        ("max_neighbors", np.nan),
        ("dt", "fast"),
        ("neighbor_dist", [1.0, 2.0]),
    ],
)
def test_world_bad_scalars(method: str, name: str, value: Any) -> None:
    expect_invalid(lambda: call_world(method, world(), **{name: value}), name, None)


@pytest.mark.parametrize("value", [0.0, -1.0, np.nan, np.inf])
@pytest.mark.parametrize("name", ["time_horizon", "time_horizon_obst"])
def test_orca_bad_time_horizon(name: str, value: float) -> None:
    expect_invalid(lambda: call_world("orca", world(), **{name: value}), name, None)


@pytest.mark.parametrize("method", list(WORLD))
@pytest.mark.parametrize(
    "value",
    [np.array([["a", "b"]] * N), np.array([[None, 1.0]] * N, dtype=object), np.ones((N, 2), bool)],
    ids=["str", "object", "bool"],
)
def test_world_non_numeric_dtypes(method: str, value: np.ndarray) -> None:
    args = world()
    args["velocities"] = value
    expect_invalid(lambda: call_world(method, args), "velocities", None)


def test_neighbors_invalid() -> None:
    p = world()["positions"]
    q = p.copy()
    q[1, 0] = np.nan
    expect_invalid(lambda: iavoid.neighbors(q, 5.0, 2), "positions", [1, 0])
    expect_invalid(lambda: iavoid.neighbors(p[:, :1], 5.0, 2), "positions", None)
    expect_invalid(lambda: iavoid.neighbors(p.ravel(), 5.0, 2), "positions", None)
    expect_invalid(lambda: iavoid.neighbors(p, -1.0, 2), "neighbor_dist", None)
    expect_invalid(lambda: iavoid.neighbors(p, np.nan, 2), "neighbor_dist", None)
    expect_invalid(lambda: iavoid.neighbors(p, 5.0, -2), "max_neighbors", None)
    expect_invalid(lambda: iavoid.neighbors(p, 5.0, 1.5), "max_neighbors", None)
    expect_invalid(lambda: iavoid.neighbors(p.astype(str), 5.0, 2), "positions", None)
    b = np.stack([p, p])
    b[1, 3, 1] = np.inf
    expect_invalid(lambda: iavoid.neighbors(b, 5.0, 2), "positions", [1, 3, 1])


# ---------------------------------------------------- observation API: invalid

BOX_ARRAYS = ("velocity", "rel_position", "rel_velocity", "neighbor_radius")


def bad_box_index(name: str, d: int = 2) -> tuple:
    """An element of a masked slot (agent 2, slot 1, axis d-1, lower bound)."""
    return {
        "velocity": (2, d - 1, 0),
        "rel_position": (2, 1, d - 1, 0),
        "rel_velocity": (2, 1, d - 1, 0),
        "neighbor_radius": (2, 1, 0),
    }[name]


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", BOX_ARRAYS)
@pytest.mark.parametrize("bad", BAD_VALUES, ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("bound", [0, 1], ids=["lower", "upper"])
def test_avoid_non_finite_box(method: str, name: str, bad: float, bound: int) -> None:
    a = obs_arrays()
    a[name] = a[name].copy()
    ix = bad_box_index(name)[:-1] + (bound,)
    a[name][ix] = bad
    expect_invalid(lambda: call_avoid(method, a), name, list(ix))


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", BOX_ARRAYS)
def test_avoid_lower_above_upper(method: str, name: str) -> None:
    a = obs_arrays()
    a[name] = a[name].copy()
    ix = bad_box_index(name)
    a[name][ix[:-1]] = [1.0, 0.5]
    expect_invalid(lambda: call_avoid(method, a), name, list(ix))


@pytest.mark.parametrize("method", METHODS_3D)
@pytest.mark.parametrize("name", BOX_ARRAYS)
def test_avoid_batched_3d_index(method: str, name: str) -> None:
    a = obs_arrays(d=3, b=2)
    a[name] = a[name].copy()
    ix = (1,) + bad_box_index(name, d=3)
    a[name][ix] = np.nan
    expect_invalid(lambda: call_avoid(method, a), name, list(ix))


@pytest.mark.parametrize("method", METHODS)
def test_avoid_negative_neighbor_radius(method: str) -> None:
    a = obs_arrays()
    a["neighbor_radius"] = a["neighbor_radius"].copy()
    a["neighbor_radius"][1, 0] = [-0.5, 0.5]
    expect_invalid(lambda: call_avoid(method, a), "neighbor_radius", [1, 0, 0])


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("bad", BAD_VALUES, ids=["nan", "inf", "-inf"])
def test_avoid_non_finite_pref_velocity(method: str, bad: float) -> None:
    a = obs_arrays()
    a["pref_velocity"] = a["pref_velocity"].copy()
    a["pref_velocity"][3, 0] = bad
    expect_invalid(lambda: call_avoid(method, a), "pref_velocity", [3, 0])


def test_avoid_non_finite_position() -> None:
    a = obs_arrays()
    a["position"] = np.zeros((N, 2))
    a["position"][1, 1] = np.nan
    expect_invalid(lambda: call_avoid("orca", a), "position", [1, 1])


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", ["rel_position", "rel_velocity", "neighbor_radius"])
def test_avoid_unmasked_slot_is_never_read(method: str, name: str) -> None:
    a = obs_arrays()
    ref, _ = call_avoid(method, a)
    a[name] = a[name].copy()
    a[name][:, -1] = np.nan  # the last slot is unmasked everywhere
    v, _ = call_avoid(method, a)
    np.testing.assert_array_equal(v, ref)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize(
    "name, shape",
    [
        ("velocity", (N, 2)),  # no bounds axis
        ("velocity", (N * 4,)),
        ("velocity", (1, 1, N, 2, 2)),
        ("pref_velocity", (N,)),
        ("pref_velocity", (N + 1, 2)),
        ("pref_velocity", (N, 3)),
        ("mask", (N,)),
        ("mask", (N + 1, K)),
        ("rel_position", (N, K + 1, 2, 2)),
        ("rel_position", (N, K, 2)),
        ("rel_velocity", (N, K, 3, 2)),
        ("neighbor_radius", (N, K)),
        ("neighbor_radius", (N, K + 1, 2)),
        ("position", (N, 3)),
    ],
)
def test_avoid_shapes(method: str, name: str, shape: tuple) -> None:
    a = obs_arrays()
    a[name] = np.zeros(shape, dtype=bool if name == "mask" else float)
    expect_invalid(lambda: call_avoid(method, a), name, None)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("d", [1, 4])
def test_avoid_dimension(method: str, d: int) -> None:
    a = obs_arrays(d=2)
    a["velocity"] = np.zeros((N, d, 2))
    expect_invalid(lambda: call_avoid(method, a), "velocity", None)


@pytest.mark.parametrize("method", ["rvo", "hrvo"])
def test_avoid_3d_where_only_2d(method: str) -> None:
    expect_invalid(lambda: call_avoid(method, obs_arrays(d=3)), "method", None)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize(
    "mask, index",
    [
        (np.full((N, K), 0.5), None),  # float mask
        (np.full((N, K), "x"), None),
        (np.array([[1, 0, 2]] * N), [0, 2]),  # integers must be 0/1
    ],
    ids=["float", "str", "int2"],
)
def test_avoid_bad_mask(method: str, mask: np.ndarray, index: Any) -> None:
    a = obs_arrays()
    a["mask"] = mask
    expect_invalid(lambda: call_avoid(method, a), "mask", index)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize(
    "name, value, index",
    [
        ("radius", 0.0, None),
        ("radius", -1.0, None),
        ("radius", np.array([0.5, 0.5, -0.5, 0.5]), [2]),
        ("max_speed", -2.0, None),
        ("max_speed", np.array([2.0, np.nan, 2.0, 2.0]), [1]),
        ("dt", 0.0, None),
        ("dt", -1.0, None),
        ("dt", np.nan, None),
        ("radius", np.ones(N + 1), None),
        ("max_speed", "fast", None),
    ],
)
def test_avoid_bad_parameters(method: str, name: str, value: Any, index: Any) -> None:
    expect_invalid(lambda: call_avoid(method, obs_arrays(), **{name: value}), name, index)


@pytest.mark.parametrize("method", METHODS)
def test_avoid_unknown_or_bad_method_parameter(method: str) -> None:
    expect_invalid(lambda: call_avoid(method, obs_arrays(), horizon=3.0), "horizon", None)
    expect_invalid(lambda: call_avoid(method, obs_arrays(), dt=[0.25]), "dt", None)


@pytest.mark.parametrize(
    "method, name, value",
    [
        ("orca", "time_horizon", 0.0),
        ("orca", "time_horizon", np.nan),
        ("vo", "kind", "cone"),
        ("vo", "fallback", 3.0),
        ("ia", "share", "most"),
        ("ia", "tau_max", -1.0),
        ("ia", "safety_factor", -0.5),
        ("ia", "max_accel", 0.0),
        ("ia", "hold", 1.5),
        ("ia", "region", "space"),
        ("vs", "combine", "sum"),
        ("vs", "selection", "up"),
    ],
)
def test_avoid_bad_method_parameter_value(method: str, name: str, value: Any) -> None:
    expect_invalid(lambda: call_avoid(method, obs_arrays(), **{name: value}), name, None)


def test_avoid_unknown_method() -> None:
    expect_invalid(lambda: call_avoid("rrt", obs_arrays()), "method", None)


def test_avoid_obstacles_need_position() -> None:
    tri = [np.array([[10.0, 0.0], [11.0, 0.0], [10.0, 1.0]])]
    expect_invalid(lambda: call_avoid("orca", obs_arrays(), obstacles=tri), "obstacles", None)


@pytest.mark.parametrize("name", BOX_ARRAYS + ("pref_velocity",))
def test_ia_explain_invalid(name: str) -> None:
    a = obs_arrays()
    a[name] = a[name].copy()
    ix = bad_box_index(name) if name != "pref_velocity" else (2, 1)
    a[name][ix] = np.nan
    expect_invalid(lambda: call_explain(a), name, list(ix))
    expect_invalid(lambda: call_explain(obs_arrays(), share="most"), "share", None)
    expect_invalid(lambda: call_explain(obs_arrays(), dt=0.0), "dt", None)


# ------------------------------------------------------ valid edge cases


@pytest.mark.parametrize("method", list(WORLD))
def test_world_ints_convert(method: str) -> None:
    args = world()
    ints = {k: np.round(v * 3).astype(np.int32) for k, v in args.items()}
    floats = {k: v.astype(float) for k, v in ints.items()}
    a = call_world(method, ints, radius=np.ones(N, np.int64), max_speed=2)
    b = call_world(method, floats, radius=np.ones(N), max_speed=2.0)
    np.testing.assert_array_equal(a, b)
    assert a.dtype == np.float64


@pytest.mark.parametrize("method", list(WORLD))
@pytest.mark.parametrize("layout", ["strided", "fortran", "readonly", "list", "float32"])
def test_world_layouts_work(method: str, layout: str) -> None:
    args = world()
    ref = call_world(method, args)

    def convert(a: np.ndarray) -> Any:
        if layout == "strided":
            big = np.zeros((a.shape[0] * 2, a.shape[1] * 3))
            big[::2, ::3] = a
            return big[::2, ::3]
        if layout == "fortran":
            return np.asfortranarray(a)
        if layout == "readonly":
            c = a.copy()
            c.setflags(write=False)
            return c
        if layout == "list":
            return a.tolist()
        return a.astype(np.float32)

    got = call_world(method, {k: convert(v) for k, v in args.items()})
    if layout == "float32":
        assert_finite(got)
    else:
        np.testing.assert_array_equal(got, ref)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("layout", ["strided", "readonly", "fortran", "int-mask"])
def test_avoid_layouts_work(method: str, layout: str) -> None:
    a = obs_arrays()
    ref, _ = call_avoid(method, a)

    def convert(name: str, x: np.ndarray) -> np.ndarray:
        if layout == "strided":
            big = np.repeat(x[..., None], 2, axis=-1)
            return big[..., 0]
        if layout == "readonly":
            c = x.copy()
            c.setflags(write=False)
            return c
        if layout == "fortran":
            return np.asfortranarray(x)
        return x.astype(np.int8) if name == "mask" else x

    b = {k: convert(k, v) for k, v in a.items()}
    if layout == "strided":
        assert not b["rel_position"].flags.c_contiguous
    v, _ = call_avoid(method, b)
    np.testing.assert_array_equal(v, ref)


@pytest.mark.parametrize("layout", ["strided", "fortran", "readonly", "list", "int", "float32"])
def test_neighbors_layouts_work(layout: str) -> None:
    p = np.round(world(n=12)["positions"] * 2)
    ref = iavoid.neighbors(p, 5.0, 3)
    q: Any = {
        "strided": np.repeat(p, 2, axis=1)[:, ::2],
        "fortran": np.asfortranarray(p),
        "readonly": np.require(p, requirements="C").copy(),
        "list": p.tolist(),
        "int": p.astype(np.int16),
        "float32": p.astype(np.float32),
    }[layout]
    if layout == "readonly":
        q.setflags(write=False)
    np.testing.assert_array_equal(iavoid.neighbors(q, 5.0, 3), ref)
    assert iavoid.neighbors(q, 5.0, 0).shape == (12, 0)


@pytest.mark.parametrize("method", METHODS)
def test_avoid_ints_convert(method: str) -> None:
    a = obs_arrays()
    ints = {k: (np.round(v * 4).astype(np.int32) if k != "mask" else v) for k, v in a.items()}
    ints["neighbor_radius"] = np.abs(ints["neighbor_radius"])
    floats = {k: (v.astype(float) if k != "mask" else v) for k, v in ints.items()}
    v_int, _ = call_avoid(method, ints, radius=1, max_speed=np.full(N, 2, np.int64))
    v_float, _ = call_avoid(method, floats, radius=1.0, max_speed=np.full(N, 2.0))
    np.testing.assert_array_equal(v_int, v_float)
    assert v_int.dtype == np.float64


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", BOX_ARRAYS + ("pref_velocity",))
@pytest.mark.parametrize("kind", ["str", "object", "complex"])
def test_avoid_non_numeric_dtypes(method: str, name: str, kind: str) -> None:
    a = obs_arrays()
    x = a[name]
    a[name] = {
        "str": x.astype(str),
        "object": x.astype(object),
        "complex": x.astype(complex),
    }[kind]
    if kind == "object":
        a[name].flat[0] = None
    expect_invalid(lambda: call_avoid(method, a), name, None)


@pytest.mark.parametrize("method", list(WORLD))
@pytest.mark.parametrize("d", [2, 3])
def test_world_empty(method: str, d: int) -> None:
    if d == 3 and method not in WORLD_3D:
        return
    args = world(d=d, n=0)
    v = call_world(method, args)
    assert v.shape == (0, d)
    nb = iavoid.neighbors(np.zeros((0, d)), 5.0, 3)
    assert nb.shape == (0, 3)
    v = call_world(method, world(d=d, n=0, b=3))
    assert v.shape == (3, 0, d)
    v = call_world(method, world(d=d), max_neighbors=0)
    speeds_ok(v)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("n, k", [(0, 0), (0, 3), (3, 0)])
def test_avoid_empty(method: str, n: int, k: int) -> None:
    a = obs_arrays(n=n, k=k)
    v, info = call_avoid(method, a)
    assert v.shape == (n, 2)
    assert info["threats"].shape == (n,)
    speeds_ok(v)
    if n and not k:
        np.testing.assert_allclose(
            v,
            a["pref_velocity"]
            * np.minimum(1.0, 2.0 / np.linalg.norm(a["pref_velocity"], axis=-1))[:, None],
        )


@pytest.mark.parametrize("n, k", [(0, 0), (2, 0), (0, 2)])
def test_ia_explain_empty(n: int, k: int) -> None:
    out = call_explain(obs_arrays(n=n, k=k))
    assert out["tau"].shape == (n, k, 2)
    assert out["velocity"].shape == (n, 2)
    assert_finite(out["velocity"])


@pytest.mark.parametrize("method", list(WORLD))
@pytest.mark.parametrize("d", [2, 3])
def test_world_coincident_and_same_velocity(method: str, d: int) -> None:
    if d == 3 and method not in WORLD_3D:
        return
    pos = np.zeros((3, d))
    vel = np.ones((3, d)) * 0.5
    v = call_world(method, {"positions": pos, "velocities": vel, "pref_velocities": vel})
    speeds_ok(v)
    pos2 = np.array([[0.0] * d, [1.0] + [0.0] * (d - 1)])
    still = np.zeros((2, d))
    v = call_world(method, {"positions": pos2, "velocities": still, "pref_velocities": still})
    speeds_ok(v)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("d", [2, 3])
def test_avoid_coincident_and_zero_relative_velocity(method: str, d: int) -> None:
    if d == 3 and method not in METHODS_3D:
        return
    a = obs_arrays(d=d, n=2, k=1)
    a["rel_position"] = np.zeros_like(a["rel_position"])
    a["rel_velocity"] = np.zeros_like(a["rel_velocity"])
    a["position"] = np.zeros((2, d))
    v, info = call_avoid(method, a)
    speeds_ok(v)
    assert np.all(info["threats"] >= 0)
    if method == "ia":
        out = call_explain(a)
        assert_finite(out["velocity"], out["selected"])


@pytest.mark.parametrize("method", list(WORLD))
@pytest.mark.parametrize("scale", [1e150, 1e-150])
def test_world_extreme_coordinates(method: str, scale: float) -> None:
    args = {k: v * scale for k, v in world().items()}
    v = call_world(
        method, args, max_speed=2.0 * scale, radius=0.5 * scale, neighbor_dist=15 * scale
    )
    speeds_ok(v, 2.0 * scale)
    assert np.any(v != 0)


@pytest.mark.parametrize("method", METHODS)
def test_avoid_huge_coordinates(method: str) -> None:
    a = obs_arrays()
    a = {k: (v * 1e150 if k != "mask" else v) for k, v in a.items()}
    v, _ = call_avoid(method, a, radius=0.5e150, max_speed=2e150)
    speeds_ok(v, 2e150)


@pytest.mark.parametrize("method", METHODS)
def test_avoid_zero_speed_limit(method: str) -> None:
    v, _ = call_avoid(method, obs_arrays(), max_speed=0.0)
    assert np.all(v == 0.0)


def test_orca_large_n_within_memory() -> None:
    n = 200_000
    side = int(np.ceil(np.sqrt(n)))
    g = np.stack(np.meshgrid(np.arange(side), np.arange(side)), -1).reshape(-1, 2)[:n] * 3.0
    vel = np.zeros((n, 2))
    pref = np.tile([1.0, 0.0], (n, 1))
    v = iavoid.orca(
        g.astype(float),
        vel,
        pref,
        radius=0.5,
        max_speed=2.0,
        neighbor_dist=5.0,
        max_neighbors=10,
        time_horizon=2.0,
        dt=0.25,
    )
    assert v.shape == (n, 2)
    speeds_ok(v)


# ------------------------------------------------------------ run / scenarios

SCENARIO = """
name = "tiny"
dim = 2
dt = 0.25
max_steps = 20
neighbor_dist = 15.0
max_neighbors = 1
turn_rate = 0.25
radius = 0.5
max_speed = 4.0
pref_speed = 2.0
waypoint_radius = 0.1
tolerance = 1e-3

[[agents]]
position = [-5.0, 0.0]
velocity = [2.0, 0.0]
waypoints = [[5.0, 0.0]]

[[agents]]
position = [5.0, 0.0]
velocity = [-2.0, 0.0]
waypoints = [[-5.0, 0.0]]
"""


def edit(old: str, new: str) -> str:
    assert old in SCENARIO
    return SCENARIO.replace(old, new, 1)


@pytest.mark.parametrize(
    "text, field",
    [
        ("dim = 2\ndim = 3", "<toml>"),  # duplicate key: invalid TOML
        (edit("dim = 2", "dim = 4"), "dim"),
        (edit("dim = 2", "dim = 2.5"), "dim"),
        (edit("dt = 0.25", "dt = 0.0"), "dt"),
        (edit("dt = 0.25", "dt = -0.25"), "dt"),
        (edit("dt = 0.25", "dt = nan"), "dt"),
        (edit("dt = 0.25", "dt = inf"), "dt"),
        (edit("radius = 0.5", "radius = -0.5"), "radius"),
        (edit("radius = 0.5", "radius = nan"), "radius"),
        (edit("radius = 0.5", 'radius = "big"'), "radius"),
        (edit("max_speed = 4.0", "max_speed = 0.0"), "max_speed"),
        (edit("max_steps = 20", "max_steps = -1"), "max_steps"),
        (edit("max_steps = 20", "max_steps = 2.5"), "max_steps"),
        (edit("neighbor_dist = 15.0", "neighbor_dist = -1.0"), "neighbor_dist"),
        (edit("max_neighbors = 1", "max_neighbors = -1"), "max_neighbors"),
        (edit("turn_rate = 0.25", "turn_rate = -1.0"), "turn_rate"),
        (edit("position = [-5.0, 0.0]", "position = [-5.0, 0.0, 1.0]"), "agents[0].position"),
        (edit("position = [-5.0, 0.0]", "position = [-5.0, nan]"), "agents[0].position[1]"),
        (edit("position = [-5.0, 0.0]", 'position = ["a", 0.0]'), "agents[0].position[0]"),
        (edit("position = [-5.0, 0.0]\n", ""), "agents[0].position"),
        (edit("velocity = [-2.0, 0.0]", "velocity = [-2.0, inf]"), "agents[1].velocity[1]"),
        (edit("waypoints = [[5.0, 0.0]]", "waypoints = [[5.0]]"), "agents[0].waypoints[0]"),
        (SCENARIO.split("[[agents]]")[0], "agents"),
        (SCENARIO.split("[[agents]]")[0] + "agents = 3\n", "agents"),
        ("[[agents]]\nposition = [0.0, 0.0]\n", "name"),
        (edit('name = "tiny"', "name = 3"), "name"),
        (edit('name = "tiny"', 'name = "tiny"\nbogus = 1'), "bogus"),
        (edit("tolerance = 1e-3", "tolerance = -1.0"), "tolerance"),
        (edit("max_speed = 4.0", "max_speed = inf"), "max_speed"),
        (edit("waypoints = [[5.0, 0.0]]", "waypoints = []"), "agents[0].waypoints"),
        (
            edit("waypoints = [[5.0, 0.0]]", "waypoints = [[5.0, 0.0]]\nradius = 0.0"),
            "agents[0].radius",
        ),
        (edit("tolerance = 1e-3", "tolerance = 1e-3\nsensing = [1]"), "sensing"),
        (
            edit("tolerance = 1e-3", "tolerance = 1e-3\n[sensing.ideal]\nrange = -1.0"),
            "sensing.ideal.range",
        ),
        (
            edit("tolerance = 1e-3", 'tolerance = 1e-3\n[sensing.ideal]\nangle = "x"'),
            "sensing.ideal.angle",
        ),
        (
            edit("tolerance = 1e-3", "tolerance = 1e-3\n[solver.orca]\ntime_horizon = [1]"),
            "solver.orca.time_horizon",
        ),
        # Solver parameters of the built-in methods are validated at load time.
        (
            edit("tolerance = 1e-3", "tolerance = 1e-3\n[solver.orca]\ntime_horizon = -1.0"),
            "solver.orca.time_horizon",
        ),
        (
            edit("tolerance = 1e-3", "tolerance = 1e-3\n[solver.orca]\nhorizon = 3.0"),
            "solver.orca.horizon",
        ),
        (
            edit("tolerance = 1e-3", 'tolerance = 1e-3\n[solver.ia]\nshare = "most"'),
            "solver.ia.share",
        ),
    ],
)
def test_scenario_file_invalid(text: str, field: str) -> None:
    with pytest.raises(scenarios.ScenarioError) as info:
        scenarios.loads(text, source="test.toml")
    e = info.value
    assert isinstance(e, iavoid.InvalidArgumentError) and isinstance(e, ValueError)
    assert e.argument.startswith(field), f"argument {e.argument!r}: {e}"
    assert e.field == e.argument and e.index is None
    assert field in str(e) and "test.toml" in str(e)


def test_scenario_error_pickles() -> None:
    # Raised inside a Monte-Carlo worker process, it must survive pickling.
    import pickle

    with pytest.raises(scenarios.ScenarioError) as info:
        scenarios.loads(edit("dt = 0.25", "dt = -0.25"), source="w.toml")
    back = pickle.loads(pickle.dumps(info.value))
    assert type(back) is scenarios.ScenarioError
    assert (back.argument, back.index, str(back)) == ("dt", None, str(info.value))


def test_scenario_file_valid_and_not_executed(tmp_path: Any) -> None:
    sc = scenarios.loads(SCENARIO)
    assert sc.n_agents == 2 and sc.dim == 2
    # A table for a custom solver's name is kept as data, not validated.
    custom = scenarios.loads(edit("tolerance = 1e-3", "tolerance = 1e-3\n[solver.mine]\nk = 1"))
    assert dict(custom.solver_params["mine"]) == {"k": 1}
    p = tmp_path / "tiny.toml"
    # Data only: a Python expression in a string field is kept as text.
    p.write_text(SCENARIO.replace('name = "tiny"', "name = \"__import__('os').getcwd()\""))
    assert scenarios.load(p).name == "__import__('os').getcwd()"
    with pytest.raises((ValueError, OSError)):
        scenarios.load(tmp_path / "missing.toml")


@pytest.mark.parametrize(
    "kwargs",
    [
        {"scenario": "no_such_scenario"},
        {"method": "rrt"},
        {"sensing": "telepathy"},
        {"seed": -1},
        {"seed": [0, -2]},
        {"seed": []},
        {"seed": True},
        {"runs": 0},
        {"runs": 3, "seed": [1, 2]},
        {"steps": -1},
        {"turn_rate": -1.0},
        {"turn_rate": float("nan")},
        {"steps": 2.5},
        {"steps": "3"},
        {"runs": 2.5},
        {"seed": 1.5},
        {"seed": "7"},
        {"seed": [1.5]},
        {"deadlock_time": -1.0},
        {"deadlock_time": 0.0},
        {"deadlock_time": float("nan")},
    ],
)
def test_run_invalid(kwargs: dict[str, Any]) -> None:
    args = {"scenario": scenarios.loads(SCENARIO), "method": "orca", **kwargs}
    with pytest.raises(ValueError):
        iavoid.run(**args)


@pytest.mark.parametrize(
    "params, argument",
    [
        ({"horizon": 3.0}, "horizon"),
        ({"time_horizon": -1.0}, "time_horizon"),
        ({"time_horizon": float("nan")}, "time_horizon"),
    ],
)
def test_run_bad_solver_params(params: dict[str, Any], argument: str) -> None:
    expect_invalid(
        lambda: iavoid.run(scenarios.loads(SCENARIO), "orca", params=params), argument, None
    )
    # Before any work: even a run of no steps validates them.
    expect_invalid(
        lambda: iavoid.run(scenarios.loads(SCENARIO), "orca", params=params, steps=0),
        argument,
        None,
    )


@pytest.mark.parametrize(
    "sigma",
    [
        {"sigma_range": -1.0},
        {"sigma_angle": float("nan")},
        {"sigma_velocity": float("inf")},
        {"confidence": 0.0},
        {"confidence": -3},
        {"velocity_model": "guessed"},
        {"sigma_position": "1"},
        {"sigma_position": None},
        {"sigma_range": True},
        {"sigma_range": np.bool_(True)},
        {"sigma_angle": np.float32("nan")},
        {"sigma_velocity": np.float32(-0.5)},
        {"sigma_range": np.array([0.5])},
        {"confidence": np.inf},
    ],
    ids=repr,
)
def test_sensor_model_invalid(sigma: dict[str, Any]) -> None:
    expect_invalid(lambda: iavoid.SensorModel(**sigma), next(iter(sigma)), None)


@pytest.mark.parametrize(
    "value", [np.float32(0.5), np.float64(0.5), np.int64(2), np.uint8(1), 3, 0.25], ids=repr
)
def test_sensor_model_any_real_number(value: Any) -> None:
    m = iavoid.SensorModel(sigma_range=value, sigma_angle=value, confidence=value)
    assert type(m.sigma_range) is float and m.sigma_range == float(value)
    assert type(m.confidence) is float and m.confidence == float(value)


@pytest.mark.parametrize("method", METHODS)
def test_run_valid_edge_cases(method: str) -> None:
    sc = scenarios.loads(SCENARIO)
    r = iavoid.run(sc, method, "ideal", steps=0)
    assert r.steps == 0
    r = iavoid.run(sc, method, "representative", seed=[3], steps=5)
    assert_finite(r.trajectories)
    # Coincident start (both agents at one point), no perturbation.
    same = replace(sc, positions=np.zeros_like(sc.positions))
    r = iavoid.run(same, method, "ideal", steps=5, perturb=False)
    assert_finite(r.trajectories)


@pytest.mark.parametrize("method", ["orca", "vo"])
def test_per_agent_index_in_callers_shape(method: str) -> None:
    # (N,) shared by B worlds: the index is into the caller's (N,) array.
    args = world(b=2)
    r = np.full(N, 0.5)
    r[2] = -1.0
    expect_invalid(lambda: call_world(method, args, radius=r), "radius", [2])
    rb = np.full((2, N), 0.5)
    rb[1, 3] = 0.0
    expect_invalid(lambda: call_world(method, args, radius=rb), "radius", [1, 3])
    a = obs_arrays(b=2)
    s = np.full(N, 2.0)
    s[1] = -2.0
    expect_invalid(lambda: call_avoid(method, a, max_speed=s), "max_speed", [1])


def test_error_types() -> None:
    # Validation errors are ValueErrors; a caught panic is a RuntimeError
    # (never a ValueError: it is a bug, not bad input).
    assert issubclass(iavoid.InvalidArgumentError, ValueError)
    assert issubclass(iavoid.InternalError, RuntimeError)
    assert not issubclass(iavoid.InternalError, ValueError)
    assert issubclass(scenarios.ScenarioError, ValueError)


# ---------------------------------------------------------------- interval


@pytest.mark.parametrize(
    "args, argument",
    [
        ((np.nan,), "lo"),
        ((0.0, np.nan), "hi"),
        ((np.nan, 1.0), "lo"),
        ((2.0, 1.0), "lo"),
        ((np.inf,), "lo"),
        ((np.inf, np.inf), "lo"),
        ((-np.inf,), "hi"),
        ((-np.inf, -np.inf), "hi"),
    ],
)
def test_interval_constructor_invalid(args: tuple, argument: str) -> None:
    expect_invalid(lambda: Interval(*args), argument, None)


@pytest.mark.parametrize("value", ["1", "x", None, [1.0], object(), True, b"1", 1j], ids=repr)
def test_interval_constructor_wrong_type(value: Any) -> None:
    # Not a real number: a ValueError naming the bound, like every bad argument.
    expect_invalid(lambda: Interval(value), "lo", None)
    if value is not None:  # Interval(x, None) is the point x
        expect_invalid(lambda: Interval(0.0, value), "hi", None)


@pytest.mark.parametrize(
    "value", [np.float32(1.5), np.float64(1.5), np.int64(2), np.uint16(7), 3, 10**20], ids=repr
)
def test_interval_constructor_any_real_number(value: Any) -> None:
    x = Interval(value)
    assert x.contains(float(value)) and x.inf == x.sup == float(value)
    assert Interval(-1, value) == Interval(-1.0, float(value))


@pytest.mark.parametrize("value", ["x", None, [1.0], 1.5, True], ids=repr)
@pytest.mark.parametrize("name", ["hull", "intersection", "subset", "interior", "disjoint"])
def test_interval_method_needs_an_interval(name: str, value: Any) -> None:
    # A named set operation takes an Interval (a float is not silently a point).
    expect_invalid(lambda: getattr(Interval(1.0, 2.0), name)(value), "other", None)


@pytest.mark.parametrize("value", ["x", None, [1.0], True], ids=repr)
def test_interval_functions_wrong_type(value: Any) -> None:
    expect_invalid(lambda: atan2(value, Interval(1.0)), "y", None)
    expect_invalid(lambda: atan2(Interval(1.0), value), "x", None)
    expect_invalid(lambda: Interval(1.0, 2.0).contains(value), "x", None)
    expect_invalid(lambda: Interval(1.0, 2.0).min(value), "other", None)
    expect_invalid(lambda: Interval(1.0, 2.0).max(value), "other", None)
    # The operators follow Python: an unsupported operand is a TypeError.
    if not isinstance(value, bool):
        with pytest.raises(TypeError):
            Interval(1.0, 2.0) + value


OPS = {
    "add": lambda x, y: x + y,
    "radd": lambda x, y: y + x,
    "sub": lambda x, y: x - y,
    "rsub": lambda x, y: y - x,
    "mul": lambda x, y: x * y,
    "rmul": lambda x, y: y * x,
    "div": lambda x, y: x / y,
    "rdiv": lambda x, y: y / x,
    "min": lambda x, y: x.min(y),
    "max": lambda x, y: x.max(y),
}


@pytest.mark.parametrize("op", list(OPS))
@pytest.mark.parametrize("bad", BAD_VALUES, ids=["nan", "inf", "-inf"])
def test_interval_op_with_non_finite_float(op: str, bad: float) -> None:
    expect_invalid(lambda: OPS[op](Interval(1.0, 2.0), bad), "other", None)


EDGE_INTERVALS = [
    Interval.empty(),
    Interval.entire(),
    Interval(0.0),
    Interval(-1e308, 1e308),
    Interval(5e-324, 1e-300),
    Interval(0.0, np.inf),
    Interval(-np.inf, -1.0),
]


def no_nan_bounds(x: Interval) -> None:
    assert not (np.isnan(x.inf) or np.isnan(x.sup)), repr(x)
    assert x.is_empty() or x.inf <= x.sup


@pytest.mark.parametrize("x", EDGE_INTERVALS, ids=repr)
@pytest.mark.parametrize("y", EDGE_INTERVALS, ids=repr)
def test_interval_edge_cases_never_nan(x: Interval, y: Interval) -> None:
    for f in OPS.values():
        no_nan_bounds(f(x, y))
    for f in (x.hull, x.intersection, x.min, x.max):
        no_nan_bounds(f(y))
    no_nan_bounds(atan2(x, y))
    for name in ("sqr", "sqrt", "exp", "log", "sin", "cos", "tan", "asin", "acos", "atan", "abs"):
        no_nan_bounds(getattr(x, name)())
    assert not x.contains(np.nan) and not x.contains(np.inf)
    if not x.is_empty():
        assert np.isfinite(x.mid)


# ------------------------------------------------------------ Monte Carlo


@pytest.mark.parametrize(
    "kwargs",
    [
        {"scenarios": "no_such_scenario"},
        {"methods": "rrt"},
        {"sensing": "telepathy"},
        {"scenarios": ""},
        {"methods": []},
        {"runs": 0},
        {"runs": -3},
        {"chunk_size": 0},
        {"seed": -1},
        {"seed": 1.5},
        {"seed": True},
        {"steps": -1},
        {"workers": 0},
        {"workers": "2"},
        {"dask": "remote"},
        {"runs": 2.5},
        {"chunk_size": 1.5},
        {"steps": 2.5},
        {"options": {"bogus": 1}},
        {"options": {"seed": 3}},
        {"options": {"turn_rate": -1.0}},
        {"options": {"deadlock_time": 0.0}},
        {"options": {"params": {"time_horizon": -1.0}}},
        {"options": {"params": {"horizon": 3.0}}},
        {"methods": "ia", "options": {"params": {"share": "most"}}},
    ],
    ids=repr,
)
def test_monte_carlo_invalid_writes_nothing(tmp_path: Any, kwargs: dict[str, Any]) -> None:
    mc = pytest.importorskip("iavoid.montecarlo")
    pytest.importorskip("pyarrow")
    out = tmp_path / "results"
    args: dict[str, Any] = dict(
        scenarios="direct2d", methods="orca", sensing="ideal", runs=2, steps=3, quiet=True
    )
    args.update(kwargs)
    with pytest.raises(ValueError):
        mc.monte_carlo(out=out, **args)
    assert not out.exists(), "an invalid call wrote output"


# ------------------------------------------------------------ command line

CLI_INVALID = [
    (["run", "direct2d", "--method", "orca", "--steps", "-1"], "steps"),
    (["run", "direct2d", "--method", "orca", "--param", "time_horizon=-1"], "time_horizon"),
    (["run", "direct2d", "--method", "orca", "--param", "horizon=3"], "horizon"),
    (["run", "direct2d", "--method", "orca", "--sigma-range", "-1"], "sigma_range"),
    (["run", "direct2d", "--method", "orca", "--sigma-angle", "nan"], "sigma_angle"),
    (["run", "direct2d", "--method", "orca", "--confidence", "0"], "confidence"),
    (["run", "direct2d", "--method", "orca", "--turn-rate", "-1"], "turn_rate"),
    (["run", "direct2d", "--method", "orca", "--runs", "0"], "runs"),
    (["run", "direct2d", "--method", "orca", "--seed", "-1"], "seed"),
    (["run", "direct2d", "--method", "orca", "--plot-run", "1"], "--plot-run"),
    (["run", "no_such_scenario", "--method", "orca"], "no_such_scenario"),
    (["run", "MISSING.toml", "--method", "orca"], "MISSING.toml"),
    (["run", "BAD.toml", "--method", "orca"], "dt"),
    (["run", "direct2d", "--sensing", "telepathy"], "telepathy"),
    (["mc", "direct2d", "--methods", "orca", "--runs", "0"], "runs"),
    (["mc", "direct2d", "--methods", "rrt"], "rrt"),
    (["mc", "direct2d", "--methods", "orca", "--chunk-size", "0"], "chunk_size"),
    (["mc", "direct2d", "--methods", "orca", "--param", "time_horizon=-1"], "time_horizon"),
    (["mc", "direct2d", "--methods", "orca", "--option", "bogus=1"], "bogus"),
    (["mc", "direct2d", "--methods", "orca", "--option", "turn_rate=-1"], "turn_rate"),
    (["mc", "BAD.toml", "--methods", "orca"], "dt"),
]


@pytest.mark.parametrize("argv, named", CLI_INVALID, ids=[" ".join(a) for a, _ in CLI_INVALID])
def test_cli_invalid_exits_2_and_writes_nothing(
    tmp_path: Any, capsys: Any, monkeypatch: Any, argv: list[str], named: str
) -> None:
    cli = pytest.importorskip("iavoid.cli")
    monkeypatch.chdir(tmp_path)
    (tmp_path / "BAD.toml").write_text(edit("dt = 0.25", "dt = -0.25"))
    # Every output option set: nothing may appear on error.
    if argv[0] == "mc":
        pytest.importorskip("pyarrow")
        argv = argv + ["--out", "results", "--steps", "3", "--quiet"]
        argv += [] if "--runs" in argv else ["--runs", "2"]
    else:
        argv = argv + ["--csv", "out.csv", "--plot", "out.png"]
        argv += [] if "--steps" in argv else ["--steps", "3"]
    with pytest.raises(SystemExit) as info:
        cli.main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert named in err, err
    assert "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["BAD.toml"], "wrote output on error"


@pytest.mark.parametrize(
    "seed, shown",
    [(2**63, r"seed must be .*\[0, 2\*\*63\)"), ([0, 2**63], r"seed\[1\]"), (-1, "seed")],
)
def test_run_seed_out_of_range_is_a_value_error(seed: Any, shown: str) -> None:
    # Not numpy's OverflowError from an int64 conversion.
    with pytest.raises(ValueError, match=shown):
        iavoid.run("direct2d", "orca", seed=seed, steps=1)


# --- issue 18 -------------------------------------------------------------------------


def _misaligned(shape: tuple) -> np.ndarray:
    n = int(np.prod(shape))
    a = np.frombuffer(bytearray(8 * n + 1), "f8", count=n, offset=1).reshape(shape)
    assert not a.flags.aligned
    return a


def test_misaligned_float64_inputs_are_copied() -> None:
    p = np.array([[0.0, 0.0], [1.0, 0.0], [5.0, 0.0]])
    q = _misaligned(p.shape)
    q[...] = p
    np.testing.assert_array_equal(iavoid.neighbors(q, 3.0, 2), iavoid.neighbors(p, 3.0, 2))
    args = world()
    ref = call_world("orca", args)
    args["positions"] = _misaligned(args["positions"].shape)
    args["positions"][...] = world()["positions"]
    np.testing.assert_array_equal(call_world("orca", args), ref)


def test_misaligned_out_is_rejected_by_name_before_computing() -> None:
    args = world()
    out = _misaligned(args["positions"].shape)
    with pytest.raises(iavoid.InvalidArgumentError, match="out: must be aligned") as e:
        call_world("orca", args, out=out)
    assert e.value.argument == "out"


@pytest.mark.parametrize(
    "value, shown",
    [
        (2**32, "4294967296"),
        (2**62, "4611686018427387904"),
        (-(2**70), "-1180591620717411303424"),
        (np.int64(-3), "-3"),
        (1.5, "1.5"),
    ],
)
def test_max_neighbors_message_states_the_limit_and_the_exact_value(value: Any, shown: str) -> None:
    p = np.zeros((2, 2))
    with pytest.raises(iavoid.InvalidArgumentError) as e:
        iavoid.neighbors(p, 1.0, value)
    assert str(e.value) == f"max_neighbors: must be an integer in [0, 4294967295], got {shown}"


def test_max_neighbors_accepts_numpy_and_python_integers_up_to_the_limit() -> None:
    p = np.array([[0.0, 0.0], [1.0, 0.0]])
    for k in (np.uint8(3), np.int64(1), 1, np.array(2), 2.0):
        assert iavoid.neighbors(p, 5.0, k).shape == (2, int(k))


@pytest.mark.parametrize(
    "text, field",
    [
        # Values that loaded, then failed deep inside with internal array names.
        (
            edit("position = [-5.0, 0.0]", "position = [-1e308, 0.0]").replace(
                "[[5.0, 0.0]]", "[[1e308, 0.0]]"
            ),
            "agents[0].position[0]",
        ),
        (
            edit("waypoints = [[5.0, 0.0]]", "waypoints = [[1e301, 0.0]]"),
            "agents[0].waypoints[0][0]",
        ),
        (edit("dt = 0.25", "dt = 1e308"), "dt"),
        (edit("dt = 0.25", "dt = 5e299"), "dt"),  # dt x max_speed 4 is over the limit
        (edit("radius = 0.5", "radius = 1e308"), "radius"),
        (edit("neighbor_dist = 15.0", "neighbor_dist = 1e308"), "neighbor_dist"),
        (
            edit("tolerance = 1e-3", "tolerance = 1e-3\n[sensing.representative]\nrange = 1e308"),
            "sensing.representative.range",
        ),
        (
            edit("tolerance = 1e-3", "tolerance = 1e-3\n[perturbation]\nposition = 1e308"),
            "perturbation.position",
        ),
    ],
)
def test_scenario_values_that_overflow_a_step_are_rejected_at_load(text: str, field: str) -> None:
    with pytest.raises(scenarios.ScenarioError, match=r"at most 1e\+300") as info:
        scenarios.loads(text, source="big.toml")
    assert info.value.argument == field and "big.toml" in str(info.value)


@pytest.mark.parametrize("method", ["vo", "vs", "orca", "ia"])
def test_scenario_values_at_the_limit_simulate_finitely(method: str) -> None:
    text = (
        edit("position = [-5.0, 0.0]", "position = [-1e300, 0.0]")
        .replace("[[5.0, 0.0]]", "[[1e300, 0.0]]", 1)
        .replace("dt = 0.25", "dt = 2e299")
    )
    sc = scenarios.loads(text + "\n[sensing.representative]\nrange = 1e300\n", "limit.toml")
    res = iavoid.run(sc, method, "representative", steps=3, seed=1)
    assert all(np.isfinite(v).all() for k, v in res.metrics.items() if k == "waypoints")


def test_deeply_nested_toml_is_a_scenario_error_naming_the_file(tmp_path: Any) -> None:
    path = tmp_path / "deep.toml"
    path.write_text("x = " + "[" * 1000 + "]" * 1000 + "\n")
    with pytest.raises(scenarios.ScenarioError, match="deep.toml: <toml>: .*nested too deeply"):
        scenarios.load(path)
    path.write_bytes(b'name = "\xff"\n')
    with pytest.raises(scenarios.ScenarioError, match="deep.toml: <file>: not UTF-8"):
        scenarios.load(path)
