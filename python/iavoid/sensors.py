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
  evaluated in interval arithmetic with enclosures of cos/sin over the angle interval
  and every bound widened outward by a few ulps, so the box is a rigorous enclosure of
  every position consistent with the measurement intervals;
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
>>> lo, hi = interval_cos(np.array([-0.1]), np.array([0.2]))
>>> bool(hi[0] == 1.0), bool(lo[0] <= np.cos(0.2))
(True, True)
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass
from typing import Literal, Optional, Tuple

import numpy as np
from numpy.typing import NDArray

from iavoid._native import InvalidArgumentError

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

VelocityModel = Literal["measured", "differenced"]
VELOCITY_MODELS: Tuple[str, ...] = ("measured", "differenced")
#: Noise models of :class:`SensorModel` (``"reference_code"``: the thesis's code's).
NOISE_MODELS: Tuple[str, ...] = ("gaussian", "reference_code")

_EPS = np.finfo(np.float64).eps
_TINY = np.finfo(np.float64).smallest_subnormal
_erf = np.vectorize(math.erf, otypes=[np.float64])

#: Outward widening of computed bounds, in units of relative machine epsilon.
#: numpy's cos/sin/products are within 1 ulp of the exact result on the float inputs.
WIDEN_ULPS = 4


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
# Interval helpers (vectorised over any shape; bounds are separate arrays lo, hi).


def widen(lo: FloatArray, hi: FloatArray, ulps: int = WIDEN_ULPS) -> Tuple[FloatArray, FloatArray]:
    """Move ``lo`` down and ``hi`` up by ``ulps`` relative epsilons (plus one subnormal).

    >>> import numpy as np
    >>> lo, hi = widen(np.array([1.0]), np.array([1.0]))
    >>> bool(lo[0] < 1.0 < hi[0])
    True
    """
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    return (
        lo - (np.abs(lo) * (ulps * _EPS) + _TINY),
        hi + (np.abs(hi) * (ulps * _EPS) + _TINY),
    )


def _contains_point(lo: FloatArray, hi: FloatArray, phase: float) -> BoolArray:
    """Whether [lo, hi] contains ``phase + 2 pi m`` for some integer m."""
    two_pi = 2.0 * np.pi
    m = np.ceil((lo - phase) / two_pi)
    return np.asarray(phase + two_pi * m <= hi)


def interval_cos(lo: FloatArray, hi: FloatArray) -> Tuple[FloatArray, FloatArray]:
    """An enclosure of ``{cos x : lo <= x <= hi}``.

    Extremes inside the interval (x = 2 pi m gives 1, x = pi + 2 pi m gives -1) are found
    by locating the nearest multiple; endpoint values are widened outward.  Intervals
    of width >= 2 pi give [-1, 1].

    >>> import numpy as np
    >>> lo, hi = interval_cos(np.array([3.0]), np.array([3.3]))
    >>> float(lo[0])
    -1.0
    """
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    c_lo, c_hi = np.cos(lo), np.cos(hi)
    out_lo, out_hi = widen(np.minimum(c_lo, c_hi), np.maximum(c_lo, c_hi))
    # The test of containment is itself rounded: treat "almost contains" as contains
    # (sloppy toward the wider, safe answer) by testing a slightly widened interval.
    wlo, whi = widen(lo, hi)
    out_hi = np.where(_contains_point(wlo, whi, 0.0), 1.0, out_hi)
    out_lo = np.where(_contains_point(wlo, whi, np.pi), -1.0, out_lo)
    full = (hi - lo) >= 2.0 * np.pi
    out_lo = np.where(full, -1.0, out_lo)
    out_hi = np.where(full, 1.0, out_hi)
    return np.clip(out_lo, -1.0, 1.0), np.clip(out_hi, -1.0, 1.0)


def interval_sin(lo: FloatArray, hi: FloatArray) -> Tuple[FloatArray, FloatArray]:
    """An enclosure of ``{sin x : lo <= x <= hi}`` (same method as :func:`interval_cos`).

    >>> import numpy as np
    >>> lo, hi = interval_sin(np.array([1.5]), np.array([1.7]))
    >>> float(hi[0])
    1.0
    """
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    s_lo, s_hi = np.sin(lo), np.sin(hi)
    out_lo, out_hi = widen(np.minimum(s_lo, s_hi), np.maximum(s_lo, s_hi))
    wlo, whi = widen(lo, hi)
    out_hi = np.where(_contains_point(wlo, whi, 0.5 * np.pi), 1.0, out_hi)
    out_lo = np.where(_contains_point(wlo, whi, -0.5 * np.pi), -1.0, out_lo)
    full = (hi - lo) >= 2.0 * np.pi
    out_lo = np.where(full, -1.0, out_lo)
    out_hi = np.where(full, 1.0, out_hi)
    return np.clip(out_lo, -1.0, 1.0), np.clip(out_hi, -1.0, 1.0)


