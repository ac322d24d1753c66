"""Hypothesis properties of the Python solver API (issue 6).

For random finite inputs of every method, through ``avoid`` (observation API)
and the world functions: the call succeeds, the output is finite, its speed is
at most ``max_speed``, and the diagnostics have one entry per agent. A
stateful test steps random worlds with randomly chosen methods and checks the
same invariants at every step. Any scalar argument (NaN, ±inf, negative, numpy
scalars, bools, non-numbers) is either accepted with valid output or rejected by
the validation error naming it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, rule

import iavoid

SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
WORLD = {"orca": iavoid.orca, "vo": iavoid.vo, "rvo": iavoid.rvo, "hrvo": iavoid.hrvo}
METHODS_3D = ("vo", "orca", "vs", "ia")

# Magnitudes from tiny to huge (no subnormals: they add nothing but noise).
scale = st.sampled_from([1e-3, 1.0, 1e3, 1e150])
unit = st.floats(-1.0, 1.0, allow_nan=False, width=64)


def within_limit(v: np.ndarray, max_speed: np.ndarray) -> bool:
    speed = np.linalg.norm(v / np.maximum(max_speed[..., None], 1e-300), axis=-1)
    return bool(np.all(np.isfinite(v)) and np.all(speed <= 1 + 1e-9))


@st.composite
def observations(draw: Any) -> tuple[str, dict[str, np.ndarray], float]:
    method = draw(st.sampled_from(iavoid.METHODS))
    d = 2 if method in ("rvo", "hrvo") else draw(st.sampled_from([2, 3]))
    n = draw(st.integers(0, 5))
    k = draw(st.integers(0, 4))
    s = draw(scale)

    def arr(shape: tuple[int, ...]) -> np.ndarray:
        return draw(hnp.arrays(np.float64, shape, elements=unit)) * s * 10

    def box(shape: tuple[int, ...]) -> np.ndarray:
        c = arr(shape)
        w = np.abs(arr(shape)) * draw(st.sampled_from([0.0, 0.01, 0.5]))
        return np.stack([c - w, c + w], axis=-1)

    radius = np.abs(arr((n, k))) * 0.1 + 0.01 * s
    obs = {
        "velocity": box((n, d)),
        "pref_velocity": arr((n, d)),
        "rel_position": box((n, k, d)),
        "rel_velocity": box((n, k, d)),
        "neighbor_radius": np.stack([radius, radius * 1.1], axis=-1),
        "mask": draw(hnp.arrays(np.bool_, (n, k))),
    }
    return method, obs, s


@SETTINGS
@given(observations(), st.floats(0.0, 3.0), st.floats(0.05, 2.0))
def test_avoid_finite_within_speed_limit(case: Any, vmax: float, radius: float) -> None:
    method, obs, s = case
    n = obs["velocity"].shape[0]
    max_speed = np.full(n, vmax * s)
    v, info = iavoid.avoid(
        method, iavoid.Observations(**obs), radius=radius * s, max_speed=max_speed, dt=0.25
    )
    assert v.shape == obs["pref_velocity"].shape
    assert within_limit(v, max_speed)
    for key in ("threats", "threats_skipped", "region_empty"):
        assert info[key].shape == (n,)
    assert np.all(info["threats"] >= 0)


@SETTINGS
@given(
    st.sampled_from(list(WORLD)),
    st.sampled_from([2, 3]),
    st.integers(0, 12),
    scale,
    st.integers(0, 2**32 - 1),
    st.integers(0, 6),
)
def test_world_finite_within_speed_limit(
    method: str, d: int, n: int, s: float, seed: int, k: int
) -> None:
    if d == 3 and method not in ("orca", "vo"):
        d = 2
    rng = np.random.default_rng(seed)
    pos = rng.uniform(-10, 10, (n, d)) * s
    if n >= 2 and seed % 3 == 0:
        pos[1] = pos[0]  # coincident agents
    vel = rng.uniform(-2, 2, (n, d)) * s
    pref = rng.uniform(-2, 2, (n, d)) * s
    max_speed = rng.uniform(0, 3, n) * s
    v = WORLD[method](
        pos,
        vel,
        pref,
        radius=0.5 * s,
        max_speed=max_speed,
        neighbor_dist=15.0 * s,
        max_neighbors=k,
        time_horizon=5.0,
        dt=0.25,
    )
    assert v.shape == pos.shape
    assert within_limit(v, max_speed)


class SteppedWorld(RuleBasedStateMachine):
    """Random agents stepped with randomly chosen methods; invariants per step."""

    @initialize(d=st.sampled_from([2, 3]), n=st.integers(1, 8), seed=st.integers(0, 2**32 - 1))
    def start(self, d: int, n: int, seed: int) -> None:
        rng = np.random.default_rng(seed)
        self.d = d
        self.pos = rng.uniform(-5, 5, (n, d))
        self.vel = rng.uniform(-1, 1, (n, d))
        self.goal = -self.pos
        self.last = np.zeros((n, d))

    def pref(self) -> np.ndarray:
        to_goal = self.goal - self.pos
        dist = np.linalg.norm(to_goal, axis=-1, keepdims=True)
        return to_goal / np.maximum(dist, 1.0)

    @rule(method=st.sampled_from(list(WORLD)))
    def world_step(self, method: str) -> None:
        if self.d == 3 and method not in ("orca", "vo"):
            method = "orca"
        self.last = WORLD[method](
            self.pos,
            self.vel,
            self.pref(),
            radius=0.3,
            max_speed=1.5,
            neighbor_dist=10.0,
            max_neighbors=5,
            time_horizon=5.0,
            dt=0.25,
        )
        self.move()

    @rule(method=st.sampled_from(iavoid.METHODS), sigma=st.sampled_from([0.0, 0.05, 0.5]))
    def observed_step(self, method: str, sigma: float) -> None:
        if self.d == 3 and method not in METHODS_3D:
            method = "vs"
        nb = iavoid.neighbors(self.pos, 10.0, 5)
        mask = nb >= 0
        j = np.where(mask, nb, 0)

        def box(x: np.ndarray) -> np.ndarray:
            return np.stack([x - sigma, x + sigma], axis=-1)

        obs = iavoid.Observations(
            velocity=box(self.vel),
            pref_velocity=self.pref(),
            rel_position=box(self.pos[j] - self.pos[:, None]),
            rel_velocity=box(self.vel[j] - self.vel[:, None]),
            neighbor_radius=np.stack(
                [np.full(mask.shape, 0.3), np.full(mask.shape, 0.3 + sigma)], axis=-1
            ),
            mask=mask,
        )
        self.last, _ = iavoid.avoid(method, obs, radius=0.3, max_speed=1.5, dt=0.25)
        self.move()

    def move(self) -> None:
        self.vel = self.last
        self.pos = self.pos + 0.25 * self.vel

    @invariant()
    def finite_and_limited(self) -> None:
        if hasattr(self, "last"):
            assert within_limit(self.last, np.full(self.last.shape[0], 1.5))
            assert np.all(np.isfinite(self.pos))


TestSteppedWorld = SteppedWorld.TestCase
TestSteppedWorld.settings = settings(max_examples=15, stateful_step_count=12, deadline=None)


# Scalars of every kind a caller might pass: any float (NaN, ±inf, negative,
# zero, subnormal), ints, numpy scalars, bools and non-numbers.
any_scalar = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.floats(width=32).map(np.float32),
    st.integers(-3, 3),
    st.integers(-3, 3).map(np.int64),
    st.booleans(),
    st.sampled_from(["1.0", None, [1.0], (0.5,)]),
)


@settings(max_examples=300, deadline=None)
@given(
    method=st.sampled_from(iavoid.METHODS),
    name=st.sampled_from(["radius", "max_speed", "dt"]),
    value=any_scalar,
)
def test_avoid_scalar_is_accepted_or_named(method: str, name: str, value: Any) -> None:
    """Every scalar argument either works (finite output) or raises the one
    validation error naming it; never another exception, never NaN."""
    rng = np.random.default_rng(3)
    n, k, d = 3, 2, 2
    c = rng.uniform(-3, 3, (n, k, d))
    obs = iavoid.Observations(
        velocity=np.stack([np.zeros((n, d))] * 2, -1),
        pref_velocity=rng.uniform(-1, 1, (n, d)),
        rel_position=np.stack([c - 0.1, c + 0.1], -1),
        rel_velocity=np.zeros((n, k, d, 2)),
        neighbor_radius=np.full((n, k, 2), 0.5),
        mask=np.ones((n, k), bool),
    )
    kwargs: dict[str, Any] = {"radius": 0.5, "max_speed": 2.0, "dt": 0.25, name: value}
    try:
        v, _ = iavoid.avoid(method, obs, **kwargs)
    except iavoid.InvalidArgumentError as e:
        assert e.argument == name, e
        return
    assert np.all(np.isfinite(v))
    limit = float(kwargs["max_speed"])
    assert np.all(np.linalg.norm(v, axis=-1) <= limit * (1 + 1e-12) + 1e-300)


@settings(max_examples=300, deadline=None)
@given(field=st.sampled_from(["sigma_angle", "sigma_range", "confidence"]), value=any_scalar)
def test_sensor_model_accepts_exactly_the_valid_numbers(field: str, value: Any) -> None:
    """A sigma is valid iff it is a real number (not a bool), finite and >= 0
    (confidence: > 0); then it is stored as that float."""
    real = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(
        value, (bool, np.bool_)
    )
    ok = real and np.isfinite(value) and (value > 0 if field == "confidence" else value >= 0)
    try:
        m = iavoid.SensorModel(**{field: value})
    except iavoid.InvalidArgumentError as e:
        assert not ok and e.argument == field, e
        return
    assert ok and getattr(m, field) == float(value)
