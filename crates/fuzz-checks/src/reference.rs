//! High-precision reference values of the elementary functions at a double,
//! independent of libm and of the interval crate (its reduction tables
//! included): binary fixed point on big integers, π from Machin's formula,
//! ln 2 from its atanh series, Taylor and atanh series for the rest.
//!
//! # Precision and error
//!
//! A value is computed with `F = 320 + 3·max(0, −ex)` fraction bits, `ex` the
//! binary exponent of the argument: enough to resolve the cubic term of
//! `sin x`, `tan x`, `atan x`, `asin x` next to `x` and the quadratic one of
//! `cos x` and `eˣ` next to 1 for the tiniest subnormal. Every fixed-point
//! step truncates (at most one unit of `2^-F`); the series stop when a term
//! truncates to 0 (the tail is then below two units) and have fewer than 4 000
//! terms, so the accumulated error is below `2^14` units, and the reference
//! claims [`GUARD_BITS`] = 48 bits: the exact value lies within
//! `2^(48 − F)` of the computed one. Reductions keep their own error below one
//! unit: `x − k·π/2` with π to `F + ex + 64` bits (`|k| < 2^(ex+1)`), `x − k·ln 2`
//! with ln 2 to `F + 32` bits (`|k| < 2^11`). `tan = sin / cos` is recomputed
//! with `2d + 8` more bits when `cos` has `d` leading zero bits, which bounds
//! the quotient's error by the same `2^(48 − F)`.
//!
//! A reference is a [`Bracket`] `[lo, hi]` holding the exact value; it is so
//! narrow that no double lies inside it unless the value is (or is within
//! `2^(48 − F)` of) a double, which [`Bracket::contains_a_double`] tells, so
//! an enclosure of the exact value must contain the whole bracket otherwise.
//!
//! ```
//! use iavoid_fuzz_checks::reference::{reference, Function};
//! let c = reference(Function::Cos, 6381956970095103.0 * 2f64.powi(797)).unwrap();
//! // mpmath's value rounded to nearest is within an ulp; the old 2-ulp widening of
//! // libm's -4.68716592425462e-19 stopped at -4.687165924254622e-19, above it.
//! assert!(c.lo_f64() <= -4.687165924254628e-19 && -4.687165924254628e-19 <= c.hi_f64().next_up());
//! assert!(c.hi_f64() < -4.687165924254622e-19);
//! ```

use crate::exact::{self, Ext};
use num_bigint::{BigInt, Sign};
use num_integer::Integer;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};
use std::sync::OnceLock;

/// Bits of the fixed-point error bound the reference claims (see the module docs).
pub const GUARD_BITS: i64 = 48;

/// Bits to which π and ln 2 are computed once (and shifted down from).
const CONST_BITS: u64 = 4400;

/// The functions with a reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Function {
    /// `eˣ`.
    Exp,
    /// `ln x`, `x > 0`.
    Ln,
    /// `sin x`.
    Sin,
    /// `cos x`.
    Cos,
    /// `tan x`.
    Tan,
    /// `asin x`, `|x| ≤ 1`.
    Asin,
    /// `acos x`, `|x| ≤ 1`.
    Acos,
    /// `atan x`.
    Atan,
}

impl Function {
    /// Every function with a reference.
    pub const ALL: [Function; 8] = [
        Function::Exp,
        Function::Ln,
        Function::Sin,
        Function::Cos,
        Function::Tan,
        Function::Asin,
        Function::Acos,
        Function::Atan,
    ];
}

/// `[lo, hi]·2^-f`, holding the exact value.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Bracket {
    /// Lower end, in units of `2^-f`.
    pub lo: BigInt,
    /// Upper end, in units of `2^-f`.
    pub hi: BigInt,
    /// Fraction bits (may be negative: units of `2^|f|`).
    pub f: i64,
}

fn scaled(n: &BigInt, f: i64) -> BigRational {
    if f >= 0 {
        BigRational::new(n.clone(), BigInt::one() << f as u64)
    } else {
        BigRational::from_integer(n << (-f) as u64)
    }
}

impl Bracket {
    fn around(n: BigInt, f: i64) -> Bracket {
        let e = BigInt::one() << GUARD_BITS as u64;
        Bracket {
            lo: &n - &e,
            hi: n + e,
            f,
        }
    }

