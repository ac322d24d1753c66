//! The ITF1788 test vectors (IEEE 1788 interval test suite, vendored under
//! `tests/data/` with its licence) for every operation this crate implements.
//!
//! * Correctly rounded operations (`+ − × ÷ recip sqr sqrt neg pos abs min max
//!   intersection convexHull`): the result must enclose the expected (tightest)
//!   interval and exceed it by at most 1 ulp per bound; the table counts how
//!   many are exactly tightest (the goal is all of them).
//! * Elementary functions (`exp log sin cos tan asin acos atan atan2`):
//!   containment of the expected interval plus at most [`MAX_EXCESS_ULPS`] per
//!   bound.
//! * Numeric functions and predicates: equality.
//!
//! Decorated cases (`_com`, `[nai]`, ...) and operations not implemented are
//! skipped and counted. Run with `-- --nocapture` to see the table.

use iavoid_interval::{atan2, Interval};
use num_bigint::BigInt;
use num_rational::BigRational;
use std::cmp::Ordering;
use std::collections::BTreeMap;

/// Largest excess per bound over the tightest result allowed for libm-based
/// functions: libm's ≤ 1 ulp plus the 2-ulp widening.
const MAX_EXCESS_ULPS: u64 = 4;

const FILES: &[&str] = &[
    "libieeep1788_elem.itl",
    "libieeep1788_num.itl",
    "libieeep1788_bool.itl",
    "libieeep1788_rec_bool.itl",
    "libieeep1788_set.itl",
    "c-xsc.itl",
    "fi_lib.itl",
    "mpfi.itl",
    "atan2.itl",
];

// ---------------------------------------------------------------- numbers

/// Exact value of a literal (`None` for ±infinity / NaN).
#[derive(Clone, Debug)]
enum Num {
    Finite(BigRational),
    PosInf,
    NegInf,
    NaN,
}

fn pow(base: u32, e: u32) -> BigInt {
    num_traits::pow(BigInt::from(base), e as usize)
}

fn scale(mut v: BigRational, base: u32, e: i64) -> BigRational {
    let p = BigRational::from_integer(pow(base, e.unsigned_abs() as u32));
    if e >= 0 {
        v *= p;
    } else {
        v /= p;
    }
    v
}

fn parse_num(s: &str) -> Option<Num> {
    let t = s.trim();
    let lower = t.to_ascii_lowercase();
    match lower.as_str() {
        "infinity" | "+infinity" | "inf" | "+inf" => return Some(Num::PosInf),
        "-infinity" | "-inf" => return Some(Num::NegInf),
        "nan" => return Some(Num::NaN),
        _ => {}
    }
    let (neg, body) = match lower.strip_prefix('-') {
        Some(b) => (true, b),
        None => (false, lower.strip_prefix('+').unwrap_or(&lower)),
    };
    let v = if let Some(hex) = body.strip_prefix("0x") {
        let (mant, exp) = match hex.split_once('p') {
            Some((m, e)) => (m, e.parse::<i64>().ok()?),
            None => (hex, 0),
        };
        let (int, frac) = mant.split_once('.').unwrap_or((mant, ""));
        let digits = format!("{int}{frac}");
        let n = BigInt::parse_bytes(
            if digits.is_empty() {
                b"0"
            } else {
                digits.as_bytes()
            },
            16,
        )?;
        scale(BigRational::from_integer(n), 2, exp - 4 * frac.len() as i64)
    } else {
        let (mant, exp) = match body.split_once('e') {
            Some((m, e)) => (m, e.parse::<i64>().ok()?),
            None => (body, 0),
        };
        let (int, frac) = mant.split_once('.').unwrap_or((mant, ""));
        let digits = format!("{int}{frac}");
        if digits.is_empty() || !digits.bytes().all(|c| c.is_ascii_digit()) {
            return None;
        }
        let n = BigInt::parse_bytes(digits.as_bytes(), 10)?;
        scale(BigRational::from_integer(n), 10, exp - frac.len() as i64)
    };
    Some(Num::Finite(if neg { -v } else { v }))
}

fn exact(x: f64) -> BigRational {
    BigRational::from_float(x).expect("finite")
}

