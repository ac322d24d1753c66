//! Property tests of IA's interval cell guard (`crates/avoid/src/ia/guard.rs`):
//! agents that each decide from their own boxes (every box holding the truth)
//! and fly the decision under the simulation's turn limit never close a pair
//! below `r_i + r_j + guard_margin`, and never close an already closer pair;
//! every decision is finite and within the speed limit, also for coincident
//! and stopped agents.

use iavoid::agent::{BoxAgent, BoxNeighbor, Vector};
use iavoid::ia::guard::CREEP;
use iavoid::ia::{ia, IaParams, IaScratch};
use iavoid_interval::{IVec, Interval};
use proptest::prelude::*;

const DT: f64 = 0.25;

/// The simulation's actuator (`python/iavoid/agents.py::limit_command`): the
/// heading turns toward the command by at most `max_turn` in yaw (and pitch),
/// the speed is the command's norm capped at `v_max`.
fn fly<const D: usize>(
    heading: &Vector<D>,
    cmd: &Vector<D>,
    max_turn: f64,
    vmax: f64,
) -> Vector<D> {
    let speed = cmd.norm().min(vmax);
    if speed == 0.0 {
        return Vector::<D>::zeros();
    }
    let angles = |h: &Vector<D>| {
        let yaw = h[1].atan2(h[0]);
        let pitch = if D == 3 {
            h[2].atan2(h[0].hypot(h[1]))
        } else {
            0.0
        };
        (yaw, pitch)
    };
    let wrap = |a: f64| {
        (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
    };
    let (yaw, pitch) = angles(heading);
    let (wy, wp) = angles(cmd);
    let new_yaw = if D == 3 && cmd[0] == 0.0 && cmd[1] == 0.0 {
        yaw
    } else {
        wrap(yaw + wrap(wy - yaw).clamp(-max_turn, max_turn))
    };
    let new_pitch = pitch + (wp - pitch).clamp(-max_turn, max_turn);
    let mut v = Vector::<D>::zeros();
    v[0] = new_pitch.cos() * new_yaw.cos() * speed;
    v[1] = new_pitch.cos() * new_yaw.sin() * speed;
    if D == 3 {
        v[2] = new_pitch.sin() * speed;
    }
    v
}

/// A box holding `x`: `x − lo·w .. x + hi·w` per component.
fn around<const D: usize>(x: &Vector<D>, lo: &[f64; D], hi: &[f64; D]) -> IVec<D> {
    IVec::<D>::from_fn(|k, _| Interval::new(x[k] - lo[k], x[k] + hi[k]).unwrap())
}

fn unit<const D: usize>(a: &[f64; D]) -> Vector<D> {
    let v = Vector::<D>::from_fn(|k, _| a[k]);
    let n = v.norm();
    if n > 1e-9 {
        v / n
    } else {
        let mut e = Vector::<D>::zeros();
        e[0] = 1.0;
        e
    }
}

/// Box widths below / above the true relative position, then velocity.
type Widths<const D: usize> = ([f64; D], [f64; D], [f64; D], [f64; D]);

#[derive(Clone, Debug)]
struct World<const D: usize> {
    pos: Vec<[f64; D]>,
    vel: Vec<[f64; D]>,
    pref: Vec<[f64; D]>,
    heading: Vec<[f64; D]>,
    /// Per ordered pair: box widths below / above the true relative state.
    widths: Vec<Widths<D>>,
    turn_rate: f64,
}

fn world<const D: usize>(n: usize, spread: f64) -> impl Strategy<Value = World<D>> {
    let vec = move |c: f64| prop::array::uniform::<_, D>(-c..c);
    let w = || prop::array::uniform::<_, D>(0.0..1.5f64);
    (
        prop::collection::vec(vec(spread), n),
        prop::collection::vec(vec(2.5), n),
        prop::collection::vec(vec(2.5), n),
        prop::collection::vec(vec(1.0), n),
        prop::collection::vec((w(), w(), w(), w()), n * n),
        prop_oneof![Just(f64::INFINITY), 0.05..1.0f64],
    )
        .prop_map(|(pos, vel, pref, heading, widths, turn_rate)| World {
            pos,
            vel,
            pref,
            heading,
            widths,
            turn_rate,
        })
}

/// Every agent decides from its own boxes of the others, then all fly.
/// Returns the separations before and after, per pair.
fn step<const D: usize>(w: &World<D>, params: &IaParams) -> Vec<(f64, f64, f64)> {
    let n = w.pos.len();
    let v = |a: &[f64; D]| Vector::<D>::from_fn(|k, _| a[k]);
    let radius = 0.5;
    let vmax = 4.0;
    let params = IaParams {
        turn_rate: w.turn_rate,
        dt: DT,
        ..params.clone()
    };
    let mut moved = Vec::with_capacity(n);
    let mut scratch = IaScratch::default();
    for i in 0..n {
        let heading = unit(&w.heading[i]);
        let vel = v(&w.vel[i]);
        let neighbors: Vec<BoxNeighbor<D>> = (0..n)
            .filter(|&j| j != i)
            .map(|j| {
                let (pl, ph, vl, vh) = &w.widths[i * n + j];
                BoxNeighbor {
                    rel_position: around(&(v(&w.pos[j]) - v(&w.pos[i])), pl, ph),
                    rel_velocity: around(&(v(&w.vel[j]) - vel), vl, vh),
                    radius: Interval::new(0.45, 0.55).unwrap(),
                }
            })
            .collect();
        let agent = BoxAgent {
            velocity: around(&vel, &[0.5; D], &[0.5; D]),
            pref_velocity: v(&w.pref[i]),
            radius,
            max_speed: vmax,
            heading: w.turn_rate.is_finite().then_some(heading),
        };
        let d = ia(&agent, &neighbors, &params, &mut scratch);
        assert!(d.velocity.iter().all(|x| x.is_finite()), "{d:?}");
        assert!(d.velocity.norm() <= vmax, "{d:?}");
        let max_turn = (w.turn_rate * DT).min(std::f64::consts::PI);
        let flown = if w.turn_rate.is_finite() {
            fly(&heading, &d.velocity, max_turn, vmax)
        } else {
            d.velocity
        };
        moved.push(v(&w.pos[i]) + flown * DT);
    }
    let mut out = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            let before = (v(&w.pos[j]) - v(&w.pos[i])).norm();
            let after = (moved[j] - moved[i]).norm();
            // Both radii are at most 0.55 m in the boxes; the truth is 0.5 m.
            out.push((before, after, 2.0 * radius + params.guard_margin));
        }
    }
    out
}

