//! Interval invariants: enclosure of the exact result, tightness where the
//! crate promises it, and valid bounds (never NaN, `lo ≤ hi` or empty, no
//! `−0.0`).
//!
//! * [`check_arith`]: constructors, `+ − × ÷ recip neg sqr sqrt` (with
//!   interval and `f64` operands), the numeric functions and set operations,
//!   each against exact rational arithmetic: the result must be exactly the
//!   exact hull rounded outward.
//! * [`check_elementary`]: `exp ln sin cos tan asin acos atan atan2 abs min
//!   max` must contain libm's value at sample points (widened by 1 ulp for
//!   libm's own error), stay in the function's range, and be empty exactly
//!   when the argument misses the domain.
//! * [`check_vector`]: the box functions (`dot norm_sqr norm det cross
//!   normalize hull intersection mid contains`) must contain the exact value at
//!   sample points of the boxes.

use crate::bytes::Bytes;
use crate::exact::{cmp_with_unit, next_down, next_up, rat, round_down, round_up, Ext};
use iavoid_interval::{self as ia, IVec, Interval};
use nalgebra::SVector;
use num_rational::BigRational;
use num_traits::Zero;
use std::cmp::Ordering;

/// Panic unless `x` has valid bounds: the empty pair `(+inf, −inf)`, or
/// `lo ≤ hi` with `lo < +inf`, `hi > −inf`; never NaN, never `−0.0`.
pub fn assert_valid(x: Interval, what: &str) {
    let (lo, hi) = (x.inf(), x.sup());
    assert!(!lo.is_nan() && !hi.is_nan(), "{what}: NaN bound {x:?}");
    if x.is_empty() {
        assert!(
            lo == f64::INFINITY && hi == f64::NEG_INFINITY,
            "{what}: empty with bounds ({lo}, {hi})"
        );
        return;
    }
    assert!(
        lo <= hi && lo != f64::INFINITY && hi != f64::NEG_INFINITY,
        "{what}: invalid bounds ({lo}, {hi})"
    );
    assert!(
        lo.to_bits() != (-0.0f64).to_bits() && hi.to_bits() != (-0.0f64).to_bits(),
        "{what}: -0.0 bound in {x:?}"
    );
}

/// Read an interval: mostly from two arbitrary `f64`s (checking what
/// `Interval::new` accepts), sometimes the empty set or the whole line.
pub fn read_interval(r: &mut Bytes<'_>) -> Interval {
    match r.below(16) {
        0 => Interval::EMPTY,
        1 => Interval::ENTIRE,
        2 => {
            let x = r.f64();
            let p = Interval::point(x);
            assert_valid(p, "point");
            if x.is_finite() {
                assert!(p.inf() == x && p.sup() == x, "point({x}) = {p:?}");
            } else {
                assert!(p.is_empty(), "point({x}) should be empty");
            }
            p
        }
        _ => {
            let (a, b) = (r.f64(), r.f64());
            let accept = a <= b && a != f64::INFINITY && b != f64::NEG_INFINITY;
            match Interval::new(a, b) {
                Some(x) => {
                    assert!(accept, "new({a}, {b}) accepted");
                    assert_valid(x, "new");
                    assert!(x.inf() == a && x.sup() == b, "new({a}, {b}) = {x:?}");
                    x
                }
                None => {
                    assert!(!accept, "new({a}, {b}) rejected");
                    Interval::new(b, a).unwrap_or(Interval::EMPTY)
                }
            }
        }
    }
}

/// Whether the exact value `v` is a member of `x` (unbounded sides are open:
/// ±∞ is never a member).
fn member(x: Interval, v: &Ext) -> bool {
    !x.is_empty() && matches!(v, Ext::Fin(_)) && Ext::of(x.inf()) <= *v && *v <= Ext::of(x.sup())
}

/// An exact hull `[lo, hi]`, or `None` for the empty set.
type Hull = Option<(Ext, Ext)>;

/// `x` must be exactly the hull `[lo, hi]` rounded outward (`None`: empty).
fn assert_tight(x: Interval, hull: Option<(Ext, Ext)>, what: &str) {
    assert_valid(x, what);
    match hull {
        None => assert!(x.is_empty(), "{what}: expected empty, got {x:?}"),
        Some((lo, hi)) => {
            let (elo, ehi) = (round_down(&lo), round_up(&hi));
            assert!(
                x.inf() == elo && x.sup() == ehi,
                "{what}: got {x:?}, exact hull rounded outward is [{elo:?}, {ehi:?}]"
            );
        }
    }
}

