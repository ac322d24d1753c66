//! Set operations and predicates (IEEE 1788 names): `is_empty is_entire
//! contains subset interior disjoint hull intersection`.

use crate::Interval;

impl Interval {
    /// Whether this is the empty set.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// assert!(Interval::EMPTY.is_empty());
    /// assert!(!Interval::point(0.0).is_empty());
    /// ```
    #[inline]
    pub fn is_empty(self) -> bool {
        self.inf() > self.sup()
    }

    /// Whether this is the whole real line.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// assert!(Interval::ENTIRE.is_entire());
    /// ```
    #[inline]
    pub fn is_entire(self) -> bool {
        self.inf() == f64::NEG_INFINITY && self.sup() == f64::INFINITY
    }

    /// Whether both bounds are finite (the empty set counts as bounded).
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// assert!(Interval::point(1.0).is_bounded());
    /// assert!(!Interval::ENTIRE.is_bounded());
    /// ```
    #[inline]
    pub fn is_bounded(self) -> bool {
        self.is_empty() || (self.inf().is_finite() && self.sup().is_finite())
    }

    /// Whether this is a single real number `[x, x]`.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// assert!(Interval::point(1.0).is_singleton());
    /// ```
    #[inline]
    pub fn is_singleton(self) -> bool {
        self.inf() == self.sup()
    }

    /// Whether the real number `x` is a member (`false` for NaN and ±inf, which
    /// are not real numbers; IEEE 1788 `isMember`).
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let x = Interval::new(1.0, 2.0).unwrap();
    /// assert!(x.contains(1.0) && !x.contains(2.5));
    /// assert!(!Interval::ENTIRE.contains(f64::INFINITY));
    /// ```
    #[inline]
    pub fn contains(self, x: f64) -> bool {
        x.is_finite() && self.inf() <= x && x <= self.sup()
    }

    /// Whether `self ⊆ other` (the empty set is a subset of everything).
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let a = Interval::new(1.0, 2.0).unwrap();
    /// assert!(a.subset(Interval::new(0.0, 2.0).unwrap()));
    /// assert!(Interval::EMPTY.subset(a));
    /// ```
    #[inline]
    pub fn subset(self, other: Interval) -> bool {
        self.is_empty() || (other.inf() <= self.inf() && self.sup() <= other.sup())
    }

    /// Whether `self` lies in the interior of `other` (IEEE 1788 `interior`:
    /// each bound strictly inside, or both infinite on that side).
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let a = Interval::new(1.0, 2.0).unwrap();
    /// assert!(a.interior(Interval::new(0.0, 3.0).unwrap()));
    /// assert!(!a.interior(Interval::new(1.0, 3.0).unwrap()));
    /// assert!(Interval::ENTIRE.interior(Interval::ENTIRE));
    /// ```
    #[inline]
    pub fn interior(self, other: Interval) -> bool {
        if self.is_empty() {
            return true;
        }
        let lo_ok = other.inf() < self.inf()
            || (other.inf() == f64::NEG_INFINITY && self.inf() == f64::NEG_INFINITY);
        let hi_ok = self.sup() < other.sup()
            || (self.sup() == f64::INFINITY && other.sup() == f64::INFINITY);
        lo_ok && hi_ok
    }

    /// Whether the two sets have no common member.
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let a = Interval::new(1.0, 2.0).unwrap();
    /// assert!(a.disjoint(Interval::new(3.0, 4.0).unwrap()));
    /// assert!(!a.disjoint(Interval::new(2.0, 4.0).unwrap()));
    /// ```
    #[inline]
    pub fn disjoint(self, other: Interval) -> bool {
        self.is_empty() || other.is_empty() || self.sup() < other.inf() || other.sup() < self.inf()
    }

    /// The smallest interval containing both (convex hull of the union).
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let a = Interval::new(1.0, 2.0).unwrap().hull(Interval::new(4.0, 5.0).unwrap());
    /// assert_eq!(a, Interval::new(1.0, 5.0).unwrap());
    /// assert_eq!(Interval::EMPTY.hull(a), a);
    /// ```
    #[inline]
    pub fn hull(self, other: Interval) -> Interval {
        // EMPTY = (+inf, -inf) is the identity of (min, max).
        Interval::raw(self.inf().min(other.inf()), self.sup().max(other.sup()))
    }

    /// The intersection (empty when they are disjoint).
    ///
    /// ```
    /// use iavoid_interval::Interval;
    /// let a = Interval::new(1.0, 3.0).unwrap().intersection(Interval::new(2.0, 5.0).unwrap());
    /// assert_eq!(a, Interval::new(2.0, 3.0).unwrap());
    /// assert!(a.intersection(Interval::point(4.0)).is_empty());
    /// ```
    #[inline]
    pub fn intersection(self, other: Interval) -> Interval {
        Interval::checked(self.inf().max(other.inf()), self.sup().min(other.sup()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn i(a: f64, b: f64) -> Interval {
        Interval::new(a, b).unwrap()
    }

    #[test]
    fn empty_set_algebra() {
        let e = Interval::EMPTY;
        let a = i(1.0, 2.0);
        assert!(e.subset(e) && e.interior(e) && e.disjoint(a) && a.disjoint(e));
        assert!(!a.subset(e));
        assert_eq!(e.hull(e), e);
        assert!(e.hull(e).is_empty());
        assert!(e.intersection(a).is_empty() && a.intersection(e).is_empty());
        assert!(!e.contains(0.0));
    }

    #[test]
    fn unbounded_sets() {
        let pos = i(0.0, f64::INFINITY);
        assert!(i(1.0, f64::INFINITY).interior(Interval::ENTIRE));
        assert!(!pos.interior(i(0.0, f64::INFINITY)));
        assert_eq!(pos.intersection(i(f64::NEG_INFINITY, 0.0)), i(0.0, 0.0));
        assert!(!pos.is_bounded());
    }
}
