//! `+ − × ÷`, negation, `sqr`, `sqrt`, with `Interval` and `f64` operands, and
//! the `std::ops` / `num_traits` impls that let nalgebra compute with
//! [`crate::IVec`].
//!
//! Every bound is the exact result rounded outward by [`crate::rounding`], so
//! each bound is the tightest `f64` (the exact hull rounded outward).

use crate::rounding::{
    add_down, add_up, div_down, div_down_g, div_up, div_up_g, mul_down_g, mul_up_g, pred_if,
    prod_err, prod_fast, quot_dir, quot_fast, sel, sqrt_down_g, sqrt_res, sqrt_up_g, succ_if,
    two_sum_err_small, HAS_FMA, SPLIT_LIMIT, SUM_LIMIT, TINY,
};
use crate::Interval;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

impl Interval {
    /// `x + y`.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let x = Interval::new(0.1, 0.2).unwrap().add(Interval::point(1.0));
    /// assert!(x.inf() <= 1.1 && 1.2 <= x.sup());
    /// ```
    #[inline]
    #[allow(clippy::should_implement_trait)]
    pub fn add(self, y: Interval) -> Interval {
        add_bounds(self.inf(), self.sup(), y.inf(), y.sup())
    }

    /// `x − y`.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let x = Interval::new(1.0, 2.0).unwrap();
    /// assert_eq!(x.sub(x), Interval::new(-1.0, 1.0).unwrap());
    /// ```
    #[inline]
    #[allow(clippy::should_implement_trait)]
    pub fn sub(self, y: Interval) -> Interval {
        // x − y = x + (−y); negating the bounds is exact (and keeps an empty
        // y's (+inf, −inf) pair).
        add_bounds(self.inf(), self.sup(), -y.sup(), -y.inf())
    }

    /// `x × y`, with `0 × ∞ = 0` (IEEE 1788 set-based: `[0,0] × entire = [0,0]`).
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let x = Interval::new(1.0, 2.0).unwrap() * Interval::new(-1.0, 3.0).unwrap();
    /// assert_eq!(x, Interval::new(-2.0, 6.0).unwrap());
    /// assert_eq!(Interval::ZERO * Interval::ENTIRE, Interval::ZERO);
    /// ```
    #[inline]
    #[allow(clippy::should_implement_trait)]
    pub fn mul(self, y: Interval) -> Interval {
        mul_impl::<HAS_FMA>(self, y)
    }

    /// `x ÷ y`: the hull of `{a/b : a ∈ x, b ∈ y, b ≠ 0}`. Division by an
    /// interval containing 0 gives a half-line or the whole line; `x / [0,0]`
    /// is empty.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let i = |a, b| Interval::new(a, b).unwrap();
    /// assert_eq!(i(1.0, 2.0) / i(0.0, 1.0), i(1.0, f64::INFINITY));
    /// assert_eq!(i(1.0, 2.0) / i(-1.0, 1.0), Interval::ENTIRE);
    /// assert!((i(1.0, 2.0) / Interval::ZERO).is_empty());
    /// ```
    #[inline]
    #[allow(clippy::should_implement_trait)]
    pub fn div(self, y: Interval) -> Interval {
        div_impl::<HAS_FMA>(self, y)
    }

    /// `-x`.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// assert_eq!(-Interval::new(1.0, 2.0).unwrap(), Interval::new(-2.0, -1.0).unwrap());
    /// ```
    #[inline]
    #[allow(clippy::should_implement_trait)]
    pub fn neg(self) -> Interval {
        if self.is_empty() {
            return self;
        }
        Interval::raw(-self.sup(), -self.inf())
    }

    /// `1 / x`.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// assert_eq!(Interval::new(2.0, 4.0).unwrap().recip(), Interval::new(0.25, 0.5).unwrap());
    /// ```
    #[inline]
    pub fn recip(self) -> Interval {
        Interval::ONE.div(self)
    }

