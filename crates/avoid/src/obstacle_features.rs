//! Static obstacles for Vector Sharing and Interval Avoidance: the obstacle
//! surface near the agent cut into small pieces, each a static neighbour.
//!
//! VS and IA avoid what can be described as a neighbour: a relative
//! position, a relative velocity and a radius. A static obstacle is given to
//! them as the pieces of its surface within reach (the obstacles nearer than
//! [`OBSTACLE_HORIZON`] seconds at the speed limit, plus the agent's radius
//! and, under uncertainty, its position box), each an axis-aligned box `P`
//! that holds one part of the surface:
//!
//! * 2D: every polygon edge that faces the agent (the edges ORCA considers)
//!   is halved until each part is no longer than `max(r_i, KAPPA·d)`, `d` the
//!   part's distance from the agent; a part's box is its bounding box.
//! * 3D: every convex body's bounding box is halved along its longest side
//!   until each cell is no larger than `max(r_i, KAPPA·d)`; cells that cannot
//!   meet the body's surface (wholly outside it or wholly inside it, by the
//!   signed distance of the cell's centre against its half-diagonal) are
//!   dropped. The kept cells cover the whole surface within reach.
//!
//! Far pieces are coarse and near ones fine, so an agent sees a few dozen
//! pieces at most ([`MAX_PIECES`]: past it, pieces are kept unsplit).
//!
//! **Point form (VS).** The point nearest the agent's position estimate of
//! each facing edge or body (one unsplit piece each), as a neighbour at
//! rest: `p = q − p_i`, `v = −v_i`, radius 0.
//!
//! **Interval form (IA).** With the agent's position box `[p_i]` (which
//! holds its true position in the obstacles' frame: the own-position
//! uncertainty plus the range/bearing uncertainty to the obstacle), the piece
//! is the box neighbour `[p] = P − [p_i]`, `[v] = −[v_i]`, radius `[0, 0]`,
//! evaluated in outward-rounded interval arithmetic. Every point `q` of the
//! surface part, every position in `[p_i]` and every velocity in `[v_i]`
//! give a relative state inside these boxes, so IA's region for the piece,
//! built and intersected like a neighbour's, encloses the point construction
//! for every state consistent with the boxes (IA's inclusion property).
//!
//! An obstacle does not move aside: VS and IA take the whole correction
//! (share 1) for these pieces, whatever their share rule for neighbours.
//!
//! ```
//! use iavoid::agent::Vector;
//! use iavoid::obstacle_features::{pieces2, FeatureScratch};
//! use iavoid::orca::Obstacles;
//! // A 10 m wall 2 m ahead of an agent of radius 0.5 with a 2 m/s limit.
//! let wall = Obstacles::new(&[vec![[2.0, -5.0], [2.0, 5.0]]]).unwrap();
//! let mut s = FeatureScratch::default();
//! let pieces = pieces2(&wall, Vector::<2>::zeros(), 0.0, 0.5, 2.0, &mut s);
//! assert!(pieces.len() > 4);
//! // Fine where near, coarse where far; each holds its nearest point.
//! let nearest = pieces.iter().map(|p| p.near.norm()).fold(f64::INFINITY, f64::min);
//! assert!((nearest - 2.0).abs() < 1e-12);
//! for p in pieces {
//!     assert!((0..2).all(|k| p.lo[k] <= p.near[k] && p.near[k] <= p.hi[k]));
//! }
//! ```

use crate::agent::{BoxAgent, BoxNeighbor, PointAgent, PointNeighbor, Vector};
use crate::orca::{Bodies, ConvexBody, Obstacles};
use iavoid_interval::{IVec, Interval};

/// A piece's largest extent, as a fraction of its distance from the agent
/// (below the agent's radius pieces are not split further).
pub const KAPPA: f64 = 0.5;

/// Pieces per agent beyond which no piece is split further.
pub const MAX_PIECES: usize = 48;

/// Cells per body beyond which none is split further, for the VO family's
/// 3D cones (each cone costs candidates against every other).
pub const CONE_CELLS: usize = 16;

/// One piece of an obstacle's surface, in the obstacles' (world) frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece<const D: usize> {
    /// Lower corner of the box that holds the piece.
    pub lo: Vector<D>,
    /// Upper corner.
    pub hi: Vector<D>,
    /// The piece's point nearest the agent's position estimate (in the box).
    pub near: Vector<D>,
}

