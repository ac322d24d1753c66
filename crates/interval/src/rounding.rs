//! Directed rounding without touching the FPU rounding mode.
//!
//! Each operation is computed once in round-to-nearest; an error-free transform
//! (Fast2Sum for `+`, TwoProduct for `×` and the residuals of `÷` and `√`)
//! gives the sign of the rounding error, and the result is stepped one ulp
//! only when the rounded value lies on the wrong side of the exact one. So a
//! bound is the correctly rounded (directed) value of the exact result.
//!
//! The common case is branch-free (the step is a select on the bit pattern,
//! or, in the interval fast paths, the float-only [`pred_if`]/[`succ_if`],
//! so random signs cost no mispredictions): TwoProduct is the FMA residual
//! when the target has FMA (`-C target-feature=+fma`, see [`HAS_FMA`]), else
//! Dekker's exact product by Veltkamp splitting (valid for operands below
//! 2^995 and products above [`TINY`]). Anything else (over/underflow,
//! infinities, huge operands) takes a cold exact path.
//!
//! Edge cases:
//! * overflow: a finite operation that overflows to ±inf rounds toward zero to
//!   ±`f64::MAX` on the side where that is the correct directed rounding;
//! * underflow: below [`TINY`] the residual may not be representable, so the
//!   operands are scaled by a power of two (exact) until it is, or, when the
//!   exact result is far below the smallest subnormal, the sign alone decides;
//! * infinite operands give exact (infinite or zero) results; `0 × ∞` is never
//!   asked of these helpers (the interval layer treats it as 0, IEEE 1788).

use std::cmp::Ordering;

/// Whether the build targets FMA (`-C target-feature=+fma`, see the crate
/// docs): then the exact product residual is one `vfmadd` instruction and the
/// fast paths use it; otherwise Dekker's TwoProduct. Either form is exact, so
/// results never depend on it (tests force both).
pub(crate) const HAS_FMA: bool = cfg!(target_feature = "fma");

/// Below this magnitude a residual (product or quotient error) may fall under
/// the subnormal grid and so be unrepresentable: 2^-960.
pub(crate) const TINY: f64 = f64::from_bits(((1023 - 960) as u64) << 52);
/// 2^200, the exact scale used to lift tiny operands out of the subnormal range.
const SCALE_UP: f64 = f64::from_bits(((1023 + 200) as u64) << 52);
/// 2^100, the square root of [`SCALE_UP`].
const SCALE_UP_SQRT: f64 = f64::from_bits(((1023 + 100) as u64) << 52);

/// 2^1021: below it no intermediate of Knuth's TwoSum can overflow.
pub(crate) const SUM_LIMIT: f64 = f64::from_bits(((1023 + 1021) as u64) << 52);

/// The error of `s = RN(a + b)`: `a + b = s + e` exactly, for finite `s`.
///
/// Knuth's branch-free TwoSum when both operands are below 2^1021 (so
/// `s − a` and `s − (s − a)` stay finite); otherwise Fast2Sum (Dekker) on the
/// operands ordered by magnitude, whose `z = s − big` is exact and
/// representable.
#[inline(always)]
pub(crate) fn two_sum_err(a: f64, b: f64, s: f64) -> f64 {
    if a.abs() < SUM_LIMIT && b.abs() < SUM_LIMIT {
        let bb = s - a;
        (a - (s - bb)) + (b - bb)
    } else {
        two_sum_err_big(a, b, s)
    }
}

/// Knuth's TwoSum error of `s = RN(a + b)` for `|a|, |b| < 2^1021` (see
/// [`two_sum_err`]; no branch, for the vectorised fast paths).
#[inline(always)]
pub(crate) fn two_sum_err_small(a: f64, b: f64, s: f64) -> f64 {
    let bb = s - a;
    (a - (s - bb)) + (b - bb)
}

#[cold]
fn two_sum_err_big(a: f64, b: f64, s: f64) -> f64 {
    let (big, small) = if a.abs() >= b.abs() { (a, b) } else { (b, a) };
    small - (s - big)
}

/// `next_down(r)` if `cond`, else `r`, branch-free; `r` must be nonzero and
/// not NaN when `cond` holds (then `+inf` steps to `MAX`).
#[inline(always)]
pub(crate) fn step_down(r: f64, cond: bool) -> f64 {
    let bits = r.to_bits() as i64;
    let neg = bits >> 63; // 0 or −1
                          // Positive: one ulp toward zero (bits − 1); negative: away (bits + 1).
    let delta = (-1 - 2 * neg) & -(cond as i64);
    f64::from_bits(bits.wrapping_add(delta) as u64)
}

