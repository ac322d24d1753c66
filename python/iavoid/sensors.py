"""Sensor models: what each agent sees of itself and of its neighbours, as interval boxes.

The thesis's model (Douthwaite 2020, eqs 2.8-2.12, 6.1, 6.2/6.8, 6.7 and 7.1): agent i
measures, for every neighbour j within its detection range (``neighbor_dist``), the
range ``d`` (eq. 2.10, centre to centre), the bearing ``psi`` (eq. 2.12), in 3D the
elevation ``theta`` (eq. 2.11), and the angular width ``alpha`` of j's disc, each
corrupted by zero-mean Gaussian noise (sigma_r for the range finder, sigma_c for the
camera angles).  Each measurement ``m~`` becomes the interval ``[m~ - k sigma, m~ + k sigma]``
(k = the confidence factor, 3 in the thesis) and the intervals are turned into the
Cartesian boxes of the observation API:

* position (eq. 6.7 / 7.1): ``[p] = [d] (cos[psi] cos[theta], sin[psi] cos[theta], sin[theta])``
  evaluated with the rigorous interval arrays of :mod:`iavoid.interval` (outward rounded,
  certified cos/sin ranges), so the box encloses every position consistent with the
  measurement intervals (under the ``"measured"`` velocity model every box of a step is
  built in one native call by the same interval operations, bit for bit);
* radius: ``[r] = [d] sin(1/2 [alpha])``.  The thesis's eq. 6.2/6.8 divides by
  ``1 - sin(alpha/2)`` because it reads ``d`` as the range to j's *surface*; our range
  is the centre distance of eq. 2.10, for which ``sin(alpha/2) = r/d`` exactly;
* relative velocity, model ``"measured"`` (eq. 2.9, what the thesis's results used):
  the true ``v_j - v_i`` plus N(0, sigma_v) per component, box +-k sigma_v; model
  ``"differenced"`` (section 6.5.2): the interval finite difference
  ``([p]_k - [p]_{k-1}) / dt`` of this and the previous step's position boxes of the
  same neighbour, and on first sighting the full feasible box
  ``+-2 v_max`` per component (both agents at most at the observer's top speed);
* own velocity: the box +-k sigma_v around a noisy reading; own position: a noisy
  point estimate (sigma_p) used for the waypoint direction (eq. 6.4).

Frames: the sensor is aligned with the world axes (the thesis sets
``R_sensor = I`` and the agents' body frames do not change what is observable), so the
boxes are in i's world-aligned frame, as the solvers expect.

The ideal condition (every sigma 0) gives degenerate boxes equal to the truth exactly:
with nothing uncertain there is no polar round trip to widen.

Randomness: this module draws no random numbers.  The caller passes standard normal
deviates ``z`` laid out as :func:`noise_layout` says, so the simulation owns one
generator per run and a run's numbers do not depend on how runs are batched.

>>> import numpy as np
>>> box = position_box(reading_box(np.array([10.0]), 0.5), reading_box(np.array([0.0]), 0.1))
>>> bool(box[0, 0, 0] <= 9.5 * np.cos(0.1) and box[0, 1, 1] >= 10.5 * np.sin(0.1))
True
"""

from __future__ import annotations

import dataclasses
import functools
import math
import numbers
from dataclasses import dataclass
from typing import Literal, Optional, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from iavoid import interval as _iv
from iavoid._native import InvalidArgumentError
from iavoid._native import observe_boxes as _observe_boxes
from iavoid._norm import norm as _norm

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

VelocityModel = Literal["measured", "differenced"]
VELOCITY_MODELS: Tuple[str, ...] = ("measured", "differenced")
#: Noise models of :class:`SensorModel` (``"reference_code"``: the thesis's code's).
NOISE_MODELS: Tuple[str, ...] = ("gaussian", "reference_code")

_erf = np.vectorize(math.erf, otypes=[np.float64])


