//! The `Interval` type and its constructors.

/// A closed real interval `[lo, hi]`, possibly empty or unbounded; never NaN bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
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

    /// `[lo, hi]`, or `None` when a bound is NaN or `lo > hi`.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// assert!(Interval::new(1.0, 2.0).is_some());
    /// assert!(Interval::new(2.0, 1.0).is_none());
    /// ```
    pub fn new(lo: f64, hi: f64) -> Option<Interval> {
        (lo <= hi && lo != f64::INFINITY && hi != f64::NEG_INFINITY).then_some(Interval { lo, hi })
    }

    /// The degenerate interval `[x, x]` (EMPTY for NaN or infinite `x`).
    pub fn point(x: f64) -> Interval {
        Interval::new(x, x).unwrap_or(Interval::EMPTY)
    }

    /// Lower bound.
    pub fn inf(self) -> f64 {
        self.lo
    }

    /// Upper bound.
    pub fn sup(self) -> f64 {
        self.hi
    }
}
