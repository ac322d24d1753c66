//! Clear-path selection (thesis §6.2.5): among the candidates, the one
//! closest to the preferred velocity that lies outside every cone; when none
//! does, the fallback.

use super::cone::Cone;
use super::Fallback;
use crate::agent::{Decision, Vector};
use std::cmp::Ordering;

/// Relative slack with which a candidate computed on the speed circle/sphere
/// still counts as inside the speed limit (it is then scaled onto it).
const SPEED_SLACK: f64 = 1e-12;

/// `v` scaled down to speed `max_speed` if it is faster.
pub(crate) fn clip<const D: usize>(v: &Vector<D>, max_speed: f64) -> Vector<D> {
    let mut s = v.norm();
    if s == 0.0 || s.is_infinite() {
        // The squares under- or overflowed (‖v‖ ≈ 1e-200 would pass a limit
        // of 0): measure in units of the largest component instead.
        let m = v.amax();
        if m > 0.0 && m.is_finite() {
            s = m * (v / m).norm();
        }
    }
    if s > max_speed {
        v * (max_speed / s)
    } else {
        *v
    }
}

/// The point of the speed circle/sphere in the direction of `v` (none for
/// v = 0, where every direction is as good).
pub(crate) fn on_speed_limit<const D: usize>(v: &Vector<D>, max_speed: f64) -> Option<Vector<D>> {
    let s = v.norm();
    (s > 0.0).then(|| (v / s) * max_speed)
}

/// Appends `c` (clipped onto the speed limit) when it is within it, up to
/// rounding; so every stored candidate is exactly a velocity we may output.
pub(crate) fn push<const D: usize>(out: &mut Vec<Vector<D>>, c: Vector<D>, max_speed: f64) {
    let s = c.norm();
    if s <= max_speed * (1.0 + SPEED_SLACK) {
        out.push(clip(&c, max_speed));
    }
}

/// Relative width of a near-tie in squared distance: candidates this close to
/// the best are equally good, and the tie rule decides. Mirror-symmetric
/// situations produce mirror candidates whose distances differ only by
/// rounding; an exact comparison would pick a side by rounding noise.
const TIE: f64 = 1e-9;

/// Scores how far `c` lies to the right of `pref` (−det(pref, c) in the
/// horizontal plane).
pub(crate) type Side<const D: usize> = fn(&Vector<D>, &Vector<D>) -> f64;

/// Orders candidates by distance to `pref`, ties broken by coordinates, so
/// that the choice never depends on the order candidates were generated in.
fn closer<const D: usize>(a: &(f64, Vector<D>), b: &(f64, Vector<D>)) -> Ordering {
    a.0.total_cmp(&b.0).then_with(|| lexicographic(&a.1, &b.1))
}

/// Among near-tied candidates: more to the right first (a right-hand rule,
/// so two mirror-image agents pass each other on consistent sides), then by
/// coordinates.
fn preferred<const D: usize>(a: &(f64, Vector<D>), b: &(f64, Vector<D>)) -> Ordering {
    b.0.total_cmp(&a.0).then_with(|| lexicographic(&a.1, &b.1))
}

fn lexicographic<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> Ordering {
    a.iter()
        .zip(b.iter())
        .map(|(x, y)| x.total_cmp(y))
        .find(|o| o.is_ne())
        .unwrap_or(Ordering::Equal)
}

/// Number of cones `v` is inside of (beyond the tolerance).
pub(crate) fn penetrated<const D: usize>(cones: &[Cone<D>], v: &Vector<D>) -> u32 {
    cones.iter().filter(|c| c.penetrated_by(v)).count() as u32
}

