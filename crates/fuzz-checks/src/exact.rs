//! Exact extended-real arithmetic for reference results: rationals plus ±∞,
//! exact conversion from `f64` and directed rounding back to `f64`.

use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{Signed, Zero};
use std::cmp::Ordering;

/// An extended real: −∞, a rational, or +∞.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Ext {
    /// −∞.
    NegInf,
    /// A finite value.
    Fin(BigRational),
    /// +∞.
    PosInf,
}

impl PartialOrd for Ext {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Ext {
    fn cmp(&self, other: &Self) -> Ordering {
        use Ext::*;
        match (self, other) {
            (NegInf, NegInf) | (PosInf, PosInf) => Ordering::Equal,
            (NegInf, _) | (_, PosInf) => Ordering::Less,
            (_, NegInf) | (PosInf, _) => Ordering::Greater,
            (Fin(a), Fin(b)) => a.cmp(b),
        }
    }
}

/// The exact value of a finite `f64`.
///
/// ```
/// use iavoid_fuzz_checks::exact::rat;
/// assert_eq!(rat(0.5) + rat(0.25), rat(0.75));
/// ```
pub fn rat(x: f64) -> BigRational {
    BigRational::from_float(x).expect("finite f64")
}

impl Ext {
    /// The exact value of a non-NaN `f64` (±inf map to ±∞).
    pub fn of(x: f64) -> Ext {
        if x == f64::INFINITY {
            Ext::PosInf
        } else if x == f64::NEG_INFINITY {
            Ext::NegInf
        } else {
            Ext::Fin(rat(x))
        }
    }

    /// −1, 0 or 1.
    pub fn signum(&self) -> i32 {
        match self {
            Ext::NegInf => -1,
            Ext::PosInf => 1,
            Ext::Fin(q) if q.is_zero() => 0,
            Ext::Fin(q) if q.is_negative() => -1,
            Ext::Fin(_) => 1,
        }
    }

    fn inf_of_sign(s: i32) -> Ext {
        if s > 0 {
            Ext::PosInf
        } else {
            Ext::NegInf
        }
    }

    /// `a + b`, `None` for ∞ − ∞.
    pub fn add(&self, b: &Ext) -> Option<Ext> {
        use Ext::*;
        match (self, b) {
            (Fin(x), Fin(y)) => Some(Fin(x + y)),
            (PosInf, NegInf) | (NegInf, PosInf) => None,
            (PosInf, _) | (_, PosInf) => Some(PosInf),
            _ => Some(NegInf),
        }
    }

    /// `−a`.
    pub fn neg(&self) -> Ext {
        match self {
            Ext::NegInf => Ext::PosInf,
            Ext::PosInf => Ext::NegInf,
            Ext::Fin(q) => Ext::Fin(-q),
        }
    }

    /// `a · b` with `0 · ∞ = 0` (the set-based convention for hulls).
    pub fn mul(&self, b: &Ext) -> Ext {
        match (self, b) {
            (Ext::Fin(x), Ext::Fin(y)) => Ext::Fin(x * y),
            _ => {
                let s = self.signum() * b.signum();
                if s == 0 {
                    Ext::Fin(BigRational::zero())
                } else {
                    Ext::inf_of_sign(s)
                }
            }
        }
    }

