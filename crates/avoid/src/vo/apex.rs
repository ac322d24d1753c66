//! Building one neighbour's cone: axis and half-angle from the relative
//! position and the combined radius, apex by the method (VO, RVO, HRVO).

use super::cone::Cone;
use crate::agent::{PointNeighbor, Vector};

/// Below this centre distance (m) two agents count as coincident: the
/// relative position gives no direction and another one is chosen.
pub const COINCIDENT_DISTANCE: f64 = 1e-12;

/// Below this relative speed (m/s) a relative velocity gives no direction.
const STILL_SPEED: f64 = 1e-12;

/// HRVO falls back to the RVO apex when sin 2θ is below this: the VO and
/// RVO edges it intersects are then (nearly) parallel.
const HRVO_MIN_SIN_2THETA: f64 = 1e-9;

/// Where a cone's apex sits before any HRVO adjustment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Base {
    /// Apex v_j; the agent takes all the avoidance.
    Velocity,
    /// Apex (v_i + v_j)/2; the agent takes half of it.
    Reciprocal,
}

/// The cone of neighbour `nb` seen by an agent with velocity `v_i` and radius
/// `r_i`.
///
/// Apart (d > R = r_i + r_j): axis p̂, sin θ = R/d, apex v_j or (v_i+v_j)/2.
/// Overlapping (d ≤ R): the cone degenerates to the half-space
/// {v : p̂·(v − apex) > 0} with the apex pulled back along −p̂ by
/// share·(R − d)/dt (share 1 for VO, ½ for RVO/HRVO, as RVO2 and HRVO do):
/// allowed velocities separate the pair by the overlap within one step `dt`.
/// At d = R the two constructions agree (θ = π/2, no pull-back), so the
/// set changes continuously. Coincident (d < [`COINCIDENT_DISTANCE`]): the
/// axis is the direction of v_i − v_j (where i heads relative to j), or +x
/// when that is zero too.
pub(crate) fn cone<const D: usize>(
    v_i: &Vector<D>,
    r_i: f64,
    nb: &PointNeighbor<D>,
    base: Base,
    dt: f64,
) -> Cone<D> {
    let v_j = v_i + nb.rel_velocity;
    let (apex, share) = match base {
        Base::Velocity => (v_j, 1.0),
        Base::Reciprocal => ((v_i + v_j) * 0.5, 0.5),
    };
    let r = r_i + nb.radius;
    let d = nb.rel_position.norm();
    if d > r && d >= COINCIDENT_DISTANCE {
        // cos θ = √(d² − R²)/d, written as a product to keep its precision
        // when d is close to R.
        Cone {
            apex,
            axis: nb.rel_position / d,
            sin: r / d,
            cos: ((d - r) * (d + r)).sqrt() / d,
        }
    } else {
        let axis = if d >= COINCIDENT_DISTANCE {
            nb.rel_position / d
        } else {
            coincident_axis(&-nb.rel_velocity)
        };
        Cone {
            apex: apex - axis * (share * (r - d) / dt),
            axis,
            sin: 1.0,
            cos: 0.0,
        }
    }
}

/// The axis for coincident agents: the direction `heading` if it has one,
/// else +x.
fn coincident_axis<const D: usize>(heading: &Vector<D>) -> Vector<D> {
    let s = heading.norm();
    if s >= STILL_SPEED {
        heading / s
    } else {
        let mut e = Vector::<D>::zeros();
        e[0] = 1.0;
        e
    }
}

