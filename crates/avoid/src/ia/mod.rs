//! Interval Avoidance (thesis §6.5, ch. 7, Algorithm 2), dimension-generic
//! (`D` = 2 or 3), in rigorous interval arithmetic ([`iavoid_interval`]).
//!
//! # Conventions
//! In the agent's world-aligned frame (ENU: `z` up in 3D), per neighbour `j`:
//! `[p] ∋ p_j − p_i`, `[v] ∋ v_j − v_i`, `[r_j] ∋ r_j`; the agent's own
//! velocity box `[v_i]`. So `j` moves relative to `i` along `[v]`, and
//!
//! - `[τ] = −([p]·[v]) / ([v]·[v])` (eq. 6.11): positive while `j` closes in.
//!   A `[v]` box containing 0 gives an unbounded `[τ]`; `v ≡ 0` gives the
//!   entire line (the separation never changes).
//! - `[r_m]`, the miss vector **from i to j** at closest approach
//!   (`r_m = p + vτ`): in 2D eq. 6.10, `[r_m] = [s]·rot_cw([v̂])` with the
//!   signed miss `[s] = det([p], [v])/‖[v]‖` (eq. 6.9's `r̂_m = rot_cw(v̂)`);
//!   in 3D eq. 7.2, `[r_m] = [p] − ([p]·[v̂])[v̂]`.
//! - `[r_safe] = r_i + s_f·[r_j]` (eq. 6.12); `[r_res] = [r_safe] − ‖[r_m]‖`
//!   (eq. 6.13), with `‖r_m‖ = |det(p, v)|/‖v‖` (2D) or `‖p × v‖/‖v‖` (3D)
//!   evaluated on the boxes, capped by `‖[p]‖` and its lower bound raised to
//!   `‖[p]‖ − ‖[v]‖·tau_max` (valid for every closest approach inside the
//!   horizon; it is what keeps a neighbour whose `[v]` contains 0 from being a
//!   threat forever) and, with [`IaParams::closing_bound`] (default), to
//!   `‖[p]‖ − tau_max·max(0, −inf[p·v])/inf‖[p]‖` (the same bound with the
//!   closing speed only, which releases a receding neighbour).
//! - `j` is a **threat** when `sup[τ] ≥ 0`, `inf[τ] ≤ tau_max` and
//!   `sup[r_res] > 0`; with [`IaParams::tau_possible`], a *possible* threat
//!   (`inf[r_res] ≤ 0`) is re-tested, and its `[τ]` clipped, at that horizon.
//! - The correction points **away from j's closest-approach point**:
//!   `[d̂] = normalize(−[r_m])`, in 2D `sign([s])·rot_ccw([v̂])` (eq. 6.16's
//!   `[r̂_m]` taken with the sign that enlarges the miss; read literally,
//!   eq. 6.9's `r̂_m` is a fixed perpendicular of `v̂` that points toward `j`
//!   on one side of the line). When `[r_m]` may vanish (2D: `[s] ∋ 0`; 3D: the
//!   box contains the zero vector) the side is ambiguous and [`Side`] picks
//!   `±normalize(up × [v̂])`, `+` being the right of the line of approach
//!   (2D: `up × v̂ = (−v̂_y, v̂_x)`); relative velocities flip between `i` and
//!   `j`, so the rule is reciprocal: both turn right. [`Side::Selection`]
//!   (default) follows the selection strategy: `pass_right` → right,
//!   `pass_left` → left, `mid` → the side of `mid([r_m])` (an exact tie turns
//!   right, the thesis's right-hand pass, Fig. 6.18); [`Side::Altitude`] (3D)
//!   separates vertically by the sign of `[p_z]` instead. A `[v]` that may vanish
//!   steps straight away from `[p]`.
//! - `[r_vsi] = share·max([r_res], 0)·[d̂]` (eq. 6.16, [`Share`]), and with
//!   `[τ_c] = [τ]` clipped to `[max(dt, tau_min), tau_max]`,
//!   `[U_j] = [v_i]·[τ_c] + [r_vsi]` (eq. 6.17), turned into the box that is
//!   intersected per [`Region`].
//! - Hold course ([`IaParams::hold`]): a neighbour that is safe on the
//!   current course but a threat at the preferred velocity is a *held* threat
//!   with a zero correction (its region is the current course); with
//!   [`IaParams::hold_possible`] off, only when that threat is certain.
//! - Threats are ordered by `inf‖[p]‖` (nearest first; ties by input index;
//!   held threats after all others) and intersected successively; a threat
//!   whose intersection would be empty is skipped and counted (the nearest
//!   keeps priority, §6.5.7); with [`Disjoint::Add`] its correction is
//!   added to the running region instead.
//! - The result, as velocities, is intersected with the actuator limits
//!   (speed box `[−v_max, v_max]^D` and, with `max_accel`, `[v_i] + dt·[−a,a]^D`);
//!   a point is selected ([`Selection`]). When that intersection is empty the
//!   point is selected from the threat region and clamped into the limits
//!   (`region_empty` is set). With [`IaParams::keep_speed`] the selected
//!   heading is flown at `‖v_pref‖`; with [`IaParams::cap_speed`] a faster
//!   selection is scaled down to it. Finally `‖v‖ ≤ v_max` radially. No
//!   threat: the preferred velocity under the same limits.
//!
//! The command is always finite (a non-finite result, possible only from
//! unbounded input boxes, becomes zero).
//!
//! ```
//! use iavoid::agent::{BoxAgent, BoxNeighbor, Vector};
//! use iavoid::ia::{ia, IaParams, IaScratch};
//! use iavoid_interval::{IVec, Interval};
//! let i = |lo, hi| Interval::new(lo, hi).unwrap();
//! // Head-on, 15 m apart, closing at 4 m/s, with ±0.1 m / ±0.05 m/s boxes.
//! let agent = BoxAgent::<2> {
//!     velocity: IVec::<2>::new(i(1.95, 2.05), i(-0.05, 0.05)),
//!     pref_velocity: Vector::<2>::new(2.0, 0.0),
//!     radius: 0.5,
//!     max_speed: 4.0,
//!     heading: None,
//! };
//! let nb = BoxNeighbor::<2> {
//!     rel_position: IVec::<2>::new(i(14.9, 15.1), i(-0.1, 0.1)),
//!     rel_velocity: IVec::<2>::new(i(-4.1, -3.9), i(-0.1, 0.1)),
//!     radius: i(0.45, 0.55),
//! };
//! let d = ia(&agent, &[nb], &IaParams::default(), &mut IaScratch::default());
//! assert_eq!(d.threats, 1);
//! assert!(d.velocity.norm() <= 4.0 && d.velocity[1] < 0.0); // turns right
//! ```

