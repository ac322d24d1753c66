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
    /// Unit heading (the agent knows its attitude), when its heading rate is
    /// limited: IA's guard then flies only what the turn limit reaches.
    /// `None`: every direction can be flown.
    pub heading: Option<Vector<D>>,
}

impl<const D: usize> BoxNeighbor<D> {
    /// The point estimate a point method reads: the box midpoints
    /// ([`Interval::mid`]; exact for degenerate boxes).
    ///
    /// ```
    /// use iavoid::agent::{BoxNeighbor, Vector};
    /// use iavoid_interval::{from_point, IVec, Interval};
    /// let i = |lo, hi| Interval::new(lo, hi).unwrap();
    /// let nb = BoxNeighbor::<2> {
    ///     rel_position: IVec::<2>::new(i(9.0, 11.0), i(-1.0, 1.0)),
    ///     rel_velocity: from_point(&Vector::<2>::new(-2.0, 0.5)),
    ///     radius: i(0.4, 0.6),
    /// };
    /// let p = nb.midpoint();
    /// assert_eq!(p.rel_position, Vector::<2>::new(10.0, 0.0));
    /// assert_eq!(p.rel_velocity, Vector::<2>::new(-2.0, 0.5));
    /// assert_eq!(p.radius, 0.5);
    /// ```
    pub fn midpoint(&self) -> PointNeighbor<D> {
        PointNeighbor {
            rel_position: iavoid_interval::mid(&self.rel_position),
            rel_velocity: iavoid_interval::mid(&self.rel_velocity),
            radius: self.radius.mid(),
        }
    }
}

impl<const D: usize> BoxAgent<D> {
    /// The point estimate a point method reads: the velocity box's midpoint,
    /// the rest unchanged, at the origin (the frame is the agent's; set
    /// `position` where static obstacles need it).
    ///
    /// ```
    /// use iavoid::agent::{BoxAgent, PointAgent, Vector};
    /// use iavoid_interval::{IVec, Interval};
    /// let i = |lo, hi| Interval::new(lo, hi).unwrap();
    /// let agent = BoxAgent::<2> {
    ///     velocity: IVec::<2>::new(i(1.5, 2.5), i(-0.5, 0.5)),
    ///     pref_velocity: Vector::<2>::new(2.0, 0.0),
    ///     radius: 0.5,
    ///     max_speed: 4.0,
    ///     heading: None,
    /// };
    /// let a = agent.midpoint();
    /// assert_eq!(a.velocity, Vector::<2>::new(2.0, 0.0));
    /// assert_eq!(a.position, Vector::<2>::zeros());
    /// let placed = PointAgent { position: Vector::<2>::new(3.0, 4.0), ..a };
    /// assert_eq!(placed.max_speed, 4.0);
    /// ```
    pub fn midpoint(&self) -> PointAgent<D> {
        PointAgent {
            position: Vector::<D>::zeros(),
            velocity: iavoid_interval::mid(&self.velocity),
            pref_velocity: self.pref_velocity,
            radius: self.radius,
            max_speed: self.max_speed,
        }
    }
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
