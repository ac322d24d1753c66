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

/// The static guard: `velocity` scaled down so that the step `velocity·dt`
/// keeps the agent at least `radius + GUARD_MARGIN` from every point of every
/// piece in `statics` (box neighbours at rest, [`box_statics`]), whatever
/// point of the boxes is the true one.
///
/// Per piece `[p]` the test is exact: the agent's centre moves along the
/// segment `t·x`, `t ∈ [0, s]`, and the distance from `t·x` to the box,
/// `f(t)² = Σ_k max(lo_k − t·x_k, 0, t·x_k − hi_k)²`, is a convex piecewise
/// quadratic in `t` (its pieces end where `t·x_k` meets `lo_k` or `hi_k`), so
/// the first `t` where it falls below `R² = (radius + GUARD_MARGIN)²` is a
/// root of one of at most `2D + 1` quadratics. The scale is that `t`
/// (computed for `R` padded by 1e-9 m, which covers the rounding of a
/// quadratic over boxes within reach), so for every `q` in the box and every
/// `t ∈ [0, s]`, `‖q − t·x‖ ≥ R`. One threshold serves every piece: an agent
/// that a step left inside the pad keeps its clearance (less 1e-14 of it
/// for rounding, never below `R − 1e-10 m`), so it can slide along a wall
/// cut into several pieces. When a piece is already closer than `R`
/// (a box that grew, an overlapping start) only a step that approaches no
/// point of it (`max over [p] of x·q ≤ 0`) is flown, else none. Moving along a wall at the margin is
/// therefore allowed, as is turning a corner. When a piece cuts the step, the
/// velocity less its component toward that piece's nearest point (a slide
/// along it), guarded alike, is flown instead if it makes more progress along
/// the wanted velocity.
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
/// // Along a wall 0.52 m away, at the margin: not cut.
/// let wall = BoxNeighbor::<2> {
///     rel_position: IVec::<2>::new(i(0.52, 0.6), i(-2.0, 2.0)),
///     ..piece
/// };
/// let along = guard_statics(Vector::<2>::new(0.0, 1.5), &[wall], 0.5, 0.25);
/// assert_eq!(along, Vector::<2>::new(0.0, 1.5));
/// ```
pub fn guard_statics<const D: usize>(
    velocity: Vector<D>,
    statics: &[BoxNeighbor<D>],
    radius: f64,
    dt: f64,
) -> Vector<D> {
    guard_statics_within(velocity, statics, radius, dt, |_| f64::INFINITY)
}

/// [`guard_statics`] under a further speed limit per direction: `limit(u)`
/// is the largest speed along the unit direction `u` that other bounds allow
/// (any slower speed along `u` must be allowed too), e.g. IA's interval cell
/// guard for its neighbours. `velocity` itself
/// is taken as allowed; a slide is flown at most at `limit` of its direction.
///
/// ```
/// use iavoid::agent::{BoxNeighbor, Vector};
/// use iavoid::obstacle_features::guard_statics_within;
/// use iavoid_interval::{IVec, Interval};
/// let i = |lo, hi| Interval::new(lo, hi).unwrap();
/// // A wall ahead at the margin: the slide along it (+y) is held to 0.4 m/s.
/// let wall = BoxNeighbor::<2> {
///     rel_position: IVec::<2>::new(i(0.52, 0.6), i(-2.0, 2.0)),
///     rel_velocity: IVec::<2>::new(i(-1.0, -1.0), i(-1.0, -1.0)),
///     radius: Interval::point(0.0),
/// };
/// let v = guard_statics_within(Vector::<2>::new(1.0, 1.0), &[wall], 0.5, 0.25, |u| {
///     if u.y > 0.5 { 0.4 } else { f64::INFINITY }
/// });
/// assert!(v.x.abs() < 1e-12 && (v.y - 0.4).abs() < 1e-12);
/// ```
pub fn guard_statics_within<const D: usize>(
    velocity: Vector<D>,
    statics: &[BoxNeighbor<D>],
    radius: f64,
    dt: f64,
    limit: impl Fn(&Vector<D>) -> f64,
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
    let mut slid = slide * s2;
    let n = slid.norm();
    if n > 0.0 {
        let cap = limit(&(slid / n));
        if cap.is_nan() || cap < n {
            slid *= cap.max(0.0) / n;
        }
    }
    if slid.dot(&velocity) > kept.dot(&velocity) * (1.0 + 1e-12) {
        slid
    } else {
        kept
    }
}

/// Padding (m) of the guard's reach that covers the rounding of its
/// quadratics (boxes within reach are within tens of metres: their rounding
/// is below 1e-12 m).
const ROUNDING_PAD: f64 = 1e-9;