    fn exact(n: BigInt, f: i64) -> Bracket {
        Bracket {
            lo: n.clone(),
            hi: n,
            f,
        }
    }

    /// The lower end as an exact rational.
    pub fn lo_rat(&self) -> BigRational {
        scaled(&self.lo, self.f)
    }

    /// The upper end as an exact rational.
    pub fn hi_rat(&self) -> BigRational {
        scaled(&self.hi, self.f)
    }

    /// The lower end rounded down to a double.
    pub fn lo_f64(&self) -> f64 {
        exact::round_down(&Ext::Fin(self.lo_rat()))
    }

    /// The upper end rounded up to a double.
    pub fn hi_f64(&self) -> f64 {
        exact::round_up(&Ext::Fin(self.hi_rat()))
    }

    /// Whether some double `d` has `lo ≤ d ≤ hi`.
    pub fn contains_a_double(&self) -> bool {
        let up = exact::round_up(&Ext::Fin(self.lo_rat()));
        up.is_finite() && exact::rat(up) <= self.hi_rat()
    }

    /// Whether `[a, b]` (doubles, ±inf allowed) contains the whole bracket.
    pub fn inside(&self, a: f64, b: f64) -> bool {
        Ext::of(a) <= Ext::Fin(self.lo_rat()) && Ext::Fin(self.hi_rat()) <= Ext::of(b)
    }

    /// Whether `[a, b]` meets the bracket.
    pub fn meets(&self, a: f64, b: f64) -> bool {
        Ext::of(a) <= Ext::Fin(self.hi_rat()) && Ext::Fin(self.lo_rat()) <= Ext::of(b)
    }
}

/// `x = m·2^e` exactly, `m` a signed integer.
fn parts(x: f64) -> (BigInt, i64) {
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7FF) as i64;
    let frac = bits & ((1 << 52) - 1);
    let (m, e) = if biased == 0 {
        (frac, -1074)
    } else {
        (frac | (1 << 52), biased - 1075)
    };
    let m = BigInt::from(m);
    (if x < 0.0 { -m } else { m }, e)
}

/// `⌊log2 |x|⌋` of a finite non-zero `x`.
fn exponent(x: f64) -> i64 {
    let (m, e) = parts(x);
    e + m.bits() as i64 - 1
}

/// `x·2^f`, exact (`f + e ≥ 0` is checked).
fn fixed(x: f64, f: u64) -> BigInt {
    let (m, e) = parts(x);
    let s = e + f as i64;
    assert!(s >= 0, "fixed({x:?}, {f}): not exact");
    m << s as u64
}

/// `a·b·2^-f`, truncated toward 0 (so that a series' terms reach 0 whatever
/// their sign: a floor would leave −1 for ever).
fn mul(a: &BigInt, b: &BigInt, f: u64) -> BigInt {
    let p = a * b;
    if p.is_negative() {
        -((-p) >> f)
    } else {
        p >> f
    }
}

fn div(a: &BigInt, b: &BigInt, f: u64) -> BigInt {
    (a << f).div_floor(b)
}

/// `atan(1/k)·2^f` (Gregory's series), `k ≥ 2`.
fn atan_inv(k: u64, f: u64) -> BigInt {
    let k2 = BigInt::from(k * k);
    let mut term = (BigInt::one() << f) / BigInt::from(k);
    let mut sum = BigInt::zero();
    let mut i = 0u64;
    while !term.is_zero() {
        let t = &term / BigInt::from(2 * i + 1);
        if i.is_multiple_of(2) {
            sum += t;
        } else {
            sum -= t;
        }
        term /= &k2;
        i += 1;
    }
    sum
}

/// `π·2^f` within a few units, `f ≤ CONST_BITS`.
fn pi(f: u64) -> BigInt {
    static PI: OnceLock<BigInt> = OnceLock::new();
    let p = PI.get_or_init(|| {
        // Machin: π = 16 atan(1/5) − 4 atan(1/239), 16 guard bits.
        let g = CONST_BITS + 16;
        (atan_inv(5, g) * 16 - atan_inv(239, g) * 4) >> 16u64
    });
    assert!(f <= CONST_BITS, "pi({f}): more bits than computed");
    p >> (CONST_BITS - f)
}

