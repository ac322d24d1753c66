//! ORCA benches (seeded inputs): one agent's decision with 1/3/9 neighbours
//! in 2D and 3D (and 2D among obstacles), and full world steps of RVO2's
//! Circle benchmark (neighbour search + ORCA) at 250, 10 000 and 100 000
//! agents through `iavoid::batch::avoid_world`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use iavoid::agent::{PointAgent, PointNeighbor, Vector};
use iavoid::batch::{avoid_world, Dims, WorldBatch};
use iavoid::method::{Method, Solver};
use iavoid::orca::{orca2, orca3, Obstacles, OrcaParams, OrcaScratch};
use iavoid_benches::{
    circle, pref_velocities, SplitMix, DT, MAX_NEIGHBORS, MAX_SPEED, NEIGHBOR_DIST, RADIUS,
};
use std::hint::black_box;
use std::time::Duration;

/// A uniform random vector in the cube [-half, half]^D.
fn vector<const D: usize>(g: &mut SplitMix, half: f64) -> Vector<D> {
    Vector::<D>::from_fn(|_, _| g.range(-half, half))
}

/// A pool of agent neighbourhoods like a dense crowd: neighbours within
/// 6 m, radius 0.5, speeds up to 2 m/s, preferred velocity of speed 1.5.
struct Case<const D: usize> {
    agent: PointAgent<D>,
    neighbors: Vec<PointNeighbor<D>>,
}

fn cases<const D: usize>(k: usize, count: usize, seed: u64) -> Vec<Case<D>> {
    let mut g = SplitMix(seed);
    (0..count)
        .map(|_| {
            let pref = vector::<D>(&mut g, 1.0);
            let agent = PointAgent {
                position: vector::<D>(&mut g, 5.0),
                velocity: vector::<D>(&mut g, 1.4),
                pref_velocity: pref.normalize() * 1.5,
                radius: 0.5,
                max_speed: 2.0,
            };
            let mut neighbors: Vec<PointNeighbor<D>> = (0..k)
                .map(|_| PointNeighbor {
                    rel_position: vector::<D>(&mut g, 6.0),
                    rel_velocity: vector::<D>(&mut g, 2.8),
                    radius: 0.5,
                })
                .collect();
            // Nearest first, as the neighbour search delivers them.
            neighbors.sort_by(|a, b| {
                a.rel_position
                    .norm_squared()
                    .total_cmp(&b.rel_position.norm_squared())
            });
            Case { agent, neighbors }
        })
        .collect()
}

fn per_agent(c: &mut Criterion) {
    let params = OrcaParams::default();
    let obstacles = Obstacles::new(&[
        vec![[1.0, 1.0], [3.0, 1.0], [3.0, 3.0], [1.0, 3.0]],
        vec![[-4.0, 1.0], [-2.0, 1.0], [-2.0, 3.0], [-4.0, 3.0]],
        vec![[-4.0, -4.0], [-2.0, -4.0], [-2.0, -2.0], [-4.0, -2.0]],
        vec![[1.0, -4.0], [3.0, -4.0], [3.0, -2.0], [1.0, -2.0]],
    ])
    .expect("valid obstacles");
    let mut group = c.benchmark_group("orca_per_agent");
    group.throughput(Throughput::Elements(1));
    for k in [1usize, 3, 9] {
        let pool2 = cases::<2>(k, 1024, 0x5eed_0002 + k as u64);
        let pool3 = cases::<3>(k, 1024, 0x5eed_0003 + k as u64);
        let mut scratch = OrcaScratch::new();
        let mut i = 0usize;
        group.bench_with_input(BenchmarkId::new("orca2", k), &k, |b, _| {
            b.iter(|| {
                i = (i + 1) & 1023;
                let case = &pool2[i];
                black_box(orca2(
                    black_box(&case.agent),
                    black_box(&case.neighbors),
                    &Obstacles::empty(),
                    &params,
                    &mut scratch,
                ))
            })
        });
        group.bench_with_input(BenchmarkId::new("orca2_obstacles", k), &k, |b, _| {
            b.iter(|| {
                i = (i + 1) & 1023;
                let case = &pool2[i];
                black_box(orca2(
                    black_box(&case.agent),
                    black_box(&case.neighbors),
                    &obstacles,
                    &params,
                    &mut scratch,
                ))
            })
        });
        group.bench_with_input(BenchmarkId::new("orca3", k), &k, |b, _| {
            b.iter(|| {
                i = (i + 1) & 1023;
                let case = &pool3[i];
                black_box(orca3(
                    black_box(&case.agent),
                    black_box(&case.neighbors),
                    &params,
                    &mut scratch,
                ))
            })
        });
    }
    group.finish();
}

/// RVO2's Circle: `n` agents on a ring of radius 200·sqrt(n/250), goals
/// antipodal, preferred velocity towards the goal (unit length beyond 1 m).
struct Circle {
    n: usize,
    positions: Vec<f64>,
    velocities: Vec<f64>,
    goals: Vec<f64>,
    pref: Vec<f64>,
    radius: Vec<f64>,
    max_speed: Vec<f64>,
}

impl Circle {
    fn new(n: usize) -> Self {
        let (positions, goals) = circle(n);
        Circle {
            n,
            pref: pref_velocities(&positions, &goals),
            positions,
            velocities: vec![0.0; 2 * n],
            goals,
            radius: vec![RADIUS; n],
            max_speed: vec![MAX_SPEED; n],
        }
    }

    fn world(&self) -> WorldBatch<'_> {
        WorldBatch {
            dims: Dims {
                worlds: 1,
                agents: self.n,
                slots: 0,
                dim: 2,
            },
            positions: &self.positions,
            velocities: &self.velocities,
            pref_velocities: &self.pref,
            radius: &self.radius,
            max_speed: &self.max_speed,
            neighbor_dist: NEIGHBOR_DIST,
            max_neighbors: MAX_NEIGHBORS,
        }
    }

    fn step(&mut self, solver: &Solver) {
        let out = avoid_world(solver, &self.world(), &Obstacles::empty()).expect("valid world");
        self.velocities = out.velocity;
        for (p, v) in self.positions.iter_mut().zip(&self.velocities) {
            *p += v * DT;
        }
        self.pref = pref_velocities(&self.positions, &self.goals);
    }
}

fn circle_steps(c: &mut Criterion) {
    let solver = Solver::new(Method::Orca, &[]).expect("default ORCA parameters");
    let mut group = c.benchmark_group("orca_circle_step");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));
    for n in [250usize, 10_000, 100_000] {
        let mut circle = Circle::new(n);
        // Start from a crowded moment for the small ring (agents meet near
        // the centre after ~100 s); large rings are stepped a little so
        // every agent moves and has neighbours.
        let warm = if n == 250 { 360 } else { 20 };
        for _ in 0..warm {
            circle.step(&solver);
        }
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| black_box(avoid_world(&solver, &circle.world(), &Obstacles::empty())))
        });
    }
    group.finish();
}

criterion_group!(benches, per_agent, circle_steps);
criterion_main!(benches);
