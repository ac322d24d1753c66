//! Static obstacles as velocity-obstacle cones for VO, RVO and HRVO.
//!
//! An obstacle does not move and does not reciprocate, so for every kind of
//! cone its apex is the zero velocity and the agent avoids alone. Like the
//! agents' cones, obstacle cones are not truncated by a time horizon; only
//! obstacles nearer than `OBSTACLE_HORIZON · max_speed + radius` count.
//!
//! * 2D, one cone per polygon edge in range that faces the agent (RVO2's
//!   edges, the same selection ORCA makes): the edge swept by the agent's
//!   disc, `[a, b] ⊕ B(r)`, is convex and its tangents from the agent touch
//!   the discs at the end points, so the cone is exactly the angular hull of
//!   the two end points' cones — a velocity is inside it if and only if the
//!   agent keeping it would touch the edge.
//! * 3D, one cone per cell of a convex body's surface in range (the cells
//!   of [`crate::obstacle_features`]: small where near, large where far):
//!   the circular cone about the direction to the cell's centre that holds
//!   every corner's ball `B(v, r)`, hence (being convex) their hull, the cell
//!   swept by the ball; the cells cover the surface within reach, so the
//!   cones together hold its velocity obstacle. It is conservative: a
//!   velocity outside every cone never touches the body; one inside may pass
//!   it. An agent within its radius of a cell gets one cone for the whole
//!   body instead, about the direction to its nearest point and holding
//!   every vertex's ball. When a cone would be wider than a half-space, the
//!   half-space `n·v > 0` is used (it too holds the whole velocity obstacle).
//! * An agent already touching an obstacle gets a half-space that takes it
//!   out of contact within one time step, as overlapping agents do.
//!
//! Obstacle cones are hard: when no candidate is free of every cone, the
//! fallback chooses among the candidates outside every obstacle cone (the
//! one penetrating the agents' cones least, ties by distance to the
//! preferred velocity), as ORCA keeps its obstacle constraints; only when no
//! candidate clears the obstacles does the ordinary fallback stand.

use super::cone::Cone;
use super::select::penetrated;
use crate::agent::{Decision, PointAgent, Vector};
use crate::obstacle_features::{FeatureScratch, OBSTACLE_HORIZON};
use crate::orca::{Bodies, ConvexBody, Obstacles};

fn reach<const D: usize>(agent: &PointAgent<D>) -> f64 {
    let speed = if agent.max_speed > 0.0 {
        agent.max_speed
    } else {
        0.0
    };
    OBSTACLE_HORIZON * speed + agent.radius
}

/// The half-space cone that moves the agent `overlap` metres along `-axis`
/// within `dt` (all velocities with `axis·v > -overlap/dt` are forbidden).
fn push_out<const D: usize>(axis: Vector<D>, overlap: f64, dt: f64) -> Cone<D> {
    Cone {
        apex: -axis * (overlap / dt),
        axis,
        sin: 1.0,
        cos: 0.0,
    }
}

