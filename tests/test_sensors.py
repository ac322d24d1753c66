"""Sensor model: interval enclosures, box coverage at k sigma, ideal = truth."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iavoid import sensors
from iavoid.sensors import (
    IDEAL,
    REPRESENTATIVE_2D,
    REPRESENTATIVE_3D,
    SensorMemory,
    SensorModel,
    arc_cos_sin,
    interval_cos,
    interval_sin,
    noise_size,
    observe,
    polar_box,
    radius_box,
    spherical_box,
)

finite_angle = st.floats(-20.0, 20.0, allow_nan=False)
width = st.floats(0.0, 7.0, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(finite_angle, width, st.floats(0.0, 1.0))
def test_interval_cos_sin_enclose_every_point(lo: float, w: float, t: float) -> None:
    hi = lo + w
    x = lo + t * (hi - lo)
    c_lo, c_hi = interval_cos(np.array([lo]), np.array([hi]))
    s_lo, s_hi = interval_sin(np.array([lo]), np.array([hi]))
    assert c_lo[0] <= math.cos(x) <= c_hi[0]
    assert s_lo[0] <= math.sin(x) <= s_hi[0]
    # Tight: no looser than the sampled range, up to the sampling gap (h^2 / 2).
    xs = np.linspace(lo, hi, 2001)
    gap = (w / 2000.0) ** 2 / 2.0 + 1e-14
    assert c_lo[0] >= np.cos(xs).min() - gap and c_hi[0] <= np.cos(xs).max() + gap
    assert s_lo[0] >= np.sin(xs).min() - gap and s_hi[0] <= np.sin(xs).max() + gap


@settings(max_examples=500, deadline=None)
@given(finite_angle, st.floats(0.0, 1.6), st.floats(0.0, 1.0))
def test_arc_cos_sin_encloses_and_is_tight(lo: float, w: float, t: float) -> None:
    x = lo + t * w
    c_lo, c_hi, s_lo, s_hi = arc_cos_sin(np.array([lo]), w)
    assert c_lo[0] <= math.cos(x) <= c_hi[0] and s_lo[0] <= math.sin(x) <= s_hi[0]
    xs = np.linspace(lo, lo + w, 2001)
    gap = (w / 2000.0) ** 2 / 2.0 + 1e-14
    assert c_lo[0] >= np.cos(xs).min() - gap and c_hi[0] <= np.cos(xs).max() + gap
    assert s_lo[0] >= np.sin(xs).min() - gap and s_hi[0] <= np.sin(xs).max() + gap


@pytest.mark.parametrize(
    "lo", [-math.pi / 2 - 1e-3, -1e-3, math.pi / 2 - 1e-3, math.pi - 1e-3, -math.pi]
)
def test_arc_cos_sin_extremes_at_the_quadrant_points(lo: float) -> None:
    c_lo, c_hi, s_lo, s_hi = arc_cos_sin(np.array([lo]), 2e-3)
    xs = np.linspace(lo, lo + 2e-3, 101)
    assert c_lo[0] <= np.cos(xs).min() and c_hi[0] >= np.cos(xs).max()
    assert s_lo[0] <= np.sin(xs).min() and s_hi[0] >= np.sin(xs).max()


def test_polar_box_agrees_with_spherical_box() -> None:
    rng = np.random.default_rng(3)
    d = rng.uniform(0.5, 15, 1000)
    psi = rng.uniform(-4, 4, 1000)
    th = rng.uniform(-1.5, 1.5, 1000)
    w = 3e-3
    a = polar_box(d - 0.3, d + 0.3, psi, w, th)
    b = spherical_box(d - 0.3, d + 0.3, psi, psi + w, th, th + w)
    assert np.allclose(a, b, atol=1e-12, rtol=0)
    for _ in range(20):
        t = rng.uniform(size=(3, 1000))
        pd, pp, pt = d - 0.3 + 0.6 * t[0], psi + w * t[1], th + w * t[2]
        pt_xyz = np.stack(
            [pd * np.cos(pp) * np.cos(pt), pd * np.sin(pp) * np.cos(pt), pd * np.sin(pt)], -1
        )
        assert np.all((a[..., 0] <= pt_xyz + 1e-13) & (pt_xyz - 1e-13 <= a[..., 1]))


def test_interval_cos_extremes() -> None:
    lo, hi = interval_cos(np.array([-0.1, 3.0, 0.5]), np.array([0.1, 3.3, 1.0]))
    assert hi[0] == 1.0 and lo[1] == -1.0
    assert lo[2] <= math.cos(1.0) and hi[2] >= math.cos(0.5)
    assert hi[2] < 1.0  # no spurious maximum
    lo, hi = interval_cos(np.array([0.0]), np.array([7.0]))
    assert (lo[0], hi[0]) == (-1.0, 1.0)


@settings(max_examples=300, deadline=None)
@given(
    st.floats(0.0, 50.0),
    st.floats(0.0, 3.0),
    st.floats(-4.0, 4.0),
    st.floats(0.0, 0.5),
    st.floats(-1.5, 1.5),
    st.floats(0.0, 0.5),
    st.floats(0.0, 1.0),
    st.floats(0.0, 1.0),
    st.floats(0.0, 1.0),
)
def test_spherical_box_encloses_polar_points(
    d0: float, dw: float, p0: float, pw: float, t0: float, tw: float, a: float, b: float, c: float
) -> None:
    """Every (d, psi, theta) in the boxes maps to a point inside the Cartesian box,
    checked in exact rational arithmetic on the float results of cos/sin."""
    d, psi, theta = d0 + a * dw, p0 + b * pw, t0 + c * tw
    box2 = spherical_box(np.array([d0]), np.array([d0 + dw]), np.array([p0]), np.array([p0 + pw]))[
        0
    ]
    exact2 = [Fraction(d) * Fraction(math.cos(psi)), Fraction(d) * Fraction(math.sin(psi))]
    for i in range(2):
        # math.cos is within 1 ulp; allow that ulp on the exact product.
        slack = Fraction(d) * Fraction(2.3e-16)
        assert Fraction(box2[i, 0]) <= exact2[i] + slack
        assert exact2[i] - slack <= Fraction(box2[i, 1])
    box3 = spherical_box(
        np.array([d0]),
        np.array([d0 + dw]),
        np.array([p0]),
        np.array([p0 + pw]),
        np.array([t0]),
        np.array([t0 + tw]),
    )[0]
    point = [
        d * math.cos(psi) * math.cos(theta),
        d * math.sin(psi) * math.cos(theta),
        d * math.sin(theta),
    ]
    for i in range(3):
        tol = 1e-14 * max(d, 1.0)
        assert box3[i, 0] - tol <= point[i] <= box3[i, 1] + tol


def test_spherical_box_widens_outward() -> None:
    box = spherical_box(np.array([10.0]), np.array([10.0]), np.array([0.3]), np.array([0.3]))[0]
    assert box[0, 0] < 10.0 * math.cos(0.3) < box[0, 1]
    assert box[1, 0] < 10.0 * math.sin(0.3) < box[1, 1]
    assert box[0, 1] - box[0, 0] < 1e-13


def test_radius_from_centre_range_and_width() -> None:
    # r = d sin(alpha / 2) with alpha the true angular width of a disc of radius r at d.
    d, r = 7.0, 0.5
    alpha = 2.0 * math.asin(r / d)
    box = radius_box(np.array([d]), np.array([d]), np.array([alpha]), np.array([alpha]))[0]
    assert box[0] <= r <= box[1] and box[1] - box[0] < 1e-14
    wide = radius_box(np.array([6.0]), np.array([8.0]), np.array([alpha]), np.array([alpha]))[0]
    assert wide[0] == pytest.approx(6.0 * r / d) and wide[1] == pytest.approx(8.0 * r / d)


def _scene(rng: np.random.Generator, bsz: int, n: int, dim: int):
    pos = rng.uniform(-8, 8, (bsz, n, dim))
    vel = rng.uniform(-2, 2, (bsz, n, dim))
    idx = np.tile(np.array([[j for j in range(n) if j != i] for i in range(n)]), (bsz, 1, 1))
    return pos, vel, idx.astype(np.int64)


def test_ideal_boxes_are_the_truth_exactly() -> None:
    rng = np.random.default_rng(0)
    for dim in (2, 3):
        pos, vel, idx = _scene(rng, 3, 4, dim)
        radii = rng.uniform(0.3, 0.7, (3, 4))
        z = rng.standard_normal((3, 4, noise_size(dim, 3)))
        ob = observe(IDEAL, pos, vel, radii, idx, z, dt=0.25, max_speed=np.full((3, 4), 4.0))
        b = np.arange(3)[:, None, None]
        true_p = pos[b, idx] - pos[:, :, None, :]
        true_v = vel[b, idx] - vel[:, :, None, :]
        assert np.array_equal(ob.rel_position[..., 0], true_p)
        assert np.array_equal(ob.rel_position[..., 1], true_p)
        assert np.array_equal(ob.rel_velocity[..., 0], true_v)
        assert np.array_equal(ob.rel_velocity[..., 1], true_v)
        assert np.array_equal(ob.neighbor_radius[..., 0], radii[b, idx])
        assert np.array_equal(ob.neighbor_radius[..., 1], radii[b, idx])
        assert np.array_equal(ob.velocity[..., 0], vel) and np.array_equal(ob.velocity[..., 1], vel)
        assert np.array_equal(ob.position_estimate, pos)
        assert ob.mask.all()


def _binomial_floor(p: float, n: int, z: float = 5.0) -> float:
    return p - z * math.sqrt(p * (1.0 - p) / n)


P3 = math.erf(3.0 / math.sqrt(2.0))  # 0.99730


@pytest.mark.parametrize("dim", [2, 3])
def test_boxes_contain_the_truth_at_three_sigma(dim: int) -> None:
    """Per measured component the +-3 sigma box holds the truth with probability
    0.9973; with 2e5 draws the observed rate must be above the binomial 5-sigma floor
    (and a derived Cartesian component is never below the product of its inputs')."""
    model = (REPRESENTATIVE_2D if dim == 2 else REPRESENTATIVE_3D).replace(
        sigma_angle=0.02  # larger than the thesis's camera so the angles matter
    )
    rng = np.random.default_rng(12345)
    bsz, n = 20000, 2
    pos = np.zeros((bsz, n, dim))
    pos[:, 1] = rng.uniform(-10, 10, (bsz, dim))
    pos[:, 1, 0] += 12.0
    vel = rng.uniform(-2, 2, (bsz, n, dim))
    idx = np.tile(np.array([[[1], [0]]], dtype=np.int64), (bsz, 1, 1))
    radii = np.full((bsz, n), 0.5)
    z = rng.standard_normal((bsz, n, noise_size(dim, 1)))
    ob = observe(model, pos, vel, radii, idx, z, dt=0.25, max_speed=np.full((bsz, n), 4.0))
    draws = bsz * n
    floor1 = _binomial_floor(P3, draws)
    true_v = vel[:, ::-1] - vel
    inside_v = (ob.rel_velocity[:, :, 0, :, 0] <= true_v) & (
        true_v <= ob.rel_velocity[:, :, 0, :, 1]
    )
    for c in range(dim):
        assert inside_v[..., c].mean() >= floor1
    inside_own = (ob.velocity[..., 0] <= vel) & (vel <= ob.velocity[..., 1])
    for c in range(dim):
        assert inside_own[..., c].mean() >= floor1
    # Range alone: the x component of a target far along +x is range dominated.
    true_p = pos[:, ::-1] - pos
    inside_p = (ob.rel_position[:, :, 0, :, 0] <= true_p) & (
        true_p <= ob.rel_position[:, :, 0, :, 1]
    )
    angles = 2 if dim == 2 else 3  # range, bearing, (elevation)
    floor_all = _binomial_floor(P3**angles, draws)
    for c in range(dim):
        assert inside_p[..., c].mean() >= floor_all
    r_inside = (ob.neighbor_radius[:, :, 0, 0] <= 0.5) & (0.5 <= ob.neighbor_radius[:, :, 0, 1])
    assert r_inside.mean() >= _binomial_floor(P3 * P3, draws)


def test_box_holds_truth_whenever_measurements_do() -> None:
    """Deterministic enclosure: when every polar reading's interval holds its true
    value, the Cartesian position box holds the true position (no exception)."""
    rng = np.random.default_rng(7)
    model = REPRESENTATIVE_3D.replace(sigma_angle=0.05, sigma_range=0.3)
    bsz = 5000
    pos = np.zeros((bsz, 2, 3))
    pos[:, 1] = rng.uniform(-10, 10, (bsz, 3))
    vel = np.zeros((bsz, 2, 3))
    idx = np.tile(np.array([[[1], [0]]], dtype=np.int64), (bsz, 1, 1))
    z = rng.standard_normal((bsz, 2, noise_size(3, 1)))
    ob = observe(
        model, pos, vel, np.full((bsz, 2), 0.5), idx, z, dt=0.2, max_speed=np.full((bsz, 2), 4.0)
    )
    layout = sensors.noise_layout(3, 1)
    zn = z[..., layout["neighbors"]]
    ok = (np.abs(zn[..., 0]) <= 3) & (np.abs(zn[..., 1]) <= 3) & (np.abs(zn[..., 2]) <= 3)
    true_p = pos[:, ::-1] - pos
    inside = (ob.rel_position[:, :, 0, :, 0] <= true_p) & (true_p <= ob.rel_position[:, :, 0, :, 1])
    assert inside.all(axis=-1)[ok].all()
    assert ok.mean() > 0.98


def test_differenced_velocity_first_sighting_and_difference() -> None:
    model = IDEAL.replace(velocity_model="differenced")
    pos = np.array([[[0.0, 0.0], [5.0, 0.0]]])
    vel = np.array([[[1.0, 0.0], [-1.0, 0.0]]])
    idx = np.array([[[1], [0]]], dtype=np.int64)
    z = np.zeros((1, 2, noise_size(2, 1)))
    vmax = np.full((1, 2), 4.0)
    first = observe(model, pos, vel, np.full((1, 2), 0.5), idx, z, dt=0.5, max_speed=vmax)
    assert np.all(first.rel_velocity[..., 0] == -8.0) and np.all(first.rel_velocity[..., 1] == 8.0)
    assert isinstance(first.memory, SensorMemory)
    pos2 = pos + 0.5 * vel
    second = observe(
        model, pos2, vel, np.full((1, 2), 0.5), idx, z, dt=0.5, max_speed=vmax, memory=first.memory
    )
    # Relative velocity of 1 as seen from 0 is -2 along x; the box holds it tightly.
    box = second.rel_velocity[0, 0, 0]
    assert box[0, 0] <= -2.0 <= box[0, 1] and box[0, 1] - box[0, 0] < 1e-12
    # A neighbour in a different slot is matched by identity, not by slot.
    idx3 = np.array([[[-1, 1], [0, -1]]], dtype=np.int64)
    mem = SensorMemory(
        ids=np.array([[[1, -1], [0, -1]]]),
        box=np.concatenate([first.memory.box, np.zeros_like(first.memory.box)], axis=2),
    )
    third = observe(
        model,
        pos2,
        vel,
        np.full((1, 2), 0.5),
        idx3,
        np.zeros((1, 2, noise_size(2, 2))),
        dt=0.5,
        max_speed=vmax,
        memory=mem,
    )
    assert third.rel_velocity[0, 0, 1, 0, 0] <= -2.0 <= third.rel_velocity[0, 0, 1, 0, 1]
    assert not third.mask[0, 0, 0] and np.all(third.rel_velocity[0, 0, 0] == 0.0)


def test_masked_slots_are_zero_not_nan() -> None:
    pos = np.zeros((1, 2, 2))  # coincident agents
    idx = np.array([[[1, -1], [0, -1]]], dtype=np.int64)
    z = np.random.default_rng(1).standard_normal((1, 2, noise_size(2, 2)))
    ob = observe(
        REPRESENTATIVE_2D,
        pos,
        np.zeros((1, 2, 2)),
        np.full((1, 2), 0.5),
        idx,
        z,
        dt=0.25,
        max_speed=np.full((1, 2), 4.0),
    )
    for a in (ob.rel_position, ob.rel_velocity, ob.neighbor_radius, ob.velocity):
        assert np.all(np.isfinite(a))
        assert np.all(a[..., 0] <= a[..., 1])
    assert not ob.mask[0, 0, 1]


def test_sensor_model_validation_names_the_field() -> None:
    with pytest.raises(ValueError, match="sigma_angle"):
        SensorModel(sigma_angle=float("nan"))
    with pytest.raises(ValueError, match="confidence"):
        SensorModel(confidence=0.0)
    with pytest.raises(ValueError, match="velocity_model"):
        SensorModel(velocity_model="guess")  # type: ignore[arg-type]
    assert REPRESENTATIVE_2D.sigma_range == 0.5 and REPRESENTATIVE_3D.sigma_range == 0.1
    assert REPRESENTATIVE_2D.sigma_angle == 5.208e-5 and REPRESENTATIVE_2D.confidence == 3.0


def test_noise_shape_checked() -> None:
    with pytest.raises(ValueError, match="noise"):
        observe(
            IDEAL,
            np.zeros((1, 2, 2)),
            np.zeros((1, 2, 2)),
            np.full((1, 2), 0.5),
            np.array([[[1], [0]]]),
            np.zeros((1, 2, 3)),
            dt=0.25,
            max_speed=np.full((1, 2), 4.0),
        )