/// `next_up(r)` if `cond`, else `r`, branch-free; `r` nonzero, not NaN.
#[inline(always)]
pub(crate) fn step_up(r: f64, cond: bool) -> f64 {
    let bits = r.to_bits() as i64;
    let neg = bits >> 63;
    let delta = (1 + 2 * neg) & -(cond as i64);
    f64::from_bits(bits.wrapping_add(delta) as u64)
}

/// φ = 2^-53 + 2^-105 (= 2^-53·(1 + 2^-52), a double).
pub(crate) const PHI: f64 = f64::from_bits(((1023 - 53) << 52) | 1);

/// `pred(r)` if `cond`, else `r`, for `TINY ≤ |r| ≤ MAX`, in floating-point
/// operations only (so it vectorises across bounds):
/// `pred(r) = RN(r − RN(|r|·φ))`.
///
/// Proof (Rump, Zimmermann, Boldo and Melquiond's successor formula; our
/// range keeps `|r|·2^-53` normal). Let `u = ulp(r)`, the spacing at `|r|`
/// going away from 0. `|r|·2^-53` lies in `[u/2, u)`, is exact, and `t =
/// RN(|r|·φ) ≥ |r|·2^-53` is `> u/2` (when `|r|` is a power of two, `t =
/// (u/2)(1 + 2^-52)` exactly) and `≤ u(1 + 2^-52)`. Away from 0 (r < 0):
/// `|r| + t` lies in `(|r| + u/2, |r| + 3u/2)`, which rounds to `|r| + u` (also
/// when that is the next power of two, whose upper neighbours are 2u apart),
/// and to +inf when `|r| = MAX` (the correct directed step). Toward 0 (r > 0):
/// if `r` is a power of two the spacing below is `u/2` and `r − t` is within
/// `2^-52·u/2` of `r − u/2`, so it rounds there; otherwise the spacing is `u`
/// and `r − t` ∈ `[r − u(1 + 2^-52), r − u/2)` rounds to `r − u` (when that
/// is a power of two, `r − t` is within `2^-52·u` of it, below half its lower
/// spacing `u/4`).
#[inline(always)]
pub(crate) fn pred_if(r: f64, cond: bool) -> f64 {
    r - if cond { r.abs() * PHI } else { 0.0 }
}

/// `succ(r)` if `cond`, else `r`, for `TINY ≤ |r| ≤ MAX` (mirror of
/// [`pred_if`]).
#[inline(always)]
pub(crate) fn succ_if(r: f64, cond: bool) -> f64 {
    r + if cond { r.abs() * PHI } else { 0.0 }
}

/// `if c { a } else { b }` without a branch: the conditions in the fast
/// paths are data signs, which a branch would mispredict half the time.
#[inline(always)]
pub(crate) fn sel(c: bool, a: f64, b: f64) -> f64 {
    std::hint::select_unpredictable(c, a, b)
}

/// Step `r` down when the exact value is below it (cold paths; any `r`).
#[inline(always)]
fn down_if(r: f64, exact_cmp_r: Ordering) -> f64 {
    if exact_cmp_r == Ordering::Less {
        r.next_down()
    } else {
        r
    }
}

/// Step `r` up when the exact value is above it (cold paths; any `r`).
#[inline(always)]
fn up_if(r: f64, exact_cmp_r: Ordering) -> f64 {
    if exact_cmp_r == Ordering::Greater {
        r.next_up()
    } else {
        r
    }
}

/// Directed rounding of a finite operation that overflowed to `r = ±inf`.
#[inline(always)]
fn overflow_down(r: f64) -> f64 {
    if r > 0.0 {
        f64::MAX
    } else {
        f64::NEG_INFINITY
    }
}

#[inline(always)]
fn overflow_up(r: f64) -> f64 {
    if r > 0.0 {
        f64::INFINITY
    } else {
        -f64::MAX
    }
}