fn bounds(x: Interval) -> [Ext; 2] {
    [Ext::of(x.inf()), Ext::of(x.sup())]
}

fn hull_of(values: impl IntoIterator<Item = Ext>) -> Option<(Ext, Ext)> {
    let mut it = values.into_iter();
    let first = it.next()?;
    let (lo, hi) = it.fold((first.clone(), first), |(lo, hi), v| {
        (lo.min(v.clone()), hi.max(v))
    });
    Some((lo, hi))
}

/// The exact hull of `x ∘ y` for `∘ ∈ {+, −, ×}` from the corners (the
/// operations are monotone in each argument on each sign-orthant, and
/// `0 · ∞ = 0` for the set-based product).
fn corner_hull(
    x: Interval,
    y: Interval,
    f: impl Fn(&Ext, &Ext) -> Option<Ext>,
) -> Option<(Ext, Ext)> {
    if x.is_empty() || y.is_empty() {
        return None;
    }
    let vals: Vec<Ext> = bounds(x)
        .iter()
        .flat_map(|a| {
            bounds(y)
                .into_iter()
                .filter_map(|b| f(a, &b))
                .collect::<Vec<_>>()
        })
        .collect();
    hull_of(vals)
}

/// An endpoint of the nonzero part of a divisor: a value, or 0 approached
/// from above / below.
enum DivisorEnd {
    Value(Ext),
    ZeroFrom(i32),
}

/// The exact hull of `{a / b : a ∈ x, b ∈ y, b ≠ 0}`: split `y` into its
/// positive and negative parts (each monotone in both arguments) and take the
/// corners, with `a / 0± = ±∞·sign(a)` (or 0 for `a = 0`) as limits.
fn div_hull(x: Interval, y: Interval) -> Option<(Ext, Ext)> {
    if x.is_empty() || y.is_empty() || (y.inf() == 0.0 && y.sup() == 0.0) {
        return None;
    }
    let (b1, b2) = (y.inf(), y.sup());
    let mut parts: Vec<[DivisorEnd; 2]> = Vec::new();
    if b2 > 0.0 {
        let low = if b1 > 0.0 {
            DivisorEnd::Value(Ext::of(b1))
        } else {
            DivisorEnd::ZeroFrom(1)
        };
        parts.push([low, DivisorEnd::Value(Ext::of(b2))]);
    }
    if b1 < 0.0 {
        let high = if b2 < 0.0 {
            DivisorEnd::Value(Ext::of(b2))
        } else {
            DivisorEnd::ZeroFrom(-1)
        };
        parts.push([DivisorEnd::Value(Ext::of(b1)), high]);
    }
    let mut vals = Vec::new();
    for part in &parts {
        for a in bounds(x) {
            for end in part {
                let q = match end {
                    DivisorEnd::Value(b) => a.div(b),
                    DivisorEnd::ZeroFrom(s) => Some(match a.signum() * s {
                        0 => Ext::Fin(BigRational::zero()),
                        1 => Ext::PosInf,
                        _ => Ext::NegInf,
                    }),
                };
                vals.extend(q);
            }
        }
    }
    hull_of(vals)
}

fn sqr_hull(x: Interval) -> Option<(Ext, Ext)> {
    if x.is_empty() {
        return None;
    }
    let [a, b] = bounds(x);
    let (sa, sb) = (a.mul(&a), b.mul(&b));
    let hi = sa.clone().max(sb.clone());
    let lo = if x.inf() <= 0.0 && x.sup() >= 0.0 {
        Ext::Fin(BigRational::zero())
    } else {
        sa.min(sb)
    };
    Some((lo, hi))
}

/// `s` must be the tight outward-rounded square root of `x`.
fn check_sqrt(x: Interval, s: Interval) {
    assert_valid(s, "sqrt");
    if x.is_empty() || x.sup() < 0.0 {
        assert!(s.is_empty(), "sqrt({x:?}) = {s:?}, expected empty");
        return;
    }
    assert!(!s.is_empty() && s.inf() >= 0.0, "sqrt({x:?}) = {s:?}");
    let a = rat(x.inf().max(0.0));
    let lo = s.inf();
    assert!(
        rat(lo) * rat(lo) <= a && rat(next_up(lo)) * rat(next_up(lo)) > a,
        "sqrt({x:?}) = {s:?}: lower bound not the tight rounding of sqrt({})",
        x.inf().max(0.0)
    );
    if x.sup() == f64::INFINITY {
        assert!(s.sup() == f64::INFINITY, "sqrt({x:?}) = {s:?}");
    } else {
        let b = rat(x.sup());
        let hi = s.sup();
        let below = next_down(hi).max(0.0);
        assert!(
            rat(hi) * rat(hi) >= b && (hi == 0.0 || rat(below) * rat(below) < b),
            "sqrt({x:?}) = {s:?}: upper bound not the tight rounding of sqrt({})",
            x.sup()
        );
    }
}

