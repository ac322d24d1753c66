//! Interval vectors (boxes) [`IVec<D>`]: `dot norm norm_sqr normalize cross
//! det hull intersection mid from_point contains is_empty`.
//!
//! A box is the Cartesian product of its components; a box with an empty
//! component is the empty set, and the set-valued functions here return it
//! with every component empty.

use crate::rounding::{
    add_down, add_up, div_down, div_up, mul_down, mul_up, pred_if, prod_err, quot_dir, sel,
    sqrt_down, sqrt_res, sqrt_up, succ_if, two_sum_err_small, HAS_FMA, PHI,
};
use crate::{IVec, Interval};
use nalgebra::SVector;

/// The point box `[p, p]` (components empty where `p` is NaN or ±inf).
///
/// ```
/// use iavoid_interval::{from_point, Interval};
/// let v = from_point(&nalgebra::Vector2::new(1.0, 2.0));
/// assert_eq!(v[1], Interval::point(2.0));
/// ```
pub fn from_point<const D: usize>(p: &SVector<f64, D>) -> IVec<D> {
    p.map(Interval::point)
}

/// Whether the box is empty (some component is empty).
///
/// ```
/// use iavoid_interval::{is_empty, IVec, Interval};
/// assert!(is_empty(&IVec::<2>::new(Interval::point(1.0), Interval::EMPTY)));
/// ```
pub fn is_empty<const D: usize>(v: &IVec<D>) -> bool {
    v.iter().any(|x| x.is_empty())
}

/// The all-empty box.
fn empty_box<const D: usize>() -> IVec<D> {
    IVec::<D>::from_element(Interval::EMPTY)
}

/// Whether the point `p` is in the box.
///
/// ```
/// use iavoid_interval::{contains, IVec, Interval};
/// let b = IVec::<2>::new(Interval::new(0.0, 1.0).unwrap(), Interval::new(0.0, 1.0).unwrap());
/// assert!(contains(&b, &nalgebra::Vector2::new(0.5, 1.0)));
/// assert!(!contains(&b, &nalgebra::Vector2::new(0.5, 1.5)));
/// ```
pub fn contains<const D: usize>(v: &IVec<D>, p: &SVector<f64, D>) -> bool {
    v.iter().zip(p.iter()).all(|(x, &c)| x.contains(c))
}

/// The componentwise midpoint ([`Interval::mid`]; NaN components for an
/// empty box).
///
/// ```
/// use iavoid_interval::{mid, IVec, Interval};
/// let b = IVec::<2>::new(Interval::new(0.0, 1.0).unwrap(), Interval::point(2.0));
/// assert_eq!(mid(&b), nalgebra::Vector2::new(0.5, 2.0));
/// ```
pub fn mid<const D: usize>(v: &IVec<D>) -> SVector<f64, D> {
    v.map(Interval::mid)
}

/// The smallest box containing both boxes.
///
/// ```
/// use iavoid_interval::{hull, IVec, Interval};
/// let a = IVec::<2>::new(Interval::point(0.0), Interval::point(1.0));
/// let b = IVec::<2>::new(Interval::point(2.0), Interval::point(-1.0));
/// let h = hull(&a, &b);
/// assert_eq!(h[0], Interval::new(0.0, 2.0).unwrap());
/// assert_eq!(h[1], Interval::new(-1.0, 1.0).unwrap());
/// ```
pub fn hull<const D: usize>(a: &IVec<D>, b: &IVec<D>) -> IVec<D> {
    if is_empty(a) {
        return *b;
    }
    if is_empty(b) {
        return *a;
    }
    a.zip_map(b, Interval::hull)
}

/// The intersection of two boxes (the all-empty box when they are disjoint
/// in any component).
///
/// ```
/// use iavoid_interval::{intersection, is_empty, IVec, Interval};
/// let i = |a, b| Interval::new(a, b).unwrap();
/// let a = IVec::<2>::new(i(0.0, 2.0), i(0.0, 2.0));
/// let b = IVec::<2>::new(i(1.0, 3.0), i(1.0, 3.0));
/// assert_eq!(intersection(&a, &b)[0], i(1.0, 2.0));
/// let c = IVec::<2>::new(i(5.0, 6.0), i(0.0, 1.0));
/// assert!(is_empty(&intersection(&a, &c)));
/// ```
pub fn intersection<const D: usize>(a: &IVec<D>, b: &IVec<D>) -> IVec<D> {
    let r = a.zip_map(b, Interval::intersection);
    if is_empty(&r) {
        empty_box()
    } else {
        r
    }
}

