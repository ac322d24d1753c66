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
//! - per cone, a point of its cone–sphere curve near `pref`, found by
//!   alternating projections between the surface and the sphere;
//! - per ordered pair of cones (a, b) where a's nearest point to `pref` is
//!   inside b: alternating projections between the two surfaces from there,
//!   kept when a point outside both is reached (a point of the cone–cone curve
//!   near the optimum).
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

/// Maximum rounds of alternating projections.
const ROUNDS: usize = 16;

/// Relative distance to the sphere at which the cone–sphere alternation stops.
const ON_SPHERE: f64 = 1e-12;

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

/// A point of the cone–sphere curve near `pref`'s projection on the cone.
fn cone_sphere(c: &Cone<3>, pref: &Vector<3>, max_speed: f64, out: &mut Vec<Vector<3>>) {
    let mut x = surface_point(c, pref);
    for _ in 0..ROUNDS {
        let s = x.norm();
        if s == 0.0 {
            return;
        }
        if (s - max_speed).abs() <= ON_SPHERE * (1.0 + max_speed) {
            push(out, x, max_speed);
            return;
        }
        x = surface_point(c, &((x / s) * max_speed));
    }
}

/// A point of the a–b surface curve near a's nearest point to `pref`, when
/// that point is inside b.
fn cone_cone(a: &Cone<3>, b: &Cone<3>, pref: &Vector<3>, max_speed: f64, out: &mut Vec<Vector<3>>) {
    let mut x = surface_point(a, pref);
    if !b.penetrated_by(&x) {
        return;
    }
    for _ in 0..ROUNDS {
        x = surface_point(b, &x);
        if !a.penetrated_by(&x) {
            push(out, x, max_speed);
            return;
        }
        x = surface_point(a, &x);
        if !b.penetrated_by(&x) {
            push(out, x, max_speed);
            return;
        }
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
    fn cone_sphere_alternation_lands_on_both() {
        let mut c = cone45();
        c.apex = Vector::<3>::new(-1.0, 0.0, 0.0);
        let mut out = Vec::new();
        cone_sphere(&c, &Vector::<3>::new(3.0, 0.5, 0.2), 2.0, &mut out);
        assert_eq!(out.len(), 1);
        assert!((out[0].norm() - 2.0).abs() < 1e-11);
        assert!(c.depth(&out[0]).abs() < 1e-11);
    }
}
