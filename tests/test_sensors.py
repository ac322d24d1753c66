"""Sensor model: interval enclosures, box coverage at k sigma, ideal = truth."""

from __future__ import annotations

import math

import mpmath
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
    noise_size,
    observe,
    position_box,
    radius_box,
)

mpmath.mp.prec = 300


def _mp_in(box: np.ndarray, v: mpmath.mpf) -> bool:
    return bool(mpmath.mpf(float(box[0])) <= v <= mpmath.mpf(float(box[1])))


@settings(max_examples=300, deadline=None)
@given(
    st.floats(0.0, 50.0),
    st.floats(0.0, 3.0),
    st.floats(-20.0, 20.0),
    st.floats(0.0, 7.0),
    st.floats(-1.6, 1.6),
    st.floats(0.0, 0.5),
    st.floats(0.0, 1.0),
    st.floats(0.0, 1.0),
    st.floats(0.0, 1.0),
)
def test_position_box_encloses_every_polar_point(
    d0: float, dw: float, p0: float, pw: float, t0: float, tw: float, a: float, b: float, c: float
) -> None:
    """Every (d, psi, theta) in the intervals maps (exactly, at 300 bits) into the box."""
    d_iv = np.array([[d0, d0 + dw]])
    p_iv = np.array([[p0, p0 + pw]])
    t_iv = np.array([[t0, t0 + tw]])
    d = mpmath.mpf(d0) + mpmath.mpf(a) * (mpmath.mpf(d0 + dw) - d0)
    psi = mpmath.mpf(p0) + mpmath.mpf(b) * (mpmath.mpf(p0 + pw) - p0)
    theta = mpmath.mpf(t0) + mpmath.mpf(c) * (mpmath.mpf(t0 + tw) - t0)
    box2 = position_box(d_iv, p_iv)[0]
    for i, v in enumerate([d * mpmath.cos(psi), d * mpmath.sin(psi)]):
        assert _mp_in(box2[i], v)
    box3 = position_box(d_iv, p_iv, t_iv)[0]
    exact = [
        d * mpmath.cos(psi) * mpmath.cos(theta),
        d * mpmath.sin(psi) * mpmath.cos(theta),
        d * mpmath.sin(theta),
    ]
    for i, v in enumerate(exact):
        assert _mp_in(box3[i], v)


def test_position_box_is_tight_for_a_point_reading() -> None:
    box = position_box(np.array([[10.0, 10.0]]), np.array([[0.3, 0.3]]))[0]
    assert box[0, 0] <= 10.0 * math.cos(0.3) <= box[0, 1]
    assert box[1, 0] <= 10.0 * math.sin(0.3) <= box[1, 1]
    assert box[0, 1] - box[0, 0] < 1e-13


def test_radius_from_centre_range_and_width() -> None:
    # r = d sin(alpha / 2) with alpha the true angular width of a disc of radius r at d.
    d, r = 7.0, 0.5
    alpha = 2.0 * math.asin(r / d)
    box = radius_box(np.array([[d, d]]), np.array([[alpha, alpha]]))[0]
    assert box[0] <= r <= box[1] and box[1] - box[0] < 1e-14
    wide = radius_box(np.array([[6.0, 8.0]]), np.array([[alpha, alpha]]))[0]
    assert wide[0] == pytest.approx(6.0 * r / d) and wide[1] == pytest.approx(8.0 * r / d)
    # Widths beyond [0, pi] are clipped: never a negative radius.
    assert radius_box(np.array([[1.0, 2.0]]), np.array([[-0.5, 0.0]]))[0].tolist() == [0.0, 0.0]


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


