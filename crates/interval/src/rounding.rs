//! Directed rounding without touching the FPU rounding mode.
//!
//! Each operation is computed once in round-to-nearest; an error-free transform
//! (TwoSum for `+`, the FMA residual for `×`, `÷`, `√`) gives the sign of the
//! rounding error, and the result is stepped one ulp with `next_up`/`next_down`
//! only when the rounded value lies on the wrong side of the exact one. So a
//! bound is the correctly rounded (directed) value of the exact result.
//!
//! Edge cases:
//! * overflow: a finite operation that overflows to ±inf rounds toward zero to
//!   ±`f64::MAX` on the side where that is the correct directed rounding;
//! * underflow: below [`TINY`] the residual may not be representable, so the
//!   operands are scaled by a power of two (exact) until it is, or, when the
//!   exact result is far below the smallest subnormal, the sign alone decides;
//! * infinite operands give exact (infinite or zero) results; `0 × ∞` is never
//!   asked of these helpers (the interval layer treats it as 0, IEEE 1788).

use std::cmp::Ordering;

/// Below this magnitude a residual (product or quotient error) may fall under
/// the subnormal grid and so be unrepresentable: 2^-960.
pub(crate) const TINY: f64 = f64::from_bits(((1023 - 960) as u64) << 52);
/// 2^200, the exact scale used to lift tiny operands out of the subnormal range.
const SCALE_UP: f64 = f64::from_bits(((1023 + 200) as u64) << 52);
/// 2^100, the square root of [`SCALE_UP`].
const SCALE_UP_SQRT: f64 = f64::from_bits(((1023 + 100) as u64) << 52);

/// The error of `s = RN(a + b)`: `a + b = s + e` exactly, for finite `s`.
///
/// Fast2Sum (Dekker) on the operands ordered by magnitude: `z = s − big` is
/// exact and cannot overflow (it is representable), unlike Knuth's
/// branch-free TwoSum, whose `s − a` may overflow near `f64::MAX`.
#[inline(always)]
pub(crate) fn two_sum_err(a: f64, b: f64, s: f64) -> f64 {
    let (big, small) = if a.abs() >= b.abs() { (a, b) } else { (b, a) };
    small - (s - big)
}

/// Step `r` down when the exact value is below it.
#[inline(always)]
fn down_if(r: f64, exact_cmp_r: Ordering) -> f64 {
    if exact_cmp_r == Ordering::Less {
        r.next_down()
    } else {
        r
    }
}

/// Step `r` up when the exact value is above it.
#[inline(always)]
fn up_if(r: f64, exact_cmp_r: Ordering) -> f64 {
    if exact_cmp_r == Ordering::Greater {
        r.next_up()
    } else {
        r
    }
}

/// How the exact value compares with `f64::MAX` / `-f64::MAX` when a finite
/// operation overflowed to `r = ±inf`.
#[inline(always)]
fn overflow_down(r: f64) -> f64 {
    if r > 0.0 {
        f64::MAX
    } else {
        f64::NEG_INFINITY
    }
}

#[inline(always)]
fn overflow_up(r: f64) -> f64 {
    if r > 0.0 {
        f64::INFINITY
    } else {
        -f64::MAX
    }
}

/// Compare the exact `a + b` with `s = RN(a + b)` (finite operands, finite `s`).
#[inline(always)]
fn sum_cmp(a: f64, b: f64, s: f64) -> Ordering {
    let e = two_sum_err(a, b, s);
    e.partial_cmp(&0.0).unwrap_or(Ordering::Equal)
}

/// `a + b` rounded toward −∞.
#[inline]
pub(crate) fn add_down(a: f64, b: f64) -> f64 {
    let s = a + b;
    if s.is_finite() {
        down_if(s, sum_cmp(a, b, s))
    } else if a.is_finite() && b.is_finite() {
        overflow_down(s)
    } else {
        s
    }
}

/// `a + b` rounded toward +∞.
#[inline]
pub(crate) fn add_up(a: f64, b: f64) -> f64 {
    let s = a + b;
    if s.is_finite() {
        up_if(s, sum_cmp(a, b, s))
    } else if a.is_finite() && b.is_finite() {
        overflow_up(s)
    } else {
        s
    }
}

/// `a − b` rounded toward −∞.
#[inline]
pub(crate) fn sub_down(a: f64, b: f64) -> f64 {
    add_down(a, -b)
}

/// `a − b` rounded toward +∞.
#[inline]
pub(crate) fn sub_up(a: f64, b: f64) -> f64 {
    add_up(a, -b)
}