/// The dot product `Σ aₖ·bₖ`, each operation rounded outward.
///
/// ```
/// use iavoid_interval::{dot, IVec, Interval};
/// let a = IVec::<2>::new(Interval::point(1.0), Interval::point(2.0));
/// let b = IVec::<2>::new(Interval::point(3.0), Interval::new(-1.0, 1.0).unwrap());
/// assert_eq!(dot(&a, &b), Interval::new(1.0, 5.0).unwrap());
/// ```
pub fn dot<const D: usize>(a: &IVec<D>, b: &IVec<D>) -> Interval {
    let mut terms = a.iter().zip(b.iter()).map(|(x, y)| *x * *y);
    // Start from the first term: no `0 + …` step.
    let first = terms.next().unwrap_or(Interval::ZERO);
    terms.fold(first, |acc, t| acc + t)
}

/// `Σ vₖ²` with the tight square of each component (exact range of the sum
/// of squares, rounded outward: components are independent).
///
/// ```
/// use iavoid_interval::{norm_sqr, IVec, Interval};
/// let v = IVec::<2>::new(Interval::new(-1.0, 2.0).unwrap(), Interval::point(1.0));
/// assert_eq!(norm_sqr(&v), Interval::new(1.0, 5.0).unwrap());
/// ```
pub fn norm_sqr<const D: usize>(v: &IVec<D>) -> Interval {
    let mut terms = v.iter().map(|x| x.sqr());
    let first = terms.next().unwrap_or(Interval::ZERO);
    terms.fold(first, |acc, t| acc + t)
}

/// `[‖a‖², ‖a‖, ‖b‖², ‖b‖]`: [`norm_sqr`] and [`norm`] of two boxes at
/// once, the same intervals bit for bit; in 2D and 3D on AVX + FMA targets
/// as four-lane vector code (squares, sums and roots of both boxes
/// together).
///
/// ```
/// use iavoid_interval::{norm, norm_pair, norm_sqr, IVec, Interval};
/// let a = IVec::<2>::new(Interval::new(-3.0, 3.0).unwrap(), Interval::point(4.0));
/// let b = IVec::<2>::new(Interval::new(1.0, 2.0).unwrap(), Interval::new(-1.0, 0.5).unwrap());
/// let [aa, na, bb, nb] = norm_pair(&a, &b);
/// assert_eq!(na, Interval::new(4.0, 5.0).unwrap());
/// assert_eq!((aa, bb, nb), (norm_sqr(&a), norm_sqr(&b), norm(&b)));
/// ```
pub fn norm_pair<const D: usize>(a: &IVec<D>, b: &IVec<D>) -> [Interval; 4] {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx", target_feature = "fma"))]
    if D == 2 || D == 3 {
        let flat = |v: &IVec<D>| -> [f64; 6] {
            std::array::from_fn(|i| {
                let x = v.get(i / 2).copied().unwrap_or(Interval::ZERO);
                if i % 2 == 0 {
                    x.inf()
                } else {
                    x.sup()
                }
            })
        };
        let r = if D == 2 {
            crate::unit_avx::norms_avx::<2>(flat(a), flat(b))
        } else {
            crate::unit_avx::norms_avx::<3>(flat(a), flat(b))
        };
        if let Some(r) = r {
            return [
                Interval::raw(r[0], r[1]),
                Interval::raw(r[4], r[5]),
                Interval::raw(r[2], r[3]),
                Interval::raw(r[6], r[7]),
            ];
        }
    }
    let (aa, bb) = (norm_sqr(a), norm_sqr(b));
    [aa, aa.sqrt(), bb, bb.sqrt()]
}

/// The Euclidean norm `√(Σ vₖ²)`: the range of `‖v‖` over the box, rounded
/// outward.
///
/// ```
/// use iavoid_interval::{norm, IVec, Interval};
/// let v = IVec::<2>::new(Interval::new(-3.0, 3.0).unwrap(), Interval::point(4.0));
/// assert_eq!(norm(&v), Interval::new(4.0, 5.0).unwrap());
/// ```
pub fn norm<const D: usize>(v: &IVec<D>) -> Interval {
    norm_sqr(v).sqrt()
}

