//! Single `f64` operations rounded in one direction: the correctly rounded
//! value toward −∞ (`_down`) or +∞ (`_up`) of the exact result, for code
//! that needs one bound of an expression only (an interval operation
//! computes both). The same helpers as the interval operations' (so
//! `sub_down(a, b)` is the lower bound of `[a, a] − [b, b]`); no rounding
//! mode is touched. Infinite operands follow IEEE 754 (`inf − inf` and
//! `0·inf` are not asked of them; `mul_*` treat `0·x` as 0).

use crate::rounding;

/// `a − b` rounded toward −∞.
///
/// ```
/// use iavoid_interval::directed::sub_down;
/// assert!(sub_down(1.0, 1e-30) < 1.0);
/// assert_eq!(sub_down(3.0, 1.0), 2.0);
/// ```
#[inline]
pub fn sub_down(a: f64, b: f64) -> f64 {
    rounding::sub_down(a, b)
}

/// `a · b` rounded toward +∞ (`0·x = 0` for every `x`).
///
/// ```
/// use iavoid_interval::directed::mul_up;
/// assert!(mul_up(0.1, 3.0) >= 0.1 * 3.0);
/// assert_eq!(mul_up(1.5, 2.0), 3.0);
/// ```
#[inline]
pub fn mul_up(a: f64, b: f64) -> f64 {
    rounding::mul_up(a, b)
}

/// `a / b` rounded toward +∞, for `b ≠ 0` and not both infinite.
///
/// ```
/// use iavoid_interval::directed::div_up;
/// assert!(div_up(1.0, 3.0) > 1.0 / 3.0);
/// assert_eq!(div_up(1.0, 4.0), 0.25);
/// ```
#[inline]
pub fn div_up(a: f64, b: f64) -> f64 {
    rounding::div_up(a, b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Interval;

    /// Each is the matching bound of the interval operation on points.
    #[test]
    fn directed_ops_are_the_interval_bounds() {
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let e = (state >> 52) % 200;
            let x = f64::from_bits(((1023 - 100 + e) << 52) | (state & ((1 << 52) - 1)));
            if state & (1 << 60) == 0 {
                x
            } else {
                -x
            }
        };
        for _ in 0..10_000 {
            let (a, b) = (next(), next());
            let (pa, pb) = (Interval::point(a), Interval::point(b));
            assert_eq!(sub_down(a, b), (pa - pb).inf());
            assert_eq!(mul_up(a, b), (pa * pb).sup());
            assert_eq!(div_up(a, b), (pa / pb).sup());
        }
    }
}