    /// `{x² : x ∈ self}` (tighter than `x × x`: the lower bound is 0 when
    /// the interval contains 0).
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// assert_eq!(Interval::new(-1.0, 2.0).unwrap().sqr(), Interval::new(0.0, 4.0).unwrap());
    /// ```
    #[inline]
    pub fn sqr(self) -> Interval {
        sqr_impl::<HAS_FMA>(self)
    }

    /// `{√x : x ∈ self, x ≥ 0}` (empty when the interval is negative).
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// assert_eq!(Interval::new(-1.0, 4.0).unwrap().sqrt(), Interval::new(0.0, 2.0).unwrap());
    /// assert!(Interval::new(-2.0, -1.0).unwrap().sqrt().is_empty());
    /// ```
    #[inline]
    pub fn sqrt(self) -> Interval {
        sqrt_impl::<HAS_FMA>(self)
    }
}

/// The four corner products of `[a0, a1] × [b0, b1]`, each rounded down and
/// up exactly (FMA or Dekker residual, then a float-only one-ulp step), the
/// bounds being their min and max; `None` off the fast range (empty or
/// infinite bounds, `0·∞`, tiny or huge products). The lanes are independent and
/// branch-free, so the compiler vectorises them (4 lanes with AVX).
#[inline(always)]
fn mul_fast<const FMA: bool>(a0: f64, a1: f64, b0: f64, b1: f64) -> Option<Interval> {
    let a = [a0, a0, a1, a1];
    let b = [b0, b1, b0, b1];
    let mut lo = [0.0; 4];
    let mut hi = [0.0; 4];
    let mut fast = [false; 4];
    for k in 0..4 {
        let p = a[k] * b[k];
        let e = prod_err::<FMA>(a[k], b[k], p);
        // An exact zero (a zero factor, the other finite) needs no step.
        let zero = ((a[k] == 0.0) | (b[k] == 0.0)) & (p == 0.0);
        fast[k] = prod_fast::<FMA>(a[k], b[k], p) | zero;
        lo[k] = pred_if(p, e < 0.0);
        hi[k] = succ_if(p, e > 0.0);
    }
    if !(fast[0] & fast[1] & fast[2] & fast[3]) {
        return None;
    }
    Some(Interval::raw(
        min2(min2(lo[0], lo[1]), min2(lo[2], lo[3])),
        max2(max2(hi[0], hi[1]), max2(hi[2], hi[3])),
    ))
}

/// [`mul_fast`], as AVX vector code when the target has AVX and FMA (the
/// `FMA` instantiation; the Dekker one stays portable for the tests).
#[inline(always)]
fn mul_fast_dispatch<const FMA: bool>(a0: f64, a1: f64, b0: f64, b1: f64) -> Option<Interval> {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx", target_feature = "fma"))]
    if FMA {
        return crate::mul_avx::mul_fast_avx(a0, a1, b0, b1);
    }
    mul_fast::<FMA>(a0, a1, b0, b1)
}

