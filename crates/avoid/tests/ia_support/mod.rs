//! A minimal stepping loop for the IA / VS scenario tests: single integrators
//! (`p += v·dt`), every agent decides from exact (zero-width) boxes of the true
//! state, agents at their waypoint stop and are no longer anyone's neighbour
//! (the thesis's agents go idle: docs/reproduction.md, "Idle agents").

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
    /// Distinct pairs that ever came closer than `r_i + r_j − ι`.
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
        let n = self.neighbors.iter().map(BoxNeighbor::midpoint).collect();
        (self.agent.midpoint(), n)
    }
}

/// A seeded stream of standard normal numbers (SplitMix64 + Box–Muller):
/// deterministic test noise.
pub struct Gauss(u64);

impl Gauss {
    pub fn new(seed: u64) -> Gauss {
        Gauss(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03)
    }
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (((z ^ (z >> 31)) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    pub fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
    fn vector<const D: usize>(&mut self, sigma: f64) -> Vector<D> {
        Vector::<D>::from_fn(|_, _| sigma * self.normal())
    }
}

/// A simplified representative sensing model (thesis Tables 6.1 / 7.2):
/// each measurement is the truth plus Gaussian noise, boxed at ±3σ. The
/// neighbour radius box follows from the range box (`[r] = r·[d]/d`).
#[derive(Clone, Copy, Debug)]
pub struct Noise {
    /// Relative position (range) σ (m).
    pub sigma_r: f64,
    /// Velocity σ (m/s), own and relative.
    pub sigma_v: f64,
    /// Initial position perturbation σ (m), the Monte-Carlo symmetry breaker.
    pub sigma_p: f64,
    /// Seed of the run.
    pub seed: u64,
}

/// Loop options beyond the scenario.
#[derive(Clone, Copy, Debug, Default)]
pub struct Loop {
    /// Sensing noise (`None`: ideal, exact zero-width boxes).
    pub noise: Option<Noise>,
    /// Heading-rate limit (rad/s): the commanded direction is turned from the
    /// current one by at most `rate·dt` (the thesis's 0.25, its code's 0.5).
    pub turn_rate: Option<f64>,
}

fn noisy_box<const D: usize>(x: Vector<D>, g: &mut Gauss, sigma: f64) -> iavoid_interval::IVec<D> {
    let m = x + g.vector::<D>(sigma);
    iavoid_interval::IVec::<D>::from_fn(|k, _| Interval::around(m[k], 3.0 * sigma).unwrap())
}

/// Turn `want` so that its direction is within `max_angle` of `current`'s.
fn limit_turn<const D: usize>(current: Vector<D>, want: Vector<D>, max_angle: f64) -> Vector<D> {
    let (nc, nw) = (current.norm(), want.norm());
    if nc == 0.0 || nw == 0.0 {
        return want;
    }
    let (u, w) = (current / nc, want / nw);
    let cos = u.dot(&w).clamp(-1.0, 1.0);
    if cos.acos() <= max_angle {
        return want;
    }
    let perp = w - u * cos;
    let perp = if perp.norm() > 1e-12 {
        perp / perp.norm()
    } else {
        // Straight back: turn toward the left of the current heading.
        let mut l = Vector::<D>::zeros();
        l[0] = -u[1];
        l[1] = u[0];
        l / l.norm().max(1e-300)
    };
    (u * max_angle.cos() + perp * max_angle.sin()) * nw
}

/// Run `scenario` for at most `max_steps` steps with `decide`, ideal sensing.
pub fn run<const D: usize>(
    scenario: &Scenario<D>,
    max_steps: usize,
    decide: impl FnMut(&View<D>) -> Decision<D>,
) -> Outcome {
    run_with(scenario, max_steps, Loop::default(), decide)
}

/// Run `scenario` with the loop options `opts`.
pub fn run_with<const D: usize>(
    scenario: &Scenario<D>,
    max_steps: usize,
    opts: Loop,
    mut decide: impl FnMut(&View<D>) -> Decision<D>,
) -> Outcome {
    let n = scenario.positions.len();
    let dt = scenario.dt;
    let wp = scenario.waypoints();
    let mut gauss = opts.noise.map(|z| Gauss::new(z.seed));
    let mut pos = scenario.positions.clone();
    if let (Some(g), Some(z)) = (gauss.as_mut(), opts.noise) {
        for p in &mut pos {
            *p += g.vector::<D>(z.sigma_p);
        }
    }
    let mut vel = scenario.velocities.clone();
    let mut done = vec![false; n];
    let mut collided = vec![false; n * n];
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
            let view = match (gauss.as_mut(), opts.noise) {
                (Some(g), Some(z)) => View {
                    agent: BoxAgent {
                        velocity: noisy_box(vel[i], g, z.sigma_v),
                        pref_velocity: pref,
                        radius: RADIUS,
                        max_speed: MAX_SPEED,
                        heading: None,
                    },
                    neighbors: near
                        .iter()
                        .map(|&(d, j)| {
                            let spread = (3.0 * z.sigma_r / d).min(1.0);
                            BoxNeighbor {
                                rel_position: noisy_box(pos[j] - pos[i], g, z.sigma_r),
                                rel_velocity: noisy_box(vel[j] - vel[i], g, z.sigma_v),
                                radius: Interval::new(
                                    RADIUS * (1.0 - spread),
                                    RADIUS * (1.0 + spread),
                                )
                                .unwrap(),
                            }
                        })
                        .collect(),
                },
                _ => View {
                    agent: BoxAgent {
                        velocity: from_point(&vel[i]),
                        pref_velocity: pref,
                        radius: RADIUS,
                        max_speed: MAX_SPEED,
                        heading: None,
                    },
                    neighbors: near
                        .iter()
                        .map(|&(_, j)| BoxNeighbor {
                            rel_position: from_point(&(pos[j] - pos[i])),
                            rel_velocity: from_point(&(vel[j] - vel[i])),
                            radius: Interval::point(RADIUS),
                        })
                        .collect(),
                },
            };
            let decision = decide(&view);
            assert!(
                decision.velocity.iter().all(|x| x.is_finite()),
                "{}: non-finite command {:?}",
                scenario.name,
                decision.velocity
            );
            assert!(decision.velocity.norm() <= MAX_SPEED + 1e-9);
            next[i] = match opts.turn_rate {
                Some(rate) => limit_turn(vel[i], decision.velocity, rate * dt),
                None => decision.velocity,
            };
        }
        vel = next;
        for i in 0..n {
            pos[i] += vel[i] * dt;
        }
        for i in 0..n {
            for j in i + 1..n {
                let s = (pos[i] - pos[j]).norm();
                out.min_separation = out.min_separation.min(s);
                if s < 2.0 * RADIUS - IOTA && !collided[i * n + j] {
                    collided[i * n + j] = true;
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
