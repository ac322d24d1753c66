//! Elementary functions: `exp log sin cos tan asin acos atan atan2 abs min max`.
//!
//! # Error argument
//!
//! Point values come from the platform libm through `f64::{exp, ln, sin, ...}`
//! (glibc on Linux). The glibc manual ("Known Maximum Errors in Math
//! Functions") lists, for x86_64 in round-to-nearest, at most 1 ulp for each
//! of exp, log, sin, cos, tan, asin, acos, atan and atan2, measured against
//! the correctly rounded result; so the returned value is within 1.5 ulp of
//! the exact one. Each bound is therefore moved outward by [`LIBM_ULPS`] = 2
//! ulps (a margin of half an ulp over the documented bound, and one full ulp
//! over glibc's actual errors, which are below 1 ulp): `exact ≥ next_down²(f̃)`
//! and `exact ≤ next_up²(f̃)` hold across binade boundaries as well, since a
//! step below a power of two is half an ulp of the value above it, and the
//! error bound is in ulps of the larger. Results are then clamped to the
//! function's known range (e.g. `[-1, 1]`, or `≤ π/2` rounded up), which
//! removes the widening where the exact bound is a range end. Exact special
//! values (`exp 0 = 1`, `sin 0 = 0`, ...) are not widened.
//!
//! This is the one bound the enclosures assume rather than prove: libm's
//! error is at most 1 ulp (of the exact value) for every argument at which
//! the crate evaluates it: `exp`, `log`, `asin`, `acos`, `atan` anywhere in
//! their domains, `atan2` on any pair, `sin`, `cos`, `tan` for `|x| < 2^19`
//! and on reduced arguments in `[−π/4·(1 + 2⁻⁵⁰), π/4·(1 + 2⁻⁵⁰)]`. The
//! glibc manual's table is of maxima found by glibc's test suite, not of
//! proven bounds, and other platforms' libms promise less. So the bound is
//! tested where the crate runs, over the whole exponent range:
//! `tests/test_libm_error_bound.py` measures libm against mpmath at 320 bits
//! at every binary exponent of the argument (subnormals included: both ends
//! of each binade and seeded mantissas, both signs), at the doubles nearest
//! multiples of π/2 below 2^19 and across the reduced range, and asserts at
//! most 1 ulp (and that the crate's bounds are that libm's values widened);
//! the ITF1788 vectors, `tests/test_elementary_reference.py` and the
//! `interval_reference` fuzz target check the enclosures themselves.
//!
//! # Range reduction for sin, cos, tan
//!
//! libm's own error bound is not documented for huge arguments (glibc's cos
//! is 8 ulps off at `6381956970095103·2^797`, the double nearest a multiple
//! of π/2). For `|x| ≥ 2^19` the endpoint values therefore come from our own
//! reduction (`reduction.rs`: `x = (4j + k)·π/2 + r` with `k` exact and `r` in
//! a proven enclosure `[r₁, r₂] ⊂ [−π/4·(1 + 2⁻⁵⁰), π/4·(1 + 2⁻⁵⁰)]` not
//! containing 0), and libm is evaluated only on the small reduced argument:
//! `sin x = ± sin r` or `± cos r` by `k`, `tan x = tan r` or `−1/tan r`, each
//! monotone on `[r₁, r₂]`, so the widened values at `r₁` and `r₂` enclose it.
//!
//! What we must also decide is which extrema (or poles) lie between the
//! endpoints, i.e. the exact quadrant `n = ⌊x / (π/2)⌋` of each
//! endpoint. For `|x| < 2^19`, `k = round(x·2/π)` and `r = x − k·π/2` are
//! computed with a three-part `π/2 = P1 + P2 + P3 + δ` (`P1`, `P2` of 33 bits,
//! so `k·P1`, `k·P2` are exact for `|k| < 2^20` and `x − k·P1` is exact by
//! Sterbenz; `|δ| < 1.1·10⁻³⁷`). The two remaining roundings add at most
//! `2^-53·(|r₁| + |r|)`, so `|r − r_exact| ≤ 2^-51·|r| + 10⁻³⁰`; when `|r|`
//! exceeds that bound (tested as `|r| > 2·10⁻³⁰`, which implies it) its sign
//! is certain and `n = k` (r > 0) or `k − 1`. Both endpoints are reduced as
//! independent branch-free lanes, with one test for the pair.
//! Otherwise (x within ~10⁻³⁰ of a multiple of π/2, or |x| ≥ 2^19) the quadrant
//! modulo 4 comes from the exact reduction of `reduction.rs`, and the
//! quadrant difference of the two endpoints is the unique
//! integer with that residue in `(w·2/π − 1, w·2/π + 1)`, `w` the width.

