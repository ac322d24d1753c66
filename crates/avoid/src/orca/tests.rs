//! Tests of the ORCA solvers: hand-checked cases, invariants (speed limit,
//! finiteness, feasibility), collision freedom of stepped two-agent courses,
//! 2D/3D consistency and an independent evaluation of RVO2-3D's closed form.

use super::*;
use crate::agent::Vector;
use proptest::prelude::*;

fn agent2(
    px: f64,
    py: f64,
    vx: f64,
    vy: f64,
    pref: (f64, f64),
    radius: f64,
    max_speed: f64,
) -> PointAgent<2> {
    PointAgent {
        position: V2::new(px, py),
        velocity: V2::new(vx, vy),
        pref_velocity: V2::new(pref.0, pref.1),
        radius,
        max_speed,
    }
}

fn view2(me: &PointAgent<2>, other: &PointAgent<2>) -> PointNeighbor<2> {
    PointNeighbor {
        rel_position: other.position - me.position,
        rel_velocity: other.velocity - me.velocity,
        radius: other.radius,
    }
}

fn view3(me: &PointAgent<3>, other: &PointAgent<3>) -> PointNeighbor<3> {
    PointNeighbor {
        rel_position: other.position - me.position,
        rel_velocity: other.velocity - me.velocity,
        radius: other.radius,
    }
}

fn params(tau: f64, dt: f64) -> OrcaParams {
    OrcaParams {
        time_horizon: tau,
        time_horizon_obst: tau,
        dt,
    }
}

/// Smallest distance between two points moving linearly over one step.
fn min_distance_over_step<const D: usize>(dp: Vector<D>, dv: Vector<D>, dt: f64) -> f64 {
    let vv = dv.norm_squared();
    let t = if vv > 0.0 {
        (-dp.dot(&dv) / vv).clamp(0.0, dt)
    } else {
        0.0
    };
    (dp + t * dv).norm()
}

#[test]
fn head_on_matches_hand_computation() {
    // p = (4, 0), v_i − v_j = (2, 0), R = 1, τ = 10: w = (1.6, 0) projects on
    // the right leg (det = 0); the leg direction is (−√15/4, 1/4), u =
    // (−1/8, −√15/8) and the preferred (1, 0) projects onto the line's point
    // v + u/2 = (15/16, −√15/16).
    let a = agent2(0.0, 0.0, 1.0, 0.0, (1.0, 0.0), 0.5, 2.0);
    let b = agent2(4.0, 0.0, -1.0, 0.0, (-1.0, 0.0), 0.5, 2.0);
    let mut s = OrcaScratch::new();
    let d = orca2(
        &a,
        &[view2(&a, &b)],
        &Obstacles::empty(),
        &params(10.0, 0.25),
        &mut s,
    );
    let want = V2::new(15.0 / 16.0, -(15f64.sqrt()) / 16.0);
    assert!((d.velocity - want).norm() < 1e-14, "{}", d.velocity);
    assert_eq!(
        (d.threats, d.threats_skipped, d.region_empty),
        (1, 0, false)
    );
    // The other agent swerves to its own right: the mirror image.
    let e = orca2(
        &b,
        &[view2(&b, &a)],
        &Obstacles::empty(),
        &params(10.0, 0.25),
        &mut s,
    );
    assert!((e.velocity + want).norm() < 1e-14);
}

#[test]
fn overlapping_agents_separate_within_one_step() {
    // Centres 0.5 apart, R = 1, at rest, dt = 0.25: w = −p/dt = (−2, 0),
    // u = (R/dt − |w|)·(−1, 0) = (−2, 0), line x ≤ −1: each moves away at 1 m/s
    // and they touch (distance 1 = R) after one step.
    let a = agent2(0.0, 0.0, 0.0, 0.0, (0.0, 0.0), 0.5, 2.0);
    let b = agent2(0.5, 0.0, 0.0, 0.0, (0.0, 0.0), 0.5, 2.0);
    let mut s = OrcaScratch::new();
    let d = orca2(
        &a,
        &[view2(&a, &b)],
        &Obstacles::empty(),
        &params(10.0, 0.25),
        &mut s,
    );
    assert!(
        (d.velocity - V2::new(-1.0, 0.0)).norm() < 1e-14,
        "{}",
        d.velocity
    );
}