/// `ln 2·2^f` within a few units, `f ≤ CONST_BITS`.
fn ln2(f: u64) -> BigInt {
    static LN2: OnceLock<BigInt> = OnceLock::new();
    let l = LN2.get_or_init(|| {
        // ln 2 = 2 atanh(1/3) = 2 Σ 1/((2i+1)·3^(2i+1)).
        let g = CONST_BITS + 16;
        let mut term = (BigInt::one() << g) / BigInt::from(3);
        let mut sum = BigInt::zero();
        let mut i = 0u64;
        while !term.is_zero() {
            sum += &term / BigInt::from(2 * i + 1);
            term /= BigInt::from(9);
            i += 1;
        }
        (sum * 2) >> 16u64
    });
    assert!(f <= CONST_BITS, "ln2({f}): more bits than computed");
    l >> (CONST_BITS - f)
}

/// The double at or below `j·π/2` nearest to it, `j = round(y / (π/2))`, for a
/// finite `y ≥ 1`: the hardest arguments of a reduction modulo π/2 (π to
/// `ex + 128` bits, so the error is far below the result's ulp).
///
/// ```
/// use iavoid_fuzz_checks::reference::quarter_turn_near;
/// assert_eq!(quarter_turn_near(1.6), std::f64::consts::FRAC_PI_2);
/// ```
pub fn quarter_turn_near(y: f64) -> f64 {
    assert!(y.is_finite() && y >= 1.0, "quarter_turn_near({y:?})");
    let p = exponent(y) as u64 + 128;
    let yp = fixed(y, p);
    let half_pi = pi(p) >> 1u64;
    let j: BigInt = (&yp * 2u32 + &half_pi).div_floor(&(&half_pi * 2u32));
    let v = scaled(&(j * half_pi), p as i64);
    exact::round_down(&Ext::Fin(v))
}

/// `(sin r, cos r)·2^f` for `|r| ≤ 1` (`r` in units of `2^-f`).
fn sin_cos(r: &BigInt, f: u64) -> (BigInt, BigInt) {
    let r2 = mul(r, r, f);
    let mut s = r.clone();
    let mut term = r.clone();
    let mut i = 1u64;
    while !term.is_zero() {
        term = -mul(&term, &r2, f) / BigInt::from((2 * i) * (2 * i + 1));
        s += &term;
        i += 1;
    }
    let mut c = BigInt::one() << f;
    let mut term = c.clone();
    let mut i = 1u64;
    while !term.is_zero() {
        term = -mul(&term, &r2, f) / BigInt::from((2 * i - 1) * (2 * i));
        c += &term;
        i += 1;
    }
    (s, c)
}