use crate::reduction::{reduce_half_pi, Reduced};
use crate::rounding::{add_up, div_down, div_up, mul_down, mul_up, sub_down};
use crate::Interval;
use std::f64::consts::{FRAC_2_PI, FRAC_PI_2, PI};

/// Ulps of outward widening applied to libm results (see the module docs).
pub const LIBM_ULPS: u32 = 2;

/// π/2 rounded down and up (RN(π/2) is below π/2).
const HALF_PI_DOWN: f64 = FRAC_PI_2;
const HALF_PI_UP: f64 = f64::from_bits(FRAC_PI_2.to_bits() + 1);
/// π rounded down and up (RN(π) is below π).
const PI_DOWN: f64 = PI;
const PI_UP: f64 = f64::from_bits(PI.to_bits() + 1);

/// π/2 = P1 + P2 + P3 + δ, |δ| < 1.1e-37; P1 and P2 have 33 significant bits.
const P1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
const P2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
const P3: f64 = f64::from_bits(0x3BA3_198A_2E03_7073);
/// 2^19: the limit of the fast quadrant computation.
const QUADRANT_FAST_LIMIT: f64 = 524_288.0;

/// Bit pattern of +inf.
const INF_BITS: u64 = 0x7FF0_0000_0000_0000;

/// `x` moved down by [`LIBM_ULPS`] ulps (branch-free for the usual finite
/// values; zero, tiny, infinite: the exact std steps).
#[inline(always)]
fn down(x: f64) -> f64 {
    let bits = x.to_bits();
    let mag = bits & !(1 << 63);
    if mag > LIBM_ULPS as u64 && mag < INF_BITS {
        let neg = (bits as i64) >> 63; // 0 or −1
        let delta = (-1 - 2 * neg) * LIBM_ULPS as i64;
        f64::from_bits((bits as i64).wrapping_add(delta) as u64)
    } else {
        down_slow(x)
    }
}

/// `x` moved up by [`LIBM_ULPS`] ulps.
#[inline(always)]
fn up(x: f64) -> f64 {
    -down(-x)
}

#[cold]
fn down_slow(mut x: f64) -> f64 {
    for _ in 0..LIBM_ULPS {
        x = x.next_down();
    }
    x
}

/// 1.5·2^52: adding and subtracting it rounds a double below 2^51 to the
/// nearest integer (ties to even) without `round`, which is a libcall on
/// baseline x86_64.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

/// `|r|` above this certifies the sign of the reduced argument: it exceeds
/// the reduction error bound `2^-51·|r| + 10⁻³⁰` (see the module docs).
const R_CERTAIN: f64 = 2e-30;

/// `(k, r)`: `k = round(x·2/π)` and `r ≈ x − k·π/2` for `|x| < 2^19`
/// (three-part π/2, see the module docs); branch-free.
#[inline(always)]
fn reduce(x: f64) -> (f64, f64) {
    let k = (x * FRAC_2_PI + ROUND_MAGIC) - ROUND_MAGIC;
    // k·P1 and k·P2 are exact, x − k·P1 is exact (Sterbenz).
    let r1 = (x - k * P1) - k * P2;
    (k, r1 - k * P3)
}

/// `⌊x / (π/2)⌋` when it can be certified cheaply (see the module docs); the
/// one-point form of [`quadrants_fast`], for the tests.
#[cfg(test)]
fn quadrant_fast(x: f64) -> Option<i64> {
    if x.abs() >= QUADRANT_FAST_LIMIT {
        return None;
    }
    let (k, r) = reduce(x);
    // k = 0: r = x exactly, whose sign is certain.
    if k != 0.0 && r.abs() <= R_CERTAIN {
        return None;
    }
    // n = k, or k − 1 when r < 0, as a select (no branch on the data).
    Some((k - f64::from(u8::from(r < 0.0))) as i64)
}