impl<const D: usize> Piece<D> {
    /// The piece as a neighbour at rest for an agent at `position` moving at
    /// `velocity` (VS's point form).
    pub fn point_neighbor(&self, position: &Vector<D>, velocity: &Vector<D>) -> PointNeighbor<D> {
        PointNeighbor {
            rel_position: self.near - position,
            rel_velocity: -velocity,
            radius: 0.0,
        }
    }

    /// The piece as a box neighbour at rest for an agent whose position lies
    /// in `position` and velocity in `velocity` (IA's interval form; see the
    /// module docs).
    pub fn box_neighbor(&self, position: &IVec<D>, velocity: &IVec<D>) -> BoxNeighbor<D> {
        BoxNeighbor {
            rel_position: IVec::<D>::from_fn(|k, _| {
                let piece = Interval::point(self.lo[k]).hull(Interval::point(self.hi[k]));
                piece - position[k]
            }),
            rel_velocity: velocity.map(|x| -x),
            radius: Interval::point(0.0),
        }
    }
}

/// Reusable buffers for the pieces of one agent's call (once grown,
/// calls allocate nothing).
#[derive(Clone, Debug)]
pub struct FeatureScratch<const D: usize> {
    edges: Vec<(f64, u32)>,
    stack: Vec<(u32, bool)>,
    work: Vec<(Vector<D>, Vector<D>)>,
    pieces: Vec<Piece<D>>,
    points: Vec<PointNeighbor<D>>,
    boxes: Vec<BoxNeighbor<D>>,
    /// Pieces beyond which none is split further (this call's).
    cap: usize,
}

impl<const D: usize> Default for FeatureScratch<D> {
    fn default() -> Self {
        FeatureScratch {
            edges: Vec::new(),
            stack: Vec::new(),
            work: Vec::new(),
            pieces: Vec::new(),
            points: Vec::new(),
            boxes: Vec::new(),
            cap: MAX_PIECES,
        }
    }
}

impl FeatureScratch<3> {
    /// The cells of one body within reach of an exactly known agent (see
    /// [`pieces3`]).
    pub(crate) fn pieces_of(
        &mut self,
        body: &ConvexBody,
        position: Vector<3>,
        radius: f64,
        max_speed: f64,
    ) -> &[Piece<3>] {
        self.pieces.clear();
        self.cap = CONE_CELLS;
        body_pieces(body, position, 0.0, radius, max_speed, self);
        self.cap = MAX_PIECES;
        &self.pieces
    }
}

/// The obstacles of dimension `D`: polygons in 2D, convex bodies in 3D.
pub trait Surface<const D: usize> {
    /// The pieces within reach of an agent at `position` (the estimate;
    /// `spread` the half-diagonal of its position box, 0 when exact), of
    /// radius `radius` and speed limit `max_speed`.
    fn pieces<'s>(
        &self,
        position: Vector<D>,
        spread: f64,
        radius: f64,
        max_speed: f64,
        s: &'s mut FeatureScratch<D>,
    ) -> &'s [Piece<D>];
}

impl Surface<2> for Obstacles {
    fn pieces<'s>(
        &self,
        position: Vector<2>,
        spread: f64,
        radius: f64,
        max_speed: f64,
        s: &'s mut FeatureScratch<2>,
    ) -> &'s [Piece<2>] {
        pieces2(self, position, spread, radius, max_speed, s)
    }
}

impl Surface<3> for Obstacles {
    fn pieces<'s>(
        &self,
        position: Vector<3>,
        spread: f64,
        radius: f64,
        max_speed: f64,
        s: &'s mut FeatureScratch<3>,
    ) -> &'s [Piece<3>] {
        pieces3(self.bodies(), position, spread, radius, max_speed, s)
    }
}

/// The obstacles near `agent` as neighbours at rest (VS's point form), for
/// [`crate::vs::vs_among`].
pub fn point_statics<'s, const D: usize>(
    obstacles: &Obstacles,
    agent: &PointAgent<D>,
    s: &'s mut FeatureScratch<D>,
) -> &'s [PointNeighbor<D>]
where
    Obstacles: Surface<D>,
{
    s.points.clear();
    if obstacles.is_empty() {
        return &s.points;
    }
    // One piece per facing edge or per body: its nearest point steers VS
    // (the velocity obstacles keep it clear, vo::clear_of_obstacles2/3).
    s.cap = 0;
    obstacles.pieces(agent.position, 0.0, agent.radius, agent.max_speed, s);
    s.cap = MAX_PIECES;
    let FeatureScratch { pieces, points, .. } = s;
    points.extend(
        pieces
            .iter()
            .map(|p| p.point_neighbor(&agent.position, &agent.velocity)),
    );
    points
}