@dataclass(frozen=True)
class SensorModel:
    """Noise levels and box construction of one sensing condition.

    Every sigma is a standard deviation of zero-mean Gaussian noise; 0 means exact.

    Attributes:
        sigma_angle: camera sigma_c (rad) on bearing, elevation and angular width.
        sigma_range: range-finder sigma_r (m).
        sigma_velocity: sigma_v (m/s) on the relative-velocity reading (model
            ``"measured"``) and on the agent's own velocity reading.
        sigma_position: sigma_p (m) on the agent's own position reading.
        confidence: k, boxes are ``reading +- k sigma`` (the thesis uses 3).
        velocity_model: ``"measured"`` or ``"differenced"`` (see the module docstring).
        noise_model: ``"gaussian"`` (the default, the thesis's text) or
            ``"reference_code"``: what the thesis's reference code's VO-family agents
            got (OpenMAS ``GetAgentMeasurements``): their own velocity reading is off by
            ``sigma_velocity * U[0, 1)`` along each body axis (heading, then its left
            normal; world axes in 3D), a biased uniform, and every neighbour reading is
            exact (its camera and range noise never reach the position and velocity the
            VO family reads); the own-position noise cancels in relative positions.

    >>> SensorModel().is_ideal
    True
    >>> SensorModel(sigma_range=-1.0)
    Traceback (most recent call last):
    ...
    iavoid.InvalidArgumentError: sensor sigma_range: must be a finite number >= 0, got -1.0
    >>> SensorModel(sigma_range=np.float32(0.5)).sigma_range   # any real number type
    0.5
    """

    sigma_angle: float = 0.0
    sigma_range: float = 0.0
    sigma_velocity: float = 0.0
    sigma_position: float = 0.0
    confidence: float = 3.0
    velocity_model: VelocityModel = "measured"
    noise_model: str = "gaussian"

    def __post_init__(self) -> None:
        for name in ("sigma_angle", "sigma_range", "sigma_velocity", "sigma_position"):
            object.__setattr__(self, name, _real(name, getattr(self, name), allow_zero=True))
        object.__setattr__(self, "confidence", _real("confidence", self.confidence, False))
        if self.velocity_model not in VELOCITY_MODELS:
            raise _invalid(
                "velocity_model",
                f"must be one of {', '.join(VELOCITY_MODELS)}, got {self.velocity_model!r}",
            )
        if self.noise_model not in NOISE_MODELS:
            raise _invalid(
                "noise_model",
                f"must be one of {', '.join(NOISE_MODELS)}, got {self.noise_model!r}",
            )

    @property
    def is_ideal(self) -> bool:
        """True when every sigma is 0 (thesis condition A)."""
        return (
            self.sigma_angle == 0.0
            and self.sigma_range == 0.0
            and self.sigma_velocity == 0.0
            and self.sigma_position == 0.0
        )

    def replace(self, **changes: object) -> SensorModel:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)  # type: ignore[arg-type]


def _invalid(argument: str, message: str) -> InvalidArgumentError:
    """The validation error every API raises (a ValueError), naming ``argument``."""
    e = InvalidArgumentError(f"sensor {argument}: {message}")
    e.argument = argument
    e.index = None
    return e


def _real(name: str, value: object, allow_zero: bool) -> float:
    """``value`` as a float: any real number type (int, float, numpy scalar), finite,
    >= 0 (> 0 unless ``allow_zero``); not a bool or a string."""
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        x = float(value)
        if math.isfinite(x) and (x >= 0 if allow_zero else x > 0):
            return x
    bound = ">= 0" if allow_zero else "> 0"
    raise _invalid(name, f"must be a finite number {bound}, got {value!r}")


#: Thesis condition A: perfect knowledge.
IDEAL = SensorModel()
#: Thesis condition B in 2D (Table 6.1).
REPRESENTATIVE_2D = SensorModel(
    sigma_angle=5.208e-5, sigma_range=0.5, sigma_velocity=0.5, sigma_position=0.5
)
#: Thesis condition B in 3D (Table 7.2: the range finder is better, sigma_r = 0.1 m).
REPRESENTATIVE_3D = SensorModel(
    sigma_angle=5.208e-5, sigma_range=0.1, sigma_velocity=0.5, sigma_position=0.5
)
#: The sensing of the thesis's reference code's VO-family agents (OpenMAS
#: ``GetCustomSensorParameters``: sigma_r 0.1 m, sigma_v 0.1 m/s, not Table 6.1's 0.5;
#: noise model ``"reference_code"``): every scenario's ``"code"`` sensing condition, for
#: the reproduction's experiments; never a default.
REFERENCE_CODE = SensorModel(
    sigma_angle=5.208e-5,
    sigma_range=0.1,
    sigma_velocity=0.1,
    sigma_position=0.5,
    noise_model="reference_code",
)


