//! Deciding from observations: each agent's own (noisy) view of its
//! neighbours as interval boxes.

use super::decisions::DecisionBatch;
use super::dispatch::{Dim, Dispatch, Scratch};
use super::inputs::{ibox, interval, vector, Dims, ObservationBatch};
use super::schedule::for_each_agent;
use super::warm_pool::pool_call_begins;
use crate::agent::{BoxAgent, BoxNeighbor, Decision, PointAgent};
use crate::error::InvalidArgument;
use crate::ia::{self, Explanation};
use crate::method::Solver;
use crate::obstacle_features::{box_statics, guard_statics, Surface};
use crate::orca::Obstacles;
use rayon::prelude::*;

/// Decide for every agent from its observations.
///
/// ```
/// use iavoid::batch::{avoid_observations, Dims, ObservationBatch};
/// use iavoid::method::{Method, Solver};
/// use iavoid::orca::Obstacles;
/// // One world, one agent, no neighbour slot: the preferred velocity is kept.
/// let obs = ObservationBatch {
///     dims: Dims { worlds: 1, agents: 1, slots: 0, dim: 2 },
///     velocity: &[0.0, 0.0, 0.0, 0.0],
///     pref_velocity: &[1.0, 0.0],
///     rel_position: &[], rel_velocity: &[], neighbor_radius: &[], mask: &[],
///     position: None, heading: None, radius: &[0.5], max_speed: &[2.0],
/// };
/// let solver = Solver::new(Method::Orca, &[]).unwrap();
/// let out = avoid_observations(&solver, &obs, &Obstacles::empty()).unwrap();
/// assert_eq!(out.velocity, vec![1.0, 0.0]);
/// ```
pub fn avoid_observations(
    solver: &Solver,
    obs: &ObservationBatch<'_>,
    obstacles: &Obstacles,
) -> Result<DecisionBatch, InvalidArgument> {
    pool_call_begins();
    obs.validate()?;
    super::validate::obstacles_fit(solver, obstacles, obs.dims.dim)?;
    if !obstacles.is_empty() && obs.position.is_none() {
        return Err(InvalidArgument::new(
            "obstacles",
            "static obstacles need the agents' absolute `position`",
        ));
    }
    let Dims {
        worlds,
        agents,
        dim,
        ..
    } = obs.dims;
    let mut out = DecisionBatch::zeros(worlds * agents, dim);
    match dim {
        2 => for_each_agent::<2>(&mut out, |i, s| observed::<2>(solver, obs, obstacles, i, s)),
        _ => for_each_agent::<3>(&mut out, |i, s| observed::<3>(solver, obs, obstacles, i, s)),
    }
    Ok(out)
}

/// Gather agent `i`'s masked slots into the scratch (boxes, or their
/// midpoints: [`BoxNeighbor::midpoint`]).
fn gather<const D: usize>(obs: &ObservationBatch<'_>, i: usize, boxes: bool, s: &mut Scratch<D>) {
    let k = obs.dims.slots;
    s.points.clear();
    s.boxes.clear();
    s.slots.clear();
    for slot in i * k..(i + 1) * k {
        if !obs.mask[slot] {
            continue;
        }
        s.slots.push(slot - i * k);
        let nb = BoxNeighbor {
            rel_position: ibox::<D>(obs.rel_position, slot),
            rel_velocity: ibox::<D>(obs.rel_velocity, slot),
            radius: interval(&obs.neighbor_radius[2 * slot..2 * slot + 2]),
        };
        if boxes {
            s.boxes.push(nb);
        } else {
            s.points.push(nb.midpoint());
        }
    }
}

fn box_agent<const D: usize>(obs: &ObservationBatch<'_>, i: usize) -> BoxAgent<D> {
    BoxAgent {
        velocity: ibox::<D>(obs.velocity, i),
        pref_velocity: vector::<D>(obs.pref_velocity, i),
        radius: obs.radius[i],
        max_speed: obs.max_speed[i],
        heading: obs
            .heading
            .and_then(|h| crate::ia::geom::unit(&vector::<D>(h, i))),
    }
}

fn observed<const D: usize>(
    solver: &Solver,
    obs: &ObservationBatch<'_>,
    obstacles: &Obstacles,
    i: usize,
    s: &mut Scratch<D>,
) -> Decision<D>
where
    Dim: Dispatch<D>,
    Obstacles: Surface<D>,
{
    if let Solver::Ia(p) = solver {
        gather::<D>(obs, i, true, s);
        let agent = box_agent::<D>(obs, i);
        let position = obs.position_box::<D>(i);
        let statics = box_statics(obstacles, &agent, &position, &mut s.features);
        let d = ia::ia_among(&agent, &s.boxes, statics, p, &mut s.ia);
        return Decision {
            velocity: guard_statics(d.velocity, statics, agent.radius, p.dt),
            ..d
        };
    }
    gather::<D>(obs, i, false, s);
    let mut agent = PointAgent {
        position: obs.position_box::<D>(i).map(|x| x.mid()),
        ..box_agent::<D>(obs, i).midpoint()
    };
    if !obstacles.is_empty() {
        crate::obstacle_features::grow_for_statics(
            solver.radius_weight(),
            &mut agent,
            &mut s.points,
            &obs.position_box::<D>(i),
        );
    }
    <Dim as Dispatch<D>>::point(solver, &agent, obstacles, s)
}

/// IA's working for every agent: `(decision, explanation, slot of each
/// explained neighbour)` per agent, flat over `B·N`.
pub fn explain_observations<const D: usize>(
    params: &ia::IaParams,
    obs: &ObservationBatch<'_>,
) -> Result<Vec<(Decision<D>, Explanation<D>, Vec<usize>)>, InvalidArgument> {
    pool_call_begins();
    obs.validate()?;
    if obs.dims.dim != D {
        return Err(InvalidArgument::new(
            "dim",
            format!("expected dimension {D}"),
        ));
    }
    let total = obs.dims.worlds * obs.dims.agents;
    Ok((0..total)
        .into_par_iter()
        .map_init(Scratch::<D>::default, |s, i| {
            gather::<D>(obs, i, true, s);
            let (d, e) = ia::ia_explain(&box_agent::<D>(obs, i), &s.boxes, params, &mut s.ia);
            (d, e, s.slots.clone())
        })
        .collect())
}