/// The obstacles near an agent whose position lies in `position` (in the
/// obstacles' frame) as box neighbours at rest (IA's interval form).
pub fn box_statics<'s, const D: usize>(
    obstacles: &Obstacles,
    agent: &BoxAgent<D>,
    position: &IVec<D>,
    s: &'s mut FeatureScratch<D>,
) -> &'s [BoxNeighbor<D>]
where
    Obstacles: Surface<D>,
{
    s.boxes.clear();
    if obstacles.is_empty() {
        return &s.boxes;
    }
    let estimate = position.map(|x| x.mid());
    obstacles.pieces(estimate, spread(position), agent.radius, agent.max_speed, s);
    let FeatureScratch { pieces, boxes, .. } = s;
    boxes.extend(
        pieces
            .iter()
            .map(|p| p.box_neighbor(position, &agent.velocity)),
    );
    boxes
}

/// Obstacles nearer than this many seconds at the agent's speed limit (plus
/// its radius) are avoided (s), by every method that avoids them.
pub const OBSTACLE_HORIZON: f64 = 5.0;

/// How far obstacles count: [`OBSTACLE_HORIZON`] seconds at `max_speed`,
/// plus `radius` and the position box's half-diagonal `spread`.
fn reach(radius: f64, max_speed: f64, spread: f64) -> f64 {
    let speed = if max_speed > 0.0 { max_speed } else { 0.0 };
    OBSTACLE_HORIZON * speed + radius + spread
}

/// The longest a piece `d` metres away may be.
fn limit(radius: f64, d: f64) -> f64 {
    radius.max(KAPPA * d)
}

/// The pieces of the polygon edges that face an agent at `position` (the
/// estimate; `spread` the half-diagonal of its position box, 0 when exact),
/// of radius `radius` and speed limit `max_speed`.
pub fn pieces2<'s>(
    obstacles: &Obstacles,
    position: Vector<2>,
    spread: f64,
    radius: f64,
    max_speed: f64,
    s: &'s mut FeatureScratch<2>,
) -> &'s [Piece<2>] {
    s.pieces.clear();
    if !obstacles.has_polygons() {
        return &s.pieces;
    }
    let range = reach(radius, max_speed, spread);
    obstacles.nearby_edges(position, range * range, &mut s.edges, &mut s.stack);
    for &(_, e) in s.edges.iter() {
        let Some((a, next, _)) = obstacles.vertex(e as usize) else {
            continue;
        };
        let Some((b, _, _)) = obstacles.vertex(next) else {
            continue;
        };
        s.work.clear();
        s.work
            .push((Vector::<2>::new(a[0], a[1]), Vector::<2>::new(b[0], b[1])));
        while let Some((a, b)) = s.work.pop() {
            let ab = b - a;
            let len_sq = ab.norm_squared();
            let t = if len_sq > 0.0 {
                ((position - a).dot(&ab) / len_sq).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let near = a + ab * t;
            let d = (near - position).norm();
            if d > range {
                continue;
            }
            let full = s.pieces.len() + s.work.len() + 2 > s.cap;
            if !full && len_sq.sqrt() > limit(radius, d) {
                let m = a + ab * 0.5;
                // The far half first, so the near one is split first.
                let (first, second) = if t < 0.5 {
                    ((m, b), (a, m))
                } else {
                    ((a, m), (m, b))
                };
                s.work.push(first);
                s.work.push(second);
                continue;
            }
            s.pieces.push(Piece {
                lo: a.inf(&b),
                hi: a.sup(&b),
                near,
            });
        }
    }
    &s.pieces
}

/// The pieces of the convex bodies within reach of an agent at `position`
/// (see [`pieces2`] for the other arguments).
pub fn pieces3<'s>(
    bodies: &Bodies,
    position: Vector<3>,
    spread: f64,
    radius: f64,
    max_speed: f64,
    s: &'s mut FeatureScratch<3>,
) -> &'s [Piece<3>] {
    s.pieces.clear();
    for body in bodies.iter() {
        body_pieces(body, position, spread, radius, max_speed, s);
    }
    &s.pieces
}

