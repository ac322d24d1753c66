//! Linear programs in velocity space, 2D (RVO2's linear programs 1–3).
//!
//! Constraints are directed lines; the feasible side of a [`Line`] is on the
//! left of its direction. The programs find, inside the disc of radius
//! `radius` (the speed limit), the velocity closest to a preferred one
//! ([`solve`]) or, when the constraints are infeasible, the velocity that
//! minimises the largest violation of the soft constraints while keeping the
//! hard ones ([`solve_least_violation`]). Each program is incremental (Seidel
//! style, in the given order), so loops are bounded by the number of lines.

use nalgebra::Vector2;

/// A 2D velocity.
pub type V2 = Vector2<f64>;

/// Tolerance on `det` of two unit directions below which lines count as
/// parallel (RVO2's `RVO_EPSILON`, kept so degenerate cases match).
pub const PARALLEL_EPS: f64 = 1e-5;

/// An interval on a line counts as empty only when its ends cross by more
/// than this (m/s). A feasible region that is a single point (e.g. several
/// obstacle lines through the origin when an agent touches a corner) is then
/// found instead of being lost to rounding.
pub const EMPTY_TOL: f64 = 1e-9;

/// A directed line `point + t·direction` (`direction` is a unit vector);
/// velocities on its left (`det(direction, point − v) ≤ 0`) are allowed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// A point on the line.
    pub point: V2,
    /// Unit direction; the feasible side is on its left.
    pub direction: V2,
}

impl Line {
    /// How far `v` lies on the forbidden (right) side; ≤ 0 when allowed.
    ///
    /// ```
    /// use iavoid::orca::lp2::{Line, V2};
    /// // The line y = 1 pointing −x allows y ≤ 1.
    /// let l = Line { point: V2::new(0.0, 1.0), direction: V2::new(-1.0, 0.0) };
    /// assert_eq!(l.violation(V2::new(0.0, 3.0)), 2.0);
    /// assert!(l.violation(V2::new(5.0, 0.0)) < 0.0);
    /// ```
    #[inline]
    pub fn violation(&self, v: V2) -> f64 {
        det(self.direction, self.point - v)
    }
}

