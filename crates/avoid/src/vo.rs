//! VO, RVO and HRVO (2D) and VO (3D) with clear-path selection.
//! CONTRACT PLACEHOLDER: signatures fixed for the batch layer (issue 3).

use crate::agent::{Decision, PointAgent, PointNeighbor};
use crate::error::InvalidArgument;
use crate::params::{ParamValue, Params};

/// Which cone apex to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConeKind {
    /// Apex at v_j (velocity obstacle).
    Vo,
    /// Apex at (v_i + v_j)/2 (reciprocal VO).
    Rvo,
    /// Hybrid reciprocal VO (Snape et al. 2011).
    Hrvo,
}

/// Parameters of the VO family.
#[derive(Clone, Debug, PartialEq)]
pub struct VoParams {
    /// Which apex.
    pub kind: ConeKind,
}

impl Default for VoParams {
    fn default() -> Self {
        VoParams { kind: ConeKind::Vo }
    }
}

impl Params for VoParams {
    fn set(&mut self, name: &str, _value: &ParamValue) -> Result<(), InvalidArgument> {
        Err(InvalidArgument::new(name, "unknown VO parameter"))
    }
    fn names() -> &'static [&'static str] {
        &[]
    }
}

/// Reusable buffers for one thread's VO calls.
#[derive(Clone, Debug, Default)]
pub struct VoScratch {}

/// VO / RVO / HRVO in 2D.
pub fn vo2(
    agent: &PointAgent<2>,
    _neighbors: &[PointNeighbor<2>],
    _params: &VoParams,
    _scratch: &mut VoScratch,
) -> Decision<2> {
    Decision::free(agent.pref_velocity)
}

/// VO in 3D (the thesis has no 3D RVO/HRVO).
pub fn vo3(
    agent: &PointAgent<3>,
    _neighbors: &[PointNeighbor<3>],
    _params: &VoParams,
    _scratch: &mut VoScratch,
) -> Decision<3> {
    Decision::free(agent.pref_velocity)
}
