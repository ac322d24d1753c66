//! Vector Sharing (thesis §6.5.6, after its reference 187): Interval
//! Avoidance's construction on point estimates.
//!
//! Per neighbour `j`, with `p = p_j − p_i` and `v = v_j − v_i` (so `j`
//! approaches along `v`):
//!
//! - `τ = −(p·v)/(v·v)`, the time of closest approach (eq. 6.11); `j` is a
//!   threat when `0 ≤ τ ≤ tau_max` and `r_res > 0`;
//! - `r_m = p − (p·v̂)v̂ = p + vτ`, the vector **from i to j** at closest
//!   approach (eqs. 6.10 / 7.2; for `v = 0`, `r_m = p`);
//! - `r_safe = r_i + s_f·r_j` (eq. 6.12), `r_res = r_safe − ‖r_m‖` (eq. 6.13);
//! - the correction direction `d̂` points **away** from `j`'s closest-approach
//!   point, `d̂ = −r_m/‖r_m‖` (eq. 6.16's `r̂_m` with the sign that increases
//!   the miss distance; the reference code uses `unit(−r_m)` too). When
//!   `‖r_m‖` is negligible (head-on) the side is ambiguous and
//!   [`Side`] decides, along `±(up × v̂)` (see [`crate::ia`]);
//! - `r_vsi = share·max(r_res, 0)·d̂` (eq. 6.16), `U = v_i·τ + r_vsi`
//!   (eq. 6.17), with `τ` clipped to `[dt, tau_max]`;
//! - the region point per [`Region`]: heading `U/‖U‖·‖v_pref‖`, position `U`,
//!   velocity `v_i + r_vsi/τ`.
//!
//! Several threats: a point region cannot be intersected, so by default the
//! nearest threat decides and the others count as skipped — exactly what IA's
//! prioritised intersection does when every box has zero width (the property
//! the IA tests check). [`Combine::MinDeviation`] instead takes the threat
//! point closest to `v_pref` (the thesis's reference code).

use crate::agent::{Decision, PointAgent, PointNeighbor, Vector};
use crate::error::InvalidArgument;
use crate::ia::geom::{actuate, heading, left_of, unit};
use crate::ia::options::{GUARD_NAMES, IA_NAMES};
use crate::ia::{IaParams, Region, Share, Side};
use crate::params::{ParamValue, Params};

/// How several threats' points are combined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Combine {
    /// The nearest threat (smallest `‖p‖`, ties by index) decides (IA's
    /// proximity priority on zero-width boxes).
    Nearest,
    /// The threat point closest to the preferred velocity (reference code).
    MinDeviation,
}

/// Vector Sharing parameters: IA's construction parameters ([`IaParams`],
/// same meanings and defaults; `selection` only feeds the
/// [`Side::Selection`] rule, a point needs no selection) and how threats
/// combine.
///
/// ```
/// use iavoid::params::{ParamValue, Params};
/// use iavoid::vs::{Combine, VsParams};
/// let mut p = VsParams::default();
/// p.set("combine", &ParamValue::Str("min_deviation".into())).unwrap();
/// p.set("share", &ParamValue::Str("half".into())).unwrap();
/// assert_eq!(p.combine, Combine::MinDeviation);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct VsParams {
    /// The construction parameters shared with IA.
    pub core: IaParams,
    /// How several threats combine.
    pub combine: Combine,
}

impl Default for VsParams {
    fn default() -> Self {
        VsParams::from_ia(&IaParams::thesis())
    }
}

impl VsParams {
    /// The VS parameters matching IA's `p` (nearest-threat combination).
    pub fn from_ia(p: &IaParams) -> Self {
        VsParams {
            core: p.clone(),
            combine: Combine::Nearest,
        }
    }
}