/// Append the cells of one body within reach to `s`'s pieces (see
/// [`pieces3`]).
pub(crate) fn body_pieces(
    body: &ConvexBody,
    position: Vector<3>,
    spread: f64,
    radius: f64,
    max_speed: f64,
    s: &mut FeatureScratch<3>,
) {
    let range = reach(radius, max_speed, spread);
    let p = [position.x, position.y, position.z];
    {
        if body.beyond(position, range) || body.signed_distance(p) >= range {
            return;
        }
        let (lo, hi) = body_bounds(body);
        s.work.clear();
        s.work.push((lo, hi));
        while let Some((lo, hi)) = s.work.pop() {
            let near = position.sup(&lo).inf(&hi);
            let d = (near - position).norm();
            if d > range {
                continue;
            }
            let centre = (lo + hi) * 0.5;
            let half_diag = (hi - lo).norm() * 0.5;
            let sd = body.signed_distance([centre.x, centre.y, centre.z]);
            if sd > half_diag || sd < -half_diag {
                // Wholly outside, or wholly inside: no surface in this cell.
                continue;
            }
            let ext = hi - lo;
            let axis = ext.imax();
            let full = s.pieces.len() + s.work.len() + 2 > s.cap;
            if !full && ext[axis] > limit(radius, d) {
                let m = 0.5 * (lo[axis] + hi[axis]);
                let (mut hi_a, mut lo_b) = (hi, lo);
                hi_a[axis] = m;
                lo_b[axis] = m;
                let near_first = position[axis] < m;
                let (first, second) = if near_first {
                    ((lo_b, hi), (lo, hi_a))
                } else {
                    ((lo, hi_a), (lo_b, hi))
                };
                s.work.push(first);
                s.work.push(second);
                continue;
            }
            // The body's nearest point when the cell holds it, else the
            // cell's (a point within the cell's half-diagonal of the body).
            let (q, _) = body.nearest(p);
            let q = Vector::<3>::from(q);
            let inside = (0..3).all(|k| lo[k] <= q[k] && q[k] <= hi[k]);
            s.pieces.push(Piece {
                lo,
                hi,
                near: if inside { q } else { near },
            });
        }
    }
}

/// The axis-aligned bounding box of a body's vertices.
fn body_bounds(body: &ConvexBody) -> (Vector<3>, Vector<3>) {
    let mut lo = Vector::<3>::repeat(f64::INFINITY);
    let mut hi = Vector::<3>::repeat(f64::NEG_INFINITY);
    for i in 0..body.vertex_count() {
        if let Some(v) = body.vertex(i) {
            let v = Vector::<3>::from(v);
            lo = lo.inf(&v);
            hi = hi.sup(&v);
        }
    }
    (lo, hi)
}

/// How close (m) the static guard lets an agent's surface come to a piece.
pub const GUARD_MARGIN: f64 = 0.02;

