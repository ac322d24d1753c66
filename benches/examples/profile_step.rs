//! One ORCA Circle step (or only its neighbour search), for profilers:
//! `valgrind --tool=callgrind target/release/examples/profile_step 10000 20 [neighbors]`.
//! Instruction counts are repeatable whatever else the machine is doing.

use iavoid::batch::{avoid_world, neighbors, Dims, WorldBatch};
use iavoid::method::{Method, Solver};
use iavoid::orca::Obstacles;
use iavoid::params::ParamValue;
use iavoid_benches::*;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(10_000);
    let warmup: usize = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(20);
    let only_neighbors = args.get(3).is_some_and(|a| a == "neighbors");
    let p = ParamValue::Float;
    let solver = Solver::new(
        Method::Orca,
        &[
            ("time_horizon".into(), p(TIME_HORIZON)),
            ("dt".into(), p(DT)),
        ],
    )
    .expect("valid parameters");
    let (mut pos, goal) = circle(n);
    let mut vel = vec![0.0; 2 * n];
    let (radius, max_speed) = (vec![RADIUS; n], vec![MAX_SPEED; n]);
    for step in 0..=warmup {
        let pref = pref_velocities(&pos, &goal);
        if step == warmup && only_neighbors {
            let t = neighbors(&pos, 1, n, 2, NEIGHBOR_DIST, MAX_NEIGHBORS).expect("valid");
            println!(
                "{} neighbour slots filled",
                t.iter().filter(|&&j| j >= 0).count()
            );
            return;
        }
        let world = WorldBatch {
            dims: Dims {
                worlds: 1,
                agents: n,
                slots: MAX_NEIGHBORS,
                dim: 2,
            },
            positions: &pos,
            velocities: &vel,
            pref_velocities: &pref,
            radius: &radius,
            max_speed: &max_speed,
            neighbor_dist: NEIGHBOR_DIST,
            max_neighbors: MAX_NEIGHBORS,
        };
        vel = avoid_world(&solver, &world, &Obstacles::empty())
            .expect("valid")
            .velocity;
        for (x, v) in pos.iter_mut().zip(&vel) {
            *x += v * DT;
        }
    }
    println!(
        "mean speed {}",
        vel.iter().map(|v| v * v).sum::<f64>().sqrt() / n as f64
    );
}