/// [`quadrants`] of both ends at once, when both are certified cheaply:
/// the two reductions are independent lanes and the one test is a
/// predictable branch.
#[inline(always)]
fn quadrants_fast(a: f64, b: f64) -> Option<(i64, i64)> {
    let (ka, ra) = reduce(a);
    let (kb, rb) = reduce(b);
    let small = (a.abs() < QUADRANT_FAST_LIMIT) & (b.abs() < QUADRANT_FAST_LIMIT);
    let certain_a = (ra.abs() > R_CERTAIN) | (ka == 0.0);
    let certain_b = (rb.abs() > R_CERTAIN) | (kb == 0.0);
    if !(small & certain_a & certain_b) {
        return None;
    }
    let na = (ka - f64::from(u8::from(ra < 0.0))) as i64;
    let nb = (kb - f64::from(u8::from(rb < 0.0))) as i64;
    Some((na, nb))
}

/// The quadrant of `x` modulo 4 (exact; `None` only if the reduction cannot
/// certify it, which no double needs).
fn quadrant_mod4(x: f64) -> Option<i64> {
    if x.abs() < 1.0 {
        // |x| < 1 < π/2: quadrant 0 for x ≥ 0, −1 ≡ 3 below.
        return Some(if x >= 0.0 { 0 } else { 3 });
    }
    Some(reduce_half_pi(x)?.quadrant().rem_euclid(4))
}

/// Enclosure of `sin r` for `r ∈ [lo, hi] ⊂ [−π/4, π/4]` (slightly more), `0 ∉ [lo, hi]`.
fn sin_small(lo: f64, hi: f64) -> (f64, f64) {
    (down(lo.sin()), up(hi.sin()))
}

/// Enclosure of `cos r` for `r` as in [`sin_small`].
fn cos_small(lo: f64, hi: f64) -> (f64, f64) {
    let (near, far) = (lo.abs().min(hi.abs()), lo.abs().max(hi.abs()));
    (down(far.cos()), up(near.cos()).min(1.0))
}

fn neg((lo, hi): (f64, f64)) -> (f64, f64) {
    (-hi, -lo)
}

/// Enclosures of `sin x` for a finite `x`: libm's value widened for
/// `|x| < 2^19`, else from the proven reduction (see the module docs).
fn sin_point(x: f64) -> (f64, f64) {
    if x.abs() < QUADRANT_FAST_LIMIT {
        let v = x.sin();
        return (lo_of(v, x == 0.0).max(-1.0), hi_of(v, x == 0.0).min(1.0));
    }
    match reduce_half_pi(x) {
        Some(Reduced { k, lo, hi }) => match k {
            0 => sin_small(lo, hi),
            1 => cos_small(lo, hi),
            2 => neg(sin_small(lo, hi)),
            _ => neg(cos_small(lo, hi)),
        },
        None => (-1.0, 1.0),
    }
}

/// Enclosure of `cos x` for a finite `x` (as [`sin_point`]).
fn cos_point(x: f64) -> (f64, f64) {
    if x.abs() < QUADRANT_FAST_LIMIT {
        let v = x.cos();
        return (down(v).max(-1.0), up(v).min(1.0));
    }
    match reduce_half_pi(x) {
        Some(Reduced { k, lo, hi }) => match k {
            0 => cos_small(lo, hi),
            1 => neg(sin_small(lo, hi)),
            2 => neg(cos_small(lo, hi)),
            _ => sin_small(lo, hi),
        },
        None => (-1.0, 1.0),
    }
}

/// Enclosure of `tan x` for a finite `x` that is not a pole (as
/// [`sin_point`]); `None` when no finite enclosure is certified.
fn tan_point(x: f64) -> Option<(f64, f64)> {
    if x.abs() < QUADRANT_FAST_LIMIT {
        let v = x.tan();
        return Some((lo_of(v, x == 0.0), hi_of(v, x == 0.0)));
    }
    let Reduced { k, lo, hi } = reduce_half_pi(x)?;
    let (tl, th) = (down(lo.tan()), up(hi.tan()));
    if k % 2 == 0 {
        return Some((tl, th));
    }
    // tan x = −1/tan r, increasing in r on each side of 0.
    ((tl > 0.0) | (th < 0.0)).then(|| (div_down(-1.0, tl), div_up(-1.0, th)))
}

/// Quadrants `(n_a, n_b)` of finite `a ≤ b`, or `None` when they are at
/// least 4 apart (a full period or more). `n_a` may be relative (only the
/// residues modulo 4 and the difference are meaningful).
#[inline(always)]
fn quadrants(a: f64, b: f64) -> Option<(i64, i64)> {
    match quadrants_fast(a, b) {
        Some((na, nb)) => (nb - na < 4).then_some((na, nb)),
        None => quadrants_slow(a, b),
    }
}