/// `a + b` rounded toward −∞.
#[inline]
pub(crate) fn add_down(a: f64, b: f64) -> f64 {
    let s = a + b;
    if s.is_finite() {
        // s = 0 only for exact cancellation (e = 0), so s ≠ 0 when stepped.
        step_down(s, two_sum_err(a, b, s) < 0.0)
    } else {
        add_overflow(a, b, s, overflow_down)
    }
}

/// `a + b` rounded toward +∞.
#[inline]
pub(crate) fn add_up(a: f64, b: f64) -> f64 {
    let s = a + b;
    if s.is_finite() {
        step_up(s, two_sum_err(a, b, s) > 0.0)
    } else {
        add_overflow(a, b, s, overflow_up)
    }
}

/// A non-finite sum: overflow of finite operands, or exact with infinities.
#[cold]
fn add_overflow(a: f64, b: f64, s: f64, overflow: fn(f64) -> f64) -> f64 {
    if a.is_finite() && b.is_finite() {
        overflow(s)
    } else {
        s
    }
}

/// `a − b` rounded toward −∞.
#[inline]
pub(crate) fn sub_down(a: f64, b: f64) -> f64 {
    add_down(a, -b)
}

/// `a − b` rounded toward +∞.
#[inline]
pub(crate) fn sub_up(a: f64, b: f64) -> f64 {
    add_up(a, -b)
}

/// 2^995: below this, Veltkamp's split `(2^27 + 1)·x` cannot overflow.
pub(crate) const SPLIT_LIMIT: f64 = f64::from_bits(((1023 + 995) as u64) << 52);

/// `x = hi + lo` with `hi` of 26 significant bits (Veltkamp), `|x| < 2^995`.
#[inline(always)]
fn split(x: f64) -> (f64, f64) {
    let c = 134_217_729.0 * x; // 2^27 + 1
    let hi = c - (c - x);
    (hi, x - hi)
}

/// The error of `p = RN(a·b)`: `a·b = p + e` exactly, for `|a|, |b| < 2^995`
/// and `TINY ≤ |p| ≤ MAX` (then every partial product is exact).
///
/// `FMA` selects the FMA residual (one instruction when the build targets
/// FMA, see [`HAS_FMA`]; a slow libm call otherwise, used only by tests), else
/// Dekker's product. Both forms are exact, so the choice never changes a
/// result.
#[inline(always)]
pub(crate) fn prod_err<const FMA: bool>(a: f64, b: f64, p: f64) -> f64 {
    if FMA {
        a.mul_add(b, -p)
    } else {
        let (ah, al) = split(a);
        let (bh, bl) = split(b);
        al * bl - (((p - ah * bh) - al * bh) - ah * bl)
    }
}

/// 2^1020: products above it could overflow inside Dekker's `ah·bh`.
const PROD_LIMIT: f64 = f64::from_bits(((1023 + 1020) as u64) << 52);

/// Whether the fast product path applies to `a·b = p`: the residual is
/// representable (`|p| ≥ TINY`) and, for Dekker's form, no partial product
/// overflows. With FMA only `p` matters (finite and not tiny).
#[inline(always)]
pub(crate) fn prod_fast<const FMA: bool>(a: f64, b: f64, p: f64) -> bool {
    let ap = p.abs();
    if FMA {
        (TINY..f64::INFINITY).contains(&ap)
    } else {
        (TINY..PROD_LIMIT).contains(&ap) && a.abs() < SPLIT_LIMIT && b.abs() < SPLIT_LIMIT
    }
}

/// Compare the exact `a · b` with `p = RN(a · b)`, for finite nonzero `a`, `b`
/// and finite `p` (the cold path: huge operands or a tiny product).
fn prod_cmp(a: f64, b: f64, p: f64) -> Ordering {
    if p.abs() >= TINY {
        // The residual a·b − p is a multiple of ulp(a)·ulp(b) ≥ 2^-1074 here,
        // so FMA computes it exactly.
        let e = a.mul_add(b, -p);
        e.partial_cmp(&0.0).unwrap_or(Ordering::Equal)
    } else {
        prod_cmp_tiny(a, b, p)
    }
}

