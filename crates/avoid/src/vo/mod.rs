//! VO, RVO and HRVO in 2D and VO/RVO in 3D, with clear-path selection
//! (thesis §6.2–6.3; HRVO after Snape et al. 2011).
//!
//! **Cones.** Each neighbour j gives a cone of velocities that would bring the
//! two discs/spheres (combined radius R = r_i + r_j) into contact if both kept
//! their velocities: axis along the relative position p = p_j − p_i,
//! half-angle asin(R/‖p‖), apex
//! - [`ConeKind::Vo`]: v_j (the agent avoids alone);
//! - [`ConeKind::Rvo`]: (v_i + v_j)/2 (each agent takes half);
//! - [`ConeKind::Hrvo`]: one edge of the VO and the other of the RVO, crossing
//!   at the apex, chosen so the agent keeps to the side of the RVO's centre
//!   line its velocity is already on (2D only).
//!
//! **HRVO against the authors' library** (snape/HRVO at 1a13e4d, built in
//! double precision; candidates, validity test and selection otherwise agree
//! decision for decision). The default ([`HrvoVariant::Paper`]) deviates
//! where the paper and the thesis's §6.2.3 define HRVO differently from the
//! library: (1) the side comes from the current velocities, det(p, v_i − v_j)
//! ("in accordance to the direction of v_i"), where the library uses both
//! agents' *preferred* velocities, which an agent observing its neighbours
//! cannot see; (2) on the second branch the library's apex has the opposite
//! sign and leaves the RVO edge (see `apex::hrvo`; tested: the apex lies on
//! both lines). The default fallback (3) takes the least-penetrating
//! candidate; the library takes the candidate whose first violated cone
//! comes latest. `hrvo_variant = "snape"` with `fallback = "snape"` is the
//! library's behaviour, for like-for-like comparisons.
//!
//! Cones are not truncated by a time horizon: the thesis's VO family (and its
//! reference code) uses untruncated cones, and so do we. Overlapping agents
//! (‖p‖ ≤ R) get a half-plane/half-space instead of a cone, like RVO2 and
//! HRVO: the allowed velocities separate the pair by the overlap within one
//! time step [`VoParams::dt`] (the agent's share: all of it for VO, half for
//! RVO/HRVO). Coincident agents (‖p‖ < 1e-12 m) take the direction of
//! v_i − v_j as the axis, or +x if that is zero too, so the output stays
//! finite.
//!
//! **Clear path.** The new velocity is the candidate closest to the preferred
//! velocity among those inside the speed limit and outside every cone
//! (outside up to [`INSIDE_TOLERANCE`]: a velocity on a cone's surface is a
//! grazing pass and counts as outside). In 2D the candidate set is complete —
//! the chosen velocity is the exact closest free velocity (module
//! `candidates2`); in 3D it is exact on single surfaces and approximate on
//! surface intersections (module `candidates3`). Candidates within a relative
//! 1e-9 of the best squared distance are tied; in 2D the one most to the
//! right of the preferred velocity wins (a right-hand rule: two mirror-image
//! agents, e.g. exactly head-on, then pass on consistent sides instead of by
//! rounding noise or by world coordinates), then the smallest coordinates.
//! In 3D "right" is taken about the world's +z (up) axis, which is the 2D
//! rule for horizontal motion; for vertical preferred velocities only the
//! coordinates break ties.
//! The choice is a function of the candidate set, so it does not depend on
//! the order of neighbours.
//! When no free candidate exists, [`VoParams::fallback`] decides.
//!
//! **Diagnostics** ([`Decision`]): `threats` = cones that contain the
//! preferred velocity clipped to the speed limit (neighbours that forced a
//! deviation); `threats_skipped` = cones the chosen velocity is inside of (0
//! unless the fallback ran); `region_empty` = no free candidate existed.
//!
//! **Input.** Inputs are assumed finite and validated by the caller (the batch
//! layer); a neighbour with a non-finite field is ignored, a non-finite
//! preferred velocity counts as zero and a non-positive or NaN speed limit as
//! zero, so the output is always finite with speed ≤ `max_speed`.