pub(crate) mod geom;
pub mod guard;
mod obstacles;
pub(crate) mod options;
mod select;
mod threat;

use crate::agent::{BoxAgent, BoxNeighbor, Decision, Vector};
use geom::actuate;
use iavoid_interval::{from_point, intersection, is_empty, normalize, IVec, Interval};
pub use obstacles::ia_among;
pub use options::{Disjoint, IaParams, Region, Selection, Share, Side};
use threat::{empty_box, neighbor_work, norms, Norms};

/// Reusable buffers for one thread's IA calls: once warm (as many neighbours as
/// the largest call so far), [`ia`] allocates nothing.
#[derive(Clone, Debug, Default)]
pub struct IaScratch {
    /// (sort key, slot in `regions`) per threat: the key packs (held,
    /// inf‖[p]‖, input index) as [`order_key`].
    order: Vec<(u128, u32)>,
    /// The threats' regions, `D` intervals each, in discovery order.
    regions: Vec<Interval>,
    /// The threats' shifts (for [`Disjoint::Add`]), laid out as `regions`.
    shifts: Vec<Interval>,
    /// Per neighbour, the norms the threat test starts from.
    norms: Vec<Norms>,
    /// The guard's binding cells.
    cells: Vec<guard::RawCell>,
}

/// What IA computed for one neighbour (the numbers the decision used).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NeighborExplanation<const D: usize> {
    /// `[τ]`, time of closest approach (unclipped).
    pub tau: Interval,
    /// `[r_m]`, miss vector from the agent to the neighbour at closest approach.
    pub miss: IVec<D>,
    /// `[r_res] = [r_safe] − ‖[r_m]‖` (before the clip at 0).
    pub resolution: Interval,
    /// `[r_vsi]`, the agent's correction (eq. 6.16); empty for non-threats.
    pub correction: IVec<D>,
    /// The box this neighbour contributes to the intersection: velocities for
    /// the `heading` and `velocity` regions, `[U_j]` displacements (m) for
    /// `position`; empty for non-threats.
    pub region: IVec<D>,
    /// Judged a threat.
    pub threat: bool,
    /// A threat only through [`IaParams::hold`]: safe on the current course
    /// but not at the preferred velocity; its region is the current course
    /// and it is processed after every real threat.
    pub held: bool,
    /// A threat whose intersection would have been empty.
    pub skipped: bool,
    /// Rank in the processing order (0 = nearest), `None` for non-threats.
    pub priority: Option<u32>,
}