/// [`prod_cmp`] for a product below [`TINY`]. The smaller operand is at most
/// 2^-480 in magnitude, so scaling it by 2^200 is exact, as is `p · 2^200`.
/// The scaled product `q + e` (TwoProd) is then exact, and `q − p·2^200` is
/// exact too (Sterbenz: both approximate the same value within a factor 2, or
/// `p = 0`), so the comparison reduces to comparing two doubles.
#[cold]
fn prod_cmp_tiny(a: f64, b: f64, p: f64) -> Ordering {
    let (small, big) = if a.abs() <= b.abs() { (a, b) } else { (b, a) };
    let small_s = small * SCALE_UP;
    let q = small_s * big;
    if q.abs() < TINY {
        // |a·b| < 2^-1160, far below half the smallest subnormal: p is ±0 and
        // the exact product lies strictly on the side of its own sign.
        return if (a < 0.0) != (b < 0.0) {
            Ordering::Less
        } else {
            Ordering::Greater
        };
    }
    let e = small_s.mul_add(big, -q);
    let d = q - p * SCALE_UP;
    // exact·2^200 − p·2^200 = d + e, whose sign is that of d − (−e).
    d.partial_cmp(&-e).unwrap_or(Ordering::Equal)
}

/// `a · b` rounded toward −∞; `0 · x = 0` for every `x` (incl. ±inf).
#[inline]
pub(crate) fn mul_down(a: f64, b: f64) -> f64 {
    mul_down_g::<HAS_FMA>(a, b)
}

/// `a · b` rounded toward +∞; `0 · x = 0` for every `x` (incl. ±inf).
#[inline]
pub(crate) fn mul_up(a: f64, b: f64) -> f64 {
    mul_up_g::<HAS_FMA>(a, b)
}

/// [`mul_down`], with the FMA residual when `FMA`.
#[inline(always)]
pub(crate) fn mul_down_g<const FMA: bool>(a: f64, b: f64) -> f64 {
    let p = a * b;
    if prod_fast::<FMA>(a, b, p) {
        step_down(p, prod_err::<FMA>(a, b, p) < 0.0)
    } else {
        mul_slow(a, b, p, Ordering::Less)
    }
}

/// [`mul_up`], with the FMA residual when `FMA`.
#[inline(always)]
pub(crate) fn mul_up_g<const FMA: bool>(a: f64, b: f64) -> f64 {
    let p = a * b;
    if prod_fast::<FMA>(a, b, p) {
        step_up(p, prod_err::<FMA>(a, b, p) > 0.0)
    } else {
        mul_slow(a, b, p, Ordering::Greater)
    }
}

/// `a · b` rounded down (`dir = Less`) or up (`Greater`): zeros, infinities,
/// overflow, huge operands, tiny products.
#[cold]
fn mul_slow(a: f64, b: f64, p: f64, dir: Ordering) -> f64 {
    if a == 0.0 || b == 0.0 {
        return 0.0;
    }
    if p.is_finite() {
        let c = prod_cmp(a, b, p);
        if dir == Ordering::Less {
            down_if(p, c)
        } else {
            up_if(p, c)
        }
    } else if a.is_finite() && b.is_finite() {
        if dir == Ordering::Less {
            overflow_down(p)
        } else {
            overflow_up(p)
        }
    } else {
        p
    }
}

/// Compare the exact `a / b` with `q = RN(a / b)`, for finite `a`, finite
/// nonzero `b`, finite `q` (the cold path).
fn quot_cmp(a: f64, b: f64, q: f64) -> Ordering {
    if a == 0.0 {
        return Ordering::Equal;
    }
    if q.abs() >= TINY && a.abs() >= TINY {
        // r = a − q·b is exactly representable (its grid is ≥ 2^-1074 here),
        // and a/b − q has the sign of r·b.
        let r = (-q).mul_add(b, a);
        let c = r.partial_cmp(&0.0).unwrap_or(Ordering::Equal);
        if b < 0.0 {
            c.reverse()
        } else {
            c
        }
    } else {
        quot_cmp_tiny(a, b, q)
    }
}

/// [`quot_cmp`] when `a` or the quotient is tiny: compare `(a·2^200) / b`
/// with `q·2^200`. Both scalings are exact (here |a| < 2^64 or |a| < 2^-960,
/// so |a·2^200| < 2^264 and |q·2^200| < 2^314). After scaling, a nonzero
/// residual `a·2^200 − q·2^200·b` lies on a grid coarser than 2^-1074 (either
/// `q = 0` and it is `a·2^200`, or both terms are normal and of similar size),
/// so the FMA's correctly rounded residual cannot round to zero and its sign is
/// exact.
#[cold]
fn quot_cmp_tiny(a: f64, b: f64, q: f64) -> Ordering {
    let r = (-(q * SCALE_UP)).mul_add(b, a * SCALE_UP);
    let c = r.partial_cmp(&0.0).unwrap_or(Ordering::Equal);
    if b < 0.0 {
        c.reverse()
    } else {
        c
    }
}