/// [`quadrants`] from libm's signs and the width (any finite `a ≤ b`).
#[inline(never)]
fn quadrants_slow(a: f64, b: f64) -> Option<(i64, i64)> {
    let w_up = add_up(b, -a);
    let w_down = sub_down(b, a);
    if w_down >= 7.0 {
        return None; // more than 2π: a full period
    }
    let qa = quadrant_mod4(a)?;
    let qb = quadrant_mod4(b)?;
    let d = (qb - qa).rem_euclid(4);
    // n_b − n_a lies strictly inside (w·2/π − 1, w·2/π + 1). The ends below
    // are rounded outward by a few ulps only, so the open interval stays
    // shorter than 3 and holds at most 3 integers, of distinct residues
    // modulo 4: the one with residue d is the difference.
    let t_lo = sub_down(mul_down(w_down, FRAC_2_PI.next_down()), 1.0);
    let t_hi = add_up(mul_up(w_up, FRAC_2_PI.next_up()), 1.0);
    let first = t_lo.floor() as i64 + 1;
    let last = t_hi.ceil() as i64 - 1;
    let m = (first.max(0)..=last).find(|m| m.rem_euclid(4) == d)?;
    (m < 4).then_some((qa, qa + m))
}

/// Whether some `n` in `(na, nb]` has `n ≡ r (mod 4)` (no loop, no branch).
#[inline]
fn crosses(na: i64, nb: i64, r: i64) -> bool {
    // An arithmetic shift by 2 is ⌊·/4⌋.
    ((nb - r) >> 2) > ((na - r) >> 2)
}

/// Whether the libm value at `x` must be widened (not an exact special case).
#[inline(always)]
fn lo_of(v: f64, exact: bool) -> f64 {
    if exact {
        v
    } else {
        down(v)
    }
}

#[inline(always)]
fn hi_of(v: f64, exact: bool) -> f64 {
    if exact {
        v
    } else {
        up(v)
    }
}

impl Interval {
    /// `{eˣ : x ∈ self}`.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let e = Interval::point(1.0).exp();
    /// assert!(e.contains(std::f64::consts::E) && e.wid() < 1e-14);
    /// assert_eq!(Interval::point(0.0).exp(), Interval::point(1.0));
    /// ```
    pub fn exp(self) -> Interval {
        if self.is_empty() {
            return self;
        }
        let (a, b) = (self.inf(), self.sup());
        let lo = if a == f64::NEG_INFINITY {
            0.0
        } else {
            lo_of(a.exp(), a == 0.0).max(0.0)
        };
        let hi = if b == f64::INFINITY {
            f64::INFINITY
        } else {
            hi_of(b.exp(), b == 0.0)
        };
        Interval::raw(lo, hi)
    }

    /// `{ln x : x ∈ self, x > 0}` (empty if `self ≤ 0`).
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let l = Interval::new(0.0, 1.0).unwrap().ln();
    /// assert_eq!(l, Interval::new(f64::NEG_INFINITY, 0.0).unwrap());
    /// assert!(Interval::point(-1.0).ln().is_empty());
    /// ```
    pub fn ln(self) -> Interval {
        if self.is_empty() || self.sup() <= 0.0 {
            return Interval::EMPTY;
        }
        let (a, b) = (self.inf(), self.sup());
        let lo = if a <= 0.0 {
            f64::NEG_INFINITY
        } else {
            lo_of(a.ln(), a == 1.0)
        };
        let hi = if b == f64::INFINITY {
            f64::INFINITY
        } else {
            hi_of(b.ln(), b == 1.0)
        };
        Interval::raw(lo, hi)
    }

    /// Natural logarithm (IEEE 1788 name `log`; same as [`Interval::ln`]).
    pub fn log(self) -> Interval {
        self.ln()
    }

