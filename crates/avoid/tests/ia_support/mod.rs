//! A minimal stepping loop for the IA / VS scenario tests: single integrators
//! (`p += v·dt`), every agent decides from exact (zero-width) boxes of the true
//! state, agents at their waypoint stop and are no longer anyone's neighbour
//! (the thesis's agents go idle: DESIGN.md §3, pitfall 2).

#![allow(dead_code)]

use iavoid::agent::{BoxAgent, BoxNeighbor, Decision, PointAgent, PointNeighbor, Vector};
use iavoid_interval::{from_point, Interval};

/// Thesis Table 6.1 / 7.2 values.
pub const RADIUS: f64 = 0.5;
pub const PREF_SPEED: f64 = 2.0;
pub const MAX_SPEED: f64 = 4.0;
pub const NEIGHBOR_DIST: f64 = 15.0;
pub const MAX_NEIGHBORS: usize = 10;
/// Collision / waypoint tolerance ι.
pub const IOTA: f64 = 1e-3;

/// Initial positions and velocities (thesis tables); waypoints are antipodal
/// on a ring twice the start radius (Table 6.1: agents on 10 m, waypoints on
/// 20 m).
#[derive(Clone, Debug)]
pub struct Scenario<const D: usize> {
    pub name: &'static str,
    pub positions: Vec<Vector<D>>,
    pub velocities: Vec<Vector<D>>,
    pub dt: f64,
}

impl<const D: usize> Scenario<D> {
    pub fn waypoints(&self) -> Vec<Vector<D>> {
        self.positions.iter().map(|p| -2.0 * p).collect()
    }
}

fn v2(x: f64, y: f64) -> Vector<2> {
    Vector::<2>::new(x, y)
}
fn v3(x: f64, y: f64, z: f64) -> Vector<3> {
    Vector::<3>::new(x, y, z)
}

/// Table 6.3 (its "−20.0" is a typo for −2.0).
pub fn direct_2d() -> Scenario<2> {
    Scenario {
        name: "2D direct (T6.3)",
        positions: vec![v2(-10.0, 0.0), v2(10.0, 0.0)],
        velocities: vec![v2(2.0, 0.0), v2(-2.0, 0.0)],
        dt: 0.25,
    }
}

/// Table 6.5.
pub fn four_2d() -> Scenario<2> {
    Scenario {
        name: "2D four-agent (T6.5)",
        positions: vec![v2(-10.0, 0.0), v2(0.0, 10.0), v2(10.0, 0.0), v2(0.0, -10.0)],
        velocities: vec![v2(2.0, 0.0), v2(0.0, -2.0), v2(-2.0, 0.0), v2(0.0, 2.0)],
        dt: 0.25,
    }
}

/// Table 7.3.
pub fn overlapping_3d() -> Scenario<3> {
    Scenario {
        name: "3D overlapping (T7.3)",
        positions: vec![v3(-10.0, 0.0, 0.0), v3(-7.07, 7.07, 0.0)],
        velocities: vec![v3(2.0, 0.0, 0.0), v3(1.41, -1.41, 0.0)],
        dt: 0.2,
    }
}

/// Table 7.4.
pub fn direct_3d() -> Scenario<3> {
    Scenario {
        name: "3D direct (T7.4)",
        positions: vec![v3(-10.0, 0.0, 0.0), v3(10.0, 0.0, 0.0)],
        velocities: vec![v3(2.0, 0.0, 0.0), v3(-2.0, 0.0, 0.0)],
        dt: 0.2,
    }
}

/// Table 7.5.
pub fn concentric_3d() -> Scenario<3> {
    Scenario {
        name: "3D concentric (T7.5)",
        positions: vec![v3(-10.0, 0.0, 0.0), v3(5.0, 8.66, 0.0), v3(5.0, -8.66, 0.0)],
        velocities: vec![v3(2.0, 0.0, 0.0), v3(-1.0, -1.73, 0.0), v3(-1.0, 1.73, 0.0)],
        dt: 0.2,
    }
}

