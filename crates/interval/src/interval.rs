//! The `Interval` type, its constructors and the IEEE 1788 numeric functions
//! (`inf sup mid rad wid mag mig`).

use crate::rounding::{add_up, sub_up};
use std::fmt;

/// A closed real interval `[lo, hi]`, possibly empty or unbounded; never NaN
/// bounds (IEEE 1788 set-based flavour).
///
/// Bounds are `f64`; an unbounded side is stored as ±inf, meaning the interval
/// extends without limit (±inf itself is never a member). The empty set is
/// [`Interval::EMPTY`]. Zero bounds are stored as `+0.0`.
///
/// ```
/// use iavoid_interval::Interval;
/// let x = Interval::new(1.0, 2.0).unwrap();
/// let y = x * Interval::new(-1.0, 3.0).unwrap();
/// assert_eq!((y.inf(), y.sup()), (-2.0, 6.0));
/// assert_eq!(y.to_string(), "[-2, 6]");
/// ```
#[derive(Clone, Copy, PartialEq)]
pub struct Interval {
    lo: f64,
    hi: f64,
}

impl Interval {
    /// The empty set.
    pub const EMPTY: Interval = Interval {
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
    };

    /// The whole real line `[-inf, +inf]`.
    pub const ENTIRE: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };

    /// `[0, 0]`.
    pub const ZERO: Interval = Interval { lo: 0.0, hi: 0.0 };

    /// `[1, 1]`.
    pub const ONE: Interval = Interval { lo: 1.0, hi: 1.0 };

    /// `[lo, hi]`, or `None` when a bound is NaN, `lo > hi`, `lo = +inf` or
    /// `hi = -inf` (those would contain no real number; use [`Interval::EMPTY`]).
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// assert!(Interval::new(1.0, 2.0).is_some());
    /// assert!(Interval::new(f64::NEG_INFINITY, 0.0).is_some());
    /// assert!(Interval::new(2.0, 1.0).is_none());
    /// assert!(Interval::new(f64::NAN, 1.0).is_none());
    /// ```
    pub fn new(lo: f64, hi: f64) -> Option<Interval> {
        (lo <= hi && lo != f64::INFINITY && hi != f64::NEG_INFINITY).then(|| Interval::raw(lo, hi))
    }

    /// The degenerate interval `[x, x]` ([`Interval::EMPTY`] for NaN or
    /// infinite `x`, which are not real numbers).
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// assert_eq!(Interval::point(0.5).inf(), 0.5);
    /// assert!(Interval::point(f64::INFINITY).is_empty());
    /// ```
    pub fn point(x: f64) -> Interval {
        if x.is_finite() {
            Interval::raw(x, x)
        } else {
            Interval::EMPTY
        }
    }

    /// `[c − r, c + r]` rounded outward, or `None` when `r` is negative or NaN
    /// or `c` is not finite.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let x = Interval::around(1.0, 0.1).unwrap();
    /// assert!(x.contains(0.9) && x.contains(1.1));
    /// assert!(Interval::around(1.0, -0.1).is_none());
    /// ```
    pub fn around(c: f64, r: f64) -> Option<Interval> {
        if !(c.is_finite() && r >= 0.0) {
            return None;
        }
        Some(Interval::raw(
            crate::rounding::sub_down(c, r),
            crate::rounding::add_up(c, r),
        ))
    }

    /// The empty set (same as [`Interval::EMPTY`]).
    pub fn empty() -> Interval {
        Interval::EMPTY
    }

    /// The whole real line (same as [`Interval::ENTIRE`]).
    pub fn entire() -> Interval {
        Interval::ENTIRE
    }

    /// Build from bounds already known to be valid (`lo ≤ hi`, no NaN) or the
    /// empty pair (+inf, −inf); turns `−0.0` bounds into `+0.0`.
    #[inline(always)]
    pub(crate) fn raw(lo: f64, hi: f64) -> Interval {
        debug_assert!(
            (lo <= hi && lo != f64::INFINITY && hi != f64::NEG_INFINITY)
                || (lo == f64::INFINITY && hi == f64::NEG_INFINITY),
            "invalid bounds [{lo}, {hi}]"
        );
        Interval {
            lo: lo + 0.0,
            hi: hi + 0.0,
        }
    }

    /// [`Interval::raw`] for bounds known not to be `−0.0`, so without its
    /// fold (no `Interval` holds a `−0.0` bound, so a fast path whose result
    /// could be `−0.0` only from a `−0.0` operand bound qualifies).
    #[inline(always)]
    pub(crate) fn raw_signed(lo: f64, hi: f64) -> Interval {
        debug_assert!(
            lo.to_bits() != (-0.0f64).to_bits() && hi.to_bits() != (-0.0f64).to_bits(),
            "-0 bound [{lo}, {hi}]"
        );
        debug_assert!(
            (lo <= hi && lo != f64::INFINITY && hi != f64::NEG_INFINITY)
                || (lo == f64::INFINITY && hi == f64::NEG_INFINITY),
            "invalid bounds [{lo}, {hi}]"
        );
        Interval { lo, hi }
    }

    /// `[lo, hi]` from bounds computed by outward-rounded operations: empty if
    /// `lo > hi` or either bound is NaN.
    #[inline(always)]
    pub(crate) fn checked(lo: f64, hi: f64) -> Interval {
        if lo <= hi && lo != f64::INFINITY && hi != f64::NEG_INFINITY {
            Interval::raw(lo, hi)
        } else {
            Interval::EMPTY
        }
    }

    /// Lower bound (`+inf` for the empty set).
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// assert_eq!(Interval::new(1.0, 2.0).unwrap().inf(), 1.0);
    /// assert_eq!(Interval::EMPTY.inf(), f64::INFINITY);
    /// ```
    #[inline]
    pub fn inf(self) -> f64 {
        self.lo
    }

    /// Upper bound (`-inf` for the empty set).
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// assert_eq!(Interval::new(1.0, 2.0).unwrap().sup(), 2.0);
    /// ```
    #[inline]
    pub fn sup(self) -> f64 {
        self.hi
    }

    /// Midpoint, rounded to nearest (IEEE 1788): finite for every nonempty
    /// interval: `mid(entire) = 0`, `mid([-inf, x]) = -f64::MAX`,
    /// `mid([x, +inf]) = f64::MAX`; NaN for the empty set.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// assert_eq!(Interval::new(1.0, 2.0).unwrap().mid(), 1.5);
    /// assert_eq!(Interval::ENTIRE.mid(), 0.0);
    /// assert_eq!(Interval::new(0.0, f64::INFINITY).unwrap().mid(), f64::MAX);
    /// ```
    pub fn mid(self) -> f64 {
        if self.is_empty() {
            return f64::NAN;
        }
        match (self.lo == f64::NEG_INFINITY, self.hi == f64::INFINITY) {
            (true, true) => 0.0,
            (true, false) => -f64::MAX,
            (false, true) => f64::MAX,
            (false, false) => {
                let s = self.lo + self.hi;
                // RN(lo + hi)·½ = RN((lo + hi)/2): halving commutes with
                // rounding in the normal range, and a sum below 2^-1021 is
                // exact. On overflow the halves are exact and rounded once.
                let m = if s.is_finite() {
                    s * 0.5
                } else {
                    self.lo * 0.5 + self.hi * 0.5
                };
                // Rounding can never leave the interval, but keep it inside
                // in every case (and turn -0 into 0).
                m.clamp(self.lo, self.hi) + 0.0
            }
        }
    }

    /// Radius: the smallest `r` with `[mid − r, mid + r] ⊇ self` (IEEE 1788,
    /// rounded up); `+inf` for unbounded, NaN for empty.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// assert_eq!(Interval::new(1.0, 2.0).unwrap().rad(), 0.5);
    /// ```
    pub fn rad(self) -> f64 {
        if self.is_empty() {
            return f64::NAN;
        }
        let m = self.mid();
        sub_up(m, self.lo).max(sub_up(self.hi, m))
    }

    /// Width `hi − lo`, rounded up; NaN for empty.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// assert_eq!(Interval::new(-1.0, 2.0).unwrap().wid(), 3.0);
    /// ```
    pub fn wid(self) -> f64 {
        if self.is_empty() {
            return f64::NAN;
        }
        add_up(self.hi, -self.lo)
    }

    /// Magnitude `max |x|` over the interval; NaN for empty.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// assert_eq!(Interval::new(-3.0, 2.0).unwrap().mag(), 3.0);
    /// ```
    pub fn mag(self) -> f64 {
        if self.is_empty() {
            return f64::NAN;
        }
        self.lo.abs().max(self.hi.abs())
    }

    /// Mignitude `min |x|` over the interval (0 if it contains 0); NaN for
    /// empty.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// assert_eq!(Interval::new(-3.0, 2.0).unwrap().mig(), 0.0);
    /// assert_eq!(Interval::new(-3.0, -2.0).unwrap().mig(), 2.0);
    /// ```
    pub fn mig(self) -> f64 {
        if self.is_empty() {
            return f64::NAN;
        }
        // At most one term is nonzero (branch-free).
        self.lo.max(0.0) + (-self.hi).max(0.0)
    }
}