# ---------------------------------------------------------------------------------------
# Measurements to boxes, in the rigorous interval arithmetic of ``iavoid.interval``
# (interval arrays: a trailing axis of 2 holds [lo, hi]).


def reading_box(reading: FloatArray, half_width: float) -> FloatArray:
    """The interval ``reading +- half_width`` (rounded outward), shape ``reading.shape + (2,)``.

    >>> reading_box(np.array([1.0]), 0.5).tolist()
    [[0.5, 1.5]]
    """
    if half_width == 0.0:
        return _iv.points(reading)  # exact: nothing to round
    return _iv.add(_iv.points(reading), np.array([-half_width, half_width]))


def position_box(d: FloatArray, psi: FloatArray, theta: Optional[FloatArray] = None) -> FloatArray:
    """Cartesian box of eq. 6.7 (2D) or eq. 7.1 (3D) from interval arrays of range ``d``
    (``>= 0``), bearing ``psi`` and elevation ``theta``; shape ``(..., D, 2)``.  Every point
    ``d (cos psi cos theta, sin psi cos theta, sin theta)`` with d, psi, theta in their
    intervals lies in the box.

    >>> box = position_box(np.array([[9.0, 11.0]]), np.array([[0.0, 0.0]]))
    >>> box[0, 1].tolist(), bool(box[0, 0, 0] <= 9.0 < box[0, 0, 0] + 1e-14)
    ([0.0, 0.0], True)
    """
    c, s = _iv.cos(psi), _iv.sin(psi)
    if theta is None:
        comps = [_iv.mul(d, c), _iv.mul(d, s)]
    else:
        ct = _iv.cos(theta)
        comps = [
            _iv.mul(d, _iv.mul(c, ct)),
            _iv.mul(d, _iv.mul(s, ct)),
            _iv.mul(d, _iv.sin(theta)),
        ]
    return np.stack(comps, axis=-2)


#: The smallest float above pi: angular widths lie in [0, pi].
_PI_UP = float(np.nextafter(np.pi, np.inf))


def radius_box(d: FloatArray, alpha: FloatArray) -> FloatArray:
    """``[r] = [d] sin(1/2 [alpha])`` for interval arrays of centre range ``d`` (``>= 0``)
    and angular width ``alpha``; shape ``(..., 2)``.

    ``[alpha]`` is clipped to [0, pi] (an angular width), where sin(alpha/2) >= 0.

    >>> r = radius_box(np.array([[10.0, 10.0]]), np.array([[0.1, 0.1]]))
    >>> bool(r[0, 0] <= 10.0 * np.sin(0.05) <= r[0, 1])
    True
    """
    a = np.clip(alpha, 0.0, _PI_UP)
    s = _iv.sin(_iv.mul(a, 0.5))
    np.maximum(s, 0.0, out=s)
    r = _iv.mul(d, s)
    return np.maximum(r, 0.0, out=r)


def true_measurements(
    rel_position: FloatArray, neighbor_radius: FloatArray
) -> dict[str, FloatArray]:
    """Range, bearing, elevation (3D) and angular width of the true relative geometry.

    ``rel_position`` is ``(..., D)`` (j minus i), ``neighbor_radius`` ``(...)``.  The
    angular width of a disc of radius r at centre distance d is ``2 asin(min(r/d, 1))``.

    >>> import numpy as np
    >>> m = true_measurements(np.array([[0.0, 2.0]]), np.array([1.0]))
    >>> [round(float(m[k][0]), 6) for k in ("range", "bearing", "width")]
    [2.0, 1.570796, 1.047198]
    """
    d = _norm(rel_position)
    out = {
        "range": d,
        "bearing": np.arctan2(rel_position[..., 1], rel_position[..., 0]),
    }
    if d.size and d.min() > 0:  # (the same values without the where-passes)
        if rel_position.shape[-1] == 3:
            out["elevation"] = np.arcsin(np.clip(rel_position[..., 2] / d, -1.0, 1.0))
        out["width"] = 2.0 * np.arcsin(np.clip(neighbor_radius / d, 0.0, 1.0))
        return out
    safe_d = np.where(d > 0, d, 1.0)
    if rel_position.shape[-1] == 3:
        out["elevation"] = np.where(
            d > 0, np.arcsin(np.clip(rel_position[..., 2] / safe_d, -1.0, 1.0)), 0.0
        )
    ratio = np.where(d > 0, np.clip(neighbor_radius / safe_d, 0.0, 1.0), 1.0)
    out["width"] = 2.0 * np.arcsin(ratio)
    return out


