//! The 3D clear-path candidate set.
//!
//! In 3D the free set's boundary is made of cone surfaces and the speed
//! sphere; its curves (cone–cone, cone–sphere intersections) are quartics
//! with no closed-form nearest point, so the exact optimum is not a finite
//! formula. We use a finite set that contains the exact optimum whenever it
//! lies on a single surface, and approximates the curve cases:
//!
//! - the preferred velocity clipped to the ball, the origin, and `pref` scaled
//!   onto the sphere (optimum on the sphere alone);
//! - per cone: its apex, the escape velocity −max_speed·axis (for the
//!   fallback, as in 2D), and on [`RING`] generators evenly spaced around the
//!   axis starting with the one in `pref`'s meridian plane, the projection of
//!   `pref` on the generator ray (the first one is the nearest point of the
//!   whole surface: optimum on that cone alone) and the ray's crossings with
//!   the sphere (points of the cone–sphere curve);
//! - per cone, the points of its cone–sphere curve nearest `pref` (one per
//!   branch);
//! - per ordered pair of cones (a, b) where a's nearest point to `pref` is
//!   inside b, the points of the a–b surface curve nearest `pref`.
//!
//! Curve points are found by parametrising the curve by the angle φ of a's
//! generators around its axis (each generator ray crosses the sphere / b's
//! surface at a root of a quadratic), sweeping φ and refining the best
//! bracket by golden sections: exact points of the curve, nearest to `pref`
//! up to the bracket's resolution (or a local minimum if the sweep misses a
//! narrow one). Triple points (three surfaces) are not generated.
//!
//! Every candidate is then tested against every cone like in 2D, so what is
//! output is outside every cone whatever the quality of the approximation;
//! only the distance to the optimum is approximate on curves.

use super::cone::Cone;
use super::select::{clip, on_speed_limit, push};
use crate::agent::Vector;
use std::f64::consts::TAU;

/// Generators sampled per cone.
pub const RING: usize = 8;

/// Angles swept around a cone to bracket the nearest point of a curve on it.
const SWEEP: usize = 24;

/// Golden-section steps refining that bracket to 0.618^16 ≈ 5e-4 of it
/// (≈ 2.4e-4 rad); the distance is quadratic in the angle error there, so
/// ≈ 1e-8 relative.
const GOLDEN_STEPS: usize = 16;

/// Fills `out` with the candidates for `cones` (see the module docs).
pub(crate) fn collect(
    cones: &[Cone<3>],
    pref: &Vector<3>,
    max_speed: f64,
    out: &mut Vec<Vector<3>>,
) {
    out.clear();
    out.push(clip(pref, max_speed));
    out.push(Vector::<3>::zeros());
    if let Some(s) = on_speed_limit(pref, max_speed) {
        push(out, s, max_speed);
    }
    for c in cones {
        push(out, c.apex, max_speed);
        push(out, -c.axis * max_speed, max_speed);
        let u = meridian(c, pref);
        let w = c.axis.cross(&u);
        for m in 0..RING {
            let phi = TAU * m as f64 / RING as f64;
            let g = c.axis * c.cos + (u * phi.cos() + w * phi.sin()) * c.sin;
            let t = (pref - c.apex).dot(&g).max(0.0);
            push(out, c.apex + g * t, max_speed);
            ray_sphere(&c.apex, &g, max_speed, out);
        }
        cone_sphere(c, pref, max_speed, out);
    }
    for (i, a) in cones.iter().enumerate() {
        for (j, b) in cones.iter().enumerate() {
            if i != j {
                cone_cone(a, b, pref, max_speed, out);
            }
        }
    }
}

/// Unit vector ⟂ the axis toward `q`'s meridian (a fixed perpendicular when
/// `q` is on the axis, where every meridian is as near).
fn meridian(c: &Cone<3>, q: &Vector<3>) -> Vector<3> {
    let x = q - c.apex;
    let perp = x - c.axis * x.dot(&c.axis);
    let rho = perp.norm();
    if rho > 1e-12 * (1.0 + x.norm()) {
        perp / rho
    } else {
        fixed_perpendicular(&c.axis)
    }
}

/// A unit vector ⟂ `n` depending only on `n`: n's component along its
/// smallest coordinate axis removed from that axis.
fn fixed_perpendicular(n: &Vector<3>) -> Vector<3> {
    let mut k = 0;
    for i in 1..3 {
        if n[i].abs() < n[k].abs() {
            k = i;
        }
    }
    let mut e = Vector::<3>::zeros();
    e[k] = 1.0;
    (e - n * n[k]).normalize()
}

/// Nearest point of the cone's surface to `q`: on the generator of q's
/// meridian, at the projection of q, or the apex when that falls behind it.
fn surface_point(c: &Cone<3>, q: &Vector<3>) -> Vector<3> {
    let g = c.axis * c.cos + meridian(c, q) * c.sin;
    let t = (q - c.apex).dot(&g);
    if t > 0.0 {
        c.apex + g * t
    } else {
        c.apex
    }
}