/// Compare the exact `a · b` with `p = RN(a · b)`, for finite nonzero `a`, `b`
/// and finite `p`.
#[inline(always)]
fn prod_cmp(a: f64, b: f64, p: f64) -> Ordering {
    if p.abs() >= TINY {
        // The residual a·b − p is a multiple of ulp(a)·ulp(b) ≥ 2^-1074 here,
        // so FMA computes it exactly.
        let e = a.mul_add(b, -p);
        e.partial_cmp(&0.0).unwrap_or(Ordering::Equal)
    } else {
        prod_cmp_tiny(a, b, p)
    }
}

/// [`prod_cmp`] for a product below [`TINY`]. The smaller operand is at most
/// 2^-480 in magnitude, so scaling it by 2^200 is exact, as is `p · 2^200`.
/// The scaled product `q + e` (TwoProd) is then exact, and `q − p·2^200` is
/// exact too (Sterbenz: both approximate the same value within a factor 2, or
/// `p = 0`), so the comparison reduces to comparing two doubles.
#[cold]
fn prod_cmp_tiny(a: f64, b: f64, p: f64) -> Ordering {
    let (small, big) = if a.abs() <= b.abs() { (a, b) } else { (b, a) };
    let small_s = small * SCALE_UP;
    let q = small_s * big;
    if q.abs() < TINY {
        // |a·b| < 2^-1160, far below half the smallest subnormal: p is ±0 and
        // the exact product lies strictly on the side of its own sign.
        return if (a < 0.0) != (b < 0.0) {
            Ordering::Less
        } else {
            Ordering::Greater
        };
    }
    let e = small_s.mul_add(big, -q);
    let d = q - p * SCALE_UP;
    // exact·2^200 − p·2^200 = d + e, whose sign is that of d − (−e).
    d.partial_cmp(&-e).unwrap_or(Ordering::Equal)
}

/// `a · b` rounded toward −∞; `0 · x = 0` for every `x` (incl. ±inf).
#[inline]
pub(crate) fn mul_down(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        return 0.0;
    }
    let p = a * b;
    if p.is_finite() {
        down_if(p, prod_cmp(a, b, p))
    } else if a.is_finite() && b.is_finite() {
        overflow_down(p)
    } else {
        p
    }
}

/// `a · b` rounded toward +∞; `0 · x = 0` for every `x` (incl. ±inf).
#[inline]
pub(crate) fn mul_up(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        return 0.0;
    }
    let p = a * b;
    if p.is_finite() {
        up_if(p, prod_cmp(a, b, p))
    } else if a.is_finite() && b.is_finite() {
        overflow_up(p)
    } else {
        p
    }
}

/// Compare the exact `a / b` with `q = RN(a / b)`, for finite `a`, finite
/// nonzero `b`, finite `q`.
#[inline(always)]
fn quot_cmp(a: f64, b: f64, q: f64) -> Ordering {
    if a == 0.0 {
        return Ordering::Equal;
    }
    if q.abs() >= TINY && a.abs() >= TINY {
        // r = a − q·b is exactly representable (its grid is ≥ 2^-1074 here),
        // and a/b − q has the sign of r·b.
        let r = (-q).mul_add(b, a);
        let c = r.partial_cmp(&0.0).unwrap_or(Ordering::Equal);
        if b < 0.0 {
            c.reverse()
        } else {
            c
        }
    } else {
        quot_cmp_tiny(a, b, q)
    }
}

/// [`quot_cmp`] when `a` or the quotient is tiny: compare `(a·2^200) / b`
/// with `q·2^200`. Both scalings are exact (here |a| < 2^64 or |a| < 2^-960,
/// so |a·2^200| < 2^264 and |q·2^200| < 2^314). After scaling, a nonzero
/// residual `a·2^200 − q·2^200·b` lies on a grid coarser than 2^-1074 (either
/// `q = 0` and it is `a·2^200`, or both terms are normal and of similar size),
/// so the FMA's correctly rounded residual cannot round to zero and its sign is
/// exact.
#[cold]
fn quot_cmp_tiny(a: f64, b: f64, q: f64) -> Ordering {
    let r = (-(q * SCALE_UP)).mul_add(b, a * SCALE_UP);
    let c = r.partial_cmp(&0.0).unwrap_or(Ordering::Equal);
    if b < 0.0 {
        c.reverse()
    } else {
        c
    }
}

/// `a / b` rounded toward −∞, for `b ≠ 0` and not both infinite.
#[inline]
pub(crate) fn div_down(a: f64, b: f64) -> f64 {
    let q = a / b;
    if q.is_finite() {
        if a.is_finite() && b.is_finite() {
            down_if(q, quot_cmp(a, b, q))
        } else {
            q // x / ±inf = ±0 exactly in the limit sense
        }
    } else if a.is_finite() && b.is_finite() {
        overflow_down(q)
    } else {
        q
    }
}

