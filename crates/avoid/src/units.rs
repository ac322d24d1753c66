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
    // ⌊log2 x⌋ from the exponent bits (no libm call on a solver's hot path;
    // a subnormal is below any window and clamped anyway).
    let e = ((x.to_bits() >> 52) & 0x7FF) as i32 - 1023;
    if (-UNIT_WINDOW..=UNIT_WINDOW).contains(&e) {
        1.0
    } else {
        let e = e.clamp(-1022, 1022);
        f64::from_bits(((e + 1023) as u64) << 52)
    }
}

/// A velocity solved in units of `speed` (a power of two), back in m/s.
/// The speed limit's clip may round a hair above a limit near `f64::MAX`,
/// which back in m/s would be infinite: such a velocity is first scaled to
/// just inside the limit (its direction kept).
pub(crate) fn speed_to_metres<const D: usize>(
    v: nalgebra::SVector<f64, D>,
    speed: f64,
) -> nalgebra::SVector<f64, D> {
    let back = v * speed;
    if back.iter().all(|c| c.is_finite()) || !v.iter().all(|c| c.is_finite()) {
        return back;
    }
    // |v|∞ · speed > MAX: bring the largest component to (1 − 4ε)·MAX/speed.
    let inside = (f64::MAX / speed) / v.amax() * (1.0 - 4.0 * f64::EPSILON);
    v * inside * speed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_are_the_power_of_two_at_or_below_outside_the_window() {
        assert_eq!(unit(1.0), 1.0);
        assert_eq!(unit(300.0), 1.0);
        assert_eq!(unit(2f64.powi(-8)), 1.0);
        assert_eq!(unit(1024.0), 1024.0);
        assert_eq!(unit(1500.0), 1024.0);
        assert_eq!(unit(f64::from_bits(1024f64.to_bits() - 1)), 512.0);
        assert_eq!(unit(1e-150), 2f64.powi(-499));
        assert_eq!(unit(1e150), 2f64.powi(498));
        assert_eq!(unit(f64::MAX), 2f64.powi(1022));
        assert_eq!(unit(5e-324), 2f64.powi(-1022));
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert_eq!(unit(bad), 1.0);
        }
    }

    #[test]
    fn a_velocity_at_a_limit_near_max_comes_back_finite() {
        let speed = unit(f64::MAX);
        let limit = f64::MAX / speed;
        // A clip that rounded an ulp above the limit.
        let v = nalgebra::Vector2::new(f64::from_bits(limit.to_bits() + 1), 0.5);
        let back = speed_to_metres(v, speed);
        assert!(back.x.is_finite() && back.x > 0.99 * f64::MAX, "{back}");
        assert_eq!(
            speed_to_metres(nalgebra::Vector2::new(1.5, -2.0), 4.0),
            nalgebra::Vector2::new(6.0, -8.0)
        );
    }
}
