//! VO / RVO in 3D: invariants against an independent reference geometry
//! (angles from atan2), brute-force comparison, permutation invariance,
//! hand-checked cases, agreement with 2D on planar scenes and a head-on
//! stepping loop.

use iavoid::agent::{Decision, PointAgent, PointNeighbor, Vector};
use iavoid::vo::{vo2, vo3, ConeKind, Fallback, VoParams, VoScratch};
use proptest::prelude::*;
use proptest::strategy::ValueTree;

type V3 = Vector<3>;
type V2 = Vector<2>;

/// Test-side tolerance for "outside": ten times the solver's.
const OUTSIDE: f64 = 1e-8;

/// A reference cone: apex, the neighbour's relative position and R, or the
/// half-space of an overlapping pair.
#[derive(Debug)]
struct RefCone {
    apex: V3,
    axis: V3,
    theta: f64,
    half_space: bool,
}

impl RefCone {
    /// ‖u‖·sin(θ − φ) with φ the angle of u = v − apex from the axis: the
    /// distance to the surface inside, < 0 outside (for θ ≤ π/2).
    fn depth(&self, v: &V3) -> f64 {
        let u = v - self.apex;
        if self.half_space {
            return self.axis.dot(&u);
        }
        let phi = self.axis.cross(&u).norm().atan2(self.axis.dot(&u));
        u.norm() * (self.theta - phi).sin()
    }
    fn penetrated_by(&self, v: &V3) -> bool {
        self.depth(v) > OUTSIDE * (1.0 + (v - self.apex).norm())
    }
    fn clearly_outside(&self, v: &V3) -> bool {
        self.depth(v) < -1e-7 * (1.0 + (v - self.apex).norm())
    }
}

fn reference(a: &PointAgent<3>, nb: &PointNeighbor<3>, kind: ConeKind, dt: f64) -> RefCone {
    let v_j = a.velocity + nb.rel_velocity;
    let (apex, share) = match kind {
        ConeKind::Vo => (v_j, 1.0),
        _ => ((a.velocity + v_j) / 2.0, 0.5),
    };
    let r = a.radius + nb.radius;
    let d = nb.rel_position.norm();
    let axis = nb.rel_position / d;
    if d <= r {
        RefCone {
            apex: apex - axis * (share * (r - d) / dt),
            axis,
            theta: std::f64::consts::FRAC_PI_2,
            half_space: true,
        }
    } else {
        RefCone {
            apex,
            axis,
            theta: (r / d).asin(),
            half_space: false,
        }
    }
}

fn agent(v: V3, pref: V3, radius: f64, max_speed: f64) -> PointAgent<3> {
    PointAgent {
        position: V3::zeros(),
        velocity: v,
        pref_velocity: pref,
        radius,
        max_speed,
    }
}

fn neighbor(p: V3, rel_v: V3, radius: f64) -> PointNeighbor<3> {
    PointNeighbor {
        rel_position: p,
        rel_velocity: rel_v,
        radius,
    }
}

fn solve(a: &PointAgent<3>, nbs: &[PointNeighbor<3>], kind: ConeKind) -> Decision<3> {
    let p = VoParams {
        kind,
        ..VoParams::default()
    };
    vo3(a, nbs, &p, &mut VoScratch::default())
}

fn v3(s: f64) -> impl Strategy<Value = V3> {
    (-s..s, -s..s, -s..s).prop_map(|(x, y, z)| V3::new(x, y, z))
}

fn kind() -> impl Strategy<Value = ConeKind> {
    prop_oneof![Just(ConeKind::Vo), Just(ConeKind::Rvo)]
}

fn scene() -> impl Strategy<Value = (PointAgent<3>, Vec<PointNeighbor<3>>)> {
    let nb = (v3(8.0), v3(4.0), 0.2..1.0f64)
        .prop_filter("not coincident", |(p, _, _)| p.norm() > 1e-3)
        .prop_map(|(p, v, r)| neighbor(p, v, r));
    (
        v3(3.0),
        v3(3.0),
        0.2..1.0f64,
        0.5..4.0f64,
        prop::collection::vec(nb, 1..=6),
    )
        .prop_map(|(v, pref, r, vmax, nbs)| (agent(v, pref, r, vmax), nbs))
}

