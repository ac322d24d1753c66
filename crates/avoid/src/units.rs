//! Problem units: for a length or a speed far from 1 m or 1 m/s, the power of
//! two near it. VO's family and ORCA solve such an agent's problem in units of
//! its radius and speed limit so that their fixed tolerances stay relative to
//! the problem's scale; a change of units by a power of two is exact.

/// Lengths and speeds within `2^±UNIT_WINDOW` of 1 m and 1 m/s keep units of 1
/// (ordinary problems are solved unchanged).
const UNIT_WINDOW: i32 = 8;

/// The power of two nearest below `x` when `x` is outside `2^±UNIT_WINDOW`,
/// else 1 (and 1 for a zero, negative or non-finite `x`).
pub(crate) fn unit(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let e = x.log2().floor() as i32;
    if (-UNIT_WINDOW..=UNIT_WINDOW).contains(&e) {
        1.0
    } else {
        let e = e.clamp(-1022, 1022);
        f64::from_bits(((e + 1023) as u64) << 52)
    }
}
