//! ORCA, optimal reciprocal collision avoidance (van den Berg et al. 2011),
//! with RVO2's semantics in 2D (agent and static-obstacle half-planes,
//! linear programs 1–3) and RVO2-3D's in 3D (agent half-spaces, linear
//! programs 1–4), plus static convex bodies in 3D (`obstacle3`, which
//! RVO2-3D lacks).
//!
//! Per neighbour j, with relative position `p = p_j − p_i`, relative
//! velocity `v = v_i − v_j` and combined radius `R = r_i + r_j`, the
//! velocity obstacle is the cone of relative velocities that collide within
//! the time horizon τ, truncated by the disc of radius `R/τ` around `p/τ`.
//! `u` is the smallest change of `v` that leaves it; agent i takes half
//! (`v_i + u/2`) and the constraint is the half-plane (half-space) through
//! that point with normal `u`. Agents already overlapping use the time step
//! `dt` instead of τ, which pushes them apart within one step. Obstacles are
//! hard constraints (horizon `time_horizon_obst`, agent takes all of `u`).
//! The new velocity is the one closest to the preferred velocity that
//! satisfies every constraint within the speed limit; if none does, the
//! velocity minimising the largest violation of the agent constraints while
//! keeping the obstacle ones.
//!
//! Degenerate cases RVO2 leaves undefined are decided as follows, so the
//! output is always finite:
//! - overlapping agents whose relative velocity sits exactly on the
//!   `p/dt` cut-off centre (e.g. coincident agents with equal velocities):
//!   push directly away from the neighbour, or along +x when the positions
//!   coincide too;
//! - 3D, relative velocity exactly on the cone's axis (a head-on course):
//!   RVO2-3D divides by zero there; we project on the cone's side to the
//!   right of the line of sight (`p × ẑ`, or `p × x̂` when `p` is vertical),
//!   which matches RVO2 2D's choice of the right leg in that case;
//! - `max_speed ≤ 0` gives the zero velocity.

use crate::agent::{Decision, PointAgent, PointNeighbor};
use crate::error::InvalidArgument;
use crate::params::{ParamValue, Params};

pub mod lp2;
pub mod lp3;
pub mod obstacle3;
pub mod obstacles;
pub use obstacle3::{Bodies, ConvexBody};
pub use obstacles::Obstacles;

use lp2::{Line, V2};
use lp3::{Plane, V3};
use obstacles::unit_or;

/// A constraint counts as relaxed by the fallback when the final velocity
/// violates it by more than this (m/s).
const RELAXED_TOL: f64 = 1e-9;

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

/// Reusable buffers for one thread's ORCA calls (no allocation per call once
/// they have grown to the largest neighbourhood seen).
#[derive(Clone, Debug, Default)]
pub struct OrcaScratch {
    lines: Vec<Line>,
    proj_lines: Vec<Line>,
    planes: Vec<Plane>,
    proj_planes: Vec<Plane>,
    edges: Vec<(f64, u32)>,
    stack: Vec<(u32, bool)>,
}

impl OrcaScratch {
    /// Empty buffers.
    pub fn new() -> Self {
        Self::default()
    }
}

/// Unit vector pointing from the neighbour at `rel_position` to the agent,
/// or `fallback` when they coincide.
#[inline]
fn away_from<const D: usize>(
    rel_position: nalgebra::SVector<f64, D>,
    fallback: nalgebra::SVector<f64, D>,
) -> nalgebra::SVector<f64, D> {
    let len_sq = rel_position.norm_squared();
    if len_sq > f64::MIN_POSITIVE {
        -rel_position / len_sq.sqrt()
    } else {
        fallback
    }
}