/// 2D determinant (z of the cross product): > 0 when `b` is counter-clockwise
/// of `a`.
pub(crate) fn det(a: &Vector<2>, b: &Vector<2>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// The two edges of a 2D cone as unit directions from its apex:
/// (right, left) = axis rotated by −θ and +θ. For a half-space these are the
/// two directions of its boundary line.
pub(crate) fn edges(c: &Cone<2>) -> (Vector<2>, Vector<2>) {
    let n = c.axis;
    let right = Vector::<2>::new(c.cos * n.x + c.sin * n.y, -c.sin * n.x + c.cos * n.y);
    let left = Vector::<2>::new(c.cos * n.x - c.sin * n.y, c.sin * n.x + c.cos * n.y);
    (right, left)
}

/// Turns the RVO cone `rvo` (apex (v_i+v_j)/2) of a non-overlapping pair into
/// the HRVO of Snape et al. 2011.
///
/// The HRVO keeps one edge of the VO (apex v_j) and the other of the RVO, and
/// its apex is where those two lines cross. If v_i is left of the RVO's
/// centre line (det(p, v_i − v_j) > 0) the agent is to pass on the left: the
/// left edge comes from the RVO (half the effort) and the right from the VO
/// (full effort), which discourages crossing to the right and so the
/// reciprocal dance; mirrored otherwise (a tie goes to the second branch, so
/// both agents of an exactly symmetric pair take the same branch in their own
/// frames and pass on consistent sides).
///
/// Derivation, w = (v_i − v_j)/2, e_r / e_l the right/left edges,
/// det(e_r, e_l) = sin 2θ. Left case: v_j + s·e_r = v_j + w + t·e_l; taking
/// det(·, e_l) gives s = det(w, e_l)/sin 2θ. Right case:
/// v_j + s·e_l = v_j + w + t·e_r; det(·, e_r) gives s = det(e_r, w)/sin 2θ.
/// (snape/HRVO at 1a13e4d writes the second as det(w, e_r)/sin 2θ, the
/// opposite sign, which puts the apex off the RVO edge; we follow the
/// geometric definition and test that the apex lies on both lines.)
///
/// `side` is the relative velocity whose side of the centre line decides the
/// branch: v_i − v_j for the paper's rule, the preferred velocities'
/// difference for the library's ([`HrvoVariant::Snape`](super::HrvoVariant));
/// `library_sign` takes the library's sign on the second branch.
pub(crate) fn hrvo(
    rvo: &Cone<2>,
    v_i: &Vector<2>,
    v_j: &Vector<2>,
    side: &Vector<2>,
    library_sign: bool,
) -> Cone<2> {
    let sin_2theta = 2.0 * rvo.sin * rvo.cos;
    if rvo.is_half_space() || sin_2theta < HRVO_MIN_SIN_2THETA {
        return *rvo;
    }
    let (right, left) = edges(rvo);
    let w = (v_i - v_j) * 0.5;
    let apex = if det(&rvo.axis, side) > 0.0 {
        v_j + right * (det(&w, &left) / sin_2theta)
    } else if library_sign {
        v_j + left * (det(&w, &right) / sin_2theta)
    } else {
        v_j + left * (det(&right, &w) / sin_2theta)
    };
    Cone { apex, ..*rvo }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nb(p: (f64, f64), rv: (f64, f64), r: f64) -> PointNeighbor<2> {
        PointNeighbor {
            rel_position: Vector::<2>::new(p.0, p.1),
            rel_velocity: Vector::<2>::new(rv.0, rv.1),
            radius: r,
        }
    }

    #[test]
    fn apart_cone_has_the_tangent_half_angle() {
        // d = 2, R = 1: θ = asin(1/2) = 30°.
        let v_i = Vector::<2>::new(1.0, 0.0);
        let c = cone(
            &v_i,
            0.5,
            &nb((2.0, 0.0), (-2.0, 0.0), 0.5),
            Base::Velocity,
            0.25,
        );
        assert_eq!(c.apex, Vector::<2>::new(-1.0, 0.0));
        assert!((c.sin - 0.5).abs() < 1e-15);
        assert!((c.cos - 0.75f64.sqrt()).abs() < 1e-15);
        let r = cone(
            &v_i,
            0.5,
            &nb((2.0, 0.0), (-2.0, 0.0), 0.5),
            Base::Reciprocal,
            0.25,
        );
        assert_eq!(r.apex, Vector::<2>::new(0.0, 0.0));
    }

    #[test]
    fn overlap_gives_a_half_space_pulled_back_by_the_overlap_rate() {
        // d = 0.6, R = 1, dt = 0.25: VO pull-back (1 − 0.6)/0.25 = 1.6 m/s.
        let v_i = Vector::<2>::zeros();
        let c = cone(
            &v_i,
            0.5,
            &nb((0.0, 0.6), (0.0, 0.0), 0.5),
            Base::Velocity,
            0.25,
        );
        assert!(c.is_half_space());
        assert!((c.apex - Vector::<2>::new(0.0, -1.6)).norm() < 1e-15);
        let r = cone(
            &v_i,
            0.5,
            &nb((0.0, 0.6), (0.0, 0.0), 0.5),
            Base::Reciprocal,
            0.25,
        );
        assert!((r.apex - Vector::<2>::new(0.0, -0.8)).norm() < 1e-15);
    }

    #[test]
    fn coincident_agents_get_a_finite_axis() {
        let v_i = Vector::<2>::new(0.0, 1.0);
        let c = cone(
            &v_i,
            0.5,
            &nb((0.0, 0.0), (0.0, -2.0), 0.5),
            Base::Velocity,
            0.25,
        );
        assert_eq!(c.axis, Vector::<2>::new(0.0, 1.0));
        let still = cone(
            &v_i,
            0.5,
            &nb((0.0, 0.0), (0.0, 0.0), 0.5),
            Base::Velocity,
            0.25,
        );
        assert_eq!(still.axis, Vector::<2>::new(1.0, 0.0));
        assert!(still.apex.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn hrvo_apex_lies_on_one_vo_edge_and_one_rvo_edge() {
        for (vi, rv) in [((1.0, 0.3), (-2.0, 0.1)), ((1.0, -0.3), (-2.0, -0.1))] {
            let v_i = Vector::<2>::new(vi.0, vi.1);
            let n = nb((3.0, 0.2), rv, 0.5);
            let v_j = v_i + n.rel_velocity;
            let vo = cone(&v_i, 0.5, &n, Base::Velocity, 0.25);
            let rvo = cone(&v_i, 0.5, &n, Base::Reciprocal, 0.25);
            let h = hrvo(&rvo, &v_i, &v_j, &(v_i - v_j), false);
            let (er, el) = edges(&vo);
            // Distance of the apex from each edge line.
            let on_vo = det(&er, &(h.apex - vo.apex))
                .abs()
                .min(det(&el, &(h.apex - vo.apex)).abs());
            let on_rvo = det(&er, &(h.apex - rvo.apex))
                .abs()
                .min(det(&el, &(h.apex - rvo.apex)).abs());
            assert!(on_vo < 1e-12 && on_rvo < 1e-12, "{on_vo} {on_rvo}");
            // v_i left of centre (first case) => the right edge is the VO's.
            let left_of_centre = det(&vo.axis, &(v_i - v_j)) > 0.0;
            let on_vo_right = det(&er, &(h.apex - vo.apex)).abs() < 1e-12;
            assert_eq!(left_of_centre, on_vo_right);
        }
    }

    #[test]
    fn library_sign_moves_only_the_second_branch_apex_off_the_rvo_edge() {
        let v_i = Vector::<2>::new(1.0, -0.3);
        let n = nb((3.0, 0.2), (-2.0, -0.1), 0.5);
        let v_j = v_i + n.rel_velocity;
        let rvo = cone(&v_i, 0.5, &n, Base::Reciprocal, 0.25);
        let vo = cone(&v_i, 0.5, &n, Base::Velocity, 0.25);
        let (er, el) = edges(&vo);
        let side = v_i - v_j;
        assert!(det(&rvo.axis, &side) <= 0.0, "the second branch");
        let ours = hrvo(&rvo, &v_i, &v_j, &side, false);
        let lib = hrvo(&rvo, &v_i, &v_j, &side, true);
        // Both on the VO's left edge, mirrored about v_j along it.
        assert!(det(&el, &(ours.apex - v_j)).abs() < 1e-12);
        assert!(det(&el, &(lib.apex - v_j)).abs() < 1e-12);
        assert!(((ours.apex - v_j) + (lib.apex - v_j)).norm() < 1e-12);
        // Only ours is on the RVO's right edge.
        assert!(det(&er, &(ours.apex - rvo.apex)).abs() < 1e-12);
        assert!(det(&er, &(lib.apex - rvo.apex)).abs() > 1e-3);
        // The first branch is the same either way; the side vector picks it.
        let flipped = -side;
        let a = hrvo(&rvo, &v_i, &v_j, &flipped, false);
        let b = hrvo(&rvo, &v_i, &v_j, &flipped, true);
        assert_eq!(a.apex, b.apex);
        assert!(det(&er, &(a.apex - v_j)).abs() < 1e-12);
    }
}
