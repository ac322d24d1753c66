//! The 2D clear-path candidate set.
//!
//! The free set F = (speed disc) \ (open cones) is closed; the velocity in F
//! closest to the preferred one is either the clipped preferred velocity or
//! on F's boundary, which is made of edge pieces and circle arcs. On an edge
//! piece the local minimum is the projection of `pref` on that edge ray, on an
//! arc it is `pref` scaled onto the circle, and otherwise it is a vertex:
//! a cone's apex, an edge–edge or an edge–circle intersection. So the set
//! below holds the exact optimum whenever F is not empty (up to rounding):
//!
//! - the preferred velocity clipped to the disc, the origin, and `pref` scaled
//!   onto the speed circle;
//! - per cone: its apex and the escape velocity −max_speed·axis (not needed
//!   for the optimum; it gives the fallback the disc point farthest out of an
//!   overlap half-plane); per edge ray, the projection of `pref` onto it and
//!   its intersections with the speed circle;
//! - per pair of cones, the four intersections of their edge rays.

use super::apex::{det, edges};
use super::cone::Cone;
use super::select::{clip, on_speed_limit, push};
use crate::agent::Vector;

/// Edges closer to parallel than this (|sin| of the angle between them) are
/// not intersected: the crossing is ill-conditioned and, if it matters, it is
/// near an apex or projection that is in the set anyway.
const PARALLEL: f64 = 1e-12;

/// Fills `out` with the candidates for `cones` (see the module docs).
pub(crate) fn collect(
    cones: &[Cone<2>],
    pref: &Vector<2>,
    max_speed: f64,
    out: &mut Vec<Vector<2>>,
) {
    out.clear();
    out.push(clip(pref, max_speed));
    out.push(Vector::<2>::zeros());
    if let Some(s) = on_speed_limit(pref, max_speed) {
        push(out, s, max_speed);
    }
    for c in cones {
        push(out, c.apex, max_speed);
        push(out, -c.axis * max_speed, max_speed);
        let (right, left) = edges(c);
        for e in [right, left] {
            let t = (pref - c.apex).dot(&e).max(0.0);
            push(out, c.apex + e * t, max_speed);
            ray_circle(&c.apex, &e, max_speed, out);
        }
    }
    for (i, a) in cones.iter().enumerate() {
        for b in &cones[i + 1..] {
            // Canonical order: the same pair gives bit-identical points
            // whatever the neighbour order.
            let (a, b) = if b.canonical_cmp(a).is_lt() {
                (b, a)
            } else {
                (a, b)
            };
            let (ar, al) = edges(a);
            let (br, bl) = edges(b);
            for ea in [ar, al] {
                for eb in [br, bl] {
                    ray_ray(&a.apex, &ea, &b.apex, &eb, max_speed, out);
                }
            }
        }
    }
}

/// Points a + t·e, t ≥ 0, on the circle of radius `max_speed`:
/// t² + 2(a·e)t + ‖a‖² − r² = 0.
fn ray_circle(a: &Vector<2>, e: &Vector<2>, max_speed: f64, out: &mut Vec<Vector<2>>) {
    let b = a.dot(e);
    let disc = b * b - (a.norm_squared() - max_speed * max_speed);
    if disc < 0.0 {
        return;
    }
    let root = disc.sqrt();
    for t in [-b - root, -b + root] {
        if t >= 0.0 {
            push(out, a + e * t, max_speed);
        }
    }
}

/// The crossing of rays a1 + s·e1 and a2 + t·e2 (s, t ≥ 0): from
/// s·e1 − t·e2 = a2 − a1, s = det(a2 − a1, e2)/det(e1, e2) and
/// t = det(a2 − a1, e1)/det(e1, e2).
fn ray_ray(
    a1: &Vector<2>,
    e1: &Vector<2>,
    a2: &Vector<2>,
    e2: &Vector<2>,
    max_speed: f64,
    out: &mut Vec<Vector<2>>,
) {
    let d = det(e1, e2);
    if d.abs() < PARALLEL {
        return;
    }
    let q = a2 - a1;
    let s = det(&q, e2) / d;
    let t = det(&q, e1) / d;
    if s >= 0.0 && t >= 0.0 {
        push(out, a1 + e1 * s, max_speed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rays_cross_where_both_parameters_are_nonnegative() {
        // From (0,0) along +x and from (2,−1) along +y: cross at (2,0).
        let mut out = Vec::new();
        let o = Vector::<2>::zeros();
        ray_ray(
            &o,
            &Vector::<2>::new(1.0, 0.0),
            &Vector::<2>::new(2.0, -1.0),
            &Vector::<2>::new(0.0, 1.0),
            10.0,
            &mut out,
        );
        assert_eq!(out, vec![Vector::<2>::new(2.0, 0.0)]);
        // Pointing away (−y): no crossing.
        out.clear();
        ray_ray(
            &o,
            &Vector::<2>::new(1.0, 0.0),
            &Vector::<2>::new(2.0, -1.0),
            &Vector::<2>::new(0.0, -1.0),
            10.0,
            &mut out,
        );
        assert!(out.is_empty());
    }

    #[test]
    fn a_ray_from_inside_the_disc_leaves_it_once() {
        let mut out = Vec::new();
        ray_circle(
            &Vector::<2>::new(0.0, 1.0),
            &Vector::<2>::new(1.0, 0.0),
            2.0,
            &mut out,
        );
        assert_eq!(out.len(), 1);
        assert!((out[0] - Vector::<2>::new(3f64.sqrt(), 1.0)).norm() < 1e-15);
    }
}
