//! Property tests for `+ − × ÷ sqr sqrt`: on bounded intervals every bound
//! must equal the exact hull rounded outward (computed with exact rationals),
//! and on any intervals (unbounded, empty) every exact pointwise result must
//! be enclosed.

mod common;

use common::*;
use iavoid_interval::Interval;
use num_rational::BigRational;
use proptest::prelude::*;
use std::cmp::Ordering;

/// The tightest interval around the hull of exact values.
fn tightest(vals: &[BigRational]) -> Interval {
    let lo = vals.iter().min().expect("nonempty");
    let hi = vals.iter().max().expect("nonempty");
    Interval::new(round_down(lo), round_up(hi)).expect("valid")
}

fn corners(
    x: Interval,
    y: Interval,
    f: impl Fn(&BigRational, &BigRational) -> BigRational,
) -> Vec<BigRational> {
    let mut v = Vec::new();
    for a in [x.inf(), x.sup()] {
        for b in [y.inf(), y.sup()] {
            v.push(f(&q(a), &q(b)));
        }
    }
    v
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn add_sub_mul_are_tightest(x in bounded(), y in bounded()) {
        prop_assert_eq!(x + y, tightest(&corners(x, y, |a, b| a + b)));
        prop_assert_eq!(x - y, tightest(&corners(x, y, |a, b| a - b)));
        prop_assert_eq!(x * y, tightest(&corners(x, y, |a, b| a * b)));
    }

    #[test]
    fn f64_operands_are_point_intervals(x in bounded(), c in finite()) {
        let p = Interval::point(c);
        prop_assert_eq!(x + c, x + p);
        prop_assert_eq!(c - x, p - x);
        prop_assert_eq!(x * c, x * p);
        prop_assert_eq!(c / x, p / x);
        let mut y = x;
        y *= c;
        prop_assert_eq!(y, x * p);
    }

    #[test]
    fn div_is_tightest_off_zero(x in bounded(), y in off_zero()) {
        prop_assert_eq!(x / y, tightest(&corners(x, y, |a, b| a / b)));
    }

    #[test]
    fn sqr_is_tightest(x in bounded()) {
        let mut v = vec![q(x.inf()) * q(x.inf()), q(x.sup()) * q(x.sup())];
        if x.contains(0.0) {
            v.push(q(0.0));
        }
        prop_assert_eq!(x.sqr(), tightest(&v));
    }

    #[test]
    fn sqrt_bounds_are_correctly_rounded(x in bounded()) {
        let s = x.sqrt();
        if x.sup() < 0.0 {
            prop_assert!(s.is_empty());
        } else {
            let a = q(x.inf().max(0.0));
            let lo = s.inf();
            // lo = RD(√a): lo² ≤ a < next_up(lo)².
            prop_assert!(q(lo) * q(lo) <= a);
            prop_assert!(q(lo.next_up()) * q(lo.next_up()) > a);
            let b = q(x.sup());
            let hi = s.sup();
            // hi = RU(√b): hi² ≥ b and (hi = 0 or next_down(hi)² < b).
            prop_assert!(q(hi) * q(hi) >= b);
            prop_assert!(hi == 0.0 || q(hi.next_down()) * q(hi.next_down()) < b);
        }
    }

    #[test]
    fn pointwise_results_are_enclosed(
        x in any_interval(), y in any_interval(), ka: u8, kb: u8, ta in 0.0..=1.0f64, tb in 0.0..=1.0f64
    ) {
        if x.is_empty() || y.is_empty() {
            prop_assert!((x + y).is_empty() && (x * y).is_empty() && (x / y).is_empty());
            return Ok(());
        }
        let (a, b) = (member_at(x, ka, ta), member_at(y, kb, tb));
        let (qa, qb) = (q(a), q(b));
        prop_assert!(encloses(x + y, &(&qa + &qb)), "{x:?} + {y:?} at {a}, {b}");
        prop_assert!(encloses(x - y, &(&qa - &qb)), "{x:?} - {y:?} at {a}, {b}");
        prop_assert!(encloses(x * y, &(&qa * &qb)), "{x:?} * {y:?} at {a}, {b}");
        if b != 0.0 {
            prop_assert!(encloses(x / y, &(&qa / &qb)), "{x:?} / {y:?} at {a}, {b}");
        }
        prop_assert!(encloses(x.sqr(), &(&qa * &qa)));
        prop_assert!(encloses(-x, &-qa.clone()));
        let s = x.sqrt();
        if a >= 0.0 {
            // √a ∈ s ⇔ lo² ≤ a ≤ hi² (bounds ≥ 0).
            prop_assert!(q(s.inf()) * q(s.inf()) <= qa);
            prop_assert!(s.sup() == f64::INFINITY || q(s.sup()) * q(s.sup()) >= qa);
        }
        // Never NaN bounds.
        for r in [x + y, x - y, x * y, x / y, x.sqr(), x.sqrt()] {
            prop_assert!(!r.inf().is_nan() && !r.sup().is_nan());
        }
    }

    #[test]
    fn division_by_zero_straddling_is_a_hull(x in bounded(), y1 in finite(), y2 in finite()) {
        let y = Interval::new(-y1.abs(), y2.abs()).unwrap();
        let r = x / y;
        if y == Interval::ZERO {
            prop_assert!(r.is_empty());
        } else if x == Interval::ZERO {
            prop_assert_eq!(r, Interval::ZERO);
        } else if y.inf() < 0.0 && y.sup() > 0.0 || x.inf() < 0.0 && x.sup() > 0.0 {
            prop_assert!(r.is_entire());
        } else {
            // One half-line: unbounded on exactly one side.
            prop_assert!((r.inf() == f64::NEG_INFINITY) != (r.sup() == f64::INFINITY));
        }
    }
}

#[test]
fn ordering_helpers_agree() {
    assert_eq!(cmp(&q(1.0), f64::INFINITY), Ordering::Less);
    assert_eq!(
        round_down(&(q(1.0) / q(3.0))).next_up(),
        round_up(&(q(1.0) / q(3.0)))
    );
}