/// Directions on a Fibonacci sphere × radii: a dense sample of the ball.
fn ball_samples(max_speed: f64) -> impl Iterator<Item = V3> {
    const DIRS: usize = 500;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..=12).flat_map(move |i| {
        let rho = max_speed * i as f64 / 12.0;
        (0..DIRS).map(move |k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / DIRS as f64;
            let s = (1.0 - z * z).sqrt();
            let a = golden * k as f64;
            V3::new(s * a.cos(), s * a.sin(), z) * rho
        })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn output_is_finite_fast_enough_and_outside_every_cone((a, nbs) in scene(), k in kind()) {
        let d = solve(&a, &nbs, k);
        prop_assert!(d.velocity.iter().all(|x| x.is_finite()));
        prop_assert!(d.velocity.norm() <= a.max_speed + 1e-9);
        if d.region_empty {
            prop_assert!(d.threats_skipped >= 1);
        } else {
            prop_assert_eq!(d.threats_skipped, 0);
            for n in &nbs {
                let c = reference(&a, n, k, 0.25);
                prop_assert!(!c.penetrated_by(&d.velocity), "{:?} inside {:?}", d, c);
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

    #[test]
    fn scratch_reuse_does_not_change_the_output((a, nbs) in scene(), (b, other) in scene()) {
        let mut scratch = VoScratch::default();
        let p = VoParams::default();
        let _ = vo3(&b, &other, &p, &mut scratch);
        prop_assert_eq!(vo3(&a, &nbs, &p, &mut scratch), solve(&a, &nbs, ConeKind::Vo));
    }

    /// HRVO has no 3D form; it runs as RVO.
    #[test]
    fn hrvo_runs_as_rvo_in_3d((a, nbs) in scene()) {
        prop_assert_eq!(solve(&a, &nbs, ConeKind::Hrvo), solve(&a, &nbs, ConeKind::Rvo));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// One neighbour: the answer is exact, the nearest free velocity (no free
    /// sample of the ball is closer to the preferred velocity).
    #[test]
    fn one_neighbour_is_exact((a, nbs) in scene(), k in kind()) {
        let nbs = &nbs[..1];
        let d = solve(&a, nbs, k);
        let c = reference(&a, &nbs[0], k, 0.25);
        let ours = (d.velocity - a.pref_velocity).norm();
        for s in ball_samples(a.max_speed) {
            if c.clearly_outside(&s) {
                prop_assert!(!d.region_empty);
                prop_assert!(ours <= (s - a.pref_velocity).norm() + 1e-9, "{:?} closer than {:?}", s, d);
            }
        }
    }

    /// A planar scene with one neighbour: the 2D answer is feasible in 3D, so
    /// the 3D answer is at least as close to the preferred velocity. It can be
    /// closer even when the 2D answer is strictly inside the disc: in 2D the
    /// cone may cut the disc in two, in 3D the agent can go over the cone.
    #[test]
    fn planar_single_neighbour_does_at_least_as_well_as_2d(
        (a, nbs) in scene(), k in kind()
    ) {
        let flat = |v: &V3| V3::new(v.x, v.y, 0.0);
        let a3 = agent(flat(&a.velocity), flat(&a.pref_velocity), a.radius, a.max_speed);
        let n3 = neighbor(flat(&nbs[0].rel_position), flat(&nbs[0].rel_velocity), nbs[0].radius);
        prop_assume!(n3.rel_position.norm() > 1e-3);
        let d3 = solve(&a3, &[n3], k);
        let to2 = |v: &V3| V2::new(v.x, v.y);
        let a2 = PointAgent::<2> { position: V2::zeros(), velocity: to2(&a3.velocity),
            pref_velocity: to2(&a3.pref_velocity), radius: a.radius, max_speed: a.max_speed };
        let n2 = PointNeighbor::<2> { rel_position: to2(&n3.rel_position),
            rel_velocity: to2(&n3.rel_velocity), radius: n3.radius };
        let p = VoParams { kind: k, ..VoParams::default() };
        let d2 = vo2(&a2, &[n2], &p, &mut VoScratch::default());
        let dist3 = (d3.velocity - a3.pref_velocity).norm();
        let dist2 = (d2.velocity - a2.pref_velocity).norm();
        if !d2.region_empty {
            prop_assert!(!d3.region_empty);
            prop_assert!(dist3 <= dist2 + 1e-9, "3D {:?} vs 2D {:?}", d3, d2);
        }
    }
}

/// How close the 3D candidate set gets to the best free sample, over many
/// random scenes (printed; run with --nocapture). Asserts only that a scene
/// whose ball has free samples is rarely declared empty.
#[test]
fn quality_against_brute_force() {
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let strategy = (scene(), kind());
    let (mut scenes, mut missed, mut worse, mut worst_excess) = (0, 0, 0, 0.0f64);
    let mut big = 0;
    for _ in 0..200 {
        let ((a, nbs), k) = strategy.new_tree(&mut runner).unwrap().current();
        let d = solve(&a, &nbs, k);
        let cones: Vec<_> = nbs.iter().map(|n| reference(&a, n, k, 0.25)).collect();
        let best = ball_samples(a.max_speed)
            .filter(|s| cones.iter().all(|c| c.clearly_outside(s)))
            .map(|s| (s - a.pref_velocity).norm())
            .fold(f64::INFINITY, f64::min);
        if best.is_finite() {
            scenes += 1;
            if d.region_empty {
                missed += 1;
            } else {
                let excess = (d.velocity - a.pref_velocity).norm() - best;
                if excess > 1e-9 {
                    if std::env::var("VO3_DEBUG").is_ok() {
                        println!("SCENE {a:?}\n{nbs:?}\n{k:?}\nours {d:?} best {best}");
                        let bs = ball_samples(a.max_speed)
                            .filter(|s| cones.iter().all(|c| c.clearly_outside(s)))
                            .min_by(|x, y| {
                                (x - a.pref_velocity)
                                    .norm()
                                    .total_cmp(&(y - a.pref_velocity).norm())
                            });
                        println!("best sample {bs:?}");
                        for c in &cones {
                            println!("cone {c:?} depth(ours) {}", c.depth(&d.velocity));
                        }
                    }
                    worse += 1;
                    worst_excess = worst_excess.max(excess / a.max_speed);
                    if excess > 0.01 * a.max_speed {
                        big += 1;
                    }
                }
            }
        }
    }
    if std::env::var("VO3_DEBUG").is_ok() {
        return;
    }
    println!(
        "3D quality: {scenes} scenes with a free sample; declared empty: {missed}; \
         a sample closer than ours: {worse}, by > 1% of max_speed: {big} \
         (worst excess {worst_excess:.4} × max_speed)"
    );
    assert!(missed * 50 <= scenes, "{missed} of {scenes} missed");
    assert!(big * 50 <= scenes, "{big} of {scenes} more than 1% off");
}

#[test]
fn vo_and_rvo_head_on_by_hand() {
    // The 2D head-on case in the xz-plane with an offset in z: neighbour at
    // (4, 0, 0.5), hovering (v_j = 0), agent at (2,0,0) preferred. VO: apex 0,
    // axis p̂ = (4, 0, 0.5)/√16.25, sinθ = 1/√16.25. pref − apex = (2,0,0) is
    // in the xz meridian plane, so the nearest surface point is on the lower
    // generator of that plane; its distance is the depth ‖u‖ sin(θ − φ) with
    // φ = atan(0.125): 2·sin(asin(1/√16.25) − atan(0.125)).
    let a = agent(V3::new(2.0, 0.0, 0.0), V3::new(2.0, 0.0, 0.0), 0.5, 4.0);
    let j = neighbor(V3::new(4.0, 0.0, 0.5), V3::new(-2.0, 0.0, 0.0), 0.5);
    let d = solve(&a, &[j], ConeKind::Vo);
    let expected = 2.0 * ((1.0 / 16.25f64.sqrt()).asin() - 0.125f64.atan()).sin();
    assert!(
        ((d.velocity - a.pref_velocity).norm() - expected).abs() < 1e-12,
        "{d:?}"
    );
    assert!(d.velocity.z < 0.0 && d.velocity.y.abs() < 1e-12);
    // RVO: apex (v_i + v_j)/2 = (1,0,0), u = (1,0,0): half the distance.
    let d = solve(&a, &[j], ConeKind::Rvo);
    assert!(
        ((d.velocity - a.pref_velocity).norm() - expected / 2.0).abs() < 1e-12,
        "{d:?}"
    );
}

#[test]
fn boxed_in_agent_stops_or_least_penetrates() {
    // Six still neighbours overlapping at ±0.6 on each axis: no velocity of
    // speed ≤ 1 gets out of all six half-spaces; v = 0 is the least deep.
    let a = agent(V3::zeros(), V3::new(1.0, 0.0, 0.0), 0.5, 1.0);
    let mut nbs = Vec::new();
    for i in 0..3 {
        for s in [0.6, -0.6] {
            let mut p = V3::zeros();
            p[i] = s;
            nbs.push(neighbor(p, V3::zeros(), 0.5));
        }
    }
    let d = solve(&a, &nbs, ConeKind::Vo);
    assert_eq!(d.velocity, V3::zeros());
    assert_eq!((d.threats, d.threats_skipped, d.region_empty), (6, 6, true));
    let stop = VoParams {
        fallback: Fallback::Stop,
        ..VoParams::default()
    };
    assert!(vo3(&a, &nbs, &stop, &mut VoScratch::default()).region_empty);
}

#[test]
fn degenerate_inputs_give_finite_output() {
    let zero = V3::zeros();
    for (pref, vmax) in [
        (zero, 0.0),
        (zero, 2.0),
        (V3::new(1.0, 1.0, 1.0), 0.0),
        (V3::new(0.0, 0.0, 1.0), 2.0),
    ] {
        let a = agent(zero, pref, 0.5, vmax);
        let nbs = [
            neighbor(zero, zero, 0.5),
            neighbor(V3::new(0.0, 0.0, 1.0), zero, 0.5),
            neighbor(V3::new(0.0, 0.0, 2.0), zero, 0.5),
            neighbor(V3::new(1e-300, 0.0, 0.0), zero, 0.0),
        ];
        for k in [ConeKind::Vo, ConeKind::Rvo, ConeKind::Hrvo] {
            let d = solve(&a, &nbs, k);
            assert!(d.velocity.iter().all(|x| x.is_finite()), "{d:?}");
            assert!(d.velocity.norm() <= vmax + 1e-9);
        }
    }
}

/// Two agents head-on in 3D (offset by `offset`), both running `kind`, stepped
/// two-phase; returns the smallest gap and whether both arrived.
fn head_on(kind: ConeKind, offset: V3, speed_a: f64, speed_b: f64) -> (f64, bool) {
    let dt = 0.25;
    let mut pos = [V3::new(-10.0, 0.0, 0.0), V3::new(10.0, 0.0, 0.0) + offset];
    let goals = [pos[1], pos[0]];
    let speeds = [speed_a, speed_b];
    let mut vel = [V3::zeros(); 2];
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
            next[i] = vo3(
                &a,
                &[neighbor(pos[j] - pos[i], vel[j] - vel[i], 0.5)],
                &p,
                &mut scratch,
            )
            .velocity;
        }
        vel = next;
        for i in 0..2 {
            pos[i] += vel[i] * dt;
        }
        min_gap = min_gap.min((pos[1] - pos[0]).norm() - 1.0);
    }
    (min_gap, (0..2).all(|i| (pos[i] - goals[i]).norm() < 0.1))
}

#[test]
fn symmetric_head_on_pair_passes_under_rvo_3d() {
    let (gap, arrived) = head_on(ConeKind::Rvo, V3::zeros(), 2.0, 2.0);
    assert!(gap >= -1e-9 && arrived, "gap {gap}");
}

proptest! {
    /// VO in 3D (each agent avoids fully). Not RVO: with unequal preferred
    /// speeds the reciprocity assumption fails and RVO pairs overlap by ~5 cm,
    /// in 2D as well — a property of RVO, not of the 3D code.
    #[test]
    fn vo_3d_head_on_pair_never_overlaps(offset in v3(0.4), sa in 1.0..2.0f64, sb in 1.0..2.0f64) {
        let (gap, arrived) = head_on(ConeKind::Vo, offset, sa, sb);
        prop_assert!(gap >= -1e-9, "overlap by {}", -gap);
        prop_assert!(arrived);
    }
}