/// Picks the velocity from `candidates` (all within the speed limit).
///
/// Free candidates (outside every cone) win by distance to `pref`; those
/// within a relative [`TIE`] of the best are equal, and among them the one
/// most to the right of `pref` (`side`), then the smallest coordinates, wins.
/// The result is a function of the candidate *set*, so it never depends on
/// neighbour order. With no free candidate, [`Fallback::LeastPenetration`]
/// takes the candidate whose deepest penetration (max over cones of the depth)
/// is least — max, not sum, so the result is exact and order-independent —
/// ties by distance then coordinates; [`Fallback::Stop`] commands zero;
/// [`Fallback::Snape`] takes the candidate whose first penetrated cone (in
/// `cones` order: neighbours nearest first, then obstacles) comes latest,
/// ties by distance then coordinates.
pub(crate) fn select<const D: usize>(
    candidates: &[Vector<D>],
    cones: &[Cone<D>],
    pref: &Vector<D>,
    fallback: Fallback,
    threats: u32,
    side: Side<D>,
) -> Decision<D> {
    let is_free = |c: &Vector<D>| cones.iter().all(|k| !k.penetrated_by(c));
    // Pass 1: the nearest free candidate. Only candidates nearer than the
    // running best are tested against the cones.
    let mut nearest: Option<(f64, Vector<D>)> = None;
    for c in candidates {
        let key = ((c - pref).norm_squared(), *c);
        if nearest.as_ref().is_some_and(|b| closer(&key, b).is_ge()) {
            continue;
        }
        if is_free(c) {
            nearest = Some(key);
        }
    }
    if let Some((best, _)) = nearest {
        // Pass 2: the tie rule among the free candidates near-tied with it.
        let window = best + TIE * (1.0 + best);
        let velocity = candidates
            .iter()
            .filter(|c| (*c - pref).norm_squared() <= window && is_free(c))
            .map(|c| (side(pref, c), *c))
            .min_by(preferred)
            .map_or_else(Vector::<D>::zeros, |(_, c)| c);
        return Decision {
            velocity,
            threats,
            threats_skipped: 0,
            region_empty: false,
        };
    }
    let velocity = match fallback {
        Fallback::Stop => Vector::<D>::zeros(),
        Fallback::LeastPenetration => least_penetration(candidates, cones, pref),
        Fallback::Snape => latest_first_penetration(candidates, cones, pref),
    };
    Decision {
        velocity,
        threats,
        threats_skipped: penetrated(cones, &velocity),
        region_empty: true,
    }
}

fn least_penetration<const D: usize>(
    candidates: &[Vector<D>],
    cones: &[Cone<D>],
    pref: &Vector<D>,
) -> Vector<D> {
    let worst = |c: &Vector<D>| {
        cones
            .iter()
            .map(|k| k.depth(c).max(0.0))
            .fold(0.0, f64::max)
    };
    candidates
        .iter()
        .map(|c| (worst(c), ((c - pref).norm_squared(), *c)))
        .min_by(|a, b| a.0.total_cmp(&b.0).then_with(|| closer(&a.1, &b.1)))
        .map_or_else(Vector::<D>::zeros, |(_, (_, c))| c)
}

/// snape/HRVO's fallback: the library walks its candidates nearest the
/// preferred velocity first and keeps one whenever the index of the first
/// cone it violates exceeds every earlier candidate's, so it ends with the
/// nearest of those whose first violated cone is the latest.
fn latest_first_penetration<const D: usize>(
    candidates: &[Vector<D>],
    cones: &[Cone<D>],
    pref: &Vector<D>,
) -> Vector<D> {
    let first = |c: &Vector<D>| {
        cones
            .iter()
            .position(|k| k.penetrated_by(c))
            .unwrap_or(cones.len())
    };
    candidates
        .iter()
        .map(|c| (first(c), ((c - pref).norm_squared(), *c)))
        .min_by(|a, b| b.0.cmp(&a.0).then_with(|| closer(&a.1, &b.1)))
        .map_or_else(Vector::<D>::zeros, |(_, (_, c))| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2D half-space {v : v·axis > offset} as a cone (θ = π/2).
    fn wall(axis: (f64, f64), offset: f64) -> Cone<2> {
        let axis = Vector::<2>::new(axis.0, axis.1);
        Cone {
            apex: axis * offset,
            axis,
            sin: 1.0,
            cos: 0.0,
        }
    }

    #[test]
    fn snape_fallback_clears_the_longest_run_of_leading_cones() {
        // Cone 0 forbids x > 0, cone 1 y > 0, cone 2 x < -1: every candidate
        // is inside one.
        let cones = [
            wall((1.0, 0.0), 0.0),
            wall((0.0, 1.0), 0.0),
            wall((-1.0, 0.0), 1.0),
        ];
        let pref = Vector::<2>::new(1.0, 1.0);
        let near = Vector::<2>::new(0.5, 0.5); // first inside cone 0
        let mid = Vector::<2>::new(-0.5, 0.5); // clears 0, inside 1
        let far = Vector::<2>::new(-2.0, -1.0); // clears 0 and 1, inside 2
        let also_far = Vector::<2>::new(-3.0, -2.0); // the same, but farther
        let cands = [near, mid, also_far, far];
        for c in &cands {
            assert!(penetrated(&cones, c) > 0);
        }
        let d = select(&cands, &cones, &pref, Fallback::Snape, 1, |_, _| 0.0);
        assert!(d.region_empty);
        assert_eq!(d.velocity, far);
        // Least penetration picks differently here: the shallowest is `near`'s
        // 0.5 beside `mid`'s 0.5 and `far`'s 1, the tie by distance.
        let lp = select(
            &cands,
            &cones,
            &pref,
            Fallback::LeastPenetration,
            1,
            |_, _| 0.0,
        );
        assert_eq!(lp.velocity, near);
    }
}