mod apex;
mod candidates2;
mod candidates3;
mod cone;
mod obstacle_cones;
mod select;

pub use crate::obstacle_features::OBSTACLE_HORIZON;
pub use apex::COINCIDENT_DISTANCE;
pub use candidates3::RING;
pub use cone::INSIDE_TOLERANCE;

use crate::agent::{Decision, PointAgent, PointNeighbor, Vector};
use crate::error::InvalidArgument;
use crate::obstacle_features::FeatureScratch;
use crate::orca::{Bodies, Obstacles};
use crate::params::{ParamValue, Params};
use crate::units::unit;
use apex::Base;
use cone::Cone;

/// Which cone apex to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConeKind {
    /// Apex at v_j (velocity obstacle).
    Vo,
    /// Apex at (v_i + v_j)/2 (reciprocal VO).
    Rvo,
    /// Hybrid reciprocal VO (Snape et al. 2011). 2D only: in 3D there is no
    /// left/right of the centre line and [`vo3`] runs it as [`ConeKind::Rvo`].
    Hrvo,
}

/// What to command when no candidate is free.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fallback {
    /// The candidate whose deepest penetration into any cone is least (ties
    /// by distance to the preferred velocity). Default.
    LeastPenetration,
    /// Zero velocity (what the thesis's reference code does).
    Stop,
    /// snape/HRVO's rule: with the cones in neighbour order (nearest first),
    /// the candidate whose first penetrated cone comes latest, i.e. that
    /// clears the longest run of nearest neighbours; among equals the one
    /// nearest the preferred velocity.
    Snape,
}

/// Which HRVO: the paper's (and the thesis's) or its authors' library's.
/// Only [`ConeKind::Hrvo`] reads it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HrvoVariant {
    /// Snape et al. 2011 and thesis §6.2.3: the side from the current
    /// velocities, det(p, v_i − v_j), and the apex where the VO and RVO
    /// edges cross. Default.
    Paper,
    /// snape/HRVO (at 1a13e4d, and its later versions): the side from the
    /// preferred velocities, det(p, v_i* − v_j*), and the opposite sign on the
    /// second branch, which moves that apex off the RVO edge (mirrored about
    /// v_j along the VO edge). The neighbours' preferred velocities are read
    /// where the caller knows them (a world step,
    /// [`avoid_world`](crate::batch::avoid_world)); elsewhere a neighbour's
    /// velocity stands in for its preferred velocity. For a like-for-like
    /// comparison with the library, pair it with [`Fallback::Snape`].
    Snape,
}

/// Parameters of the VO family.
///
/// ```
/// use iavoid::params::{ParamValue, Params};
/// use iavoid::vo::{ConeKind, Fallback, HrvoVariant, VoParams};
/// let mut p = VoParams::default();
/// assert_eq!((p.kind, p.dt, p.fallback), (ConeKind::Vo, 0.25, Fallback::LeastPenetration));
/// p.set("kind", &ParamValue::Str("hrvo".into())).unwrap();
/// p.set("fallback", &ParamValue::Str("stop".into())).unwrap();
/// assert_eq!((p.kind, p.fallback), (ConeKind::Hrvo, Fallback::Stop));
/// assert_eq!(p.hrvo_variant, HrvoVariant::Paper);
/// p.set("hrvo_variant", &ParamValue::Str("snape".into())).unwrap();
/// assert_eq!(p.hrvo_variant, HrvoVariant::Snape);
/// assert!(p.set("hrvo_variant", &ParamValue::Str("thesis".into())).is_err());
/// assert!(p.set("dt", &ParamValue::Float(0.0)).is_err());
/// assert!(p.set("time_horizon", &ParamValue::Float(5.0)).is_err());
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct VoParams {
    /// Which apex (`"kind"`: `"vo"`, `"rvo"`, `"hrvo"`). Default VO.
    pub kind: ConeKind,
    /// Time step (s, > 0; `"dt"`) in which overlapping agents are to separate.
    /// Default 0.25, the thesis's Δt (Table 6.1). Used only when agents
    /// overlap; a non-positive value is treated as 1e-9.
    pub dt: f64,
    /// What to do when no free candidate exists (`"fallback"`:
    /// `"least_penetration"`, `"stop"`, `"snape"`). Default least penetration.
    pub fallback: Fallback,
    /// HRVO's side rule and apex (`"hrvo_variant"`: `"paper"`, `"snape"`).
    /// Default the paper's; VO and RVO ignore it.
    pub hrvo_variant: HrvoVariant,
}