fn check_numeric(x: Interval) {
    let (mid, rad, wid, mag, mig) = (x.mid(), x.rad(), x.wid(), x.mag(), x.mig());
    if x.is_empty() {
        for (name, v) in [
            ("mid", mid),
            ("rad", rad),
            ("wid", wid),
            ("mag", mag),
            ("mig", mig),
        ] {
            assert!(v.is_nan(), "{name}(empty) = {v}");
        }
        return;
    }
    assert!(mid.is_finite() && x.contains(mid), "mid({x:?}) = {mid}");
    // Tight midpoint for bounded intervals: within half an ulp of the exact one
    // (rounded to nearest), checked as: no double is strictly closer.
    if x.is_bounded() {
        let exact = (rat(x.inf()) + rat(x.sup())) / rat(2.0);
        let err = |m: f64| {
            if !m.is_finite() {
                return rat(f64::MAX) * rat(4.0); // farther than any finite candidate
            }
            let d = rat(m) - &exact;
            if d < BigRational::zero() {
                -d
            } else {
                d
            }
        };
        let e = err(mid);
        assert!(
            err(next_up(mid)) >= e && err(next_down(mid)) >= e,
            "mid({x:?}) = {mid} is not the nearest double to the midpoint"
        );
    }
    assert!(rad >= 0.0, "rad({x:?}) = {rad}");
    if rad.is_finite() {
        let (m, r) = (rat(mid), rat(rad));
        assert!(
            &m - &r <= rat(x.inf()) && rat(x.sup()) <= &m + &r,
            "[mid − rad, mid + rad] = [{mid} − {rad}, {mid} + {rad}] misses {x:?}"
        );
    } else {
        assert!(!x.is_bounded(), "rad({x:?}) = inf");
    }
    let exact_wid = Ext::of(x.sup()).add(&Ext::of(x.inf()).neg());
    if let Some(w) = exact_wid {
        assert!(wid == round_up(&w), "wid({x:?}) = {wid}");
    }
    assert!(
        mag == x.inf().abs().max(x.sup().abs()),
        "mag({x:?}) = {mag}"
    );
    let want_mig = if x.contains(0.0) {
        0.0
    } else {
        x.inf().abs().min(x.sup().abs())
    };
    assert!(mig == want_mig, "mig({x:?}) = {mig}");
}

fn check_set_ops(x: Interval, y: Interval) {
    let h = x.hull(y);
    let expect_h = if x.is_empty() {
        y
    } else if y.is_empty() {
        x
    } else {
        Interval::new(x.inf().min(y.inf()), x.sup().max(y.sup())).expect("hull bounds")
    };
    assert_valid(h, "hull");
    assert!(h == expect_h, "hull({x:?}, {y:?}) = {h:?}");
    let i = x.intersection(y);
    assert_valid(i, "intersection");
    let (lo, hi) = (x.inf().max(y.inf()), x.sup().min(y.sup()));
    let expect_i = Interval::new(lo, hi).unwrap_or(Interval::EMPTY);
    assert!(i == expect_i, "intersection({x:?}, {y:?}) = {i:?}");
    let subset = x.is_empty() || (!y.is_empty() && y.inf() <= x.inf() && x.sup() <= y.sup());
    assert!(x.subset(y) == subset, "subset({x:?}, {y:?})");
    // Each bound strictly inside, or both infinite on that side.
    let ninf = f64::NEG_INFINITY;
    let lo_ok = y.inf() < x.inf() || (y.inf() == ninf && x.inf() == ninf);
    let hi_ok = x.sup() < y.sup() || (x.sup() == f64::INFINITY && y.sup() == f64::INFINITY);
    let interior = x.is_empty() || (!y.is_empty() && lo_ok && hi_ok);
    assert!(
        x.interior(y) == interior,
        "interior({x:?}, {y:?}) = {}",
        x.interior(y)
    );
    assert!(
        x.disjoint(y) == expect_i.is_empty(),
        "disjoint({x:?}, {y:?})"
    );
    assert!(x.is_entire() == (x == Interval::ENTIRE), "is_entire({x:?})");
    assert!(
        x.is_bounded() == (x.is_empty() || (x.inf().is_finite() && x.sup().is_finite())),
        "is_bounded({x:?})"
    );
    assert!(
        x.is_singleton() == (!x.is_empty() && x.inf() == x.sup()),
        "is_singleton({x:?})"
    );
}