/// Whether the fast quotient path applies to `q = RN(a / b)`: then
/// `TwoProduct(q, b) = P + E` is exact, `a − P` is exact (Sterbenz: `P` is
/// within a factor 2 of `a`), and `a − q·b = (a − P) − E`.
#[inline(always)]
pub(crate) fn quot_fast(a: f64, b: f64, q: f64) -> bool {
    let fast = TINY..SPLIT_LIMIT;
    // |a| < 2^995 also keeps q·b ≈ a from overflowing.
    fast.contains(&q.abs()) & fast.contains(&a.abs()) & (b.abs() < SPLIT_LIMIT)
}

/// A value with the sign of `a/b − q` (zero iff `q` is exact), on the fast
/// quotient path: the residual `a − q·b = d − e`, whose float difference has
/// the exact sign, with the sign of `b` folded in (bit flip, no branch).
#[inline(always)]
pub(crate) fn quot_dir<const FMA: bool>(a: f64, b: f64, q: f64) -> f64 {
    let (d, e) = quot_res::<FMA>(a, b, q);
    let r = d - e;
    f64::from_bits(r.to_bits() ^ (b.to_bits() & (1 << 63)))
}

/// `(d, e)` with `a − q·b = d − e` exactly, on the fast quotient path.
#[inline(always)]
pub(crate) fn quot_res<const FMA: bool>(a: f64, b: f64, q: f64) -> (f64, f64) {
    if FMA {
        ((-q).mul_add(b, a), 0.0)
    } else {
        let p = q * b;
        (a - p, prod_err::<false>(q, b, p))
    }
}

/// The sign of `a/b − q` as (below, above), for the fast path.
#[inline(always)]
pub(crate) fn quot_side<const FMA: bool>(a: f64, b: f64, q: f64) -> (bool, bool) {
    let (d, e) = quot_res::<FMA>(a, b, q);
    // residual r = d − e; a/b − q has the sign of r·b.
    let (r_neg, r_pos) = (d < e, d > e);
    let b_neg = b < 0.0;
    // Bitwise (not short-circuit) logic keeps this branch-free.
    let inexact = r_neg | r_pos;
    ((r_neg ^ b_neg) & inexact, (r_pos ^ b_neg) & inexact)
}

/// `a / b` rounded toward −∞, for `b ≠ 0` and not both infinite.
#[inline]
pub(crate) fn div_down(a: f64, b: f64) -> f64 {
    div_down_g::<HAS_FMA>(a, b)
}

/// `a / b` rounded toward +∞, for `b ≠ 0` and not both infinite.
#[inline]
pub(crate) fn div_up(a: f64, b: f64) -> f64 {
    div_up_g::<HAS_FMA>(a, b)
}

/// [`div_down`], with the FMA residual when `FMA`.
#[inline(always)]
pub(crate) fn div_down_g<const FMA: bool>(a: f64, b: f64) -> f64 {
    let q = a / b;
    if quot_fast(a, b, q) {
        step_down(q, quot_side::<FMA>(a, b, q).0)
    } else {
        div_slow(a, b, q, Ordering::Less)
    }
}

/// [`div_up`], with the FMA residual when `FMA`.
#[inline(always)]
pub(crate) fn div_up_g<const FMA: bool>(a: f64, b: f64) -> f64 {
    let q = a / b;
    if quot_fast(a, b, q) {
        step_up(q, quot_side::<FMA>(a, b, q).1)
    } else {
        div_slow(a, b, q, Ordering::Greater)
    }
}

/// `a / b` rounded down (`Less`) or up (`Greater`) off the fast path.
#[cold]
fn div_slow(a: f64, b: f64, q: f64, dir: Ordering) -> f64 {
    if q.is_finite() {
        if a.is_finite() && b.is_finite() {
            let c = quot_cmp(a, b, q);
            if dir == Ordering::Less {
                down_if(q, c)
            } else {
                up_if(q, c)
            }
        } else {
            q // x / ±inf = ±0 exactly in the limit sense
        }
    } else if a.is_finite() && b.is_finite() {
        if dir == Ordering::Less {
            overflow_down(q)
        } else {
            overflow_up(q)
        }
    } else {
        q
    }
}