impl Default for VoParams {
    fn default() -> Self {
        VoParams {
            kind: ConeKind::Vo,
            dt: 0.25,
            fallback: Fallback::LeastPenetration,
            hrvo_variant: HrvoVariant::Paper,
        }
    }
}

impl Params for VoParams {
    fn set(&mut self, name: &str, value: &ParamValue) -> Result<(), InvalidArgument> {
        match name {
            "kind" => {
                self.kind = match value.choice(name)? {
                    "vo" => ConeKind::Vo,
                    "rvo" => ConeKind::Rvo,
                    "hrvo" => ConeKind::Hrvo,
                    other => {
                        return Err(InvalidArgument::new(
                            name,
                            format!("must be \"vo\", \"rvo\" or \"hrvo\", got {other:?}"),
                        ))
                    }
                }
            }
            "dt" => self.dt = value.positive(name, false)?,
            "fallback" => {
                self.fallback = match value.choice(name)? {
                    "least_penetration" => Fallback::LeastPenetration,
                    "stop" => Fallback::Stop,
                    "snape" => Fallback::Snape,
                    other => {
                        return Err(InvalidArgument::new(
                            name,
                            format!(
                            "must be \"least_penetration\", \"stop\" or \"snape\", got {other:?}"
                        ),
                        ))
                    }
                }
            }
            "hrvo_variant" => {
                self.hrvo_variant = match value.choice(name)? {
                    "paper" => HrvoVariant::Paper,
                    "snape" => HrvoVariant::Snape,
                    other => {
                        return Err(InvalidArgument::new(
                            name,
                            format!("must be \"paper\" or \"snape\", got {other:?}"),
                        ))
                    }
                }
            }
            _ => {
                return Err(InvalidArgument::new(
                    name,
                    format!("unknown VO parameter (known: {:?})", Self::names()),
                ))
            }
        }
        Ok(())
    }
    fn names() -> &'static [&'static str] {
        &["kind", "dt", "fallback", "hrvo_variant"]
    }
}

/// Reusable buffers for one thread's VO calls: once they have grown to the
/// largest neighbourhood seen, calls allocate nothing.
#[derive(Clone, Debug, Default)]
pub struct VoScratch {
    cones2: Vec<Cone<2>>,
    candidates2: Vec<Vector<2>>,
    cones3: Vec<Cone<3>>,
    candidates3: Vec<Vector<3>>,
    edges: Vec<(f64, u32)>,
    stack: Vec<(u32, bool)>,
    cells: FeatureScratch<3>,
    /// The neighbours' preferred velocities for the next 2D call, in
    /// neighbour order (set by [`note_neighbor_prefs`], consumed by it).
    neighbor_prefs: Vec<Vector<2>>,
}

/// Before one agent's decision in a world step: stores its neighbours'
/// preferred velocities (`found`: the neighbour search's `(distance², j)`;
/// `prefs`: the world's flat `N·D` preferred velocities, agent `j` at
/// `first + j`) when `params` are HRVO's with [`HrvoVariant::Snape`], the only
/// rule that reads them; otherwise does nothing. The next [`vo2_among`] call
/// uses and clears them.
pub(crate) fn note_neighbor_prefs<const D: usize>(
    params: &VoParams,
    found: &[(f64, u32)],
    prefs: &[f64],
    first: usize,
    scratch: &mut VoScratch,
) {
    if D != 2 || params.kind != ConeKind::Hrvo || params.hrvo_variant != HrvoVariant::Snape {
        return;
    }
    scratch.neighbor_prefs.clear();
    scratch.neighbor_prefs.extend(found.iter().map(|&(_, j)| {
        let k = (first + j as usize) * D;
        Vector::<2>::new(prefs[k], prefs[k + 1])
    }));
}