/// Finite members of `x` worth testing: the (finite) ends, the midpoint,
/// `extra` interior points chosen by the fuzzer, and fuzzer values that land
/// inside.
fn samples(x: Interval, r: &mut Bytes<'_>, extra: usize) -> Vec<f64> {
    if x.is_empty() {
        return Vec::new();
    }
    let lo = x.inf().max(-f64::MAX);
    let hi = x.sup().min(f64::MAX);
    let mut v = vec![lo, hi, (0.5 * lo + 0.5 * hi).clamp(lo, hi)];
    for _ in 0..extra {
        let t = f64::from(r.u8()) / 255.0;
        v.push((lo * (1.0 - t) + hi * t).clamp(lo, hi));
        let f = r.f64();
        if x.contains(f) {
            v.push(f);
        }
    }
    // −0.0 and +0.0 are the same member.
    v.into_iter().map(|s| s + 0.0).collect()
}

/// Constructors, `+ − × ÷ recip neg sqr sqrt` (interval and `f64`
/// operands), numeric functions and set operations against exact arithmetic.
pub fn check_arith(data: &[u8]) {
    let mut r = Bytes::new(data);
    let x = read_interval(&mut r);
    let y = read_interval(&mut r);
    let f = r.f64();

    let add = |a: &Ext, b: &Ext| a.add(b);
    let sub = |a: &Ext, b: &Ext| a.add(&b.neg());
    let mul = |a: &Ext, b: &Ext| Some(a.mul(b));
    let ops: [(&str, Interval, Hull); 7] = [
        ("add", x + y, corner_hull(x, y, add)),
        ("sub", x - y, corner_hull(x, y, sub)),
        ("mul", x * y, corner_hull(x, y, mul)),
        ("div", x / y, div_hull(x, y)),
        ("recip", x.recip(), div_hull(Interval::ONE, x)),
        ("neg", -x, corner_hull(Interval::ZERO, x, sub)),
        ("sqr", x.sqr(), sqr_hull(x)),
    ];
    for (name, got, hull) in ops {
        assert_tight(got, hull, &format!("{name}({x:?}, {y:?})"));
    }
    check_sqrt(x, x.sqrt());

    // f64 operands behave as the point interval; compound assignment agrees.
    let p = Interval::point(f);
    assert!(x + f == x + p && x - f == x - p, "x ± f64 ({x:?}, {f})");
    assert!(x * f == x * p && x / f == x / p, "x ×÷ f64 ({x:?}, {f})");
    let mut z = x;
    z += y;
    z -= y;
    assert!(z == (x + y) - y, "+= -= disagree with + -");
    let mut w = x;
    w *= y;
    w /= y;
    assert!(w == (x * y) / y, "*= /= disagree with * /");

    // around(c, r) encloses [c − r, c + r], tightly.
    let (c, rad) = (r.f64(), r.f64());
    match Interval::around(c, rad) {
        Some(a) => {
            assert!(c.is_finite() && rad >= 0.0, "around({c}, {rad}) accepted");
            let hull = Some((
                Ext::of(c).add(&Ext::of(rad).neg()).expect("finite c"),
                Ext::of(c).add(&Ext::of(rad)).expect("finite c"),
            ));
            assert_tight(a, hull, &format!("around({c}, {rad})"));
        }
        None => assert!(
            !(c.is_finite() && rad >= 0.0),
            "around({c}, {rad}) rejected"
        ),
    }

    check_numeric(x);
    check_set_ops(x, y);
    for s in samples(x, &mut r, 2) {
        assert!(x.contains(s), "contains({x:?}, {s})");
        assert!(
            !y.contains(s) || y.intersection(x).contains(s),
            "intersection misses {s}"
        );
    }
    assert!(
        !x.contains(f64::NAN) && !x.contains(f64::INFINITY),
        "contains(non-finite)"
    );
}

