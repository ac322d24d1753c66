"""The ``out=`` argument of ``orca``/``vo``/``rvo``/``hrvo`` and ``avoid`` (issue 7).

A valid ``out`` receives exactly the numbers a fresh call returns and is itself
returned; an invalid one (wrong shape, dtype, layout, read-only, not an array,
sharing memory with an input) raises ``InvalidArgumentError`` naming ``out``
before any work, leaving ``out`` untouched.
"""

from __future__ import annotations

from typing import Any, Callable, Optional

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import iavoid

WORLD = {"orca": iavoid.orca, "vo": iavoid.vo, "rvo": iavoid.rvo, "hrvo": iavoid.hrvo}
KW: dict[str, Any] = dict(
    radius=0.5, max_speed=2.0, neighbor_dist=15.0, max_neighbors=3, time_horizon=10.0, dt=0.25
)
SENTINEL = -12345.0


def world(seed: int, n: int = 6, d: int = 2, b: Optional[int] = None) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    lead = (n,) if b is None else (b, n)
    pos = rng.uniform(-4, 4, size=lead + (d,))
    return [pos, rng.uniform(-1, 1, size=lead + (d,)), -0.3 * pos]


def observations(seed: int, n: int = 5, k: int = 3, b: Optional[int] = None) -> iavoid.Observations:
    rng = np.random.default_rng(seed)
    lead = (n,) if b is None else (b, n)

    def box(x: np.ndarray) -> np.ndarray:
        return np.stack([x - 0.1, x + 0.1], axis=-1)

    return iavoid.Observations(
        velocity=box(rng.uniform(-1, 1, size=lead + (2,))),
        pref_velocity=rng.uniform(-1, 1, size=lead + (2,)),
        rel_position=box(rng.uniform(-5, 5, size=lead + (k, 2))),
        rel_velocity=box(rng.uniform(-1, 1, size=lead + (k, 2))),
        neighbor_radius=np.stack([np.full(lead + (k,), 0.4), np.full(lead + (k,), 0.6)], -1),
        mask=rng.uniform(size=lead + (k,)) < 0.7,
        position=rng.uniform(-5, 5, size=lead + (2,)),
    )


def call_avoid(method: str, obs: iavoid.Observations, **kw: Any) -> tuple[np.ndarray, dict]:
    return iavoid.avoid(method, obs, radius=0.5, max_speed=2.0, dt=0.25, **kw)


def expect_bad_out(f: Callable[[], Any], out: Any, reason: str) -> None:
    with pytest.raises(iavoid.InvalidArgumentError) as info:
        f()
    assert isinstance(info.value, ValueError)
    assert info.value.argument == "out", str(info.value)
    assert "out" in str(info.value) and reason in str(info.value), str(info.value)
    if isinstance(out, np.ndarray) and out.dtype == np.float64:
        assert np.all(out == SENTINEL), "out written before the error"


# ------------------------------------------------------------------- valid


@pytest.mark.parametrize("method", list(WORLD))
@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("batch", [None, 3])
def test_world_out_equals_fresh_result(method: str, seed: int, batch: Optional[int]) -> None:
    args = world(seed, b=batch)
    fresh = WORLD[method](*args, **KW)
    out = np.full(fresh.shape, SENTINEL)
    got = WORLD[method](*args, **KW, out=out)
    assert got is out
    assert out.tobytes() == fresh.tobytes()


@pytest.mark.parametrize("method", iavoid.METHODS)
@pytest.mark.parametrize("batch", [None, 2])
def test_avoid_out_equals_fresh_result(method: str, batch: Optional[int]) -> None:
    obs = observations(4, b=batch)
    fresh, info = call_avoid(method, obs)
    out = np.full(fresh.shape, SENTINEL)
    got, info_out = call_avoid(method, obs, out=out)
    assert got is out
    assert out.tobytes() == fresh.tobytes()
    assert sorted(info_out) == sorted(info)
    for key in info:
        assert np.array_equal(info[key], info_out[key]), key


def test_out_reused_across_steps_matches_fresh_steps() -> None:
    pos, vel, pref = world(9, n=20)
    pos_b, vel_b = pos.copy(), vel.copy()
    out = np.empty_like(vel)
    for _ in range(5):
        fresh = iavoid.orca(pos, vel, pref, **KW)
        iavoid.orca(pos_b, vel_b, pref, **KW, out=out)
        assert out.tobytes() == fresh.tobytes()
        pos, vel = pos + 0.25 * fresh, fresh
        vel_b[...] = out  # a copy: out must not alias the next call's input
        pos_b = pos_b + 0.25 * vel_b
    assert pos.tobytes() == pos_b.tobytes()


def test_out_may_be_a_contiguous_view_of_a_larger_buffer() -> None:
    args = world(3)
    fresh = iavoid.orca(*args, **KW)
    big = np.full((2,) + fresh.shape, SENTINEL)
    iavoid.orca(*args, **KW, out=big[1])
    assert big[1].tobytes() == fresh.tobytes()
    assert np.all(big[0] == SENTINEL)


# ----------------------------------------------------------------- invalid


