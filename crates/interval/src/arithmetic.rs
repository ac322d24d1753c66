//! `+ − × ÷`, negation, `sqr`, `sqrt`, with `Interval` and `f64` operands, and
//! the `std::ops` / `num_traits` impls that let nalgebra compute with
//! [`crate::IVec`].
//!
//! Every bound is the exact result rounded outward by [`crate::rounding`], so
//! each bound is the tightest `f64` (the exact hull rounded outward).

use crate::rounding::{
    add_down, add_up, div_down, div_down_g, div_up, div_up_g, mul_down_g, mul_up_g, sqrt_down_g,
    sqrt_up_g, sub_down, sub_up,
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
        if self.is_empty() || y.is_empty() {
            return Interval::EMPTY;
        }
        Interval::raw(add_down(self.inf(), y.inf()), add_up(self.sup(), y.sup()))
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
        if self.is_empty() || y.is_empty() {
            return Interval::EMPTY;
        }
        Interval::raw(sub_down(self.inf(), y.sup()), sub_up(self.sup(), y.inf()))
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
        dispatch!(mul_impl, mul_fma, self, y)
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
        dispatch!(div_impl, div_fma, self, y)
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
        dispatch!(sqr_impl, sqr_fma, self)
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
        dispatch!(sqrt_impl, sqrt_fma, self)
    }
}

/// Run `$impl::<true>` (FMA residuals) when the CPU has FMA but the build
/// does not assume it, else `$impl::<false>` (Dekker's product, or FMA when
/// the build targets it). Both give identical results.
macro_rules! dispatch {
    ($impl:ident, $fma:ident, $($arg:expr),+) => {{
        #[cfg(all(target_arch = "x86_64", not(target_feature = "fma")))]
        if std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU supports FMA, just checked.
            return unsafe { $fma($($arg),+) };
        }
        $impl::<false>($($arg),+)
    }};
}
use dispatch;

macro_rules! fma_variant {
    ($fma:ident, $impl:ident, ($($a:ident: $t:ty),+)) => {
        /// The FMA-compiled variant (x86_64 without a compile-time `fma`).
        #[cfg(all(target_arch = "x86_64", not(target_feature = "fma")))]
        #[target_feature(enable = "fma")]
        fn $fma($($a: $t),+) -> Interval {
            $impl::<true>($($a),+)
        }
    };
}

fma_variant!(mul_fma, mul_impl, (x: Interval, y: Interval));
fma_variant!(div_fma, div_impl, (x: Interval, y: Interval));
fma_variant!(sqr_fma, sqr_impl, (x: Interval));
fma_variant!(sqrt_fma, sqrt_impl, (x: Interval));

#[inline(always)]
fn mul_impl<const FMA: bool>(x: Interval, y: Interval) -> Interval {
    if x.is_empty() || y.is_empty() {
        return Interval::EMPTY;
    }
    let a = [x.inf(), x.sup()];
    let b = [y.inf(), y.sup()];
    let k = 3 * sign_class(a[0], a[1]) + sign_class(b[0], b[1]);
    if k == 8 {
        // Both straddle 0: two candidates per bound.
        return Interval::raw(
            mul_down_g::<FMA>(a[0], b[1]).min(mul_down_g::<FMA>(a[1], b[0])),
            mul_up_g::<FMA>(a[0], b[0]).max(mul_up_g::<FMA>(a[1], b[1])),
        );
    }
    // Otherwise each bound is one product of bounds, chosen by table
    // lookup (no data-dependent branch).
    let (i, j, m, n) = MUL_CASES[k];
    Interval::raw(mul_down_g::<FMA>(a[i], b[j]), mul_up_g::<FMA>(a[m], b[n]))
}

#[inline(always)]
fn div_impl<const FMA: bool>(x: Interval, y: Interval) -> Interval {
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
}