/// The exact result `e` (of a libm value `y` within `ulps` of it) may lie in
/// `[y − ulps, y + ulps]`; the enclosure must meet that range.
fn assert_meets(result: Interval, y: f64, ulps: u32, what: &str) {
    assert!(!y.is_nan(), "{what}: libm gave NaN");
    let (mut lo, mut hi) = (y, y);
    for _ in 0..ulps {
        (lo, hi) = (next_down(lo), next_up(hi));
    }
    assert!(
        !result.is_empty() && result.inf() <= hi && lo <= result.sup(),
        "{what}: result {result:?} misses libm value {y:?}"
    );
}

/// Ulps by which libm may miss at `s`: 1 where documented; glibc's trig of
/// huge arguments is off by up to 14 (the interval versions reduce those
/// themselves, so libm is only a loose reference there).
fn libm_ulps(periodic: bool, s: f64) -> u32 {
    if periodic && s.abs() >= 524_288.0 {
        64
    } else {
        1
    }
}

type Unary = fn(Interval) -> Interval;

/// One elementary function: interval version, libm version, domain and range.
struct Elementary {
    name: &'static str,
    interval: Unary,
    point: fn(f64) -> f64,
    domain: fn(f64) -> bool,
    range: (f64, f64),
    /// The function's extrema/poles sit at multiples of π/2: sample there.
    periodic: bool,
}

const HALF_PI_UP: f64 = 1.5707963267948968;
const PI_UP: f64 = 3.1415926535897936;

fn elementaries() -> [Elementary; 9] {
    let all = |_: f64| true;
    let e = |name, interval, point, domain, range, periodic| Elementary {
        name,
        interval,
        point,
        domain,
        range,
        periodic,
    };
    let inf = f64::INFINITY;
    [
        e(
            "exp",
            Interval::exp as Unary,
            f64::exp as fn(f64) -> f64,
            all as fn(f64) -> bool,
            (0.0, inf),
            false,
        ),
        e("ln", Interval::ln, f64::ln, |x| x > 0.0, (-inf, inf), false),
        e(
            "log",
            Interval::log,
            f64::ln,
            |x| x > 0.0,
            (-inf, inf),
            false,
        ),
        e("sin", Interval::sin, f64::sin, all, (-1.0, 1.0), true),
        e("cos", Interval::cos, f64::cos, all, (-1.0, 1.0), true),
        e("tan", Interval::tan, f64::tan, all, (-inf, inf), true),
        e(
            "asin",
            Interval::asin,
            f64::asin,
            |x| x.abs() <= 1.0,
            (-HALF_PI_UP, HALF_PI_UP),
            false,
        ),
        e(
            "acos",
            Interval::acos,
            f64::acos,
            |x| x.abs() <= 1.0,
            (0.0, PI_UP),
            false,
        ),
        e(
            "atan",
            Interval::atan,
            f64::atan,
            all,
            (-HALF_PI_UP, HALF_PI_UP),
            false,
        ),
    ]
}

/// Doubles nearest to `k·π/2` inside `x` (and their neighbours), for moderate
/// bounds: where sin/cos reach ±1 or 0 and tan has poles.
fn quarter_turns(x: Interval) -> Vec<f64> {
    let lo = x.inf().max(-1e15);
    if x.is_empty() || lo > 1e15 {
        return Vec::new();
    }
    let k0 = (lo / std::f64::consts::FRAC_PI_2).floor();
    (0..8)
        .map(|k| (k0 + f64::from(k)) * std::f64::consts::FRAC_PI_2)
        .flat_map(|c| [next_down(c), c, next_up(c)])
        .filter(|&c| x.contains(c))
        .collect()
}

/// Whether `x` contains a double in `f`'s domain (the domains here are
/// intervals: test the clamped ends).
fn meets_domain(x: Interval, domain: fn(f64) -> bool) -> bool {
    if x.is_empty() {
        return false;
    }
    let candidates = [
        x.inf().max(-f64::MAX),
        x.sup().min(f64::MAX),
        1.0,
        -1.0,
        f64::MIN_POSITIVE,
    ];
    candidates.iter().any(|&c| x.contains(c) && domain(c))
}

