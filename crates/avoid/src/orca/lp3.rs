//! Linear programs in velocity space, 3D (RVO2-3D's linear programs 1–4).
//!
//! Constraints are half-spaces given by a [`Plane`]; velocities on the side
//! its normal points to are allowed. [`solve`] finds the velocity closest to
//! a preferred one inside the ball of radius `radius` (the speed limit);
//! [`solve_least_violation`] is the fallback that minimises the largest
//! violation when the constraints are infeasible. Incremental in the given
//! order; every loop is bounded by the number of planes.

use crate::orca::lp2::EMPTY_TOL;
use nalgebra::Vector3;

/// A 3D velocity.
pub type V3 = Vector3<f64>;

/// Squared-length tolerance below which two unit normals count as parallel
/// (RVO2-3D's `RVO3D_EPSILON`, kept so degenerate cases match).
pub const PARALLEL_EPS: f64 = 1e-5;

/// The half-space `normal·(v − point) ≥ 0` (`normal` is a unit vector).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// A point on the boundary plane.
    pub point: V3,
    /// Unit normal pointing into the allowed side.
    pub normal: V3,
}

impl Plane {
    /// How far `v` lies on the forbidden side; ≤ 0 when allowed.
    ///
    /// ```
    /// use iavoid::orca::lp3::{Plane, V3};
    /// // z ≥ 1.
    /// let p = Plane { point: V3::new(0.0, 0.0, 1.0), normal: V3::z() };
    /// assert_eq!(p.violation(V3::zeros()), 1.0);
    /// ```
    #[inline]
    pub fn violation(&self, v: V3) -> f64 {
        self.normal.dot(&(self.point - v))
    }
}

/// Optimise on the line `point + t·direction` subject to planes `0..k` and
/// the ball (RVO2-3D's linear program 1).
#[inline]
fn solve_on_line(
    planes: &[Plane],
    k: usize,
    point: V3,
    direction: V3,
    radius: f64,
    opt: V3,
    direction_opt: bool,
) -> Option<V3> {
    let along = point.dot(&direction);
    let discriminant = along * along + radius * radius - point.norm_squared();
    // NaN (an overflowed constraint) counts as a miss, like a negative value.
    if discriminant.is_nan() || discriminant < 0.0 {
        return None;
    }
    let root = discriminant.sqrt();
    let mut t_left = -along - root;
    let mut t_right = -along + root;
    for plane in &planes[..k] {
        let numerator = (plane.point - point).dot(&plane.normal);
        let denominator = direction.dot(&plane.normal);
        // Parallel only if the plane's violation changes by at most EMPTY_TOL
        // along the whole chord (RVO2-3D's test, denominator² ≤ 1e-5, let a
        // plane tilted by up to 3e-3 go unchecked: violations of ~1e-3 m/s).
        if denominator.abs() * (2.0 * radius) <= EMPTY_TOL {
            // Line parallel to the plane: all allowed or none.
            if numerator > EMPTY_TOL {
                return None;
            }
            continue;
        }
        let t = numerator / denominator;
        if denominator >= 0.0 {
            t_left = t_left.max(t);
        } else {
            t_right = t_right.min(t);
        }
        if t_left > t_right + EMPTY_TOL {
            return None;
        }
    }
    if t_left > t_right {
        // Empty only by rounding: the single point in between.
        let mid = 0.5 * (t_left + t_right);
        t_left = mid;
        t_right = mid;
    }
    let t = if direction_opt {
        if opt.dot(&direction) > 0.0 {
            t_right
        } else {
            t_left
        }
    } else {
        direction.dot(&(opt - point)).max(t_left).min(t_right)
    };
    Some(point + t * direction)
}