/// The ORCA half-plane agent i gets from neighbour `nb` (RVO2's agent
/// branch). Allowed velocities lie left of the line's direction.
#[inline(always)]
fn agent_line(agent: &PointAgent<2>, nb: &PointNeighbor<2>, inv_tau: f64, inv_dt: f64) -> Line {
    let rel_pos = nb.rel_position;
    let rel_vel = -nb.rel_velocity;
    let dist_sq = rel_pos.norm_squared();
    let r = agent.radius + nb.radius;
    let r_sq = r * r;
    let direction;
    let u;
    if dist_sq > r_sq {
        // w: from the cut-off centre p/τ to the relative velocity.
        let w = rel_vel - inv_tau * rel_pos;
        let w_sq = w.norm_squared();
        let along = w.dot(&rel_pos);
        if along < 0.0 && along * along > r_sq * w_sq {
            // Nearest boundary point is on the cut-off circle.
            let w_len = w_sq.sqrt();
            let unit_w = w / w_len;
            direction = V2::new(unit_w.y, -unit_w.x);
            u = (r * inv_tau - w_len) * unit_w;
        } else {
            // Nearest boundary point is on a leg of the cone.
            let leg = (dist_sq - r_sq).sqrt();
            direction = if lp2::det(rel_pos, w) > 0.0 {
                V2::new(
                    rel_pos.x * leg - rel_pos.y * r,
                    rel_pos.x * r + rel_pos.y * leg,
                ) / dist_sq
            } else {
                -V2::new(
                    rel_pos.x * leg + rel_pos.y * r,
                    -rel_pos.x * r + rel_pos.y * leg,
                ) / dist_sq
            };
            u = rel_vel.dot(&direction) * direction - rel_vel;
        }
    } else {
        // Overlapping: leave the cut-off circle of horizon dt.
        let w = rel_vel - inv_dt * rel_pos;
        let w_len = w.norm();
        let unit_w = unit_or(w, away_from(rel_pos, V2::x()));
        direction = V2::new(unit_w.y, -unit_w.x);
        u = (r * inv_dt - w_len) * unit_w;
    }
    Line {
        point: agent.velocity + 0.5 * u,
        direction,
    }
}

/// The ORCA half-space agent i gets from neighbour `nb` (RVO2-3D's agent
/// branch, with the cone projection computed in the plane of the axis and
/// the relative velocity, which is exact where RVO2-3D's closed form loses
/// precision or divides by zero on the axis).
#[inline]
fn agent_plane(agent: &PointAgent<3>, nb: &PointNeighbor<3>, inv_tau: f64, inv_dt: f64) -> Plane {
    let rel_pos = nb.rel_position;
    let rel_vel = -nb.rel_velocity;
    let dist_sq = rel_pos.norm_squared();
    let r = agent.radius + nb.radius;
    let r_sq = r * r;
    let normal;
    let u;
    if dist_sq > r_sq {
        let w = rel_vel - inv_tau * rel_pos;
        let w_sq = w.norm_squared();
        let along = w.dot(&rel_pos);
        if along < 0.0 && along * along > r_sq * w_sq {
            // Cut-off sphere.
            let w_len = w_sq.sqrt();
            normal = w / w_len;
            u = (r * inv_tau - w_len) * normal;
        } else {
            // Cone: in the plane spanned by the axis and the relative
            // velocity, the nearest side line is the 2D leg on the velocity's
            // side; its outward normal is the plane's normal.
            let dist = dist_sq.sqrt();
            let axis = rel_pos / dist;
            let across = rel_vel - rel_vel.dot(&axis) * axis;
            let side = if across.norm_squared() > 1e-24 * rel_vel.norm_squared() {
                across.normalize()
            } else {
                right_of_sight(axis)
            };
            let leg = (dist_sq - r_sq).sqrt();
            normal = (leg * side - r * axis) / dist;
            u = -rel_vel.dot(&normal) * normal;
        }
    } else {
        let w = rel_vel - inv_dt * rel_pos;
        let w_len = w.norm();
        normal = if w.norm_squared() > f64::MIN_POSITIVE {
            w / w_len
        } else {
            away_from(rel_pos, V3::x())
        };
        u = (r * inv_dt - w_len) * normal;
    }
    Plane {
        point: agent.velocity + 0.5 * u,
        normal,
    }
}

/// A unit vector perpendicular to the unit `axis`, to its right seen from
/// above (`axis × ẑ`), or `axis × x̂` when `axis` is vertical.
#[inline]
fn right_of_sight(axis: V3) -> V3 {
    let right = axis.cross(&V3::z());
    if right.norm_squared() > 1e-24 {
        right.normalize()
    } else {
        axis.cross(&V3::x()).normalize()
    }
}