/// Points a + t·g, t ≥ 0, on the sphere of radius `max_speed`.
fn ray_sphere(a: &Vector<3>, g: &Vector<3>, max_speed: f64, out: &mut Vec<Vector<3>>) {
    let b = a.dot(g);
    let disc = b * b - (a.norm_squared() - max_speed * max_speed);
    if disc < 0.0 {
        return;
    }
    let root = disc.sqrt();
    for t in [-b - root, -b + root] {
        if t >= 0.0 {
            push(out, a + g * t, max_speed);
        }
    }
}

/// Points of the cone–sphere curve nearest `pref`, one per branch (a ray
/// from an apex outside the ball crosses the sphere twice).
fn cone_sphere(c: &Cone<3>, pref: &Vector<3>, max_speed: f64, out: &mut Vec<Vector<3>>) {
    for far in [false, true] {
        let hit = |g: &Vector<3>| {
            let b = c.apex.dot(g);
            let disc = b * b - (c.apex.norm_squared() - max_speed * max_speed);
            if disc < 0.0 {
                return None;
            }
            let t = if far {
                -b + disc.sqrt()
            } else {
                -b - disc.sqrt()
            };
            (t >= 0.0).then_some(t)
        };
        if let Some(x) = nearest_on_curve(c, pref, hit) {
            push(out, x, max_speed);
        }
    }
}

/// Points of the a–b surface curve nearest `pref`, when a's nearest point to
/// `pref` is inside b (otherwise a's surface alone holds the better
/// candidates). One per branch: a generator of a can cross b's surface twice.
fn cone_cone(a: &Cone<3>, b: &Cone<3>, pref: &Vector<3>, max_speed: f64, out: &mut Vec<Vector<3>>) {
    if !b.penetrated_by(&surface_point(a, pref)) {
        return;
    }
    let q = a.apex - b.apex;
    let (qn, qq) = (q.dot(&b.axis), q.norm_squared());
    let cos2 = b.cos * b.cos;
    for far in [false, true] {
        // x = a.apex + t·g on b's surface: ((q + t g)·n)² = cos²θ_b ‖q + t g‖²
        // on the forward nappe, a quadratic A t² + B t + C = 0 (linear for a
        // half-space, whose surface is the plane (q + t g)·n = 0).
        let hit = |g: &Vector<3>| {
            let gn = g.dot(&b.axis);
            let t = if b.is_half_space() {
                (gn != 0.0).then(|| -qn / gn)?
            } else {
                let qa = gn * gn - cos2;
                let qb = 2.0 * (qn * gn - cos2 * q.dot(g));
                let qc = qn * qn - cos2 * qq;
                if qa.abs() < 1e-14 {
                    (qb != 0.0).then(|| -qc / qb)?
                } else {
                    let disc = qb * qb - 4.0 * qa * qc;
                    if disc < 0.0 {
                        return None;
                    }
                    let (r1, r2) = (
                        (-qb - disc.sqrt()) / (2.0 * qa),
                        (-qb + disc.sqrt()) / (2.0 * qa),
                    );
                    if far == (r1 > r2) {
                        r1
                    } else {
                        r2
                    }
                }
            };
            (t >= 0.0 && (q + g * t).dot(&b.axis) >= 0.0).then_some(t)
        };
        if let Some(x) = nearest_on_curve(a, pref, hit) {
            push(out, x, max_speed);
        }
    }
}

/// Minimises the distance to `pref` over the curve {apex + t(φ)·g(φ)} on the
/// surface of `c`, where g(φ) is the generator at angle φ around the axis
/// (φ = 0 in `pref`'s meridian) and `hit(g)` gives t where the curve crosses
/// that generator. A sweep of [`SWEEP`] angles brackets the minimum, golden
/// sections refine it. When only part of the circle of generators reaches
/// the curve (an apex outside the ball sees the sphere under a narrow
/// angle), that arc is swept again with [`SWEEP`] angles: a coarse sweep
/// holding a few points of it can bracket the wrong one of the curve's
/// local minima. Every point returned is exactly on the generator (so on
/// c's surface) and at `hit`'s crossing.
fn nearest_on_curve(
    c: &Cone<3>,
    pref: &Vector<3>,
    hit: impl Fn(&Vector<3>) -> Option<f64>,
) -> Option<Vector<3>> {
    let u = meridian(c, pref);
    let w = c.axis.cross(&u);
    let point = |phi: f64| {
        let g = c.axis * c.cos + (u * phi.cos() + w * phi.sin()) * c.sin;
        hit(&g).map(|t| c.apex + g * t)
    };
    let cost = |phi: f64| point(phi).map_or(f64::INFINITY, |x| (x - pref).norm_squared());
    let mut step = TAU / SWEEP as f64;
    let mut costs = [0.0; SWEEP];
    for (k, f) in costs.iter_mut().enumerate() {
        *f = cost(step * k as f64);
    }
    let mut start = 0.0;
    if let Some((first, len)) = valid_arc(&costs) {
        // Resweep [first − 1, first + len] coarse steps (the arc's ends lie
        // within one step outside its first and last valid samples).
        let from = step * (first as f64 - 1.0);
        let width = step * (len as f64 + 1.0);
        step = width / (SWEEP - 1) as f64;
        start = from;
        for (k, f) in costs.iter_mut().enumerate() {
            *f = cost(from + step * k as f64);
        }
    }
    let (k, best) = costs
        .iter()
        .copied()
        .enumerate()
        .min_by(|x, y| x.1.total_cmp(&y.1))?;
    if !best.is_finite() {
        return None;
    }
    let at = |k: f64| start + step * k;
    let (mut lo, mut hi) = (at(k as f64 - 1.0), at(k as f64 + 1.0));
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    let (mut x1, mut x2) = (hi - ratio * (hi - lo), lo + ratio * (hi - lo));
    let (mut f1, mut f2) = (cost(x1), cost(x2));
    for _ in 0..GOLDEN_STEPS {
        if f1 <= f2 {
            hi = x2;
            (x2, f2) = (x1, f1);
            x1 = hi - ratio * (hi - lo);
            f1 = cost(x1);
        } else {
            lo = x1;
            (x1, f1) = (x2, f2);
            x2 = lo + ratio * (hi - lo);
            f2 = cost(x2);
        }
    }
    let refined = if f1 <= f2 { x1 } else { x2 };
    if cost(refined) <= best {
        point(refined)
    } else {
        point(at(k as f64))
    }
}