/// The slack for rounding and for the creep a stopped agent turns at.
const SLACK: f64 = 1e-9 + 2.0 * CREEP * DT;

fn check<const D: usize>(w: &World<D>) -> Result<(), TestCaseError> {
    for (before, after, reach) in step(w, &IaParams::default()) {
        prop_assert!(
            after >= before.min(reach) - SLACK,
            "pair closed from {before} to {after} (reach {reach})"
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn guarded_pairs_never_close_below_the_reach_2d(w in world::<2>(2, 4.0)) {
        check(&w)?;
    }

    #[test]
    fn guarded_crowds_never_close_below_the_reach_2d(w in world::<2>(6, 5.0)) {
        check(&w)?;
    }

    #[test]
    fn guarded_crowds_never_close_below_the_reach_3d(w in world::<3>(5, 4.0)) {
        check(&w)?;
    }
}

/// The thesis's IA (no guard) does close pairs: the property above is the
/// guard's, not the worlds'.
#[test]
fn without_the_guard_pairs_do_close() {
    let w = World::<2> {
        pos: vec![[0.0, 0.0], [1.3, 0.0]],
        vel: vec![[2.0, 0.0], [-2.0, 0.0]],
        pref: vec![[2.0, 0.0], [-2.0, 0.0]],
        heading: vec![[1.0, 0.0], [-1.0, 0.0]],
        widths: vec![([0.2; 2], [0.2; 2], [0.2; 2], [0.2; 2]); 4],
        turn_rate: 0.25,
    };
    let closed = step(&w, &IaParams::thesis())
        .into_iter()
        .any(|(before, after, reach)| after < before.min(reach));
    assert!(closed);
    let held = step(&w, &IaParams::default())
        .into_iter()
        .all(|(before, after, reach)| after >= before.min(reach) - SLACK);
    assert!(held);
}

/// Coincident agents, zero velocities, boxes around the origin: finite,
/// within the limit, never NaN.
#[test]
fn coincident_and_stopped_agents_get_finite_commands() {
    let zero = Interval::new(-0.3, 0.3).unwrap();
    for heading in [None, Some(Vector::<3>::new(0.0, 0.0, 1.0))] {
        let agent = BoxAgent::<3> {
            velocity: IVec::<3>::repeat(zero),
            pref_velocity: Vector::<3>::new(2.0, 0.0, 0.0),
            radius: 0.5,
            max_speed: 4.0,
            heading,
        };
        let nb = BoxNeighbor::<3> {
            rel_position: IVec::<3>::repeat(zero),
            rel_velocity: IVec::<3>::repeat(zero),
            radius: Interval::point(0.5),
        };
        let params = IaParams {
            turn_rate: 0.25,
            ..IaParams::default()
        };
        let d = ia(&agent, &[nb, nb], &params, &mut IaScratch::default());
        assert!(d.velocity.iter().all(|x| x.is_finite()));
        assert!(d.velocity.norm() <= 4.0);
    }
}