/// Speed limit as used by the programs (non-positive or NaN → 0).
#[inline]
fn speed_limit(max_speed: f64) -> f64 {
    if max_speed > 0.0 {
        max_speed
    } else {
        0.0
    }
}

/// Clip rounding overshoot of the speed limit; non-finite (only reachable
/// with invalid parameters, e.g. τ = 0) becomes zero.
#[inline]
fn finish<const D: usize>(
    v: nalgebra::SVector<f64, D>,
    max_speed: f64,
) -> Option<nalgebra::SVector<f64, D>> {
    if !v.iter().all(|c| c.is_finite()) {
        return None;
    }
    // Compare in units of a power of two near the larger of ‖v‖∞ and the
    // limit, so the squares can neither overflow nor underflow (a speed of
    // 1e-200 against a limit of 0 would otherwise pass as 0). The scalings
    // are exact, so nothing changes where the squares are normal numbers.
    let big = v.amax().max(max_speed);
    let unit = if big >= f64::MIN_POSITIVE {
        f64::from_bits(big.to_bits() & 0x7FF0_0000_0000_0000)
    } else if big > 0.0 {
        // Subnormal: in units of the smallest one, components are integers.
        f64::from_bits(1)
    } else {
        1.0
    };
    let speed_sq = (v / unit).norm_squared();
    let limit = max_speed / unit;
    if speed_sq > limit * limit {
        if max_speed == 0.0 {
            return Some(nalgebra::SVector::<f64, D>::zeros());
        }
        // = max_speed / ‖v‖, bit for bit (the scalings are exact).
        return Some(v * (limit / speed_sq.sqrt()));
    }
    Some(v)
}

/// The units one agent's ORCA problem is solved in: lengths in a power
/// of two of its radius, speeds of its speed limit, when these are more than
/// 2^8 from 1 m and 1 m/s (as the VO family's): the linear programs' fixed
/// tolerances (`EMPTY_TOL`, RVO2's `RVO_EPSILON` in the obstacles' covered
/// test) are then relative to the problem's scale. The change of units is
/// exact; ordinary problems keep units of 1 and their results bit for bit.
#[derive(Clone, Copy)]
struct Units {
    /// Metres per unit of length.
    length: f64,
    /// Metres per second per unit of speed.
    speed: f64,
    /// `1 / length` and `1 / speed` (exact: powers of two).
    inv_length: f64,
    inv_speed: f64,
}

impl Units {
    fn of<const D: usize>(agent: &PointAgent<D>) -> Units {
        let (mut length, mut speed) = (
            crate::units::unit(agent.radius),
            crate::units::unit(agent.max_speed),
        );
        // A time unit (length / speed) outside the normal range would make
        // the horizons 0 or infinite: stay in metres then.
        let time = length / speed;
        if !(time.is_normal() && (1.0 / time).is_normal()) {
            (length, speed) = (1.0, 1.0);
        }
        Units {
            length,
            speed,
            inv_length: 1.0 / length,
            inv_speed: 1.0 / speed,
        }
    }

    fn agent<const D: usize>(&self, a: &PointAgent<D>) -> PointAgent<D> {
        let (l, v) = (self.inv_length, self.inv_speed);
        PointAgent {
            position: a.position * l,
            velocity: a.velocity * v,
            pref_velocity: a.pref_velocity * v,
            radius: a.radius * l,
            max_speed: a.max_speed * v,
        }
    }

    fn neighbor<const D: usize>(&self, nb: &PointNeighbor<D>) -> PointNeighbor<D> {
        PointNeighbor {
            rel_position: nb.rel_position * self.inv_length,
            rel_velocity: nb.rel_velocity * self.inv_speed,
            radius: nb.radius * self.inv_length,
        }
    }

    /// 1 / `seconds`, in units of speed / length.
    fn inv_time(&self, seconds: f64) -> f64 {
        1.0 / seconds * (self.length / self.speed)
    }
}