/// The cone of the edge `a → b` (relative to the agent, the solid on its
/// left) swept by a disc of radius `r`.
pub(super) fn edge_cone(a: Vector<2>, b: Vector<2>, r: f64, dt: f64) -> Cone<2> {
    let ab = b - a;
    let len_sq = ab.norm_squared();
    let t = if len_sq > 0.0 {
        (-a.dot(&ab) / len_sq).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let near = a + ab * t;
    let d = near.norm();
    if d <= r {
        let axis = if d > 0.0 {
            near / d
        } else {
            // On the edge: into the solid (left of a → b).
            Vector::<2>::new(-ab.y, ab.x) / len_sq.sqrt()
        };
        return push_out(axis, r - d, dt);
    }
    let (ta, tb) = (a.y.atan2(a.x), b.y.atan2(b.x));
    let (sa, sb) = ((r / a.norm()).asin(), (r / b.norm()).asin());
    let mut delta = tb - ta;
    if delta > std::f64::consts::PI {
        delta -= 2.0 * std::f64::consts::PI;
    } else if delta < -std::f64::consts::PI {
        delta += 2.0 * std::f64::consts::PI;
    }
    let lo = (-sa).min(delta - sb);
    let hi = sa.max(delta + sb);
    let half = 0.5 * (hi - lo);
    if half >= std::f64::consts::FRAC_PI_2 {
        return Cone {
            apex: Vector::<2>::zeros(),
            axis: near / d,
            sin: 1.0,
            cos: 0.0,
        };
    }
    let mid = ta + 0.5 * (lo + hi);
    Cone {
        apex: Vector::<2>::zeros(),
        axis: Vector::<2>::new(mid.cos(), mid.sin()),
        sin: half.sin(),
        cos: half.cos(),
    }
}

/// The (conservative, circular) cone of `body` swept by a ball of radius `r`,
/// seen from `p`.
pub(super) fn body_cone(body: &ConvexBody, p: Vector<3>, r: f64, dt: f64) -> Cone<3> {
    let (q, inside) = body.nearest([p.x, p.y, p.z]);
    let gap = Vector::<3>::from(q) - p;
    let d = gap.norm();
    if inside || d <= r {
        // The ORCA half-space over one step has the same boundary.
        let plane = body.plane(p, r, 1.0, 1.0 / dt);
        let axis = -plane.normal;
        return Cone {
            apex: plane.point,
            axis,
            sin: 1.0,
            cos: 0.0,
        };
    }
    let axis = gap / d;
    let mut half = 0.0f64;
    for i in 0..body.vertex_count() {
        let Some(v) = body.vertex(i) else { continue };
        let x = Vector::<3>::from(v) - p;
        let dist = x.norm();
        if dist <= r {
            half = std::f64::consts::FRAC_PI_2;
            break;
        }
        let angle = (x.dot(&axis) / dist).clamp(-1.0, 1.0).acos() + (r / dist).asin();
        half = half.max(angle);
    }
    if half >= std::f64::consts::FRAC_PI_2 {
        return Cone {
            apex: Vector::<3>::zeros(),
            axis,
            sin: 1.0,
            cos: 0.0,
        };
    }
    Cone {
        apex: Vector::<3>::zeros(),
        axis,
        sin: half.sin(),
        cos: half.cos(),
    }
}

/// Append the cones of the polygon edges in range of `agent`.
pub(super) fn push_edges(
    agent: &PointAgent<2>,
    obstacles: &Obstacles,
    dt: f64,
    edges: &mut Vec<(f64, u32)>,
    stack: &mut Vec<(u32, bool)>,
    cones: &mut Vec<Cone<2>>,
) {
    if !obstacles.has_polygons() {
        return;
    }
    let range = reach(agent);
    obstacles.nearby_edges(agent.position, range * range, edges, stack);
    for &(_, e) in edges.iter() {
        let Some((a, next, _)) = obstacles.vertex(e as usize) else {
            continue;
        };
        let Some((b, _, _)) = obstacles.vertex(next) else {
            continue;
        };
        let rel = |q: [f64; 2]| Vector::<2>::new(q[0], q[1]) - agent.position;
        cones.push(edge_cone(rel(a), rel(b), agent.radius, dt));
    }
}

/// The (conservative, circular) cone of the box `[lo, hi]` swept by a ball
/// of radius `r`, seen from `p` (outside the box by more than `r`): about
/// the direction to the box's centre, wide enough for every corner's ball.
pub(super) fn cell_cone(lo: Vector<3>, hi: Vector<3>, p: Vector<3>, r: f64) -> Cone<3> {
    let centre = (lo + hi) * 0.5 - p;
    let axis = centre / centre.norm();
    let mut half = 0.0f64;
    for k in 0..8 {
        let corner = Vector::<3>::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        ) - p;
        let dist = corner.norm();
        let angle = (corner.dot(&axis) / dist).clamp(-1.0, 1.0).acos() + (r / dist).asin();
        half = half.max(angle);
    }
    let (sin, cos) = if half >= std::f64::consts::FRAC_PI_2 {
        (1.0, 0.0)
    } else {
        (half.sin(), half.cos())
    };
    Cone {
        apex: Vector::<3>::zeros(),
        axis,
        sin,
        cos,
    }
}

