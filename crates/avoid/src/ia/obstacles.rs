//! IA among static obstacles: the obstacles' pieces as neighbours at rest.
//!
//! The pieces and their interval form come from
//! [`crate::obstacle_features`]: each piece of an obstacle's surface within
//! reach is the box neighbour `[p] = P − [p_i]`, `[v] = −[v_i]`, radius
//! `[0, 0]`, where `[p_i]` holds the agent's position in the obstacles'
//! frame (the sensor model's box). IA builds its region exactly as a
//! neighbour's (threat test, correction, region per [`super::Region`]) and
//! intersects it in the same proximity order, with one difference: the
//! obstacle does not move aside, so the agent takes the whole correction
//! (share 1, whatever [`super::Share`] says for neighbours). Every state
//! consistent with the boxes is enclosed, as for neighbours (IA's inclusion
//! property; tests/obstacle_regions.rs checks it for pieces against VS's
//! point construction).

use super::{solve, IaParams, IaScratch, Share};
use crate::agent::{BoxAgent, BoxNeighbor, Decision};
use crate::obstacle_features::guard_statics_within;
use std::borrow::Cow;

/// IA's decision among neighbours and static obstacle pieces (`statics`,
/// e.g. [`crate::obstacle_features::box_statics`]); [`super::ia`] is this
/// without statics. With the interval cell guard on (`params.guard`), the
/// command then passes the static guard
/// ([`crate::obstacle_features::guard_statics_within`]), a slide along a
/// piece held within the cell guard's bounds for the neighbours.
///
/// ```
/// use iavoid::agent::{BoxAgent, Vector};
/// use iavoid::ia::{ia_among, IaParams, IaScratch};
/// use iavoid::obstacle_features::{box_statics, FeatureScratch};
/// use iavoid::orca::Obstacles;
/// use iavoid_interval::{from_point, Interval, IVec};
/// let i = |lo, hi| Interval::new(lo, hi).unwrap();
/// // A wall 3 m ahead, 0.2 m left of the path's end; the position known to ±0.1 m.
/// let wall = Obstacles::new(&[vec![[3.0, 0.2], [3.0, 5.0]]]).unwrap();
/// let agent = BoxAgent::<2> {
///     velocity: from_point(&Vector::<2>::new(1.0, 0.0)),
///     pref_velocity: Vector::<2>::new(1.0, 0.0),
///     radius: 0.5,
///     max_speed: 2.0,
///     heading: None,
/// };
/// let at = IVec::<2>::new(i(-0.1, 0.1), i(-0.1, 0.1));
/// let mut f = FeatureScratch::default();
/// let statics = box_statics(&wall, &agent, &at, &mut f);
/// let d = ia_among(&agent, &[], statics, &IaParams::thesis(), &mut IaScratch::default());
/// assert!(d.threats >= 1);
/// assert!(d.velocity.y < 0.0); // away from the wall's end
/// ```
pub fn ia_among<const D: usize>(
    agent: &BoxAgent<D>,
    neighbors: &[BoxNeighbor<D>],
    statics: &[BoxNeighbor<D>],
    params: &IaParams,
    scratch: &mut IaScratch,
) -> Decision<D> {
    let d = solve(agent, neighbors, statics, params, scratch, None).0;
    if statics.is_empty() || !params.guard {
        return d;
    }
    // The static guard, its slide held within the cell guard's bounds for
    // the neighbours (scratch.cells, filled by `solve`).
    let cells = &scratch.cells;
    let velocity = guard_statics_within(d.velocity, statics, agent.radius, params.dt, |u| {
        super::guard::allowed(cells, u, params.dt)
    });
    Decision { velocity, ..d }
}

/// The parameters for the statics: share 1 (borrowed as they are when there
/// are none).
pub(super) fn static_params<'p, const D: usize>(
    params: &'p IaParams,
    statics: &[BoxNeighbor<D>],
) -> Cow<'p, IaParams> {
    if statics.is_empty() || params.share == Share::Full {
        Cow::Borrowed(params)
    } else {
        Cow::Owned(IaParams {
            share: Share::Full,
            ..params.clone()
        })
    }
}