/// The largest `s ∈ [0, 1]` such that the segment `[0, s·x]` stays at least
/// `reach` from the box `[lo, hi]` (`f(0) ≥ reach` assumed), by the first
/// root of the piecewise quadratic `f(t)²` ([`guard_statics`]).
fn first_entry<const D: usize>(x: &Vector<D>, b: &IVec<D>, reach_sq: f64) -> f64 {
    // Breakpoints in (0, 1) where an axis changes case.
    let mut cuts = [1.0f64; 7];
    let mut n = 0;
    for k in 0..D {
        if x[k] != 0.0 {
            for edge in [b[k].inf(), b[k].sup()] {
                let t = edge / x[k];
                if t > 0.0 && t < 1.0 {
                    cuts[n] = t;
                    n += 1;
                }
            }
        }
    }
    let cuts = &mut cuts[..=n];
    cuts.sort_by(f64::total_cmp);
    let mut a = 0.0f64;
    for &b_end in cuts.iter() {
        // The case of each axis over (a, b_end), read at its middle:
        // g_k(t) = c_k + d_k t below the box, above it, or 0 inside.
        let m = 0.5 * (a + b_end);
        let (mut qa, mut qb, mut qc) = (0.0f64, 0.0f64, 0.0f64);
        for k in 0..D {
            let y = m * x[k];
            let (c, d) = if y < b[k].inf() {
                (b[k].inf(), -x[k])
            } else if y > b[k].sup() {
                (-b[k].sup(), x[k])
            } else {
                continue;
            };
            qa += d * d;
            qb += c * d;
            qc += c * c;
        }
        // f² = qa t² + 2 qb t + qc on [a, b_end]: the first t in it where
        // f² < reach² (f² ≥ reach² on [0, a]). Touching is not entering.
        let c0 = qc - reach_sq;
        let entry = if qa > 0.0 {
            let disc = qb * qb - qa * c0;
            if disc > 0.0 {
                // Both roots, each in its cancellation-free form.
                let s = disc.sqrt();
                let (t1, t2) = if qb < 0.0 {
                    (c0 / (-qb + s), (-qb + s) / qa)
                } else {
                    ((-qb - s) / qa, c0 / (-qb - s))
                };
                (t2 >= a).then_some(t1.max(a))
            } else {
                None
            }
        } else if qb < 0.0 {
            Some((-c0 / (2.0 * qb)).max(a))
        } else {
            None
        };
        if let Some(t) = entry {
            if t <= b_end {
                return t.clamp(0.0, 1.0);
            }
        }
        a = b_end;
    }
    1.0
}

/// The largest scale in [0, 1] of `velocity` that [`guard_statics`] allows,
/// and the direction of the nearest point of the piece that binds it.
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
    let promised = radius + GUARD_MARGIN;
    let target_sq = (promised + ROUNDING_PAD) * (promised + ROUNDING_PAD);
    let floor = promised - 0.1 * ROUNDING_PAD;
    let floor_sq = floor * floor;
    // Each box's point nearest the agent; the agent's clearance f(0)² is the
    // least of their squared norms.
    let nearest = |b: &IVec<D>| b.map(|x| 0.0f64.clamp(x.inf(), x.sup()));
    let clearance_sq = statics
        .iter()
        .map(|p| nearest(&p.rel_position).norm_squared())
        .fold(f64::INFINITY, f64::min);
    // One threshold for every piece: `promised + pad`, or, when a step left
    // the agent inside the pad, its clearance now less a relative 1e-14 for
    // rounding (≈ 3e-15 m a step), never below `promised` − 1e-10 m.
    let thr_sq = target_sq.min(clearance_sq * (1.0 - 1e-14)).max(floor_sq);
    let mut scale = 1.0f64;
    let mut binding = None;
    for piece in statics {
        let b = &piece.rel_position;
        let near = nearest(b);
        let f0_sq = near.norm_squared();
        let allowed = if f0_sq >= floor_sq {
            first_entry(&step, b, thr_sq)
        } else {
            // Already nearer than promised (a box that grew, an overlapping
            // start): only a step that approaches no point of the box, so
            // no point comes nearer than it is.
            let approach: f64 = (0..D)
                .map(|k| (step[k] * b[k].inf()).max(step[k] * b[k].sup()))
                .sum();
            if approach <= 0.0 {
                1.0
            } else {
                0.0
            }
        };
        if allowed < scale {
            scale = allowed;
            let nn = near.norm();
            binding = if nn > 0.0 {
                Some(near / nn)
            } else {
                let centre = b.map(|x| x.mid());
                let cn = centre.norm();
                (cn > 0.0).then(|| centre / cn)
            };
        }
    }
    (scale, binding)
}