/// `a.x·b.y − a.y·b.x`.
#[inline]
pub(crate) fn det(a: V2, b: V2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Optimise on line `k` subject to lines `0..k` and the disc (RVO2's linear
/// program 1). `None` when that part of the line is empty.
#[inline]
fn solve_on_line(
    lines: &[Line],
    k: usize,
    radius: f64,
    opt: V2,
    direction_opt: bool,
) -> Option<V2> {
    let line = &lines[k];
    let along = line.point.dot(&line.direction);
    let discriminant = along * along + radius * radius - line.point.norm_squared();
    // NaN (an overflowed constraint) counts as a miss, like a negative value.
    if discriminant.is_nan() || discriminant < 0.0 {
        // The disc misses the line entirely.
        return None;
    }
    let root = discriminant.sqrt();
    let mut t_left = -along - root;
    let mut t_right = -along + root;

    for other in &lines[..k] {
        let denominator = det(line.direction, other.direction);
        let numerator = det(other.direction, line.point - other.point);
        // Parallel only if `other`'s violation changes by at most EMPTY_TOL
        // along the whole chord (RVO2's |det| ≤ 1e-5 let a line tilted by up
        // to 1e-5 go unchecked: violations of ~1e-5 m/s).
        if denominator.abs() * (2.0 * radius) <= EMPTY_TOL {
            // Parallel: either `other` forbids the whole line or none of it.
            if numerator < -EMPTY_TOL {
                return None;
            }
            continue;
        }
        let t = numerator / denominator;
        if denominator >= 0.0 {
            t_right = t_right.min(t);
        } else {
            t_left = t_left.max(t);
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
        if opt.dot(&line.direction) > 0.0 {
            t_right
        } else {
            t_left
        }
    } else {
        // (max/min rather than clamp: never panics, whatever the input.)
        line.direction
            .dot(&(opt - line.point))
            .max(t_left)
            .min(t_right)
    };
    Some(line.point + t * line.direction)
}

/// Closest velocity to `opt` inside the disc satisfying every line (RVO2's
/// linear program 2); with `direction_opt`, `opt` is a unit direction and
/// the velocity furthest along it is sought instead.
///
/// Writes the result into `result` and returns `lines.len()` on success, or
/// the index of the first line that could not be satisfied (then `result`
/// holds the optimum over the lines before it).
///
/// ```
/// use iavoid::orca::lp2::{solve, Line, V2};
/// // Allowed: y ≤ 1. Preferred (0, 3), speed limit 2.
/// let lines = [Line { point: V2::new(0.0, 1.0), direction: V2::new(-1.0, 0.0) }];
/// let mut v = V2::zeros();
/// assert_eq!(solve(&lines, 2.0, V2::new(0.0, 3.0), false, &mut v), 1);
/// assert!((v - V2::new(0.0, 1.0)).norm() < 1e-12);
/// ```
pub fn solve(lines: &[Line], radius: f64, opt: V2, direction_opt: bool, result: &mut V2) -> usize {
    *result = if direction_opt {
        opt * radius
    } else if opt.norm_squared() > radius * radius {
        opt.normalize() * radius
    } else {
        opt
    };
    for k in 0..lines.len() {
        if lines[k].violation(*result) > 0.0 {
            match solve_on_line(lines, k, radius, opt, direction_opt) {
                Some(v) => *result = v,
                None => return k,
            }
        }
    }
    lines.len()
}

/// Fallback when [`solve`] failed at line `begin` (RVO2's linear program 3):
/// keeps lines `0..n_hard` (obstacles) satisfied and moves `result` to
/// minimise the largest violation among the other lines. `proj` is a reusable
/// buffer.
///
/// ```
/// use iavoid::orca::lp2::{solve, solve_least_violation, Line, V2};
/// // y ≤ −1 and y ≥ 1 cannot both hold: the least violation is y = 0.
/// let lines = [
///     Line { point: V2::new(0.0, -1.0), direction: V2::new(-1.0, 0.0) },
///     Line { point: V2::new(0.0, 1.0), direction: V2::new(1.0, 0.0) },
/// ];
/// let mut v = V2::zeros();
/// let fail = solve(&lines, 5.0, V2::new(0.0, 0.0), false, &mut v);
/// assert_eq!(fail, 1);
/// solve_least_violation(&lines, 0, fail, 5.0, &mut v, &mut Vec::new());
/// assert!(v.y.abs() < 1e-12);
/// ```
pub fn solve_least_violation(
    lines: &[Line],
    n_hard: usize,
    begin: usize,
    radius: f64,
    result: &mut V2,
    proj: &mut Vec<Line>,
) {
    let mut distance = 0.0;
    for i in begin..lines.len() {
        let line_i = lines[i];
        if line_i.violation(*result) <= distance {
            continue;
        }
        // Optimise the violation of line i subject to: hard lines, and for
        // every earlier soft line j, "no worse on j than on i" (the bisector).
        proj.clear();
        proj.extend_from_slice(&lines[..n_hard]);
        // (When a hard line itself fails, i < n_hard and there are none.)
        for line_j in lines.get(n_hard..i).unwrap_or(&[]) {
            let determinant = det(line_i.direction, line_j.direction);
            let point = if determinant.abs() <= PARALLEL_EPS {
                if line_i.direction.dot(&line_j.direction) > 0.0 {
                    // Same direction: j adds nothing beyond i.
                    continue;
                }
                0.5 * (line_i.point + line_j.point)
            } else {
                line_i.point
                    + (det(line_j.direction, line_i.point - line_j.point) / determinant)
                        * line_i.direction
            };
            let direction = (line_j.direction - line_i.direction).normalize();
            // Store the bisector by its point nearest the origin: the
            // intersection of nearly antiparallel lines lies far away, and
            // linear program 1's |point|² would cancel to ~1e-9 of the radius.
            proj.push(Line {
                point: point - point.dot(&direction) * direction,
                direction,
            });
        }
        let kept = *result;
        let away = V2::new(-line_i.direction.y, line_i.direction.x);
        if solve(proj, radius, away, true, result) < proj.len() {
            // In exact arithmetic the previous result is feasible here; a
            // failure is rounding, so keep it.
            *result = kept;
        }
        distance = line_i.violation(*result);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn line_from_angle(px: f64, py: f64, angle: f64) -> Line {
        Line {
            point: V2::new(px, py),
            direction: V2::new(angle.cos(), angle.sin()),
        }
    }

    #[test]
    fn no_lines_clips_to_disc() {
        let mut v = V2::zeros();
        assert_eq!(solve(&[], 2.0, V2::new(3.0, 4.0), false, &mut v), 0);
        assert!((v - V2::new(1.2, 1.6)).norm() < 1e-12);
        assert_eq!(solve(&[], 10.0, V2::new(3.0, 4.0), false, &mut v), 0);
        assert_eq!(v, V2::new(3.0, 4.0));
    }

    #[test]
    fn corner_of_two_lines() {
        // x ≤ 1 and y ≤ 1, preferred (5, 5), large disc: the corner (1, 1).
        let lines = [
            Line {
                point: V2::new(1.0, 0.0),
                direction: V2::new(0.0, 1.0),
            },
            Line {
                point: V2::new(0.0, 1.0),
                direction: V2::new(-1.0, 0.0),
            },
        ];
        let mut v = V2::zeros();
        assert_eq!(solve(&lines, 100.0, V2::new(5.0, 5.0), false, &mut v), 2);
        assert!((v - V2::new(1.0, 1.0)).norm() < 1e-12);
    }

    #[test]
    fn disc_misses_line_is_infeasible() {
        // y ≥ 3 with speed limit 2.
        let lines = [Line {
            point: V2::new(0.0, 3.0),
            direction: V2::new(1.0, 0.0),
        }];
        let mut v = V2::zeros();
        assert_eq!(solve(&lines, 2.0, V2::zeros(), false, &mut v), 0);
        solve_least_violation(&lines, 0, 0, 2.0, &mut v, &mut Vec::new());
        // Least violation inside the disc: straight up to the rim.
        assert!((v - V2::new(0.0, 2.0)).norm() < 1e-9);
    }

    #[test]
    fn hard_lines_are_kept_by_fallback() {
        // Hard: x ≤ 0. Soft: y ≤ −1, y ≥ 1.
        let lines = [
            Line {
                point: V2::zeros(),
                direction: V2::new(0.0, 1.0),
            },
            Line {
                point: V2::new(0.0, -1.0),
                direction: V2::new(-1.0, 0.0),
            },
            Line {
                point: V2::new(0.0, 1.0),
                direction: V2::new(1.0, 0.0),
            },
        ];
        let mut v = V2::zeros();
        let fail = solve(&lines, 5.0, V2::new(3.0, 0.0), false, &mut v);
        assert_eq!(fail, 2);
        solve_least_violation(&lines, 1, fail, 5.0, &mut v, &mut Vec::new());
        assert!(lines[0].violation(v) <= 1e-12);
        assert!(v.y.abs() < 1e-9, "{v}");
    }

    /// Three lines whose feasible set is one point (normals 120° apart, all
    /// through a common point): found when the set is empty only by rounding
    /// (1e-13), reported infeasible when it is empty by 1e-3.
    #[test]
    fn single_point_region_survives_rounding() {
        for (gap, feasible) in [(0.0, true), (1e-13, true), (1e-3, false)] {
            let lines: Vec<Line> = [0.0f64, 120.0, 240.0]
                .iter()
                .map(|deg| {
                    let n = V2::new(deg.to_radians().cos(), deg.to_radians().sin());
                    // Allowed: n·v ≥ gap (left of direction (n.y, −n.x)).
                    Line {
                        point: gap * n,
                        direction: V2::new(n.y, -n.x),
                    }
                })
                .collect();
            let mut v = V2::new(9.0, 9.0);
            let n = solve(&lines, 2.0, V2::new(1.0, 1.0), false, &mut v);
            assert_eq!(n == lines.len(), feasible, "gap {gap}");
            if feasible {
                assert!(v.norm() < 1e-9, "gap {gap}: {v}");
            }
        }
    }

    /// Found by the proptest below: two nearly antiparallel lines meet
    /// ~3000 m away; with the bisector stored by that far point the
    /// fallback left the disc by 3.4e-9.
    #[test]
    fn fallback_stays_in_disc_for_nearly_antiparallel_lines() {
        let lines = [
            line_from_angle(0.9667034151102691, -1.0564272166842048, 3.2435429113489227),
            line_from_angle(-1.4822581184282235, 2.415421818400268, 0.10117964209789952),
        ];
        let radius = 0.8257947085809526;
        let mut v = V2::zeros();
        let fail = solve(&lines, radius, V2::zeros(), false, &mut v);
        assert_eq!(fail, 0);
        solve_least_violation(&lines, 0, fail, radius, &mut v, &mut Vec::new());
        assert!(
            v.norm() <= radius * (1.0 + 4.0 * f64::EPSILON),
            "{}",
            v.norm() - radius
        );
        // Both lines equally violated (the bisector), to rounding.
        let (a, b) = (lines[0].violation(v), lines[1].violation(v));
        assert!((a - b).abs() < 1e-9, "{a} {b}");
    }

    /// Two lines through one point, antiparallel but for 8.8e-6 rad (found by
    /// a proptest of nearly parallel lines): RVO2's parallel test
    /// (|det| ≤ 1e-5) skipped the first when optimising on the second, and
    /// reported a "feasible" answer violating it by 1.9e-5 m/s.
    #[test]
    fn nearly_parallel_line_still_cuts_the_line() {
        let (x, a) = (-2.230736946464237, 0.2442212119843878);
        let lines = [
            line_from_angle(x, 0.0, a),
            line_from_angle(x, 0.0, a + std::f64::consts::PI - 8.79299687263868e-6),
        ];
        let radius = 2.058501755361878;
        let mut v = V2::zeros();
        // The thin wedge between them opens away from the disc: infeasible
        // (a brute-force scan of the chord finds no point violating both by
        // less than 1e-6), so `solve` must report line 1.
        assert_eq!(solve(&lines, radius, V2::zeros(), false, &mut v), 1);
        assert!(v.norm() <= radius + 1e-9);
        assert!(lines[0].violation(v) <= 1e-9);
    }

    /// A brute-force check of the least-violation optimum on a grid.
    fn max_soft_violation(lines: &[Line], n_hard: usize, v: V2) -> f64 {
        lines[n_hard..]
            .iter()
            .map(|l| l.violation(v))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        /// When `solve` succeeds, the result satisfies every line and the disc;
        /// and it is no further from `opt` than any feasible grid point.
        #[test]
        fn solve_is_feasible_and_optimal(
            raw in prop::collection::vec((-3.0..3.0f64, -3.0..3.0f64, 0.0..std::f64::consts::TAU), 0..7),
            ox in -4.0..4.0f64, oy in -4.0..4.0f64, radius in 0.0..3.0f64,
        ) {
            let lines: Vec<Line> = raw.iter().map(|&(x, y, a)| line_from_angle(x, y, a)).collect();
            let opt = V2::new(ox, oy);
            let mut v = V2::zeros();
            let n = solve(&lines, radius, opt, false, &mut v);
            prop_assert!(v.x.is_finite() && v.y.is_finite());
            prop_assert!(v.norm() <= radius + 1e-9);
            if n == lines.len() {
                for l in &lines {
                    prop_assert!(l.violation(v) <= 1e-9, "violation {}", l.violation(v));
                }
                let best = (v - opt).norm();
                let steps = 40;
                for ix in -steps..=steps {
                    for iy in -steps..=steps {
                        let g = V2::new(ix as f64, iy as f64) * (radius / steps as f64);
                        if g.norm() <= radius && lines.iter().all(|l| l.violation(g) <= 0.0) {
                            prop_assert!(best <= (g - opt).norm() + 1e-9);
                        }
                    }
                }
            } else {
                // Reported infeasible: no grid point in the disc is feasible
                // with margin (up to the parallel tolerance).
                let steps = 40;
                for ix in -steps..=steps {
                    for iy in -steps..=steps {
                        let g = V2::new(ix as f64, iy as f64) * (radius / steps as f64);
                        if g.norm() <= radius {
                            prop_assert!(lines.iter().any(|l| l.violation(g) > -1e-3));
                        }
                    }
                }
            }
        }

        /// The fallback keeps the result in the disc, keeps feasible hard lines,
        /// and its worst soft violation is close to the grid optimum.
        #[test]
        fn fallback_minimises_worst_violation(
            raw in prop::collection::vec((-3.0..3.0f64, -3.0..3.0f64, 0.0..std::f64::consts::TAU), 1..6),
            radius in 0.5..3.0f64,
        ) {
            let lines: Vec<Line> = raw.iter().map(|&(x, y, a)| line_from_angle(x, y, a)).collect();
            let mut v = V2::zeros();
            let fail = solve(&lines, radius, V2::zeros(), false, &mut v);
            prop_assume!(fail < lines.len());
            solve_least_violation(&lines, 0, fail, radius, &mut v, &mut Vec::new());
            prop_assert!(v.norm() <= radius + 1e-9);
            let ours = max_soft_violation(&lines, 0, v);
            let steps = 60;
            let mut grid_best = f64::INFINITY;
            for ix in -steps..=steps {
                for iy in -steps..=steps {
                    let g = V2::new(ix as f64, iy as f64) * (radius / steps as f64);
                    if g.norm() <= radius {
                        grid_best = grid_best.min(max_soft_violation(&lines, 0, g));
                    }
                }
            }
            // Grid spacing radius/60 bounds how much better a grid point can be.
            prop_assert!(ours <= grid_best + 1e-6, "ours {ours} grid {grid_best}");
        }
    }
}
