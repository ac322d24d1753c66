//! Static convex bodies in 3D: the convex hull of a point set, the nearest
//! point of a body, and the ORCA half-spaces an agent derives from them.
//!
//! A body `O` is given as the convex hull of its points (an axis-aligned box
//! is the hull of its 8 corners). For an agent of radius `r` at `p`, the
//! velocity obstacle truncated at `τ` is `VO = {v : p + t·v ∈ O ⊕ B(r) for
//! some t ∈ (0, τ]}`. With `q` the point of `O` nearest to `p`, `d = |q − p|`
//! and `n = (q − p)/d`, the plane through `q` with normal `n` separates `O`
//! from `p`, so every `v ∈ VO` has `n·v ≥ (d − r)/t ≥ (d − r)/τ`. The
//! half-space `n·v ≤ (d − r)/τ` therefore contains no velocity that reaches
//! the body within `τ`, and touches `VO` at its apex `n (d − r)/τ`: it is a
//! supporting half-space of the truncated velocity obstacle. An agent that
//! already touches the body (`d ≤ r`, or its centre inside) gets the same
//! half-space over the time step instead of `τ`, which pushes it out within
//! one step (as agents overlapping agents do). The agent takes all of the
//! avoidance (the body does not move) and the constraint is hard: the
//! least-violation fallback keeps it.

use crate::error::InvalidArgument;
use crate::orca::lp3::{Plane, V3};

/// Most points a body's hull is built from (the build is `O(n⁴)`).
pub const MAX_HULL_POINTS: usize = 64;

/// One face plane: `normal·x ≤ offset` inside, `normal` a unit outward normal.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Face {
    normal: V3,
    offset: f64,
}

/// A convex body: its hull vertices, a triangulation of its boundary with
/// outward (counter-clockwise seen from outside) triangles, and its face
/// planes.
///
/// ```
/// use iavoid::orca::obstacle3::ConvexBody;
/// let cube = ConvexBody::aabb([0.0, 0.0, 0.0], [1.0, 1.0, 1.0]).unwrap();
/// assert_eq!((cube.vertex_count(), cube.face_count(), cube.triangles().len()), (8, 6, 12));
/// assert_eq!(cube.signed_distance([2.0, 0.5, 0.5]), 1.0);
/// assert_eq!(cube.signed_distance([0.5, 0.5, 0.75]), -0.25);
/// assert!(ConvexBody::hull(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]]).is_err());
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct ConvexBody {
    vertices: Vec<V3>,
    triangles: Vec<[u32; 3]>,
    faces: Vec<Face>,
    centre: V3,
    bound: f64,
    /// The power of two its nearest points are computed in (1 for bodies
    /// of ordinary size; see [`ConvexBody::hull`]).
    unit: f64,
}

fn bad(reason: impl Into<String>) -> InvalidArgument {
    InvalidArgument::new("obstacles", reason)
}

/// Points of `pts` ordered counter-clockwise around `normal` (Andrew's
/// monotone chain in the plane's basis), collinear ones dropped.
fn polygon_around(pts: &[u32], all: &[V3], normal: V3, eps: f64) -> Vec<u32> {
    let u = if normal.x.abs() < 0.9 {
        normal.cross(&V3::x()).normalize()
    } else {
        normal.cross(&V3::y()).normalize()
    };
    let w = normal.cross(&u);
    let mut p: Vec<(f64, f64, u32)> = pts
        .iter()
        .map(|&i| (all[i as usize].dot(&u), all[i as usize].dot(&w), i))
        .collect();
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    p.dedup_by(|a, b| (a.0 - b.0).abs() <= eps && (a.1 - b.1).abs() <= eps);
    if p.len() < 3 {
        return p.iter().map(|q| q.2).collect();
    }
    let cross = |o: (f64, f64, u32), a: (f64, f64, u32), b: (f64, f64, u32)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let area_eps = eps * eps;
    let mut hull: Vec<(f64, f64, u32)> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64, u32)>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= area_eps
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull.iter().map(|q| q.2).collect()
}