impl Default for Interval {
    /// `[0, 0]`.
    fn default() -> Interval {
        Interval::ZERO
    }
}

impl fmt::Display for Interval {
    /// `[lo, hi]` with each bound printed as the shortest decimal that
    /// round-trips; `[empty]` for the empty set (IEEE 1788 notation).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_empty() {
            f.write_str("[empty]")
        } else {
            write!(f, "[{}, {}]", self.lo, self.hi)
        }
    }
}

impl fmt::Debug for Interval {
    /// Same as `Display`, with full precision (`{:?}` of each bound).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_empty() {
            f.write_str("[empty]")
        } else {
            write!(f, "[{:?}, {:?}]", self.lo, self.hi)
        }
    }
}

impl From<f64> for Interval {
    /// [`Interval::point`].
    fn from(x: f64) -> Interval {
        Interval::point(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constructors_reject_invalid() {
        assert!(Interval::new(f64::INFINITY, f64::INFINITY).is_none());
        assert!(Interval::new(f64::NEG_INFINITY, f64::NEG_INFINITY).is_none());
        assert!(Interval::new(0.0, f64::NAN).is_none());
        assert_eq!(Interval::new(-0.0, -0.0).unwrap().inf().to_bits(), 0);
    }

    #[test]
    fn numeric_functions_of_empty_are_nan() {
        let e = Interval::EMPTY;
        assert!(e.mid().is_nan() && e.rad().is_nan() && e.wid().is_nan());
        assert!(e.mag().is_nan() && e.mig().is_nan());
    }

    #[test]
    fn mid_is_finite_and_inside() {
        let x = Interval::new(-f64::MAX, f64::MAX).unwrap();
        assert_eq!(x.mid(), 0.0);
        let y = Interval::new(f64::MAX / 2.0, f64::MAX).unwrap();
        assert!(y.mid().is_finite() && y.mid() >= y.inf());
        let t = f64::from_bits(1);
        assert_eq!(Interval::new(0.0, t).unwrap().mid(), 0.0);
        assert_eq!(
            Interval::new(f64::NEG_INFINITY, 1.0).unwrap().mid(),
            -f64::MAX
        );
    }

    #[test]
    fn display_and_debug() {
        let x = Interval::new(0.1, 1.0 / 3.0).unwrap();
        assert_eq!(format!("{x}"), "[0.1, 0.3333333333333333]");
        assert_eq!(format!("{:?}", Interval::EMPTY), "[empty]");
        assert_eq!(format!("{}", Interval::ENTIRE), "[-inf, inf]");
    }
}
