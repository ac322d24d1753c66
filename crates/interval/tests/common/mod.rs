//! Shared helpers for the property tests: exact rational arithmetic on
//! doubles and proptest strategies for awkward intervals.

#![allow(dead_code)]

use iavoid_interval::Interval;
use num_bigint::BigInt;
use num_rational::BigRational;
use proptest::prelude::*;
use std::cmp::Ordering;

/// The exact value of a finite double.
pub fn q(x: f64) -> BigRational {
    BigRational::from_float(x).expect("finite")
}

/// Compare an exact value with a double (±inf allowed).
pub fn cmp(v: &BigRational, x: f64) -> Ordering {
    if x == f64::INFINITY {
        Ordering::Less
    } else if x == f64::NEG_INFINITY {
        Ordering::Greater
    } else {
        v.cmp(&q(x))
    }
}

/// `x ≤ v ≤ hi` for the interval's bounds.
pub fn encloses(i: Interval, v: &BigRational) -> bool {
    cmp(v, i.inf()) != Ordering::Less && cmp(v, i.sup()) != Ordering::Greater
}

/// The largest double ≤ v (−inf below −MAX).
pub fn round_down(v: &BigRational) -> f64 {
    let max = q(f64::MAX);
    if v > &max {
        return f64::MAX;
    }
    if v < &-max.clone() {
        return f64::NEG_INFINITY;
    }
    let approx = num_traits::ToPrimitive::to_f64(v).unwrap_or(0.0);
    let mut lo = if approx.is_finite() {
        approx
    } else {
        approx.signum() * f64::MAX
    };
    while cmp(v, lo) == Ordering::Less {
        lo = lo.next_down();
    }
    while lo < f64::MAX && cmp(v, lo.next_up()) != Ordering::Less {
        lo = lo.next_up();
    }
    lo
}

/// The smallest double ≥ v (+inf above MAX).
pub fn round_up(v: &BigRational) -> f64 {
    -round_down(&-v.clone())
}

pub fn two() -> BigRational {
    BigRational::from_integer(BigInt::from(2))
}

/// Doubles of every awkward kind: ordinary, huge, tiny, subnormal, zero,
/// and exact small integers (so results are often exact).
pub fn finite() -> BoxedStrategy<f64> {
    prop_oneof![
        4 => -1e3..1e3f64,
        1 => (-1000i32..1000).prop_map(|k| k as f64 / 8.0),
        1 => (1e290..f64::MAX).prop_flat_map(|m| prop_oneof![Just(m), Just(-m)]),
        1 => (1e-310..1e-290f64).prop_flat_map(|m| prop_oneof![Just(m), Just(-m)]),
        1 => (1u64..1 << 52).prop_flat_map(|b| {
            let s = f64::from_bits(b);
            prop_oneof![Just(s), Just(-s)]
        }),
        1 => Just(0.0),
        1 => Just(f64::MAX),
        1 => Just(-f64::MAX),
        1 => Just(f64::MIN_POSITIVE),
        1 => any::<f64>().prop_filter("finite", |x| x.is_finite()),
    ]
    .boxed()
}

/// Bounded nonempty intervals of awkward bounds.
pub fn bounded() -> BoxedStrategy<Interval> {
    prop_oneof![
        3 => (finite(), finite()).prop_map(|(a, b)| Interval::new(a.min(b), a.max(b)).unwrap()),
        1 => finite().prop_map(Interval::point),
    ]
    .boxed()
}

/// Any interval: bounded, half-unbounded, entire or empty.
pub fn any_interval() -> BoxedStrategy<Interval> {
    prop_oneof![
        8 => bounded(),
        1 => finite().prop_map(|a| Interval::new(a, f64::INFINITY).unwrap()),
        1 => finite().prop_map(|a| Interval::new(f64::NEG_INFINITY, a).unwrap()),
        1 => Just(Interval::ENTIRE),
        1 => Just(Interval::EMPTY),
    ]
    .boxed()
}

/// A finite member of a nonempty interval chosen by `(kind, t)`: a bound,
/// zero, the neighbour of the lower bound, or an interior point at `t ∈ [0, 1]`.
pub fn member_at(i: Interval, kind: u8, t: f64) -> f64 {
    let lo = if i.inf().is_finite() {
        i.inf()
    } else {
        -f64::MAX
    };
    let hi = if i.sup().is_finite() {
        i.sup()
    } else {
        f64::MAX
    };
    let v = match kind % 6 {
        0 => lo,
        1 => hi,
        2 if i.contains(0.0) => 0.0,
        3 => lo.next_up(),
        4 => lo + t * (hi - lo),
        _ => lo * (1.0 - t) + hi * t,
    };
    if v.is_nan() {
        lo
    } else {
        v.clamp(lo, hi)
    }
}

/// Nonzero-free intervals: both bounds of one sign, not containing 0.
pub fn off_zero() -> impl Strategy<Value = Interval> {
    (finite(), finite(), any::<bool>())
        .prop_filter("nonzero", |(a, b, _)| *a != 0.0 && *b != 0.0)
        .prop_map(|(a, b, neg)| {
            let (a, b) = (a.abs(), b.abs());
            let (lo, hi) = (a.min(b), a.max(b));
            if neg {
                Interval::new(-hi, -lo).unwrap()
            } else {
                Interval::new(lo, hi).unwrap()
            }
        })
}
