//! Property tests for the elementary functions and the box functions.
//!
//! Elementary functions: no exact reference in Rust (the Python suite checks
//! them against mpmath at 200 bits); here each result must contain libm's
//! value at every sampled member (which catches a missed extremum or pole in
//! the range reduction) and must stay inside the function's range.
//! Boxes: `dot`, `det`, `cross`, `norm`, `normalize` must enclose the exact
//! value at every sampled point (exact rationals), and `normalize` must be as
//! tight as the extreme points its monotonicity argument names.

mod common;

use common::*;
use iavoid_interval::{atan2, cross, det, dot, norm, normalize, IVec, Interval};
use num_rational::BigRational;
use proptest::prelude::*;

/// Sample intervals for trig: moderate and huge arguments, narrow and wide.
fn trig_interval() -> BoxedStrategy<Interval> {
    prop_oneof![
        (-20.0..20.0f64, 0.0..8.0f64).prop_map(|(a, w)| Interval::new(a, a + w).unwrap()),
        (-1e6..1e6f64, 0.0..1e-3f64).prop_map(|(a, w)| Interval::new(a, a + w).unwrap()),
        (-1e17..1e17f64, 0.0..100.0f64).prop_map(|(a, w)| Interval::new(a, a + w).unwrap()),
        (-12i32..12, 0u64..4, 0u64..4).prop_map(|(k, d1, d2)| {
            // Around multiples of π/2, a few ulps either side.
            let m = k as f64 * std::f64::consts::FRAC_PI_2;
            let lo = f64::from_bits(m.to_bits().wrapping_sub(d1));
            let hi = f64::from_bits(m.to_bits() + d2).max(lo);
            Interval::new(lo.min(hi), lo.max(hi)).unwrap()
        }),
        any_interval(),
    ]
    .boxed()
}

fn check_unary(
    name: &str,
    f: fn(Interval) -> Interval,
    g: fn(f64) -> f64,
    x: Interval,
    samples: &[(u8, f64)],
    range: (f64, f64),
) -> Result<(), TestCaseError> {
    let r = f(x);
    prop_assert!(!r.inf().is_nan() && !r.sup().is_nan());
    if x.is_empty() {
        prop_assert!(r.is_empty(), "{name}(empty) = {r:?}");
        return Ok(());
    }
    if !r.is_empty() {
        prop_assert!(
            range.0 <= r.inf() && r.sup() <= range.1,
            "{name}{x:?} = {r:?}"
        );
    }
    for &(k, t) in samples {
        let a = member_at(x, k, t);
        let v = g(a);
        if v.is_finite() {
            prop_assert!(
                r.contains(v),
                "{name}{x:?} = {r:?} misses {name}({a}) = {v}"
            );
        }
    }
    Ok(())
}