/// Fill `scratch.lines` with `agent`'s half-planes in the units `u`
/// (`metres` is the agent in metres, `agent` in `u`), obstacle lines first
/// (their count is returned), then one per neighbour (given in metres) in
/// the given order; `scratch.edges` keeps the obstacle edges in range.
#[inline(always)]
fn build_lines(
    metres: &PointAgent<2>,
    agent: &PointAgent<2>,
    u: Units,
    neighbors: impl Iterator<Item = PointNeighbor<2>>,
    obstacles: &Obstacles,
    params: &OrcaParams,
    scratch: &mut OrcaScratch,
) -> usize {
    let lines = &mut scratch.lines;
    lines.clear();
    scratch.edges.clear();
    if !obstacles.is_empty() {
        let range = params.time_horizon_obst * speed_limit(metres.max_speed) + metres.radius;
        obstacles.nearby_edges(
            metres.position,
            range * range,
            &mut scratch.edges,
            &mut scratch.stack,
        );
        obstacles.push_lines(
            agent,
            metres.position,
            u.inv_length,
            u.inv_time(params.time_horizon_obst),
            &scratch.edges,
            lines,
        );
    }
    let n_hard = lines.len();
    let inv_tau = u.inv_time(params.time_horizon);
    let inv_dt = u.inv_time(params.dt);
    lines.extend(neighbors.map(|nb| agent_line(agent, &u.neighbor(&nb), inv_tau, inv_dt)));
    n_hard
}

/// The half-planes [`orca2`] solves for `agent`, for inspection (RVO2's
/// `getAgentORCALine` and obstacle neighbours).
#[derive(Clone, Debug, PartialEq)]
pub struct Constraints2 {
    /// Obstacle lines first, then one line per neighbour in the given order.
    pub lines: Vec<Line>,
    /// How many of `lines` come from obstacles.
    pub n_obstacle_lines: usize,
    /// The obstacle edges in range (first vertex index), nearest first.
    pub edges: Vec<u32>,
}

/// The constraints [`orca2`] builds for `agent` from the same inputs.
///
/// ```
/// use iavoid::agent::{PointAgent, PointNeighbor, Vector};
/// use iavoid::orca::{orca2_constraints, Obstacles, OrcaParams};
/// let agent = PointAgent::<2> {
///     position: Vector::<2>::zeros(),
///     velocity: Vector::<2>::new(1.0, 0.0),
///     pref_velocity: Vector::<2>::new(1.0, 0.0),
///     radius: 0.5,
///     max_speed: 2.0,
/// };
/// let nb = PointNeighbor::<2> {
///     rel_position: Vector::<2>::new(4.0, 0.0),
///     rel_velocity: Vector::<2>::new(-2.0, 0.0),
///     radius: 0.5,
/// };
/// let wall = vec![[2.0, -1.0], [2.0, 1.0]];
/// let obstacles = Obstacles::new(&[wall]).unwrap();
/// let c = orca2_constraints(&agent, &[nb], &obstacles, &OrcaParams::default());
/// assert_eq!((c.lines.len(), c.n_obstacle_lines, c.edges.len()), (2, 1, 1));
/// ```
pub fn orca2_constraints(
    agent: &PointAgent<2>,
    neighbors: &[PointNeighbor<2>],
    obstacles: &Obstacles,
    params: &OrcaParams,
) -> Constraints2 {
    let mut scratch = OrcaScratch::new();
    let u = Units::of(agent);
    let n_obstacle_lines = build_lines(
        agent,
        &u.agent(agent),
        u,
        neighbors.iter().copied(),
        obstacles,
        params,
        &mut scratch,
    );
    // Back in metres per second (exact: a power of two).
    for l in &mut scratch.lines {
        l.point *= u.speed;
    }
    Constraints2 {
        lines: scratch.lines,
        n_obstacle_lines,
        edges: scratch.edges.iter().map(|&(_, e)| e).collect(),
    }
}