    /// `{sin x : x ∈ self}`.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let s = Interval::new(0.0, 2.0).unwrap().sin();
    /// assert_eq!((s.inf(), s.sup()), (0.0, 1.0));
    /// assert_eq!(Interval::ENTIRE.sin(), Interval::new(-1.0, 1.0).unwrap());
    /// ```
    #[inline]
    pub fn sin(self) -> Interval {
        if self.is_empty() {
            return self;
        }
        let (a, b) = (self.inf(), self.sup());
        let full = Interval::raw(-1.0, 1.0);
        if !(a.is_finite() && b.is_finite()) {
            return full;
        }
        let Some((na, nb)) = quadrants(a, b) else {
            return full;
        };
        let (lo_v, hi_v) = if (a.abs() < QUADRANT_FAST_LIMIT) & (b.abs() < QUADRANT_FAST_LIMIT) {
            let (sa, sb) = (a.sin(), b.sin());
            // Widen only the larger and the smaller value, not at an exact zero
            // endpoint (sin 0 = 0) when that value comes from it.
            let (max, min) = (sa.max(sb), sa.min(sb));
            let max_exact = ((a == 0.0) & (sa >= sb)) | ((b == 0.0) & (sb >= sa));
            let min_exact = ((a == 0.0) & (sa <= sb)) | ((b == 0.0) & (sb <= sa));
            (
                lo_of(min, min_exact).max(-1.0),
                hi_of(max, max_exact).min(1.0),
            )
        } else {
            let ((al, ah), (bl, bh)) = (sin_point(a), sin_point(b));
            (al.min(bl), ah.max(bh))
        };
        let hi = if crosses(na, nb, 1) { 1.0 } else { hi_v };
        let lo = if crosses(na, nb, 3) { -1.0 } else { lo_v };
        Interval::raw(lo, hi)
    }

    /// `{cos x : x ∈ self}`.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let c = Interval::new(-1.0, 1.0).unwrap().cos();
    /// assert_eq!(c.sup(), 1.0);
    /// assert!(c.contains(1f64.cos()));
    /// ```
    #[inline]
    pub fn cos(self) -> Interval {
        if self.is_empty() {
            return self;
        }
        let (a, b) = (self.inf(), self.sup());
        let full = Interval::raw(-1.0, 1.0);
        if !(a.is_finite() && b.is_finite()) {
            return full;
        }
        let Some((na, nb)) = quadrants(a, b) else {
            return full;
        };
        let (lo_v, hi_v) = if (a.abs() < QUADRANT_FAST_LIMIT) & (b.abs() < QUADRANT_FAST_LIMIT) {
            let (ca, cb) = (a.cos(), b.cos());
            (
                lo_of(ca.min(cb), false).max(-1.0),
                hi_of(ca.max(cb), false).min(1.0),
            )
        } else {
            let ((al, ah), (bl, bh)) = (cos_point(a), cos_point(b));
            (al.min(bl), ah.max(bh))
        };
        let hi = if crosses(na, nb, 0) { 1.0 } else { hi_v };
        let lo = if crosses(na, nb, 2) { -1.0 } else { lo_v };
        Interval::raw(lo, hi)
    }

    /// `{tan x : x ∈ self}`: the whole line when the interval contains a pole
    /// (an odd multiple of π/2).
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let t = Interval::new(0.0, 1.0).unwrap().tan();
    /// assert!(t.inf() == 0.0 && t.contains(1f64.tan()));
    /// assert!(Interval::new(1.0, 2.0).unwrap().tan().is_entire());
    /// ```
    pub fn tan(self) -> Interval {
        if self.is_empty() {
            return self;
        }
        let (a, b) = (self.inf(), self.sup());
        if !(a.is_finite() && b.is_finite()) {
            return Interval::ENTIRE;
        }
        let Some((na, nb)) = quadrants(a, b) else {
            return Interval::ENTIRE;
        };
        if crosses(na, nb, 1) || crosses(na, nb, 3) {
            return Interval::ENTIRE;
        }
        match (tan_point(a), tan_point(b)) {
            (Some((lo, _)), Some((_, hi))) => Interval::checked(lo, hi),
            _ => Interval::ENTIRE,
        }
    }

    /// `{asin x : x ∈ self ∩ [-1, 1]}`.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let s = Interval::new(0.0, 2.0).unwrap().asin();
    /// assert!(s.inf() == 0.0 && s.contains(std::f64::consts::FRAC_PI_2));
    /// assert!(Interval::point(2.0).asin().is_empty());
    /// ```
    pub fn asin(self) -> Interval {
        let x = self.intersection(Interval::raw(-1.0, 1.0));
        if x.is_empty() {
            return x;
        }
        let (a, b) = (x.inf(), x.sup());
        Interval::raw(
            lo_of(a.asin(), a == 0.0).max(-HALF_PI_UP),
            hi_of(b.asin(), b == 0.0).min(HALF_PI_UP),
        )
    }