/// VO / RVO / HRVO in 2D: the new velocity for `agent` given its neighbours.
///
/// Head-on at 2 m/s, the neighbour 4 m ahead coming at 2 m/s, radii 0.5:
/// the VO's apex is v_j = (−2, 0), half-angle asin(1/4); the preferred
/// velocity (2, 0) is inside it, so the agent turns to an edge.
///
/// ```
/// use iavoid::agent::{PointAgent, PointNeighbor, Vector};
/// use iavoid::vo::{vo2, VoParams, VoScratch};
/// let agent = PointAgent::<2> {
///     position: Vector::<2>::zeros(),
///     velocity: Vector::<2>::new(2.0, 0.0),
///     pref_velocity: Vector::<2>::new(2.0, 0.0),
///     radius: 0.5,
///     max_speed: 4.0,
/// };
/// let j = PointNeighbor::<2> {
///     rel_position: Vector::<2>::new(4.0, 0.0),
///     rel_velocity: Vector::<2>::new(-4.0, 0.0),
///     radius: 0.5,
/// };
/// let d = vo2(&agent, &[j], &VoParams::default(), &mut VoScratch::default());
/// assert_eq!((d.threats, d.threats_skipped, d.region_empty), (1, 0, false));
/// // On an edge: the angle of v − v_j from the axis is the half-angle.
/// let rel = d.velocity - Vector::<2>::new(-2.0, 0.0);
/// assert!((rel.y.abs() / rel.norm() - 0.25).abs() < 1e-12);
/// assert!(d.velocity.norm() <= 4.0);
/// ```
pub fn vo2(
    agent: &PointAgent<2>,
    neighbors: &[PointNeighbor<2>],
    params: &VoParams,
    scratch: &mut VoScratch,
) -> Decision<2> {
    vo2_among(agent, neighbors, &Obstacles::empty(), params, scratch)
}

/// [`vo2`] among static polygon obstacles: one cone per edge in range that
/// faces the agent, apex at the zero velocity for every kind (module
/// `obstacle_cones`).
///
/// ```
/// use iavoid::agent::{PointAgent, Vector};
/// use iavoid::orca::Obstacles;
/// use iavoid::vo::{vo2_among, VoParams, VoScratch};
/// // A wall 3 m ahead across the path: the agent turns along it.
/// let wall = Obstacles::new(&[vec![[3.0, -2.0], [3.0, 2.0]]]).unwrap();
/// let agent = PointAgent::<2> {
///     position: Vector::<2>::zeros(),
///     velocity: Vector::<2>::new(1.0, 0.0),
///     pref_velocity: Vector::<2>::new(1.0, 0.0),
///     radius: 0.5,
///     max_speed: 2.0,
/// };
/// let d = vo2_among(&agent, &[], &wall, &VoParams::default(), &mut VoScratch::default());
/// assert_eq!((d.threats, d.region_empty), (1, false));
/// assert!(d.velocity.y.abs() > 0.0);
/// ```
pub fn vo2_among(
    agent: &PointAgent<2>,
    neighbors: &[PointNeighbor<2>],
    obstacles: &Obstacles,
    params: &VoParams,
    scratch: &mut VoScratch,
) -> Decision<2> {
    let base = base(params.kind);
    let (metres, dt_seconds) = (agent, usable_dt(params.dt));
    let u = Units::of(agent);
    let (agent, dt) = (&u.agent(agent), usable_dt(u.dt(params.dt)));
    scratch.cones2.clear();
    let prefs = std::mem::take(&mut scratch.neighbor_prefs);
    let library = params.hrvo_variant == HrvoVariant::Snape;
    for (k, nb) in neighbors.iter().enumerate().filter(|(_, nb)| is_finite(nb)) {
        let nb = &u.neighbor(nb);
        let c = apex::cone(&agent.velocity, agent.radius, nb, base, dt);
        let c = if params.kind == ConeKind::Hrvo {
            let v_j = agent.velocity + nb.rel_velocity;
            let side = if library {
                // In these units; a missing or non-finite one: v_j.
                let pref_j = prefs
                    .get(k)
                    .map(|p| p / u.speed)
                    .filter(|p| p.iter().all(|x| x.is_finite()))
                    .unwrap_or(v_j);
                agent.pref_velocity - pref_j
            } else {
                agent.velocity - v_j
            };
            apex::hrvo(&c, &agent.velocity, &v_j, &side, library)
        } else {
            c
        };
        scratch.cones2.push(c);
    }
    scratch.neighbor_prefs = prefs;
    scratch.neighbor_prefs.clear();
    let n_agent_cones = scratch.cones2.len();
    // Obstacles are in metres: their cones are found there, then only the
    // apex (a velocity) changes units.
    obstacle_cones::push_edges(
        metres,
        obstacles,
        dt_seconds,
        &mut scratch.edges,
        &mut scratch.stack,
        &mut scratch.cones2,
    );
    u.cones(&mut scratch.cones2[n_agent_cones..]);
    let d = solve(
        &scratch.cones2,
        agent,
        params.fallback,
        &mut scratch.candidates2,
        candidates2::collect,
        |pref, c| -apex::det(pref, c),
    );
    u.back(obstacle_cones::keep_clear(
        d,
        &scratch.cones2,
        n_agent_cones,
        &scratch.candidates2,
        &agent.pref_velocity,
    ))
}