/// The 2D determinant (z of the cross product) `a.x·b.y − a.y·b.x`.
///
/// ```
/// use iavoid_interval::{det, IVec, Interval};
/// let a = IVec::<2>::new(Interval::point(1.0), Interval::point(0.0));
/// let b = IVec::<2>::new(Interval::point(0.0), Interval::new(1.0, 2.0).unwrap());
/// assert_eq!(det(&a, &b), Interval::new(1.0, 2.0).unwrap());
/// ```
pub fn det(a: &IVec<2>, b: &IVec<2>) -> Interval {
    a[0] * b[1] - a[1] * b[0]
}

/// The 3D cross product `a × b`.
///
/// ```
/// use iavoid_interval::{cross, IVec, Interval};
/// let p = |x: f64| Interval::point(x);
/// let c = cross(&IVec::<3>::new(p(1.0), p(0.0), p(0.0)), &IVec::<3>::new(p(0.0), p(1.0), p(0.0)));
/// assert_eq!(c, IVec::<3>::new(p(0.0), p(0.0), p(1.0)));
/// ```
pub fn cross(a: &IVec<3>, b: &IVec<3>) -> IVec<3> {
    IVec::<3>::new(
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    )
}

/// The range of the unit vector `v/‖v‖` over the box (componentwise hull),
/// over the box's nonzero points.
///
/// Much tighter than `v / norm(v)` on wide boxes: component `k` is
/// `u = x / √(x² + s)` with `x = vₖ` and `s` the sum of squares of the other
/// components; `x` and `s` range independently over `vₖ` and `[s₁, s₂] =
/// norm_sqr(others)`. `u` increases with `x`, and in `s` it decreases for
/// `x > 0` and increases for `x < 0`, so
/// `max u = u(x₂, s₁)` if `x₂ > 0` else `u(x₂, s₂)`, and
/// `min u = u(x₁, s₁)` if `x₁ < 0` else `u(x₁, s₂)`,
/// each evaluated with outward rounding and clamped to `[-1, 1]`.
/// Where the formula meets the excluded zero vector (all other components are
/// `[0, 0]` and `x` reaches 0), the direction is undefined and the bound
/// falls back to ±1; the zero box gives `[-1, 1]` in every component. An
/// empty box gives the empty box.
///
/// ```
/// use iavoid_interval::{normalize, norm, IVec, Interval};
/// let i = |a, b| Interval::new(a, b).unwrap();
/// let v = IVec::<2>::new(i(1.0, 2.0), i(1.0, 2.0));
/// let u = normalize(&v);
/// // Exact range: x/‖v‖ ∈ [1/√5, 2/√5].
/// assert!(u[0].contains(1.0 / 5f64.sqrt()) && u[0].contains(2.0 / 5f64.sqrt()));
/// assert!(u[0].sup() < 0.9);
/// let naive = v[0] / norm(&v);
/// assert!(u[0].wid() < naive.wid());
/// ```
pub fn normalize<const D: usize>(v: &IVec<D>) -> IVec<D> {
    if is_empty(v) {
        return empty_box();
    }
    let sq: [Interval; D] = std::array::from_fn(|k| v[k].sqr());
    // Each component's range needs two bounds, each one u↑(x, s) (see
    // `unit_arg`): the 2D bounds are evaluated together as four lanes, 3D
    // in two groups (six lanes and two idle ones), so the square roots and
    // divisions of a group issue together (as vector instructions where the
    // target has them).
    let mut lanes = [UnitLane::IDLE; 8];
    for k in 0..D.min(4) {
        // The sum of the other squares, starting from the first of them (no
        // `0 + …` step).
        let mut others = (0..D).filter(|&j| j != k).map(|j| sq[j]);
        let first = others.next().unwrap_or(Interval::ZERO);
        let ss = others.fold(first, |acc, q| acc + q);
        let (hi, lo) = unit_args(v[k], ss);
        lanes[2 * k] = hi;
        lanes[2 * k + 1] = lo;
    }
    let mut bounds = [0.0; 8];
    for g in 0..(2 * D.min(4)).div_ceil(4) {
        let group: [UnitLane; 4] = std::array::from_fn(|i| lanes[4 * g + i]);
        bounds[4 * g..4 * g + 4].copy_from_slice(&unit_up4(&group));
    }
    IVec::<D>::from_fn(|k, _| {
        if k >= 4 {
            // D > 4: one component at a time.
            let mut others = (0..D).filter(|&j| j != k).map(|j| sq[j]);
            let first = others.next().unwrap_or(Interval::ZERO);
            return unit_component_range(v[k], others.fold(first, |acc, q| acc + q));
        }
        // The lower bound is −u↑(−x₁, s) (u is odd in x).
        Interval::raw((-bounds[2 * k + 1]).max(-1.0), bounds[2 * k].min(1.0))
    })
}