/// The static guard: `velocity` scaled down (never turned) so that the step
/// `velocity·dt` keeps the agent at least `radius + GUARD_MARGIN` from every
/// point of every piece in `statics` (box neighbours at rest,
/// [`box_statics`]), whatever point of the boxes is the true one.
///
/// Per piece, with `m = inf‖[p]‖` and the directions of `[p]` inside the cone
/// of half-angle `δ` about `n̄ = mid([p])/‖mid([p])‖` (every direction when
/// `[p]` may hold 0 or `δ ≥ 90°`), a step `x` satisfies
/// `‖x‖·cos(max(0, θ − δ)) ≤ m − R` (`θ` the angle of `x` from `n̄`), so for
/// every `q` in the box and `t ∈ [0, 1]`, `‖q − t·x‖ ≥ ‖q‖ − t·x·q̂ ≥ R`: the
/// step never brings the agent closer than `R` to the piece. A step that
/// does not approach the cone at all (`θ − δ ≥ 90°`) is left as it is. The
/// pieces cover every obstacle surface within reach, far beyond one step.
/// When a piece cuts the step, the velocity less its component toward that
/// piece (a slide along it), guarded alike, is flown instead if it makes
/// more progress along the wanted velocity.
///
/// ```
/// use iavoid::agent::{BoxNeighbor, Vector};
/// use iavoid::obstacle_features::guard_statics;
/// use iavoid_interval::{IVec, Interval};
/// let i = |lo, hi| Interval::new(lo, hi).unwrap();
/// // A wall piece 0.8 m ahead (±0.1 m): at 2 m/s for 0.25 s the agent would
/// // come within 0.3 m of it; the step is cut to 0.8 − 0.1 − 0.52 = 0.18 m.
/// let piece = BoxNeighbor::<2> {
///     rel_position: IVec::<2>::new(i(0.7, 0.9), i(-0.05, 0.05)),
///     rel_velocity: IVec::<2>::new(i(-2.0, -2.0), i(0.0, 0.0)),
///     radius: Interval::point(0.0),
/// };
/// let v = guard_statics(Vector::<2>::new(2.0, 0.0), &[piece], 0.5, 0.25);
/// assert!(v.x > 0.0 && v.x * 0.25 <= 0.18 + 1e-9 && v.y == 0.0);
/// // Moving away is never cut.
/// let back = guard_statics(Vector::<2>::new(-2.0, 0.0), &[piece], 0.5, 0.25);
/// assert_eq!(back, Vector::<2>::new(-2.0, 0.0));
/// ```
pub fn guard_statics<const D: usize>(
    velocity: Vector<D>,
    statics: &[BoxNeighbor<D>],
    radius: f64,
    dt: f64,
) -> Vector<D> {
    let (scale, binding) = static_scale(velocity, statics, radius, dt);
    let kept = velocity * scale;
    let Some(axis) = binding.filter(|_| scale < 1.0) else {
        return kept;
    };
    // Blocked: also try sliding along the binding piece (the velocity less
    // its component toward it), guarded the same way; keep whichever makes
    // more progress along the wanted velocity.
    let slide = velocity - axis * velocity.dot(&axis).max(0.0);
    let (s2, _) = static_scale(slide, statics, radius, dt);
    let slid = slide * s2;
    if slid.dot(&velocity) > kept.dot(&velocity) * (1.0 + 1e-12) {
        slid
    } else {
        kept
    }
}

/// The largest scale in [0, 1] of `velocity` that [`guard_statics`] allows,
/// and the axis of the piece that binds it.
fn static_scale<const D: usize>(
    velocity: Vector<D>,
    statics: &[BoxNeighbor<D>],
    radius: f64,
    dt: f64,
) -> (f64, Option<Vector<D>>) {
    let step = velocity * dt;
    let len = step.norm();
    if len.is_nan() || len <= 0.0 || statics.is_empty() {
        return (1.0, None);
    }
    let dir = step / len;
    let reach = radius + GUARD_MARGIN;
    let mut scale = 1.0f64;
    let mut binding = None;
    for piece in statics {
        let b = &piece.rel_position;
        // inf‖[p]‖, rounded down.
        let m_sq: f64 = b.iter().map(|x| x.mig() * x.mig()).sum();
        let m = m_sq.sqrt() * (1.0 - 4.0 * f64::EPSILON);
        let slack = m - reach;
        let centre = b.map(|x| x.mid());
        let cn = centre.norm();
        let holds_zero = b.iter().all(|x| x.contains(0.0));
        let approach = if holds_zero || cn.is_nan() || cn <= 0.0 {
            1.0
        } else {
            let axis = centre / cn;
            let mut delta = 0.0f64;
            for k in 0..(1usize << D) {
                let corner = Vector::<D>::from_fn(|a, _| {
                    if k >> a & 1 == 0 {
                        b[a].inf()
                    } else {
                        b[a].sup()
                    }
                });
                let c = corner.norm();
                if c > 0.0 {
                    delta = delta.max((corner.dot(&axis) / c).clamp(-1.0, 1.0).acos());
                }
            }
            // A little wider than computed: the cone must hold every direction.
            let delta = delta + 1e-9;
            if delta >= std::f64::consts::FRAC_PI_2 {
                1.0
            } else {
                let theta = dir.dot(&axis).clamp(-1.0, 1.0).acos();
                (theta - delta).max(0.0).cos()
            }
        };
        if approach <= 1e-12 {
            continue;
        }
        let allowed = slack.max(0.0) / approach;
        if allowed < len * scale {
            scale = (allowed / len).max(0.0);
            binding = (cn > 0.0).then(|| centre / cn);
        }
    }
    (scale, binding)
}

