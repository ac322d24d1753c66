//! One neighbour's interval construction: `[τ]`, `[r_m]`, `[r_res]`, the
//! threat test, the correction `[r_vsi]` and the region (eqs. 6.10–6.17).

use super::geom::{heading, left_of};
use super::options::{IaParams, Region, Share, Side};
use crate::agent::{BoxAgent, BoxNeighbor, Vector};
use iavoid_interval::{contains, dot, from_point, norm, norm_sqr, normalize, IVec, Interval};

/// What the construction yields for one neighbour.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Work<const D: usize> {
    /// `[τ]`, unclipped.
    pub tau: Interval,
    /// `[r_m]`, from i to j at closest approach.
    pub miss: IVec<D>,
    /// `[r_res]` (before the clip at 0).
    pub resolution: Interval,
    /// `[r_vsi]` (the empty box for non-threats).
    pub correction: IVec<D>,
    /// The box intersected for this neighbour (the empty box for non-threats).
    pub region: IVec<D>,
    /// Judged a threat.
    pub threat: bool,
    /// A threat only through the hold-course rule (zero correction).
    pub held: bool,
}

/// The empty box.
pub(crate) fn empty_box<const D: usize>() -> IVec<D> {
    IVec::<D>::repeat(Interval::EMPTY)
}

/// `[lo, hi]`, or the empty interval when `lo > hi`.
pub(crate) fn between(lo: f64, hi: f64) -> Interval {
    Interval::new(lo, hi).unwrap_or(Interval::EMPTY)
}

/// True when the box contains the zero vector.
pub(crate) fn has_zero<const D: usize>(b: &IVec<D>) -> bool {
    contains(b, &Vector::<D>::zeros())
}

fn scale<const D: usize>(s: Interval, b: &IVec<D>) -> IVec<D> {
    IVec::<D>::from_fn(|k, _| s * b[k])
}

/// `up × a` for a box (see [`left_of`]); `x̂ × a` when the box may be vertical.
fn left_box<const D: usize>(a: &IVec<D>) -> IVec<D> {
    let mut l = IVec::<D>::repeat(Interval::ZERO);
    l[0] = -a[1];
    l[1] = a[0];
    if D >= 3 && l[0].contains(0.0) && l[1].contains(0.0) {
        l[0] = Interval::ZERO;
        l[1] = -a[2];
        l[2] = a[1];
    }
    l
}

/// The enclosure of eq. 6.16's share of agent i.
fn share_box<const D: usize>(agent: &BoxAgent<D>, v: &IVec<D>, share: Share) -> Interval {
    match share {
        Share::Half => Interval::point(0.5),
        Share::Full => Interval::ONE,
        Share::Thesis => {
            // f(a, b) = b/(a + b) rises with b = ‖v_j‖ and falls with a = ‖v_i‖,
            // so its range over the boxes is [f(a₂, b₁), f(a₁, b₂)]; 0/0 (both
            // stopped) is given its limit range [0, 1].
            let ni = norm(&agent.velocity);
            let vj = IVec::<D>::from_fn(|k, _| agent.velocity[k] + v[k]);
            let nj = norm(&vj);
            let ratio = |b: f64, a: f64| {
                let b = Interval::point(b);
                b / (Interval::point(a) + b)
            };
            let lo = if ni.sup() + nj.inf() > 0.0 {
                ratio(nj.inf(), ni.sup()).inf()
            } else {
                0.0
            };
            let hi = if ni.inf() + nj.sup() > 0.0 {
                ratio(nj.sup(), ni.inf()).sup()
            } else {
                1.0
            };
            between(lo.max(0.0), hi.min(1.0))
        }
    }
}

/// The unit correction direction box `[d̂]`: away from the closest-approach
/// point, `normalize(−[r_m])`, unless `[r_m]` contains the zero vector (the
/// side of passing is ambiguous). Then, with `[v̂]` the approach direction,
/// `±normalize(up × [v̂])` by the side rule (`+` = right of the line of
/// approach, so both agents of a head-on pair turn right); when `[v]` may
/// vanish, straight away from `j` (`normalize(−[p])`); when `[p]` may vanish
/// too, the side rule applied to the agent's own heading.
fn direction<const D: usize>(
    agent: &BoxAgent<D>,
    p: &IVec<D>,
    v_hat: &IVec<D>,
    v_may_vanish: bool,
    miss: &IVec<D>,
    side: Side,
) -> IVec<D> {
    let neg = |b: &IVec<D>| b.map(|x| -x);
    if !has_zero(miss) {
        return normalize(&neg(miss));
    }
    let lateral = if !v_may_vanish {
        normalize(&left_box(v_hat))
    } else if !has_zero(p) {
        return normalize(&neg(p));
    } else {
        let h = heading(&iavoid_interval::mid(&agent.velocity), &agent.pref_velocity);
        let l = left_of(&(-h));
        from_point(&(l / l.norm()))
    };
    let right = match side {
        Side::Right | Side::Selection => true,
        Side::Left => false,
        Side::Estimate => (-iavoid_interval::mid(miss)).dot(&iavoid_interval::mid(&lateral)) >= 0.0,
    };
    if right {
        lateral
    } else {
        neg(&lateral)
    }
}