/// One bound of [`unit_component_range`] as a lane of [`unit_up4`]: the
/// value `u↑(x, s)` to compute, or a constant (`konst`, not NaN) where the
/// formula meets the excluded zero vector.
#[derive(Clone, Copy)]
struct UnitLane {
    x: f64,
    s: f64,
    konst: f64,
}

impl UnitLane {
    /// A lane with nothing to compute (an argument on the fast range).
    const IDLE: UnitLane = UnitLane {
        x: 1.0,
        s: 1.0,
        konst: 0.0,
    };

    #[cfg(test)]
    fn eval(x: f64, s: f64) -> UnitLane {
        UnitLane {
            x,
            s,
            konst: f64::NAN,
        }
    }

    #[cfg(test)]
    fn constant(c: f64) -> UnitLane {
        UnitLane {
            x: 1.0,
            s: 1.0,
            konst: c,
        }
    }
}

/// The two bounds of [`unit_component_range`] as lanes: `(hi, lo)` with
/// `sup = u↑(hi)` and `inf = −u↑(lo)` (before the clamp to `[−1, 1]`).
/// Selects, no branches (the signs of the bounds are data), so the
/// case analysis of [`unit_component_range`] reads:
/// - `sup`: `u↑(x₂, s₁)` if `x₂ > 0`, else `u↑(x₂, s₂)` if `s₂ > 0` (`0` when
///   `x₂ = 0`, as [`unit_up`] gives), else `−1` if `x₁ < 0`, else `1`;
/// - `inf`: mirrored, `−u↑(−x₁, s₁)` if `x₁ < 0`, else `−u↑(−x₁, s₂)` if
///   `s₂ > 0` (`0` when `x₁ = 0`), else `1` if `x₂ > 0`, else `−1`.
#[inline(always)]
fn unit_args(xs: Interval, ss: Interval) -> (UnitLane, UnitLane) {
    let (x1, x2) = (xs.inf(), xs.sup());
    let (s1, s2) = (ss.inf(), ss.sup());
    let lane = |x: f64, neg_side: bool, far_side: bool| {
        // neg_side: the bound's x is on the side where s₁ is the extreme;
        // far_side: the other bound's x decides the zero-others constant.
        let evaluate = neg_side | (s2 > 0.0);
        let konst = sel(
            evaluate,
            sel(x == 0.0, 0.0, f64::NAN),
            sel(far_side, -1.0, 1.0),
        );
        let live = konst.is_nan();
        UnitLane {
            x: sel(live, x, 1.0),
            s: sel(live, sel(neg_side, s1, s2), 1.0),
            konst,
        }
    };
    (lane(x2, x2 > 0.0, x1 < 0.0), lane(-x1, x1 < 0.0, x2 > 0.0))
}

/// [`unit_up`] of four lanes (constants passed through). When every lane
/// is on the fast range, one directed chain per lane whose rounding
/// direction is a data select (so the four chains are the same
/// instructions, which the compiler vectorises): with `m = |x|` and `σ =
/// −1` (round down) for `x > 0`, `+1` (up) for `x < 0`, `den = √(m² + s)`
/// rounded toward `σ` at each of its three steps and `u↑ = −σ·(m / den)`
/// rounded toward `−σ` — exactly [`unit_up_fast`]'s `x > 0` or `x < 0`
/// lane, so the same bound bit for bit (tested). Otherwise lane by lane.
#[inline(always)]
fn unit_up4(lanes: &[UnitLane; 4]) -> [f64; 4] {
    // `&`, not `&&`: one test of all four lanes, no branch per lane.
    let fast = lanes.iter().fold(true, |ok, l| {
        ok & (FAST_MIN..=FAST_MAX).contains(&l.x.abs())
            & (l.s <= FAST_MAX * FAST_MAX)
            & (l.s >= 0.0)
    });
    let out: [f64; 4] = if fast {
        unit_up4_fast(&lanes.map(|l| l.x), &lanes.map(|l| l.s))
    } else {
        std::array::from_fn(|i| {
            if lanes[i].konst.is_nan() {
                unit_up(lanes[i].x, lanes[i].s)
            } else {
                0.0
            }
        })
    };
    std::array::from_fn(|i| {
        if lanes[i].konst.is_nan() {
            out[i]
        } else {
            lanes[i].konst
        }
    })
}