/// A point method's agent for a sensed position box `[p_i]`: the static
/// obstacles are avoided as seen from the box's midpoint by the ball of
/// radius `r_i + h`, `h` the box's half-diagonal ([`spread`], rounded up),
/// which holds the agent's disc at every position in the box; so a method
/// that keeps that ball clear of the obstacles (ORCA's obstacle lines or
/// planes, the VO family's static cones) keeps the true disc clear too. The
/// point methods read the neighbours only through `r_i + r_j` (VS through
/// `r_i + f·r_j`, its safety factor `f`), so each neighbour's radius is
/// lowered by `h` (VS: `h / f`) and avoiding them is unchanged. `weight` is
/// that `f` ([`crate::method::Solver::radius_weight`]); `None` (IA, which
/// reads boxes) or a point position (`h = 0`) leave everything as it is; so
/// does VS with `f = 0`, whose agent radius then also grows for neighbours.
///
/// ```
/// use iavoid::agent::{PointAgent, PointNeighbor, Vector};
/// use iavoid::obstacle_features::grow_for_statics;
/// use iavoid_interval::{IVec, Interval};
/// let mut agent = PointAgent::<2> {
///     position: Vector::<2>::new(0.0, 0.0),
///     velocity: Vector::<2>::zeros(),
///     pref_velocity: Vector::<2>::new(1.0, 0.0),
///     radius: 0.5,
///     max_speed: 2.0,
/// };
/// let mut nbs = [PointNeighbor::<2> {
///     rel_position: Vector::<2>::new(3.0, 0.0),
///     rel_velocity: Vector::<2>::zeros(),
///     radius: 0.5,
/// }];
/// // The position known to ±0.3 m, ±0.4 m: h = 0.5 m.
/// let at = IVec::<2>::new(Interval::new(-0.3, 0.3).unwrap(), Interval::new(-0.4, 0.4).unwrap());
/// grow_for_statics(Some(1.0), &mut agent, &mut nbs, &at); // ORCA's weight
/// assert!(agent.radius >= 1.0 && agent.radius < 1.0 + 1e-12);
/// assert!((agent.radius + nbs[0].radius - 1.0).abs() < 1e-12);
/// ```
pub fn grow_for_statics<const D: usize>(
    weight: Option<f64>,
    agent: &mut PointAgent<D>,
    neighbors: &mut [PointNeighbor<D>],
    position: &IVec<D>,
) {
    let Some(weight) = weight else {
        return;
    };
    let h = spread(position) * (1.0 + 4.0 * f64::EPSILON);
    if h.is_nan() || h <= 0.0 || !h.is_finite() {
        return;
    }
    agent.radius += h;
    if weight > 0.0 {
        let shift = h / weight;
        for nb in neighbors.iter_mut() {
            nb.radius -= shift;
        }
    }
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

    /// An agent at the guard's margin from a wall (cut into pieces) slides
    /// along it at full speed and turns round its end: the guard is exact
    /// along the step, not a bound that stops tangential motion.
    #[test]
    fn guarded_agent_slides_along_a_wall_and_round_its_end() {
        let wall = Obstacles::new(&[vec![[0.0, -6.0], [0.0, 3.0]]]).unwrap();
        let r = 0.5;
        let dt = 0.25;
        let mut at = Vector::<2>::new(-(r + GUARD_MARGIN), -5.0);
        let mut s = FeatureScratch::default();
        let mut full = 0;
        for _ in 0..60 {
            let agent = BoxAgent::<2> {
                velocity: iavoid_interval::from_point(&Vector::<2>::zeros()),
                pref_velocity: Vector::<2>::new(1.0, 1.0),
                radius: r,
                max_speed: 2.0,
                heading: None,
            };
            let position = iavoid_interval::from_point(&at);
            let statics = box_statics(&wall, &agent, &position, &mut s).to_vec();
            // Wanted: into the wall and up; the guard leaves the upward part.
            let v = guard_statics(Vector::<2>::new(1.0, 1.0), &statics, r, dt);
            if (v.y - 1.0).abs() < 1e-9 {
                full += 1;
            }
            at += v * dt;
            let d = seg_dist(at, Vector::<2>::new(0.0, -6.0), Vector::<2>::new(0.0, 3.0));
            assert!(d >= r + GUARD_MARGIN - 1e-9, "{d} at {at:?}");
        }
        assert!(full >= 30, "{full} steps at full speed along the wall");
        assert!(at.x > 0.0 && at.y > 3.0, "round the end: {at:?}");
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