/// Round an exact value to the nearest `f64` (ties to even).
fn round(v: &BigRational) -> f64 {
    let max = exact(f64::MAX);
    if v > &max {
        return f64::INFINITY; // literals never sit in (MAX, MAX + ulp/2)
    }
    if v < &-max {
        return f64::NEG_INFINITY;
    }
    // Start from an approximation and walk to lo ≤ v < next_up(lo).
    let approx = num_traits::ToPrimitive::to_f64(v).unwrap_or(0.0);
    let mut lo = if approx.is_finite() {
        approx
    } else {
        approx.signum() * f64::MAX
    };
    while &exact(lo) > v {
        lo = lo.next_down();
    }
    while lo < f64::MAX && &exact(lo.next_up()) <= v {
        lo = lo.next_up();
    }
    if &exact(lo) == v {
        return lo;
    }
    let hi = lo.next_up();
    let mid = (exact(lo) + exact(hi)) / BigRational::from_integer(BigInt::from(2));
    match v.cmp(&mid) {
        Ordering::Less => lo,
        Ordering::Greater => hi,
        Ordering::Equal if lo.to_bits() % 2 == 0 => lo,
        Ordering::Equal => hi,
    }
}

fn to_f64(n: &Num) -> f64 {
    match n {
        Num::Finite(v) => round(v),
        Num::PosInf => f64::INFINITY,
        Num::NegInf => f64::NEG_INFINITY,
        Num::NaN => f64::NAN,
    }
}

fn is_exact(n: &Num) -> bool {
    match n {
        Num::Finite(v) => {
            let r = round(v);
            r.is_finite() && &exact(r) == v
        }
        _ => true,
    }
}

// ---------------------------------------------------------------- tokens

#[derive(Clone, Debug)]
enum Tok {
    Interval(String),
    Word(String),
}

/// Split one side of a test line; `None` when it uses decorations / NaI.
fn tokenize(s: &str) -> Option<Vec<Tok>> {
    let mut out = Vec::new();
    let mut chars = s.chars().peekable();
    while let Some(&c) = chars.peek() {
        if c.is_whitespace() {
            chars.next();
        } else if c == '[' {
            chars.next();
            let mut body = String::new();
            for c in chars.by_ref() {
                if c == ']' {
                    break;
                }
                body.push(c);
            }
            if chars.peek() == Some(&'_') || body.trim().eq_ignore_ascii_case("nai") {
                return None;
            }
            out.push(Tok::Interval(body));
        } else {
            let mut w = String::new();
            while let Some(&c) = chars.peek() {
                if c.is_whitespace() || c == '[' {
                    break;
                }
                w.push(c);
                chars.next();
            }
            out.push(Tok::Word(w));
        }
    }
    Some(out)
}

/// An interval literal; `inexact` counts literals with a bound that is not a
/// double. Such bounds round to nearest, in arguments and expected results
/// alike, as ITF1788's binary64 back-ends write them (e.g. `abs [1.1, 2.1] =
/// [1.1, 2.1]` and `isSingleton [17.1, 17.1] = true` hold only so); every
/// other literal is exact, so the rounding does not matter for it.
fn interval(body: &str, inexact: &mut usize) -> Option<Interval> {
    let b = body.trim().to_ascii_lowercase();
    if b == "empty" {
        return Some(Interval::EMPTY);
    }
    if b == "entire" {
        return Some(Interval::ENTIRE);
    }
    let (l, u) = match b.split_once(',') {
        Some((l, u)) => (l.trim().to_string(), u.trim().to_string()),
        None => (b.clone(), b.clone()),
    };
    let (ln, un) = (parse_num(&l)?, parse_num(&u)?);
    if !is_exact(&ln) || !is_exact(&un) {
        *inexact += 1;
    }
    Interval::new(to_f64(&ln), to_f64(&un))
}

// ---------------------------------------------------------------- ops

#[derive(Clone, Copy, PartialEq, Debug)]
enum Kind {
    /// Correctly rounded: ≤ 1 ulp excess allowed, tightest counted.
    Tight,
    /// libm-based: containment plus a few ulps.
    Enclose,
    /// Exact value (numbers, booleans).
    Exact,
}

enum Got {
    I(Interval),
    F(Vec<f64>),
    B(bool),
}

fn kind(op: &str) -> Option<Kind> {
    Some(match op {
        "pos" | "neg" | "add" | "sub" | "mul" | "div" | "recip" | "sqr" | "sqrt" | "abs"
        | "min" | "max" | "intersection" | "convexHull" => Kind::Tight,
        "exp" | "log" | "sin" | "cos" | "tan" | "asin" | "acos" | "atan" | "atan2" => Kind::Enclose,
        "inf" | "sup" | "mid" | "rad" | "wid" | "mag" | "mig" | "midRad" | "isEmpty"
        | "isEntire" | "isSingleton" | "isMember" | "subset" | "interior" | "equal"
        | "disjoint" => Kind::Exact,
        _ => return None,
    })
}