/// IA's full working for one agent.
#[derive(Clone, Debug, PartialEq)]
pub struct Explanation<const D: usize> {
    /// One entry per neighbour, in input order.
    pub neighbors: Vec<NeighborExplanation<D>>,
    /// `[U*]` after all threat intersections, in the region's space (the
    /// preferred-velocity point when there is no threat).
    pub final_region: IVec<D>,
    /// `[U*]` as velocities intersected with the actuator limits: the box the
    /// velocity was selected from; empty when the fallback clamp ran.
    pub feasible_region: IVec<D>,
    /// The selected velocity (the decision's).
    pub selected: Vector<D>,
}

/// IA decision for one agent (D = 2 or 3). See the [module docs](self).
pub fn ia<const D: usize>(
    agent: &BoxAgent<D>,
    neighbors: &[BoxNeighbor<D>],
    params: &IaParams,
    scratch: &mut IaScratch,
) -> Decision<D> {
    solve(agent, neighbors, &[], params, scratch, None).0
}

/// IA decision for one agent, with its working (the same computation as
/// [`ia`], recorded).
///
/// ```
/// use iavoid::agent::{BoxAgent, BoxNeighbor, Vector};
/// use iavoid::ia::{ia, ia_explain, IaParams, IaScratch};
/// use iavoid_interval::{from_point, Interval};
/// let agent = BoxAgent::<3> {
///     velocity: from_point(&Vector::<3>::new(2.0, 0.0, 0.0)),
///     pref_velocity: Vector::<3>::new(2.0, 0.0, 0.0),
///     radius: 0.5,
///     max_speed: 4.0,
///     heading: None,
/// };
/// let nb = BoxNeighbor::<3> {
///     rel_position: from_point(&Vector::<3>::new(10.0, 0.5, 0.0)),
///     rel_velocity: from_point(&Vector::<3>::new(-4.0, 0.0, 0.0)),
///     radius: Interval::point(0.5),
/// };
/// let mut s = IaScratch::default();
/// let (d, e) = ia_explain(&agent, &[nb], &IaParams::default(), &mut s);
/// assert_eq!(d, ia(&agent, &[nb], &IaParams::default(), &mut s));
/// assert!(e.neighbors[0].threat && e.neighbors[0].tau.contains(2.5));
/// assert_eq!(e.selected, d.velocity);
/// ```
pub fn ia_explain<const D: usize>(
    agent: &BoxAgent<D>,
    neighbors: &[BoxNeighbor<D>],
    params: &IaParams,
    scratch: &mut IaScratch,
) -> (Decision<D>, Explanation<D>) {
    let mut rows = Vec::with_capacity(neighbors.len());
    let (d, final_region, feasible_region) =
        solve(agent, neighbors, &[], params, scratch, Some(&mut rows));
    let e = Explanation {
        neighbors: rows,
        final_region,
        feasible_region,
        selected: d.velocity,
    };
    (d, e)
}

/// The processing order's key as one integer: `held`, then `proximity` in
/// [`f64::total_cmp`]'s order, then `index` (most to least significant), so
/// comparing keys compares `(held, proximity, index)` lexicographically.
fn order_key(held: bool, proximity: f64, index: u32) -> u128 {
    // total_cmp's order as signed integers (negative values' magnitude bits
    // flipped), then the sign bit flipped for an unsigned order.
    let b = proximity.to_bits() as i64;
    let t = (b ^ ((((b >> 63) as u64) >> 1) as i64)) as u64 ^ (1 << 63);
    ((held as u128) << 96) | ((t as u128) << 32) | index as u128
}

