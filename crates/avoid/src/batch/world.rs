//! Deciding from the true world state: a neighbour search per world, then
//! exact observations into the same solver cores.

use super::decisions::DecisionBatch;
use super::dispatch::{Dim, Dispatch};
use super::inputs::{vector, world_points, Dims, WorldBatch};
use super::schedule::{for_each_agent_in, parallel, SHORT_STEP};
use super::warm_pool::{keep_warm, pool_call_begins};
use crate::agent::{PointAgent, PointNeighbor, Vector};
use crate::error::InvalidArgument;
use crate::method::Solver;
use crate::neighbors::NeighborIndex;
use crate::orca::Obstacles;
use rayon::prelude::*;

/// Decide for every agent from the true world state: neighbour search, then
/// exact observations into the same solver core as [`avoid_observations`](super::avoid_observations).
///
/// ```
/// use iavoid::batch::{avoid_world, Dims, WorldBatch};
/// use iavoid::method::{Method, Solver};
/// use iavoid::orca::Obstacles;
/// let world = WorldBatch {
///     dims: Dims { worlds: 1, agents: 2, slots: 0, dim: 2 },
///     positions: &[-5.0, 0.0, 5.0, 0.0],
///     velocities: &[1.0, 0.0, -1.0, 0.0],
///     pref_velocities: &[1.0, 0.0, -1.0, 0.0],
///     radius: &[0.5, 0.5], max_speed: &[2.0, 2.0],
///     neighbor_dist: 15.0, max_neighbors: 10,
/// };
/// let out = avoid_world(&Solver::new(Method::Orca, &[]).unwrap(), &world, &Obstacles::empty()).unwrap();
/// assert_eq!(out.velocity.len(), 4);
/// assert!(out.velocity.iter().all(|v| v.is_finite()));
/// ```
pub fn avoid_world(
    solver: &Solver,
    world: &WorldBatch<'_>,
    obstacles: &Obstacles,
) -> Result<DecisionBatch, InvalidArgument> {
    let step = pool_call_begins();
    world.validate()?;
    super::validate::obstacles_fit(solver, obstacles, world.dims.dim)?;
    let Dims {
        worlds,
        agents,
        dim,
        ..
    } = world.dims;
    let mut out = DecisionBatch::zeros(worlds * agents, dim);
    match dim {
        2 => world_step::<2>(solver, world, obstacles, &mut out),
        _ => world_step::<3>(solver, world, obstacles, &mut out),
    }
    // Only after short steps, where a wake-up is a large share (not when
    // called from a pool thread: the caller's own parallel work keeps the
    // pool busy, and a spin would only delay it).
    let total = worlds * agents;
    if parallel(total) && total < SHORT_STEP && rayon::current_thread_index().is_none() {
        keep_warm(step);
    }
    Ok(out)
}

fn world_step<const D: usize>(
    solver: &Solver,
    world: &WorldBatch<'_>,
    obstacles: &Obstacles,
    out: &mut DecisionBatch,
) where
    Dim: Dispatch<D>,
{
    let n = world.dims.agents;
    let worlds = world.dims.worlds;
    let index_of = |w: usize| {
        let pts = world_points::<D>(world.positions, n, w);
        let vels = world_points::<D>(world.velocities, n, w);
        let index = NeighborIndex::build(pts, world.neighbor_dist);
        (pts, vels, index)
    };
    type WorldIndex<'a, const D: usize> = (&'a [Vector<D>], &'a [Vector<D>], NeighborIndex<D>);
    let indexes: Vec<WorldIndex<'_, D>> = if worlds > 1 && parallel(worlds * n) {
        (0..worlds).into_par_iter().map(index_of).collect()
    } else {
        (0..worlds).map(index_of).collect()
    };
    let range_sq = world.neighbor_dist * world.neighbor_dist;
    let order: Vec<usize> = indexes
        .iter()
        .enumerate()
        .flat_map(|(w, (_, _, t))| t.order().iter().map(move |&j| w * n + j as usize))
        .collect();
    for_each_agent_in::<D>(&order, out, |i, s| {
        // (No division for the common single world.)
        let (w, a) = if worlds == 1 { (0, i) } else { (i / n, i % n) };
        let (pts, vels, index) = &indexes[w];
        let radius = &world.radius[w * n..(w + 1) * n];
        let mut found = std::mem::take(&mut s.found);
        index.nearest(pts, a, range_sq, world.max_neighbors, &mut found);
        solver.note_neighbor_prefs::<D>(&found, world.pref_velocities, w * n, &mut s.vo);
        let (position, velocity) = (pts[a], vels[a]);
        let neighbors = found.iter().map(|&(_, j)| {
            let j = j as usize;
            PointNeighbor {
                rel_position: pts[j] - position,
                rel_velocity: vels[j] - velocity,
                radius: radius[j],
            }
        });
        let agent = PointAgent {
            position,
            velocity,
            pref_velocity: vector::<D>(world.pref_velocities, i),
            radius: radius[a],
            max_speed: world.max_speed[i],
        };
        let decision = <Dim as Dispatch<D>>::point_from(solver, &agent, obstacles, neighbors, s);
        s.found = found;
        decision
    });
}