impl ConvexBody {
    /// The convex hull of `points` (4 to [`MAX_HULL_POINTS`] finite points
    /// that do not all lie in one plane). Points inside the hull, or on its
    /// faces and edges, are dropped. Errors name `obstacles`.
    pub fn hull(points: &[[f64; 3]]) -> Result<Self, InvalidArgument> {
        let n = points.len();
        if n < 4 {
            return Err(bad(format!(
                "a convex body needs at least 4 points, got {n}"
            )));
        }
        if n > MAX_HULL_POINTS {
            return Err(bad(format!(
                "a convex body has at most {MAX_HULL_POINTS} points, got {n}"
            )));
        }
        if let Some(i) = points.iter().position(|q| !q.iter().all(|c| c.is_finite())) {
            return Err(bad("point coordinates must be finite").at(vec![i]));
        }
        let metres: Vec<V3> = points.iter().map(|&q| V3::from(q)).collect();
        let (mut lo, mut hi) = (metres[0], metres[0]);
        for q in &metres {
            lo = lo.inf(q);
            hi = hi.sup(q);
        }
        let extent = (hi - lo).amax();
        if !(extent.is_finite() && extent > 0.0) {
            return Err(bad("the points coincide: a convex body needs a volume"));
        }
        // Far from metre size, built in units of a power of two of the extent
        // (exact both ways): the normals' cross products are areas, whose
        // squares overflow beyond ~1e77 m and underflow below ~1e-77 m.
        let unit = crate::units::unit(extent);
        let mut body = Self::hull_in_units(&metres, unit)?;
        if unit != 1.0 {
            for v in &mut body.vertices {
                *v *= unit;
            }
            for f in &mut body.faces {
                f.offset *= unit;
            }
            body.centre *= unit;
            body.bound *= unit;
            body.unit = unit;
        }
        Ok(body)
    }