#[test]
fn coincident_agents_are_finite_and_deterministic() {
    let a = agent2(1.0, 1.0, 0.3, -0.2, (1.0, 0.0), 0.5, 2.0);
    let mut s = OrcaScratch::new();
    let p = params(10.0, 0.25);
    let d1 = orca2(&a, &[view2(&a, &a)], &Obstacles::empty(), &p, &mut s);
    let d2 = orca2(&a, &[view2(&a, &a)], &Obstacles::empty(), &p, &mut s);
    assert_eq!(d1, d2);
    // Documented choice: pushed along +x by (R/dt)/2 = 2 m/s from v, then
    // clipped to the speed limit: the constraint is x ≥ 0.3 + 2.
    assert!(d1.velocity.iter().all(|c| c.is_finite()));
    assert!(d1.region_empty, "x ≥ 2.3 is beyond the speed limit 2");
    assert!(
        (d1.velocity - V2::new(2.0, 0.0)).norm() < 1e-12,
        "{}",
        d1.velocity
    );

    let a3 = PointAgent::<3> {
        position: V3::zeros(),
        velocity: V3::zeros(),
        pref_velocity: V3::new(0.0, 1.0, 0.0),
        radius: 0.5,
        max_speed: 3.0,
    };
    let d3 = orca3(&a3, &[view3(&a3, &a3)], &p, &mut s);
    assert!(
        (d3.velocity - V3::new(2.0, 1.0, 0.0)).norm() < 1e-12,
        "{}",
        d3.velocity
    );
}

#[test]
fn zero_speed_limit_and_no_neighbours() {
    let mut s = OrcaScratch::new();
    let p = OrcaParams::default();
    let a = agent2(0.0, 0.0, 1.0, 0.0, (3.0, 4.0), 0.5, 0.0);
    let b = agent2(1.5, 0.0, -1.0, 0.0, (0.0, 0.0), 0.5, 2.0);
    let d = orca2(&a, &[view2(&a, &b)], &Obstacles::empty(), &p, &mut s);
    assert_eq!(d.velocity, V2::zeros());
    let free = agent2(0.0, 0.0, 1.0, 0.0, (3.0, 4.0), 0.5, 2.0);
    let d = orca2(&free, &[], &Obstacles::empty(), &p, &mut s);
    assert!((d.velocity - V2::new(1.2, 1.6)).norm() < 1e-12);
    assert_eq!((d.threats, d.region_empty), (0, false));
}

#[test]
fn wall_ahead_limits_approach_speed() {
    // A segment y = 5; agent (r = 1) at the origin heading up. The cut-off
    // line of horizon τ_obst = 2 allows v_y ≤ (5 − 1)/2 = 2.
    let wall = Obstacles::new(&[vec![[-100.0, 5.0], [100.0, 5.0]]]).unwrap();
    let a = agent2(0.0, 0.0, 0.0, 1.0, (0.0, 3.0), 1.0, 5.0);
    let mut s = OrcaScratch::new();
    let d = orca2(&a, &[], &wall, &params(2.0, 0.25), &mut s);
    assert!(
        (d.velocity - V2::new(0.0, 2.0)).norm() < 1e-12,
        "{}",
        d.velocity
    );
    assert_eq!(d.threats, 1);
}