/// ORCA 2D: new velocity for `agent` given its neighbours (nearest first) and
/// the static obstacles.
///
/// Obstacle edges are selected as RVO2 does: those within
/// `time_horizon_obst · max_speed + radius` of the agent with the agent on
/// their outside, nearest first. `threats` counts the constraints built
/// (obstacle + agent), `region_empty` says the constraints were infeasible
/// within the speed limit and the least-violation fallback ran, and
/// `threats_skipped` counts the constraints its result still violates (by
/// more than 1e-9 m/s).
///
/// ```
/// use iavoid::agent::{PointAgent, PointNeighbor, Vector};
/// use iavoid::orca::{orca2, Obstacles, OrcaParams, OrcaScratch};
/// // Head-on: a neighbour 4 m ahead coming at us, both at 1 m/s.
/// let agent = PointAgent::<2> {
///     position: Vector::<2>::zeros(),
///     velocity: Vector::<2>::new(1.0, 0.0),
///     pref_velocity: Vector::<2>::new(1.0, 0.0),
///     radius: 0.5,
///     max_speed: 2.0,
/// };
/// let nb = PointNeighbor::<2> {
///     rel_position: Vector::<2>::new(4.0, 0.0),
///     rel_velocity: Vector::<2>::new(-2.0, 0.0),
///     radius: 0.5,
/// };
/// let d = orca2(&agent, &[nb], &Obstacles::empty(), &OrcaParams::default(), &mut OrcaScratch::new());
/// assert_eq!(d.threats, 1);
/// assert!(d.velocity.y < 0.0); // swerves right, as RVO2 does
/// assert!(d.velocity.norm() <= 2.0);
/// ```
pub fn orca2(
    agent: &PointAgent<2>,
    neighbors: &[PointNeighbor<2>],
    obstacles: &Obstacles,
    params: &OrcaParams,
    scratch: &mut OrcaScratch,
) -> Decision<2> {
    orca2_from(agent, neighbors.iter().copied(), obstacles, params, scratch)
}

/// [`orca2`] on neighbours produced one by one (nearest first): a world
/// step builds each neighbour's relative state straight into its half-plane
/// instead of storing it first.
#[inline]
pub(crate) fn orca2_from(
    agent: &PointAgent<2>,
    neighbors: impl Iterator<Item = PointNeighbor<2>>,
    obstacles: &Obstacles,
    params: &OrcaParams,
    scratch: &mut OrcaScratch,
) -> Decision<2> {
    let metres = agent;
    let u = Units::of(metres);
    let agent = &u.agent(metres);
    let max_speed = speed_limit(agent.max_speed);
    let n_hard = build_lines(metres, agent, u, neighbors, obstacles, params, scratch);
    let lines = &mut scratch.lines;

    let mut v = V2::zeros();
    let fail = lp2::solve(lines, max_speed, agent.pref_velocity, false, &mut v);
    let region_empty = fail < lines.len();
    let mut skipped = 0;
    if region_empty {
        lp2::solve_least_violation(
            lines,
            n_hard,
            fail,
            max_speed,
            &mut v,
            &mut scratch.proj_lines,
        );
        skipped = lines
            .iter()
            .filter(|l| l.violation(v) > RELAXED_TOL)
            .count() as u32;
    }
    let threats = lines.len() as u32;
    match finish(v, max_speed) {
        Some(velocity) => Decision {
            velocity: crate::units::speed_to_metres(velocity, u.speed),
            threats,
            threats_skipped: skipped,
            region_empty,
        },
        None => Decision {
            velocity: V2::zeros(),
            threats,
            threats_skipped: threats,
            region_empty: true,
        },
    }
}

/// ORCA 3D without obstacles: RVO2-3D's half-spaces and linear programs
/// 1–4 ([`orca3_among`] with no bodies). Diagnostics as in [`orca2`].
///
/// ```
/// use iavoid::agent::{PointAgent, PointNeighbor, Vector};
/// use iavoid::orca::{orca3, OrcaParams, OrcaScratch};
/// let agent = PointAgent::<3> {
///     position: Vector::<3>::zeros(),
///     velocity: Vector::<3>::new(1.0, 0.0, 0.0),
///     pref_velocity: Vector::<3>::new(1.0, 0.0, 0.0),
///     radius: 0.5,
///     max_speed: 2.0,
/// };
/// let nb = PointNeighbor::<3> {
///     rel_position: Vector::<3>::new(4.0, 0.0, 0.0),
///     rel_velocity: Vector::<3>::new(-2.0, 0.0, 0.0),
///     radius: 0.5,
/// };
/// let d = orca3(&agent, &[nb], &OrcaParams::default(), &mut OrcaScratch::new());
/// assert!(d.velocity.y < 0.0); // exactly head-on: passes on the right (x × z = −y)
/// ```
pub fn orca3(
    agent: &PointAgent<3>,
    neighbors: &[PointNeighbor<3>],
    params: &OrcaParams,
    scratch: &mut OrcaScratch,
) -> Decision<3> {
    orca3_among(agent, neighbors, &Bodies::default(), params, scratch)
}