def _observe_reference_code(
    model: SensorModel,
    positions: FloatArray,
    velocities: FloatArray,
    radii: FloatArray,
    neighbor_idx: IntArray,
    z_v: FloatArray,
    own_p: FloatArray,
    own_v: FloatArray,
    world: IntArray,
) -> Observation:
    """:func:`observe` under the ``"reference_code"`` noise model (see :class:`SensorModel`)."""
    dim = positions.shape[-1]
    u = 0.5 * (1.0 + _erf(z_v / math.sqrt(2.0)))  # U[0, 1) from the standard normal
    offset = model.sigma_velocity * u
    if dim == 2:
        speed = np.sqrt(np.sum(own_v * own_v, axis=-1, keepdims=True))
        h = np.where(speed > 0, own_v / np.where(speed > 0, speed, 1.0), [1.0, 0.0])
        left = np.stack([-h[..., 1], h[..., 0]], axis=-1)
        offset = offset[..., :1] * h + offset[..., 1:] * left
    v_read = own_v + offset
    half = model.confidence * model.sigma_velocity
    apart = own_p.size < positions.size
    p_j, v_j, r_j = _gather_states(positions, velocities, radii, neighbor_idx, world, apart)
    mask = neighbor_idx >= 0
    rel_p = np.where(mask[..., None], p_j - own_p[..., None, :], 0.0)
    rel_v = np.where(mask[..., None], v_j - own_v[..., None, :], 0.0)
    r_j = np.where(mask, r_j, 0.0)
    return Observation(
        velocity=np.stack([v_read - half, v_read + half], axis=-1),
        rel_position=np.stack([rel_p, rel_p], axis=-1),
        rel_velocity=np.stack([rel_v, rel_v], axis=-1),
        neighbor_radius=np.stack([r_j, r_j], axis=-1),
        mask=mask,
        position_estimate=own_p.copy(),
        memory=None,
    )


def noise_layout(dim: int, max_neighbors: int) -> dict[str, slice]:
    """Where each standard normal deviate sits in a per-agent, per-step noise vector.

    Own position (D), own velocity (D), then per neighbour slot k = 0..K-1: range,
    bearing, elevation (3D only), angular width, relative velocity (D).  The layout is
    fixed, so a run's stream of numbers does not depend on how many neighbours it sees.

    >>> layout = noise_layout(2, 3)
    >>> layout["total"].stop
    19
    """
    per_slot = dim + (4 if dim == 3 else 3)
    k = max_neighbors
    off = 2 * dim
    layout = {
        "own_position": slice(0, dim),
        "own_velocity": slice(dim, 2 * dim),
        "neighbors": slice(off, off + k * per_slot),
        "total": slice(0, off + k * per_slot),
    }
    return layout


def noise_size(dim: int, max_neighbors: int) -> int:
    """Number of standard normal deviates per agent per step (see :func:`noise_layout`)."""
    return int(noise_layout(dim, max_neighbors)["total"].stop)


@dataclass
class SensorMemory:
    """What an agent remembers from the last step (model ``"differenced"``).

    ``ids`` (B, N, K): the neighbour index in each slot (-1: none); ``box`` (B, N, K, D, 2):
    its relative-position box then.
    """

    ids: IntArray
    box: FloatArray


@dataclass
class Observation:
    """One step's observations, shaped as the observation API wants them.

    ``velocity`` (B, N, D, 2), ``rel_position`` / ``rel_velocity`` (B, N, K, D, 2),
    ``neighbor_radius`` (B, N, K, 2), ``mask`` (B, N, K) and the own-position estimate
    ``position_estimate`` (B, N, D) used for the preferred velocity.
    """

    velocity: FloatArray
    rel_position: FloatArray
    rel_velocity: FloatArray
    neighbor_radius: FloatArray
    mask: BoolArray
    position_estimate: FloatArray
    memory: Optional[SensorMemory]


