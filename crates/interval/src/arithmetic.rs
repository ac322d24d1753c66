//! `+ − × ÷`, negation, `sqr`, `sqrt`, with `Interval` and `f64` operands, and
//! the `std::ops` / `num_traits` impls that let nalgebra compute with
//! [`crate::IVec`].
//!
//! Every bound is the exact result rounded outward by [`crate::rounding`], so
//! each bound is the tightest `f64` (the exact hull rounded outward).

use crate::rounding::{
    add_down, add_up, div_down, div_up, mul_down, mul_up, sqrt_down, sqrt_up, sub_down, sub_up,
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
        if self.is_empty() || y.is_empty() {
            return Interval::EMPTY;
        }
        let (a1, a2, b1, b2) = (self.inf(), self.sup(), y.inf(), y.sup());
        // Sign cases: each bound is one product of bounds, except when both
        // operands straddle 0.
        let (lo, hi) = if a1 >= 0.0 {
            if b1 >= 0.0 {
                (mul_down(a1, b1), mul_up(a2, b2))
            } else if b2 <= 0.0 {
                (mul_down(a2, b1), mul_up(a1, b2))
            } else {
                (mul_down(a2, b1), mul_up(a2, b2))
            }
        } else if a2 <= 0.0 {
            if b1 >= 0.0 {
                (mul_down(a1, b2), mul_up(a2, b1))
            } else if b2 <= 0.0 {
                (mul_down(a2, b2), mul_up(a1, b1))
            } else {
                (mul_down(a1, b2), mul_up(a1, b1))
            }
        } else if b1 >= 0.0 {
            (mul_down(a1, b2), mul_up(a2, b2))
        } else if b2 <= 0.0 {
            (mul_down(a2, b1), mul_up(a1, b1))
        } else {
            (
                mul_down(a1, b2).min(mul_down(a2, b1)),
                mul_up(a1, b1).max(mul_up(a2, b2)),
            )
        };
        Interval::raw(lo, hi)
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
        if self.is_empty() || y.is_empty() {
            return Interval::EMPTY;
        }
        let (a1, a2, b1, b2) = (self.inf(), self.sup(), y.inf(), y.sup());
        if b1 > 0.0 {
            let (lo, hi) = if a1 >= 0.0 {
                (div_down(a1, b2), div_up(a2, b1))
            } else if a2 <= 0.0 {
                (div_down(a1, b1), div_up(a2, b2))
            } else {
                (div_down(a1, b1), div_up(a2, b1))
            };
            Interval::raw(lo, hi)
        } else if b2 < 0.0 {
            let (lo, hi) = if a1 >= 0.0 {
                (div_down(a2, b2), div_up(a1, b1))
            } else if a2 <= 0.0 {
                (div_down(a2, b1), div_up(a1, b2))
            } else {
                (div_down(a2, b2), div_up(a1, b2))
            };
            Interval::raw(lo, hi)
        } else {
            div_by_zero_straddling(a1, a2, b1, b2)
        }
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
        if self.is_empty() {
            return self;
        }
        let (a1, a2) = (self.inf(), self.sup());
        if a1 >= 0.0 {
            Interval::raw(mul_down(a1, a1), mul_up(a2, a2))
        } else if a2 <= 0.0 {
            Interval::raw(mul_down(a2, a2), mul_up(a1, a1))
        } else {
            Interval::raw(0.0, mul_up(a1, a1).max(mul_up(a2, a2)))
        }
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
        if self.is_empty() || self.sup() < 0.0 {
            return Interval::EMPTY;
        }
        Interval::raw(sqrt_down(self.inf().max(0.0)), sqrt_up(self.sup()))
    }
}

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