fn eval(op: &str, a: &[Interval], nums: &[f64]) -> Option<Got> {
    let x = a.first().copied();
    let y = a.get(1).copied();
    let i1 = |f: fn(Interval) -> Interval| x.map(|x| Got::I(f(x)));
    let i2 = |f: fn(Interval, Interval) -> Interval| Some(Got::I(f(x?, y?)));
    let f1 = |f: fn(Interval) -> f64| x.map(|x| Got::F(vec![f(x)]));
    let b1 = |f: fn(Interval) -> bool| x.map(|x| Got::B(f(x)));
    let b2 = |f: fn(Interval, Interval) -> bool| Some(Got::B(f(x?, y?)));
    match op {
        "pos" => i1(|x| x),
        "neg" => i1(|x| -x),
        "add" => i2(|x, y| x + y),
        "sub" => i2(|x, y| x - y),
        "mul" => i2(|x, y| x * y),
        "div" => i2(|x, y| x / y),
        "recip" => i1(Interval::recip),
        "sqr" => i1(Interval::sqr),
        "sqrt" => i1(Interval::sqrt),
        "abs" => i1(Interval::abs),
        "min" => i2(Interval::min),
        "max" => i2(Interval::max),
        "intersection" => i2(Interval::intersection),
        "convexHull" => i2(Interval::hull),
        "exp" => i1(Interval::exp),
        "log" => i1(Interval::ln),
        "sin" => i1(Interval::sin),
        "cos" => i1(Interval::cos),
        "tan" => i1(Interval::tan),
        "asin" => i1(Interval::asin),
        "acos" => i1(Interval::acos),
        "atan" => i1(Interval::atan),
        "atan2" => i2(atan2),
        "inf" => f1(Interval::inf),
        "sup" => f1(Interval::sup),
        "mid" => f1(Interval::mid),
        "rad" => f1(Interval::rad),
        "wid" => f1(Interval::wid),
        "mag" => f1(Interval::mag),
        "mig" => f1(Interval::mig),
        "midRad" => x.map(|x| Got::F(vec![x.mid(), x.rad()])),
        "isEmpty" => b1(Interval::is_empty),
        "isEntire" => b1(Interval::is_entire),
        "isSingleton" => b1(Interval::is_singleton),
        "isMember" => Some(Got::B(x?.contains(*nums.first()?))),
        "subset" => b2(Interval::subset),
        "interior" => b2(Interval::interior),
        "equal" => b2(|x, y| x == y),
        "disjoint" => b2(Interval::disjoint),
        _ => None,
    }
}

/// Position of `x` in the ordered set of doubles (±0 equal, ±inf at the ends).
fn ord(x: f64) -> i64 {
    let b = (x + 0.0).to_bits() as i64;
    if b < 0 {
        i64::MIN - b
    } else {
        b
    }
}

fn ulps(a: f64, b: f64) -> u64 {
    ord(a).abs_diff(ord(b))
}

/// Per-bound excess in ulps of `got` over `want` if `got ⊇ want`.
fn excess(got: Interval, want: Interval) -> Option<u64> {
    if want.is_empty() {
        return got.is_empty().then_some(0);
    }
    if !want.subset(got) {
        return None;
    }
    Some(ulps(got.inf(), want.inf()).max(ulps(got.sup(), want.sup())))
}

#[derive(Default)]
struct Stats {
    run: usize,
    passed: usize,
    tightest: usize,
    max_excess: u64,
}