/// Compare the exact `√x` with `s = RN(√x)` for finite `x > 0` (cold path).
#[cold]
fn sqrt_cmp(x: f64, s: f64) -> Ordering {
    if x >= TINY {
        // x − s² is exactly representable; √x > s ⇔ x > s².
        let r = (-s).mul_add(s, x);
        r.partial_cmp(&0.0).unwrap_or(Ordering::Equal)
    } else {
        // √(x·2^200) = √x·2^100: compare in the scaled domain (exact scalings).
        let xs = x * SCALE_UP;
        let ss = s * SCALE_UP_SQRT;
        let r = (-ss).mul_add(ss, xs);
        r.partial_cmp(&0.0).unwrap_or(Ordering::Equal)
    }
}

/// The sign of `√x − s` as (below, above) for `TINY ≤ x < 2^995`:
/// `x − s² = (x − P) − E` with `TwoProduct(s, s) = P + E`, `x − P` exact.
#[inline(always)]
fn sqrt_side<const FMA: bool>(x: f64, s: f64) -> (bool, bool) {
    let (d, e) = sqrt_res::<FMA>(x, s);
    (d < e, d > e)
}

/// `(d, e)` with `x − s² = d − e` exactly, for `TINY ≤ x < 2^995` and
/// `s = RN(√x)`.
#[inline(always)]
pub(crate) fn sqrt_res<const FMA: bool>(x: f64, s: f64) -> (f64, f64) {
    if FMA {
        ((-s).mul_add(s, x), 0.0)
    } else {
        let p = s * s;
        (x - p, prod_err::<false>(s, s, p))
    }
}

/// `√x` rounded toward −∞, for `x ≥ 0` (incl. +inf).
#[inline]
pub(crate) fn sqrt_down(x: f64) -> f64 {
    sqrt_down_g::<HAS_FMA>(x)
}

/// `√x` rounded toward +∞, for `x ≥ 0` (incl. +inf).
#[inline]
pub(crate) fn sqrt_up(x: f64) -> f64 {
    sqrt_up_g::<HAS_FMA>(x)
}

/// [`sqrt_down`], with the FMA residual when `FMA`.
#[inline(always)]
pub(crate) fn sqrt_down_g<const FMA: bool>(x: f64) -> f64 {
    let s = x.sqrt();
    if (TINY..SPLIT_LIMIT).contains(&x) {
        step_down(s, sqrt_side::<FMA>(x, s).0)
    } else if x > 0.0 && x.is_finite() {
        down_if(s, sqrt_cmp(x, s))
    } else {
        s
    }
}

