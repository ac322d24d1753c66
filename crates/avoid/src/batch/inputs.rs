//! The batch inputs: sizes, the observation arrays and the world state, and
//! the readers that turn one agent's rows of a flat array into vectors and
//! boxes.

use crate::agent::Vector;
use iavoid_interval::{IVec, Interval};

/// Array sizes: `worlds` (B), `agents` (N), neighbour `slots` (K), `dim` (D).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dims {
    /// Number of independent worlds (B).
    pub worlds: usize,
    /// Agents per world (N).
    pub agents: usize,
    /// Neighbour slots per agent (K); unused by [`avoid_world`](super::avoid_world).
    pub slots: usize,
    /// Spatial dimension (2 or 3).
    pub dim: usize,
}

/// The observation API's inputs (see the Python `iavoid.Observations`).
/// Interval arrays carry `[lower, upper]` in a trailing axis of length 2.
#[derive(Clone, Copy, Debug)]
pub struct ObservationBatch<'a> {
    /// Sizes.
    pub dims: Dims,
    /// Own velocity box, `B·N·D·2`.
    pub velocity: &'a [f64],
    /// Preferred velocity, `B·N·D`.
    pub pref_velocity: &'a [f64],
    /// Neighbour position relative to the agent, `B·N·K·D·2`.
    pub rel_position: &'a [f64],
    /// Neighbour velocity relative to the agent, `B·N·K·D·2`.
    pub rel_velocity: &'a [f64],
    /// Neighbour radius, `B·N·K·2`.
    pub neighbor_radius: &'a [f64],
    /// Which slots hold a neighbour, `B·N·K`. Unmasked slots are never read.
    pub mask: &'a [bool],
    /// Own absolute position, needed only with static obstacles: `B·N·D`
    /// points, or `B·N·D·2` boxes that hold the agent's true position in
    /// the obstacles' frame (sensed obstacles; point methods use the box
    /// midpoints, IA the boxes).
    pub position: Option<&'a [f64]>,
    /// Own heading `B·N·D` (any nonzero length; zero: unknown), read by IA's
    /// turn-limited guard.
    pub heading: Option<&'a [f64]>,
    /// Own radius, `B·N` (> 0).
    pub radius: &'a [f64],
    /// Own speed limit, `B·N` (≥ 0).
    pub max_speed: &'a [f64],
}

/// Owned storage for an [`ObservationBatch`]: the same fields in buffers of
/// any type that views as a slice (`Vec` by default; the Python binding uses
/// pooled buffers), borrowed as a batch by [`ObservationBuffers::batch`].
///
/// ```
/// use iavoid::batch::{avoid_observations, Dims, ObservationBuffers};
/// use iavoid::method::{Method, Solver};
/// use iavoid::orca::Obstacles;
/// let obs: ObservationBuffers = ObservationBuffers {
///     dims: Dims { worlds: 1, agents: 1, slots: 0, dim: 2 },
///     velocity: vec![0.0; 4],
///     pref_velocity: vec![1.0, 0.0],
///     rel_position: vec![], rel_velocity: vec![], neighbor_radius: vec![], mask: vec![],
///     position: None, heading: None, radius: vec![0.5], max_speed: vec![2.0],
/// };
/// let solver = Solver::new(Method::Vo, &[]).unwrap();
/// let out = avoid_observations(&solver, &obs.batch(), &Obstacles::empty()).unwrap();
/// assert_eq!(out.velocity, vec![1.0, 0.0]);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct ObservationBuffers<F = Vec<f64>, M = Vec<bool>> {
    /// Sizes.
    pub dims: Dims,
    /// See [`ObservationBatch::velocity`].
    pub velocity: F,
    /// See [`ObservationBatch::pref_velocity`].
    pub pref_velocity: F,
    /// See [`ObservationBatch::rel_position`].
    pub rel_position: F,
    /// See [`ObservationBatch::rel_velocity`].
    pub rel_velocity: F,
    /// See [`ObservationBatch::neighbor_radius`].
    pub neighbor_radius: F,
    /// See [`ObservationBatch::mask`].
    pub mask: M,
    /// See [`ObservationBatch::position`].
    pub position: Option<F>,
    /// See [`ObservationBatch::heading`].
    pub heading: Option<F>,
    /// See [`ObservationBatch::radius`].
    pub radius: F,
    /// See [`ObservationBatch::max_speed`].
    pub max_speed: F,
}

impl<F: AsRef<[f64]>, M: AsRef<[bool]>> ObservationBuffers<F, M> {
    /// The buffers as a borrowed batch.
    pub fn batch(&self) -> ObservationBatch<'_> {
        ObservationBatch {
            dims: self.dims,
            velocity: self.velocity.as_ref(),
            pref_velocity: self.pref_velocity.as_ref(),
            rel_position: self.rel_position.as_ref(),
            rel_velocity: self.rel_velocity.as_ref(),
            neighbor_radius: self.neighbor_radius.as_ref(),
            mask: self.mask.as_ref(),
            position: self.position.as_ref().map(AsRef::as_ref),
            heading: self.heading.as_ref().map(AsRef::as_ref),
            radius: self.radius.as_ref(),
            max_speed: self.max_speed.as_ref(),
        }
    }
}

/// The world-state inputs.
#[derive(Clone, Copy, Debug)]
pub struct WorldBatch<'a> {
    /// Sizes (`slots` is ignored: `max_neighbors` sets it).
    pub dims: Dims,
    /// Positions, `B·N·D`.
    pub positions: &'a [f64],
    /// Velocities, `B·N·D`.
    pub velocities: &'a [f64],
    /// Preferred velocities, `B·N·D`.
    pub pref_velocities: &'a [f64],
    /// Radii, `B·N` (> 0).
    pub radius: &'a [f64],
    /// Speed limits, `B·N` (≥ 0).
    pub max_speed: &'a [f64],
    /// Neighbours are strictly closer than this (centre to centre).
    pub neighbor_dist: f64,
    /// At most this many neighbours, nearest first.
    pub max_neighbors: usize,
}

pub(super) fn vector<const D: usize>(flat: &[f64], i: usize) -> Vector<D> {
    Vector::<D>::from_column_slice(&flat[i * D..(i + 1) * D])
}

pub(super) fn interval(pair: &[f64]) -> Interval {
    // Validated: finite and lo ≤ hi, so this never yields EMPTY.
    Interval::new(pair[0], pair[1]).unwrap_or(Interval::EMPTY)
}

pub(super) fn ibox<const D: usize>(flat: &[f64], i: usize) -> IVec<D> {
    IVec::<D>::from_fn(|a, _| interval(&flat[(i * D + a) * 2..(i * D + a) * 2 + 2]))
}

/// World `w`'s positions as vectors: a view of the flat array, not a copy
/// (a `Vector<D>` is `D` contiguous `f64`; `bytemuck` checks size and alignment).
pub(super) fn world_points<const D: usize>(
    positions: &[f64],
    agents: usize,
    w: usize,
) -> &[Vector<D>] {
    bytemuck::cast_slice(&positions[w * agents * D..(w + 1) * agents * D])
}

impl ObservationBatch<'_> {
    /// Agent `i`'s position box (a point box from points; zero without
    /// positions).
    pub(super) fn position_box<const D: usize>(&self, i: usize) -> IVec<D> {
        let total = self.dims.worlds * self.dims.agents * D;
        match self.position {
            Some(p) if p.len() == 2 * total => ibox::<D>(p, i),
            Some(p) => vector::<D>(p, i).map(Interval::point),
            None => IVec::<D>::from_element(Interval::point(0.0)),
        }
    }
}
