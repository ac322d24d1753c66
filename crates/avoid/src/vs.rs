//! Vector Sharing (thesis §6.4), the point form of IA. CONTRACT PLACEHOLDER (issue 8).

use crate::agent::{Decision, PointAgent, PointNeighbor};
use crate::error::InvalidArgument;
use crate::params::{ParamValue, Params};

/// Vector Sharing parameters.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct VsParams {}

impl Params for VsParams {
    fn set(&mut self, name: &str, _value: &ParamValue) -> Result<(), InvalidArgument> {
        Err(InvalidArgument::new(name, "unknown VS parameter"))
    }
    fn names() -> &'static [&'static str] {
        &[]
    }
}

/// Reusable buffers for one thread's VS calls.
#[derive(Clone, Debug, Default)]
pub struct VsScratch {}

/// Vector Sharing in D dimensions.
pub fn vs<const D: usize>(
    agent: &PointAgent<D>,
    _neighbors: &[PointNeighbor<D>],
    _params: &VsParams,
    _scratch: &mut VsScratch,
) -> Decision<D> {
    Decision::free(agent.pref_velocity)
}