    /// [`ConvexBody::hull`] of `metres / unit`, in those units.
    fn hull_in_units(metres: &[V3], unit: f64) -> Result<Self, InvalidArgument> {
        let n = metres.len();
        let all: Vec<V3> = metres.iter().map(|&q| q / unit).collect();
        let (mut lo, mut hi) = (all[0], all[0]);
        for q in &all {
            lo = lo.inf(q);
            hi = hi.sup(q);
        }
        let scale = (hi - lo).amax();
        // Distances below this count as zero (points on a face).
        let eps = 1e-9 * scale.max(lo.amax().max(hi.amax()).max(-lo.amin().min(hi.amin())));
        let mut faces: Vec<Face> = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                for k in j + 1..n {
                    let c = (all[j] - all[i]).cross(&(all[k] - all[i]));
                    let len = c.norm();
                    if len.is_nan() || len <= 1e-12 * scale * scale {
                        continue;
                    }
                    let normal = c / len;
                    let offset = normal.dot(&all[i]);
                    let (mut min, mut max) = (0.0f64, 0.0f64);
                    for q in &all {
                        let s = normal.dot(q) - offset;
                        min = min.min(s);
                        max = max.max(s);
                    }
                    let face = if max <= eps {
                        Face { normal, offset }
                    } else if min >= -eps {
                        Face {
                            normal: -normal,
                            offset: -offset,
                        }
                    } else {
                        continue;
                    };
                    if max - min <= eps {
                        continue; // all points in this plane
                    }
                    let known = faces.iter().any(|f| {
                        (f.normal - face.normal).norm() <= 1e-9
                            && (f.offset - face.offset).abs() <= eps
                    });
                    if !known {
                        faces.push(face);
                    }
                }
            }
        }
        if faces.len() < 4 {
            return Err(bad(
                "the points lie in one plane (or on one line): a convex body needs a volume",
            ));
        }
        let mut used = vec![u32::MAX; n];
        let mut vertices = Vec::new();
        let mut triangles = Vec::new();
        for f in &faces {
            let on: Vec<u32> = (0..n as u32)
                .filter(|&m| (f.normal.dot(&all[m as usize]) - f.offset).abs() <= eps)
                .collect();
            let ring = polygon_around(&on, &all, f.normal, eps);
            let mut ids = Vec::with_capacity(ring.len());
            for &m in &ring {
                if used[m as usize] == u32::MAX {
                    used[m as usize] = vertices.len() as u32;
                    vertices.push(all[m as usize]);
                }
                ids.push(used[m as usize]);
            }
            for t in 1..ids.len().saturating_sub(1) {
                triangles.push([ids[0], ids[t], ids[t + 1]]);
            }
        }
        let centre = vertices.iter().sum::<V3>() / vertices.len() as f64;
        let bound = vertices
            .iter()
            .map(|v| (v - centre).norm())
            .fold(0.0, f64::max);
        Ok(ConvexBody {
            vertices,
            triangles,
            faces,
            centre,
            bound,
            unit: 1.0,
        })
    }

    /// The axis-aligned box `[lo, hi]` (every side > 0).
    pub fn aabb(lo: [f64; 3], hi: [f64; 3]) -> Result<Self, InvalidArgument> {
        if !(0..3).all(|a| lo[a] < hi[a]) {
            return Err(bad(format!(
                "a box needs min < max on every axis, got {lo:?} and {hi:?}"
            )));
        }
        let corners: Vec<[f64; 3]> = (0..8)
            .map(|c| {
                [
                    if c & 1 == 0 { lo[0] } else { hi[0] },
                    if c & 2 == 0 { lo[1] } else { hi[1] },
                    if c & 4 == 0 { lo[2] } else { hi[2] },
                ]
            })
            .collect();
        Self::hull(&corners)
    }

    /// Number of hull vertices.
    pub fn vertex_count(&self) -> usize {
        self.vertices.len()
    }

    /// Number of face planes (a face with many vertices counts once).
    pub fn face_count(&self) -> usize {
        self.faces.len()
    }

    /// Hull vertex `i`.
    pub fn vertex(&self, i: usize) -> Option<[f64; 3]> {
        self.vertices.get(i).map(|v| [v.x, v.y, v.z])
    }

    /// The boundary's triangles (vertex indices, counter-clockwise seen from
    /// outside).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// True when the body is certainly at least `range` away from `p` (its
    /// bounding sphere is): a cheap test before the exact distance.
    pub(crate) fn beyond(&self, p: V3, range: f64) -> bool {
        (self.centre - p).norm() - self.bound >= range
    }

    /// The point of the body nearest to `p` and whether `p` is inside (then
    /// the point is `p` itself).
    pub fn nearest(&self, p: [f64; 3]) -> ([f64; 3], bool) {
        let (q, inside) = self.nearest_v(V3::from(p));
        ([q.x, q.y, q.z], inside)
    }

    fn depth(&self, p: V3) -> (f64, V3) {
        // The face whose plane is nearest from inside (largest n·p − d).
        let mut best = (f64::NEG_INFINITY, V3::z());
        for f in &self.faces {
            let s = f.normal.dot(&p) - f.offset;
            if s > best.0 {
                best = (s, f.normal);
            }
        }
        best
    }

    fn nearest_v(&self, p: V3) -> (V3, bool) {
        if self.depth(p).0 <= 0.0 {
            return (p, true);
        }
        let mut best = (f64::INFINITY, p);
        // Far from metre size in the body's units (exact: a power of two):
        // the nearest point's test multiplies dot products, areas squared.
        let (unit, inv) = (self.unit, 1.0 / self.unit);
        for t in &self.triangles {
            let q = closest_on_triangle(
                p * inv,
                self.vertices[t[0] as usize] * inv,
                self.vertices[t[1] as usize] * inv,
                self.vertices[t[2] as usize] * inv,
            ) * unit;
            let d = ((q - p) * inv).norm_squared();
            if d < best.0 {
                best = (d, q);
            }
        }
        (best.1, false)
    }

    /// Distance from `p` to the body, negative inside (minus the distance to
    /// the boundary).
    pub fn signed_distance(&self, p: [f64; 3]) -> f64 {
        let p = V3::from(p);
        let (s, _) = self.depth(p);
        if s <= 0.0 {
            return s;
        }
        (self.nearest_v(p).0 - p).norm()
    }

    /// The ORCA half-space this body gives an agent of radius `radius` at
    /// `position` (see the module docs); `inv_tau` = 1/τ_obst, `inv_dt` = 1/dt.
    pub(crate) fn plane(&self, position: V3, radius: f64, inv_tau: f64, inv_dt: f64) -> Plane {
        let (depth, face_normal) = self.depth(position);
        // `toward`: unit vector from the agent to the body; `gap`: the
        // signed clearance of the agent's surface.
        let (toward, gap) = if depth <= 0.0 {
            (-face_normal, depth - radius)
        } else {
            let (q, _) = self.nearest_v(position);
            let d = (q - position).norm();
            if d > 0.0 {
                ((q - position) / d, d - radius)
            } else {
                (-face_normal, -radius)
            }
        };
        let rate = if gap > 0.0 { inv_tau } else { inv_dt };
        Plane {
            point: toward * (gap * rate),
            normal: -toward,
        }
    }
}