/// Optimise on plane `k` subject to planes `0..k` and the ball (RVO2-3D's
/// linear program 2). On failure `result` may be partly updated.
fn solve_on_plane(
    planes: &[Plane],
    k: usize,
    radius: f64,
    opt: V3,
    direction_opt: bool,
    result: &mut V3,
) -> bool {
    let plane = &planes[k];
    let plane_dist = plane.point.dot(&plane.normal);
    let radius_sq = radius * radius;
    if plane_dist * plane_dist > radius_sq {
        // The ball misses the plane.
        return false;
    }
    let disc_radius_sq = radius_sq - plane_dist * plane_dist;
    let disc_centre = plane_dist * plane.normal;

    if direction_opt {
        let in_plane = opt - opt.dot(&plane.normal) * plane.normal;
        let len_sq = in_plane.norm_squared();
        *result = if len_sq <= PARALLEL_EPS {
            disc_centre
        } else {
            disc_centre + (disc_radius_sq / len_sq).sqrt() * in_plane
        };
    } else {
        *result = opt + (plane.point - opt).dot(&plane.normal) * plane.normal;
        if result.norm_squared() > radius_sq {
            let offset = *result - disc_centre;
            let len_sq = offset.norm_squared();
            *result = if len_sq > 0.0 {
                disc_centre + (disc_radius_sq / len_sq).sqrt() * offset
            } else {
                disc_centre
            };
        }
    }

    for i in 0..k {
        if planes[i].violation(*result) > 0.0 {
            let cross = planes[i].normal.cross(&plane.normal);
            if cross.norm_squared() <= PARALLEL_EPS {
                // Parallel and plane i forbids all of plane k.
                return false;
            }
            let direction = cross.normalize();
            let line_normal = direction.cross(&plane.normal);
            let point = plane.point
                + ((planes[i].point - plane.point).dot(&planes[i].normal)
                    / line_normal.dot(&planes[i].normal))
                    * line_normal;
            match solve_on_line(planes, i, point, direction, radius, opt, direction_opt) {
                Some(v) => *result = v,
                None => return false,
            }
        }
    }
    true
}

/// Closest velocity to `opt` inside the ball satisfying every plane (RVO2-3D's
/// linear program 3); with `direction_opt`, `opt` is a unit direction and the
/// velocity furthest along it is sought. Returns `planes.len()` on success or
/// the index of the first plane that could not be satisfied (then `result`
/// holds the optimum over the planes before it).
///
/// ```
/// use iavoid::orca::lp3::{solve, Plane, V3};
/// let planes = [Plane { point: V3::new(0.0, 0.0, 1.0), normal: -V3::z() }]; // z ≤ 1
/// let mut v = V3::zeros();
/// assert_eq!(solve(&planes, 2.0, V3::new(0.0, 0.0, 3.0), false, &mut v), 1);
/// assert!((v - V3::new(0.0, 0.0, 1.0)).norm() < 1e-12);
/// ```
pub fn solve(
    planes: &[Plane],
    radius: f64,
    opt: V3,
    direction_opt: bool,
    result: &mut V3,
) -> usize {
    *result = if direction_opt {
        opt * radius
    } else if opt.norm_squared() > radius * radius {
        opt.normalize() * radius
    } else {
        opt
    };
    for k in 0..planes.len() {
        if planes[k].violation(*result) > 0.0 {
            let kept = *result;
            if !solve_on_plane(planes, k, radius, opt, direction_opt, result) {
                *result = kept;
                return k;
            }
        }
    }
    planes.len()
}

/// Fallback when [`solve`] failed at plane `begin` (RVO2-3D's linear program
/// 4): moves `result` to minimise the largest violation over all planes.
/// `proj` is a reusable buffer.
///
/// ```
/// use iavoid::orca::lp3::{solve, solve_least_violation, Plane, V3};
/// let planes = [
///     Plane { point: V3::new(0.0, 0.0, 1.0), normal: V3::z() },  // z ≥ 1
///     Plane { point: V3::new(0.0, 0.0, -1.0), normal: -V3::z() }, // z ≤ −1
/// ];
/// let mut v = V3::zeros();
/// let fail = solve(&planes, 5.0, V3::zeros(), false, &mut v);
/// assert_eq!(fail, 1);
/// solve_least_violation(&planes, fail, 5.0, &mut v, &mut Vec::new());
/// assert!(v.z.abs() < 1e-12);
/// ```
pub fn solve_least_violation(
    planes: &[Plane],
    begin: usize,
    radius: f64,
    result: &mut V3,
    proj: &mut Vec<Plane>,
) {
    solve_least_violation_keeping(planes, 0, begin, radius, result, proj);
}