@pytest.mark.parametrize("dim", [2, 3])
def test_boxes_hold_the_truth_whenever_the_noise_is_within_k_sigma(dim: int) -> None:
    """Deterministic enclosure: when every reading's deviate is within +-k, the position,
    radius and velocity boxes hold the true relative state (no exception)."""
    rng = np.random.default_rng(7 + dim)
    model = (REPRESENTATIVE_3D if dim == 3 else REPRESENTATIVE_2D).replace(
        sigma_angle=0.05, sigma_range=0.3
    )
    bsz = 5000
    pos = np.zeros((bsz, 2, dim))
    pos[:, 1] = rng.uniform(-10, 10, (bsz, dim))
    vel = rng.uniform(-2, 2, (bsz, 2, dim))
    radii = rng.uniform(0.2, 0.8, (bsz, 2))
    idx = np.tile(np.array([[[1], [0]]], dtype=np.int64), (bsz, 1, 1))
    z = rng.standard_normal((bsz, 2, noise_size(dim, 1)))
    ob = observe(model, pos, vel, radii, idx, z, dt=0.2, max_speed=np.full((bsz, 2), 4.0))
    layout = sensors.noise_layout(dim, 1)
    zn = z[..., layout["neighbors"]]
    ok = (np.abs(zn) <= model.confidence).all(axis=-1)
    true_p = pos[:, ::-1] - pos
    true_v = vel[:, ::-1] - vel
    box_p, box_v = ob.rel_position[:, :, 0], ob.rel_velocity[:, :, 0]
    inside_p = ((box_p[..., 0] <= true_p) & (true_p <= box_p[..., 1])).all(axis=-1)
    inside_v = ((box_v[..., 0] <= true_v) & (true_v <= box_v[..., 1])).all(axis=-1)
    r_true = radii[:, ::-1]
    r_box = ob.neighbor_radius[:, :, 0]
    inside_r = (r_box[..., 0] <= r_true) & (r_true <= r_box[..., 1])
    assert inside_p[ok].all() and inside_v[ok].all() and inside_r[ok].all()
    own_ok = (np.abs(z[..., layout["own_velocity"]]) <= model.confidence).all(axis=-1)
    inside_own = ((ob.velocity[..., 0] <= vel) & (vel <= ob.velocity[..., 1])).all(axis=-1)
    assert inside_own[own_ok].all()
    assert ok.mean() > 0.95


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


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("velocity_model", ["measured", "differenced"])
@pytest.mark.parametrize("observers", ["all", "slice", "pairs"])
def test_occupied_slots_alone_give_the_same_observation(
    monkeypatch: pytest.MonkeyPatch, dim: int, velocity_model: str, observers: str
) -> None:
    """The boxes of a sparse neighbour table computed on its occupied slots alone
    (gathered, then scattered into zeros) are the full computation's, bit for bit."""
    rng = np.random.default_rng(7 + dim)
    bsz, n, k = 3, 12, 5
    model = (REPRESENTATIVE_2D if dim == 2 else REPRESENTATIVE_3D).replace(
        velocity_model=velocity_model
    )
    pos = rng.uniform(-8, 8, (bsz, n, dim))
    pos[0, 3] = pos[0, 4]  # coincident agents: a zero range
    vel = rng.uniform(-2, 2, (bsz, n, dim))
    radii = rng.uniform(0.2, 0.6, (bsz, n))
    idx = rng.integers(0, n, (bsz, n, k))
    idx[rng.random((bsz, n, k)) < 0.5] = -1  # about half the slots empty
    vmax = np.full((bsz, n), 3.0)
    pick: object = slice(None)
    rows: object = (slice(None), slice(None))
    if observers == "slice":
        pick, rows = slice(2, 9), (slice(None), slice(2, 9))
    elif observers == "pairs":
        w, g = np.array([0, 2, 2, 1, 0]), np.array([3, 0, 11, 5, 4])
        pick, rows = (w, g), (w, g)
    z = rng.standard_normal(idx[rows].shape[:-1] + (noise_size(dim, k),))
    memory = SensorMemory(
        ids=idx[rows][..., ::-1].copy(), box=rng.uniform(-5, 5, idx[rows].shape + (dim, 2))
    )
    memory.box.sort(axis=-1)
    out = {}
    for name, threshold in (("full", 0.0), ("compact", 2.0)):
        monkeypatch.setattr(sensors, "_COMPACT_BELOW", threshold)
        out[name] = observe(
            model,
            pos,
            vel,
            radii,
            idx[rows],
            z,
            dt=0.25,
            max_speed=vmax[rows],
            memory=memory,
            observers=pick,  # type: ignore[arg-type]
        )
    for field in ("velocity", "rel_position", "rel_velocity", "neighbor_radius", "mask"):
        a, b = getattr(out["full"], field), getattr(out["compact"], field)
        assert a.shape == b.shape and a.tobytes() == b.tobytes(), field


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("observers", ["all", "slice", "pairs"])
@pytest.mark.parametrize(
    "model",
    [
        "representative",
        IDEAL,
        SensorModel(sigma_angle=0.3, sigma_range=2.0, sigma_velocity=0.1, confidence=2.0),
        SensorModel(sigma_range=0.5),
    ],
)
def test_native_boxes_are_the_numpy_boxes_bit_for_bit(
    dim: int, observers: str, model: object
) -> None:
    """Measured velocities: ``observe`` builds every box in one native call. It gives
    the numpy construction's bits (reading_box, position_box, radius_box on the
    true_measurements, run here through the differenced model's path, which builds
    position and radius boxes the same way), coincident agents and empty slots
    included; the relative-velocity box is ``reading_box(v_j - v_i + sigma_v z)``."""
    if model == "representative":
        model = REPRESENTATIVE_2D if dim == 2 else REPRESENTATIVE_3D
    assert isinstance(model, SensorModel)
    rng = np.random.default_rng(11 + dim)
    bsz, n, k = 3, 12, 5
    pos = rng.uniform(-8, 8, (bsz, n, dim))
    pos[0, 3] = pos[0, 4]  # coincident agents: a zero range
    vel = rng.uniform(-2, 2, (bsz, n, dim))
    radii = rng.uniform(0.2, 0.6, (bsz, n))
    idx = rng.integers(0, n, (bsz, n, k))
    idx[0, 3, 0] = 4
    idx[rng.random((bsz, n, k)) < 0.3] = -1
    vmax = np.full((bsz, n), 3.0)
    pick: object = slice(None)
    rows: object = (slice(None), slice(None))
    if observers == "slice":
        pick, rows = slice(2, 9), (slice(None), slice(2, 9))
    elif observers == "pairs":
        w, g = np.array([0, 2, 2, 1, 0]), np.array([3, 0, 11, 5, 4])
        pick, rows = (w, g), (w, g)
    z = rng.standard_normal(idx[rows].shape[:-1] + (noise_size(dim, k),))
    kw = dict(dt=0.25, max_speed=vmax[rows], observers=pick)
    got = observe(model, pos, vel, radii, idx[rows], z, **kw)  # type: ignore[arg-type]
    ref = observe(model.replace(velocity_model="differenced"), pos, vel, radii, idx[rows], z, **kw)  # type: ignore[arg-type]
    for field in ("velocity", "rel_position", "neighbor_radius", "mask", "position_estimate"):
        a, b = getattr(got, field), getattr(ref, field)
        assert a.shape == b.shape and a.tobytes() == b.tobytes(), field
    # The relative-velocity box, from its definition.
    layout = sensors.noise_layout(dim, k)
    per = dim + (4 if dim == 3 else 3)
    z_vel = z[..., layout["neighbors"]].reshape(z.shape[:-1] + (k, per))[..., per - dim :]
    if isinstance(pick, tuple):
        own, seen = vel[pick][..., None, :], vel[pick[0][:, None], np.maximum(idx[rows], 0)]
    else:
        own = vel[:, pick][..., None, :]
        seen = vel[np.arange(bsz)[:, None, None], np.maximum(idx[rows], 0)]
    half = float(sensors._half_width(model.confidence, model.sigma_velocity))
    want = sensors.reading_box(seen - own + model.sigma_velocity * z_vel, half)
    want = np.where(got.mask[..., None, None], want, 0.0)
    assert got.rel_velocity.tobytes() == want.tobytes()
    # World arrays that cannot be read in place (copied first): the same boxes.
    other = observe(
        model, np.asfortranarray(pos), vel[:, ::-1][:, ::-1], radii.T.T, idx[rows], z, **kw
    )  # type: ignore[arg-type]
    for field in ("velocity", "rel_position", "rel_velocity", "neighbor_radius"):
        assert getattr(other, field).tobytes() == getattr(got, field).tobytes(), field
