//! The actuator-limit intersection and the point selection (§6.5.8, §6.6.1).

use super::geom::{clamp_box, heading, left_of, unit};
use super::options::Selection;
use super::threat::between;
use crate::agent::{BoxAgent, Vector};
use iavoid_interval::{mid, IVec, Interval};

/// The actuator box: `[−v_max, v_max]^D`, intersected with the reachable box
/// `[v_i] + dt·[−a, a]^D` when an acceleration bound is given (the thesis's
/// `[v_i] + Δt·[a_max]`). May be empty.
pub(crate) fn actuator_box<const D: usize>(
    agent: &BoxAgent<D>,
    dt: f64,
    max_accel: Option<f64>,
) -> IVec<D> {
    let m = agent.max_speed.max(0.0);
    let speed = between(-m, m);
    IVec::<D>::from_fn(|k, _| match max_accel {
        Some(a) => {
            let w = Interval::point(a) * dt;
            (agent.velocity[k] + between(-w.sup(), w.sup())).intersection(speed)
        }
        None => speed,
    })
}

/// The reachable box as point bounds, for the fallback clamp.
pub(crate) fn reach_bounds<const D: usize>(
    agent: &BoxAgent<D>,
    dt: f64,
    max_accel: Option<f64>,
) -> Option<(Vector<D>, Vector<D>)> {
    max_accel.map(|a| {
        let w = Interval::point(a) * dt;
        let lo = Vector::<D>::from_fn(|k, _| (agent.velocity[k] - w.sup()).inf());
        let hi = Vector::<D>::from_fn(|k, _| (agent.velocity[k] + w.sup()).sup());
        (lo, hi)
    })
}

/// One velocity from the non-empty box `b`.
///
/// `Mid` is the midpoint. `PassRight` / `PassLeft` start at the midpoint and
/// move along the agent's right (`ĥ × up`) or left (`up × ĥ`) to the box
/// boundary, `ĥ` the heading of `mid([v_i])` (else of `v_pref`); the other
/// components stay central, so the choice is the bound of the region on the
/// chosen side (§6.6.1's `[U̲] ∨ [Ū]`, taken across the track only).
pub(crate) fn select<const D: usize>(
    b: &IVec<D>,
    agent: &BoxAgent<D>,
    selection: Selection,
) -> Vector<D> {
    let c = mid(b);
    let sign = match selection {
        Selection::Mid => return c,
        Selection::PassRight => -1.0,
        Selection::PassLeft => 1.0,
    };
    let h = heading(&mid(&agent.velocity), &agent.pref_velocity);
    let Some(dir) = unit(&(left_of(&h) * sign)) else {
        return c;
    };
    let mut t = f64::INFINITY;
    for k in 0..D {
        let step = if dir[k] > 0.0 {
            (b[k].sup() - c[k]) / dir[k]
        } else if dir[k] < 0.0 {
            (b[k].inf() - c[k]) / dir[k]
        } else {
            continue;
        };
        t = t.min(step.max(0.0));
    }
    if !t.is_finite() {
        return c;
    }
    let mut s = c + dir * t;
    let lo = b.map(|x| x.inf());
    let hi = b.map(|x| x.sup());
    clamp_box(&mut s, &lo, &hi);
    s
}
