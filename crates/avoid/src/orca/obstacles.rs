//! Static polygon obstacles with RVO2's semantics: preprocessing (vertex
//! links, edge directions, convexity), the obstacle BSP tree, the query for
//! nearby edges, and the ORCA lines an agent derives from them.
//!
//! RVO2 stores obstacles in a binary space partition whose build *splits*
//! edges that straddle a partition line. A split adds a vertex in the middle
//! of an edge (flagged convex), so the agent then sees two shorter edges and
//! derives up to two ORCA lines where an unsplit edge would give one; and the
//! tree's traversal order decides the order of edges at equal distance (for
//! example the two edges meeting at the corner nearest to the agent), which
//! the "already covered" test depends on. To reproduce RVO2's velocities we
//! build the same tree, with the same split rule, and query it in the same
//! order.

use crate::agent::PointAgent;
use crate::error::InvalidArgument;
use crate::orca::lp2::{det, Line, V2};
use crate::orca::obstacle3::Bodies;

/// Tolerance on `left_of` (an area, m²) in the tree build and on the
/// "already covered" test (RVO2's `RVO_EPSILON`). The build scales it with
/// polygons far from metre size ([`area_tolerance`]); the covered test is
/// done in the agent's own units (see `orca2`).
const EPS: f64 = 1e-5;
/// Polygon sets whose extent is within `2^EXTENT_LOW ..= 2^EXTENT_HIGH` m
/// (4 mm to 17 000 km) keep RVO2's build tolerance [`EPS`] unchanged.
const EXTENT_LOW: i32 = -8;
const EXTENT_HIGH: i32 = 24;
/// No node / no vertex.
const NONE: u32 = u32::MAX;

/// An edge's (left, right) count in RVO2's split search.
type Count = (u32, u32);

/// A node being split, as its children's counts need it.
struct Parent<'a> {
    edges: &'a [u32],
    /// Its edges' full counts, when known.
    counts: Option<&'a [Count]>,
    /// Edges split at this node, with the end each had before.
    changed: &'a [(u32, V2)],
    /// The first vertex made by this node's splits.
    first_new: u32,
}

/// Asks an interruption callback after about every [`Ticker::EVERY`] edge
/// visits of the tree build; remembers a `true`.
struct Ticker<'a> {
    spent: std::cell::Cell<usize>,
    stopped: std::cell::Cell<bool>,
    ask: std::cell::RefCell<&'a mut dyn FnMut() -> bool>,
}

impl<'a> Ticker<'a> {
    const EVERY: usize = 1 << 16;

    fn new(ask: &'a mut dyn FnMut() -> bool) -> Self {
        Ticker {
            spent: std::cell::Cell::new(0),
            stopped: std::cell::Cell::new(false),
            ask: std::cell::RefCell::new(ask),
        }
    }

    /// Count `cost` visits; whether the build is to stop.
    fn tick(&self, cost: usize) -> bool {
        let spent = self.spent.get().saturating_add(cost);
        if spent >= Self::EVERY && !self.stopped.get() {
            self.spent.set(0);
            let stop = (self.ask.borrow_mut())();
            self.stopped.set(stop);
        } else {
            self.spent.set(spent);
        }
        self.stopped.get()
    }
}

/// Index of the first edge with the least (max side, min side) key.
fn best_of(counts: &[Count]) -> usize {
    let key = |&(l, r): &Count| (l.max(r), l.min(r));
    let n = counts.len() as u32;
    let mut best = (0, key(&(n, n)));
    for (k, c) in counts.iter().enumerate() {
        if key(c) < best.1 {
            best = (k, key(c));
        }
    }
    best.0
}

/// One obstacle vertex; the edge from it to `next` is an obstacle edge.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Vertex {
    point: V2,
    /// Unit direction of the edge to `next`.
    direction: V2,
    next: u32,
    prev: u32,
    /// Convex corner (or a 2-vertex segment end, or a split point).
    convex: bool,
}

/// A BSP node: the edge starting at `vertex` and the edges left/right of
/// its line.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Node {
    vertex: u32,
    left: u32,
    right: u32,
}

/// A set of static polygons, preprocessed for ORCA queries, and the 3D
/// convex bodies of [`Bodies`] (a batch of
/// dimension D uses the obstacles of its dimension).
///
/// ```
/// use iavoid::orca::Obstacles;
/// let square = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
/// let obs = Obstacles::new(&[square]).unwrap();
/// assert!(!obs.is_empty());
/// assert_eq!(obs.edge_count(), 4);
/// assert!(Obstacles::new(&[vec![[0.0, 0.0]]]).is_err());
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacles {
    vertices: Vec<Vertex>,
    nodes: Vec<Node>,
    root: u32,
    bodies: Bodies,
    /// The build's tolerance on `left_of` ([`area_tolerance`]).
    area_eps: f64,
}

impl Default for Obstacles {
    fn default() -> Self {
        Obstacles::empty()
    }
}

/// `det(a − c, b − a)`: negative when `c` is right of the line a→b.
#[inline]
fn left_of(a: V2, b: V2, c: V2) -> f64 {
    det(a - c, b - a)
}