impl Params for VsParams {
    fn set(&mut self, name: &str, value: &ParamValue) -> Result<(), InvalidArgument> {
        if name != "combine" {
            if GUARD_NAMES.contains(&name) {
                return Err(InvalidArgument::new(
                    name,
                    format!("unknown parameter (known: {})", Self::names().join(", ")),
                ));
            }
            return self.core.set(name, value);
        }
        self.combine = match value.choice(name)? {
            "nearest" => Combine::Nearest,
            "min_deviation" => Combine::MinDeviation,
            s => {
                return Err(InvalidArgument::new(
                    name,
                    format!("must be \"nearest\" or \"min_deviation\", got {s:?}"),
                ))
            }
        };
        Ok(())
    }
    fn names() -> &'static [&'static str] {
        static NAMES: std::sync::OnceLock<Vec<&'static str>> = std::sync::OnceLock::new();
        NAMES
            .get_or_init(|| {
                let mut v = IA_NAMES.to_vec();
                v.push("combine");
                v
            })
            .as_slice()
    }
}

/// Reusable buffers for one thread's VS calls (none are needed: VS keeps
/// only the best threat so far).
#[derive(Clone, Debug, Default)]
pub struct VsScratch {}

/// What VS computes for one neighbour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VsNeighbor<const D: usize> {
    /// Time of closest approach (unclipped; `NaN`-free: `0` when `v = 0`).
    pub tau: f64,
    /// Miss vector `r_m` (from i to j at closest approach).
    pub miss: Vector<D>,
    /// `r_res = r_safe − ‖r_m‖`.
    pub resolution: f64,
    /// Correction `r_vsi`.
    pub correction: Vector<D>,
    /// The region point (velocity for heading/velocity, position for position).
    pub region: Vector<D>,
    /// Judged a threat.
    pub threat: bool,
    /// A threat only through the hold-course rule (zero correction).
    pub held: bool,
}

/// Relative miss `‖r_m‖` this small (against `‖p‖ + r_safe`) leaves the side
/// of passing ambiguous.
const AMBIGUOUS: f64 = 1e-9;

/// `(τ, r_m, r_res, threat)` for relative position `p` and velocity `v`.
fn closest_approach<const D: usize>(
    p: &Vector<D>,
    v: &Vector<D>,
    r_safe: f64,
    horizon: f64,
) -> (f64, Vector<D>, f64, bool) {
    let vv = v.dot(v);
    let (tau, miss) = if vv > 0.0 {
        let vh = v / vv.sqrt();
        (-p.dot(v) / vv, p - vh * p.dot(&vh))
    } else {
        // Constant separation: every instant is a closest approach.
        (0.0, *p)
    };
    let resolution = r_safe - miss.norm();
    let threat = (0.0..=horizon).contains(&tau) && resolution > 0.0;
    (tau, miss, resolution, threat)
}

/// The VS construction for one neighbour (`params`: the shared IA
/// parameters).
pub fn vs_neighbor<const D: usize>(
    agent: &PointAgent<D>,
    nb: &PointNeighbor<D>,
    params: &IaParams,
) -> VsNeighbor<D> {
    let p = nb.rel_position;
    let v = nb.rel_velocity;
    let r_safe = agent.radius + params.safety_factor * nb.radius;
    let (tau, miss, resolution, mut threat) = closest_approach(&p, &v, r_safe, params.tau_max);
    // Hold course when the preferred velocity would bring the conflict back.
    let held = !threat
        && params.hold
        && closest_approach(
            &p,
            &(v + (agent.velocity - agent.pref_velocity) * 2.0),
            r_safe,
            params.tau_max,
        )
        .3
        && (0.0..=params.tau_max).contains(&tau);
    threat |= held;
    let mut out = VsNeighbor {
        tau,
        miss,
        resolution,
        correction: Vector::<D>::zeros(),
        region: Vector::<D>::zeros(),
        threat,
        held,
    };
    if !threat {
        return out;
    }
    let dir = correction_direction(agent, &p, &v, &miss, r_safe, params);
    let share = match params.share {
        Share::Half => 0.5,
        Share::Full => 1.0,
        Share::Thesis | Share::Span => {
            let ni = agent.velocity.norm();
            let nj = (agent.velocity + v).norm();
            let s = if ni + nj > 0.0 { nj / (ni + nj) } else { 0.5 };
            if params.share == Share::Span {
                0.5 * (s + 1.0)
            } else {
                s
            }
        }
    };
    let res = if held {
        0.0
    } else if params.clip_resolution {
        resolution.max(0.0)
    } else {
        resolution
    };
    let correction = dir * (share * res);
    let (floor, top) = params.tau_clip();
    let tau_c = tau.clamp(floor, top);
    let displacement = agent.velocity * tau_c + correction;
    let speed = agent.pref_velocity.norm();
    out.correction = correction;
    out.region = match params.region {
        Region::Position => displacement,
        Region::Heading => unit(&displacement).map_or(Vector::<D>::zeros(), |u| u * speed),
        Region::Velocity => agent.velocity + correction / tau_c,
    };
    out
}