/// The one cyclic run of finite samples `(first index, length)` when some
/// but not all samples are finite and they form a single run; `None`
/// otherwise (all finite, none, or several runs: keep the coarse sweep).
fn valid_arc(costs: &[f64; SWEEP]) -> Option<(usize, usize)> {
    let ok = |k: usize| costs[k % SWEEP].is_finite();
    let len = (0..SWEEP).filter(|&k| ok(k)).count();
    if len == 0 || len == SWEEP {
        return None;
    }
    let mut starts = (0..SWEEP).filter(|&k| ok(k) && !ok(k + SWEEP - 1));
    match (starts.next(), starts.next()) {
        (Some(first), None) => Some((first, len)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cone45() -> Cone<3> {
        let h = std::f64::consts::FRAC_1_SQRT_2;
        Cone {
            apex: Vector::<3>::zeros(),
            axis: Vector::<3>::new(1.0, 0.0, 0.0),
            sin: h,
            cos: h,
        }
    }

    #[test]
    fn surface_point_is_the_nearest_point_of_the_cone() {
        // 45° cone about +x: q = (2, 1, 0) projects on the generator
        // (1, 1, 0)/√2 at t = 3/√2, i.e. (1.5, 1.5, 0); depth there is 0.
        let c = cone45();
        let p = surface_point(&c, &Vector::<3>::new(2.0, 1.0, 0.0));
        assert!((p - Vector::<3>::new(1.5, 1.5, 0.0)).norm() < 1e-15);
        assert!(c.depth(&p).abs() < 1e-15);
        // Behind the apex: the apex.
        assert_eq!(surface_point(&c, &Vector::<3>::new(-2.0, 1.0, 0.0)), c.apex);
        // On the axis: a finite point of the surface.
        let on_axis = surface_point(&c, &Vector::<3>::new(2.0, 0.0, 0.0));
        assert!(c.depth(&on_axis).abs() < 1e-15);
        assert!((on_axis.norm() - 2f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn fixed_perpendicular_is_unit_and_orthogonal() {
        for n in [
            Vector::<3>::new(1.0, 0.0, 0.0),
            Vector::<3>::new(0.0, 0.0, -1.0),
            Vector::<3>::new(1.0, 2.0, 3.0).normalize(),
        ] {
            let u = fixed_perpendicular(&n);
            assert!((u.norm() - 1.0).abs() < 1e-15 && u.dot(&n).abs() < 1e-15);
        }
    }

    #[test]
    fn cone_sphere_points_are_on_both() {
        let mut c = cone45();
        c.apex = Vector::<3>::new(-1.0, 0.0, 0.0);
        let mut out = Vec::new();
        cone_sphere(&c, &Vector::<3>::new(3.0, 0.5, 0.2), 2.0, &mut out);
        // The apex is inside the ball: one branch.
        assert_eq!(out.len(), 1);
        assert!((out[0].norm() - 2.0).abs() < 1e-12);
        assert!(c.depth(&out[0]).abs() < 1e-12);
        // Against a fine sweep of the curve: nothing closer to pref.
        let pref = Vector::<3>::new(3.0, 0.5, 0.2);
        let ours = (out[0] - pref).norm();
        for k in 0..3600 {
            let phi = TAU * k as f64 / 3600.0;
            let g = Vector::<3>::new(c.cos, c.sin * phi.cos(), c.sin * phi.sin());
            let b = c.apex.dot(&g);
            let t = -b + (b * b - (c.apex.norm_squared() - 4.0)).sqrt();
            assert!(ours <= (c.apex + g * t - pref).norm() + 1e-9);
        }
    }
}
