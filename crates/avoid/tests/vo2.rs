//! VO / RVO / HRVO in 2D: invariants against an independent reference
//! geometry (trigonometric edges, a linear solve for the HRVO apex), brute-force
//! optimality, permutation invariance, hand-checked cases and a head-on
//! stepping loop.

use iavoid::agent::{Decision, PointAgent, PointNeighbor, Vector};
use iavoid::params::{ParamValue, Params};
use iavoid::vo::{vo2, ConeKind, Fallback, VoParams, VoScratch};
use nalgebra::Matrix2;
use proptest::prelude::*;

type V2 = Vector<2>;

/// Test-side tolerance for "outside": ten times the solver's.
const OUTSIDE: f64 = 1e-8;

fn cross(a: &V2, b: &V2) -> f64 {
    a.x * b.y - a.y * b.x
}

fn unit_at(angle: f64) -> V2 {
    V2::new(angle.cos(), angle.sin())
}

/// A reference cone built from angles (not the solver's sin/cos rotation).
#[derive(Debug)]
enum RefCone {
    Wedge { apex: V2, right: V2, left: V2 },
    HalfPlane { apex: V2, normal: V2 },
}

impl RefCone {
    /// > 0 inside (distance to the nearer edge line), ≤ 0 outside.
    fn depth(&self, v: &V2) -> f64 {
        match self {
            RefCone::Wedge { apex, right, left } => {
                let u = v - apex;
                cross(right, &u).min(cross(&u, left))
            }
            RefCone::HalfPlane { apex, normal } => normal.dot(&(v - apex)),
        }
    }
    fn apex(&self) -> V2 {
        match self {
            RefCone::Wedge { apex, .. } | RefCone::HalfPlane { apex, .. } => *apex,
        }
    }
    fn penetrated_by(&self, v: &V2) -> bool {
        self.depth(v) > OUTSIDE * (1.0 + (v - self.apex()).norm())
    }
    fn clearly_outside(&self, v: &V2) -> bool {
        self.depth(v) < -1e-7 * (1.0 + (v - self.apex()).norm())
    }
}

/// Where lines a1 + s·e1 and a2 + t·e2 cross (a 2×2 solve).
fn crossing(a1: V2, e1: V2, a2: V2, e2: V2) -> V2 {
    let m = Matrix2::new(e1.x, -e2.x, e1.y, -e2.y);
    let st = m.try_inverse().expect("edges not parallel") * (a2 - a1);
    a1 + e1 * st.x
}

fn reference(agent: &PointAgent<2>, nb: &PointNeighbor<2>, kind: ConeKind, dt: f64) -> RefCone {
    let v_i = agent.velocity;
    let v_j = v_i + nb.rel_velocity;
    let p = nb.rel_position;
    let r = agent.radius + nb.radius;
    let d = p.norm();
    let (base, share) = match kind {
        ConeKind::Vo => (v_j, 1.0),
        _ => ((v_i + v_j) / 2.0, 0.5),
    };
    if d <= r {
        let normal = p / d;
        return RefCone::HalfPlane {
            apex: base - normal * (share * (r - d) / dt),
            normal,
        };
    }
    let phi = p.y.atan2(p.x);
    let theta = (r / d).asin();
    let right = unit_at(phi - theta);
    let left = unit_at(phi + theta);
    let apex = match kind {
        ConeKind::Hrvo if (2.0 * theta).sin() >= 1e-9 => {
            let rvo = (v_i + v_j) / 2.0;
            if cross(&p, &(v_i - v_j)) > 0.0 {
                crossing(v_j, right, rvo, left)
            } else {
                crossing(v_j, left, rvo, right)
            }
        }
        _ => base,
    };
    RefCone::Wedge { apex, right, left }
}

fn agent(v: V2, pref: V2, radius: f64, max_speed: f64) -> PointAgent<2> {
    PointAgent {
        position: V2::zeros(),
        velocity: v,
        pref_velocity: pref,
        radius,
        max_speed,
    }
}

fn neighbor(p: V2, rel_v: V2, radius: f64) -> PointNeighbor<2> {
    PointNeighbor {
        rel_position: p,
        rel_velocity: rel_v,
        radius,
    }
}