/// `(sin x, cos x)·2^f` of a finite double, by the exact quadrant.
fn sin_cos_of(x: f64, f: u64) -> (BigInt, BigInt) {
    if x.abs() < 0.5 {
        return sin_cos(&fixed(x, f), f);
    }
    let ex = exponent(x).max(0) as u64;
    let p = f + ex + 64;
    let xp = fixed(x, p);
    let half_pi = pi(p) >> 1u64;
    let k: BigInt = (&xp * 2u32 + &half_pi).div_floor(&(&half_pi * 2u32));
    let r = (&xp - &k * &half_pi) >> (p - f);
    let (s, c) = sin_cos(&r, f);
    match k.mod_floor(&BigInt::from(4)).to_u8().expect("0..4") {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// `eʳ·2^f` for `|r| ≤ 1/2`.
fn exp_small(r: &BigInt, f: u64) -> BigInt {
    let mut sum = BigInt::one() << f;
    let mut term = sum.clone();
    let mut i = 1u64;
    while !term.is_zero() {
        term = mul(&term, r, f) / BigInt::from(i);
        sum += &term;
        i += 1;
    }
    sum
}

/// `atan t·2^f` for any `t` (units of `2^-f`).
fn atan_fixed(t: &BigInt, f: u64) -> BigInt {
    let one = BigInt::one() << f;
    if t.abs() > one {
        // atan t = ±π/2 − atan(1/t).
        let inv = div(&one, t, f);
        let half_pi = pi(f) >> 1u64;
        let a = atan_fixed(&inv, f);
        return if t.is_positive() {
            half_pi - a
        } else {
            -half_pi - a
        };
    }
    // Three halvings: atan t = 2 atan(t / (1 + sqrt(1 + t²))), then |t| ≤ 0.1.
    let mut u = t.clone();
    for _ in 0..3 {
        let root = ((&one << f) + &u * &u).sqrt();
        u = div(&u, &(&one + root), f);
    }
    let u2 = mul(&u, &u, f);
    let mut sum = BigInt::zero();
    let mut power = u;
    let mut i = 0u64;
    while !power.is_zero() {
        let t = &power / BigInt::from(2 * i + 1);
        if i.is_multiple_of(2) {
            sum += t;
        } else {
            sum -= t;
        }
        power = mul(&power, &u2, f);
        i += 1;
    }
    sum << 3u64
}

/// The reference of `func` at the double `x`, or `None` off the domain
/// (NaN, ±inf, `ln` of `x ≤ 0`, `asin`/`acos` of `|x| > 1`).
///
/// ```
/// use iavoid_fuzz_checks::reference::{reference, Function};
/// let e = reference(Function::Exp, 1.0).unwrap();
/// assert!(e.lo_f64() <= std::f64::consts::E && std::f64::consts::E.next_up() <= e.hi_f64().next_up());
/// assert!(reference(Function::Ln, 0.0).is_none());
/// ```
pub fn reference(func: Function, x: f64) -> Option<Bracket> {
    use Function::*;
    if !x.is_finite() {
        return None;
    }
    let zero = || Bracket::exact(BigInt::zero(), 0);
    let one = || Bracket::exact(BigInt::one(), 0);
    if x == 0.0 {
        return match func {
            Exp | Cos => Some(one()),
            Ln => None,
            Acos => {
                let f = 320u64;
                Some(Bracket::around(pi(f) >> 1u64, f as i64))
            }
            Sin | Tan | Asin | Atan => Some(zero()),
        };
    }
    let ex = exponent(x);
    let f = 320 + 3 * (-ex).max(0) as u64;
    let fi = f as i64;
    Some(match func {
        Exp => {
            if x > 710.0 {
                // eˣ > 2^1024: a double interval holding it has sup = +inf.
                Bracket::exact(BigInt::one(), -1024)
            } else if x < -746.0 {
                // 0 < eˣ < 2^-1076: it has inf ≤ 0 and sup ≥ 2^-1074.
                Bracket {
                    lo: BigInt::zero(),
                    hi: BigInt::one(),
                    f: 1076,
                }
            } else {
                let p = f + 32;
                let xp = fixed(x, p);
                let l = ln2(p);
                let k: BigInt = (&xp * 2u32 + &l).div_floor(&(&l * 2u32));
                let r = (&xp - &k * &l) >> 32u64;
                let k = k.to_i64().expect("|k| < 1100");
                Bracket::around(exp_small(&r, f), fi - k)
            }
        }
        Ln => {
            if x < 0.0 {
                return None;
            }
            if x == 1.0 {
                return Some(zero());
            }
            let (m, e) = parts(x);
            // x = y·2^(e + b − 1), y = m / 2^(b − 1) ∈ [1, 2); then y ∈ [√½, √2].
            let b = m.bits() as i64;
            let mut scale = e + b - 1;
            let mut c = BigInt::one() << (b - 1) as u64;
            if &m * &m > (&c * &c) * 2 {
                c <<= 1u64;
                scale += 1;
            }
            let z = div(&(&m - &c), &(&m + &c), f);
            let z2 = mul(&z, &z, f);
            let mut sum = BigInt::zero();
            let mut power = z;
            let mut i = 0u64;
            while !power.is_zero() {
                sum += &power / BigInt::from(2 * i + 1);
                power = mul(&power, &z2, f);
                i += 1;
            }
            let lp = (ln2(f + 32) * BigInt::from(scale)) >> 32u64;
            Bracket::around(sum * 2 + lp, fi)
        }
        Sin => Bracket::around(sin_cos_of(x, f).0, fi),
        Cos => Bracket::around(sin_cos_of(x, f).1, fi),
        Tan => {
            let (_, c) = sin_cos_of(x, f);
            let d = (f as i64 - c.bits() as i64).max(0) as u64;
            let g = f + 2 * d + 8;
            let (s, c) = sin_cos_of(x, g);
            Bracket::around(div(&s, &c, g) >> (g - f), fi)
        }
        Atan => Bracket::around(atan_fixed(&fixed(x, f), f), fi),
        Asin | Acos => {
            if x.abs() > 1.0 {
                return None;
            }
            let half_pi = pi(f) >> 1u64;
            let xf = fixed(x, f);
            let one = BigInt::one() << f;
            // s = sqrt(1 − x²); asin x = atan(x/s), or ±π/2 − atan(s/|x|).
            let s = ((&one << f) - &xf * &xf).sqrt();
            let asin = if xf.abs() <= s {
                atan_fixed(&div(&xf, &s, f), f)
            } else {
                let a = half_pi.clone() - atan_fixed(&div(&s, &xf.abs(), f), f);
                if xf.sign() == Sign::Minus {
                    -a
                } else {
                    a
                }
            };
            if func == Asin {
                Bracket::around(asin, fi)
            } else if x == 1.0 {
                zero()
            } else {
                Bracket::around(half_pi - asin, fi)
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_brackets(func: Function, x: f64, want: f64) {
        let b = reference(func, x).unwrap();
        assert!(
            b.lo_rat() <= exact::rat(want) && exact::rat(want) <= b.hi_rat(),
            "{func:?}({x:e}) = [{:e}, {:e}], want {want:e}",
            b.lo_f64(),
            b.hi_f64()
        );
    }

    #[test]
    fn pi_and_ln2_match_their_known_digits() {
        // π and ln 2 to 64 hexadecimal digits after the point.
        let pi_hex = "3243f6a8885a308d313198a2e03707344a4093822299f31d0082efa98ec4e6c89";
        let ln2_hex = "b17217f7d1cf79abc9e3b39803f2f6af40f343267298b62d8a0d175b8baafa2b";
        // The last digit may differ by the few units of the series' truncations.
        assert_eq!(format!("{:x}", pi(256))[..64], pi_hex[..64]);
        assert_eq!(format!("{:x}", ln2(256))[..63], ln2_hex[..63]);
    }

    #[test]
    fn values_agree_with_mpmath() {
        // mpmath (mpmath.mp.prec = 600), rounded to nearest: the bracket rounded
        // out to doubles must be within an ulp of it (and two wide at most).
        use Function::*;
        let cases: [(Function, f64, f64); 16] = [
            (
                Cos,
                6381956970095103.0 * 2f64.powi(797),
                -4.687165924254628e-19,
            ),
            (Sin, 1e22, -0.8522008497671888),
            (
                Tan,
                6381956970095103.0 * 2f64.powi(797),
                -2.133485385753704e+18,
            ),
            (Sin, f64::MAX, 0.004961954789184062),
            (Cos, 1.0, 0.5403023058681398),
            (Exp, 709.0, 8.218407461554972e+307),
            (Exp, -745.0, 5e-324),
            (Ln, f64::MIN_POSITIVE, -708.3964185322641),
            (Ln, 1.0 + f64::EPSILON, 2.2204460492503128e-16),
            (Asin, 0.5, std::f64::consts::FRAC_PI_6),
            (Acos, -0.999, 3.09686756642106),
            (Atan, 1e300, std::f64::consts::FRAC_PI_2),
            (Tan, 1.5e-323, 1.5e-323),
            (Atan, -2.5, -1.1902899496825317),
            (Ln, 1e300, 690.7755278982137),
            (Exp, -1e-300, 1.0),
        ];
        for (func, x, want) in cases {
            let b = reference(func, x).unwrap();
            let (lo, hi) = (b.lo_f64(), b.hi_f64());
            // The bracket rounded out to doubles is within an ulp of mpmath's value.
            assert!(
                lo <= want.next_up() && want.next_down() <= hi,
                "{func:?}({x:e})"
            );
            assert!(hi <= want.next_up().next_up(), "{func:?}({x:e}) too wide");
        }
        assert_brackets(Sin, 0.0, 0.0);
        assert_brackets(Acos, 1.0, 0.0);
    }
}