/// Elementary functions against libm at sample points, plus range and domain.
pub fn check_elementary(data: &[u8]) {
    let mut r = Bytes::new(data);
    let x = read_interval(&mut r);
    let y = read_interval(&mut r);
    let mut points = samples(x, &mut r, 3);
    points.extend(quarter_turns(x));
    for f in elementaries() {
        let got = (f.interval)(x);
        let what = format!("{}({x:?})", f.name);
        assert_valid(got, &what);
        assert!(
            got.is_empty() != meets_domain(x, f.domain),
            "{what} = {got:?}: emptiness disagrees with the domain"
        );
        if !got.is_empty() {
            assert!(
                f.range.0 <= got.inf() && got.sup() <= f.range.1,
                "{what} = {got:?} leaves the range {:?}",
                f.range
            );
        }
        for &s in points.iter().filter(|&&s| (f.domain)(s)) {
            let ulps = libm_ulps(f.periodic, s);
            assert_meets(got, (f.point)(s), ulps, &format!("{what} at {s:?}"));
        }
        if f.periodic && x.is_bounded() && !x.is_empty() && x.wid() > 7.0 && f.name != "tan" {
            assert!(
                got == Interval::new(-1.0, 1.0).unwrap(),
                "{what} = {got:?} over a full period"
            );
        }
    }

    // abs, min, max are exact.
    let a = x.abs();
    assert_valid(a, "abs");
    let want = if x.is_empty() {
        Interval::EMPTY
    } else {
        Interval::new(x.mig(), x.mag()).expect("abs bounds")
    };
    assert!(a == want, "abs({x:?}) = {a:?}");
    for (name, got, pick) in [
        ("min", x.min(y), f64::min as fn(f64, f64) -> f64),
        ("max", x.max(y), f64::max),
    ] {
        assert_valid(got, name);
        let want = if x.is_empty() || y.is_empty() {
            Interval::EMPTY
        } else {
            Interval::new(pick(x.inf(), y.inf()), pick(x.sup(), y.sup())).expect("bounds")
        };
        assert!(got == want, "{name}({x:?}, {y:?}) = {got:?}");
    }

    // atan2 over the box y × x, at sample pairs (the origin excluded).
    let t = ia::atan2(y, x);
    assert!(t == y.atan2(x), "atan2 function and method disagree");
    let what = format!("atan2({y:?}, {x:?})");
    assert_valid(t, &what);
    let only_origin = y == Interval::ZERO && x == Interval::ZERO;
    assert!(
        t.is_empty() == (x.is_empty() || y.is_empty() || only_origin),
        "{what} = {t:?}: emptiness"
    );
    if !t.is_empty() {
        assert!(
            -PI_UP <= t.inf() && t.sup() <= PI_UP,
            "{what} = {t:?} leaves [-π, π]"
        );
    }
    let mut ys = samples(y, &mut r, 2);
    if y.contains(0.0) {
        ys.push(0.0);
    }
    let mut xs = points.clone();
    if x.contains(0.0) {
        xs.push(0.0);
    }
    for &b in &ys {
        for &a in &xs {
            if a == 0.0 && b == 0.0 {
                continue;
            }
            assert_meets(t, b.atan2(a), 1, &format!("{what} at ({b:?}, {a:?})"));
        }
    }
}

fn read_box<const D: usize>(r: &mut Bytes<'_>) -> IVec<D> {
    IVec::<D>::from_fn(|_, _| read_interval(r))
}

/// Sample points of a nonempty box: its (clamped) corners and `extra`
/// fuzzer-chosen points.
fn box_samples<const D: usize>(
    b: &IVec<D>,
    r: &mut Bytes<'_>,
    extra: usize,
) -> Vec<SVector<f64, D>> {
    if ia::is_empty(b) {
        return Vec::new();
    }
    let per: Vec<Vec<f64>> = (0..D).map(|k| samples(b[k], r, 1)).collect();
    let mut out = Vec::new();
    for corner in 0..(1usize << D) {
        out.push(SVector::<f64, D>::from_fn(|k, _| per[k][(corner >> k) & 1]));
    }
    for e in 0..extra {
        out.push(SVector::<f64, D>::from_fn(|k, _| {
            per[k][(e + k) % per[k].len()]
        }));
        out.push(SVector::<f64, D>::from_fn(|k, _| {
            per[k][r.below(per[k].len())]
        }));
    }
    out
}

fn exact_dot(p: &[f64], q: &[f64]) -> Ext {
    Ext::Fin(p.iter().zip(q).map(|(a, b)| rat(*a) * rat(*b)).sum())
}

fn assert_member(x: Interval, v: &Ext, what: &str) {
    assert!(member(x, v), "{what}: {x:?} misses the exact value");
}