/// Append the cones of the convex bodies in range of `agent`: one per cell
/// of the body's surface (module [`crate::obstacle_features`]: fine where
/// near, coarse where far), or one for the whole body when the agent is
/// within its radius of a cell.
pub(super) fn push_bodies(
    agent: &PointAgent<3>,
    bodies: &Bodies,
    dt: f64,
    cells: &mut FeatureScratch<3>,
    cones: &mut Vec<Cone<3>>,
) {
    let range = reach(agent);
    let p = agent.position;
    for body in bodies.iter() {
        if body.beyond(p, range) || body.signed_distance([p.x, p.y, p.z]) >= range {
            continue;
        }
        let pieces = cells.pieces_of(body, p, agent.radius, agent.max_speed);
        if pieces.iter().any(|c| (c.near - p).norm() <= agent.radius) {
            cones.push(body_cone(body, p, agent.radius, dt));
            continue;
        }
        cones.extend(
            pieces
                .iter()
                .map(|c| cell_cone(c.lo, c.hi, p, agent.radius)),
        );
    }
}

/// The fallback with the obstacle cones (`cones[n_agent_cones..]`) kept
/// hard (see the module docs); `decision` is the ordinary one.
pub(super) fn keep_clear<const D: usize>(
    decision: Decision<D>,
    cones: &[Cone<D>],
    n_agent_cones: usize,
    candidates: &[Vector<D>],
    pref: &Vector<D>,
) -> Decision<D> {
    let (agents, obstacles) = cones.split_at(n_agent_cones.min(cones.len()));
    let clear = |v: &Vector<D>| obstacles.iter().all(|k| !k.penetrated_by(v));
    if !decision.region_empty || clear(&decision.velocity) {
        return decision;
    }
    let worst = |v: &Vector<D>| {
        agents
            .iter()
            .map(|k| k.depth(v).max(0.0))
            .fold(0.0, f64::max)
    };
    let zero = Vector::<D>::zeros();
    let best = candidates
        .iter()
        .chain(std::iter::once(&zero))
        .filter(|v| clear(v))
        .map(|v| (worst(v), (v - pref).norm_squared(), *v))
        .min_by(|a, b| {
            a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)).then_with(|| {
                a.2.iter()
                    .zip(b.2.iter())
                    .map(|(x, y)| x.total_cmp(y))
                    .find(|o| o.is_ne())
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
        });
    match best {
        Some((_, _, velocity)) => Decision {
            velocity,
            threats_skipped: penetrated(cones, &velocity),
            ..decision
        },
        None => decision,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Distance from the ray `t·v` (t ≥ 0) to the segment `[a, b]`: the
    /// smallest over the candidates where the squared distance's gradient
    /// vanishes or a parameter sits at a bound (exact up to rounding).
    fn ray_segment_distance(v: Vector<2>, a: Vector<2>, b: Vector<2>) -> f64 {
        let seg = |s: f64| a + (b - a) * s;
        let point_on_ray = |x: Vector<2>| {
            let vv = v.norm_squared();
            let t = if vv > 0.0 {
                (x.dot(&v) / vv).max(0.0)
            } else {
                0.0
            };
            (x - v * t).norm()
        };
        let point_on_seg = |x: Vector<2>| {
            let ab = b - a;
            let s = ((x - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
            (x - seg(s)).norm()
        };
        let mut best = point_on_ray(a)
            .min(point_on_ray(b))
            .min(point_on_seg(Vector::zeros()));
        // Crossing: the ray meets the segment's line inside it.
        let ab = b - a;
        let den = v.x * ab.y - v.y * ab.x;
        if den.abs() > 1e-300 {
            let t = (a.x * ab.y - a.y * ab.x) / den;
            let s = (a.x * v.y - a.y * v.x) / den;
            if t >= 0.0 && (0.0..=1.0).contains(&s) {
                best = 0.0;
            }
        }
        best
    }

    fn v2() -> impl Strategy<Value = Vector<2>> {
        (-5.0..5.0f64, -5.0..5.0f64).prop_map(|(x, y)| Vector::<2>::new(x, y))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        /// The edge cone is exact: a velocity inside it (beyond the
        /// tolerance) leads to contact with the edge, one outside it never
        /// does.
        #[test]
        fn edge_cone_is_the_velocity_obstacle(
            a in v2(), b in v2(), v in v2(), r in 0.1..1.0f64,
        ) {
            prop_assume!((b - a).norm() > 1e-3 && v.norm() > 1e-3);
            let c = edge_cone(a, b, r, 0.25);
            prop_assume!(!c.is_half_space());
            let dist = ray_segment_distance(v, a, b);
            let depth = c.depth(&v) / v.norm();
            if depth > 1e-9 {
                prop_assert!(dist < r + 1e-9, "inside by {depth} but misses by {}", dist - r);
            } else if depth < -1e-9 {
                prop_assert!(dist > r - 1e-9, "outside by {} but touches, {} < {r}", -depth, dist);
            }
        }

        /// A velocity outside a body's cone never brings the agent within
        /// its radius of the body (the path's distance is convex in t:
        /// ternary search for its minimum).
        #[test]
        fn outside_a_body_cone_never_touches(
            c in (-4.0..4.0f64, -4.0..4.0f64, -4.0..4.0f64),
            h in 0.3..1.5f64,
            v in (-3.0..3.0f64, -3.0..3.0f64, -3.0..3.0f64),
            r in 0.1..1.0f64,
        ) {
            let body = ConvexBody::aabb([c.0 - h, c.1 - h, c.2 - h], [c.0 + h, c.1 + h, c.2 + h]).unwrap();
            let p = Vector::<3>::zeros();
            prop_assume!(body.signed_distance([0.0; 3]) > r);
            let cone = body_cone(&body, p, r, 0.25);
            let v = Vector::<3>::new(v.0, v.1, v.2);
            prop_assume!(cone.depth(&v) < -1e-9);
            let dist = |t: f64| { let x = v * t; body.signed_distance([x.x, x.y, x.z]) };
            let (mut lo, mut hi) = (0.0, 100.0);
            for _ in 0..200 {
                let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
                if dist(m1) < dist(m2) { hi = m2 } else { lo = m1 }
            }
            prop_assert!(dist(lo) >= r - 1e-9, "touches: {} < {r}", dist(lo));
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// A velocity outside every cell cone of a body never brings the
        /// agent within its radius of the body (the body lies within reach,
        /// so its cells cover it).
        #[test]
        fn outside_the_cell_cones_never_touches(
            c in (-4.0..4.0f64, -4.0..4.0f64, -4.0..4.0f64),
            h in (0.2..3.0f64, 0.2..3.0f64, 0.2..3.0f64),
            v in (-3.0..3.0f64, -3.0..3.0f64, -3.0..3.0f64),
            r in 0.1..1.0f64,
        ) {
            let body = ConvexBody::aabb(
                [c.0 - h.0, c.1 - h.1, c.2 - h.2],
                [c.0 + h.0, c.1 + h.1, c.2 + h.2],
            ).unwrap();
            prop_assume!(body.signed_distance([0.0; 3]) > r);
            let agent = PointAgent::<3> {
                position: Vector::<3>::zeros(),
                velocity: Vector::<3>::zeros(),
                pref_velocity: Vector::<3>::zeros(),
                radius: r,
                max_speed: 2.0,
            };
            let mut cones = Vec::new();
            push_bodies(&agent, &Bodies::new(vec![body.clone()]), 0.25, &mut FeatureScratch::default(), &mut cones);
            prop_assert!(!cones.is_empty());
            let v = Vector::<3>::new(v.0, v.1, v.2);
            prop_assume!(cones.iter().all(|k| k.depth(&v) < -1e-9));
            // The path's distance to the box is convex in t: ternary search.
            let dist = |t: f64| { let x = v * t; body.signed_distance([x.x, x.y, x.z]) };
            let (mut lo, mut hi) = (0.0, 100.0);
            for _ in 0..200 {
                let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
                if dist(m1) < dist(m2) { hi = m2 } else { lo = m1 }
            }
            prop_assert!(dist(lo) >= r - 1e-9, "touches: {} < {r}", dist(lo));
        }
    }

    #[test]
    fn touching_an_edge_pushes_out_within_a_step() {
        // Agent 0.3 m from a wall along x = 0.3 (solid beyond), radius 0.5.
        let c = edge_cone(
            Vector::<2>::new(0.3, -1.0),
            Vector::<2>::new(0.3, 1.0),
            0.5,
            0.25,
        );
        assert!(c.is_half_space());
        // Standing still is forbidden; moving away at 0.8 m/s (0.2 m in 0.25 s) is not.
        assert!(c.penetrated_by(&Vector::<2>::zeros()));
        assert!(!c.penetrated_by(&Vector::<2>::new(-0.8, 0.0)));
    }
}