/// [`unit_up4`]'s fast path: AVX vector code where the target has AVX and
/// FMA, else [`unit_up_lane`] per lane (the same bounds).
#[inline(always)]
fn unit_up4_fast(x: &[f64; 4], s: &[f64; 4]) -> [f64; 4] {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx", target_feature = "fma"))]
    return crate::unit_avx::unit_up4_avx(x, s);
    #[allow(unreachable_code)]
    std::array::from_fn(|i| unit_up_lane(x[i], s[i]))
}

/// One lane of [`unit_up4`]'s fast path (`FAST_MIN ≤ |x| ≤ FAST_MAX`,
/// `0 ≤ s ≤ FAST_MAX²`): each step is rounded to nearest and moved one ulp
/// toward `σ` when its exact residual lies on the other side
/// (`r + σ·|r|·φ` is [`pred_if`] for `σ = −1`, [`succ_if`] for `+1`).
#[inline(always)]
fn unit_up_lane(x: f64, s: f64) -> f64 {
    let m = x.abs();
    let pos = x > 0.0;
    // σ: −1 rounds the denominator down (x > 0), +1 up (x < 0).
    let sigma = sel(pos, -1.0, 1.0);
    // Toward σ when the exact value is on σ's side of the rounded one.
    let toward = |r: f64, below: bool, above: bool| {
        let step = (pos & below) | (!pos & above);
        r + if step { sigma * (r.abs() * PHI) } else { 0.0 }
    };
    let p = m * m;
    let e = prod_err::<HAS_FMA>(m, m, p);
    let p = toward(p, e < 0.0, e > 0.0);
    let t = p + s;
    let et = two_sum_err_small(p, s, t);
    let t = toward(t, et < 0.0, et > 0.0);
    let r = t.sqrt();
    let (d, e) = sqrt_res::<HAS_FMA>(t, r);
    let den = toward(r, d < e, d > e);
    let q = m / den;
    let dir = quot_dir::<HAS_FMA>(m, den, q);
    // The quotient toward −σ: up for x > 0 (then u↑ = q), down for x < 0
    // (then u↑ = −q).
    let step = (pos & (dir > 0.0)) | (!pos & (dir < 0.0));
    let q = q - if step { sigma * (q * PHI) } else { 0.0 };
    -sigma * q
}

/// Range of `x / √(x² + s)` over `x ∈ xs`, `s ∈ ss` (`ss ⊆ [0, ∞]`), see
/// [`normalize`].
fn unit_component_range(xs: Interval, ss: Interval) -> Interval {
    let (x1, x2) = (xs.inf(), xs.sup());
    let (s1, s2) = (ss.inf(), ss.sup());
    let hi = if x2 > 0.0 {
        unit_up(x2, s1)
    } else if s2 > 0.0 {
        unit_up(x2, s2)
    } else if x1 < 0.0 {
        -1.0 // others are all zero: u = -1 wherever x < 0
    } else {
        1.0 // the zero box: undefined direction
    };
    let lo = if x1 < 0.0 {
        unit_down(x1, s1)
    } else if s2 > 0.0 {
        unit_down(x1, s2)
    } else if x2 > 0.0 {
        1.0
    } else {
        -1.0
    };
    Interval::raw(lo.max(-1.0), hi.min(1.0))
}

/// 2^±500: beyond this, squares under- or overflow; rescale first.
const BIG: f64 = f64::from_bits(((1023 + 500) as u64) << 52);
const SMALL: f64 = f64::from_bits(((1023 - 500) as u64) << 52);
const DOWN_600: f64 = f64::from_bits(((1023 - 600) as u64) << 52);
const UP_600: f64 = f64::from_bits(((1023 + 600) as u64) << 52);

/// An upper bound of `u(x, s) = x / √(x² + s)` for `s ≥ 0`, `(x, s) ≠ (0, 0)`.
///
/// `u` is homogeneous (`u(cx, c²s) = u(x, s)`), so huge or tiny arguments are
/// rescaled by `c = 2^∓600`, rounding `x·c` up (u increases with x) and
/// `s·c²` toward the side that raises `u` (down for `x > 0`, up for `x < 0`).
fn unit_up(x: f64, s: f64) -> f64 {
    if x == f64::INFINITY {
        return 1.0;
    }
    if x == f64::NEG_INFINITY {
        return -1.0; // the limit as x → −∞, whatever s is
    }
    if s == f64::INFINITY || x == 0.0 {
        return 0.0;
    }
    if (FAST_MIN..=FAST_MAX).contains(&x.abs()) & (s <= FAST_MAX * FAST_MAX) {
        return unit_up_fast(x, s);
    }
    unit_up_scaled(x, s)
}