#[test]
fn obstacle_is_never_entered() {
    // An agent aimed at a square's corner region steps past it; with a
    // concave L-shape as well. The centre never comes closer than r.
    let l_shape = vec![
        [4.0, -3.0],
        [8.0, -3.0],
        [8.0, -2.0],
        [5.0, -2.0],
        [5.0, 2.0],
        [4.0, 2.0],
    ];
    let polys = vec![
        vec![[4.0, 2.5], [6.0, 2.5], [6.0, 4.5], [4.0, 4.5]],
        l_shape,
    ];
    let obs = Obstacles::new(&polys).unwrap();
    let dist_to_polys = |p: V2| {
        let mut best = f64::INFINITY;
        for poly in &polys {
            for i in 0..poly.len() {
                let a = V2::new(poly[i][0], poly[i][1]);
                let j = (i + 1) % poly.len();
                let b = V2::new(poly[j][0], poly[j][1]);
                let t = ((p - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
                best = best.min((p - (a + t * (b - a))).norm());
            }
        }
        best
    };
    let mut s = OrcaScratch::new();
    let p = params(5.0, 0.1);
    for start_y in [-4.0, -2.5, -1.0, 0.0, 1.3, 2.25, 3.0, 4.4, 6.0] {
        let goal = V2::new(12.0, start_y * 0.5);
        let mut a = agent2(0.0, start_y, 0.0, 0.0, (0.0, 0.0), 0.4, 1.5);
        let mut closest = f64::INFINITY;
        for _ in 0..400 {
            let to_goal = goal - a.position;
            a.pref_velocity = if to_goal.norm() > 1.0 {
                to_goal.normalize()
            } else {
                to_goal
            };
            let d = orca2(&a, &[], &obs, &p, &mut s);
            a.velocity = d.velocity;
            a.position += d.velocity * p.dt;
            closest = closest.min(dist_to_polys(a.position));
        }
        assert!(
            closest >= 0.4 - 1e-9,
            "start y {start_y}: came within {closest}"
        );
    }
}

/// Exactly head-on at speeds where the cone's leg (not its cut-off) binds
/// first: both agents pass on their right, in 2D and in 3D, without a
/// deadlock. (Slow exact head-on courses meet the cut-off disc first, whose
/// projection is along the axis: ORCA then brakes symmetrically and stops,
/// as RVO2 does; the no-overlap properties cover those.)
#[test]
fn exact_head_on_passes_on_the_right() {
    let p = params(10.0, 0.25);
    let mut s = OrcaScratch::new();
    let mut a = agent2(0.0, 0.0, 1.0, 0.0, (1.0, 0.0), 0.5, 2.0);
    let mut b = agent2(20.0, 0.0, -1.0, 0.0, (-1.0, 0.0), 0.5, 2.0);
    let mut min_y_a = 0.0f64;
    for _ in 0..200 {
        let da = orca2(&a, &[view2(&a, &b)], &Obstacles::empty(), &p, &mut s);
        let db = orca2(&b, &[view2(&b, &a)], &Obstacles::empty(), &p, &mut s);
        a.velocity = da.velocity;
        b.velocity = db.velocity;
        a.position += da.velocity * p.dt;
        b.position += db.velocity * p.dt;
        min_y_a = min_y_a.min(a.position.y);
        assert!((b.position - a.position).norm() >= 1.0 - 1e-9);
    }
    assert!(a.position.x > b.position.x + 5.0, "2D: did not pass");
    assert!(min_y_a < -0.4, "2D: a should swerve to −y (its right)");

    let mk = |p: V3, v: V3| PointAgent::<3> {
        position: p,
        velocity: v,
        pref_velocity: v,
        radius: 0.5,
        max_speed: 2.0,
    };
    let mut a = mk(V3::zeros(), V3::x());
    let mut b = mk(V3::new(20.0, 0.0, 0.0), -V3::x());
    let mut min_y_a = 0.0f64;
    for _ in 0..200 {
        let da = orca3(&a, &[view3(&a, &b)], &p, &mut s);
        let db = orca3(&b, &[view3(&b, &a)], &p, &mut s);
        a.velocity = da.velocity;
        b.velocity = db.velocity;
        a.position += da.velocity * p.dt;
        b.position += db.velocity * p.dt;
        min_y_a = min_y_a.min(a.position.y);
        assert!((b.position - a.position).norm() >= 1.0 - 1e-9);
        assert_eq!(a.position.z, 0.0);
    }
    assert!(a.position.x > b.position.x + 5.0, "3D: did not pass");
    assert!(min_y_a < -0.4, "3D: a should swerve to −y (its right)");
}

/// RVO2-3D's closed-form cone projection (its `Agent::computeNewVelocity`
/// cone branch), evaluated independently in f64, for comparison.
fn rvo2_3d_cone(rel_pos: V3, rel_vel: V3, r: f64) -> (V3, V3) {
    let dist_sq = rel_pos.norm_squared();
    let a = dist_sq;
    let b = rel_pos.dot(&rel_vel);
    let c = rel_vel.norm_squared() - rel_pos.cross(&rel_vel).norm_squared() / (dist_sq - r * r);
    let t = (b + (b * b - a * c).sqrt()) / a;
    let ww = rel_vel - t * rel_pos;
    let len = ww.norm();
    let normal = ww / len;
    (normal, (r * t - len) * normal)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// Speed limit and finiteness for arbitrary neighbourhoods, including
    /// coincident and overlapping neighbours and zero velocities.
    #[test]
    fn output_is_finite_and_within_speed_limit(
        me in ((-5.0..5.0f64, -5.0..5.0f64), (-3.0..3.0f64, -3.0..3.0f64), (-3.0..3.0f64, -3.0..3.0f64)),
        radius in 0.0..1.0f64,
        max_speed in 0.0..3.0f64,
        zero_vel in any::<bool>(),
        nbs in prop::collection::vec(
            ((-4.0..4.0f64, -4.0..4.0f64), (-3.0..3.0f64, -3.0..3.0f64), 0.0..1.0f64, 0u8..4), 0..12),
        tau in 0.1..20.0f64, dt in 0.01..1.0f64,
        with_obstacles in any::<bool>(),
    ) {
        let ((px, py), (vx, vy), pref) = me;
        let (vx, vy) = if zero_vel { (0.0, 0.0) } else { (vx, vy) };
        let a = agent2(px, py, vx, vy, pref, radius, max_speed);
        let neighbors: Vec<PointNeighbor<2>> = nbs.iter().map(|&((x, y), (u, w), r, kind)| {
            match kind {
                0 => PointNeighbor { rel_position: V2::zeros(), rel_velocity: V2::zeros(), radius: r },
                1 => PointNeighbor { rel_position: V2::zeros(), rel_velocity: V2::new(u, w), radius: r },
                _ => PointNeighbor { rel_position: V2::new(x, y), rel_velocity: V2::new(u, w), radius: r },
            }
        }).collect();
        let obs = if with_obstacles {
            Obstacles::new(&[
                vec![[1.0, 1.0], [3.0, 1.0], [3.0, 2.0], [2.0, 2.0], [2.0, 3.0], [1.0, 3.0]],
                vec![[-3.0, -1.0], [-1.0, -2.0]],
                vec![[-2.0, 2.0], [-1.0, 2.5], [-1.5, 4.0]],
            ]).unwrap()
        } else {
            Obstacles::empty()
        };
        let mut s = OrcaScratch::new();
        let p = OrcaParams { time_horizon: tau, time_horizon_obst: tau, dt };
        let d = orca2(&a, &neighbors, &obs, &p, &mut s);
        prop_assert!(d.velocity.iter().all(|c| c.is_finite()));
        prop_assert!(d.velocity.norm() <= max_speed + 1e-9);
        prop_assert!(d.threats as usize >= neighbors.len());
        prop_assert!(d.threats_skipped <= d.threats);
        if !d.region_empty {
            // Feasible: every constraint built holds.
            for l in &s.lines {
                prop_assert!(l.violation(d.velocity) <= 1e-9);
            }
        } else {
            // Fallback: obstacle constraints are kept whenever they are
            // jointly feasible on their own.
            let n_hard = s.lines.len() - neighbors.len();
            let mut probe = V2::zeros();
            if lp2::solve(&s.lines[..n_hard], max_speed, V2::zeros(), false, &mut probe) == n_hard {
                for l in &s.lines[..n_hard] {
                    prop_assert!(l.violation(d.velocity) <= 1e-7, "hard violated by {}", l.violation(d.velocity));
                }
            }
        }

        // The same in 3D (no obstacles).
        let a3 = PointAgent::<3> {
            position: V3::new(px, py, 0.5),
            velocity: V3::new(vx, vy, -vx),
            pref_velocity: V3::new(pref.0, pref.1, pref.0 - pref.1),
            radius,
            max_speed,
        };
        let n3: Vec<PointNeighbor<3>> = neighbors.iter().map(|n| PointNeighbor {
            rel_position: V3::new(n.rel_position.x, n.rel_position.y, 0.3 * n.rel_position.x),
            rel_velocity: V3::new(n.rel_velocity.x, n.rel_velocity.y, -n.rel_velocity.y),
            radius: n.radius,
        }).collect();
        let d3 = orca3(&a3, &n3, &p, &mut s);
        prop_assert!(d3.velocity.iter().all(|c| c.is_finite()));
        prop_assert!(d3.velocity.norm() <= max_speed + 1e-9);
        if !d3.region_empty {
            for pl in &s.planes {
                prop_assert!(pl.violation(d3.velocity) <= 1e-9);
            }
        }
    }

    /// Two agents on a (near) head-on course, stepped with ORCA, never overlap.
    #[test]
    fn two_agents_never_overlap_2d(
        gap in 3.0..20.0f64, offset in -1.5..1.5f64,
        speed_a in 0.2..2.0f64, speed_b in 0.2..2.0f64,
        ra in 0.2..1.0f64, rb in 0.2..1.0f64,
        tau in 1.0..15.0f64, dt in 0.05..0.5f64,
    ) {
        let mut a = agent2(0.0, 0.0, speed_a, 0.0, (speed_a, 0.0), ra, 2.0);
        let mut b = agent2(gap, offset, -speed_b, 0.0, (-speed_b, 0.0), rb, 2.0);
        let p = params(tau, dt);
        let mut s = OrcaScratch::new();
        let steps = ((2.0 * gap / (speed_a.min(speed_b) * dt)) as usize).min(4000);
        for _ in 0..steps {
            let da = orca2(&a, &[view2(&a, &b)], &Obstacles::empty(), &p, &mut s);
            let db = orca2(&b, &[view2(&b, &a)], &Obstacles::empty(), &p, &mut s);
            let closest = min_distance_over_step(
                b.position - a.position, db.velocity - da.velocity, dt);
            prop_assert!(closest >= (ra + rb) * (1.0 - 1e-9), "overlap: {closest} < {}", ra + rb);
            a.velocity = da.velocity;
            b.velocity = db.velocity;
            a.position += da.velocity * dt;
            b.position += db.velocity * dt;
        }
    }

    /// The same in 3D, with exact head-on courses allowed (the axis case).
    #[test]
    fn two_agents_never_overlap_3d(
        gap in 3.0..20.0f64, off in (-1.5..1.5f64, -1.5..1.5f64), exact in any::<bool>(),
        speed_a in 0.2..2.0f64, speed_b in 0.2..2.0f64,
        ra in 0.2..1.0f64, rb in 0.2..1.0f64,
        tau in 1.0..15.0f64, dt in 0.05..0.5f64,
    ) {
        let off = if exact { (0.0, 0.0) } else { off };
        let mk = |p: V3, v: V3, r: f64| PointAgent::<3> { position: p, velocity: v, pref_velocity: v, radius: r, max_speed: 2.0 };
        let mut a = mk(V3::zeros(), V3::new(speed_a, 0.0, 0.0), ra);
        let mut b = mk(V3::new(gap, off.0, off.1), V3::new(-speed_b, 0.0, 0.0), rb);
        let p = params(tau, dt);
        let mut s = OrcaScratch::new();
        let steps = ((2.0 * gap / (speed_a.min(speed_b) * dt)) as usize).min(4000);
        for _ in 0..steps {
            let da = orca3(&a, &[view3(&a, &b)], &p, &mut s);
            let db = orca3(&b, &[view3(&b, &a)], &p, &mut s);
            let closest = min_distance_over_step(
                b.position - a.position, db.velocity - da.velocity, dt);
            prop_assert!(closest >= (ra + rb) * (1.0 - 1e-9), "overlap: {closest} < {}", ra + rb);
            a.velocity = da.velocity;
            b.velocity = db.velocity;
            a.position += da.velocity * dt;
            b.position += db.velocity * dt;
        }
    }

    /// A 2D problem embedded in the plane z = 0 gives the 2D answer in 3D.
    #[test]
    fn orca3_in_a_plane_equals_orca2(
        vel in (-2.0..2.0f64, -2.0..2.0f64), pref in (-2.0..2.0f64, -2.0..2.0f64),
        nbs in prop::collection::vec(
            ((-6.0..6.0f64, -6.0..6.0f64), (-3.0..3.0f64, -3.0..3.0f64), 0.1..1.0f64), 0..8),
        radius in 0.1..1.0f64, max_speed in 0.5..3.0f64,
        tau in 0.5..15.0f64, dt in 0.05..0.5f64,
    ) {
        let a = agent2(0.0, 0.0, vel.0, vel.1, pref, radius, max_speed);
        let n2: Vec<PointNeighbor<2>> = nbs.iter().map(|&((x, y), (u, w), r)| PointNeighbor {
            rel_position: V2::new(x, y), rel_velocity: V2::new(u, w), radius: r,
        }).collect();
        let a3 = PointAgent::<3> {
            position: V3::zeros(),
            velocity: V3::new(vel.0, vel.1, 0.0),
            pref_velocity: V3::new(pref.0, pref.1, 0.0),
            radius, max_speed,
        };
        let n3: Vec<PointNeighbor<3>> = n2.iter().map(|n| PointNeighbor {
            rel_position: V3::new(n.rel_position.x, n.rel_position.y, 0.0),
            rel_velocity: V3::new(n.rel_velocity.x, n.rel_velocity.y, 0.0),
            radius: n.radius,
        }).collect();
        let p = params(tau, dt);
        let mut s = OrcaScratch::new();
        let d2 = orca2(&a, &n2, &Obstacles::empty(), &p, &mut s);
        let d3 = orca3(&a3, &n3, &p, &mut s);
        prop_assert_eq!(d2.region_empty, d3.region_empty);
        // The constraints coincide (plane normal = line's left normal).
        for (l, pl) in s.lines.iter().zip(&s.planes) {
            let left = V2::new(-l.direction.y, l.direction.x);
            prop_assert!((V3::new(left.x, left.y, 0.0) - pl.normal).norm() < 1e-9);
            prop_assert!((V3::new(l.point.x, l.point.y, 0.0) - pl.point).norm() < 1e-9);
        }
        if !d2.region_empty {
            prop_assert!((V3::new(d2.velocity.x, d2.velocity.y, 0.0) - d3.velocity).norm() < 1e-9,
                "2D {} vs 3D {}", d2.velocity, d3.velocity);
        }
    }

    /// Our cone projection equals RVO2-3D's closed form wherever that form is
    /// well conditioned (relative velocity clearly off the cone's axis).
    #[test]
    fn cone_projection_matches_rvo2_3d_closed_form(
        p in (-6.0..6.0f64, -6.0..6.0f64, -6.0..6.0f64),
        v in (-3.0..3.0f64, -3.0..3.0f64, -3.0..3.0f64),
        r in 0.1..1.5f64, tau in 0.5..15.0f64,
    ) {
        let rel_pos = V3::new(p.0, p.1, p.2);
        let rel_vel = V3::new(v.0, v.1, v.2);
        let dist_sq = rel_pos.norm_squared();
        prop_assume!(dist_sq > (r * 1.01) * (r * 1.01));
        let w = rel_vel - rel_pos / tau;
        let along = w.dot(&rel_pos);
        // Cone branch only.
        prop_assume!(!(along < 0.0 && along * along > r * r * w.norm_squared()));
        let sin_off_axis = rel_pos.cross(&rel_vel).norm() / (rel_pos.norm() * rel_vel.norm());
        prop_assume!(sin_off_axis > 1e-3);
        let me = PointAgent::<3> {
            position: V3::zeros(), velocity: rel_vel, pref_velocity: V3::zeros(),
            radius: r * 0.5, max_speed: 1.0,
        };
        let nb = PointNeighbor::<3> { rel_position: rel_pos, rel_velocity: -rel_vel, radius: r * 0.5 };
        let plane = agent_plane(&me, &nb, 1.0 / tau, 4.0);
        let (normal, u) = rvo2_3d_cone(rel_pos, rel_vel, r);
        prop_assert!((plane.normal - normal).norm() < 1e-6, "{} vs {}", plane.normal, normal);
        prop_assert!((plane.point - (rel_vel + 0.5 * u)).norm() < 1e-6);
    }
}