@functools.lru_cache(maxsize=256)
def _half_width(confidence: float, sigma: float) -> float:
    """``k sigma`` rounded up, so the reading box holds every value within k sigma."""
    return float(_iv.mul(confidence, sigma)[1])


@functools.lru_cache(maxsize=64)
def _observer_rows(bsz: int, n: int, start: int, stop: int, step: int) -> Tuple[IntArray, IntArray]:
    """The (world, agent) index arrays of the observers ``agents[start:stop:step]`` of
    every world, world-major (read-only: shared between calls)."""
    agents = np.arange(n, dtype=np.int64)[start:stop:step]
    worlds = np.repeat(np.arange(bsz, dtype=np.int64), agents.size)
    agents = np.tile(agents, bsz)
    worlds.flags.writeable = False
    agents.flags.writeable = False
    return worlds, agents


def _gather_states(
    positions: FloatArray,
    velocities: FloatArray,
    radii: FloatArray,
    idx: IntArray,
    world: IntArray,
    apart: bool,
) -> Tuple[FloatArray, FloatArray, FloatArray]:
    """Positions (..., K, D), velocities and radii (..., K) of the agents ``idx`` (..., K)
    lists in the worlds ``world`` (broadcast against ``idx``; slot -1: agent 0's, to be
    masked): one gather of the three side by side, or (``apart``, when few agents
    observe: the table would cost more than the gathers) three."""
    dim = positions.shape[-1]
    j = np.where(idx < 0, 0, idx)
    if apart:
        return positions[world, j], velocities[world, j], radii[world, j]
    seen = np.concatenate([positions, velocities, radii[..., None]], axis=-1)[world, j]
    return seen[..., :dim], seen[..., dim : 2 * dim], seen[..., 2 * dim]