/// VO in 3D: the new velocity for `agent` given its neighbours.
///
/// The thesis has no 3D RVO/HRVO (its code ran them as VO). Here
/// [`ConeKind::Rvo`] uses the reciprocal apex (v_i + v_j)/2, which is
/// well-defined in 3D, and [`ConeKind::Hrvo`] runs as RVO (HRVO's side rule
/// needs a plane). The candidate set is described in module `candidates3`.
///
/// ```
/// use iavoid::agent::{PointAgent, PointNeighbor, Vector};
/// use iavoid::vo::{vo3, VoParams, VoScratch};
/// let agent = PointAgent::<3> {
///     position: Vector::<3>::zeros(),
///     velocity: Vector::<3>::new(2.0, 0.0, 0.0),
///     pref_velocity: Vector::<3>::new(2.0, 0.0, 0.0),
///     radius: 0.5,
///     max_speed: 4.0,
/// };
/// // A neighbour hovering 4 m ahead, 0.5 m above the line.
/// let j = PointNeighbor::<3> {
///     rel_position: Vector::<3>::new(4.0, 0.0, 0.5),
///     rel_velocity: Vector::<3>::new(-2.0, 0.0, 0.0),
///     radius: 0.5,
/// };
/// let d = vo3(&agent, &[j], &VoParams::default(), &mut VoScratch::default());
/// assert_eq!((d.threats, d.region_empty), (1, false));
/// // It dips below rather than turning sideways: the nearest way out.
/// assert!(d.velocity.z < 0.0 && d.velocity.y.abs() < 1e-12);
/// ```
pub fn vo3(
    agent: &PointAgent<3>,
    neighbors: &[PointNeighbor<3>],
    params: &VoParams,
    scratch: &mut VoScratch,
) -> Decision<3> {
    vo3_among(agent, neighbors, &Bodies::default(), params, scratch)
}