/// The unit correction direction: away from the closest-approach point, or
/// by the side rule when that point is (nearly) on the agent.
fn correction_direction<const D: usize>(
    agent: &PointAgent<D>,
    p: &Vector<D>,
    v: &Vector<D>,
    miss: &Vector<D>,
    r_safe: f64,
    params: &IaParams,
) -> Vector<D> {
    let m = miss.norm();
    if m > AMBIGUOUS * (p.norm() + r_safe.abs()) {
        return -miss / m;
    }
    // Ambiguous side. The base direction of approach: v̂; for v = 0 step
    // straight away from j; for coincident, co-moving agents, the reverse of
    // the own heading (so "right" is the agent's right).
    if let (Side::Altitude, true) = (params.side, D == 3 && p[2] != 0.0) {
        let mut e = Vector::<D>::zeros();
        e[2] = -p[2].signum();
        return e;
    }
    let approach = match unit(v) {
        Some(a) => a,
        None => match unit(p) {
            Some(ph) => return -ph,
            None => -heading(&agent.velocity, &agent.pref_velocity),
        },
    };
    let lateral = unit(&left_of(&approach)).unwrap_or_else(|| {
        let mut e = Vector::<D>::zeros();
        e[1] = 1.0;
        e
    });
    let right = match params.side.resolve(params.selection) {
        Side::Right | Side::Selection | Side::Altitude => true,
        Side::Left => false,
        Side::Estimate => (-miss).dot(&lateral) >= 0.0,
    };
    if right {
        lateral
    } else {
        -lateral
    }
}

/// Vector Sharing in D dimensions (D = 2 or 3): the new velocity for `agent`.
///
/// ```
/// use iavoid::agent::{PointAgent, PointNeighbor, Vector};
/// use iavoid::vs::{vs, VsParams, VsScratch};
/// // Head-on at 4 m/s closing speed, 15 m apart: the agent turns right (−y).
/// let agent = PointAgent::<2> {
///     position: Vector::<2>::new(-7.5, 0.0),
///     velocity: Vector::<2>::new(2.0, 0.0),
///     pref_velocity: Vector::<2>::new(2.0, 0.0),
///     radius: 0.5,
///     max_speed: 4.0,
/// };
/// let nb = PointNeighbor::<2> {
///     rel_position: Vector::<2>::new(15.0, 0.0),
///     rel_velocity: Vector::<2>::new(-4.0, 0.0),
///     radius: 0.5,
/// };
/// let d = vs(&agent, &[nb], &VsParams::default(), &mut VsScratch::default());
/// assert_eq!(d.threats, 1);
/// assert!(d.velocity[1] < 0.0 && d.velocity.norm() <= 4.0);
/// ```
pub fn vs<const D: usize>(
    agent: &PointAgent<D>,
    neighbors: &[PointNeighbor<D>],
    params: &VsParams,
    scratch: &mut VsScratch,
) -> Decision<D> {
    vs_among(agent, neighbors, &[], params, scratch)
}