fn params(kind: ConeKind) -> VoParams {
    VoParams {
        kind,
        ..VoParams::default()
    }
}

fn solve(a: &PointAgent<2>, nbs: &[PointNeighbor<2>], kind: ConeKind) -> Decision<2> {
    vo2(a, nbs, &params(kind), &mut VoScratch::default())
}

fn v2() -> impl Strategy<Value = V2> {
    (-3.0..3.0f64, -3.0..3.0f64).prop_map(|(x, y)| V2::new(x, y))
}

fn kind() -> impl Strategy<Value = ConeKind> {
    prop_oneof![
        Just(ConeKind::Vo),
        Just(ConeKind::Rvo),
        Just(ConeKind::Hrvo)
    ]
}

/// A neighbourhood of 1–6 neighbours around an agent; some overlap it.
fn scene() -> impl Strategy<Value = (PointAgent<2>, Vec<PointNeighbor<2>>)> {
    let nb = (
        (-8.0..8.0f64, -8.0..8.0f64),
        (-4.0..4.0f64, -4.0..4.0f64),
        0.2..1.0f64,
    )
        .prop_filter("not coincident", |((x, y), _, _)| x.hypot(*y) > 1e-3)
        .prop_map(|((x, y), (vx, vy), r)| neighbor(V2::new(x, y), V2::new(vx, vy), r));
    (
        v2(),
        v2(),
        0.2..1.0f64,
        0.5..4.0f64,
        prop::collection::vec(nb, 1..=6),
    )
        .prop_map(|(v, pref, r, vmax, nbs)| (agent(v, pref, r, vmax), nbs))
}