/// [`vo3`] among static convex bodies: conservative circular cones, one per
/// cell of each body's surface in range, apex at the zero velocity (module `obstacle_cones`).
pub fn vo3_among(
    agent: &PointAgent<3>,
    neighbors: &[PointNeighbor<3>],
    bodies: &Bodies,
    params: &VoParams,
    scratch: &mut VoScratch,
) -> Decision<3> {
    let base = base(params.kind);
    let (metres, dt_seconds) = (agent, usable_dt(params.dt));
    let u = Units::of(agent);
    let (agent, dt) = (&u.agent(agent), usable_dt(u.dt(params.dt)));
    scratch.cones3.clear();
    for nb in neighbors.iter().filter(|nb| is_finite(nb)) {
        let nb = &u.neighbor(nb);
        scratch
            .cones3
            .push(apex::cone(&agent.velocity, agent.radius, nb, base, dt));
    }
    let n_agent_cones = scratch.cones3.len();
    obstacle_cones::push_bodies(
        metres,
        bodies,
        dt_seconds,
        &mut scratch.cells,
        &mut scratch.cones3,
    );
    u.cones(&mut scratch.cones3[n_agent_cones..]);
    let d = solve(
        &scratch.cones3,
        agent,
        params.fallback,
        &mut scratch.candidates3,
        candidates3::collect,
        |pref, c| -(pref.x * c.y - pref.y * c.x),
    );
    u.back(obstacle_cones::keep_clear(
        d,
        &scratch.cones3,
        n_agent_cones,
        &scratch.candidates3,
        &agent.pref_velocity,
    ))
}

/// Lengths and speeds of one agent's problem outside `2^±UNIT_WINDOW` of
/// 1 m and 1 m/s are solved in units of its radius and speed limit (powers
/// of two, so the change of units is exact): the fixed tolerances
/// ([`INSIDE_TOLERANCE`]'s `1 +`, [`COINCIDENT_DISTANCE`], the tie window)
/// are then relative to the problem's scale, and a world scaled by any factor
/// gets the scaled velocities. Ordinary problems keep units of 1 (unchanged).
/// Static obstacles stay in metres: their cones (apex, axis, half-angle) are
/// built there and only the apex, a velocity, is converted. The window and
/// the units are `crate::units::unit`'s (ORCA solves in the same units).
#[derive(Clone, Copy)]
struct Units {
    /// Metres per unit of length.
    length: f64,
    /// Metres per second per unit of speed.
    speed: f64,
}

impl Units {
    /// The units of `agent`'s problem.
    fn of<const D: usize>(agent: &PointAgent<D>) -> Units {
        Units {
            length: unit(agent.radius),
            speed: unit(agent.max_speed),
        }
    }

    fn agent<const D: usize>(&self, a: &PointAgent<D>) -> PointAgent<D> {
        let (l, v) = (1.0 / self.length, 1.0 / self.speed);
        PointAgent {
            position: a.position * l,
            velocity: a.velocity * v,
            pref_velocity: a.pref_velocity * v,
            radius: a.radius * l,
            max_speed: a.max_speed * v,
        }
    }

    fn neighbor<const D: usize>(&self, nb: &PointNeighbor<D>) -> PointNeighbor<D> {
        let (l, v) = (1.0 / self.length, 1.0 / self.speed);
        PointNeighbor {
            rel_position: nb.rel_position * l,
            rel_velocity: nb.rel_velocity * v,
            radius: nb.radius * l,
        }
    }

    /// A time step in units of length / speed.
    fn dt(&self, dt: f64) -> f64 {
        dt * self.speed / self.length
    }

    /// Cones built in metres (obstacles'), in these units: the apex is a
    /// velocity; axis and half-angle have no unit.
    fn cones<const D: usize>(&self, cones: &mut [cone::Cone<D>]) {
        let v = 1.0 / self.speed;
        for c in cones {
            c.apex *= v;
        }
    }

    fn back<const D: usize>(&self, mut d: Decision<D>) -> Decision<D> {
        d.velocity = crate::units::speed_to_metres(d.velocity, self.speed);
        d
    }
}