/// What a run produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// Pair-steps with `‖Δp‖ < r_i + r_j − ι`.
    pub collisions: usize,
    /// Smallest centre-to-centre distance seen.
    pub min_separation: f64,
    /// Agents that reached their waypoint.
    pub reached: usize,
    /// Agents in the run.
    pub agents: usize,
    /// Steps run.
    pub steps: usize,
}

/// One agent's view, handed to the method under test.
pub struct View<const D: usize> {
    pub agent: BoxAgent<D>,
    pub neighbors: Vec<BoxNeighbor<D>>,
}

impl<const D: usize> View<D> {
    /// The point form (box midpoints: exact here).
    pub fn points(&self) -> (PointAgent<D>, Vec<PointNeighbor<D>>) {
        let a = PointAgent {
            position: Vector::<D>::zeros(),
            velocity: iavoid_interval::mid(&self.agent.velocity),
            pref_velocity: self.agent.pref_velocity,
            radius: self.agent.radius,
            max_speed: self.agent.max_speed,
        };
        let n = self
            .neighbors
            .iter()
            .map(|b| PointNeighbor {
                rel_position: iavoid_interval::mid(&b.rel_position),
                rel_velocity: iavoid_interval::mid(&b.rel_velocity),
                radius: b.radius.mid(),
            })
            .collect();
        (a, n)
    }
}

/// Run `scenario` for at most `max_steps` steps with `decide`.
pub fn run<const D: usize>(
    scenario: &Scenario<D>,
    max_steps: usize,
    mut decide: impl FnMut(&View<D>) -> Decision<D>,
) -> Outcome {
    let n = scenario.positions.len();
    let dt = scenario.dt;
    let wp = scenario.waypoints();
    let mut pos = scenario.positions.clone();
    let mut vel = scenario.velocities.clone();
    let mut done = vec![false; n];
    let mut out = Outcome {
        collisions: 0,
        min_separation: f64::INFINITY,
        reached: 0,
        agents: n,
        steps: 0,
    };
    for step in 0..max_steps {
        if done.iter().all(|d| *d) {
            break;
        }
        out.steps = step + 1;
        // Two-phase: every decision from the same state.
        let mut next = vel.clone();
        for i in 0..n {
            if done[i] {
                next[i] = Vector::<D>::zeros();
                continue;
            }
            let to_wp = wp[i] - pos[i];
            let d = to_wp.norm();
            let pref = to_wp * (PREF_SPEED.min(d / dt) / d);
            let mut near: Vec<(f64, usize)> = (0..n)
                .filter(|&j| j != i && !done[j])
                .map(|j| ((pos[j] - pos[i]).norm(), j))
                .filter(|(dist, _)| *dist < NEIGHBOR_DIST)
                .collect();
            near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            near.truncate(MAX_NEIGHBORS);
            let view = View {
                agent: BoxAgent {
                    velocity: from_point(&vel[i]),
                    pref_velocity: pref,
                    radius: RADIUS,
                    max_speed: MAX_SPEED,
                },
                neighbors: near
                    .iter()
                    .map(|&(_, j)| BoxNeighbor {
                        rel_position: from_point(&(pos[j] - pos[i])),
                        rel_velocity: from_point(&(vel[j] - vel[i])),
                        radius: Interval::point(RADIUS),
                    })
                    .collect(),
            };
            let decision = decide(&view);
            assert!(
                decision.velocity.iter().all(|x| x.is_finite()),
                "{}: non-finite command {:?}",
                scenario.name,
                decision.velocity
            );
            assert!(decision.velocity.norm() <= MAX_SPEED + 1e-9);
            next[i] = decision.velocity;
        }
        vel = next;
        for i in 0..n {
            pos[i] += vel[i] * dt;
        }
        for i in 0..n {
            for j in i + 1..n {
                let s = (pos[i] - pos[j]).norm();
                out.min_separation = out.min_separation.min(s);
                if s < 2.0 * RADIUS - IOTA {
                    out.collisions += 1;
                }
            }
            if !done[i] && (wp[i] - pos[i]).norm() < RADIUS - IOTA {
                done[i] = true;
                out.reached += 1;
            }
        }
    }
    out
}