/// [`solve_least_violation`] keeping the first `n_hard` planes (static
/// obstacles) satisfied: only the planes after them are relaxed, as RVO2's
/// 2D linear program 3 does with obstacle lines. When a hard plane itself
/// fails, the worst violation of the hard planes is minimised instead.
///
/// ```
/// use iavoid::orca::lp3::{solve, solve_least_violation_keeping, Plane, V3};
/// let planes = [
///     Plane { point: V3::new(0.0, 0.0, 1.0), normal: V3::z() },  // z ≥ 1 (hard)
///     Plane { point: V3::new(0.0, 0.0, -1.0), normal: -V3::z() }, // z ≤ −1
/// ];
/// let mut v = V3::zeros();
/// let fail = solve(&planes, 5.0, V3::zeros(), false, &mut v);
/// solve_least_violation_keeping(&planes, 1, fail, 5.0, &mut v, &mut Vec::new());
/// assert!(planes[0].violation(v) <= 1e-12);
/// ```
pub fn solve_least_violation_keeping(
    planes: &[Plane],
    n_hard: usize,
    begin: usize,
    radius: f64,
    result: &mut V3,
    proj: &mut Vec<Plane>,
) {
    let mut distance = 0.0;
    for i in begin..planes.len() {
        let plane_i = planes[i];
        if plane_i.violation(*result) <= distance {
            continue;
        }
        // Hard planes stay; for each earlier soft plane j: "no worse on j
        // than on i" (the bisector). A failing hard plane is weighed against
        // the hard planes before it.
        proj.clear();
        let soft_from = if i < n_hard {
            0
        } else {
            proj.extend_from_slice(&planes[..n_hard]);
            n_hard
        };
        for plane_j in &planes[soft_from..i] {
            let cross = plane_j.normal.cross(&plane_i.normal);
            let point = if cross.norm_squared() <= PARALLEL_EPS {
                if plane_i.normal.dot(&plane_j.normal) > 0.0 {
                    continue;
                }
                0.5 * (plane_i.point + plane_j.point)
            } else {
                let line_normal = cross.cross(&plane_i.normal);
                plane_i.point
                    + ((plane_j.point - plane_i.point).dot(&plane_j.normal)
                        / line_normal.dot(&plane_j.normal))
                        * line_normal
            };
            proj.push(Plane {
                point,
                normal: (plane_j.normal - plane_i.normal).normalize(),
            });
        }
        let kept = *result;
        if solve(proj, radius, plane_i.normal, true, result) < proj.len() {
            // Rounding: the previous result is feasible in exact arithmetic.
            *result = kept;
        }
        distance = plane_i.violation(*result);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Found by the ORCA 3D proptest (orca::tests, 1 case in ~10⁶): planes 0
    /// and 2 are nearly antiparallel, so the line of planes 1 and 2 is
    /// tilted by only 3.2e-3 against plane 0. RVO2-3D's parallel test
    /// (denominator² ≤ 1e-5) skipped plane 0 there and the "feasible" answer
    /// violated it by 3.2e-3 m/s.
    #[test]
    fn nearly_parallel_plane_still_cuts_the_line() {
        let plane = |p: [f64; 3], n: [f64; 3]| Plane {
            point: V3::from(p),
            normal: V3::from(n),
        };
        let planes = [
            plane(
                [-1.251700033595697, 2.0332759066060744, 2.16012336552155],
                [1.0, 0.0, 0.0],
            ),
            plane(
                [-2.178935016876874, 2.079149010489663, 0.7588408263934909],
                [
                    0.013416200324113059,
                    -0.03271604069022292,
                    0.9993746375861352,
                ],
            ),
            plane(
                [-1.2530806963069647, 2.030412768553251, 2.1629865035743734],
                [
                    -0.9999900362539058,
                    0.003156532346732885,
                    -0.003156532346732885,
                ],
            ),
        ];
        let radius = 1.7668103328886837;
        let mut v = V3::zeros();
        assert_eq!(solve(&planes, radius, V3::zeros(), false, &mut v), 3);
        assert!(v.norm() <= radius);
        for p in &planes {
            assert!(p.violation(v) <= 1e-9, "violated by {}", p.violation(v));
        }
    }

    fn unit(x: f64, y: f64, z: f64) -> Option<V3> {
        let v = V3::new(x, y, z);
        (v.norm() > 0.1).then(|| v.normalize())
    }

    fn worst(planes: &[Plane], v: V3) -> f64 {
        planes
            .iter()
            .map(|p| p.violation(v))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    #[test]
    fn corner_of_three_planes() {
        // x ≤ 1, y ≤ 1, z ≤ 1; preferred (5, 5, 5): the corner.
        let planes = [
            Plane {
                point: V3::x(),
                normal: -V3::x(),
            },
            Plane {
                point: V3::y(),
                normal: -V3::y(),
            },
            Plane {
                point: V3::z(),
                normal: -V3::z(),
            },
        ];
        let mut v = V3::zeros();
        assert_eq!(
            solve(&planes, 100.0, V3::new(5.0, 5.0, 5.0), false, &mut v),
            3
        );
        assert!((v - V3::new(1.0, 1.0, 1.0)).norm() < 1e-12);
    }

    #[test]
    fn ball_misses_plane_then_fallback_reaches_rim() {
        let planes = [Plane {
            point: V3::new(0.0, 0.0, 3.0),
            normal: V3::z(),
        }];
        let mut v = V3::zeros();
        assert_eq!(solve(&planes, 2.0, V3::zeros(), false, &mut v), 0);
        solve_least_violation(&planes, 0, 2.0, &mut v, &mut Vec::new());
        assert!((v - V3::new(0.0, 0.0, 2.0)).norm() < 1e-9);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// A successful solve is feasible, in the ball, and no further from
        /// `opt` than random feasible samples.
        #[test]
        fn solve_is_feasible_and_optimal(
            raw in prop::collection::vec(
                ((-2.0..2.0f64, -2.0..2.0f64, -2.0..2.0f64), (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)),
                0..6),
            opt in (-3.0..3.0f64, -3.0..3.0f64, -3.0..3.0f64),
            samples in prop::collection::vec((-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64), 400),
            radius in 0.0..2.5f64,
        ) {
            let planes: Vec<Plane> = raw.iter().filter_map(|&((px, py, pz), (nx, ny, nz))| {
                unit(nx, ny, nz).map(|normal| Plane { point: V3::new(px, py, pz), normal })
            }).collect();
            let opt = V3::new(opt.0, opt.1, opt.2);
            let mut v = V3::zeros();
            let n = solve(&planes, radius, opt, false, &mut v);
            prop_assert!(v.iter().all(|c| c.is_finite()));
            prop_assert!(v.norm() <= radius + 1e-9);
            if n == planes.len() {
                prop_assert!(worst(&planes, v) <= 1e-9);
                for &(x, y, z) in &samples {
                    let g = V3::new(x, y, z) * radius;
                    if g.norm() <= radius && worst(&planes, g) <= 0.0 {
                        prop_assert!((v - opt).norm() <= (g - opt).norm() + 1e-9);
                    }
                }
            } else {
                for &(x, y, z) in &samples {
                    let g = V3::new(x, y, z) * radius;
                    if g.norm() <= radius {
                        prop_assert!(worst(&planes, g) > -1e-3);
                    }
                }
            }
        }

        /// The fallback's worst violation is no worse than random samples'.
        #[test]
        fn fallback_minimises_worst_violation(
            raw in prop::collection::vec(
                ((-2.0..2.0f64, -2.0..2.0f64, -2.0..2.0f64), (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)),
                1..6),
            samples in prop::collection::vec((-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64), 400),
            radius in 0.5..2.5f64,
        ) {
            let planes: Vec<Plane> = raw.iter().filter_map(|&((px, py, pz), (nx, ny, nz))| {
                unit(nx, ny, nz).map(|normal| Plane { point: V3::new(px, py, pz), normal })
            }).collect();
            let mut v = V3::zeros();
            let fail = solve(&planes, radius, V3::zeros(), false, &mut v);
            prop_assume!(fail < planes.len());
            solve_least_violation(&planes, fail, radius, &mut v, &mut Vec::new());
            prop_assert!(v.norm() <= radius + 1e-9);
            let ours = worst(&planes, v);
            for &(x, y, z) in &samples {
                let g = V3::new(x, y, z) * radius;
                if g.norm() <= radius {
                    prop_assert!(ours <= worst(&planes, g) + 1e-6, "ours {ours} sample {}", worst(&planes, g));
                }
            }
        }
    }
}