def interval_mul(
    alo: FloatArray, ahi: FloatArray, blo: FloatArray, bhi: FloatArray
) -> Tuple[FloatArray, FloatArray]:
    """An enclosure of ``[a] * [b]`` (min/max of the endpoint products, widened).

    >>> import numpy as np
    >>> lo, hi = interval_mul(np.array([-1.0]), np.array([2.0]), np.array([3.0]), np.array([4.0]))
    >>> bool(lo[0] <= -4.0 and hi[0] >= 8.0)
    True
    """
    p1, p2, p3, p4 = alo * blo, alo * bhi, ahi * blo, ahi * bhi
    lo = np.minimum(np.minimum(p1, p2), np.minimum(p3, p4))
    hi = np.maximum(np.maximum(p1, p2), np.maximum(p3, p4))
    return widen(lo, hi)


def _scale_nonneg(
    d_lo: FloatArray, d_hi: FloatArray, c_lo: FloatArray, c_hi: FloatArray
) -> Tuple[FloatArray, FloatArray]:
    """``[d] * [c]`` for ``0 <= d_lo <= d_hi`` (two products instead of four), widened."""
    lo = np.where(c_lo >= 0.0, d_lo, d_hi) * c_lo
    hi = np.where(c_hi >= 0.0, d_hi, d_lo) * c_hi
    return widen(lo, hi)


# ---------------------------------------------------------------------------------------
# Measurements to boxes.


def spherical_box(
    d_lo: FloatArray,
    d_hi: FloatArray,
    psi_lo: FloatArray,
    psi_hi: FloatArray,
    theta_lo: Optional[FloatArray] = None,
    theta_hi: Optional[FloatArray] = None,
) -> FloatArray:
    """Cartesian box of eq. 6.7 (2D, no elevation) or eq. 7.1 (3D); shape ``(..., D, 2)``.

    Requires ``0 <= d_lo <= d_hi``.  Every point ``d (cos psi cos theta, sin psi cos theta,
    sin theta)`` with d, psi, theta in their intervals lies in the returned box.

    >>> import numpy as np
    >>> box = spherical_box(np.array([9.0]), np.array([11.0]), np.array([0.0]), np.array([0.0]))
    >>> box.shape
    (1, 2, 2)
    >>> bool(box[0, 0, 0] <= 9.0 and box[0, 0, 1] >= 11.0)
    True
    """
    c_lo, c_hi = interval_cos(psi_lo, psi_hi)
    s_lo, s_hi = interval_sin(psi_lo, psi_hi)
    if theta_lo is None or theta_hi is None:
        comps = [_scale_nonneg(d_lo, d_hi, c_lo, c_hi), _scale_nonneg(d_lo, d_hi, s_lo, s_hi)]
    else:
        ct_lo, ct_hi = interval_cos(theta_lo, theta_hi)
        st_lo, st_hi = interval_sin(theta_lo, theta_hi)
        # cos(theta) >= 0 on the elevation range [-pi/2, pi/2]; interval_mul stays
        # correct should a noisy elevation leave it.
        cx = interval_mul(c_lo, c_hi, ct_lo, ct_hi)
        cy = interval_mul(s_lo, s_hi, ct_lo, ct_hi)
        comps = [
            _scale_nonneg(d_lo, d_hi, cx[0], cx[1]),
            _scale_nonneg(d_lo, d_hi, cy[0], cy[1]),
            _scale_nonneg(d_lo, d_hi, st_lo, st_hi),
        ]
    out = np.empty(d_lo.shape + (len(comps), 2))
    for i, (lo, hi) in enumerate(comps):
        out[..., i, 0] = lo
        out[..., i, 1] = hi
    return out


#: Absolute slack (rad-free, on values in [-1, 1]) of the angle-addition bounds below.
_ARC_SLACK = 4e-15