/// The half-diagonal of a position box (0 for a point).
pub fn spread<const D: usize>(position: &IVec<D>) -> f64 {
    position
        .iter()
        .map(|x| x.rad() * x.rad())
        .sum::<f64>()
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg_dist(p: Vector<2>, a: Vector<2>, b: Vector<2>) -> f64 {
        let ab = b - a;
        let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
        (p - (a + ab * t)).norm()
    }

    /// The pieces cover every point of a facing edge within reach.
    #[test]
    fn pieces_cover_the_edges_within_reach() {
        let square = vec![[2.0, -3.0], [6.0, -3.0], [6.0, 3.0], [2.0, 3.0]];
        let obs = Obstacles::new(&[square]).unwrap();
        let mut s = FeatureScratch::default();
        let at = Vector::<2>::new(0.0, 0.5);
        let pieces = pieces2(&obs, at, 0.0, 0.5, 2.0, &mut s).to_vec();
        assert!(pieces.len() <= MAX_PIECES);
        // The edge x = 2 faces the agent; its points must each lie in a box.
        for k in 0..=600 {
            let q = Vector::<2>::new(2.0, -3.0 + 6.0 * k as f64 / 600.0);
            let held = pieces
                .iter()
                .any(|p| (0..2).all(|i| p.lo[i] <= q[i] && q[i] <= p.hi[i]));
            assert!(held, "{q:?} in no piece");
        }
        // The near ones are small, none is longer than the rule allows.
        for p in &pieces {
            let d = (p.near - at).norm();
            assert!((p.hi - p.lo).norm() <= limit(0.5, d) + 1e-12);
            let a = p.lo;
            let b = p.hi;
            assert!((seg_dist(at, a, b) - d).abs() < 1e-9);
        }
    }

    /// Cells cover a box body's surface within reach and none lies inside.
    #[test]
    fn cells_cover_the_surface_of_a_body() {
        let body = ConvexBody::aabb([2.0, -2.0, -1.0], [2.4, 2.0, 3.0]).unwrap();
        let bodies = Bodies::new(vec![body.clone()]);
        let mut s = FeatureScratch::default();
        let at = Vector::<3>::new(0.0, 0.3, 1.0);
        let pieces = pieces3(&bodies, at, 0.0, 0.5, 2.0, &mut s).to_vec();
        assert!(!pieces.is_empty() && pieces.len() <= MAX_PIECES);
        for iy in 0..=40 {
            for iz in 0..=40 {
                let q = Vector::<3>::new(2.0, -2.0 + 0.1 * iy as f64, -1.0 + 0.1 * iz as f64);
                let held = pieces
                    .iter()
                    .any(|p| (0..3).all(|i| p.lo[i] <= q[i] && q[i] <= p.hi[i]));
                assert!(held, "{q:?} in no cell");
            }
        }
        let (nearest, _) = body.nearest([0.0, 0.3, 1.0]);
        assert!(pieces
            .iter()
            .any(|p| (p.near - Vector::<3>::from(nearest)).norm() < 1e-12));
    }

    /// The box form encloses the point form for every position in the box.
    #[test]
    fn box_neighbor_encloses_point_neighbors() {
        let piece = Piece {
            lo: Vector::<2>::new(2.0, -0.5),
            hi: Vector::<2>::new(2.0, 0.5),
            near: Vector::<2>::new(2.0, 0.0),
        };
        let pos = IVec::<2>::new(
            Interval::new(-0.1, 0.1).unwrap(),
            Interval::new(-0.2, 0.0).unwrap(),
        );
        let vel = IVec::<2>::new(
            Interval::new(0.9, 1.1).unwrap(),
            Interval::new(-0.1, 0.1).unwrap(),
        );
        let b = piece.box_neighbor(&pos, &vel);
        for (px, py, vx, vy) in [
            (-0.1, -0.2, 0.9, -0.1),
            (0.1, 0.0, 1.1, 0.1),
            (0.0, -0.1, 1.0, 0.0),
        ] {
            let n = piece.point_neighbor(&Vector::<2>::new(px, py), &Vector::<2>::new(vx, vy));
            assert!((0..2).all(|k| b.rel_position[k].contains(n.rel_position[k])));
            assert!((0..2).all(|k| b.rel_velocity[k].contains(n.rel_velocity[k])));
        }
        assert_eq!(b.radius, Interval::point(0.0));
    }
}