/// The box functions against exact values at sample points.
fn check_box<const D: usize>(r: &mut Bytes<'_>) {
    let a = read_box::<D>(r);
    let b = read_box::<D>(r);
    let pa = box_samples(&a, r, 2);
    let pb = box_samples(&b, r, 2);

    let dot = ia::dot(&a, &b);
    let nsq = ia::norm_sqr(&a);
    let norm = ia::norm(&a);
    let unit = ia::normalize(&a);
    for (name, x) in [("dot", dot), ("norm_sqr", nsq), ("norm", norm)] {
        assert_valid(x, name);
    }
    let empty_a = ia::is_empty(&a);
    assert!(
        norm.is_empty() == empty_a && nsq.is_empty() == empty_a,
        "norm emptiness"
    );
    assert!(
        dot.is_empty() == (empty_a || ia::is_empty(&b)),
        "dot emptiness"
    );
    for k in 0..D {
        assert_valid(unit[k], "normalize");
        assert!(unit[k].is_empty() == empty_a, "normalize emptiness");
        if !empty_a {
            assert!(
                -1.0 <= unit[k].inf() && unit[k].sup() <= 1.0,
                "normalize outside [-1, 1]"
            );
        }
    }
    for p in &pa {
        let s = exact_dot(p.as_slice(), p.as_slice());
        assert_member(nsq, &s, &format!("norm_sqr({a:?}) at {p:?}"));
        let Ext::Fin(s) = s else { unreachable!() };
        // norm: lo² ≤ s ≤ hi².
        let (lo, hi) = (norm.inf(), norm.sup());
        assert!(
            lo >= 0.0 && rat(lo) * rat(lo) <= s && (hi == f64::INFINITY || rat(hi) * rat(hi) >= s),
            "norm({a:?}) = {norm:?} misses ‖{p:?}‖"
        );
        if !s.is_zero() {
            for k in 0..D {
                let pk = rat(p[k]);
                let (u, what) = (unit[k], format!("normalize({a:?})[{k}] at {p:?}"));
                assert!(
                    cmp_with_unit(u.inf(), &pk, &s) != Ordering::Greater
                        && cmp_with_unit(u.sup(), &pk, &s) != Ordering::Less,
                    "{what}: {u:?} misses the exact component"
                );
            }
        }
        for q in &pb {
            let what = format!("dot({a:?}, {b:?}) at {p:?}, {q:?}");
            assert_member(dot, &exact_dot(p.as_slice(), q.as_slice()), &what);
        }
    }
    if D == 2 {
        let (a2, b2) = (
            IVec::<2>::from_fn(|k, _| a[k]),
            IVec::<2>::from_fn(|k, _| b[k]),
        );
        let det = ia::det(&a2, &b2);
        assert_valid(det, "det");
        for p in &pa {
            for q in &pb {
                let v = Ext::Fin(rat(p[0]) * rat(q[1]) - rat(p[1]) * rat(q[0]));
                assert_member(det, &v, &format!("det({a:?}, {b:?}) at {p:?}, {q:?}"));
            }
        }
    } else {
        let (a3, b3) = (
            IVec::<3>::from_fn(|k, _| a[k]),
            IVec::<3>::from_fn(|k, _| b[k]),
        );
        let c = ia::cross(&a3, &b3);
        for p in &pa {
            for q in &pb {
                for k in 0..3 {
                    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                    assert_valid(c[k], "cross");
                    let v = Ext::Fin(rat(p[i]) * rat(q[j]) - rat(p[j]) * rat(q[i]));
                    assert_member(
                        c[k],
                        &v,
                        &format!("cross({a:?}, {b:?})[{k}] at {p:?}, {q:?}"),
                    );
                }
            }
        }
    }

    let h = ia::hull(&a, &b);
    let i = ia::intersection(&a, &b);
    for k in 0..D {
        assert_valid(h[k], "hull");
        assert_valid(i[k], "intersection");
    }
    for p in pa.iter().chain(&pb) {
        assert!(ia::contains(&h, p), "hull({a:?}, {b:?}) misses {p:?}");
    }
    for p in &pa {
        assert!(ia::contains(&a, p), "contains({a:?}, {p:?})");
        assert!(ia::contains(&ia::from_point(p), p), "from_point({p:?})");
        if ia::contains(&b, p) {
            assert!(
                ia::contains(&i, p),
                "intersection({a:?}, {b:?}) misses {p:?}"
            );
        }
    }
    let some_empty = (0..D).any(|k| a[k].intersection(b[k]).is_empty());
    assert!(ia::is_empty(&i) == some_empty, "intersection emptiness");
    if some_empty {
        assert!(
            i.iter().all(|c| c.is_empty()),
            "empty intersection not all-empty"
        );
    } else {
        for k in 0..D {
            assert!(
                i[k].subset(a[k]) && i[k].subset(b[k]),
                "intersection too wide"
            );
        }
    }
    if !empty_a {
        let m = ia::mid(&a);
        assert!(ia::contains(&a, &m), "mid({a:?}) = {m:?} outside");
    }
}