/// The point of triangle `abc` nearest to `p` (Ericson, Real-Time Collision
/// Detection, 5.1.5).
fn closest_on_triangle(p: V3, a: V3, b: V3, c: V3) -> V3 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// A set of static convex bodies, shared by every world of a batch.
///
/// ```
/// use iavoid::orca::obstacle3::{Bodies, ConvexBody};
/// let bodies = Bodies::new(vec![ConvexBody::aabb([1.0, -1.0, -1.0], [2.0, 1.0, 1.0]).unwrap()]);
/// assert_eq!(bodies.len(), 1);
/// assert_eq!(bodies.signed_distance([0.0, 0.0, 0.0]), 1.0);
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bodies {
    bodies: Vec<ConvexBody>,
}

impl Bodies {
    /// These bodies.
    pub fn new(bodies: Vec<ConvexBody>) -> Self {
        Bodies { bodies }
    }

    /// From point sets, one body (their convex hull) each; errors name
    /// `obstacles` and the body index.
    pub fn from_points(sets: &[Vec<[f64; 3]>]) -> Result<Self, InvalidArgument> {
        let mut bodies = Vec::with_capacity(sets.len());
        for (b, set) in sets.iter().enumerate() {
            bodies.push(ConvexBody::hull(set).map_err(|e| {
                let mut at = vec![b];
                at.extend(e.index.unwrap_or_default());
                InvalidArgument::new("obstacles", e.reason).at(at)
            })?);
        }
        Ok(Bodies { bodies })
    }

    /// Number of bodies.
    pub fn len(&self) -> usize {
        self.bodies.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }

    /// The bodies.
    pub fn iter(&self) -> impl Iterator<Item = &ConvexBody> {
        self.bodies.iter()
    }

    /// The smallest signed distance from `p` to a body (`inf` with none).
    pub fn signed_distance(&self, p: [f64; 3]) -> f64 {
        self.bodies
            .iter()
            .map(|b| b.signed_distance(p))
            .fold(f64::INFINITY, f64::min)
    }