/// [`unit_up`] for finite nonzero `x` and finite `s ≥ 0`, rescaled when
/// squares could over- or underflow, one directed operation at a time.
#[inline(never)]
fn unit_up_scaled(x: f64, s: f64) -> f64 {
    // Scale when x² or s could over- or underflow; s is compared with the
    // squared limits, so no square root is needed.
    let c = if (x.abs() > BIG) | (s > BIG * BIG) {
        DOWN_600
    } else if (x.abs() < SMALL) & (s < SMALL * SMALL) {
        UP_600
    } else {
        1.0
    };
    let (x, s) = if c == 1.0 {
        (x, s)
    } else if x > 0.0 {
        (mul_up(x, c), mul_down(mul_down(s, c), c))
    } else {
        (mul_up(x, c), mul_up(mul_up(s, c), c))
    };
    if x > 0.0 {
        let den = sqrt_down(add_down(mul_down(x, x), s));
        if den == 0.0 {
            1.0
        } else {
            div_up(x, den)
        }
    } else {
        // x ≤ 0: u = −|x|/den ≤ −(|x| / den↑)↓.
        let den = sqrt_up(add_up(mul_up(x, x), s));
        if den == 0.0 {
            0.0
        } else {
            -div_down(-x, den)
        }
    }
}

/// 2^∓400: for `|x|` in this range and `0 ≤ s ≤ 2^800` every step of
/// [`unit_up_fast`] is on the fast range of the directed roundings (`x²`,
/// `x² + s` in `[2^-800, 2^801]`, the root in `[2^-400, 2^401]`, the quotient
/// in `[2^-801, 2]`).
const FAST_MIN: f64 = f64::from_bits(((1023 - 400) as u64) << 52);
const FAST_MAX: f64 = f64::from_bits(((1023 + 400) as u64) << 52);

/// [`unit_up`] on the fast range (see [`FAST_MIN`]): with `m = |x|`,
/// `u ≤ RU(m / RD(√RD(RD(m²) + s)))` for `x > 0` and
/// `u ≤ −RD(m / RU(√RU(RU(m²) + s)))` for `x < 0`. Both directions are
/// computed as independent lanes and the sign of `x` selects (no branch).
#[inline(always)]
fn unit_up_fast(x: f64, s: f64) -> f64 {
    let m = x.abs();
    let pos = x > 0.0;
    let p = m * m;
    let e = prod_err::<HAS_FMA>(m, m, p);
    let (p_d, p_u) = (pred_if(p, e < 0.0), succ_if(p, e > 0.0));
    let (t_d, t_u) = (p_d + s, p_u + s);
    let t_d = pred_if(t_d, two_sum_err_small(p_d, s, t_d) < 0.0);
    let t_u = succ_if(t_u, two_sum_err_small(p_u, s, t_u) > 0.0);
    let (r_d, r_u) = (t_d.sqrt(), t_u.sqrt());
    let ((dd, ed), (du, eu)) = (sqrt_res::<HAS_FMA>(t_d, r_d), sqrt_res::<HAS_FMA>(t_u, r_u));
    let den = sel(pos, pred_if(r_d, dd < ed), succ_if(r_u, du > eu));
    let q = m / den;
    let dir = quot_dir::<HAS_FMA>(m, den, q);
    sel(pos, succ_if(q, dir > 0.0), -pred_if(q, dir < 0.0))
}

