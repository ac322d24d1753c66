//! ORCA (RVO2 / RVO2-3D semantics). CONTRACT PLACEHOLDER: the signatures below
//! are fixed for the batch layer; the bodies are replaced by the ORCA work (issue 3).

use crate::agent::{Decision, PointAgent, PointNeighbor};
use crate::error::InvalidArgument;
use crate::params::{ParamValue, Params};

pub mod obstacles;
pub use obstacles::Obstacles;

/// ORCA parameters (RVO2 names).
#[derive(Clone, Debug, PartialEq)]
pub struct OrcaParams {
    /// τ for agent–agent half-planes (s, > 0).
    pub time_horizon: f64,
    /// τ for obstacle half-planes (s, > 0).
    pub time_horizon_obst: f64,
    /// Simulation time step (s, > 0), used when agents already overlap.
    pub dt: f64,
}

impl Default for OrcaParams {
    fn default() -> Self {
        OrcaParams {
            time_horizon: 10.0,
            time_horizon_obst: 10.0,
            dt: 0.25,
        }
    }
}

impl Params for OrcaParams {
    fn set(&mut self, name: &str, value: &ParamValue) -> Result<(), InvalidArgument> {
        match name {
            "time_horizon" => self.time_horizon = value.positive(name, false)?,
            "time_horizon_obst" => self.time_horizon_obst = value.positive(name, false)?,
            "dt" => self.dt = value.positive(name, false)?,
            _ => return Err(InvalidArgument::new(name, "unknown ORCA parameter")),
        }
        Ok(())
    }
    fn names() -> &'static [&'static str] {
        &["time_horizon", "time_horizon_obst", "dt"]
    }
}

/// Reusable buffers for one thread's ORCA calls (no allocation per call).
#[derive(Clone, Debug, Default)]
pub struct OrcaScratch {}

/// ORCA 2D: new velocity for `agent` given its neighbours (nearest first) and
/// the static obstacles.
pub fn orca2(
    agent: &PointAgent<2>,
    _neighbors: &[PointNeighbor<2>],
    _obstacles: &Obstacles,
    _params: &OrcaParams,
    _scratch: &mut OrcaScratch,
) -> Decision<2> {
    Decision::free(agent.pref_velocity)
}

/// ORCA 3D (no obstacles).
pub fn orca3(
    agent: &PointAgent<3>,
    _neighbors: &[PointNeighbor<3>],
    _params: &OrcaParams,
    _scratch: &mut OrcaScratch,
) -> Decision<3> {
    Decision::free(agent.pref_velocity)
}