def observe(
    model: SensorModel,
    positions: FloatArray,
    velocities: FloatArray,
    radii: FloatArray,
    neighbor_idx: IntArray,
    noise: FloatArray,
    *,
    dt: float,
    max_speed: FloatArray,
    memory: Optional[SensorMemory] = None,
    observers: Union[slice, Tuple[IntArray, IntArray]] = slice(None),
) -> Observation:
    """Every agent's observation of itself and of the neighbours listed in ``neighbor_idx``.

    Args:
        model: the sensing condition.
        positions, velocities: true states, (B, N, D).
        radii: true radii, (B, N) (or broadcastable).
        neighbor_idx: (B, N, K) indices of the detected neighbours, -1 padded (the
            detection range is applied by whoever built it, e.g. ``iavoid.neighbors``).
        noise: (B, N, M) standard normal deviates, M = :func:`noise_size`.
        dt: the step, for the ``"differenced"`` model.
        max_speed: (B, N) observers' top speeds (first-sighting box of ``"differenced"``).
        memory: the previous step's :class:`SensorMemory` (``"differenced"``), or None.
        observers: the observing agents: a slice of the N (default: all), or a pair of
            index arrays ``(worlds, agents)`` of P observers. ``neighbor_idx``, ``noise``,
            ``max_speed``, ``memory`` and the result are then theirs alone, with leading
            axes (B, M) for a slice of M agents, (P,) for a pair; each agent's observation
            is the same as in a call for all.

    Returns:
        The :class:`Observation`; its ``memory`` is to be passed to the next call.
    """
    bsz, n, dim = positions.shape
    if isinstance(observers, tuple):
        worlds, agents = (np.asarray(x, dtype=np.int64) for x in observers)
        own_p, own_v = positions[worlds, agents], velocities[worlds, agents]
        world = worlds[:, None]
    else:
        own_p, own_v = positions[:, observers], velocities[:, observers]
        world = np.arange(bsz)[:, None, None]
    lead = own_p.shape[:-1]
    k = neighbor_idx.shape[-1]
    layout = noise_layout(dim, k)
    if noise.shape != lead + (layout["total"].stop,):
        raise ValueError(
            f"noise must have shape {lead + (layout['total'].stop,)}, got {noise.shape}"
        )
    conf = model.confidence
    radii = np.broadcast_to(np.asarray(radii, dtype=np.float64), (bsz, n))
    max_speed = np.broadcast_to(np.asarray(max_speed, dtype=np.float64), lead)
    mask = neighbor_idx >= 0
    if model.noise_model == "reference_code":
        z_own = noise[..., layout["own_velocity"]]
        return _observe_reference_code(
            model, positions, velocities, radii, neighbor_idx, z_own, own_p, own_v, world
        )

    if model.velocity_model == "measured":
        return _observe_native(
            model, positions, velocities, radii, neighbor_idx, noise, observers, lead, mask
        )

    # The "differenced" model: position and radius boxes here, velocity boxes from
    # the previous step's position boxes.  Own state.
    z_p = noise[..., layout["own_position"]]
    z_v = noise[..., layout["own_velocity"]]
    position_estimate = own_p + model.sigma_position * z_p
    v_read = own_v + model.sigma_velocity * z_v
    velocity = reading_box(v_read, _half_width(conf, model.sigma_velocity))

    # Neighbours: the boxes of the occupied slots alone when many are empty (each
    # slot's box is computed by the same element-wise operations either way).
    per_slot = dim + (4 if dim == 3 else 3)
    z_n = noise[..., layout["neighbors"]].reshape(lead + (k, per_slot))
    occupied = int(np.count_nonzero(mask))
    compact = occupied < _COMPACT_BELOW * mask.size
    if compact:
        flat = np.flatnonzero(mask)
        row = flat // k  # the observer of each occupied slot
        j = neighbor_idx.reshape(-1)[flat]
        w = np.broadcast_to(world, lead + (1,)).reshape(-1)[row]
        o_p = own_p.reshape(-1, dim)[row]
        boxes = _neighbour_boxes(
            model, positions[w, j] - o_p, radii[w, j], z_n.reshape(-1, per_slot)[flat]
        )
        rel_position = _scatter(boxes[0], flat, lead + (k, dim, 2))
        neighbor_radius = _scatter(boxes[1], flat, lead + (k, 2))
    else:
        apart = own_p.size < positions.size
        p_j, _, r_j = _gather_states(positions, velocities, radii, neighbor_idx, world, apart)
        rel_position, neighbor_radius = _neighbour_boxes(model, p_j - own_p[..., None, :], r_j, z_n)

    rel_velocity = _differenced(rel_position, neighbor_idx, memory, dt, max_speed)
    new_memory = SensorMemory(ids=neighbor_idx.copy(), box=rel_position.copy())
    if occupied < mask.size:
        rel_velocity = np.where(mask[..., None, None], rel_velocity, 0.0)

    # Empty slots: zero (degenerate) boxes, never NaN (scattered boxes already are).
    if occupied < mask.size and not compact:
        rel_position = np.where(mask[..., None, None], rel_position, 0.0)
        neighbor_radius = np.where(mask[..., None], neighbor_radius, 0.0)
    return Observation(
        velocity=velocity,
        rel_position=rel_position,
        rel_velocity=rel_velocity,
        neighbor_radius=neighbor_radius,
        mask=mask,
        position_estimate=position_estimate,
        memory=new_memory,
    )


def _observe_native(
    model: SensorModel,
    positions: FloatArray,
    velocities: FloatArray,
    radii: FloatArray,
    neighbor_idx: IntArray,
    noise: FloatArray,
    observers: Union[slice, Tuple[IntArray, IntArray]],
    lead: Tuple[int, ...],
    mask: BoolArray,
) -> Observation:
    """:func:`observe` under measured relative velocities (the Gaussian noise model) in
    one native call: every box by the operations of :func:`reading_box`,
    :func:`position_box`, :func:`radius_box` and :func:`true_measurements` on the same
    deviates, in the same order (the same bits)."""
    bsz, n, dim = positions.shape
    if isinstance(observers, tuple):
        worlds, agents = (np.asarray(x, dtype=np.int64).reshape(-1) for x in observers)
    else:
        worlds, agents = _observer_rows(bsz, n, *observers.indices(n))
    k = neighbor_idx.shape[-1]
    conf = model.confidence
    velocity, estimate, rel_position, rel_velocity, radius = _observe_boxes(
        positions,
        velocities,
        radii if radii.flags.c_contiguous else np.ascontiguousarray(radii),
        np.ascontiguousarray(worlds),
        np.ascontiguousarray(agents),
        np.ascontiguousarray(neighbor_idx, dtype=np.int64).reshape(-1, k),
        noise.reshape(worlds.size, -1),
        (model.sigma_position, model.sigma_velocity, model.sigma_range, model.sigma_angle),
        (
            _half_width(conf, model.sigma_velocity),
            _half_width(conf, model.sigma_range),
            _half_width(conf, model.sigma_angle),
        ),
    )
    return Observation(
        velocity=velocity.reshape(lead + (dim, 2)),
        rel_position=rel_position.reshape(lead + (k, dim, 2)),
        rel_velocity=rel_velocity.reshape(lead + (k, dim, 2)),
        neighbor_radius=radius.reshape(lead + (k, 2)),
        mask=mask,
        position_estimate=estimate.reshape(lead + (dim,)),
        memory=None,
    )