/// The closest-approach enclosures for relative boxes `p`, `v`.
struct Approach<const D: usize> {
    tau: Interval,
    v_hat: IVec<D>,
    v_may_vanish: bool,
    miss: IVec<D>,
    resolution: Interval,
    threat: bool,
}

fn approach<const D: usize>(
    p: &IVec<D>,
    v: &IVec<D>,
    r_safe: Interval,
    horizon: f64,
) -> Approach<D> {
    let vv = norm_sqr(v);
    let v_is_zero = vv.sup() == 0.0;
    // eq. 6.11. With v ≡ 0 the separation is constant: every time is a
    // closest approach.
    let tau = if v_is_zero {
        Interval::ENTIRE
    } else {
        -(dot(p, v) / vv)
    };
    let v_hat = normalize(v);
    // eqs. 6.10 / 7.2: r_m = p − (p·v̂)v̂ (r_m = p when v ≡ 0).
    let miss = if v_is_zero {
        *p
    } else {
        let pv = dot(p, &v_hat);
        IVec::<D>::from_fn(|k, _| p[k] - v_hat[k] * pv)
    };
    // ‖r_m‖ over the velocities whose closest approach lies in [0, horizon]:
    // there ‖r_m‖ = ‖p + vτ‖ ≥ ‖p‖ − ‖v‖·horizon, which bounds the miss of a
    // box whose [v] contains 0 (pitfall 1).
    let miss_norm = norm(&miss);
    let reach = (norm(p) - norm(v) * horizon).inf();
    let distance = between(miss_norm.inf().max(reach), miss_norm.sup());
    let resolution = r_safe - distance;
    let threat =
        tau.sup() >= 0.0 && tau.inf() <= horizon && !distance.is_empty() && resolution.sup() > 0.0;
    Approach {
        tau,
        v_hat,
        v_may_vanish: has_zero(v),
        miss,
        resolution,
        threat,
    }
}

/// The interval construction for neighbour `nb` of `agent`. `side` is the
/// resolved side rule.
pub(crate) fn neighbor_work<const D: usize>(
    agent: &BoxAgent<D>,
    nb: &BoxNeighbor<D>,
    params: &IaParams,
    side: Side,
) -> Work<D> {
    let p = &nb.rel_position;
    let v = &nb.rel_velocity;
    let horizon = params.tau_max;
    let r_safe = agent.radius + params.safety_factor * nb.radius;
    let a = approach(p, v, r_safe, horizon);
    // Hold course when the preferred velocity would bring the conflict back
    // (relative velocity v_j − v_pref = [v] + [v_i] − v_pref).
    let held = !a.threat && params.hold && a.tau.sup() >= 0.0 && a.tau.inf() <= horizon && {
        let vp = IVec::<D>::from_fn(|k, _| v[k] + agent.velocity[k] - agent.pref_velocity[k]);
        approach(p, &vp, r_safe, horizon).threat
    };
    let threat = a.threat || held;
    let mut work = Work {
        tau: a.tau,
        miss: a.miss,
        resolution: a.resolution,
        correction: empty_box(),
        region: empty_box(),
        threat,
        held,
    };
    if !threat {
        return work;
    }
    let correction = if held {
        IVec::<D>::repeat(Interval::ZERO)
    } else {
        let dir = direction(agent, p, &a.v_hat, a.v_may_vanish, &a.miss, side);
        let res = if params.clip_resolution {
            between(a.resolution.inf().max(0.0), a.resolution.sup())
        } else {
            a.resolution
        };
        // eq. 6.16.
        scale(share_box(agent, v, params.share) * res, &dir)
    };
    let tau = a.tau;
    let top = horizon.max(params.dt);
    let tau_c = between(
        tau.inf().clamp(params.dt, top),
        tau.sup().clamp(params.dt, top),
    );
    let vi = &agent.velocity;
    let speed = agent.pref_velocity.norm();
    // eq. 6.17: [U_j] = [v_i][τ] + [r_vsi].
    let displacement = || IVec::<D>::from_fn(|k, _| vi[k] * tau_c + correction[k]);
    work.correction = correction;
    work.region = match params.region {
        Region::Position => displacement(),
        Region::Heading => normalize(&displacement()).map(|x| x * speed),
        Region::Velocity => IVec::<D>::from_fn(|k, _| vi[k] + correction[k] / tau_c),
    };
    work
}