def bad_outs(shape: tuple[int, ...]) -> list[tuple[str, Any, str]]:
    """(id, out, words the message must contain) for a result of ``shape``."""
    n = shape[0]
    wide = np.full((n, 2 * shape[-1]), SENTINEL)
    readonly = np.full(shape, SENTINEL)
    readonly.setflags(write=False)
    return [
        ("shape", np.full((n + 1,) + shape[1:], SENTINEL), "shape"),
        ("ndim", np.full((1,) + shape, SENTINEL), "shape"),
        ("float32", np.zeros(shape, np.float32), "float64"),
        ("int64", np.zeros(shape, np.int64), "float64"),
        ("strided", wide[:, ::2], "C-contiguous"),
        ("fortran", np.asfortranarray(np.full(shape[::-1], SENTINEL).T), "C-contiguous"),
        ("readonly", readonly, "writeable"),
        ("list", np.full(shape, SENTINEL).tolist(), "numpy array"),
    ]


@pytest.mark.parametrize("method", list(WORLD))
@pytest.mark.parametrize("case", range(8))
def test_world_bad_out_named(method: str, case: int) -> None:
    args = world(5)
    _, out, reason = bad_outs(args[0].shape)[case]
    expect_bad_out(lambda: WORLD[method](*args, **KW, out=out), out, reason)


@pytest.mark.parametrize("case", range(8))
def test_avoid_bad_out_named(case: int) -> None:
    obs = observations(6)
    _, out, reason = bad_outs(obs.pref_velocity.shape)[case]
    expect_bad_out(lambda: call_avoid("orca", obs, out=out), out, reason)


@pytest.mark.parametrize("method", list(WORLD))
@pytest.mark.parametrize("which", [0, 1, 2])
def test_world_out_aliasing_an_input_rejected(method: str, which: int) -> None:
    names = ["positions", "velocities", "pref_velocities"]
    args = world(7)
    before = [a.copy() for a in args]
    with pytest.raises(iavoid.InvalidArgumentError) as info:
        WORLD[method](*args, **KW, out=args[which])
    assert info.value.argument == "out" and names[which] in str(info.value)
    for a, b in zip(args, before):
        assert a.tobytes() == b.tobytes(), "an input was written"


def test_world_out_overlapping_a_per_agent_array_rejected() -> None:
    args = world(8)
    n = args[0].shape[0]
    buf = np.full((n, 2), 0.5)  # out, whose first column is also the radius
    with pytest.raises(iavoid.InvalidArgumentError) as info:
        iavoid.orca(*args, **{**KW, "radius": buf[:, 0]}, out=buf)
    assert info.value.argument == "out" and "radius" in str(info.value)


@pytest.mark.parametrize("field", ["pref_velocity", "position"])
def test_avoid_out_aliasing_an_observation_rejected(field: str) -> None:
    obs = observations(10)
    target = getattr(obs, field)
    with pytest.raises(iavoid.InvalidArgumentError) as info:
        call_avoid("orca", obs, out=target)
    assert info.value.argument == "out" and field in str(info.value)


def test_avoid_out_inside_the_velocity_boxes_rejected() -> None:
    obs = observations(11)
    lower = obs.velocity[..., 0]  # a strided view into an input
    out = np.ascontiguousarray(lower)
    call_avoid("orca", obs, out=out)  # a copy is fine
    flat = obs.velocity.reshape(-1)[: out.size].reshape(out.shape)
    with pytest.raises(iavoid.InvalidArgumentError) as info:
        call_avoid("orca", obs, out=flat)
    assert info.value.argument == "out" and "velocity" in str(info.value)


def test_bad_other_argument_leaves_out_untouched() -> None:
    pos, vel, pref = world(12)
    vel = vel.copy()
    vel[1, 0] = np.nan
    out = np.full(pos.shape, SENTINEL)
    with pytest.raises(iavoid.InvalidArgumentError) as info:
        iavoid.orca(pos, vel, pref, **KW, out=out)
    assert info.value.argument == "velocities"
    assert np.all(out == SENTINEL)


@settings(max_examples=200, deadline=None)
@given(
    out_at=st.integers(0, 30),
    start=st.integers(0, 40),
    step=st.integers(-4, 4).filter(lambda s: s != 0),
)
def test_out_overlap_matches_numpy_may_share_memory(out_at: int, start: int, step: int) -> None:
    """Rejected exactly when numpy's bounds check says out and an input may share memory.

    ``out`` and a strided (possibly reversed) ``radius`` view are cut from one buffer,
    so every relative placement is tried: disjoint, touching, interleaved, nested.
    """
    n = 4
    base = np.full(48, 0.5)
    out = base[out_at : out_at + 2 * n].reshape(n, 2)
    stop = start + step * n
    radius = base[start : (stop if stop >= 0 else None) : step]
    assume(radius.shape == (n,))
    pos, vel, pref = world(13, n=n)
    if np.may_share_memory(out, radius):
        with pytest.raises(iavoid.InvalidArgumentError) as info:
            iavoid.orca(pos, vel, pref, **{**KW, "radius": radius}, out=out)
        assert info.value.argument == "out" and "radius" in str(info.value)
    else:
        got = iavoid.orca(pos, vel, pref, **{**KW, "radius": radius}, out=out)
        assert got is out