#: Below this fraction of occupied neighbour slots, :func:`observe` computes the boxes
#: of the occupied slots alone (a gather and a scatter instead of the empty slots' work).
_COMPACT_BELOW = 0.6


def _scatter(values: FloatArray, flat: IntArray, shape: Tuple[int, ...]) -> FloatArray:
    """Zeros of ``shape`` with ``values`` (M, ...) at the flat slot indices ``flat`` (M,)."""
    out = np.zeros(shape)
    out.reshape((-1,) + values.shape[1:])[flat] = values
    return out


def _neighbour_boxes(
    model: SensorModel,
    rel_p: FloatArray,
    r_j: FloatArray,
    z_n: FloatArray,
) -> Tuple[FloatArray, FloatArray]:
    """The relative-position (..., D, 2) and radius (..., 2) boxes of neighbour slots
    from their true relative positions (..., D) and radii (...) and their deviates
    (..., per-slot layout of :func:`noise_layout`).  (Measured relative velocities:
    ``observe`` builds these boxes and those natively, by the same operations.)"""
    dim = rel_p.shape[-1]
    conf = model.confidence
    z_range, z_bearing = z_n[..., 0], z_n[..., 1]
    if dim == 3:
        z_elev, z_width = z_n[..., 2], z_n[..., 3]
    else:
        z_elev, z_width = None, z_n[..., 2]
    if model.sigma_range == 0.0 and model.sigma_angle == 0.0:
        # Nothing uncertain about position and size: the truth, exactly.
        rel_position = np.stack([rel_p, rel_p], axis=-1)
        neighbor_radius = np.stack([r_j, r_j], axis=-1)
    else:
        m = true_measurements(rel_p, r_j)
        d = reading_box(
            m["range"] + model.sigma_range * z_range, _half_width(conf, model.sigma_range)
        )
        np.maximum(d, 0.0, out=d)  # a range is >= 0
        a_half = _half_width(conf, model.sigma_angle)
        psi = reading_box(m["bearing"] + model.sigma_angle * z_bearing, a_half)
        theta = None
        if dim == 3:
            assert z_elev is not None
            theta = reading_box(m["elevation"] + model.sigma_angle * z_elev, a_half)
        rel_position = position_box(d, psi, theta)
        alpha = reading_box(m["width"] + model.sigma_angle * z_width, a_half)
        neighbor_radius = radius_box(d, alpha)
    return rel_position, neighbor_radius


def _differenced(
    box: FloatArray,
    ids: IntArray,
    memory: Optional[SensorMemory],
    dt: float,
    max_speed: FloatArray,
) -> FloatArray:
    """``([p]_k - [p]_{k-1}) / dt`` per neighbour, the feasible box on first sighting."""
    bound = 2.0 * max_speed[..., None, None]  # (..., 1, 1)
    feasible = np.stack(np.broadcast_arrays(-bound, bound), axis=-1)  # (B, N, 1, 1, 2)
    feasible = np.broadcast_to(feasible, box.shape)
    if memory is None:
        return np.array(feasible)
    # Match each current slot to the slot of the same neighbour last step (K x K).
    same = (ids[..., :, None] == memory.ids[..., None, :]) & (ids[..., :, None] >= 0)
    seen = same.any(axis=-1)
    prev_slot = np.argmax(same, axis=-1)  # (B, N, K)
    prev = np.take_along_axis(memory.box, prev_slot[..., None, None], axis=-3)
    diff = _iv.div(_iv.sub(box, prev), dt)
    return np.where(seen[..., None, None], diff, feasible)
