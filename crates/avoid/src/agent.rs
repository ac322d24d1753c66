//! What one solver call sees: the deciding agent and its neighbours, in the
//! agent's world-aligned frame, and what it decides.
//!
//! Two views exist. Interval methods (IA) read [`BoxAgent`] / [`BoxNeighbor`]
//! (sensor boxes); point methods (VO, RVO, HRVO, ORCA, VS) read
//! [`PointAgent`] / [`PointNeighbor`], which the batch layer builds from the box
//! midpoints. Every solver is a pure function of (agent, neighbours, params).

use iavoid_interval::{IVec, Interval};
use nalgebra::SVector;

/// A point vector of dimension `D`.
pub type Vector<const D: usize> = SVector<f64, D>;

/// One neighbour as a point estimate, relative to the deciding agent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointNeighbor<const D: usize> {
    /// Neighbour position minus agent position.
    pub rel_position: Vector<D>,
    /// Neighbour velocity minus agent velocity.
    pub rel_velocity: Vector<D>,
    /// Neighbour radius.
    pub radius: f64,
}

/// The deciding agent as a point estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointAgent<const D: usize> {
    /// Absolute position (only static obstacles use it).
    pub position: Vector<D>,
    /// Current velocity.
    pub velocity: Vector<D>,
    /// Preferred velocity (waypoint direction × preferred speed).
    pub pref_velocity: Vector<D>,
    /// Own radius (> 0).
    pub radius: f64,
    /// Speed limit (≥ 0).
    pub max_speed: f64,
}

/// One neighbour as sensor boxes, relative to the deciding agent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxNeighbor<const D: usize> {
    /// Box enclosing neighbour position minus agent position.
    pub rel_position: IVec<D>,
    /// Box enclosing neighbour velocity minus agent velocity.
    pub rel_velocity: IVec<D>,
    /// Interval enclosing the neighbour's radius.
    pub radius: Interval,
}

/// The deciding agent as sensor boxes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxAgent<const D: usize> {
    /// Box enclosing the agent's own velocity.
    pub velocity: IVec<D>,
    /// Preferred velocity (waypoint direction × preferred speed).
    pub pref_velocity: Vector<D>,
    /// Own radius (> 0).
    pub radius: f64,
    /// Speed limit (≥ 0).
    pub max_speed: f64,
}

/// What a solver decides for one agent, with diagnostics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decision<const D: usize> {
    /// The new commanded velocity (finite, speed ≤ max_speed).
    pub velocity: Vector<D>,
    /// Neighbours judged a threat.
    pub threats: u32,
    /// Threats the solver could not honour (IA: skipped intersections;
    /// ORCA: constraints relaxed by LP3; VO family: cones penetrated).
    pub threats_skipped: u32,
    /// True when no feasible region / free candidate existed and a fallback ran.
    pub region_empty: bool,
}

impl<const D: usize> Decision<D> {
    /// A decision with no threats.
    ///
    /// ```
    /// use iavoid::agent::{Decision, Vector};
    /// let d = Decision::<2>::free(Vector::<2>::new(1.0, 0.0));
    /// assert_eq!(d.threats, 0);
    /// ```
    pub fn free(velocity: Vector<D>) -> Self {
        Decision {
            velocity,
            threats: 0,
            threats_skipped: 0,
            region_empty: false,
        }
    }
}