/// A polar grid over the speed disc.
fn disc_samples(max_speed: f64) -> impl Iterator<Item = V2> {
    (0..=40).flat_map(move |i| {
        let rho = max_speed * i as f64 / 40.0;
        (0..144).map(move |k| unit_at(k as f64 * std::f64::consts::TAU / 144.0) * rho)
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn output_is_finite_fast_enough_and_outside_every_cone(
        (a, nbs) in scene(), k in kind()
    ) {
        let d = solve(&a, &nbs, k);
        prop_assert!(d.velocity.iter().all(|x| x.is_finite()));
        prop_assert!(d.velocity.norm() <= a.max_speed + 1e-9);
        let cones: Vec<RefCone> = nbs.iter().map(|n| reference(&a, n, k, 0.25)).collect();
        if d.region_empty {
            prop_assert!(d.threats_skipped >= 1);
        } else {
            prop_assert_eq!(d.threats_skipped, 0);
            for c in &cones {
                prop_assert!(!c.penetrated_by(&d.velocity), "{:?} inside {:?}", d, c);
            }
        }
        if d.threats == 0 {
            let s = a.pref_velocity.norm();
            let wanted = if s > a.max_speed { a.pref_velocity * (a.max_speed / s) } else { a.pref_velocity };
            prop_assert!((d.velocity - wanted).norm() <= 1e-12 * (1.0 + s));
        }
    }

    /// 2D clear path is exact: no free velocity of a dense grid is closer to
    /// the preferred velocity, and an empty region has no free grid point.
    #[test]
    fn no_free_velocity_is_closer_than_the_output((a, nbs) in scene(), k in kind()) {
        let d = solve(&a, &nbs, k);
        let cones: Vec<RefCone> = nbs.iter().map(|n| reference(&a, n, k, 0.25)).collect();
        let ours = (d.velocity - a.pref_velocity).norm();
        for s in disc_samples(a.max_speed) {
            if cones.iter().all(|c| c.clearly_outside(&s)) {
                prop_assert!(!d.region_empty, "region empty but {:?} is free", s);
                prop_assert!(ours <= (s - a.pref_velocity).norm() + 1e-9,
                    "{:?} is free and closer than {:?}", s, d.velocity);
            }
        }
    }

    #[test]
    fn neighbour_order_does_not_matter((a, nbs) in scene(), k in kind(), turn in 0usize..6) {
        let d = solve(&a, &nbs, k);
        let mut reversed = nbs.clone();
        reversed.reverse();
        let mut rotated = nbs.clone();
        let n = rotated.len();
        rotated.rotate_left(turn % n);
        prop_assert_eq!(d, solve(&a, &reversed, k));
        prop_assert_eq!(d, solve(&a, &rotated, k));
    }

    /// A warm scratch gives the same answer as a fresh one.
    #[test]
    fn scratch_reuse_does_not_change_the_output(
        (a, nbs) in scene(), (b, other) in scene(), k in kind()
    ) {
        let mut scratch = VoScratch::default();
        let p = params(k);
        let _ = vo2(&b, &other, &p, &mut scratch);
        prop_assert_eq!(vo2(&a, &nbs, &p, &mut scratch), solve(&a, &nbs, k));
    }

    /// Two agents on a (nearly) head-on course, both running HRVO, stepped
    /// two-phase with p += v·dt: they never overlap.
    #[test]
    fn hrvo_head_on_pair_never_overlaps(
        lateral in -0.4..0.4f64,
        speed_a in 1.0..2.0f64,
        speed_b in 1.0..2.0f64,
        heading in 0.0..std::f64::consts::TAU,
    ) {
        let (min_gap, arrived) = head_on(ConeKind::Hrvo, lateral, speed_a, speed_b, heading);
        prop_assert!(min_gap >= -1e-9, "overlap by {}", -min_gap);
        prop_assert!(arrived);
    }
}

/// Steps two agents 0.5 m in radius, 20 m apart, each toward the other's
/// start (offset sideways by `lateral`); returns the smallest gap
/// (distance − 1 m) and whether both got within 0.1 m of their goals.
fn head_on(kind: ConeKind, lateral: f64, speed_a: f64, speed_b: f64, heading: f64) -> (f64, bool) {
    let dt = 0.25;
    let axis = unit_at(heading);
    let side = V2::new(-axis.y, axis.x) * lateral;
    let mut pos = [-axis * 10.0, axis * 10.0 + side];
    let goals = [pos[1], pos[0]];
    let speeds = [speed_a, speed_b];
    let mut vel = [V2::zeros(), V2::zeros()];
    let p = VoParams {
        kind,
        dt,
        ..VoParams::default()
    };
    let mut scratch = VoScratch::default();
    let mut min_gap = f64::INFINITY;
    for _ in 0..400 {
        let mut next = vel;
        for i in 0..2 {
            let j = 1 - i;
            let to_goal = goals[i] - pos[i];
            let dist = to_goal.norm();
            let pref = if dist > speeds[i] * dt {
                to_goal * (speeds[i] / dist)
            } else {
                to_goal / dt
            };
            let a = PointAgent {
                position: pos[i],
                velocity: vel[i],
                pref_velocity: pref,
                radius: 0.5,
                max_speed: 2.0,
            };
            let nb = neighbor(pos[j] - pos[i], vel[j] - vel[i], 0.5);
            next[i] = vo2(&a, &[nb], &p, &mut scratch).velocity;
        }
        vel = next;
        for i in 0..2 {
            pos[i] += vel[i] * dt;
        }
        min_gap = min_gap.min((pos[1] - pos[0]).norm() - 1.0);
    }
    let arrived = (0..2).all(|i| (pos[i] - goals[i]).norm() < 0.1);
    (min_gap, arrived)
}

#[test]
fn exactly_symmetric_head_on_pairs_pass_under_hrvo_and_rvo() {
    let (gap, arrived) = head_on(ConeKind::Hrvo, 0.0, 2.0, 2.0, 0.0);
    assert!(gap >= -1e-9 && arrived, "HRVO gap {gap}");
    let (gap, arrived) = head_on(ConeKind::Rvo, 0.0, 2.0, 2.0, 0.0);
    assert!(gap >= -1e-9 && arrived, "RVO gap {gap}");
}

/// Head-on, agent at the origin moving (2,0), neighbour 4 m ahead moving
/// (−2,0), R = 1, so θ = asin(1/4), cos²θ = 15/16.
fn head_on_case() -> (PointAgent<2>, PointNeighbor<2>) {
    let a = agent(V2::new(2.0, 0.0), V2::new(2.0, 0.0), 0.5, 4.0);
    (a, neighbor(V2::new(4.0, 0.0), V2::new(-4.0, 0.0), 0.5))
}

#[test]
fn vo_head_on_by_hand() {
    // Apex v_j = (−2,0); pref − apex = (4,0). Its projection on the right edge
    // (cosθ, −sinθ) is at t = 4cosθ: (−2 + 4cos²θ, −4 cosθ sinθ) =
    // (1.75, −√15/4), at distance 4 sinθ = 1 from pref; the left edge gives
    // the mirror point at the same distance, and the tie goes to the right of
    // pref (negative y).
    let (a, j) = head_on_case();
    let d = solve(&a, &[j], ConeKind::Vo);
    assert!(
        (d.velocity - V2::new(1.75, -15f64.sqrt() / 4.0)).norm() < 1e-12,
        "{d:?}"
    );
    assert!((d.velocity.norm() - 2.0).abs() < 1e-12);
    assert_eq!(
        (d.threats, d.threats_skipped, d.region_empty),
        (1, 0, false)
    );
}

#[test]
fn rvo_head_on_by_hand() {
    // Apex (v_i + v_j)/2 = 0; projection of (2,0) on (cosθ, −sinθ):
    // (2cos²θ, −2 cosθ sinθ) = (1.875, −√15/8): half the VO's deviation.
    let (a, j) = head_on_case();
    let d = solve(&a, &[j], ConeKind::Rvo);
    assert!(
        (d.velocity - V2::new(1.875, -15f64.sqrt() / 8.0)).norm() < 1e-12,
        "{d:?}"
    );
}

#[test]
fn hrvo_head_on_by_hand() {
    // v_i − v_j = (4,0) lies on the centre line (det 0): the second branch,
    // VO left edge ∩ RVO right edge. w = (2,0), s = det(e_r, w)/sin2θ = 1/cosθ,
    // apex = v_j + e_l/cosθ = (−1, tanθ), which lies on the RVO right edge
    // y = −x·tanθ. The right edge is the RVO's, so the answer is the RVO's
    // (1.875, −√15/8) (distance 0.5), not the VO-left-edge point (distance 1):
    // the agent passes on the right, and so does its mirror image.
    let (a, j) = head_on_case();
    let d = solve(&a, &[j], ConeKind::Hrvo);
    assert!(
        (d.velocity - V2::new(1.875, -15f64.sqrt() / 8.0)).norm() < 1e-12,
        "{d:?}"
    );
    // Nudge v_i left of the centre line: the RVO edge is now the left one,
    // so the agent passes on the left.
    // (v_j stays (−2,0).)
    let mut left = a;
    left.velocity = V2::new(2.0, 0.01);
    let j_left = neighbor(j.rel_position, V2::new(-4.0, -0.01), 0.5);
    let d = solve(&left, &[j_left], ConeKind::Hrvo);
    assert!(d.velocity.y > 0.0, "{d:?}");
}

#[test]
fn overlapping_pair_by_hand() {
    // Neighbour still, 0.6 m away on +x, R = 1, dt = 0.25: the overlap 0.4 m
    // must go in one step, 1.6 m/s. VO: forbidden v·x̂ > −1.6, so the nearest
    // allowed velocity to pref (1,0) is (−1.6, 0); RVO takes half: (−0.8, 0).
    let a = agent(V2::zeros(), V2::new(1.0, 0.0), 0.5, 2.0);
    let j = neighbor(V2::new(0.6, 0.0), V2::zeros(), 0.5);
    let d = solve(&a, &[j], ConeKind::Vo);
    assert!((d.velocity - V2::new(-1.6, 0.0)).norm() < 1e-12, "{d:?}");
    assert!(!d.region_empty);
    for k in [ConeKind::Rvo, ConeKind::Hrvo] {
        let d = solve(&a, &[j], k);
        assert!((d.velocity - V2::new(-0.8, 0.0)).norm() < 1e-12, "{d:?}");
    }
}

#[test]
fn boxed_in_agent_takes_the_least_penetration() {
    // Four still neighbours overlapping on ±x, ±y at 0.6 m (R = 1): each
    // forbids v·n̂ > −1.6, jointly impossible at any speed ≤ 1. The deepest
    // penetration max(±v.x, ±v.y) + 1.6 is least (1.6) only at v = 0.
    let a = agent(V2::zeros(), V2::new(1.0, 0.0), 0.5, 1.0);
    let nbs: Vec<_> = [(0.6, 0.0), (-0.6, 0.0), (0.0, 0.6), (0.0, -0.6)]
        .iter()
        .map(|&(x, y)| neighbor(V2::new(x, y), V2::zeros(), 0.5))
        .collect();
    let d = solve(&a, &nbs, ConeKind::Vo);
    assert_eq!(d.velocity, V2::zeros());
    assert_eq!((d.threats, d.threats_skipped, d.region_empty), (4, 4, true));
    let stop = VoParams {
        fallback: Fallback::Stop,
        ..VoParams::default()
    };
    let d = vo2(&a, &nbs, &stop, &mut VoScratch::default());
    assert_eq!((d.velocity, d.region_empty), (V2::zeros(), true));
}

#[test]
fn coincident_still_agents_escape_against_their_relative_heading() {
    // Same position, v_i = (1,0), v_j = 0: the axis is v_i − v_j = +x and the
    // half-plane apex is 0 − (1 − 0)/0.25·x̂ = (−4,0): v.x ≤ −4 is out of reach
    // at speed 2, so the fallback takes the least penetrating (−2, 0).
    let a = agent(V2::new(1.0, 0.0), V2::new(1.0, 0.0), 0.5, 2.0);
    let j = neighbor(V2::zeros(), V2::new(-1.0, 0.0), 0.5);
    let d = solve(&a, &[j], ConeKind::Vo);
    assert!((d.velocity - V2::new(-2.0, 0.0)).norm() < 1e-12, "{d:?}");
    assert!(d.region_empty);
}

#[test]
fn degenerate_inputs_give_finite_output() {
    let zero = V2::zeros();
    for k in [ConeKind::Vo, ConeKind::Rvo, ConeKind::Hrvo] {
        for (v, pref, vmax) in [
            (zero, zero, 0.0),
            (zero, zero, 2.0),
            (zero, V2::new(1.0, 1.0), 0.0),
        ] {
            let a = agent(v, pref, 0.5, vmax);
            let nbs = [
                neighbor(zero, zero, 0.5),
                neighbor(zero, zero, 0.0),
                neighbor(V2::new(1.0, 0.0), zero, 0.5),
                neighbor(V2::new(1.0 + 1e-15, 0.0), zero, 0.5),
                neighbor(V2::new(1e-300, 0.0), zero, 0.5),
            ];
            let d = solve(&a, &nbs, k);
            assert!(d.velocity.iter().all(|x| x.is_finite()), "{k:?} {d:?}");
            assert!(d.velocity.norm() <= vmax + 1e-9);
        }
    }
    // Non-finite neighbour fields are ignored; a NaN preferred velocity is zero.
    let a = agent(zero, V2::new(f64::NAN, 0.0), 0.5, 1.0);
    let bad = neighbor(V2::new(f64::INFINITY, 0.0), zero, 0.5);
    let d = solve(&a, &[bad], ConeKind::Vo);
    assert_eq!(d, Decision::free(zero));
}

#[test]
fn params_are_named_and_validated() {
    let mut p = VoParams::default();
    for name in VoParams::names() {
        assert!(p.set(name, &ParamValue::Bool(true)).is_err(), "{name}");
    }
    p.set("kind", &ParamValue::Str("rvo".into())).unwrap();
    p.set("dt", &ParamValue::Float(0.1)).unwrap();
    p.set("fallback", &ParamValue::Str("least_penetration".into()))
        .unwrap();
    assert_eq!(
        (p.kind, p.dt, p.fallback),
        (ConeKind::Rvo, 0.1, Fallback::LeastPenetration)
    );
    assert!(p.set("kind", &ParamValue::Str("orca".into())).is_err());
    assert!(p.set("dt", &ParamValue::Float(-1.0)).is_err());
    assert!(p
        .set("fallback", &ParamValue::Str("random".into()))
        .is_err());
    let e = p.set("horizon", &ParamValue::Float(1.0)).unwrap_err();
    assert_eq!(e.name, "horizon");
}