/// The velocity nearest `decision.velocity` outside every static obstacle's
/// velocity obstacle (VO's clear path with no neighbours and the decision as
/// the preferred velocity): how a method without cones of its own (VS)
/// treats the obstacles as static velocity obstacles. The decision's counts
/// gain the obstacles its velocity would have entered.
///
/// ```
/// use iavoid::agent::{Decision, PointAgent, Vector};
/// use iavoid::orca::Obstacles;
/// use iavoid::vo::{clear_of_obstacles2, VoScratch};
/// let wall = Obstacles::new(&[vec![[3.0, -2.0], [3.0, 2.0]]]).unwrap();
/// let agent = PointAgent::<2> {
///     position: Vector::<2>::zeros(),
///     velocity: Vector::<2>::new(1.0, 0.0),
///     pref_velocity: Vector::<2>::new(1.0, 0.0),
///     radius: 0.5,
///     max_speed: 2.0,
/// };
/// let into_it = Decision::free(Vector::<2>::new(1.0, 0.0));
/// let d = clear_of_obstacles2(&agent, into_it, &wall, 0.25, &mut VoScratch::default());
/// assert_eq!(d.threats, 1);
/// assert!(d.velocity.y.abs() > 0.0);
/// ```
pub fn clear_of_obstacles2(
    agent: &PointAgent<2>,
    decision: Decision<2>,
    obstacles: &Obstacles,
    dt: f64,
    scratch: &mut VoScratch,
) -> Decision<2> {
    if !obstacles.has_polygons() {
        return decision;
    }
    let a = PointAgent {
        pref_velocity: decision.velocity,
        ..*agent
    };
    let params = VoParams {
        dt,
        ..VoParams::default()
    };
    merge(decision, vo2_among(&a, &[], obstacles, &params, scratch))
}

/// [`clear_of_obstacles2`] among 3D convex bodies.
pub fn clear_of_obstacles3(
    agent: &PointAgent<3>,
    decision: Decision<3>,
    bodies: &Bodies,
    dt: f64,
    scratch: &mut VoScratch,
) -> Decision<3> {
    if bodies.is_empty() {
        return decision;
    }
    let a = PointAgent {
        pref_velocity: decision.velocity,
        ..*agent
    };
    let params = VoParams {
        dt,
        ..VoParams::default()
    };
    merge(decision, vo3_among(&a, &[], bodies, &params, scratch))
}

fn merge<const D: usize>(d: Decision<D>, clear: Decision<D>) -> Decision<D> {
    Decision {
        velocity: clear.velocity,
        threats: d.threats + clear.threats,
        threats_skipped: d.threats_skipped + clear.threats_skipped,
        region_empty: d.region_empty || clear.region_empty,
    }
}

fn base(kind: ConeKind) -> Base {
    match kind {
        ConeKind::Vo => Base::Velocity,
        ConeKind::Rvo | ConeKind::Hrvo => Base::Reciprocal,
    }
}

fn usable_dt(dt: f64) -> f64 {
    if dt > 1e-9 {
        dt
    } else {
        1e-9
    }
}

fn is_finite<const D: usize>(nb: &PointNeighbor<D>) -> bool {
    nb.radius.is_finite()
        && nb.rel_position.iter().all(|x| x.is_finite())
        && nb.rel_velocity.iter().all(|x| x.is_finite())
}

/// The shared clear-path step: keep the preferred velocity when it is free,
/// else build the candidates and select.
fn solve<const D: usize>(
    cones: &[Cone<D>],
    agent: &PointAgent<D>,
    fallback: Fallback,
    candidates: &mut Vec<Vector<D>>,
    collect: fn(&[Cone<D>], &Vector<D>, f64, &mut Vec<Vector<D>>),
    side: select::Side<D>,
) -> Decision<D> {
    let max_speed = if agent.max_speed > 0.0 {
        agent.max_speed
    } else {
        0.0
    };
    let pref = if agent.pref_velocity.iter().all(|x| x.is_finite()) {
        agent.pref_velocity
    } else {
        Vector::<D>::zeros()
    };
    let wanted = select::clip(&pref, max_speed);
    let threats = select::penetrated(cones, &wanted);
    if threats == 0 {
        return Decision::free(wanted);
    }
    collect(cones, &pref, max_speed, candidates);
    select::select(candidates, cones, &pref, fallback, threats, side)
}