/// RVO2's build tolerance [`EPS`] (m²) for polygons whose bounding box is
/// `extent` across. Between `2^EXTENT_LOW` and `2^EXTENT_HIGH` m it is
/// RVO2's 1e-5 m², unchanged; beyond, it is relative to the extent, as for
/// a 16 m map (`EPS · (2^⌊log2 extent⌋ / 16)²`), so a polygon set scaled by
/// a factor is split as at its own scale. (With a fixed 1e-5 m², every edge
/// of a map scaled by 1e-9 is "on both sides" of every other.)
fn area_tolerance(extent: f64) -> f64 {
    if !(extent.is_finite() && extent > 0.0) {
        return EPS;
    }
    let e = extent.log2().floor() as i32;
    if (EXTENT_LOW..=EXTENT_HIGH).contains(&e) {
        return EPS;
    }
    // 2^(2·(e − 4)) in two exact steps (each within the exponent range).
    let half = f64::powi(2.0, e - 4);
    EPS * half * half
}

/// `v / |v|`, or `fallback` when `v` is too short to normalise.
#[inline]
pub(crate) fn unit_or(v: V2, fallback: V2) -> V2 {
    let len_sq = v.norm_squared();
    if len_sq > f64::MIN_POSITIVE {
        v / len_sq.sqrt()
    } else {
        fallback
    }
}

/// Where a finished BSP node is linked.
#[derive(Clone, Copy)]
enum Slot {
    Root,
    Left(u32),
    Right(u32),
}

impl Obstacles {
    /// No obstacles.
    pub fn empty() -> Self {
        Obstacles {
            vertices: Vec::new(),
            nodes: Vec::new(),
            root: NONE,
            bodies: Bodies::default(),
            area_eps: EPS,
        }
    }

    /// 3D convex bodies (no polygons).
    pub fn from_bodies(bodies: Bodies) -> Self {
        Obstacles {
            bodies,
            ..Obstacles::empty()
        }
    }

    /// The 3D convex bodies.
    pub fn bodies(&self) -> &Bodies {
        &self.bodies
    }

    /// True when there are polygons (2D obstacles).
    pub fn has_polygons(&self) -> bool {
        !self.vertices.is_empty()
    }

    /// Build from polygons (vertices counter-clockwise, like RVO2's
    /// `addObstacle`; a 2-vertex polygon is a segment). Errors name
    /// `obstacles` and the polygon/vertex index.
    ///
    /// As in RVO2, a polygon is solid on the right of its edges: listed
    /// counter-clockwise it is a solid block, listed clockwise it is a
    /// boundary that keeps agents inside. Rejected: polygons with fewer than
    /// 2 vertices, non-finite coordinates, and consecutive vertices that
    /// coincide (a zero-length edge has no direction).
    pub fn new(polygons: &[Vec<[f64; 2]>]) -> Result<Self, InvalidArgument> {
        let mut obstacles = Obstacles::unbuilt(polygons)?;
        obstacles.build_tree();
        Ok(obstacles)
    }

    /// [`Obstacles::new`] for a caller that may be interrupted (Ctrl-C):
    /// `interrupted` is asked after about every 2^16 edge visits of the tree
    /// build (well under a millisecond), which gives up with `Ok(None)`
    /// when it says `true`.
    ///
    /// ```
    /// use iavoid::orca::Obstacles;
    /// let square = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    /// let built = Obstacles::new_interruptible(&[square.clone()], &mut || false).unwrap();
    /// assert_eq!(built, Some(Obstacles::new(&[square]).unwrap()));
    /// ```
    pub fn new_interruptible(
        polygons: &[Vec<[f64; 2]>],
        interrupted: &mut dyn FnMut() -> bool,
    ) -> Result<Option<Self>, InvalidArgument> {
        let mut obstacles = Obstacles::unbuilt(polygons)?;
        Ok(obstacles
            .build_tree_with(true, interrupted)
            .then_some(obstacles))
    }

    /// The polygons' vertices, checked and linked, without the tree.
    fn unbuilt(polygons: &[Vec<[f64; 2]>]) -> Result<Self, InvalidArgument> {
        let mut vertices = Vec::new();
        for (p, polygon) in polygons.iter().enumerate() {
            let n = polygon.len();
            if n < 2 {
                return Err(InvalidArgument::new(
                    "obstacles",
                    format!("polygon has {n} vertices; at least 2 are needed"),
                )
                .at(vec![p]));
            }
            if let Some(v) = polygon
                .iter()
                .position(|q| !(q[0].is_finite() && q[1].is_finite()))
            {
                return Err(
                    InvalidArgument::new("obstacles", "vertex coordinates must be finite")
                        .at(vec![p, v]),
                );
            }
            let first = vertices.len() as u32;
            let point = |i: usize| V2::new(polygon[i][0], polygon[i][1]);
            for i in 0..n {
                let next = (i + 1) % n;
                let prev = (i + n - 1) % n;
                let edge = point(next) - point(i);
                if edge.x == 0.0 && edge.y == 0.0 {
                    return Err(InvalidArgument::new(
                        "obstacles",
                        format!("vertex coincides with vertex {next} (zero-length edge)"),
                    )
                    .at(vec![p, i]));
                }
                let convex = n == 2 || left_of(point(prev), point(i), point(next)) >= 0.0;
                vertices.push(Vertex {
                    point: point(i),
                    direction: edge.normalize(),
                    next: first + next as u32,
                    prev: first + prev as u32,
                    convex,
                });
            }
        }
        if vertices.len() >= (NONE as usize) / 4 {
            return Err(InvalidArgument::new("obstacles", "too many vertices"));
        }
        let (mut lo, mut hi) = (V2::repeat(f64::INFINITY), V2::repeat(f64::NEG_INFINITY));
        for v in &vertices {
            lo = lo.inf(&v.point);
            hi = hi.sup(&v.point);
        }
        let extent = (hi - lo).amax();
        Ok(Obstacles {
            vertices,
            nodes: Vec::new(),
            root: NONE,
            bodies: Bodies::default(),
            area_eps: area_tolerance(extent),
        })
    }