/// [`vs`] with static obstacles: `statics` are neighbours at rest (the
/// pieces of [`crate::obstacle_features`]) for which the agent takes the
/// whole correction (share 1: an obstacle does not move aside); otherwise
/// they are threats like any neighbour and compete for the decision by the
/// same rule.
///
/// ```
/// use iavoid::agent::{PointAgent, PointNeighbor, Vector};
/// use iavoid::vs::{vs_among, VsParams, VsScratch};
/// let agent = PointAgent::<2> {
///     position: Vector::<2>::zeros(),
///     velocity: Vector::<2>::new(1.0, 0.0),
///     pref_velocity: Vector::<2>::new(1.0, 0.0),
///     radius: 0.5,
///     max_speed: 2.0,
/// };
/// // A point of a wall 3 m ahead, 0.2 m left of the path.
/// let wall = PointNeighbor::<2> {
///     rel_position: Vector::<2>::new(3.0, 0.2),
///     rel_velocity: Vector::<2>::new(-1.0, 0.0),
///     radius: 0.0,
/// };
/// let d = vs_among(&agent, &[], &[wall], &VsParams::default(), &mut VsScratch::default());
/// assert_eq!(d.threats, 1);
/// assert!(d.velocity.y < 0.0); // away from it
/// ```
pub fn vs_among<const D: usize>(
    agent: &PointAgent<D>,
    neighbors: &[PointNeighbor<D>],
    statics: &[PointNeighbor<D>],
    params: &VsParams,
    _scratch: &mut VsScratch,
) -> Decision<D> {
    const { assert!(D >= 2, "VS needs at least two dimensions") };
    let fixed = IaParams {
        share: Share::Full,
        ..params.core.clone()
    };
    let all = || {
        neighbors
            .iter()
            .map(|nb| (nb, &params.core))
            .chain(statics.iter().map(|nb| (nb, &fixed)))
    };
    let speed = agent.pref_velocity.norm();
    let point_of = |n: &VsNeighbor<D>| match params.core.region {
        Region::Position => unit(&n.region).map_or(Vector::<D>::zeros(), |u| u * speed),
        _ => n.region,
    };
    let mut threats = 0u32;
    // ((held, key), index, region point, velocity point) of the deciding
    // threat: real threats before held ones, then by key, then by index (IA's
    // order).
    let mut best: Option<((bool, f64), usize, Vector<D>, Vector<D>)> = None;
    for (k, (nb, core)) in all().enumerate() {
        let n = vs_neighbor(agent, nb, core);
        if !n.threat {
            continue;
        }
        threats += 1;
        let point = point_of(&n);
        let key = match params.combine {
            Combine::Nearest => nb.rel_position.norm(),
            Combine::MinDeviation => (point - agent.pref_velocity).norm(),
        };
        if best.is_none_or(|(b, ..)| (n.held, key) < b) {
            best = Some(((n.held, key), k, n.region, point));
        }
    }
    // Threats whose region point equals the deciding one (to rounding) are
    // honoured, not skipped, as IA's intersection of overlapping zero-width
    // boxes (compared in the region's own space, as IA intersects).
    let mut honoured = u32::from(threats > 0);
    if let (Some((_, bi, br, _)), true) = (best, threats > 1) {
        let scale = 1.0 + br.norm();
        for (k, (nb, core)) in all().enumerate() {
            let n = vs_neighbor(agent, nb, core);
            if k != bi && n.threat && (n.region - br).norm() <= 1e-12 * scale {
                honoured += 1;
            }
        }
    }
    let reach = params.core.max_accel.map(|a| {
        let w = Vector::<D>::repeat(a * params.core.dt);
        (agent.velocity - w, agent.velocity + w)
    });
    let wanted = best.map_or(agent.pref_velocity, |b| b.3);
    let velocity = actuate(wanted, reach, agent.max_speed);
    let m = Vector::<D>::repeat(agent.max_speed.max(0.0));
    let inside = wanted.iter().zip(m.iter()).all(|(x, m)| x.abs() <= *m)
        && reach.is_none_or(|(lo, hi)| (0..D).all(|k| lo[k] <= wanted[k] && wanted[k] <= hi[k]));
    Decision {
        velocity,
        threats,
        threats_skipped: threats - honoured,
        region_empty: threats > 0 && !inside,
    }
}