const PI_UP: f64 = 3.1415926535897936;
const HALF_PI_UP: f64 = 1.5707963267948968;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn trig_contains_pointwise(x in trig_interval(), s in prop::collection::vec((any::<u8>(), 0.0..=1.0f64), 12)) {
        check_unary("sin", Interval::sin, f64::sin, x, &s, (-1.0, 1.0))?;
        check_unary("cos", Interval::cos, f64::cos, x, &s, (-1.0, 1.0))?;
        check_unary("tan", Interval::tan, f64::tan, x, &s, (f64::NEG_INFINITY, f64::INFINITY))?;
    }

    #[test]
    fn exp_log_inverse_trig_contain_pointwise(x in any_interval(), s in prop::collection::vec((any::<u8>(), 0.0..=1.0f64), 8)) {
        let inf = f64::INFINITY;
        check_unary("exp", Interval::exp, f64::exp, x, &s, (0.0, inf))?;
        check_unary("atan", Interval::atan, f64::atan, x, &s, (-HALF_PI_UP, HALF_PI_UP))?;
        let pos = x.intersection(Interval::new(0.0, inf).unwrap());
        check_unary("ln", Interval::ln, f64::ln, pos, &s, (-inf, inf))?;
        let unit = x.intersection(Interval::new(-1.0, 1.0).unwrap());
        check_unary("asin", Interval::asin, f64::asin, unit, &s, (-HALF_PI_UP, HALF_PI_UP))?;
        check_unary("acos", Interval::acos, f64::acos, unit, &s, (0.0, PI_UP))?;
        let a = x.abs();
        prop_assert!(x.is_empty() || (a.inf() >= 0.0 && a.sup() == x.mag() && a.inf() == x.mig()));
    }

    #[test]
    fn atan2_contains_pointwise(y in any_interval(), x in any_interval(), s in prop::collection::vec((any::<u8>(), 0.0..=1.0f64, any::<u8>(), 0.0..=1.0f64), 10)) {
        let r = atan2(y, x);
        prop_assert!(!r.inf().is_nan() && !r.sup().is_nan());
        if y.is_empty() || x.is_empty() {
            prop_assert!(r.is_empty());
            return Ok(());
        }
        prop_assert!(r.is_empty() || (-PI_UP <= r.inf() && r.sup() <= PI_UP));
        for (ky, ty, kx, tx) in s {
            let (b, a) = (member_at(y, ky, ty), member_at(x, kx, tx));
            if a == 0.0 && b == 0.0 {
                continue;
            }
            // The principal value for y = -0 is -π; IEEE 1788 uses +π (y = 0).
            let v = (b + 0.0).atan2(a + 0.0);
            prop_assert!(r.contains(v), "atan2({y:?}, {x:?}) = {r:?} misses ({b}, {a}) → {v}");
        }
    }
}

// ------------------------------------------------------------------ boxes

/// Boxes of moderate, mixed-sign components (some thin, some wide).
fn ibox<const D: usize>() -> BoxedStrategy<IVec<D>> {
    prop::collection::vec(
        prop_oneof![
            (-10.0..10.0f64, 0.0..10.0f64).prop_map(|(a, w)| Interval::new(a, a + w).unwrap()),
            (-10.0..10.0f64).prop_map(Interval::point),
            (0.1..10.0f64, 0.0..5.0f64).prop_map(|(a, w)| Interval::new(a, a + w).unwrap()),
            Just(Interval::ZERO),
        ],
        D,
    )
    .prop_map(|v| IVec::<D>::from_fn(|k, _| v[k]))
    .boxed()
}

fn point_in<const D: usize>(b: &IVec<D>, s: &[(u8, f64)]) -> [f64; D] {
    std::array::from_fn(|k| member_at(b[k], s[k].0, s[k].1))
}

/// Whether `p_k / ‖p‖` lies in `u` (exactly, by comparing squares).
fn unit_in(u: Interval, pk: f64, p: &[f64]) -> bool {
    let s: BigRational = p.iter().map(|&c| q(c) * q(c)).sum();
    let pk2 = q(pk) * q(pk);
    // lo ≤ pk/√s and pk/√s ≤ hi, with s > 0.
    let ge = |c: f64| -> bool {
        // pk/√s ≥ c
        match (pk >= 0.0, c <= 0.0) {
            (true, true) => true,
            (false, false) => false,
            (true, false) => pk2 >= q(c) * q(c) * s.clone(),
            (false, true) => pk2 <= q(c) * q(c) * s.clone(),
        }
    };
    let le = |c: f64| -> bool {
        match (pk <= 0.0, c >= 0.0) {
            (true, true) => true,
            (false, false) => false,
            (true, false) => pk2 >= q(c) * q(c) * s.clone(),
            (false, true) => pk2 <= q(c) * q(c) * s.clone(),
        }
    };
    ge(u.inf()) && le(u.sup())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn products_enclose_points(a in ibox::<3>(), b in ibox::<3>(), s in prop::collection::vec((any::<u8>(), 0.0..=1.0f64), 6)) {
        let p = point_in(&a, &s[..3]);
        let r = point_in(&b, &s[3..]);
        let d: BigRational = (0..3).map(|k| q(p[k]) * q(r[k])).sum();
        prop_assert!(encloses(dot(&a, &b), &d));
        let c = cross(&a, &b);
        let exact_c = [
            q(p[1]) * q(r[2]) - q(p[2]) * q(r[1]),
            q(p[2]) * q(r[0]) - q(p[0]) * q(r[2]),
            q(p[0]) * q(r[1]) - q(p[1]) * q(r[0]),
        ];
        for k in 0..3 {
            prop_assert!(encloses(c[k], &exact_c[k]));
        }
        let a2 = IVec::<2>::new(a[0], a[1]);
        let b2 = IVec::<2>::new(b[0], b[1]);
        prop_assert!(encloses(det(&a2, &b2), &(q(p[0]) * q(r[1]) - q(p[1]) * q(r[0]))));
        // ‖p‖ ∈ norm(a) ⇔ lo² ≤ Σp² ≤ hi².
        let n = norm(&a);
        let s2: BigRational = p.iter().map(|&c| q(c) * q(c)).sum();
        prop_assert!(q(n.inf()) * q(n.inf()) <= s2 && s2 <= q(n.sup()) * q(n.sup()));
    }

    #[test]
    fn normalize_encloses_and_is_tight_3d(v in ibox::<3>(), s in prop::collection::vec((any::<u8>(), 0.0..=1.0f64), 3)) {
        check_normalize(&v, &s)?;
    }

    #[test]
    fn normalize_encloses_and_is_tight_2d(v in ibox::<2>(), s in prop::collection::vec((any::<u8>(), 0.0..=1.0f64), 2)) {
        check_normalize(&v, &s)?;
    }
}