/// Algorithm 2. Returns the decision, `[U*]` and the feasible box.
/// `statics` (static obstacles' pieces, [`ia_among`]) come after the
/// neighbours and take the whole correction; `rows` explain the neighbours.
fn solve<const D: usize>(
    agent: &BoxAgent<D>,
    neighbors: &[BoxNeighbor<D>],
    statics: &[BoxNeighbor<D>],
    params: &IaParams,
    scratch: &mut IaScratch,
    mut rows: Option<&mut Vec<NeighborExplanation<D>>>,
) -> (Decision<D>, IVec<D>, IVec<D>) {
    const { assert!(D >= 2, "IA needs at least two dimensions") };
    let side = params.side.resolve(params.selection);
    let ctx = threat::Context::new(agent);
    let record = rows.is_some();
    scratch.order.clear();
    scratch.regions.clear();
    scratch.shifts.clear();
    // Every neighbour's norms first, in a pass of independent computations:
    // they start each neighbour's dependency chain (square roots), so done
    // here their latencies overlap instead of adding up.
    scratch.norms.clear();
    scratch.norms.extend(
        neighbors
            .iter()
            .chain(statics)
            .map(|nb| norms(&nb.rel_position, &nb.rel_velocity)),
    );
    let fixed = obstacles::static_params(params, statics);
    let all = neighbors.iter().chain(statics);
    for (k, (nb, &pair)) in all.zip(&scratch.norms).enumerate() {
        let p = if k < neighbors.len() { params } else { &*fixed };
        let w = neighbor_work(agent, nb, pair, p, side, &ctx, record);
        if w.threat {
            let slot = scratch.order.len() as u32;
            scratch
                .order
                .push((order_key(w.held, w.proximity, k as u32), slot));
            scratch.regions.extend(w.region.iter().copied());
            if params.disjoint == Disjoint::Add {
                scratch.shifts.extend(w.shift.iter().copied());
            }
        }
        if let (Some(rows), true) = (rows.as_deref_mut(), k < neighbors.len()) {
            rows.push(NeighborExplanation {
                tau: w.tau,
                miss: w.miss,
                resolution: w.resolution,
                correction: w.correction,
                region: w.region,
                threat: w.threat,
                held: w.held,
                skipped: false,
                priority: None,
            });
        }
    }
    // Real threats before held ones, nearest first, ties by input index (a
    // total, deterministic order; the keys are distinct).
    scratch.order.sort_unstable_by_key(|&(key, _)| key);

    let threats = scratch.order.len() as u32;
    let mut skipped = 0u32;
    let mut star: Option<IVec<D>> = None;
    for (rank, &(key, slot)) in scratch.order.iter().enumerate() {
        let index = key as u32;
        let at = slot as usize * D;
        let region = IVec::<D>::from_fn(|k, _| scratch.regions[at + k]);
        let next = match &star {
            None => region,
            Some(s) => intersection(s, &region),
        };
        let take = !is_empty(&next);
        if take {
            star = Some(next);
        } else {
            skipped += 1;
            if let (Disjoint::Add, Some(s)) = (params.disjoint, &star) {
                star = Some(IVec::<D>::from_fn(|k, _| s[k] + scratch.shifts[at + k]));
            }
        }
        if let Some(row) = rows.as_deref_mut().and_then(|r| r.get_mut(index as usize)) {
            row.priority = Some(rank as u32);
            row.skipped = !take;
        }
    }

    let speed = agent.pref_velocity.norm();
    let final_region = star.unwrap_or_else(|| from_point(&agent.pref_velocity));
    let velocities = match (params.region, star.is_some()) {
        (Region::Position, true) => normalize(&final_region).map(|x| x * speed),
        _ => final_region,
    };
    let limits = select::actuator_box(agent, params.dt, params.max_accel);
    let feasible = intersection(&velocities, &limits);
    let fallback = is_empty(&feasible);
    let picked = if !fallback {
        select::select(&feasible, agent, params.selection)
    } else if !is_empty(&velocities) {
        select::select(&velocities, agent, params.selection)
    } else {
        agent.pref_velocity
    };
    let picked = if params.keep_speed && threats > 0 {
        geom::unit(&picked).map_or(picked, |u| u * speed)
    } else if params.cap_speed && threats > 0 && picked.norm() > speed {
        geom::unit(&picked).map_or(picked, |u| u * speed)
    } else {
        picked
    };
    let reach = select::reach_bounds(agent, params.dt, params.max_accel);
    let velocity = actuate(picked, reach, agent.max_speed);
    let velocity = if params.guard {
        scratch.cells.clear();
        let speed = velocity.norm();
        scratch.cells.extend(
            neighbors
                .iter()
                .zip(&scratch.norms)
                .filter_map(|(nb, &n)| guard::cell(agent, nb, n, speed, params))
                .map(|c| c.raw()),
        );
        let motion = guard::Motion::new(agent, params);
        geom::limit_speed(
            guard::guard(velocity, &scratch.cells, &motion, params),
            agent.max_speed,
        )
    } else {
        velocity
    };
    let decision = Decision {
        velocity,
        threats,
        threats_skipped: skipped,
        region_empty: threats > 0 && fallback,
    };
    let feasible = if fallback { empty_box() } else { feasible };
    (decision, final_region, feasible)
}

#[cfg(test)]
mod tests {
    use super::order_key;

    /// Keys order as the `(held, proximity, index)` tuples with
    /// `f64::total_cmp`, over edge values and seeded bit patterns.
    #[test]
    fn order_key_is_the_lexicographic_order() {
        let mut values = vec![
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            1.0,
            -1.0,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
        ];
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        for _ in 0..200 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            values.push(f64::from_bits(state));
        }
        let tuples: Vec<(bool, f64, u32)> = values
            .iter()
            .flat_map(|&x| [(false, x, 3), (true, x, 1), (false, x, 7)])
            .collect();
        for a in &tuples {
            for b in &tuples {
                let want = a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2));
                let got = order_key(a.0, a.1, a.2).cmp(&order_key(b.0, b.1, b.2));
                assert_eq!(got, want, "{a:?} {b:?}");
            }
        }
    }
}