/// [`sqrt_up`], with the FMA residual when `FMA`.
#[inline(always)]
pub(crate) fn sqrt_up_g<const FMA: bool>(x: f64) -> f64 {
    let s = x.sqrt();
    if (TINY..SPLIT_LIMIT).contains(&x) {
        step_up(s, sqrt_side::<FMA>(x, s).1)
    } else if x > 0.0 && x.is_finite() {
        up_if(s, sqrt_cmp(x, s))
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_results_are_not_stepped() {
        assert_eq!(add_down(1.0, 2.0), 3.0);
        assert_eq!(add_up(1.0, 2.0), 3.0);
        assert_eq!(mul_down(3.0, 0.5), 1.5);
        assert_eq!(div_up(1.0, 4.0), 0.25);
        assert_eq!(sqrt_down(4.0), 2.0);
        assert_eq!(sqrt_up(4.0), 2.0);
    }

    #[test]
    fn inexact_results_bracket() {
        let lo = div_down(1.0, 3.0);
        let hi = div_up(1.0, 3.0);
        assert_eq!(lo.next_up(), hi);
        assert!(lo * 3.0 <= 1.0);
        let lo = add_down(1.0, 1e-30);
        let hi = add_up(1.0, 1e-30);
        assert_eq!((lo, hi), (1.0, 1.0f64.next_up()));
    }

    /// The Dekker and FMA residual paths must agree bit for bit (the test
    /// build may take either at run time, so both are forced here).
    #[test]
    fn dekker_and_fma_paths_agree() {
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            // Random sign, exponent in ±600, random mantissa.
            let e = (state >> 52) % 1200;
            let m = state & ((1 << 52) - 1);
            let bits = ((e + 1023 - 600) << 52) | m | (state & (1 << 63));
            f64::from_bits(bits)
        };
        for _ in 0..20_000 {
            let (a, b) = (next(), next());
            assert_eq!(
                mul_down_g::<false>(a, b),
                mul_down_g::<true>(a, b),
                "{a} {b}"
            );
            assert_eq!(mul_up_g::<false>(a, b), mul_up_g::<true>(a, b), "{a} {b}");
            assert_eq!(
                div_down_g::<false>(a, b),
                div_down_g::<true>(a, b),
                "{a} {b}"
            );
            assert_eq!(div_up_g::<false>(a, b), div_up_g::<true>(a, b), "{a} {b}");
            let x = a.abs();
            assert_eq!(sqrt_down_g::<false>(x), sqrt_down_g::<true>(x), "{x}");
            assert_eq!(sqrt_up_g::<false>(x), sqrt_up_g::<true>(x), "{x}");
            // And the directed pair brackets the nearest result by ≤ 1 ulp.
            let (lo, hi) = (mul_down(a, b), mul_up(a, b));
            assert!(lo <= a * b && a * b <= hi && (lo == hi || lo.next_up() == hi));
        }
    }

    /// The float-only steps equal `next_down`/`next_up` on their whole range
    /// `TINY ≤ |r| ≤ MAX`: random values of every exponent, powers of two and
    /// their neighbours, the range ends.
    #[test]
    fn float_steps_are_exact_ulp_steps() {
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        let mut vals = vec![TINY, f64::MAX, 1.0, f64::MAX.next_down()];
        for e in -960..=1023 {
            let p = 2f64.powi(e);
            vals.extend([p, p.next_up(), p.next_down()]);
        }
        for _ in 0..100_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let e = 63 + (state >> 52) % (2047 - 63 - 1); // biased exponent ≥ 63
            vals.push(f64::from_bits((e << 52) | (state & ((1 << 52) - 1))));
        }
        for v in vals {
            for r in [v, -v] {
                if !(TINY..=f64::MAX).contains(&r.abs()) {
                    continue;
                }
                assert_eq!(pred_if(r, true), r.next_down(), "{r:e}");
                assert_eq!(succ_if(r, true), r.next_up(), "{r:e}");
                assert_eq!(pred_if(r, false), r);
                assert_eq!(succ_if(r, false), r);
            }
        }
    }

    #[test]
    fn sums_near_max_are_stepped() {
        // Knuth's TwoSum overflows on this one (s − a exceeds MAX).
        let (a, b) = (4.2222968842890865e307, -f64::MAX);
        let (lo, hi) = (add_down(a, b), add_up(a, b));
        assert_eq!(lo.next_up(), hi);
        assert!(lo < a + b || hi > a + b);
    }

    #[test]
    fn overflow_rounds_toward_max() {
        assert_eq!(add_down(f64::MAX, f64::MAX), f64::MAX);
        assert_eq!(add_up(f64::MAX, f64::MAX), f64::INFINITY);
        assert_eq!(mul_up(-f64::MAX, 2.0), -f64::MAX);
        assert_eq!(mul_down(-f64::MAX, 2.0), f64::NEG_INFINITY);
    }

    #[test]
    fn subnormal_products_are_tight() {
        let tiny = f64::from_bits(1); // 2^-1074
        assert_eq!(mul_down(tiny, 0.5), 0.0);
        assert_eq!(mul_up(tiny, 0.5), tiny);
        assert_eq!(mul_down(f64::MIN_POSITIVE, 0.5), f64::MIN_POSITIVE / 2.0);
        assert_eq!(mul_up(f64::MIN_POSITIVE, 0.5), f64::MIN_POSITIVE / 2.0);
        assert_eq!(mul_up(1e-200, 1e-200), tiny);
        assert_eq!(mul_down(1e-200, 1e-200), 0.0);
        assert_eq!(mul_down(-1e-200, 1e-200), -tiny);
        assert_eq!(div_up(tiny, 3.0), tiny);
        assert_eq!(div_down(tiny, 3.0), 0.0);
        assert_eq!(div_down(tiny * 4.0, 2.0), tiny * 2.0);
        assert_eq!(sqrt_down(tiny * 4.0), sqrt_up(tiny * 4.0));
    }
}
