//! The batch output: every agent's decision, flat over `B·N`, and the
//! mutable window through which one chunk of agents writes its own slots.

use crate::agent::Decision;

/// Decisions for every agent, flat over `B·N`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DecisionBatch {
    /// New velocities, `B·N·D`.
    pub velocity: Vec<f64>,
    /// Threats seen per agent.
    pub threats: Vec<u32>,
    /// Threats skipped (not honoured) per agent.
    pub threats_skipped: Vec<u32>,
    /// Whether the agent's feasible region was empty (a fallback ran).
    pub region_empty: Vec<bool>,
}

impl DecisionBatch {
    pub(super) fn zeros(agents: usize, dim: usize) -> Self {
        DecisionBatch {
            velocity: vec![0.0; agents * dim],
            threats: vec![0; agents],
            threats_skipped: vec![0; agents],
            region_empty: vec![false; agents],
        }
    }
}

/// One chunk's mutable window into a [`DecisionBatch`].
pub(super) struct DecisionView<'a> {
    pub(super) velocity: &'a mut [f64],
    pub(super) threats: &'a mut [u32],
    pub(super) threats_skipped: &'a mut [u32],
    pub(super) region_empty: &'a mut [bool],
}

pub(super) fn store<const D: usize>(out: &mut DecisionView<'_>, j: usize, d: &Decision<D>) {
    out.velocity[j * D..(j + 1) * D].copy_from_slice(d.velocity.as_slice());
    out.threats[j] = d.threats;
    out.threats_skipped[j] = d.threats_skipped;
    out.region_empty[j] = d.region_empty;
}