    /// `{acos x : x ∈ self ∩ [-1, 1]}`.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let c = Interval::new(-1.0, 1.0).unwrap().acos();
    /// assert!(c.inf() == 0.0 && c.contains(std::f64::consts::PI));
    /// ```
    pub fn acos(self) -> Interval {
        let x = self.intersection(Interval::raw(-1.0, 1.0));
        if x.is_empty() {
            return x;
        }
        let (a, b) = (x.inf(), x.sup());
        Interval::raw(
            lo_of(b.acos(), b == 1.0).max(0.0),
            hi_of(a.acos(), a == 1.0).min(PI_UP),
        )
    }

    /// `{atan x : x ∈ self}`.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let t = Interval::ENTIRE.atan();
    /// assert!(t.contains(std::f64::consts::FRAC_PI_2) && t.sup() < 1.5708);
    /// ```
    pub fn atan(self) -> Interval {
        if self.is_empty() {
            return self;
        }
        let (a, b) = (self.inf(), self.sup());
        Interval::raw(
            lo_of(a.atan(), a == 0.0).max(-HALF_PI_UP),
            hi_of(b.atan(), b == 0.0).min(HALF_PI_UP),
        )
    }

    /// `{atan2(y, x) : y ∈ self, x ∈ x_, (x, y) ≠ (0, 0)}` with values in
    /// `(-π, π]`, like `f64::atan2` (`self` is `y`). A box that meets the
    /// negative x-axis and the lower half-plane gives `[-π, π]`; the box
    /// `{(0, 0)}` gives the empty set.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let i = |a, b| Interval::new(a, b).unwrap();
    /// let t = i(1.0, 1.0).atan2(i(1.0, 1.0));
    /// assert!(t.contains(std::f64::consts::FRAC_PI_4));
    /// assert!(i(-1.0, 1.0).atan2(i(-1.0, -0.5)).contains(3.14159));
    /// assert!(Interval::ZERO.atan2(Interval::ZERO).is_empty());
    /// ```
    pub fn atan2(self, x: Interval) -> Interval {
        atan2(self, x)
    }

    /// `{|x| : x ∈ self}`.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// assert_eq!(Interval::new(-3.0, 2.0).unwrap().abs(), Interval::new(0.0, 3.0).unwrap());
    /// ```
    pub fn abs(self) -> Interval {
        if self.is_empty() {
            return self;
        }
        Interval::raw(self.mig(), self.mag())
    }

    /// `{min(x, y) : x ∈ self, y ∈ other}`.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let i = |a, b| Interval::new(a, b).unwrap();
    /// assert_eq!(i(0.0, 3.0).min(i(1.0, 2.0)), i(0.0, 2.0));
    /// ```
    pub fn min(self, other: Interval) -> Interval {
        if self.is_empty() || other.is_empty() {
            return Interval::EMPTY;
        }
        Interval::raw(self.inf().min(other.inf()), self.sup().min(other.sup()))
    }

    /// `{max(x, y) : x ∈ self, y ∈ other}`.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let i = |a, b| Interval::new(a, b).unwrap();
    /// assert_eq!(i(0.0, 3.0).max(i(1.0, 2.0)), i(1.0, 3.0));
    /// ```
    pub fn max(self, other: Interval) -> Interval {
        if self.is_empty() || other.is_empty() {
            return Interval::EMPTY;
        }
        Interval::raw(self.inf().max(other.inf()), self.sup().max(other.sup()))
    }
}

/// Lower and upper bounds of the angle of the point `(x, y) ≠ (0, 0)`, with
/// exact values on the axes.
#[inline]
fn angle_down(y: f64, x: f64) -> f64 {
    if y == 0.0 {
        if x > 0.0 {
            0.0
        } else {
            PI_DOWN
        }
    } else if x == 0.0 {
        if y > 0.0 {
            HALF_PI_DOWN
        } else {
            -HALF_PI_UP
        }
    } else {
        down(y.atan2(x)).max(-PI_UP)
    }
}

#[inline]
fn angle_up(y: f64, x: f64) -> f64 {
    if y == 0.0 {
        if x > 0.0 {
            0.0
        } else {
            PI_UP
        }
    } else if x == 0.0 {
        if y > 0.0 {
            HALF_PI_UP
        } else {
            -HALF_PI_DOWN
        }
    } else {
        up(y.atan2(x)).min(PI_UP)
    }
}