def arc_cos_sin(
    lo: FloatArray, width: float
) -> Tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Enclosures of cos and sin over the arcs ``[lo, lo + width]``, one width for all.

    The fast path of the sensor model (every bearing box has the same width 2 k sigma_c):
    two transcendental calls per arc instead of four, the far end by the angle-addition
    formula (error below 1e-15, covered by an absolute slack), and the interior extremes
    found from the signs at the ends (valid for ``width <= pi / 2``; wider arcs use
    :func:`interval_cos` / :func:`interval_sin`).  Returns ``(cos_lo, cos_hi, sin_lo, sin_hi)``.

    >>> import numpy as np
    >>> c_lo, c_hi, s_lo, s_hi = arc_cos_sin(np.array([-0.1]), 0.2)
    >>> float(c_hi[0]), bool(s_lo[0] <= np.sin(-0.1) and s_hi[0] >= np.sin(0.1))
    (1.0, True)
    """
    lo = np.asarray(lo, dtype=np.float64)
    w = float(width)
    if not 0.0 <= w <= 0.5 * np.pi:
        c = interval_cos(lo, lo + w)
        s = interval_sin(lo, lo + w)
        return c[0], c[1], s[0], s[1]
    c0, s0 = np.cos(lo), np.sin(lo)
    if w == 0.0:
        c1, s1 = c0, s0
    else:
        cw, sw = np.cos(w), np.sin(w)
        c1 = c0 * cw - s0 * sw
        s1 = s0 * cw + c0 * sw
    d = _ARC_SLACK
    c_lo, c_hi = widen(np.minimum(c0, c1) - d, np.maximum(c0, c1) + d)
    s_lo, s_hi = widen(np.minimum(s0, s1) - d, np.maximum(s0, s1) + d)
    # Interior extremes (an over-eager test only widens, never loses the enclosure).
    cos_max = (s0 <= d) & (s1 >= -d) & ((c0 >= -d) | (c1 >= -d))
    cos_min = (s0 >= -d) & (s1 <= d) & ((c0 <= d) | (c1 <= d))
    sin_max = (c0 >= -d) & (c1 <= d) & ((s0 >= -d) | (s1 >= -d))
    sin_min = (c0 <= d) & (c1 >= -d) & ((s0 <= d) | (s1 <= d))
    c_hi = np.where(cos_max, 1.0, np.minimum(c_hi, 1.0))
    c_lo = np.where(cos_min, -1.0, np.maximum(c_lo, -1.0))
    s_hi = np.where(sin_max, 1.0, np.minimum(s_hi, 1.0))
    s_lo = np.where(sin_min, -1.0, np.maximum(s_lo, -1.0))
    return c_lo, c_hi, s_lo, s_hi


def polar_box(
    d_lo: FloatArray,
    d_hi: FloatArray,
    psi_lo: FloatArray,
    width: float,
    theta_lo: Optional[FloatArray] = None,
) -> FloatArray:
    """:func:`spherical_box` for angle boxes of one common ``width`` (the sensor's case):
    bearing ``[psi_lo, psi_lo + width]`` and, in 3D, elevation ``[theta_lo, theta_lo + width]``.

    >>> import numpy as np
    >>> b = polar_box(np.array([10.0]), np.array([10.0]), np.array([0.0]), 0.0)
    >>> bool(b[0, 0, 0] <= 10.0 <= b[0, 0, 1] and b[0, 1, 0] <= 0.0 <= b[0, 1, 1])
    True
    """
    c_lo, c_hi, s_lo, s_hi = arc_cos_sin(psi_lo, width)
    if theta_lo is None:
        comps = [_scale_nonneg(d_lo, d_hi, c_lo, c_hi), _scale_nonneg(d_lo, d_hi, s_lo, s_hi)]
    else:
        ct_lo, ct_hi, st_lo, st_hi = arc_cos_sin(theta_lo, width)
        cx = interval_mul(c_lo, c_hi, ct_lo, ct_hi)
        cy = interval_mul(s_lo, s_hi, ct_lo, ct_hi)
        comps = [
            _scale_nonneg(d_lo, d_hi, cx[0], cx[1]),
            _scale_nonneg(d_lo, d_hi, cy[0], cy[1]),
            _scale_nonneg(d_lo, d_hi, st_lo, st_hi),
        ]
    out = np.empty(np.shape(d_lo) + (len(comps), 2))
    for i, (lo, hi) in enumerate(comps):
        out[..., i, 0] = lo
        out[..., i, 1] = hi
    return out


def radius_box(
    d_lo: FloatArray, d_hi: FloatArray, a_lo: FloatArray, a_hi: FloatArray
) -> FloatArray:
    """``[r] = [d] sin(1/2 [alpha])`` for a centre range d; shape ``(..., 2)``.

    ``[alpha]`` is clipped to [0, pi] (an angular width), where sin(alpha/2) increases.

    >>> import numpy as np
    >>> r = radius_box(np.array([10.0]), np.array([10.0]), np.array([0.1]), np.array([0.1]))
    >>> bool(abs(r[0, 0] - 10.0 * np.sin(0.05)) < 1e-12)
    True
    """
    a_lo = np.clip(a_lo, 0.0, np.pi)
    a_hi = np.clip(a_hi, 0.0, np.pi)
    s_lo, s_hi = widen(np.sin(0.5 * a_lo), np.sin(0.5 * a_hi))
    s_lo = np.maximum(s_lo, 0.0)
    lo, hi = _scale_nonneg(d_lo, d_hi, s_lo, np.minimum(s_hi, 1.0))
    return np.stack([np.maximum(lo, 0.0), hi], axis=-1)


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
    d = np.sqrt(np.sum(rel_position * rel_position, axis=-1))
    out = {
        "range": d,
        "bearing": np.arctan2(rel_position[..., 1], rel_position[..., 0]),
    }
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
) -> Observation:
    """:func:`observe` under the ``"reference_code"`` noise model (see :class:`SensorModel`)."""
    dim = positions.shape[-1]
    u = 0.5 * (1.0 + _erf(z_v / math.sqrt(2.0)))  # U[0, 1) from the standard normal
    offset = model.sigma_velocity * u
    if dim == 2:
        speed = np.sqrt(np.sum(velocities * velocities, axis=-1, keepdims=True))
        h = np.where(speed > 0, velocities / np.where(speed > 0, speed, 1.0), [1.0, 0.0])
        left = np.stack([-h[..., 1], h[..., 0]], axis=-1)
        offset = offset[..., :1] * h + offset[..., 1:] * left
    v_read = velocities + offset
    half = model.confidence * model.sigma_velocity
    own = np.concatenate([positions, velocities, radii[..., None]], axis=-1)
    seen = _gather(own, neighbor_idx)
    mask = neighbor_idx >= 0
    rel_p = np.where(mask[..., None], seen[..., :dim] - positions[:, :, None, :], 0.0)
    rel_v = np.where(mask[..., None], seen[..., dim : 2 * dim] - velocities[:, :, None, :], 0.0)
    r_j = np.where(mask, seen[..., 2 * dim], 0.0)
    return Observation(
        velocity=np.stack([v_read - half, v_read + half], axis=-1),
        rel_position=np.stack([rel_p, rel_p], axis=-1),
        rel_velocity=np.stack([rel_v, rel_v], axis=-1),
        neighbor_radius=np.stack([r_j, r_j], axis=-1),
        mask=mask,
        position_estimate=positions.copy(),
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


def _gather(values: FloatArray, idx: IntArray) -> FloatArray:
    """values (B, N, ...) gathered at neighbour indices idx (B, N, K) -> (B, N, K, ...)."""
    b = np.arange(values.shape[0])[:, None, None]
    return values[b, np.where(idx < 0, 0, idx)]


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

    Returns:
        The :class:`Observation`; its ``memory`` is to be passed to the next call.
    """
    bsz, n, dim = positions.shape
    k = neighbor_idx.shape[2]
    layout = noise_layout(dim, k)
    if noise.shape != (bsz, n, layout["total"].stop):
        raise ValueError(
            f"noise must have shape {(bsz, n, layout['total'].stop)}, got {noise.shape}"
        )
    conf = model.confidence
    radii = np.broadcast_to(np.asarray(radii, dtype=np.float64), (bsz, n))
    max_speed = np.broadcast_to(np.asarray(max_speed, dtype=np.float64), (bsz, n))
    mask = neighbor_idx >= 0
    if model.noise_model == "reference_code":
        return _observe_reference_code(
            model, positions, velocities, radii, neighbor_idx, noise[..., layout["own_velocity"]]
        )

    # Own state.
    z_p = noise[..., layout["own_position"]]
    z_v = noise[..., layout["own_velocity"]]
    position_estimate = positions + model.sigma_position * z_p
    v_read = velocities + model.sigma_velocity * z_v
    half = conf * model.sigma_velocity
    velocity = np.stack([v_read - half, v_read + half], axis=-1)

    # Neighbours: true relative geometry.
    own = np.concatenate([positions, velocities, radii[..., None]], axis=-1)
    seen = _gather(own, neighbor_idx)
    rel_p = seen[..., :dim] - positions[:, :, None, :]
    rel_v = seen[..., dim : 2 * dim] - velocities[:, :, None, :]
    r_j = seen[..., 2 * dim]
    per_slot = dim + (4 if dim == 3 else 3)
    z_n = noise[..., layout["neighbors"]].reshape(bsz, n, k, per_slot)
    z_range, z_bearing = z_n[..., 0], z_n[..., 1]
    if dim == 3:
        z_elev, z_width, z_vel = z_n[..., 2], z_n[..., 3], z_n[..., 4:]
    else:
        z_elev, z_width, z_vel = None, z_n[..., 2], z_n[..., 3:]

    if model.sigma_range == 0.0 and model.sigma_angle == 0.0:
        # Nothing uncertain about position and size: the truth, exactly.
        rel_position = np.stack([rel_p, rel_p], axis=-1)
        neighbor_radius = np.stack([r_j, r_j], axis=-1)
    else:
        m = true_measurements(rel_p, r_j)
        d = m["range"] + model.sigma_range * z_range
        d_half = conf * model.sigma_range
        d_lo = np.maximum(d - d_half, 0.0)
        d_hi = np.maximum(d + d_half, 0.0)
        a_half = conf * model.sigma_angle
        psi = m["bearing"] + model.sigma_angle * z_bearing
        if dim == 3:
            assert z_elev is not None
            theta = m["elevation"] + model.sigma_angle * z_elev
            rel_position = polar_box(d_lo, d_hi, psi - a_half, 2.0 * a_half, theta - a_half)
        else:
            rel_position = polar_box(d_lo, d_hi, psi - a_half, 2.0 * a_half)
        alpha = m["width"] + model.sigma_angle * z_width
        neighbor_radius = radius_box(d_lo, d_hi, alpha - a_half, alpha + a_half)

    new_memory: Optional[SensorMemory] = None
    if model.velocity_model == "measured":
        v_half = conf * model.sigma_velocity
        v_read_rel = rel_v + model.sigma_velocity * z_vel
        rel_velocity = np.stack([v_read_rel - v_half, v_read_rel + v_half], axis=-1)
    else:
        rel_velocity = _differenced(rel_position, neighbor_idx, memory, dt, max_speed)
        new_memory = SensorMemory(ids=neighbor_idx.copy(), box=rel_position.copy())

    # Empty slots: zero (degenerate) boxes, never NaN.
    m5 = mask[..., None, None]
    rel_position = np.where(m5, rel_position, 0.0)
    rel_velocity = np.where(m5, rel_velocity, 0.0)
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


def _differenced(
    box: FloatArray,
    ids: IntArray,
    memory: Optional[SensorMemory],
    dt: float,
    max_speed: FloatArray,
) -> FloatArray:
    """``([p]_k - [p]_{k-1}) / dt`` per neighbour, the feasible box on first sighting."""
    bound = 2.0 * max_speed[:, :, None, None]  # (B, N, 1, 1)
    feasible = np.stack(np.broadcast_arrays(-bound, bound), axis=-1)  # (B, N, 1, 1, 2)
    feasible = np.broadcast_to(feasible, box.shape)
    if memory is None:
        return np.array(feasible)
    # Match each current slot to the slot of the same neighbour last step (K x K).
    same = (ids[:, :, :, None] == memory.ids[:, :, None, :]) & (ids[:, :, :, None] >= 0)
    seen = same.any(axis=-1)
    prev_slot = np.argmax(same, axis=-1)  # (B, N, K)
    prev = np.take_along_axis(memory.box, prev_slot[..., None, None], axis=2)
    lo = (box[..., 0] - prev[..., 1]) / dt
    hi = (box[..., 1] - prev[..., 0]) / dt
    lo, hi = widen(lo, hi)
    diff = np.stack([lo, hi], axis=-1)
    return np.where(seen[..., None, None], diff, feasible)
