//! Running a solver over every agent of `B` independent worlds.
//!
//! Two entry points share one solver core per method:
//! * [`avoid_observations`]: each agent's own (noisy) view of its neighbours,
//!   as interval boxes (the observation API);
//! * [`avoid_world`]: the true world state; neighbours are searched here and
//!   turned into exact (degenerate) observations.
//!
//! Both are two-phase: every decision reads only the inputs, and each agent
//! writes only its own output slot, so results do not depend on agent order or
//! on the number of threads. Arrays are flat, row-major (C order), `f64`.
//!
//! The parts, in the order a call meets them: `inputs` (the array views) and
//! `validate` (their checks); `observations`, `world` and `neighbor_table`
//! (the entry points); `dispatch` (solver core per dimension); `schedule` and
//! `warm_pool` (which thread decides which agent); `decisions` (the output).

mod decisions;
mod dispatch;
mod inputs;
mod neighbor_table;
mod observations;
mod schedule;
mod validate;
mod warm_pool;
mod world;

pub use decisions::DecisionBatch;
pub use inputs::{Dims, ObservationBatch, ObservationBuffers, WorldBatch};
pub use neighbor_table::{neighbors, neighbors_masked};
pub use observations::{avoid_observations, explain_observations};
#[cfg(feature = "python")]
pub(crate) use validate::obstacles_fit;
pub use validate::unravel;
pub use world::avoid_world;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::method::{Method, Solver};
    use crate::orca::Obstacles;

    #[test]
    fn world_and_observation_paths_agree() {
        // Three agents in one world; build the exact observations by hand.
        let pos = [0.0, 0.0, 3.0, 0.5, -1.0, 4.0];
        let vel = [1.0, 0.0, -1.0, 0.0, 0.0, -1.0];
        let pref = [1.0, 0.1, -1.0, 0.0, 0.2, -1.0];
        let world = WorldBatch {
            dims: Dims {
                worlds: 1,
                agents: 3,
                slots: 0,
                dim: 2,
            },
            positions: &pos,
            velocities: &vel,
            pref_velocities: &pref,
            radius: &[0.5; 3],
            max_speed: &[2.0; 3],
            neighbor_dist: 15.0,
            max_neighbors: 2,
        };
        let table = neighbors(&pos, 1, 3, 2, 15.0, 2).unwrap();
        let (mut rp, mut rv, mut rr, mut mask) = (vec![], vec![], vec![], vec![]);
        for i in 0..3 {
            for s in 0..2 {
                let j = table[i * 2 + s];
                mask.push(j >= 0);
                let j = j.max(0) as usize;
                for a in 0..2 {
                    let p = pos[j * 2 + a] - pos[i * 2 + a];
                    let v = vel[j * 2 + a] - vel[i * 2 + a];
                    rp.extend([p, p]);
                    rv.extend([v, v]);
                }
                rr.extend([0.5, 0.5]);
            }
        }
        let vbox: Vec<f64> = vel.iter().flat_map(|&x| [x, x]).collect();
        let obs = ObservationBatch {
            dims: Dims {
                worlds: 1,
                agents: 3,
                slots: 2,
                dim: 2,
            },
            velocity: &vbox,
            pref_velocity: &pref,
            rel_position: &rp,
            rel_velocity: &rv,
            neighbor_radius: &rr,
            mask: &mask,
            position: Some(&pos),
            heading: None,
            radius: &[0.5; 3],
            max_speed: &[2.0; 3],
        };
        for m in Method::ALL {
            let solver = Solver::new(m, &[]).unwrap();
            let a = avoid_world(&solver, &world, &Obstacles::empty()).unwrap();
            let b = avoid_observations(&solver, &obs, &Obstacles::empty()).unwrap();
            assert_eq!(a, b, "method {}", m.name());
        }
    }
}