/// `atan2` over the box `y × x` (see [`Interval::atan2`]).
///
/// ```
/// use iavoid_interval::{atan2, Interval};
/// let i = |a, b| Interval::new(a, b).unwrap();
/// let t = atan2(i(0.0, 1.0), i(0.0, 1.0));
/// assert_eq!(t.inf(), 0.0);
/// assert!(t.contains(std::f64::consts::FRAC_PI_2) && t.sup() < 1.5708);
/// ```
pub fn atan2(y: Interval, x: Interval) -> Interval {
    if y.is_empty() || x.is_empty() {
        return Interval::EMPTY;
    }
    let (y1, y2, x1, x2) = (y.inf(), y.sup(), x.inf(), x.sup());
    if y1 > 0.0 {
        return upper_half(y1, y2, x1, x2);
    }
    if y2 < 0.0 {
        // θ(x, y) = −θ(x, −y) off the negative x-axis.
        return -upper_half(-y2, -y1, x1, x2);
    }
    // y1 ≤ 0 ≤ y2.
    if x1 > 0.0 {
        // Right half-plane: θ increases with y; extremes at the nearest x.
        return Interval::raw(angle_down(y1, x1), angle_up(y2, x1));
    }
    let full = Interval::raw(-PI_UP, PI_UP);
    if x2 < 0.0 {
        // Left half-plane, the box meets the negative x-axis (θ = π).
        return if y1 < 0.0 {
            full
        } else if y2 == 0.0 {
            Interval::raw(PI_DOWN, PI_UP)
        } else {
            Interval::raw(angle_down(y2, x2), PI_UP)
        };
    }
    // x1 ≤ 0 ≤ x2 and y1 ≤ 0 ≤ y2: the box contains the origin.
    if x1 < 0.0 && y1 < 0.0 {
        return full; // meets the negative x-axis and the third quadrant
    }
    let (y_neg, y_pos) = (y1 < 0.0, y2 > 0.0);
    let (x_neg, x_pos) = (x1 < 0.0, x2 > 0.0);
    // The angles present, as the hull of the reachable directions.
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let mut take = |l: f64, h: f64| {
        lo = lo.min(l);
        hi = hi.max(h);
    };
    if x_pos {
        take(0.0, 0.0); // positive x-axis
    }
    if x_neg {
        take(PI_DOWN, PI_UP); // negative x-axis (y1 = 0 here)
    }
    if y_pos {
        take(HALF_PI_DOWN, HALF_PI_UP);
        if x_pos {
            take(0.0, HALF_PI_UP); // first quadrant
        }
        if x_neg {
            take(HALF_PI_DOWN, PI_UP); // second quadrant
        }
    }
    if y_neg {
        take(-HALF_PI_UP, -HALF_PI_DOWN);
        if x_pos {
            take(-HALF_PI_UP, 0.0); // fourth quadrant (x1 = 0 here)
        }
    }
    Interval::checked(lo, hi)
}