/// `a / b` rounded toward +∞, for `b ≠ 0` and not both infinite.
#[inline]
pub(crate) fn div_up(a: f64, b: f64) -> f64 {
    let q = a / b;
    if q.is_finite() {
        if a.is_finite() && b.is_finite() {
            up_if(q, quot_cmp(a, b, q))
        } else {
            q
        }
    } else if a.is_finite() && b.is_finite() {
        overflow_up(q)
    } else {
        q
    }
}

/// Compare the exact `√x` with `s = RN(√x)` for finite `x > 0`.
#[inline(always)]
fn sqrt_cmp(x: f64, s: f64) -> Ordering {
    if x >= TINY {
        // x − s² is exactly representable; √x > s ⇔ x > s².
        let r = (-s).mul_add(s, x);
        r.partial_cmp(&0.0).unwrap_or(Ordering::Equal)
    } else {
        // √(x·2^200) = √x·2^100: compare in the scaled domain (exact scalings).
        let xs = x * SCALE_UP;
        let ss = s * SCALE_UP_SQRT;
        let r = (-ss).mul_add(ss, xs);
        r.partial_cmp(&0.0).unwrap_or(Ordering::Equal)
    }
}

/// `√x` rounded toward −∞, for `x ≥ 0` (incl. +inf).
#[inline]
pub(crate) fn sqrt_down(x: f64) -> f64 {
    let s = x.sqrt();
    if x > 0.0 && x.is_finite() {
        down_if(s, sqrt_cmp(x, s))
    } else {
        s
    }
}

/// `√x` rounded toward +∞, for `x ≥ 0` (incl. +inf).
#[inline]
pub(crate) fn sqrt_up(x: f64) -> f64 {
    let s = x.sqrt();
    if x > 0.0 && x.is_finite() {
        up_if(s, sqrt_cmp(x, s))
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_results_are_not_stepped() {
        assert_eq!(add_down(1.0, 2.0), 3.0);
        assert_eq!(add_up(1.0, 2.0), 3.0);
        assert_eq!(mul_down(3.0, 0.5), 1.5);
        assert_eq!(div_up(1.0, 4.0), 0.25);
        assert_eq!(sqrt_down(4.0), 2.0);
        assert_eq!(sqrt_up(4.0), 2.0);
    }

    #[test]
    fn inexact_results_bracket() {
        let lo = div_down(1.0, 3.0);
        let hi = div_up(1.0, 3.0);
        assert_eq!(lo.next_up(), hi);
        assert!(lo * 3.0 <= 1.0);
        let lo = add_down(1.0, 1e-30);
        let hi = add_up(1.0, 1e-30);
        assert_eq!((lo, hi), (1.0, 1.0f64.next_up()));
    }

    #[test]
    fn sums_near_max_are_stepped() {
        // Knuth's TwoSum overflows on this one (s − a exceeds MAX).
        let (a, b) = (4.2222968842890865e307, -f64::MAX);
        let (lo, hi) = (add_down(a, b), add_up(a, b));
        assert_eq!(lo.next_up(), hi);
        assert!(lo < a + b || hi > a + b);
    }

    #[test]
    fn overflow_rounds_toward_max() {
        assert_eq!(add_down(f64::MAX, f64::MAX), f64::MAX);
        assert_eq!(add_up(f64::MAX, f64::MAX), f64::INFINITY);
        assert_eq!(mul_up(-f64::MAX, 2.0), -f64::MAX);
        assert_eq!(mul_down(-f64::MAX, 2.0), f64::NEG_INFINITY);
    }

    #[test]
    fn subnormal_products_are_tight() {
        let tiny = f64::from_bits(1); // 2^-1074
        assert_eq!(mul_down(tiny, 0.5), 0.0);
        assert_eq!(mul_up(tiny, 0.5), tiny);
        assert_eq!(mul_down(f64::MIN_POSITIVE, 0.5), f64::MIN_POSITIVE / 2.0);
        assert_eq!(mul_up(f64::MIN_POSITIVE, 0.5), f64::MIN_POSITIVE / 2.0);
        assert_eq!(mul_up(1e-200, 1e-200), tiny);
        assert_eq!(mul_down(1e-200, 1e-200), 0.0);
        assert_eq!(mul_down(-1e-200, 1e-200), -tiny);
        assert_eq!(div_up(tiny, 3.0), tiny);
        assert_eq!(div_down(tiny, 3.0), 0.0);
        assert_eq!(div_down(tiny * 4.0, 2.0), tiny * 2.0);
        assert_eq!(sqrt_down(tiny * 4.0), sqrt_up(tiny * 4.0));
    }
}