/// `min` for non-NaN operands (one `minsd`; `f64::min` adds NaN handling).
#[inline(always)]
fn min2(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// `max` for non-NaN operands.
#[inline(always)]
fn max2(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

#[inline(always)]
fn mul_impl<const FMA: bool>(x: Interval, y: Interval) -> Interval {
    let (a0, a1, b0, b1) = (x.inf(), x.sup(), y.inf(), y.sup());
    match mul_fast_dispatch::<FMA>(a0, a1, b0, b1) {
        Some(r) => r,
        None => mul_general::<FMA>(a0, a1, b0, b1),
    }
}

/// [`mul_impl`] off its fast path: empty operands, zero or infinite bounds,
/// tiny or huge products, and both operands straddling 0.
#[inline(never)]
fn mul_general<const FMA: bool>(a0: f64, a1: f64, b0: f64, b1: f64) -> Interval {
    if a0 > a1 || b0 > b1 {
        return Interval::EMPTY;
    }
    let k = 3 * sign_class(a0, a1) + sign_class(b0, b1);
    let (a, b) = ([a0, a1], [b0, b1]);
    if k == 8 {
        // Both straddle 0: two candidates per bound.
        return Interval::raw(
            mul_down_g::<FMA>(a0, b1).min(mul_down_g::<FMA>(a1, b0)),
            mul_up_g::<FMA>(a0, b0).max(mul_up_g::<FMA>(a1, b1)),
        );
    }
    let (i, j, m, n) = MUL_CASES[k];
    Interval::raw(mul_down_g::<FMA>(a[i], b[j]), mul_up_g::<FMA>(a[m], b[n]))
}

/// `[a0, a1] + [b0, b1]`. Fast path: all bounds below 2^1021 (so no
/// overflow and Knuth's TwoSum is exact) and each sum either exact or not
/// tiny (so the float-only step applies); both lanes branch-free.
#[inline(always)]
fn add_bounds(a0: f64, a1: f64, b0: f64, b1: f64) -> Interval {
    let (s0, s1) = (a0 + b0, a1 + b1);
    let e0 = two_sum_err_small(a0, b0, s0);
    let e1 = two_sum_err_small(a1, b1, s1);
    let big = max2(max2(a0.abs(), b0.abs()), max2(a1.abs(), b1.abs()));
    let ok0 = (s0.abs() >= TINY) | (e0 == 0.0);
    let ok1 = (s1.abs() >= TINY) | (e1 == 0.0);
    if (big < SUM_LIMIT) & ok0 & ok1 {
        // No −0 bound: s0 = −0 only for a0 = b0 = −0 (round to nearest),
        // and no operand bound is −0 (a negated +0 is, but then the other
        // is not); a stepped bound is ≥ TINY in magnitude; succ_if's `+ 0`
        // folds s1 = −0.
        Interval::raw_signed(pred_if(s0, e0 < 0.0), succ_if(s1, e1 > 0.0))
    } else {
        add_general(a0, a1, b0, b1)
    }
}

/// [`add_bounds`] off the fast path: empty or unbounded operands, huge or
/// tiny inexact sums.
#[inline(never)]
fn add_general(a0: f64, a1: f64, b0: f64, b1: f64) -> Interval {
    if a0 > a1 || b0 > b1 {
        return Interval::EMPTY;
    }
    Interval::raw(add_down(a0, b0), add_up(a1, b1))
}

#[inline(always)]
fn div_impl<const FMA: bool>(x: Interval, y: Interval) -> Interval {
    let (a0, a1, b0, b1) = (x.inf(), x.sup(), y.inf(), y.sup());
    // For 0 ∉ y, the corners giving each bound (DIV_CASES as selects).
    let yneg = b1 < 0.0;
    let lo_x = sel(yneg, a1, a0);
    let lo_y = sel((yneg & (a1 > 0.0)) | (!yneg & (a0 >= 0.0)), b1, b0);
    let hi_x = sel(yneg, a0, a1);
    let hi_y = sel((yneg & (a0 < 0.0)) | (!yneg & (a1 <= 0.0)), b1, b0);
    let (ql, qh) = (lo_x / lo_y, hi_x / hi_y);
    // A zero numerator gives an exact 0 (residual 0, no step). An empty x
    // fails both tests (infinite bounds), an empty y the `b0 ≤ b1` test.
    let ok_l = quot_fast(lo_x, lo_y, ql) | (lo_x == 0.0);
    let ok_h = quot_fast(hi_x, hi_y, qh) | (hi_x == 0.0);
    let nonzero = ((b0 > 0.0) | yneg) & (b0 <= b1);
    if nonzero & ok_l & ok_h {
        Interval::raw(
            pred_if(ql, quot_dir::<FMA>(lo_x, lo_y, ql) < 0.0),
            succ_if(qh, quot_dir::<FMA>(hi_x, hi_y, qh) > 0.0),
        )
    } else {
        div_general::<FMA>(x, y)
    }
}

#[inline(never)]
fn div_general<const FMA: bool>(x: Interval, y: Interval) -> Interval {
    if x.is_empty() || y.is_empty() {
        return Interval::EMPTY;
    }
    let a = [x.inf(), x.sup()];
    let b = [y.inf(), y.sup()];
    let bk = if b[0] > 0.0 {
        0
    } else if b[1] < 0.0 {
        1
    } else {
        return div_by_zero_straddling(a[0], a[1], b[0], b[1]);
    };
    let (i, j, m, n) = DIV_CASES[3 * bk + sign_class(a[0], a[1])];
    Interval::raw(div_down_g::<FMA>(a[i], b[j]), div_up_g::<FMA>(a[m], b[n]))
}

#[inline(always)]
fn sqr_impl<const FMA: bool>(x: Interval) -> Interval {
    let (a0, a1) = (x.inf(), x.sup());
    let (p0, p1) = (a0 * a0, a1 * a1);
    // A zero bound squares to an exact 0 (e = 0, no step).
    let ok0 = prod_fast::<FMA>(a0, a0, p0) | (a0 == 0.0);
    let ok1 = prod_fast::<FMA>(a1, a1, p1) | (a1 == 0.0);
    if !(ok0 & ok1) {
        return sqr_general::<FMA>(x);
    }
    let (e0, e1) = (prod_err::<FMA>(a0, a0, p0), prod_err::<FMA>(a1, a1, p1));
    let lo = min2(pred_if(p0, e0 < 0.0), pred_if(p1, e1 < 0.0));
    let hi = max2(succ_if(p0, e0 > 0.0), succ_if(p1, e1 > 0.0));
    let straddles = (a0 < 0.0) & (a1 > 0.0);
    Interval::raw(if straddles { 0.0 } else { lo }, hi)
}

/// [`sqr_impl`] off the fast path (empty, unbounded, tiny or huge).
#[inline(never)]
fn sqr_general<const FMA: bool>(x: Interval) -> Interval {
    if x.is_empty() {
        return x;
    }
    let (a1, a2) = (x.inf(), x.sup());
    if a1 >= 0.0 {
        Interval::raw(mul_down_g::<FMA>(a1, a1), mul_up_g::<FMA>(a2, a2))
    } else if a2 <= 0.0 {
        Interval::raw(mul_down_g::<FMA>(a2, a2), mul_up_g::<FMA>(a1, a1))
    } else {
        Interval::raw(0.0, mul_up_g::<FMA>(a1, a1).max(mul_up_g::<FMA>(a2, a2)))
    }
}

#[inline(always)]
fn sqrt_impl<const FMA: bool>(x: Interval) -> Interval {
    let (a0, a1) = (x.inf(), x.sup());
    let fast = TINY..SPLIT_LIMIT;
    // √0 = 0 exactly (residual 0, no step).
    if !((fast.contains(&a0) | (a0 == 0.0)) & fast.contains(&a1)) {
        return sqrt_general::<FMA>(x);
    }
    let (s0, s1) = (a0.sqrt(), a1.sqrt());
    // √a − s has the sign of a − s² = d − e.
    let (d0, e0) = sqrt_res::<FMA>(a0, s0);
    let (d1, e1) = sqrt_res::<FMA>(a1, s1);
    Interval::raw(pred_if(s0, d0 < e0), succ_if(s1, d1 > e1))
}

/// [`sqrt_impl`] off the fast path (empty, zero, negative, tiny, huge or
/// unbounded bounds).
#[inline(never)]
fn sqrt_general<const FMA: bool>(x: Interval) -> Interval {
    if x.is_empty() || x.sup() < 0.0 {
        return Interval::EMPTY;
    }
    Interval::raw(
        sqrt_down_g::<FMA>(x.inf().max(0.0)),
        sqrt_up_g::<FMA>(x.sup()),
    )
}

/// 0 for `[lo, hi] ≥ 0`, 1 for `≤ 0` (not both), 2 when it straddles 0;
/// computed without branches.
#[inline(always)]
fn sign_class(lo: f64, hi: f64) -> usize {
    (lo < 0.0) as usize * (1 + (hi > 0.0) as usize) // bounds are never NaN
}

/// For `3·class(x) + class(y)` (except both straddling): the bound indices
/// `(i, j, m, n)` with `inf = x[i]·y[j]` and `sup = x[m]·y[n]`.
const MUL_CASES: [(usize, usize, usize, usize); 8] = [
    (0, 0, 1, 1), // x ≥ 0, y ≥ 0
    (1, 0, 0, 1), // x ≥ 0, y ≤ 0
    (1, 0, 1, 1), // x ≥ 0, y ∋ 0
    (0, 1, 1, 0), // x ≤ 0, y ≥ 0
    (1, 1, 0, 0), // x ≤ 0, y ≤ 0
    (0, 1, 0, 0), // x ≤ 0, y ∋ 0
    (0, 1, 1, 1), // x ∋ 0, y ≥ 0
    (1, 0, 0, 0), // x ∋ 0, y ≤ 0
];

/// For `3·[y < 0] + class(x)` with `0 ∉ y`: `(i, j, m, n)` with
/// `inf = x[i]/y[j]` and `sup = x[m]/y[n]`.
const DIV_CASES: [(usize, usize, usize, usize); 6] = [
    (0, 1, 1, 0), // y > 0, x ≥ 0
    (0, 0, 1, 1), // y > 0, x ≤ 0
    (0, 0, 1, 0), // y > 0, x ∋ 0
    (1, 1, 0, 0), // y < 0, x ≥ 0
    (1, 0, 0, 1), // y < 0, x ≤ 0
    (1, 1, 0, 1), // y < 0, x ∋ 0
];

/// `[a1, a2] / [b1, b2]` when `b1 ≤ 0 ≤ b2`: the hull of the quotients over
/// `b ≠ 0` (one half-line, or the whole line when both signs of `b` or of `a`
/// occur).
#[cold]
fn div_by_zero_straddling(a1: f64, a2: f64, b1: f64, b2: f64) -> Interval {
    let inf = f64::INFINITY;
    if b1 == 0.0 && b2 == 0.0 {
        return Interval::EMPTY;
    }
    if a1 == 0.0 && a2 == 0.0 {
        return Interval::ZERO;
    }
    if (a1 < 0.0 && 0.0 < a2) || (b1 < 0.0 && 0.0 < b2) {
        return Interval::ENTIRE;
    }
    if a1 >= 0.0 {
        // a ≥ 0 (a2 > 0) over b = [0, b2] or [b1, 0].
        if b1 == 0.0 {
            Interval::raw(div_down(a1, b2), inf)
        } else {
            Interval::raw(-inf, div_up(a1, b1))
        }
    } else if b1 == 0.0 {
        // a ≤ 0 (a1 < 0) over b = [0, b2].
        Interval::raw(-inf, div_up(a2, b2))
    } else {
        Interval::raw(div_down(a2, b1), inf)
    }
}

macro_rules! binary_op {
    ($Trait:ident, $method:ident, $AssignTrait:ident, $assign:ident) => {
        impl $Trait for Interval {
            type Output = Interval;
            #[inline]
            fn $method(self, y: Interval) -> Interval {
                Interval::$method(self, y)
            }
        }
        impl $Trait<f64> for Interval {
            type Output = Interval;
            /// The `f64` operand is the point interval (empty for NaN/±inf).
            #[inline]
            fn $method(self, y: f64) -> Interval {
                Interval::$method(self, Interval::point(y))
            }
        }
        impl $Trait<Interval> for f64 {
            type Output = Interval;
            /// The `f64` operand is the point interval (empty for NaN/±inf).
            #[inline]
            fn $method(self, y: Interval) -> Interval {
                Interval::$method(Interval::point(self), y)
            }
        }
        impl $Trait<&Interval> for Interval {
            type Output = Interval;
            #[inline]
            fn $method(self, y: &Interval) -> Interval {
                Interval::$method(self, *y)
            }
        }
        impl $Trait<Interval> for &Interval {
            type Output = Interval;
            #[inline]
            fn $method(self, y: Interval) -> Interval {
                Interval::$method(*self, y)
            }
        }
        impl $Trait<&Interval> for &Interval {
            type Output = Interval;
            #[inline]
            fn $method(self, y: &Interval) -> Interval {
                Interval::$method(*self, *y)
            }
        }
        impl $AssignTrait for Interval {
            #[inline]
            fn $assign(&mut self, y: Interval) {
                *self = Interval::$method(*self, y);
            }
        }
        impl $AssignTrait<f64> for Interval {
            #[inline]
            fn $assign(&mut self, y: f64) {
                *self = Interval::$method(*self, Interval::point(y));
            }
        }
    };
}

binary_op!(Add, add, AddAssign, add_assign);
binary_op!(Sub, sub, SubAssign, sub_assign);
binary_op!(Mul, mul, MulAssign, mul_assign);
binary_op!(Div, div, DivAssign, div_assign);

impl Neg for Interval {
    type Output = Interval;
    #[inline]
    fn neg(self) -> Interval {
        Interval::neg(self)
    }
}

impl Neg for &Interval {
    type Output = Interval;
    #[inline]
    fn neg(self) -> Interval {
        Interval::neg(*self)
    }
}

impl std::iter::Sum for Interval {
    fn sum<I: Iterator<Item = Interval>>(iter: I) -> Interval {
        iter.fold(Interval::ZERO, Interval::add)
    }
}

impl std::iter::Product for Interval {
    fn product<I: Iterator<Item = Interval>>(iter: I) -> Interval {
        iter.fold(Interval::ONE, Interval::mul)
    }
}

impl num_traits::Zero for Interval {
    fn zero() -> Interval {
        Interval::ZERO
    }
    fn is_zero(&self) -> bool {
        *self == Interval::ZERO
    }
}

impl num_traits::One for Interval {
    fn one() -> Interval {
        Interval::ONE
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn i(a: f64, b: f64) -> Interval {
        Interval::new(a, b).unwrap()
    }

    const INF: f64 = f64::INFINITY;

    #[test]
    fn exact_results_are_points() {
        assert_eq!(i(1.0, 2.0) + i(3.0, 4.0), i(4.0, 6.0));
        assert_eq!(i(1.0, 2.0) * 2.0, i(2.0, 4.0));
        assert_eq!(3.0 - i(1.0, 2.0), i(1.0, 2.0));
        assert_eq!(i(1.0, 2.0) / i(2.0, 4.0), i(0.25, 1.0));
    }

    #[test]
    fn inexact_results_are_one_ulp_wide() {
        let x = Interval::point(1.0) / 3.0;
        assert_eq!(x.inf().next_up(), x.sup());
        let y = Interval::point(0.1) + 0.2;
        assert!(y.contains(0.30000000000000004) && y.inf() < y.sup());
        assert_eq!(y.inf().next_up(), y.sup());
    }

    #[test]
    fn infinities_and_zero_times_infinity() {
        assert_eq!(i(0.0, 0.0) * Interval::ENTIRE, i(0.0, 0.0));
        assert_eq!(i(0.0, 1.0) * i(1.0, INF), i(0.0, INF));
        assert_eq!(i(-1.0, 0.0) * i(1.0, INF), i(-INF, 0.0));
        let r = i(1.0, 2.0) / i(3.0, INF);
        assert_eq!(r.inf(), 0.0);
        assert!(r.sup() >= 2.0 / 3.0 && r.sup().next_down() <= 2.0 / 3.0);
        assert_eq!(Interval::ENTIRE + Interval::ENTIRE, Interval::ENTIRE);
        assert_eq!(i(f64::MAX, f64::MAX) + f64::MAX, i(f64::MAX, INF));
    }

    #[test]
    fn division_by_zero_straddling() {
        assert_eq!(i(1.0, 2.0) / i(0.0, 1.0), i(1.0, INF));
        assert_eq!(i(1.0, 2.0) / i(-1.0, 0.0), i(-INF, -1.0));
        assert_eq!(i(-2.0, -1.0) / i(0.0, 1.0), i(-INF, -1.0));
        assert_eq!(i(-2.0, -1.0) / i(-1.0, 0.0), i(1.0, INF));
        assert_eq!(i(1.0, 2.0) / i(-1.0, 1.0), Interval::ENTIRE);
        assert_eq!(i(-1.0, 2.0) / i(0.0, 1.0), Interval::ENTIRE);
        assert!((i(1.0, 2.0) / i(0.0, 0.0)).is_empty());
        assert!((i(0.0, 0.0) / i(0.0, 0.0)).is_empty());
        assert_eq!(i(0.0, 0.0) / i(-1.0, 1.0), i(0.0, 0.0));
        assert_eq!(i(0.0, 3.0) / i(0.0, 1.0), i(0.0, INF));
        assert_eq!(i(0.0, 3.0) / i(-1.0, 0.0), i(-INF, 0.0));
        assert_eq!(i(-3.0, 0.0) / i(0.0, 1.0), i(-INF, 0.0));
        assert_eq!(i(-3.0, 0.0) / i(-1.0, 0.0), i(0.0, INF));
        assert_eq!(i(0.0, 3.0) / i(-1.0, 1.0), Interval::ENTIRE);
    }

    #[test]
    fn empty_propagates() {
        let e = Interval::EMPTY;
        for r in [
            e + 1.0,
            e - i(1.0, 2.0),
            e * 0.0,
            1.0 / e,
            -e,
            e.sqr(),
            e.sqrt(),
        ] {
            assert!(r.is_empty());
        }
        assert!((Interval::point(1.0) + f64::NAN).is_empty());
        // Zero bounds take shortcuts on the fast paths; not with an empty operand.
        let z = Interval::ZERO;
        for r in [z / e, e / z, z * e, e * z, z + e, z - e, e / 1.0] {
            assert!(r.is_empty());
        }
    }

    /// `+` and `−` never give a `−0` bound (their fast path skips the fold
    /// of `Interval::raw`, which is then the identity: the same bits), over
    /// signed zeros, tiny, huge, infinite and seeded bounds.
    #[test]
    fn sums_have_no_negative_zero_bound() {
        let mut values = vec![
            0.0,
            -0.0,
            5e-324,
            f64::MIN_POSITIVE,
            1e-300,
            0.1,
            1.0,
            3.0,
            1e300,
            f64::MAX,
            INF,
        ];
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        for _ in 0..40 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let m = f64::from_bits(state >> 2); // finite, non-negative
            values.extend([m, (state % 97) as f64 * 0.125]);
        }
        let signed: Vec<f64> = values.iter().flat_map(|&x| [x, -x]).collect();
        let boxes: Vec<Interval> = signed
            .iter()
            .flat_map(|&a| signed.iter().filter_map(move |&b| Interval::new(a, b)))
            .collect();
        let neg_zero = (-0.0f64).to_bits();
        for &x in boxes.iter().step_by(31) {
            for &y in &boxes {
                for r in [x + y, x - y] {
                    assert!(
                        r.inf().to_bits() != neg_zero && r.sup().to_bits() != neg_zero,
                        "{x:?} {y:?}: {r:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn sqr_and_sqrt() {
        assert_eq!(i(-3.0, 2.0).sqr(), i(0.0, 9.0));
        assert_eq!(i(-3.0, -2.0).sqr(), i(4.0, 9.0));
        let s = Interval::point(2.0).sqrt();
        assert_eq!(i(2.0, INF).sqrt(), i(s.inf(), INF));
        assert_eq!(s.inf().next_up(), s.sup());
        assert!(s.inf() * s.inf() <= 2.0);
    }

    #[test]
    fn compound_assignment() {
        let mut x = i(1.0, 2.0);
        x += 1.0;
        x *= i(2.0, 2.0);
        x -= 4.0;
        x /= 2.0;
        assert_eq!(x, i(0.0, 1.0));
        let s: Interval = [i(1.0, 2.0), i(3.0, 4.0)].into_iter().sum();
        assert_eq!(s, i(4.0, 6.0));
    }

    /// The AVX fast path (if compiled in), the portable FMA one and the Dekker
    /// one agree bit for bit, and so do the whole products, on random
    /// intervals of every magnitude and on edge bounds (zeros, infinities,
    /// the `TINY` and overflow thresholds, subnormals, empty).
    #[test]
    fn mul_fast_paths_agree_bit_for_bit() {
        let mut state = 0x51_7CC1_B727_220Au64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut edge = vec![0.0, -0.0, INF, -INF, f64::MAX, f64::MIN_POSITIVE, 1.0, 3.0];
        for t in [
            TINY,
            f64::MAX.sqrt(),
            TINY.sqrt(),
            f64::from_bits(1),
            SPLIT_LIMIT,
        ] {
            edge.extend([t, t.next_up(), t.next_down()]);
        }
        let edge: Vec<f64> = edge.iter().flat_map(|&v| [v, -v]).collect();
        let val = |n: u64| -> f64 {
            if n.is_multiple_of(4) {
                edge[(n >> 8) as usize % edge.len()]
            } else {
                // Any finite or infinite pattern (NaN patterns map to 0).
                let v = f64::from_bits(n >> 2 | (n << 63));
                if v.is_nan() {
                    0.0
                } else if n % 4 == 1 {
                    // Moderate exponents, where the fast path applies.
                    let e = 1023 - 40 + (n >> 2) % 80;
                    f64::from_bits((e << 52) | (n >> 12) | (n << 63))
                } else {
                    v
                }
            }
        };
        let bits = |x: Interval| (x.inf().to_bits(), x.sup().to_bits());
        let mut on_fast_path = 0;
        for _ in 0..300_000 {
            let mut iv = || {
                let (u, v) = (val(next()), val(next()));
                let (lo, hi) = if u <= v { (u, v) } else { (v, u) };
                Interval::new(lo, hi).unwrap_or(Interval::EMPTY)
            };
            let (x, y) = (iv(), iv());
            let (a0, a1, b0, b1) = (x.inf(), x.sup(), y.inf(), y.sup());
            let fast = mul_fast::<true>(a0, a1, b0, b1).map(bits);
            on_fast_path += fast.is_some() as u32;
            assert_eq!(
                mul_fast_dispatch::<true>(a0, a1, b0, b1).map(bits),
                fast,
                "{x:?} {y:?}"
            );
            let dekker = mul_fast::<false>(a0, a1, b0, b1).map(bits);
            if let (Some(f), Some(d)) = (fast, dekker) {
                assert_eq!(f, d, "{x:?} {y:?}");
            }
            let whole = bits(mul_impl::<true>(x, y));
            assert_eq!(whole, bits(mul_impl::<false>(x, y)), "{x:?} {y:?}");
            assert_eq!(
                whole,
                bits(mul_general::<true>(a0, a1, b0, b1)),
                "{x:?} {y:?}"
            );
        }
        // Both sides of the guard are exercised.
        assert!((30_000..270_000).contains(&on_fast_path), "{on_fast_path}");
    }
}