/// `atan2` over a box with `y1 > 0` (the open upper half-plane).
fn upper_half(y1: f64, y2: f64, x1: f64, x2: f64) -> Interval {
    // θ decreases with x; in y it increases for x > 0 and decreases for x < 0.
    let lo = if x2 > 0.0 {
        angle_down(y1, x2)
    } else {
        angle_down(y2, x2)
    };
    let hi = if x1 < 0.0 {
        angle_up(y1, x1)
    } else {
        angle_up(y2, x1)
    };
    Interval::raw(lo.max(0.0), hi.min(PI_UP))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn i(a: f64, b: f64) -> Interval {
        Interval::new(a, b).unwrap()
    }

    #[test]
    fn quadrants_of_known_points() {
        assert_eq!(quadrant_fast(0.0), Some(0));
        assert_eq!(quadrant_fast(-0.1), Some(-1));
        assert_eq!(quadrant_fast(1.6), Some(1));
        assert_eq!(quadrant_fast(3.2), Some(2));
        assert_eq!(quadrant_fast(-1.6), Some(-2));
        assert_eq!(quadrant_fast(FRAC_PI_2), Some(0)); // RN(π/2) < π/2
        assert_eq!(quadrant_fast(HALF_PI_UP), Some(1));
        for x in [0.3, 2.0, 4.0, 5.0, 100.0, -7.0, 1e5] {
            assert_eq!(
                quadrant_fast(x).unwrap().rem_euclid(4),
                quadrant_mod4(x).unwrap(),
                "{x}"
            );
        }
    }

    #[test]
    fn slow_quadrants_agree_with_fast() {
        // A deterministic grid of pairs, including near multiples of π/2.
        let mut pts: Vec<f64> = (-80..=80).map(|k| k as f64 * 0.1).collect();
        pts.extend((-8..=8).flat_map(|k| {
            let m = k as f64 * FRAC_PI_2;
            [m.next_down(), m, m.next_up(), m + 1e-9, m - 1e-9]
        }));
        for &a in &pts {
            for &b in &pts {
                if a > b {
                    continue;
                }
                let fast = (quadrant_fast(a), quadrant_fast(b));
                let both = fast.0.zip(fast.1);
                assert_eq!(quadrants_fast(a, b), both, "{a} {b}");
                let Some((na, nb)) = both else { continue };
                let slow = quadrants_slow(a, b);
                if nb - na >= 4 {
                    assert!(slow.is_none_or(|(sa, sb)| sb - sa >= 4), "{a} {b}");
                } else {
                    let (sa, sb) = slow.unwrap_or_else(|| panic!("{a} {b} {na} {nb}"));
                    assert_eq!(
                        (sa.rem_euclid(4), sb - sa),
                        (na.rem_euclid(4), nb - na),
                        "{a} {b}"
                    );
                }
            }
        }
        let big = 1e17;
        let s = Interval::point(big).sin();
        assert!(s.contains(big.sin()) && s.wid() < 1e-14);
        assert_eq!(i(1e10, 1e10 + 10.0).sin(), i(-1.0, 1.0));
    }

    #[test]
    fn trig_extrema() {
        assert_eq!(i(1.0, 2.0).sin().sup(), 1.0);
        assert_eq!(i(4.0, 5.0).sin().inf(), -1.0);
        assert_eq!(i(3.0, 3.5).cos().inf(), -1.0);
        assert_eq!(i(-0.5, 0.5).cos().sup(), 1.0);
        let c = i(0.5, 1.0).cos();
        assert!(c.contains(1f64.cos()) && c.contains(0.5f64.cos()) && c.sup() < 1.0);
        assert!(i(-2.0, -1.0).tan().is_entire());
        assert!(!i(-1.0, 1.0).tan().is_entire());
    }

    #[test]
    fn atan2_cases() {
        let full = Interval::raw(-PI_UP, PI_UP);
        assert_eq!(i(-1.0, 1.0).atan2(i(-1.0, 1.0)), full);
        assert_eq!(
            i(0.0, 0.0).atan2(i(-2.0, -1.0)),
            Interval::raw(PI_DOWN, PI_UP)
        );
        assert_eq!(i(0.0, 0.0).atan2(i(1.0, 2.0)), i(0.0, 0.0));
        assert_eq!(i(0.0, 1.0).atan2(i(-1.0, 1.0)), i(0.0, PI_UP));
        assert_eq!(i(-1.0, 0.0).atan2(i(-1.0, 1.0)), full);
        assert_eq!(i(-1.0, 1.0).atan2(i(0.0, 1.0)), i(-HALF_PI_UP, HALF_PI_UP));
        assert_eq!(
            i(-1.0, 0.0).atan2(i(0.0, 0.0)),
            i(-HALF_PI_UP, -HALF_PI_DOWN)
        );
        let q = i(1.0, 2.0).atan2(i(1.0, 2.0));
        assert!(q.contains(0.5f64.atan()) && q.contains(2f64.atan()));
        let l = i(-2.0, -1.0).atan2(i(-2.0, -1.0));
        assert!(l.contains((-1.0f64).atan2(-2.0)) && l.contains((-2.0f64).atan2(-1.0)));
    }

    #[test]
    fn exp_log_edges() {
        assert_eq!(Interval::ENTIRE.exp(), i(0.0, f64::INFINITY));
        assert_eq!(i(1000.0, 1000.0).exp().sup(), f64::INFINITY);
        assert_eq!(i(-1000.0, -1000.0).exp().inf(), 0.0);
        assert_eq!(i(0.0, f64::INFINITY).ln(), Interval::ENTIRE);
        assert!(Interval::ZERO.ln().is_empty());
        assert_eq!(Interval::point(1.0).ln(), Interval::ZERO);
    }
}
