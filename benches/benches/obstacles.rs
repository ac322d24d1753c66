//! Static-obstacle benches (issue 17's speed target: the per-agent decision
//! cost with 4 nearby obstacle edges at most 2× the cost without), each
//! method, through `iavoid::batch::avoid_observations` (one call decides
//! `WORLDS` worlds of one agent with `NEIGHBORS` neighbours, 2-8 m away and
//! closing, seeded): in 2D without obstacles and with four walls 2-4 m around
//! the agent (four facing edges), in 3D without and with four boxes at the
//! same places. Compare `obstacles/<dim>/<method>/none` with `.../four`;
//! run with `RAYON_NUM_THREADS=1` for one thread's cost.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use iavoid::batch::{avoid_observations, Dims, ObservationBatch};
use iavoid::method::{Method, Solver};
use iavoid::orca::{Bodies, ConvexBody, Obstacles};
use iavoid_benches::SplitMix;
use std::hint::black_box;
use std::time::Duration;

const WORLDS: usize = 256;
const NEIGHBORS: usize = 10;

/// One world per deciding agent, flat buffers as `ObservationBatch` reads
/// them (points as degenerate boxes).
struct Inputs {
    dim: usize,
    velocity: Vec<f64>,
    pref_velocity: Vec<f64>,
    rel_position: Vec<f64>,
    rel_velocity: Vec<f64>,
    neighbor_radius: Vec<f64>,
    mask: Vec<bool>,
    position: Vec<f64>,
    radius: Vec<f64>,
    max_speed: Vec<f64>,
}

fn inputs(dim: usize, seed: u64) -> Inputs {
    let mut g = SplitMix(seed);
    let mut i = Inputs {
        dim,
        velocity: Vec::new(),
        pref_velocity: Vec::new(),
        rel_position: Vec::new(),
        rel_velocity: Vec::new(),
        neighbor_radius: Vec::new(),
        mask: vec![true; WORLDS * NEIGHBORS],
        position: vec![0.0; WORLDS * dim],
        radius: vec![0.5; WORLDS],
        max_speed: vec![2.0; WORLDS],
    };
    for _ in 0..WORLDS {
        for k in 0..dim {
            let v = if k == 0 { 1.0 } else { 0.0 };
            i.velocity.extend([v, v]);
            i.pref_velocity.push(v);
        }
        for _ in 0..NEIGHBORS {
            let dir: Vec<f64> = (0..dim).map(|_| g.range(-1.0, 1.0)).collect();
            let n = dir.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-9);
            let d = g.range(2.0, 8.0);
            for x in &dir {
                let p = x / n * d;
                let v = -p / 4.0 + g.range(-0.3, 0.3);
                i.rel_position.extend([p, p]);
                i.rel_velocity.extend([v, v]);
            }
            i.neighbor_radius.extend([0.5, 0.5]);
        }
    }
    i
}

impl Inputs {
    fn batch(&self) -> ObservationBatch<'_> {
        ObservationBatch {
            dims: Dims {
                worlds: WORLDS,
                agents: 1,
                slots: NEIGHBORS,
                dim: self.dim,
            },
            velocity: &self.velocity,
            pref_velocity: &self.pref_velocity,
            rel_position: &self.rel_position,
            rel_velocity: &self.rel_velocity,
            neighbor_radius: &self.neighbor_radius,
            mask: &self.mask,
            position: Some(&self.position),
            heading: None,
            radius: &self.radius,
            max_speed: &self.max_speed,
        }
    }
}

/// Four walls 2-4 m around the origin, each one facing edge.
fn walls() -> Obstacles {
    Obstacles::new(&[
        vec![[2.0, -1.5], [2.0, 1.5]],
        vec![[-2.5, 1.0], [-2.5, -1.0]],
        vec![[-1.0, 3.0], [1.0, 3.0]],
        vec![[1.5, -4.0], [-1.5, -4.0]],
    ])
    .unwrap()
}

/// Four 0.4 m thick boxes at the walls' places.
fn boxes() -> Obstacles {
    let b = |lo, hi| ConvexBody::aabb(lo, hi).unwrap();
    Obstacles::from_bodies(Bodies::new(vec![
        b([2.0, -1.5, -1.0], [2.4, 1.5, 1.0]),
        b([-2.9, -1.0, -1.0], [-2.5, 1.0, 1.0]),
        b([-1.0, 3.0, -1.0], [1.0, 3.4, 1.0]),
        b([-1.5, -4.4, -1.0], [1.5, -4.0, 1.0]),
    ]))
}

fn per_agent(c: &mut Criterion) {
    let mut group = c.benchmark_group("obstacles");
    group.throughput(Throughput::Elements(WORLDS as u64));
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(2));
    for (dim, methods, four) in [
        (
            2,
            &[
                Method::Orca,
                Method::Vo,
                Method::Rvo,
                Method::Hrvo,
                Method::Vs,
                Method::Ia,
            ][..],
            walls(),
        ),
        (
            3,
            &[Method::Orca, Method::Vo, Method::Vs, Method::Ia][..],
            boxes(),
        ),
    ] {
        let data = inputs(dim, 17 + dim as u64);
        let obs = data.batch();
        let none = Obstacles::empty();
        for &m in methods {
            let solver = Solver::new(m, &[]).unwrap();
            for (label, obstacles) in [("none", &none), ("four", &four)] {
                group.bench_with_input(
                    BenchmarkId::new(format!("{dim}d/{}", m.name()), label),
                    obstacles,
                    |b, o| b.iter(|| black_box(avoid_observations(&solver, &obs, o).unwrap())),
                );
            }
        }
    }
    group.finish();
}

criterion_group!(benches, per_agent);
criterion_main!(benches);