/// A lower bound of `x / √(x² + s)` for a nonzero `x` or a positive `s`.
fn unit_down(x: f64, s: f64) -> f64 {
    -unit_up(-x, s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn i(a: f64, b: f64) -> Interval {
        Interval::new(a, b).unwrap()
    }

    #[test]
    fn normalize_boundary_zero_is_quarter_circle() {
        let u = normalize(&IVec::<2>::new(i(0.0, 1.0), i(0.0, 1.0)));
        assert_eq!(u[0], i(0.0, 1.0));
        assert_eq!(u[1], i(0.0, 1.0));
    }

    #[test]
    fn normalize_straddling_zero_is_full_range() {
        let u = normalize(&IVec::<3>::new(i(-1.0, 1.0), i(-1.0, 1.0), i(-1.0, 1.0)));
        for k in 0..3 {
            assert_eq!(u[k], i(-1.0, 1.0));
        }
    }

    #[test]
    fn normalize_axis_box() {
        // v = (x, 0) with x ∈ [-2, -1]: direction (−1, 0) exactly.
        let u = normalize(&IVec::<2>::new(i(-2.0, -1.0), i(0.0, 0.0)));
        assert_eq!(u[0], i(-1.0, -1.0));
        assert_eq!(u[1], i(0.0, 0.0));
        let z = normalize(&IVec::<2>::new(i(0.0, 0.0), i(0.0, 0.0)));
        assert_eq!(z[0], i(-1.0, 1.0));
    }

    #[test]
    fn normalize_unbounded() {
        let u = normalize(&IVec::<2>::new(i(1.0, f64::INFINITY), i(1.0, 1.0)));
        assert_eq!(u[0].sup(), 1.0);
        assert!(u[1].inf() == 0.0 && u[1].contains(0.5f64.sqrt()));
    }

    #[test]
    fn nalgebra_arithmetic_works_on_boxes() {
        let a = IVec::<2>::new(i(1.0, 2.0), i(-1.0, 1.0));
        let b = IVec::<2>::new(i(0.5, 0.5), i(3.0, 4.0));
        assert_eq!((a + b)[1], i(2.0, 5.0));
        assert_eq!((a - b)[0], i(0.5, 1.5));
        assert_eq!((a * i(2.0, 2.0))[0], i(2.0, 4.0));
        assert_eq!((-a)[0], i(-2.0, -1.0));
        assert_eq!(a.dot(&b), dot(&a, &b));
        assert_eq!(a.component_mul(&b)[1], i(-4.0, 4.0));
    }

    /// A xorshift64 stream: deterministic test inputs.
    struct Xorshift(u64);

    impl Xorshift {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
    }

    /// A non-negative test value from one random word: 0, +inf, a multiple
    /// of `tiny` or of `huge`, or a random mantissa at an exponent within
    /// 2^±`half`.
    fn edge_value(r: u64, tiny: f64, huge: f64, half: u64) -> f64 {
        match r % 16 {
            0 => 0.0,
            1 => f64::INFINITY,
            2 => tiny * (r % 1000) as f64,
            3 => huge * (r % 1000) as f64,
            _ => {
                let e = (r >> 20) % (2 * half);
                f64::from_bits(((1023 - half + e) << 52) | (r >> 12 & ((1 << 52) - 1)))
            }
        }
    }

    /// The branch-free fast path gives the same bound, bit for bit, as the
    /// one-operation-at-a-time path (both are the same chain of correctly
    /// rounded directed operations).
    #[test]
    fn unit_fast_path_matches_the_scaled_path() {
        let mut rng = Xorshift(0x0DDB_1A5E_5BAD_5EEDu64);
        let mut next = || rng.next();
        for _ in 0..20_000 {
            let (r1, r2) = (next(), next());
            // |x| over 2^±400, s over [0, 2^800] with zeros, random mantissas.
            let ex = (r1 >> 52) % 800;
            let x = f64::from_bits(((1023 - 400 + ex) << 52) | (r1 & ((1 << 52) - 1)));
            let x = if r1 & 1 == 0 { x } else { -x };
            let es = (r2 >> 52) % 1600;
            let s = if r2 % 17 == 0 {
                0.0
            } else {
                f64::from_bits(((1023 - 800 + es) << 52) | (r2 & ((1 << 52) - 1)))
            };
            assert_eq!(unit_up_fast(x, s), unit_up_scaled(x, s), "{x:e} {s:e}");
        }
    }

    /// The lane form gives the one-bound-at-a-time bounds bit for bit:
    /// `unit_up4` against `unit_up` lane by lane (fast and off-range lanes
    /// mixed), and `normalize` against `unit_component_range` per component,
    /// on random boxes with zero, straddling, huge, tiny and infinite bounds.
    #[test]
    fn unit_lanes_match_one_bound_at_a_time() {
        let mut rng = Xorshift(0x05EE_D0F1_A9E5_u64);
        let mut next = || rng.next();
        let value = |r: u64| edge_value(r, 1e-300, 1e250, 450);
        for _ in 0..20_000 {
            let lanes: [UnitLane; 4] = std::array::from_fn(|_| {
                let (a, b) = (next(), next());
                let x = value(a);
                let x = if a & 1 == 0 { x } else { -x };
                if x == 0.0 || x.is_infinite() || b % 7 == 0 {
                    UnitLane::constant(if b & 1 == 0 { 1.0 } else { -1.0 })
                } else {
                    UnitLane::eval(x, if b % 5 == 0 { 0.0 } else { value(b) })
                }
            });
            let got = unit_up4(&lanes);
            for (l, g) in lanes.iter().zip(got) {
                let want = if l.konst.is_nan() {
                    unit_up(l.x, l.s)
                } else {
                    l.konst
                };
                assert_eq!(g.to_bits(), want.to_bits(), "{:e} {:e}", l.x, l.s);
                // The portable lane (the vector code's twin) on its range.
                if (FAST_MIN..=FAST_MAX).contains(&l.x.abs()) && l.s <= FAST_MAX * FAST_MAX {
                    let lane = unit_up_lane(l.x, l.s);
                    assert_eq!(lane.to_bits(), unit_up(l.x, l.s).to_bits());
                }
            }
            let b: [Interval; 3] = std::array::from_fn(|_| {
                let (a, b) = (next(), next());
                let (x, y) = (value(a), value(b));
                let (x, y) = (
                    if a & 1 == 0 { x } else { -x },
                    if b & 2 == 0 { y } else { -y },
                );
                Interval::new(x.min(y), x.max(y)).unwrap_or(Interval::ZERO)
            });
            let v3 = IVec::<3>::new(b[0], b[1], b[2]);
            let v2 = IVec::<2>::new(b[0], b[1]);
            let u3 = normalize(&v3);
            let u2 = normalize(&v2);
            let sq = v3.map(|x| x.sqr());
            for k in 0..3 {
                let others = (0..3).filter(|&j| j != k).map(|j| sq[j]);
                let ss = others.reduce(|a, q| a + q).unwrap_or(Interval::ZERO);
                assert_eq!(u3[k], unit_component_range(v3[k], ss), "{v3:?}");
            }
            assert_eq!(u2[0], unit_component_range(v2[0], sq[1]), "{v2:?}");
            assert_eq!(u2[1], unit_component_range(v2[1], sq[0]), "{v2:?}");
        }
    }

    /// `norm_pair` is `norm_sqr` and `norm`, bit for bit, on random 2D and
    /// 3D boxes with zero, straddling, tiny, huge and infinite bounds.
    #[test]
    fn norm_pair_is_norm_sqr_and_norm() {
        let mut rng = Xorshift(0x0BAD_C0FF_EE15_600Du64);
        let mut next = || rng.next();
        let value = |r: u64| {
            let x = edge_value(r, 1e-160, 1e150, 550);
            if r & (1 << 63) == 0 {
                x
            } else {
                -x
            }
        };
        let mut boxed = || -> [Interval; 3] {
            std::array::from_fn(|_| {
                let (x, y) = (value(next()), value(next()));
                Interval::new(x.min(y), x.max(y)).unwrap_or(Interval::ZERO)
            })
        };
        for _ in 0..20_000 {
            let (a, b) = (boxed(), boxed());
            let (a2, b2) = (IVec::<2>::new(a[0], a[1]), IVec::<2>::new(b[0], b[1]));
            let want = [norm_sqr(&a2), norm(&a2), norm_sqr(&b2), norm(&b2)];
            assert_eq!(norm_pair(&a2, &b2), want, "{a2:?} {b2:?}");
            let (a3, b3) = (IVec::<3>::from(a), IVec::<3>::from(b));
            let want = [norm_sqr(&a3), norm(&a3), norm_sqr(&b3), norm(&b3)];
            assert_eq!(norm_pair(&a3, &b3), want);
        }
        let e = IVec::<2>::new(Interval::EMPTY, Interval::ZERO);
        assert!(norm_pair(&e, &e).iter().all(|x| x.is_empty()));
    }

    #[test]
    fn empty_boxes() {
        let e = IVec::<2>::new(Interval::EMPTY, i(0.0, 1.0));
        assert!(is_empty(&normalize(&e)));
        assert!(norm(&e).is_empty());
        let a = IVec::<2>::new(i(0.0, 1.0), i(0.0, 1.0));
        assert_eq!(hull(&e, &a), a);
    }
}
