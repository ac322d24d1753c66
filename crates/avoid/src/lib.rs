//! # iavoid
//!
//! Collision-avoidance solvers for multi-agent systems: the velocity-obstacle
//! family (VO, RVO, HRVO), ORCA, Vector Sharing and Interval Avoidance, in 2D
//! and 3D. Each solver is a pure function over one agent's neighbourhood
//! ([`agent`]); [`batch`] runs them over every agent of many independent worlds
//! in parallel, two-phase (all decisions from the old state), so results never
//! depend on agent order or thread count.

pub mod agent;
pub mod batch;
pub mod error;
pub mod ia;
pub mod method;
pub mod neighbors;
pub mod obstacle_features;
pub mod orca;
pub mod params;
pub mod vo;
pub mod vs;

mod interrupt;
mod units;

#[cfg(feature = "python")]
mod python;