#[test]
fn itf1788_vectors() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data");
    let mut stats: BTreeMap<String, Stats> = BTreeMap::new();
    let mut skipped_decorated = 0usize;
    let mut skipped_ops: BTreeMap<String, usize> = BTreeMap::new();
    let mut inexact_inputs = 0usize;
    let mut failures = Vec::new();
    for file in FILES {
        let text = std::fs::read_to_string(format!("{dir}/{file}")).expect("vendored file");
        // Strip /* */ and // comments.
        let mut clean = String::new();
        let mut rest = text.as_str();
        while let Some(i) = rest.find("/*") {
            clean.push_str(&rest[..i]);
            rest = rest[i..].find("*/").map_or("", |j| &rest[i + j + 2..]);
        }
        clean.push_str(rest);
        for line in clean.lines() {
            let line = line.split("//").next().unwrap_or("").trim();
            let Some(stmt) = line.strip_suffix(';') else {
                continue;
            };
            let Some((lhs, rhs)) = stmt.split_once('=') else {
                continue;
            };
            let mut words = lhs.split_whitespace();
            let Some(op) = words.next() else { continue };
            let Some(k) = kind(op) else {
                *skipped_ops.entry(op.to_string()).or_default() += 1;
                continue;
            };
            let args_src = &lhs[lhs.find(op).unwrap_or(0) + op.len()..];
            let (Some(args), Some(want)) = (tokenize(args_src), tokenize(rhs)) else {
                skipped_decorated += 1;
                continue;
            };
            let mut ivs = Vec::new();
            let mut nums = Vec::new();
            let mut bad = false;
            for t in &args {
                match t {
                    Tok::Interval(b) => match interval(b, &mut inexact_inputs) {
                        Some(x) => ivs.push(x),
                        None => bad = true,
                    },
                    Tok::Word(w) => match parse_num(w) {
                        Some(n) => nums.push(to_f64(&n)),
                        None => bad = true,
                    },
                }
            }
            assert!(!bad, "{file}: cannot parse arguments of `{line}`");
            let got = eval(op, &ivs, &nums).unwrap_or_else(|| panic!("{file}: `{line}`"));
            let st = stats.entry(op.to_string()).or_default();
            st.run += 1;
            let mut ignore = 0usize;
            let ok = match (&got, want.as_slice()) {
                (Got::I(g), [Tok::Interval(w)]) => {
                    let w = interval(w, &mut ignore).expect("expected interval");
                    match excess(*g, w) {
                        Some(e) => {
                            st.max_excess = st.max_excess.max(e);
                            if e == 0 {
                                st.tightest += 1;
                            }
                            match k {
                                Kind::Tight => e <= 1,
                                Kind::Enclose => e <= MAX_EXCESS_ULPS,
                                Kind::Exact => e == 0,
                            }
                        }
                        None => false,
                    }
                }
                (Got::F(g), ws) => {
                    let ws: Vec<f64> = ws
                        .iter()
                        .map(|t| match t {
                            Tok::Word(w) => to_f64(&parse_num(w).expect("number")),
                            Tok::Interval(_) => f64::NAN,
                        })
                        .collect();
                    let same = g.len() == ws.len()
                        && g.iter()
                            .zip(&ws)
                            .all(|(a, b)| a == b || (a.is_nan() && b.is_nan()));
                    if same {
                        st.tightest += 1;
                    }
                    same
                }
                (Got::B(g), [Tok::Word(w)]) => {
                    let same = *g == (w == "true");
                    if same {
                        st.tightest += 1;
                    }
                    same
                }
                _ => false,
            };
            if ok {
                st.passed += 1;
            } else {
                let shown = match &got {
                    Got::I(g) => format!("{g:?}"),
                    Got::F(v) => format!("{v:?}"),
                    Got::B(b) => format!("{b}"),
                };
                failures.push(format!("{file}: {line}  — got {shown}"));
            }
        }
    }
    println!("\nITF1788 ({} files)", FILES.len());
    println!(
        "{:<14} {:>6} {:>7} {:>9} {:>11}",
        "operation", "run", "passed", "tightest", "max excess"
    );
    let (mut run, mut passed, mut tight) = (0, 0, 0);
    for (op, s) in &stats {
        println!(
            "{op:<14} {:>6} {:>7} {:>9} {:>8} ulp",
            s.run, s.passed, s.tightest, s.max_excess
        );
        run += s.run;
        passed += s.passed;
        tight += s.tightest;
    }
    println!("{:<14} {run:>6} {passed:>7} {tight:>9}", "total");
    println!(
        "skipped: {skipped_decorated} decorated / NaI cases; \
         arguments with an inexact literal (rounded to nearest): {inexact_inputs}"
    );
    let skipped: Vec<String> = skipped_ops
        .iter()
        .map(|(k, v)| format!("{k}:{v}"))
        .collect();
    println!("skipped, not implemented: {}", skipped.join(" "));
    for f in &failures {
        println!("FAIL {f}");
    }
    // The correctly rounded operations must be tightest in every case.
    for (op, s) in &stats {
        if kind(op) == Some(Kind::Tight) {
            assert_eq!(s.tightest, s.run, "{op}: not tightest in every case");
        }
    }
    assert!(
        failures.is_empty(),
        "{} ITF1788 cases failed",
        failures.len()
    );
    assert!(run > 2000, "too few cases ran: {run}");
}