    /// Append the half-spaces of the bodies that can matter within the speed
    /// limit: those nearer than `τ·max_speed + radius` (see the module docs).
    pub(crate) fn push_planes(
        &self,
        position: V3,
        radius: f64,
        max_speed: f64,
        time_horizon: f64,
        dt: f64,
        planes: &mut Vec<Plane>,
    ) {
        let range = time_horizon * max_speed + radius;
        let (inv_tau, inv_dt) = (1.0 / time_horizon, 1.0 / dt);
        for body in &self.bodies {
            if body.beyond(position, range) {
                continue;
            }
            let plane = body.plane(position, radius, inv_tau, inv_dt);
            // `toward·v ≤ c` with c = −normal·point: when c ≥ max_speed the
            // half-space holds the whole speed ball.
            if -plane.normal.dot(&plane.point) >= max_speed {
                continue;
            }
            planes.push(plane);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn cube() -> ConvexBody {
        ConvexBody::aabb([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]).unwrap()
    }

    #[test]
    fn hull_drops_inner_and_face_points() {
        let mut pts: Vec<[f64; 3]> = (0..8)
            .map(|c| [(c & 1) as f64, ((c >> 1) & 1) as f64, ((c >> 2) & 1) as f64])
            .collect();
        pts.push([0.5, 0.5, 0.5]);
        pts.push([0.5, 0.5, 0.0]);
        pts.push([0.5, 0.0, 0.0]);
        let b = ConvexBody::hull(&pts).unwrap();
        assert_eq!((b.vertex_count(), b.face_count()), (8, 6));
        // Closed: every directed edge appears once and its reverse once.
        let mut edges = std::collections::HashMap::new();
        for t in b.triangles() {
            for e in 0..3 {
                *edges.entry((t[e], t[(e + 1) % 3])).or_insert(0) += 1;
            }
        }
        for (&(a, c), &k) in &edges {
            assert_eq!(k, 1);
            assert_eq!(edges.get(&(c, a)), Some(&1));
        }
    }

    #[test]
    fn far_from_metre_size_a_body_is_the_scaled_unit_body() {
        // The hull's normals are cross products (areas) and the nearest point
        // multiplies dot products: at 1e±150 m their norms overflowed or
        // underflowed and a cube was "in one plane".
        let corners = |scale: f64| -> Vec<[f64; 3]> {
            (0..8)
                .map(|c| [(c & 1) as f64, ((c >> 1) & 1) as f64, ((c >> 2) & 1) as f64])
                .map(|q| q.map(|x| x * scale))
                .collect()
        };
        let unit = ConvexBody::hull(&corners(1.0)).unwrap();
        for scale in [1e-150, 2f64.powi(-500), 1e-9, 1e9, 1e150, 2f64.powi(500)] {
            let b = ConvexBody::hull(&corners(scale)).unwrap();
            assert_eq!((b.vertex_count(), b.face_count()), (8, 6), "scale {scale}");
            for q in [
                [2.0, 0.5, 0.5],
                [1.5, 1.5, -0.5],
                [0.5, 0.5, 0.75],
                [-3.0, 2.0, 0.5],
            ] {
                let want = unit.signed_distance(q);
                let got = b.signed_distance(q.map(|x| x * scale)) / scale;
                assert!(
                    (got - want).abs() <= 1e-12 * want.abs(),
                    "{scale} {q:?}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn degenerate_point_sets_are_rejected() {
        assert!(ConvexBody::hull(&[[0.0; 3]; 5]).is_err());
        let line: Vec<[f64; 3]> = (0..5).map(|i| [i as f64, 0.0, 0.0]).collect();
        assert!(ConvexBody::hull(&line).is_err());
        assert!(ConvexBody::hull(&[[f64::NAN, 0.0, 0.0]; 4]).is_err());
        assert!(ConvexBody::aabb([0.0; 3], [1.0, 0.0, 1.0]).is_err());
    }

    #[test]
    fn nearest_point_of_a_cube() {
        let b = cube();
        assert_eq!(b.nearest([3.0, 0.0, 0.0]), ([1.0, 0.0, 0.0], false));
        assert_eq!(b.nearest([3.0, 3.0, 3.0]), ([1.0, 1.0, 1.0], false));
        assert_eq!(b.nearest([0.0, 3.0, 2.0]), ([0.0, 1.0, 1.0], false));
        assert!(b.nearest([0.5, 0.0, 0.0]).1);
        assert_eq!(b.signed_distance([0.5, 0.0, 0.0]), -0.5);
    }

    /// The point nearest `target` in `{v : ‖v‖ ≤ vmax, every plane}`, or
    /// `None` when that set is empty, by enumerating the KKT points of the
    /// convex program: the projections of `target` onto the intersection of
    /// at most 3 boundary planes (ball inactive), and the points of the
    /// sphere nearest `target` within at most 2 boundary planes (ball
    /// active); the feasible one nearest `target` is the optimum. Independent
    /// of the solver (no incremental LP, no projection of planes).
    fn exact_optimum(planes: &[Plane], target: V3, vmax: f64) -> Option<V3> {
        let tol = 1e-9;
        let ok = |v: &V3| v.norm() <= vmax + tol && planes.iter().all(|p| p.violation(*v) <= tol);
        let mut best: Option<V3> = None;
        let mut consider = |c: V3| {
            if c.iter().all(|x| x.is_finite())
                && ok(&c)
                && best.is_none_or(|b| (c - target).norm() < (b - target).norm())
            {
                best = Some(c);
            }
        };
        // Subsets of at most 3 planes, as index lists.
        let m = planes.len();
        let mut subsets: Vec<Vec<usize>> = vec![vec![]];
        for i in 0..m {
            subsets.push(vec![i]);
            for j in i + 1..m {
                subsets.push(vec![i, j]);
                for k in j + 1..m {
                    subsets.push(vec![i, j, k]);
                }
            }
        }
        // The point of {n_k·v = n_k·p_k, k ∈ S} nearest `x`, when the
        // normals are independent.
        let project = |s: &[usize], x: V3| -> Option<V3> {
            let n = s.len();
            if n == 0 {
                return Some(x);
            }
            let gram = nalgebra::DMatrix::<f64>::from_fn(n, n, |a, b| {
                planes[s[a]].normal.dot(&planes[s[b]].normal)
            });
            let rhs = nalgebra::DVector::<f64>::from_fn(n, |a, _| {
                let p = &planes[s[a]];
                p.normal.dot(&x) - p.normal.dot(&p.point)
            });
            if gram.determinant().abs() < 1e-10 {
                return None;
            }
            let lam = gram.lu().solve(&rhs)?;
            Some(x - (0..n).map(|a| planes[s[a]].normal * lam[a]).sum::<V3>())
        };
        for s in &subsets {
            // Ball inactive.
            if let Some(c) = project(s, target) {
                consider(c);
            }
            // Ball active, at most 2 planes.
            match s.len() {
                0 if target.norm() > 0.0 => consider(target * (vmax / target.norm())),
                1 => {
                    let p = &planes[s[0]];
                    let b = p.normal.dot(&p.point);
                    if b.abs() <= vmax {
                        let o = p.normal * b;
                        let rho = (vmax * vmax - b * b).max(0.0).sqrt();
                        let t = target - p.normal * (p.normal.dot(&target) - b);
                        let dir = t - o;
                        if dir.norm() > 0.0 {
                            consider(o + dir * (rho / dir.norm()));
                        }
                    }
                }
                2 => {
                    let u = planes[s[0]].normal.cross(&planes[s[1]].normal);
                    if u.norm() > 1e-9 {
                        let u = u / u.norm();
                        if let Some(q0) = project(s, V3::zeros()) {
                            let h2 = vmax * vmax - q0.norm_squared();
                            if h2 >= 0.0 {
                                consider(q0 + u * h2.sqrt());
                                consider(q0 - u * h2.sqrt());
                            }
                        }
                    }
                }
                _ => {}
            }
        }
        best
    }

    /// The enumeration finds the optimum of small programs known by hand.
    #[test]
    fn exact_optimum_by_hand() {
        let z1 = Plane {
            point: V3::new(0.0, 0.0, 1.0),
            normal: V3::new(0.0, 0.0, 1.0),
        };
        // z ≥ 1 within the ball of 2: nearest to (3, 0, 0) is on the circle z = 1.
        let g = exact_optimum(&[z1], V3::new(3.0, 0.0, 0.0), 2.0).unwrap();
        assert!((g - V3::new(3.0f64.sqrt(), 0.0, 1.0)).norm() < 1e-12);
        // z ≥ 1 and z ≤ -1: empty.
        let zm = Plane {
            point: V3::new(0.0, 0.0, -1.0),
            normal: V3::new(0.0, 0.0, -1.0),
        };
        assert!(exact_optimum(&[z1, zm], V3::zeros(), 2.0).is_none());
        // z ≥ 3 beyond the ball: empty.
        let z3 = Plane {
            point: V3::new(0.0, 0.0, 3.0),
            normal: V3::new(0.0, 0.0, 1.0),
        };
        assert!(exact_optimum(&[z3], V3::zeros(), 2.0).is_none());
        // Inside: the target itself.
        assert_eq!(
            exact_optimum(&[z1], V3::new(0.1, 0.2, 1.5), 2.0),
            Some(V3::new(0.1, 0.2, 1.5))
        );
    }

    fn v3() -> impl Strategy<Value = V3> {
        (-4.0..4.0f64, -4.0..4.0f64, -4.0..4.0f64).prop_map(|(x, y, z)| V3::new(x, y, z))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// The nearest point lies in the body and no sampled point of the
        /// body (a convex combination of its vertices) is nearer.
        #[test]
        fn nearest_is_nearest(
            pts in prop::collection::vec((-2.0..2.0f64, -2.0..2.0f64, -2.0..2.0f64), 4..12),
            p in v3(),
            weights in prop::collection::vec(prop::collection::vec(0.0..1.0f64, 12), 50),
        ) {
            let pts: Vec<[f64; 3]> = pts.iter().map(|&(x, y, z)| [x, y, z]).collect();
            let Ok(body) = ConvexBody::hull(&pts) else { return Ok(()); };
            let (q, inside) = body.nearest_v(p);
            prop_assert!(body.depth(q).0 <= 1e-9);
            if inside {
                prop_assert_eq!(q, p);
                return Ok(());
            }
            let d = (q - p).norm();
            for w in &weights {
                let w = &w[..body.vertex_count()];
                let total: f64 = w.iter().sum();
                if total <= 0.0 { continue; }
                let s: V3 = body.vertices.iter().zip(w).map(|(v, &c)| v * c).sum::<V3>() / total;
                prop_assert!((s - p).norm() >= d - 1e-9);
            }
        }

        /// A velocity the body's half-space allows reaches no point of the
        /// body within the horizon: the distance from the path to the body is
        /// at least the agent's radius (checked at the path's nearest point,
        /// found by ternary search on the convex distance function).
        #[test]
        fn allowed_velocity_does_not_touch(
            p in v3(),
            v in v3(),
            radius in 0.1..1.0f64,
            tau in 0.5..5.0f64,
        ) {
            let body = cube();
            prop_assume!(body.signed_distance([p.x, p.y, p.z]) > radius);
            let plane = body.plane(p, radius, 1.0 / tau, 4.0);
            prop_assume!(plane.violation(v) <= 0.0);
            let dist = |t: f64| {
                let x = p + v * t;
                body.signed_distance([x.x, x.y, x.z])
            };
            let (mut lo, mut hi) = (0.0, tau);
            for _ in 0..200 {
                let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
                if dist(m1) < dist(m2) { hi = m2 } else { lo = m1 }
            }
            prop_assert!(dist(lo) >= radius - 1e-9, "min distance {} < r {}", dist(lo), radius);
        }

        /// ORCA 3D among bodies and agents never leaves the feasible set when
        /// one exists, checked against an independent brute-force search (a
        /// grid over the speed ball): if any grid velocity satisfies every
        /// half-space, the solver's does too and is no further from the
        /// preferred velocity; if only the obstacle half-spaces can be met,
        /// the solver's velocity still meets them.
        #[test]
        fn orca3_stays_in_the_feasible_set(
            bodies in prop::collection::vec((v3(), 0.3..2.0f64), 1..4),
            neighbours in prop::collection::vec((v3(), v3()), 0..4),
            vel in v3(),
            pref in v3(),
        ) {
            use crate::agent::{PointAgent, PointNeighbor};
            use crate::orca::{orca3_among, OrcaParams, OrcaScratch};
            let bodies = Bodies::new(bodies.iter().map(|&(c, h)| {
                ConvexBody::aabb([c.x - h, c.y - h, c.z - h], [c.x + h, c.y + h, c.z + h]).unwrap()
            }).collect());
            let agent = PointAgent::<3> {
                position: V3::new(0.0, 0.0, 0.0),
                velocity: vel * 0.5,
                pref_velocity: pref * 0.5,
                radius: 0.3,
                max_speed: 2.0,
            };
            let nbs: Vec<PointNeighbor<3>> = neighbours.iter().map(|&(p, v)| PointNeighbor {
                rel_position: p * 2.0, rel_velocity: v * 0.5, radius: 0.3,
            }).collect();
            let params = OrcaParams { time_horizon: 3.0, time_horizon_obst: 2.0, dt: 0.25 };
            let mut scratch = OrcaScratch::new();
            let d = orca3_among(&agent, &nbs, &bodies, &params, &mut scratch);
            let planes = scratch.planes.clone();
            let mut hard = Vec::new();
            bodies.push_planes(agent.position, agent.radius, 2.0, 2.0, 0.25, &mut hard);
            prop_assert_eq!(&planes[..hard.len()], &hard[..]);
            prop_assert!(d.velocity.norm() <= 2.0 + 1e-9);
            let worst = |ps: &[Plane], v: V3| ps.iter().map(|p| p.violation(v)).fold(f64::NEG_INFINITY, f64::max);
            let steps = 24;
            let (mut all_ok, mut hard_ok) = (None::<V3>, false);
            for i in 0..=steps { for j in 0..=steps { for k in 0..=steps {
                let g = V3::new(i as f64, j as f64, k as f64) * (4.0 / steps as f64) - V3::repeat(2.0);
                if g.norm() > 2.0 { continue; }
                if worst(&hard, g) <= 0.0 {
                    hard_ok = true;
                    if worst(&planes, g) <= 0.0 {
                        let better = all_ok.is_none_or(|b| (g - agent.pref_velocity).norm() < (b - agent.pref_velocity).norm());
                        if better { all_ok = Some(g); }
                    }
                }
            }}}
            if let Some(g) = all_ok {
                prop_assert!(!d.region_empty);
                prop_assert!(worst(&planes, d.velocity) <= 1e-9, "left the feasible set by {}", worst(&planes, d.velocity));
                prop_assert!((d.velocity - agent.pref_velocity).norm() <= (g - agent.pref_velocity).norm() + 1e-9);
            }
            if hard_ok {
                prop_assert!(worst(&hard, d.velocity) <= 1e-9, "obstacle half-space violated by {}", worst(&hard, d.velocity));
            }
        }

        /// ORCA 3D among bodies and agents against an independent exact
        /// solution of its program, min ‖v − v_pref‖ over the half-spaces and
        /// the speed ball, by brute-force enumeration of the KKT points
        /// ([`exact_optimum`]): when the feasible set is not empty the
        /// solver's velocity lies in it and is as near v_pref as the optimum;
        /// when it is empty the solver says so, and if the obstacle
        /// half-spaces with the ball are not, its velocity keeps every one.
        #[test]
        fn orca3_agrees_with_an_exact_enumeration(
            bodies in prop::collection::vec((v3(), 0.3..2.0f64), 1..4),
            neighbours in prop::collection::vec((v3(), v3()), 0..4),
            vel in v3(),
            pref in v3(),
        ) {
            use crate::agent::{PointAgent, PointNeighbor};
            use crate::orca::{orca3_among, OrcaParams, OrcaScratch};
            let bodies = Bodies::new(bodies.iter().map(|&(c, h)| {
                ConvexBody::aabb([c.x - h, c.y - h, c.z - h], [c.x + h, c.y + h, c.z + h]).unwrap()
            }).collect());
            let agent = PointAgent::<3> {
                position: V3::new(0.0, 0.0, 0.0),
                velocity: vel * 0.5,
                pref_velocity: pref * 0.6,
                radius: 0.3,
                max_speed: 2.0,
            };
            let nbs: Vec<PointNeighbor<3>> = neighbours.iter().map(|&(p, v)| PointNeighbor {
                rel_position: p * 2.0, rel_velocity: v * 0.5, radius: 0.3,
            }).collect();
            let params = OrcaParams { time_horizon: 3.0, time_horizon_obst: 2.0, dt: 0.25 };
            let mut scratch = OrcaScratch::new();
            let d = orca3_among(&agent, &nbs, &bodies, &params, &mut scratch);
            let planes = scratch.planes.clone();
            let mut hard = Vec::new();
            bodies.push_planes(agent.position, agent.radius, 2.0, 2.0, 0.25, &mut hard);
            prop_assert_eq!(&planes[..hard.len()], &hard[..]);
            let worst = |ps: &[Plane], v: V3| ps.iter().map(|p| p.violation(v)).fold(f64::NEG_INFINITY, f64::max);
            if let Some(g) = exact_optimum(&planes, agent.pref_velocity, 2.0) {
                prop_assert!(!d.region_empty);
                prop_assert!(worst(&planes, d.velocity) <= 1e-7, "left the feasible set by {}", worst(&planes, d.velocity));
                prop_assert!(d.velocity.norm() <= 2.0 + 1e-9);
                let (got, best) = ((d.velocity - agent.pref_velocity).norm(), (g - agent.pref_velocity).norm());
                prop_assert!(got <= best + 1e-7, "{} farther from v_pref than the optimum {}", got, best);
            } else {
                prop_assert!(d.region_empty, "an empty program reported solved");
                if exact_optimum(&hard, agent.pref_velocity, 2.0).is_some() {
                    prop_assert!(worst(&hard, d.velocity) <= 1e-7, "obstacle half-space violated by {}", worst(&hard, d.velocity));
                }
            }
        }

        /// The half-space is tight: its apex velocity touches the body at τ.
        #[test]
        fn apex_velocity_touches_at_horizon(
            p in v3(),
            radius in 0.1..1.0f64,
            tau in 0.5..5.0f64,
        ) {
            let body = cube();
            prop_assume!(body.signed_distance([p.x, p.y, p.z]) > radius);
            let plane = body.plane(p, radius, 1.0 / tau, 4.0);
            let x = p + plane.point * tau;
            prop_assert!((body.signed_distance([x.x, x.y, x.z]) - radius).abs() <= 1e-9);
        }
    }
}