/// Box functions in 2D or 3D (the first byte chooses).
pub fn check_vector(data: &[u8]) {
    let mut r = Bytes::new(data);
    if r.flag() {
        check_box::<3>(&mut r);
    } else {
        check_box::<2>(&mut r);
    }
}

/// An argument anywhere in the double range: raw bits; a uniform binary
/// exponent (subnormals included) with random mantissa bits; the double
/// nearest `j·π/2` for a random `j` of any size, a few ulps moved (where
/// sin, cos, tan lose the most to a reduction); or a few ulps from 0 or ±1.
fn any_exponent_argument(r: &mut Bytes<'_>) -> f64 {
    let x = match r.below(4) {
        0 => r.raw_f64(),
        1 => {
            let biased = u64::from(u16::from_le_bytes([r.u8(), r.u8()])) % 2047;
            let mut m = 0u64;
            for _ in 0..7 {
                m = (m << 8) | u64::from(r.u8());
            }
            let sign = u64::from(r.flag()) << 63;
            f64::from_bits(sign | (biased << 52) | (m & ((1 << 52) - 1)))
        }
        2 => {
            let scale = 1 + r.below(256) as i32 * 4; // 2^1 ... 2^1021
            let y = (1.0 + f64::from(r.u8()) / 256.0) * 2f64.powi(scale.min(1021));
            let x = crate::reference::quarter_turn_near(y);
            if r.flag() {
                -x
            } else {
                x
            }
        }
        _ => [0.0, 1.0, -1.0][r.below(3)],
    };
    let x = if x.is_finite() { x } else { 1.0 };
    let steps = r.below(5) as i32 - 2;
    let mut moved = x;
    for _ in 0..steps.abs() {
        moved = if steps > 0 {
            next_up(moved)
        } else {
            next_down(moved)
        };
    }
    // A step past ±MAX is ±inf: keep the finite argument.
    if moved.is_finite() {
        moved
    } else {
        x
    }
}

/// The elementary functions at points anywhere in the double range against
/// the high-precision [`reference`](crate::reference): `f([x, x])` and
/// `f([x, x'])` (`x'` a few ulps above) must contain `f(x)` and `f(x')`
/// exactly: the whole reference bracket, or (when a double lies in the
/// bracket, e.g. `exp 0 = 1`) a point of it.
pub fn check_elementary_reference(data: &[u8]) {
    use crate::reference::{reference, Function};
    let mut r = Bytes::new(data);
    let x = any_exponent_argument(&mut r);
    let mut x2 = x;
    for _ in 0..r.below(4) {
        x2 = next_up(x2);
    }
    let x2 = if x2.is_finite() { x2 } else { x };
    for func in Function::ALL {
        let f: Unary = match func {
            Function::Exp => Interval::exp,
            Function::Ln => Interval::ln,
            Function::Sin => Interval::sin,
            Function::Cos => Interval::cos,
            Function::Tan => Interval::tan,
            Function::Asin => Interval::asin,
            Function::Acos => Interval::acos,
            Function::Atan => Interval::atan,
        };
        let point = f(Interval::point(x));
        let wide = f(Interval::new(x, x2).expect("x <= x2"));
        for (got, at, what) in [(point, x, "point"), (wide, x, "lo"), (wide, x2, "hi")] {
            let Some(want) = reference(func, at) else {
                continue;
            };
            let ok = if want.contains_a_double() {
                want.meets(got.inf(), got.sup())
            } else {
                want.inside(got.inf(), got.sup())
            };
            assert!(
                ok,
                "{func:?}([{x:e}, {x2:e}]) ({what}) = {got:?} misses the exact value at {at:e}: \
                 [{:e}, {:e}]",
                want.lo_f64(),
                want.hi_f64()
            );
        }
    }
}
