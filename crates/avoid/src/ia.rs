//! Interval Avoidance (thesis §6.5, ch. 7, Algorithm 2), dimension-generic.
//! CONTRACT PLACEHOLDER: signatures fixed for the batch layer (issue 8).

use crate::agent::{BoxAgent, BoxNeighbor, Decision, Vector};
use crate::error::InvalidArgument;
use crate::params::{ParamValue, Params};
use iavoid_interval::{IVec, Interval};

/// IA parameters.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct IaParams {}

impl Params for IaParams {
    fn set(&mut self, name: &str, _value: &ParamValue) -> Result<(), InvalidArgument> {
        Err(InvalidArgument::new(name, "unknown IA parameter"))
    }
    fn names() -> &'static [&'static str] {
        &[]
    }
}

/// Reusable buffers for one thread's IA calls.
#[derive(Clone, Debug, Default)]
pub struct IaScratch {}

/// What IA computed for one neighbour (same numbers the decision used).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NeighborExplanation<const D: usize> {
    /// [τ], time of closest approach.
    pub tau: Interval,
    /// [r_m], miss vector at closest approach.
    pub miss: IVec<D>,
    /// [r_res], resolution distance.
    pub resolution: Interval,
    /// [U_j], the avoidance region this neighbour induces.
    pub region: IVec<D>,
    /// Judged a threat.
    pub threat: bool,
    /// A threat whose intersection would have been empty.
    pub skipped: bool,
    /// Rank in the processing order (0 = first), `None` for non-threats.
    pub priority: Option<u32>,
}

/// IA's full working for one agent.
#[derive(Clone, Debug, PartialEq)]
pub struct Explanation<const D: usize> {
    /// One entry per neighbour, in input order.
    pub neighbors: Vec<NeighborExplanation<D>>,
    /// [U*], the final region after all intersections.
    pub final_region: IVec<D>,
    /// The selected velocity (same as the decision's).
    pub selected: Vector<D>,
}

/// IA decision for one agent.
pub fn ia<const D: usize>(
    agent: &BoxAgent<D>,
    neighbors: &[BoxNeighbor<D>],
    params: &IaParams,
    scratch: &mut IaScratch,
) -> Decision<D> {
    ia_explain(agent, neighbors, params, scratch).0
}

/// IA decision for one agent, with its working.
pub fn ia_explain<const D: usize>(
    agent: &BoxAgent<D>,
    neighbors: &[BoxNeighbor<D>],
    _params: &IaParams,
    _scratch: &mut IaScratch,
) -> (Decision<D>, Explanation<D>) {
    let _ = neighbors;
    let d = Decision::free(agent.pref_velocity);
    let e = Explanation {
        neighbors: Vec::new(),
        final_region: agent.velocity,
        selected: d.velocity,
    };
    (d, e)
}