    /// `a / b` for `b ≠ 0` as a limit: finite/∞ = 0; `None` for ∞/∞.
    pub fn div(&self, b: &Ext) -> Option<Ext> {
        match (self, b) {
            (Ext::Fin(x), Ext::Fin(y)) => Some(Ext::Fin(x / y)),
            (Ext::Fin(_), _) => Some(Ext::Fin(BigRational::zero())),
            (_, Ext::Fin(_)) => Some(Ext::inf_of_sign(self.signum() * b.signum())),
            _ => None,
        }
    }
}

/// The successor of `x` (next toward +inf).
pub fn next_up(x: f64) -> f64 {
    if x.is_nan() || x == f64::INFINITY {
        return x;
    }
    if x == 0.0 {
        return f64::from_bits(1);
    }
    let b = x.to_bits();
    f64::from_bits(if x > 0.0 { b + 1 } else { b - 1 })
}

/// The predecessor of `x` (next toward −inf).
pub fn next_down(x: f64) -> f64 {
    -next_up(-x)
}

/// The largest `f64` ≤ `q` (−inf when `q` is below −MAX, +inf for +∞).
pub fn round_down(q: &Ext) -> f64 {
    match q {
        Ext::NegInf => f64::NEG_INFINITY,
        Ext::PosInf => f64::INFINITY,
        Ext::Fin(q) => {
            let max = rat(f64::MAX);
            if *q > max {
                return f64::MAX;
            }
            if *q < -max.clone() {
                return f64::NEG_INFINITY;
            }
            let mut f = approx(q).clamp(-f64::MAX, f64::MAX);
            while rat(f) > *q {
                f = next_down(f);
            }
            while f < f64::MAX && rat(next_up(f)) <= *q {
                f = next_up(f);
            }
            f
        }
    }
}

/// The smallest `f64` ≥ `q`.
pub fn round_up(q: &Ext) -> f64 {
    -round_down(&q.neg())
}

/// An approximation of `q` good to a few ulps (or 0 / ±MAX when out of range).
fn approx(q: &BigRational) -> f64 {
    use num_traits::ToPrimitive;
    let (n, d) = (q.numer(), q.denom());
    // Scale both to ~60 significant bits to convert without overflow.
    let shift = |x: &BigInt| x.bits() as i64 - 60;
    let (sn, sd) = (shift(n).max(0), shift(d).max(0));
    let nf = (n >> sn as usize).to_f64().unwrap_or(0.0);
    let df = (d >> sd as usize).to_f64().unwrap_or(1.0);
    let e = sn - sd;
    let m = nf / df;
    if e > 2100 {
        return f64::MAX.copysign(m);
    }
    if e < -2100 {
        return 0.0;
    }
    // m·2^e in two steps to avoid intermediate overflow/underflow.
    let half = (e / 2) as i32;
    m * 2f64.powi(half) * 2f64.powi(e as i32 - half)
}

/// Compare `a` with `p / √s` exactly (`s > 0`).
pub fn cmp_with_unit(a: f64, p: &BigRational, s: &BigRational) -> Ordering {
    let a = rat(a);
    let (sa, sp) = (sign(&a), sign(p));
    if sa != sp {
        return sa.cmp(&sp);
    }
    // Same sign: compare |a|·√s with |p|, i.e. a²·s with p².
    let lhs = &a * &a * s;
    let rhs = p * p;
    if sa >= 0 {
        lhs.cmp(&rhs)
    } else {
        rhs.cmp(&lhs)
    }
}

fn sign(q: &BigRational) -> i32 {
    if q.is_zero() {
        0
    } else if q.is_negative() {
        -1
    } else {
        1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_is_directed() {
        let third = Ext::Fin(rat(1.0) / rat(3.0));
        let (d, u) = (round_down(&third), round_up(&third));
        assert!(d < u && next_up(d) == u);
        assert!(rat(d) < rat(1.0) / rat(3.0));
        assert_eq!(round_down(&Ext::of(0.1)), 0.1);
        let huge = Ext::Fin(rat(f64::MAX) * rat(2.0));
        assert_eq!(round_down(&huge), f64::MAX);
        assert_eq!(round_up(&huge), f64::INFINITY);
        let tiny = Ext::Fin(rat(5e-324) / rat(3.0));
        assert_eq!(round_down(&tiny), 0.0);
        assert_eq!(round_up(&tiny), 5e-324);
    }

    #[test]
    fn unit_comparison() {
        // 0.75 = 3/√16; the double 0.6 is just below 3/5.
        assert_eq!(cmp_with_unit(0.75, &rat(3.0), &rat(16.0)), Ordering::Equal);
        assert_eq!(cmp_with_unit(0.6, &rat(3.0), &rat(25.0)), Ordering::Less);
        assert_eq!(cmp_with_unit(-1.0, &rat(-3.0), &rat(25.0)), Ordering::Less);
        assert_eq!(
            cmp_with_unit(0.5, &rat(-3.0), &rat(25.0)),
            Ordering::Greater
        );
    }
}
