//! Point geometry shared by IA and VS: the lateral (passing-side) directions,
//! the heading, and the final speed / acceleration limits.
//!
//! Frame: world-aligned, `x` east, `y` north, and in 3D `z` up (ENU, thesis
//! Fig. 7.3). "Left of `a`" is `up × a`, which in 2D and 3D alike is
//! `(−a_y, a_x, 0)`; a direction parallel to `up` has no left, and then
//! `x̂ × a = (0, −a_z, a_y)` is used.

use crate::agent::Vector;

/// `up × a`: `a` turned +90° about the up axis (to its left), unnormalised;
/// for a vertical `a` (3D) `x̂ × a` instead. Zero only when `a` is zero.
pub(crate) fn left_of<const D: usize>(a: &Vector<D>) -> Vector<D> {
    let mut l = Vector::<D>::zeros();
    l[0] = -a[1];
    l[1] = a[0];
    if D >= 3 && l[0] == 0.0 && l[1] == 0.0 {
        l[1] = -a[2];
        l[2] = a[1];
    }
    l
}

/// Unit vector along `v`, or `None` when `v` is zero or not finite.
pub(crate) fn unit<const D: usize>(v: &Vector<D>) -> Option<Vector<D>> {
    let n = v.norm();
    (n > 0.0 && n.is_finite()).then(|| v / n)
}

/// The agent's heading: its (midpoint) velocity, else its preferred
/// velocity, else `x̂`.
pub(crate) fn heading<const D: usize>(velocity: &Vector<D>, pref: &Vector<D>) -> Vector<D> {
    unit(velocity).or_else(|| unit(pref)).unwrap_or_else(|| {
        let mut e = Vector::<D>::zeros();
        e[0] = 1.0;
        e
    })
}

/// Move `v` componentwise into `[lo, hi]` (a no-op on empty components).
pub(crate) fn clamp_box<const D: usize>(v: &mut Vector<D>, lo: &Vector<D>, hi: &Vector<D>) {
    for k in 0..D {
        if lo[k] <= hi[k] {
            v[k] = v[k].clamp(lo[k], hi[k]);
        }
    }
}

/// Scale `v` radially so that `‖v‖ ≤ max_speed` holds in floating point;
/// a non-finite `v` becomes zero.
pub(crate) fn limit_speed<const D: usize>(mut v: Vector<D>, max_speed: f64) -> Vector<D> {
    if !v.iter().all(|x| x.is_finite()) {
        return Vector::<D>::zeros();
    }
    let max_speed = if max_speed.is_finite() && max_speed > 0.0 {
        max_speed
    } else {
        0.0
    };
    let n = scaled_norm(&v);
    if n > max_speed {
        v *= max_speed / n;
        // The scaled norm can land an ulp or two above the limit. The factor
        // squares each round, so the loop ends even where one small step
        // does not change the computed norm (subnormal components).
        let mut shrink = 1.0 - 4.0 * f64::EPSILON;
        while scaled_norm(&v) > max_speed {
            v *= shrink;
            shrink *= shrink;
        }
    }
    v
}

/// `‖v‖` of a finite `v`: nalgebra's norm (what callers measure) where the
/// squares are normal numbers, else rescaled by the largest component so
/// the squares neither overflow nor underflow.
fn scaled_norm<const D: usize>(v: &Vector<D>) -> f64 {
    let m = v.amax();
    if m == 0.0 {
        0.0
    } else if (1e-150..1e150).contains(&m) {
        v.norm()
    } else {
        m * (v / m).norm()
    }
}

/// The actuator limits (§6.5.8) applied to a point: first into the reachable
/// box `v_i ± dt·a` (when an acceleration bound is given), then radially to
/// `‖v‖ ≤ v_max` (the speed limit wins when the two disagree).
pub(crate) fn actuate<const D: usize>(
    mut v: Vector<D>,
    reach: Option<(Vector<D>, Vector<D>)>,
    max_speed: f64,
) -> Vector<D> {
    if let Some((lo, hi)) = reach {
        clamp_box(&mut v, &lo, &hi);
    }
    limit_speed(v, max_speed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn left_is_up_cross() {
        let a = Vector::<3>::new(1.0, 2.0, 3.0);
        let up = Vector::<3>::new(0.0, 0.0, 1.0);
        assert_eq!(left_of(&a), up.cross(&a));
        let vertical = Vector::<3>::new(0.0, 0.0, 2.0);
        assert_eq!(left_of(&vertical), Vector::<3>::x().cross(&vertical));
        assert_eq!(
            left_of(&Vector::<2>::new(1.0, 0.0)),
            Vector::<2>::new(0.0, 1.0)
        );
    }

    #[test]
    fn speed_limit_holds_exactly() {
        for k in 1..200 {
            let v = Vector::<3>::new(k as f64 * 0.37, -1.3, 7.1 / k as f64);
            assert!(limit_speed(v, 0.9).norm() <= 0.9);
        }
        assert_eq!(
            limit_speed(Vector::<2>::new(f64::NAN, 1.0), 1.0),
            Vector::<2>::zeros()
        );
    }
}