/// ORCA 3D among static convex bodies: one hard half-space per body in
/// range (`obstacle3`, horizon `time_horizon_obst`), first, then RVO2-3D's
/// agent half-spaces; the least-violation fallback relaxes only the agent
/// ones. Diagnostics as in [`orca2`].
///
/// ```
/// use iavoid::agent::{PointAgent, Vector};
/// use iavoid::orca::{orca3_among, Bodies, ConvexBody, OrcaParams, OrcaScratch};
/// // A wall 1 m ahead; flying at it at 2 m/s would touch it within τ.
/// let wall = ConvexBody::aabb([1.5, -5.0, -5.0], [2.0, 5.0, 5.0]).unwrap();
/// let agent = PointAgent::<3> {
///     position: Vector::<3>::zeros(),
///     velocity: Vector::<3>::new(2.0, 0.0, 0.0),
///     pref_velocity: Vector::<3>::new(2.0, 0.0, 0.0),
///     radius: 0.5,
///     max_speed: 2.0,
/// };
/// let d = orca3_among(&agent, &[], &Bodies::new(vec![wall]), &OrcaParams::default(), &mut OrcaScratch::new());
/// assert!((d.velocity.x - 0.1).abs() < 1e-12); // (1.5 − 0.5) / 10 s
/// ```
pub fn orca3_among(
    agent: &PointAgent<3>,
    neighbors: &[PointNeighbor<3>],
    bodies: &Bodies,
    params: &OrcaParams,
    scratch: &mut OrcaScratch,
) -> Decision<3> {
    // Solved in the agent's units (see `Units`); the bodies' half-spaces
    // are found in metres and only their points (velocities) converted.
    let metres = agent;
    let u = Units::of(metres);
    let agent = &u.agent(metres);
    let max_speed = speed_limit(agent.max_speed);
    let inv_tau = u.inv_time(params.time_horizon);
    let inv_dt = u.inv_time(params.dt);
    let planes = &mut scratch.planes;
    planes.clear();
    bodies.push_planes(
        metres.position,
        metres.radius,
        speed_limit(metres.max_speed),
        params.time_horizon_obst,
        params.dt,
        planes,
    );
    for p in planes.iter_mut() {
        p.point *= u.inv_speed;
    }
    let n_hard = planes.len();
    planes.extend(
        neighbors
            .iter()
            .map(|nb| agent_plane(agent, &u.neighbor(nb), inv_tau, inv_dt)),
    );

    let mut v = V3::zeros();
    let fail = lp3::solve(planes, max_speed, agent.pref_velocity, false, &mut v);
    let region_empty = fail < planes.len();
    let mut skipped = 0;
    if region_empty {
        lp3::solve_least_violation_keeping(
            planes,
            n_hard,
            fail,
            max_speed,
            &mut v,
            &mut scratch.proj_planes,
        );
        skipped = planes
            .iter()
            .filter(|p| p.violation(v) > RELAXED_TOL)
            .count() as u32;
    }
    let threats = planes.len() as u32;
    match finish(v, max_speed) {
        Some(velocity) => Decision {
            velocity: crate::units::speed_to_metres(velocity, u.speed),
            threats,
            threats_skipped: skipped,
            region_empty,
        },
        None => Decision {
            velocity: V3::zeros(),
            threats,
            threats_skipped: threats,
            region_empty: true,
        },
    }
}

#[cfg(test)]
mod tests;