fn check_normalize<const D: usize>(v: &IVec<D>, s: &[(u8, f64)]) -> Result<(), TestCaseError> {
    let u = normalize(v);
    let p = point_in(v, s);
    if p.iter().any(|&c| c != 0.0) {
        for k in 0..D {
            prop_assert!(
                unit_in(u[k], p[k], &p),
                "normalize{v:?} = {u:?} misses {p:?}"
            );
        }
    }
    // Tightness: every bound is attained (to rounding) at a point whose
    // coordinates are bounds of the box or 0; those points are enumerated.
    let choices: Vec<Vec<f64>> = (0..D)
        .map(|k| {
            let mut c = vec![v[k].inf(), v[k].sup()];
            if v[k].contains(0.0) {
                c.push(0.0);
            }
            c
        })
        .collect();
    let mut lo = [f64::INFINITY; D];
    let mut hi = [f64::NEG_INFINITY; D];
    let mut idx = vec![0usize; D];
    loop {
        let pt: Vec<f64> = (0..D).map(|k| choices[k][idx[k]]).collect();
        let n = pt.iter().map(|c| c * c).sum::<f64>().sqrt();
        if n > 0.0 {
            for k in 0..D {
                lo[k] = lo[k].min(pt[k] / n);
                hi[k] = hi[k].max(pt[k] / n);
            }
        }
        let mut k = 0;
        while k < D {
            idx[k] += 1;
            if idx[k] < choices[k].len() {
                break;
            }
            idx[k] = 0;
            k += 1;
        }
        if k == D {
            break;
        }
    }
    for k in 0..D {
        if lo[k] <= hi[k] {
            prop_assert!(
                u[k].inf() >= lo[k] - 1e-14 && u[k].sup() <= hi[k] + 1e-14,
                "normalize{v:?}[{k}] = {:?}, extreme points give [{}, {}]",
                u[k],
                lo[k],
                hi[k]
            );
        }
    }
    Ok(())
}

#[test]
fn normalize_is_much_tighter_than_the_naive_quotient() {
    let i = |a, b| Interval::new(a, b).unwrap();
    let v = IVec::<2>::new(i(1.0, 3.0), i(2.0, 4.0));
    let u = normalize(&v);
    let n = norm(&v);
    for k in 0..2 {
        let naive = v[k] / n;
        assert!(u[k].subset(naive));
        assert!(
            u[k].wid() < 0.6 * naive.wid(),
            "{:?} vs naive {:?}",
            u[k],
            naive
        );
    }
    // Exact range: x/‖v‖ over the box is [1/√17, 3/√13].
    assert!(u[0].contains(1.0 / 17f64.sqrt()) && u[0].contains(3.0 / 13f64.sqrt()));
    assert!(u[0].inf() > 1.0 / 17f64.sqrt() - 1e-15 && u[0].sup() < 3.0 / 13f64.sqrt() + 1e-15);
}