    /// True when there are no obstacles (neither polygons nor bodies).
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty() && self.bodies.is_empty()
    }

    /// Number of obstacle edges after the BSP build (an edge split by the
    /// build counts as two, as in RVO2).
    pub fn edge_count(&self) -> usize {
        self.vertices.len()
    }

    /// Vertex `i` after the build (split points are appended after the
    /// polygons' own vertices, as RVO2 numbers them): its point and the
    /// indices of the next and previous vertices on its outline.
    pub fn vertex(&self, i: usize) -> Option<([f64; 2], usize, usize)> {
        self.vertices
            .get(i)
            .map(|v| ([v.point.x, v.point.y], v.next as usize, v.prev as usize))
    }

    /// RVO2's `queryVisibility`: no edge comes between `q1` and `q2`, nor
    /// within `radius` of the segment by RVO2's test (an edge line's sides
    /// prune the tree). An explicit stack: a deep tree cannot overflow.
    ///
    /// ```
    /// use iavoid::orca::Obstacles;
    /// let wall = Obstacles::new(&[vec![[0.0, -1.0], [0.0, 1.0]]]).unwrap();
    /// assert!(!wall.visible([-2.0, 0.0], [2.0, 0.0], 0.0));
    /// assert!(wall.visible([-2.0, 3.0], [2.0, 3.0], 0.0));
    /// assert!(!wall.visible([-2.0, 1.5], [2.0, 1.5], 1.0));
    /// ```
    pub fn visible(&self, q1: [f64; 2], q2: [f64; 2], radius: f64) -> bool {
        let (q1, q2) = (V2::new(q1[0], q1[1]), V2::new(q2[0], q2[1]));
        let r_sq = radius * radius;
        let mut stack = vec![self.root];
        while let Some(id) = stack.pop() {
            if id == NONE {
                continue;
            }
            let node = self.nodes[id as usize];
            let v = &self.vertices[node.vertex as usize];
            let a = v.point;
            let b = self.vertices[v.next as usize].point;
            let side1 = left_of(a, b, q1);
            let side2 = left_of(a, b, q2);
            // Distances, not squared areas (s² overflows beyond ~1e77 m).
            let len = (b - a).norm();
            let clear = |s: f64| (s / len) * (s / len) >= r_sq;
            if side1 >= 0.0 && side2 >= 0.0 {
                stack.push(node.left);
                if !(clear(side1) && clear(side2)) {
                    stack.push(node.right);
                }
            } else if side1 <= 0.0 && side2 <= 0.0 {
                stack.push(node.right);
                if !(clear(side1) && clear(side2)) {
                    stack.push(node.left);
                }
            } else if side1 >= 0.0 && side2 <= 0.0 {
                // Seen from the left to the right, through the edge's back.
                stack.push(node.left);
                stack.push(node.right);
            } else {
                let a_side = left_of(q1, q2, a);
                let b_side = left_of(q1, q2, b);
                let len_q = (q2 - q1).norm();
                // Signs compared, not the product (which underflows to 0
                // or overflows far from metre scale).
                let same_side = a_side == 0.0 || b_side == 0.0 || (a_side > 0.0) == (b_side > 0.0);
                let apart = same_side
                    && (a_side / len_q) * (a_side / len_q) > r_sq
                    && (b_side / len_q) * (b_side / len_q) > r_sq;
                if !apart {
                    return false;
                }
                stack.push(node.left);
                stack.push(node.right);
            }
        }
        true
    }

    /// Build RVO2's BSP tree: at each node pick the edge whose line splits
    /// the others most evenly (minimise (max side, min side)), split edges
    /// crossing that line, recurse. Iterative (an explicit work list), so a
    /// deep tree cannot overflow the stack.
    ///
    /// RVO2's search is quadratic in a node's edges, so a chain of lopsided
    /// nodes (every convex polygon: each edge has all the others on one side)
    /// made the build cubic. A big child that keeps most of its parent's
    /// edges therefore carries every edge's full (left, right) count, updated
    /// from the parent's for the few edges that left, were split or are new:
    /// the same choice as RVO2's search (whose early exit only skips edges
    /// that cannot win), in linear time per node.
    fn build_tree(&mut self) {
        self.build_tree_with(true, &mut || false);
    }

    /// The build; `false` if `interrupted` stopped it.
    fn build_tree_with(
        &mut self,
        carry_counts: bool,
        interrupted: &mut dyn FnMut() -> bool,
    ) -> bool {
        let ticker = Ticker::new(interrupted);
        let all: Vec<u32> = (0..self.vertices.len() as u32).collect();
        let mut work: Vec<(Vec<u32>, Option<Vec<Count>>, Slot)> = vec![(all, None, Slot::Root)];
        let mut changed = Vec::new();
        while let Some((edges, counts, slot)) = work.pop() {
            if edges.is_empty() {
                continue;
            }
            if ticker.tick(edges.len()) {
                return false;
            }
            let split = match &counts {
                Some(c) => best_of(c),
                None => self.best_split(&edges, &ticker),
            };
            let first_new = self.vertices.len() as u32;
            changed.clear();
            let (left, right) = self.partition(&edges, split, &mut changed);
            let id = self.nodes.len() as u32;
            self.nodes.push(Node {
                vertex: edges[split],
                left: NONE,
                right: NONE,
            });
            match slot {
                Slot::Root => self.root = id,
                Slot::Left(parent) => self.nodes[parent as usize].left = id,
                Slot::Right(parent) => self.nodes[parent as usize].right = id,
            }
            let (cl, cr) = if carry_counts {
                let parent = Parent {
                    edges: &edges,
                    counts: counts.as_deref(),
                    changed: &changed,
                    first_new,
                };
                (
                    self.child_counts(&parent, &left, &ticker),
                    self.child_counts(&parent, &right, &ticker),
                )
            } else {
                (None, None)
            };
            if ticker.stopped.get() {
                return false;
            }
            work.push((right, cr, Slot::Right(id)));
            work.push((left, cl, Slot::Left(id)));
        }
        true
    }

    /// What RVO2's search counts for edge `i` against the segment `p`–`q`:
    /// (1, 0) left of `i`'s line, (0, 1) right, (1, 1) straddling.
    fn class(&self, i: u32, p: V2, q: V2) -> Count {
        let a = self.vertices[i as usize].point;
        let b = self.vertices[self.vertices[i as usize].next as usize].point;
        let (s1, s2) = (left_of(a, b, p), left_of(a, b, q));
        let eps = self.area_eps;
        if s1 >= -eps && s2 >= -eps {
            (1, 0)
        } else if s1 <= eps && s2 <= eps {
            (0, 1)
        } else {
            (1, 1)
        }
    }

    /// Edge `j` as a segment (its current end points).
    fn segment(&self, j: u32) -> (V2, V2) {
        let v = &self.vertices[j as usize];
        (v.point, self.vertices[v.next as usize].point)
    }

    /// Every edge's (left, right) count against the other edges of `child`,
    /// when `child` keeps most of its parent's edges (`None` otherwise: the
    /// child then runs RVO2's search itself).
    fn child_counts(
        &self,
        parent: &Parent<'_>,
        child: &[u32],
        ticker: &Ticker<'_>,
    ) -> Option<Vec<Count>> {
        const SMALL: usize = 32;
        let n = child.len();
        if n < SMALL || 4 * n < 3 * parent.edges.len() {
            return None;
        }
        let full = |i: u32| {
            let mut c = (0, 0);
            if ticker.tick(n) {
                return c; // the build stops: the counts are not used
            }
            for &j in child.iter().filter(|&&j| j != i) {
                let (a, b) = self.segment(j);
                let (l, r) = self.class(i, a, b);
                c = (c.0 + l, c.1 + r);
            }
            c
        };
        let Some(counts) = parent.counts else {
            return Some(child.iter().map(|&i| full(i)).collect());
        };
        // Edges split here, looked up by id.
        let mut changed: Vec<(u32, V2)> = parent.changed.to_vec();
        changed.sort_unstable_by_key(|c| c.0);
        let old_end = |j: u32| {
            changed
                .binary_search_by_key(&j, |c| c.0)
                .ok()
                .map(|k| changed[k].1)
        };
        let fresh = |j: u32| j >= parent.first_new || old_end(j).is_some();
        // The child's other edges keep the parent's order: walk both at once.
        // Parent edges the child lacks, or has with another end (split here),
        // are `removed` (as they were); child edges new or split here, `added`.
        let mut removed = Vec::new();
        let mut at = vec![usize::MAX; n];
        let mut k = 0;
        let remove = |j: u32, removed: &mut Vec<(V2, V2)>| match old_end(j) {
            Some(end) => removed.push((self.vertices[j as usize].point, end)),
            None => removed.push(self.segment(j)),
        };
        for (c, &i) in child.iter().enumerate() {
            if fresh(i) {
                continue;
            }
            while parent.edges[k] != i {
                remove(parent.edges[k], &mut removed);
                k += 1;
            }
            at[c] = k;
            k += 1;
        }
        for &j in &parent.edges[k..] {
            remove(j, &mut removed);
        }
        let added: Vec<u32> = child.iter().copied().filter(|&j| fresh(j)).collect();
        if 4 * (removed.len() + 2 * added.len()) > n {
            return Some(child.iter().map(|&i| full(i)).collect());
        }
        let out = child
            .iter()
            .zip(&at)
            .map(|(&i, &k)| {
                if k == usize::MAX {
                    return full(i);
                }
                let (mut l, mut r) = counts[k];
                for &(a, b) in &removed {
                    let (dl, dr) = self.class(i, a, b);
                    (l, r) = (l - dl, r - dr);
                }
                for &j in added.iter().filter(|&&j| j != i) {
                    let (a, b) = self.segment(j);
                    let (dl, dr) = self.class(i, a, b);
                    (l, r) = (l + dl, r + dr);
                }
                (l, r)
            })
            .collect();
        Some(out)
    }

    /// Which side of the line of edge `i` edge `j` lies: (left?, right?);
    /// both when it straddles.
    fn sides(&self, i: u32, j: u32) -> (f64, f64) {
        let a = self.vertices[i as usize].point;
        let b = self.vertices[self.vertices[i as usize].next as usize].point;
        let ja = self.vertices[j as usize].point;
        let jb = self.vertices[self.vertices[j as usize].next as usize].point;
        (left_of(a, b, ja), left_of(a, b, jb))
    }

    /// Index into `edges` of the most balanced splitting edge (RVO2's
    /// search, including its early exit, so ties resolve the same way).
    fn best_split(&self, edges: &[u32], ticker: &Ticker<'_>) -> usize {
        let key = |l: u32, r: u32| (l.max(r), l.min(r));
        let mut best = 0;
        let n = edges.len() as u32;
        let mut best_key = key(n, n);
        for (ii, &i) in edges.iter().enumerate() {
            if ticker.tick(edges.len()) {
                return best; // the build stops: the split is not used
            }
            let (mut l, mut r) = (0, 0);
            for (jj, &j) in edges.iter().enumerate() {
                if ii == jj {
                    continue;
                }
                let (a, b) = self.segment(j);
                let (dl, dr) = self.class(i, a, b);
                (l, r) = (l + dl, r + dr);
                if key(l, r) >= best_key {
                    break;
                }
            }
            if key(l, r) < best_key {
                best_key = key(l, r);
                best = ii;
            }
        }
        best
    }

    /// Sort `edges` (except the splitter) to the left/right of the splitter's
    /// line, splitting straddling edges at the line; each edge split is
    /// listed in `changed` with the end it had before.
    fn partition(
        &mut self,
        edges: &[u32],
        split: usize,
        changed: &mut Vec<(u32, V2)>,
    ) -> (Vec<u32>, Vec<u32>) {
        let i = edges[split];
        let (mut left, mut right) = (Vec::new(), Vec::new());
        for (jj, &j) in edges.iter().enumerate() {
            if jj == split {
                continue;
            }
            let (s1, s2) = self.sides(i, j);
            let eps = self.area_eps;
            if s1 >= -eps && s2 >= -eps {
                left.push(j);
            } else if s1 <= eps && s2 <= eps {
                right.push(j);
            } else {
                let end = self.segment(j).1;
                match self.split_edge(i, j) {
                    Some(new) if s1 > 0.0 => {
                        changed.push((j, end));
                        left.push(j);
                        right.push(new);
                    }
                    Some(new) => {
                        changed.push((j, end));
                        right.push(j);
                        left.push(new);
                    }
                    // The crossing rounds onto an end point: keep the edge
                    // whole, on the side of its end further from the line.
                    None if s1.abs() >= s2.abs() && s1 > 0.0 => left.push(j),
                    None if s1.abs() >= s2.abs() => right.push(j),
                    None if s2 > 0.0 => left.push(j),
                    None => right.push(j),
                }
            }
        }
        (left, right)
    }

    /// Split edge `j` where it crosses the line of edge `i`; the new vertex
    /// starts the second half. `None` if the crossing is not strictly inside.
    fn split_edge(&mut self, i: u32, j: u32) -> Option<u32> {
        let vi = self.vertices[i as usize];
        let a = vi.point;
        let b = self.vertices[vi.next as usize].point;
        let vj = self.vertices[j as usize];
        let j_next = vj.next;
        let ja = vj.point;
        let jb = self.vertices[j_next as usize].point;
        let t = det(b - a, ja - a) / det(b - a, ja - jb);
        let point = ja + t * (jb - ja);
        if !(t.is_finite() && point != ja && point != jb) {
            return None;
        }
        let new = self.vertices.len() as u32;
        self.vertices.push(Vertex {
            point,
            direction: vj.direction,
            next: j_next,
            prev: j,
            convex: true,
        });
        self.vertices[j as usize].next = new;
        self.vertices[j_next as usize].prev = new;
        Some(new)
    }

    /// The edges within `sqrt(range_sq)` of `position` that have `position`
    /// strictly on their right (their outside), nearest first, ties in RVO2's
    /// tree order. `stack` is a reusable traversal buffer.
    pub(crate) fn nearby_edges(
        &self,
        position: V2,
        range_sq: f64,
        out: &mut Vec<(f64, u32)>,
        stack: &mut Vec<(u32, bool)>,
    ) {
        out.clear();
        stack.clear();
        if self.root == NONE {
            return;
        }
        // (node, near side done): visit the near child first, then the node
        // and the far child only if the node's line is within range.
        stack.push((self.root, false));
        while let Some((id, near_done)) = stack.pop() {
            let node = self.nodes[id as usize];
            let v = &self.vertices[node.vertex as usize];
            let a = v.point;
            let b = self.vertices[v.next as usize].point;
            let side = left_of(a, b, position);
            let (near, far) = if side >= 0.0 {
                (node.left, node.right)
            } else {
                (node.right, node.left)
            };
            if !near_done {
                stack.push((id, true));
                if near != NONE {
                    stack.push((near, false));
                }
                continue;
            }
            // A distance squared, not an area squared (which overflows
            // beyond ~1e77 m and underflows below ~1e-77 m).
            let dist_line = side / (b - a).norm();
            if dist_line * dist_line < range_sq {
                if side < 0.0 {
                    self.insert_edge(node.vertex, position, range_sq, out);
                }
                if far != NONE {
                    stack.push((far, false));
                }
            }
        }
    }

    /// Insert edge `e` into `out` (sorted by distance, stable) if in range.
    fn insert_edge(&self, e: u32, position: V2, range_sq: f64, out: &mut Vec<(f64, u32)>) {
        let v = &self.vertices[e as usize];
        let a = v.point;
        let b = self.vertices[v.next as usize].point;
        let edge = b - a;
        let r = (position - a).dot(&edge) / edge.norm_squared();
        let dist_sq = if r < 0.0 {
            (position - a).norm_squared()
        } else if r > 1.0 {
            (position - b).norm_squared()
        } else {
            (position - (a + r * edge)).norm_squared()
        };
        if dist_sq < range_sq {
            out.push((dist_sq, e));
            let mut k = out.len() - 1;
            while k > 0 && dist_sq < out[k - 1].0 {
                out[k] = out[k - 1];
                k -= 1;
            }
            out[k] = (dist_sq, e);
        }
    }

    /// Append the ORCA line of each edge in `edges` (from [`Self::nearby_edges`])
    /// to `lines`, skipping edges whose velocity obstacle the lines already
    /// cover (RVO2's obstacle half of `computeNewVelocity`).
    ///
    /// The lines are built in the agent's units: `agent` is given in them
    /// (its position unused), `position` is its position in metres, and a
    /// vertex relative to it is multiplied by `inv_length` (an exact power of
    /// two; 1 at ordinary scale); `inv_tau` is 1/τ in those units.
    pub(crate) fn push_lines(
        &self,
        agent: &PointAgent<2>,
        position: V2,
        inv_length: f64,
        inv_tau: f64,
        edges: &[(f64, u32)],
        lines: &mut Vec<Line>,
    ) {
        for &(_, e) in edges {
            if let Some(line) = self.edge_line(agent, position, inv_length, inv_tau, e, lines) {
                lines.push(line);
            }
        }
    }

    /// The ORCA line for edge `e`, or `None` when no constraint is needed.
    fn edge_line(
        &self,
        agent: &PointAgent<2>,
        position: V2,
        inv_length: f64,
        inv_tau: f64,
        e: u32,
        lines: &[Line],
    ) -> Option<Line> {
        let radius = agent.radius;
        let velocity = agent.velocity;
        let rel = |p: V2| (p - position) * inv_length;
        let mut left_id = e;
        let mut right_id = self.vertices[e as usize].next;
        let first = self.vertices[left_id as usize];
        let second = self.vertices[right_id as usize];
        let rel_a = rel(first.point);
        let rel_b = rel(second.point);

        // Covered: both end points' cut-off discs lie beyond an existing line.
        let covered = lines.iter().any(|l| {
            det(inv_tau * rel_a - l.point, l.direction) - inv_tau * radius >= -EPS
                && det(inv_tau * rel_b - l.point, l.direction) - inv_tau * radius >= -EPS
        });
        if covered {
            return None;
        }

        let dist_sq_a = rel_a.norm_squared();
        let dist_sq_b = rel_b.norm_squared();
        let radius_sq = radius * radius;
        let edge = second.point - first.point;
        let edge = edge * inv_length;
        let s = -rel_a.dot(&edge) / edge.norm_squared();
        let dist_sq_line = (-rel_a - s * edge).norm_squared();
        let perp = |v: V2| V2::new(-v.y, v.x);
        let through_origin = |direction: V2| Line {
            point: V2::zeros(),
            direction,
        };

        // Already overlapping: a line through the origin, away from contact.
        if s < 0.0 && dist_sq_a <= radius_sq {
            return first
                .convex
                .then(|| through_origin(unit_or(perp(rel_a), -first.direction)));
        }
        if s > 1.0 && dist_sq_b <= radius_sq {
            // A concave right end, or one the next edge will handle: nothing.
            return (second.convex && det(rel_b, second.direction) >= 0.0)
                .then(|| through_origin(unit_or(perp(rel_b), -first.direction)));
        }
        if (0.0..=1.0).contains(&s) && dist_sq_line <= radius_sq {
            return Some(through_origin(-first.direction));
        }

        // Legs of the truncated velocity obstacle. Seen obliquely, both legs
        // come from one vertex; at a concave vertex the leg extends the edge.
        let left_leg_of = |rel: V2, dist_sq: f64| {
            let leg = (dist_sq - radius_sq).max(0.0).sqrt();
            V2::new(rel.x * leg - rel.y * radius, rel.x * radius + rel.y * leg) / dist_sq
        };
        let right_leg_of = |rel: V2, dist_sq: f64| {
            let leg = (dist_sq - radius_sq).max(0.0).sqrt();
            V2::new(rel.x * leg + rel.y * radius, -rel.x * radius + rel.y * leg) / dist_sq
        };
        let (mut left_leg, mut right_leg);
        if s < 0.0 && dist_sq_line <= radius_sq {
            if !first.convex {
                return None;
            }
            right_id = left_id;
            left_leg = left_leg_of(rel_a, dist_sq_a);
            right_leg = right_leg_of(rel_a, dist_sq_a);
        } else if s > 1.0 && dist_sq_line <= radius_sq {
            if !second.convex {
                return None;
            }
            left_id = right_id;
            left_leg = left_leg_of(rel_b, dist_sq_b);
            right_leg = right_leg_of(rel_b, dist_sq_b);
        } else {
            left_leg = if first.convex {
                left_leg_of(rel_a, dist_sq_a)
            } else {
                -first.direction
            };
            right_leg = if second.convex {
                right_leg_of(rel_b, dist_sq_b)
            } else {
                first.direction
            };
        }

        // A leg from a convex vertex must not point into the neighbouring
        // edge: use that edge's direction instead ("foreign" leg, which adds
        // no constraint if the velocity projects onto it).
        let left_v = self.vertices[left_id as usize];
        let right_v = self.vertices[right_id as usize];
        let left_neighbor = self.vertices[left_v.prev as usize];
        let mut left_foreign = false;
        let mut right_foreign = false;
        if left_v.convex && det(left_leg, -left_neighbor.direction) >= 0.0 {
            left_leg = -left_neighbor.direction;
            left_foreign = true;
        }
        if right_v.convex && det(right_leg, right_v.direction) <= 0.0 {
            right_leg = right_v.direction;
            right_foreign = true;
        }

        // Project the current velocity on the truncated obstacle.
        let left_cutoff = inv_tau * rel(left_v.point);
        let right_cutoff = inv_tau * rel(right_v.point);
        let cutoff_vec = right_cutoff - left_cutoff;
        let cutoff_sq = cutoff_vec.norm_squared();
        let single = left_id == right_id || cutoff_sq == 0.0;
        let t = if single {
            0.5
        } else {
            (velocity - left_cutoff).dot(&cutoff_vec) / cutoff_sq
        };
        let t_left = (velocity - left_cutoff).dot(&left_leg);
        let t_right = (velocity - right_cutoff).dot(&right_leg);
        let r_over_tau = radius * inv_tau;

        let on_circle = |centre: V2, away: V2| {
            let unit_w = unit_or(velocity - centre, away);
            Line {
                point: centre + r_over_tau * unit_w,
                direction: V2::new(unit_w.y, -unit_w.x),
            }
        };
        if (t < 0.0 && t_left < 0.0) || (single && t_left < 0.0 && t_right < 0.0) {
            return Some(on_circle(left_cutoff, -rel_a));
        }
        if t > 1.0 && t_right < 0.0 {
            return Some(on_circle(right_cutoff, -rel_b));
        }

        let dist_cutoff = if !(0.0..=1.0).contains(&t) || single {
            f64::INFINITY
        } else {
            (velocity - (left_cutoff + t * cutoff_vec)).norm_squared()
        };
        let dist_left = if t_left < 0.0 {
            f64::INFINITY
        } else {
            (velocity - (left_cutoff + t_left * left_leg)).norm_squared()
        };
        let dist_right = if t_right < 0.0 {
            f64::INFINITY
        } else {
            (velocity - (right_cutoff + t_right * right_leg)).norm_squared()
        };
        let offset_line = |origin: V2, direction: V2| Line {
            point: origin + r_over_tau * perp(direction),
            direction,
        };
        if dist_cutoff <= dist_left && dist_cutoff <= dist_right {
            return Some(offset_line(left_cutoff, -left_v.direction));
        }
        if dist_left <= dist_right {
            return (!left_foreign).then(|| offset_line(left_cutoff, left_leg));
        }
        (!right_foreign).then(|| offset_line(right_cutoff, -right_leg))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tree built with counts carried to lopsided children and by RVO2's
    /// search alone at every node: the same vertices (splits) and nodes.
    fn same_tree_both_ways(polygons: &[Vec<[f64; 2]>]) -> usize {
        let mut fast = Obstacles::unbuilt(polygons).unwrap();
        assert!(fast.build_tree_with(true, &mut || false));
        let mut plain = Obstacles::unbuilt(polygons).unwrap();
        assert!(plain.build_tree_with(false, &mut || false));
        assert_eq!(fast, plain);
        fast.nodes.len()
    }

    fn regular(m: usize, cx: f64, cy: f64, r: f64, ccw: bool) -> Vec<[f64; 2]> {
        let mut p: Vec<[f64; 2]> = (0..m)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / m as f64;
                [cx + r * t.cos(), cy + r * t.sin()]
            })
            .collect();
        if !ccw {
            p.reverse();
        }
        p
    }

    #[test]
    fn counts_carried_down_the_tree_choose_as_rvo2s_search() {
        let mut seed = 0x2545_F491_4F6C_DD1Du64;
        let mut uniform = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        // Convex polygons (the lopsided chain), both orientations, with
        // other obstacles around and inside; random segments (many splits).
        assert_eq!(
            same_tree_both_ways(&[regular(200, 0.0, 0.0, 5.0, true)]),
            200
        );
        same_tree_both_ways(&[regular(120, 0.0, 0.0, 5.0, false), square(-1.0, -1.0, 2.0)]);
        same_tree_both_ways(&[
            regular(90, 0.0, 0.0, 3.0, true),
            regular(70, 10.0, 0.0, 3.0, true),
            regular(40, 0.0, 10.0, 2.0, false),
        ]);
        for _ in 0..6 {
            let segments: Vec<Vec<[f64; 2]>> = (0..60)
                .map(|_| {
                    let (x, y) = (uniform() * 20.0, uniform() * 20.0);
                    vec![
                        [x, y],
                        [x + uniform() * 6.0 - 3.0, y + uniform() * 6.0 - 3.0],
                    ]
                })
                .collect();
            same_tree_both_ways(&segments);
            let mut mixed = segments[..20].to_vec();
            mixed.push(regular(80, 10.0, 10.0, 4.0, true));
            same_tree_both_ways(&mixed);
        }
    }

    fn square(x0: f64, y0: f64, side: f64) -> Vec<[f64; 2]> {
        vec![
            [x0, y0],
            [x0 + side, y0],
            [x0 + side, y0 + side],
            [x0, y0 + side],
        ]
    }

    /// Brute force: every edge in range with the point on its right, sorted.
    fn brute_edges(obs: &Obstacles, position: V2, range_sq: f64) -> Vec<(f64, u32)> {
        let mut out = Vec::new();
        for e in 0..obs.vertices.len() as u32 {
            let v = obs.vertices[e as usize];
            let b = obs.vertices[v.next as usize].point;
            if left_of(v.point, b, position) < 0.0 {
                obs.insert_edge(e, position, range_sq, &mut out);
            }
        }
        out
    }

    #[test]
    fn validation_names_polygon_and_vertex() {
        let e = Obstacles::new(&[square(0.0, 0.0, 1.0), vec![[0.0, 0.0]]]).unwrap_err();
        assert_eq!(e.name, "obstacles");
        assert_eq!(e.index, Some(vec![1]));
        let e = Obstacles::new(&[vec![[0.0, 0.0], [f64::NAN, 1.0], [1.0, 1.0]]]).unwrap_err();
        assert_eq!(e.index, Some(vec![0, 1]));
        let e = Obstacles::new(&[vec![[0.0, 0.0], [1.0, 0.0], [1.0, 0.0]]]).unwrap_err();
        assert_eq!(e.index, Some(vec![0, 1]));
        let e = Obstacles::new(&[vec![[2.0, 3.0], [2.0, 3.0]]]).unwrap_err();
        assert_eq!(e.index, Some(vec![0, 0]));
        assert!(Obstacles::new(&[]).unwrap().is_empty());
    }

    #[test]
    fn convexity_and_links() {
        // An L-shaped (concave) hexagon, counter-clockwise.
        let l = vec![
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ];
        let obs = Obstacles::new(&[l]).unwrap();
        let convex: Vec<bool> = obs.vertices[..6].iter().map(|v| v.convex).collect();
        assert_eq!(convex, [true, true, true, false, true, true]);
        for (i, v) in obs.vertices.iter().enumerate() {
            assert_eq!(obs.vertices[v.next as usize].prev as usize, i);
            assert!((v.direction.norm() - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn split_edges_stay_on_the_polygon_outline() {
        // Two squares side by side and a long segment across both lines.
        let polys = vec![
            square(0.0, 0.0, 1.0),
            square(3.0, 0.0, 1.0),
            vec![[-1.0, 0.5], [5.0, 0.5]],
            vec![[2.0, -3.0], [2.5, 3.0]],
        ];
        let obs = Obstacles::new(&polys).unwrap();
        assert!(obs.edge_count() > 12, "the build should split some edges");
        // Every vertex (incl. split ones) lies on its successor's line: split
        // points are collinear with the original edge.
        for v in &obs.vertices {
            let next = obs.vertices[v.next as usize];
            let d = (next.point - v.point).normalize();
            assert!((d - v.direction).norm() < 1e-12);
        }
        // Each node's vertex appears once in the tree.
        let mut seen = vec![false; obs.vertices.len()];
        for n in &obs.nodes {
            assert!(!seen[n.vertex as usize]);
            seen[n.vertex as usize] = true;
        }
        assert!(seen.iter().all(|&s| s));
    }

    #[test]
    fn tree_query_matches_brute_force() {
        // At metre scale and far from it (the query once squared an area:
        // infinite beyond ~1e77 m, and a fixed build tolerance of 1e-5 m²
        // mis-sorted every edge of a map scaled by 1e-9).
        for scale in [1.0, 1e-150, 1e-9, 1e9, 1e150] {
            tree_query_matches_brute_force_at(scale);
        }
    }

    fn tree_query_matches_brute_force_at(scale: f64) {
        let polys: Vec<Vec<[f64; 2]>> = vec![
            square(0.0, 0.0, 1.0),
            square(3.0, 0.0, 1.0),
            square(-2.0, 4.0, 2.0),
            vec![[-1.0, 0.5], [5.0, 0.5]],
            vec![[2.0, -3.0], [2.5, 3.0], [1.0, 6.0]],
        ]
        .into_iter()
        .map(|p| p.into_iter().map(|[x, y]| [x * scale, y * scale]).collect())
        .collect();
        let obs = Obstacles::new(&polys).unwrap();
        let at_unit = Obstacles::new(&[
            square(0.0, 0.0, 1.0),
            square(3.0, 0.0, 1.0),
            square(-2.0, 4.0, 2.0),
            vec![[-1.0, 0.5], [5.0, 0.5]],
            vec![[2.0, -3.0], [2.5, 3.0], [1.0, 6.0]],
        ])
        .unwrap();
        // The same splits as at metre scale.
        assert_eq!(obs.edge_count(), at_unit.edge_count(), "scale {scale}");
        let mut out = Vec::new();
        let mut stack = Vec::new();
        for ix in -12..=12 {
            for iy in -12..=12 {
                let p = V2::new(ix as f64 * 0.53, iy as f64 * 0.61) * scale;
                for range in [0.5 * scale, 2.0 * scale, 20.0 * scale] {
                    obs.nearby_edges(p, range * range, &mut out, &mut stack);
                    let mut got = out.clone();
                    let mut want = brute_edges(&obs, p, range * range);
                    // Same set and same distances; order within ties may differ.
                    got.sort_by(|a, b| a.partial_cmp(b).unwrap());
                    want.sort_by(|a, b| a.partial_cmp(b).unwrap());
                    assert_eq!(got, want, "at {p} range {range}");
                    assert!(out.windows(2).all(|w| w[0].0 <= w[1].0));
                }
            }
        }
    }
}
