//! Neighbour search: the `k` nearest other agents strictly within a range.
//!
//! Two static indexes, rebuilt each step (agents move; a rebuild is cheaper
//! than maintaining a dynamic index): a uniform grid (2D, O(N) counting-sort
//! build, the fastest when the points are compact), and a k-d tree, which is
//! insensitive to the spread of the positions, so huge coordinates or far
//! outliers cannot blow up memory or time. [`NeighborIndex`] picks one; both
//! return exactly the same neighbours.
//!
//! Selection rule (RVO2's): an agent `j ≠ i` is a candidate when
//! `‖p_j − p_i‖² < range²`; the `k` candidates with the smallest squared
//! distance are kept, nearest first, ties broken by the smaller index so the
//! result does not depend on the tree's traversal order.

use crate::agent::Vector;
use rayon::prelude::*;

/// Leaves hold at most this many points: the tree serves crowded worlds,
/// where 12 measured best (docs/performance.md, "Tuning notes").
const LEAF_SIZE: usize = 12;

#[derive(Clone, Debug)]
struct Node<const D: usize> {
    /// Bounding box of the points under this node.
    lo: Vector<D>,
    hi: Vector<D>,
    /// Range `begin..end` into `order`.
    begin: u32,
    end: u32,
    /// Children (indices into `nodes`), `u32::MAX` for a leaf.
    left: u32,
    right: u32,
}

/// A k-d tree over a fixed set of points.
///
/// ```
/// use iavoid::neighbors::KdTree;
/// use nalgebra::Vector2;
/// let pts = [Vector2::new(0.0, 0.0), Vector2::new(1.0, 0.0), Vector2::new(5.0, 0.0)];
/// let tree = KdTree::build(&pts);
/// let mut out = Vec::new();
/// tree.nearest(&pts, 0, 2.0 * 2.0, 10, &mut out);
/// assert_eq!(out.iter().map(|&(_, j)| j).collect::<Vec<_>>(), vec![1]);
/// ```
#[derive(Clone, Debug, Default)]
pub struct KdTree<const D: usize> {
    /// Point indices in tree order (each node owns a contiguous range).
    order: Vec<u32>,
    /// The points themselves in tree order, each with its index, so leaves
    /// scan one contiguous slice.
    sorted: Vec<(Vector<D>, u32)>,
    nodes: Vec<Node<D>>,
}

impl<const D: usize> KdTree<D> {
    /// Build the tree over `points` (indices are positions in the slice).
    pub fn build(points: &[Vector<D>]) -> Self {
        let mut tree = KdTree {
            order: (0..points.len() as u32).collect(),
            sorted: Vec::new(),
            nodes: Vec::with_capacity(2 * points.len() / LEAF_SIZE + 1),
        };
        if !points.is_empty() {
            tree.build_node(points, 0, points.len(), &mut Vec::new());
        }
        tree.sorted = tree
            .order
            .iter()
            .map(|&i| (points[i as usize], i))
            .collect();
        tree
    }

    /// `keys` is a reusable buffer.
    fn build_node(
        &mut self,
        points: &[Vector<D>],
        begin: usize,
        end: usize,
        keys: &mut Vec<(f64, u32)>,
    ) -> u32 {
        let mut lo = points[self.order[begin] as usize];
        let mut hi = lo;
        for &i in &self.order[begin + 1..end] {
            let p = &points[i as usize];
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let id = self.nodes.len() as u32;
        self.nodes.push(Node {
            lo,
            hi,
            begin: begin as u32,
            end: end as u32,
            left: u32::MAX,
            right: u32::MAX,
        });
        if end - begin > LEAF_SIZE {
            // Split the widest dimension at the median (ties by index: deterministic).
            let extent = hi - lo;
            let axis = extent.imax();
            let mid = begin + (end - begin) / 2;
            // On (coordinate, index) pairs: the comparisons read adjacent
            // memory instead of two scattered points each.
            keys.clear();
            keys.extend(
                self.order[begin..end]
                    .iter()
                    .map(|&i| (points[i as usize][axis], i)),
            );
            keys.select_nth_unstable_by(mid - begin, |a, b| {
                a.0.total_cmp(&b.0).then(a.1.cmp(&b.1))
            });
            for (o, &(_, i)) in self.order[begin..end].iter_mut().zip(keys.iter()) {
                *o = i;
            }
            let left = self.build_node(points, begin, mid, keys);
            let right = self.build_node(points, mid, end, keys);
            let node = &mut self.nodes[id as usize];
            node.left = left;
            node.right = right;
        }
        id
    }

    /// Point indices in tree order: spatially close points are close in this
    /// list (a good order in which to run queries).
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// The `k` nearest points `j ≠ i` with `‖p_j − p_i‖² < range_sq`, nearest
    /// first, as `(distance², j)` in `out` (cleared first). `points` must be
    /// the slice the tree was built from.
    pub fn nearest(
        &self,
        points: &[Vector<D>],
        i: usize,
        range_sq: f64,
        k: usize,
        out: &mut Vec<(f64, u32)>,
    ) {
        self.nearest_to(&points[i], i as u32, range_sq, k, out);
    }

    /// [`KdTree::nearest`] for any query point `q`, skipping the index `me`
    /// (`u32::MAX`: skip none).
    pub fn nearest_to(
        &self,
        q: &Vector<D>,
        me: u32,
        range_sq: f64,
        k: usize,
        out: &mut Vec<(f64, u32)>,
    ) {
        out.clear();
        if k == 0 || self.nodes.is_empty() {
            return;
        }
        let mut search = Search {
            tree: self,
            query: *q,
            self_index: me,
            best: KBest::new(k, range_sq, out),
        };
        search.run();
    }

    /// `f(‖p_j − q‖², j)` for every point `j ≠ me` with `‖p_j − q‖² < range_sq`
    /// (in tree order).
    pub fn within(&self, q: &Vector<D>, me: u32, range_sq: f64, mut f: impl FnMut(f64, u32)) {
        if self.nodes.is_empty() {
            return;
        }
        // Depth ≤ 33 and one net entry per level (as in `Search::run`).
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            if box_dist_sq(q, node) >= range_sq {
                continue;
            }
            if node.left == u32::MAX {
                for (p, j) in &self.sorted[node.begin as usize..node.end as usize] {
                    let d = (p - q).norm_squared();
                    if d < range_sq && *j != me {
                        f(d, *j);
                    }
                }
            } else {
                stack[top] = node.right;
                stack[top + 1] = node.left;
                top += 2;
            }
        }
    }

    /// The largest `‖p_j − p_i‖²` over all pairs (0 for fewer than two
    /// points): a branch and bound over pairs of nodes, pruning those whose
    /// boxes cannot hold a pair beyond the best so far (exact: the boxes' far
    /// corners bound their points' distances, rounding being monotone).
    pub fn diameter_sq(&self) -> f64 {
        self.diameter_sq_above(f64::NEG_INFINITY).unwrap_or(0.0)
    }

    /// The largest `‖p_j − p_i‖²` over all pairs if it is above `floor_sq`,
    /// else None: box pairs that cannot beat the floor are pruned from the
    /// start (a simulation's running maximum separation is such a floor).
    pub fn diameter_sq_above(&self, floor_sq: f64) -> Option<f64> {
        if self.nodes.is_empty() {
            return None;
        }
        // A double sweep (the farthest point from the farthest point from any
        // point) gives a pair at or near the diameter first, so the search
        // prunes almost every pair of boxes from the start.
        let farthest = |q: &Vector<D>| {
            self.sorted.iter().fold((0.0f64, *q), |(d, p), (x, _)| {
                let e = (x - q).norm_squared();
                if e > d {
                    (e, *x)
                } else {
                    (d, p)
                }
            })
        };
        let sweep = farthest(&farthest(&self.sorted[0].0).1).0;
        let mut best = sweep.max(floor_sq);
        let mut found = (sweep > floor_sq).then_some(sweep);
        let mut stack: Vec<(u32, u32)> = vec![(0, 0)];
        while let Some((a, b)) = stack.pop() {
            let (na, nb) = (&self.nodes[a as usize], &self.nodes[b as usize]);
            if boxes_far_sq(na, nb) <= best {
                continue;
            }
            let (leaf_a, leaf_b) = (na.left == u32::MAX, nb.left == u32::MAX);
            if leaf_a && leaf_b {
                let pb = &self.sorted[nb.begin as usize..nb.end as usize];
                for (p, _) in &self.sorted[na.begin as usize..na.end as usize] {
                    for (q, _) in pb {
                        let e = (q - p).norm_squared();
                        if e > best {
                            best = e;
                            found = Some(e);
                        }
                    }
                }
            } else if a == b {
                stack.extend([
                    (na.left, na.left),
                    (na.left, na.right),
                    (na.right, na.right),
                ]);
            } else if !leaf_a && (leaf_b || na.end - na.begin >= nb.end - nb.begin) {
                stack.extend([(na.left, b), (na.right, b)]);
            } else {
                stack.extend([(a, nb.left), (a, nb.right)]);
            }
        }
        found
    }

    /// One pass over the points near `q` (index `me`, skipped) for
    /// [`proximity`]: `f(‖p_j − q‖², j)` for every `j` closer than
    /// `range_sq`, while `*min_sq` is lowered to the smallest squared
    /// distance found below it (the search reaches `max(range_sq, *min_sq)`,
    /// nearer boxes first, so both bounds prune together).
    pub fn within_and_nearest(
        &self,
        q: &Vector<D>,
        me: u32,
        range_sq: f64,
        min_sq: &mut f64,
        mut f: impl FnMut(f64, u32),
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack: [(u32, f64); 64] = [(0, 0.0); 64];
        stack[0] = (0, box_dist_sq(q, &self.nodes[0]));
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (id, dist) = stack[top];
            if dist >= range_sq && dist >= *min_sq {
                continue;
            }
            let node = &self.nodes[id as usize];
            if node.left == u32::MAX {
                for (p, j) in &self.sorted[node.begin as usize..node.end as usize] {
                    if *j == me {
                        continue;
                    }
                    let d = (p - q).norm_squared();
                    if d < *min_sq {
                        *min_sq = d;
                    }
                    if d < range_sq {
                        f(d, *j);
                    }
                }
            } else {
                let (l, r) = (node.left, node.right);
                let (dl, dr) = (
                    box_dist_sq(q, &self.nodes[l as usize]),
                    box_dist_sq(q, &self.nodes[r as usize]),
                );
                // The nearer child on top.
                let (near, far) = if dl <= dr {
                    ((l, dl), (r, dr))
                } else {
                    ((r, dr), (l, dl))
                };
                stack[top] = far;
                stack[top + 1] = near;
                top += 2;
            }
        }
    }
}

/// The largest squared distance between a point of one node's box and a
/// point of another's (their far corners).
#[inline]
fn boxes_far_sq<const D: usize>(a: &Node<D>, b: &Node<D>) -> f64 {
    let mut d = 0.0;
    for k in 0..D {
        let e = (a.hi[k] - b.lo[k]).abs().max((b.hi[k] - a.lo[k]).abs());
        d += e * e;
    }
    d
}

/// Squared distance from `q` to a node's box (0 inside).
#[inline]
fn box_dist_sq<const D: usize>(q: &Vector<D>, node: &Node<D>) -> f64 {
    let mut d = 0.0;
    for a in 0..D {
        let e = (node.lo[a] - q[a]).max(q[a] - node.hi[a]).max(0.0);
        d += e * e;
    }
    d
}

/// Cells of the uniform grid are (at least) `range / CELLS_PER_RANGE` wide
/// (3 measured best: docs/performance.md, "Tuning notes").
const CELLS_PER_RANGE: f64 = 3.0;
/// The grid is used only when its bounding box needs at most this many
/// cells per point (else the k-d tree: far-flung points would make it huge).
const MAX_CELLS_PER_POINT: usize = 4;
/// ... and only when its occupied cells hold at most this many points on
/// average: denser cells (a capped grid over a crowded line) make every
/// query scan hundreds of candidates, where the k-d tree's leaves follow
/// the density (docs/performance.md, "Tuning notes").
const MAX_POINTS_PER_CELL: usize = 32;

/// A uniform grid over the first two coordinates, built in O(N) by a
/// counting sort; 2D only. A query scans the 3 × 3 cells around the query's
/// cell, then the rows of cells still within reach of the k-th best, each
/// row's cells being one contiguous run of points.
///
/// ```
/// use iavoid::neighbors::Grid;
/// use nalgebra::Vector2;
/// let pts = [Vector2::new(0.0, 0.0), Vector2::new(1.0, 0.0), Vector2::new(5.0, 0.0)];
/// let grid = Grid::build(&pts, 2.0).expect("compact enough for a grid");
/// let mut out = Vec::new();
/// grid.nearest(&pts, 0, 2.0 * 2.0, 10, &mut out);
/// assert_eq!(out.iter().map(|&(_, j)| j).collect::<Vec<_>>(), vec![1]);
/// ```
#[derive(Clone, Debug)]
pub struct Grid<const D: usize> {
    /// Lower corner of the bounding box.
    lo: [f64; 2],
    cell: f64,
    /// `1 / cell`: cell coordinates by a product, not a division (a query
    /// takes about ten; the assignment and the queries use the same formula,
    /// so it stays monotone, and the margin covers its rounding).
    inv_cell: f64,
    nx: usize,
    ny: usize,
    /// Number of non-empty cells.
    occupied: usize,
    /// Safety margin added to every cell box: covers rounding in the cell
    /// assignment, so pruning by a cell's box never drops a true neighbour.
    /// Relative to the coordinates, plus an absolute 1e-150: a row's reach
    /// `sqrt(bound − ey²)` is a difference of squares, and where squared
    /// distances are subnormal (coordinate differences below ~1e-154) their
    /// absolute rounding (≤ 1e-323) moves it by up to sqrt(1e-323) ≈ 3e-162.
    margin: f64,
    /// Cell `c` holds `order[start[c]..start[c + 1]]`.
    start: Vec<u32>,
    /// Point indices in cell order (ascending index within a cell).
    order: Vec<u32>,
    /// The points in cell order, each with its index: a scan walks one
    /// slice, not two zipped ones.
    sorted: Vec<(Vector<D>, u32)>,
}

impl<const D: usize> Grid<D> {
    /// A grid for queries within `range` over `points`, or `None` when a grid
    /// does not fit: not 2D, no points, range not finite and > 0, or more
    /// than a few cells per point would be needed.
    pub fn build(points: &[Vector<D>], range: f64) -> Option<Self> {
        let limit = (MAX_CELLS_PER_POINT * points.len()).max(64);
        Self::build_limited(points, range, limit as f64)
            .filter(|g| points.len() <= MAX_POINTS_PER_CELL * g.occupied)
    }

    /// [`Grid::build`] with an explicit cap on the number of cells.
    fn build_limited(points: &[Vector<D>], range: f64, limit: f64) -> Option<Self> {
        let n = points.len();
        if D != 2 || n == 0 || !(range.is_finite() && range > 0.0) {
            return None;
        }
        let mut lo = points[0];
        let mut hi = lo;
        for p in points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
        let cells = |cell: f64| ((w / cell).floor() + 1.0) * ((h / cell).floor() + 1.0);
        let mut cell = range / CELLS_PER_RANGE;
        if cell == 0.0 {
            // A subnormal range (5e-324) gives cells of width 0: w / 0 would
            // make a grid of usize::MAX cells. The k-d tree handles it.
            return None;
        }
        if !(w.is_finite() && h.is_finite()) {
            return None;
        }
        if cells(cell) > limit {
            // Sparse (e.g. agents on a ring): coarser cells, up to twice the range.
            cell = cell.max((w * h / limit).sqrt()).max(w.max(h) / limit);
            while cells(cell) > limit && cell <= 2.0 * range {
                cell *= 1.25;
            }
            if cell > 2.0 * range {
                return None;
            }
        }
        let (fx, fy) = (w / cell, h / cell);
        let (nx, ny) = (fx as usize + 1, fy as usize + 1);
        let scale = lo
            .amax()
            .max(hi.amax())
            .max(lo.amin().abs())
            .max(hi.amin().abs());
        let mut grid = Grid {
            lo: [lo[0], lo[1]],
            cell,
            inv_cell: 1.0 / cell,
            nx,
            ny,
            occupied: 0,
            margin: 1e-12 * (scale + cell) + 1e-150,
            start: vec![0; nx * ny + 1],
            order: vec![0; n],
            sorted: Vec::with_capacity(n),
        };
        let cells: Vec<u32> = points.iter().map(|p| grid.cell_of(p) as u32).collect();
        // Counting sort: counts, inclusive prefix sums (= ends), then place
        // backwards so each cell ends up in ascending index order and
        // `start[c]` becomes the cell's beginning.
        for &c in &cells {
            grid.start[c as usize] += 1;
        }
        let mut sum = 0;
        for s in &mut grid.start[..nx * ny] {
            grid.occupied += usize::from(*s > 0);
            sum += *s;
            *s = sum;
        }
        grid.start[nx * ny] = n as u32;
        for (i, &c) in cells.iter().enumerate().rev() {
            let s = &mut grid.start[c as usize];
            *s -= 1;
            grid.order[*s as usize] = i as u32;
        }
        grid.sorted = grid
            .order
            .iter()
            .map(|&i| (points[i as usize], i))
            .collect();
        Some(grid)
    }

    /// Cell coordinates of `p` (clamped into the grid).
    #[inline]
    fn cell_xy(&self, p: &Vector<D>) -> (usize, usize) {
        let x = self.clamp_cell(p[0], self.lo[0], self.nx);
        let y = self.clamp_cell(p[1], self.lo[1], self.ny);
        (x as usize, y as usize)
    }

    #[inline]
    fn cell_of(&self, p: &Vector<D>) -> usize {
        let (x, y) = self.cell_xy(p);
        y * self.nx + x
    }

    /// Point indices in cell order: spatially close points are close in
    /// this list (a good order in which to run queries).
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// The cell coordinate of `v` along one axis, clamped into `0..n`
    /// (monotone in `v`; the assignment in [`Grid::cell_xy`] uses it too).
    /// The cast truncates, so no `floor` call is needed; it goes through
    /// `i64` (one `cvttsd2si`, saturating, NaN to 0) and clamps with integer
    /// min/max: casting to `usize` costs a data-dependent branch.
    #[inline]
    fn clamp_cell(&self, v: f64, lo: f64, n: usize) -> isize {
        (((v - lo) * self.inv_cell) as i64).clamp(0, n as i64 - 1) as isize
    }

    /// Offer the points of cells `x0..=x1` of row `y` (contiguous in cell order).
    #[inline(always)]
    fn scan_run(
        &self,
        best: &mut KBest<'_>,
        q: &Vector<D>,
        me: u32,
        y: isize,
        x0: isize,
        x1: isize,
    ) {
        if x0 > x1 {
            return;
        }
        let row = y as usize * self.nx;
        let r = self.start[row + x0 as usize] as usize..self.start[row + x1 as usize + 1] as usize;
        best.scan_entries(q, me, &self.sorted[r]);
    }

    /// Same contract as [`KdTree::nearest`].
    pub fn nearest(
        &self,
        points: &[Vector<D>],
        i: usize,
        range_sq: f64,
        k: usize,
        out: &mut Vec<(f64, u32)>,
    ) {
        self.nearest_to(&points[i], i as u32, range_sq, k, out);
    }

    /// Same contract as [`KdTree::nearest_to`].
    pub fn nearest_to(
        &self,
        q: &Vector<D>,
        me: u32,
        range_sq: f64,
        k: usize,
        out: &mut Vec<(f64, u32)>,
    ) {
        out.clear();
        if k == 0 {
            return;
        }
        let q = *q;
        let mut best = KBest::new(k, range_sq, out);
        let (cx, cy) = self.cell_xy(&q);
        let (cx, cy) = (cx as isize, cy as isize);
        let (nx, ny) = (self.nx as isize, self.ny as isize);
        // Phase 1: the 3 × 3 cells around the query, usually enough for the k nearest.
        let (bx0, bx1) = ((cx - 1).max(0), (cx + 1).min(nx - 1));
        let (by0, by1) = ((cy - 1).max(0), (cy + 1).min(ny - 1));
        // The query's own row first: its candidates are nearer on average,
        // so later ones mostly append instead of shifting entries. (One loop,
        // not three calls: each inlined scan costs its own register spills.)
        let rows = [cy, if cy > by0 { cy - 1 } else { cy + 1 }, cy + 1];
        for &y in &rows[..(by1 - by0 + 1) as usize] {
            self.scan_run(&mut best, &q, me, y, bx0, bx1);
        }
        // Phase 2: every other cell within the bound, row by row outwards,
        // the rows and columns clipped to the bound's box after phase 1
        // (widened by the margin, which covers rounding in the cell
        // assignment), rows dropped once the bound no longer reaches them.
        let m = self.margin;
        let reach = best.bound.sqrt() + m;
        let ylo = self.clamp_cell(q[1] - reach, self.lo[1], self.ny);
        let yhi = self.clamp_cell(q[1] + reach, self.lo[1], self.ny);
        // The block's rows matter only if the bound's circle spills out of
        // the block's columns (every point within reach horizontally lies
        // in the cells from clamp(q − reach) to clamp(q + reach)).
        let xlo = self.clamp_cell(q[0] - reach, self.lo[0], self.nx);
        let xhi = self.clamp_cell(q[0] + reach, self.lo[0], self.nx);
        let sides = xlo < bx0 || xhi > bx1;
        // Rows in the order cy, cy − 1, cy + 1, cy − 2, cy + 2, …: the t-th
        // is cy − (t + 1) / 2 for odd t, cy + t / 2 for even t. Without the
        // sides the block's rows (t < 3) have nothing left.
        let first = if sides { 0 } else { 3 };
        let last = 2 * (cy - ylo).max(yhi - cy);
        for t in first..last + 1 {
            let y = if t % 2 == 1 {
                cy - (t + 1) / 2
            } else {
                cy + t / 2
            };
            if y < ylo || y > yhi {
                continue;
            }
            let band_lo = self.lo[1] + y as f64 * self.cell - m;
            let band_hi = self.lo[1] + (y + 1) as f64 * self.cell + m;
            let ey = (band_lo - q[1]).max(q[1] - band_hi).max(0.0);
            let rest = best.bound - ey * ey;
            if rest < 0.0 {
                continue;
            }
            // The columns within the reach (the bound's circle's box, not its
            // chord: no square root and cell arithmetic per row).
            let (x0, x1) = (xlo, xhi);
            // A block row: only its parts left and right of the block.
            let runs = [(x0, x1.min(bx0 - 1)), (x0.max(bx1 + 1), x1)];
            let runs = if (by0..=by1).contains(&y) {
                &runs[..]
            } else {
                &[(x0, x1)][..]
            };
            for &(x0, x1) in runs {
                self.scan_run(&mut best, &q, me, y, x0, x1);
            }
        }
    }
}

/// The index a world's queries use: a [`Grid`] when the points are compact
/// enough (2D), else a [`KdTree`]. Both answer exactly the same queries.
#[derive(Clone, Debug)]
pub enum NeighborIndex<const D: usize> {
    /// Uniform grid.
    Grid(Grid<D>),
    /// k-d tree.
    Tree(KdTree<D>),
}

impl<const D: usize> NeighborIndex<D> {
    /// Build the better index for queries within `range` (centre to centre).
    ///
    /// ```
    /// use iavoid::neighbors::NeighborIndex;
    /// use nalgebra::Vector2;
    /// let pts = [Vector2::new(0.0, 0.0), Vector2::new(1.0, 0.0), Vector2::new(5.0, 0.0)];
    /// let index = NeighborIndex::build(&pts, 2.0);
    /// let mut out = Vec::new();
    /// index.nearest(&pts, 1, 2.0 * 2.0, 10, &mut out);
    /// assert_eq!(out, vec![(1.0, 0)]);
    /// ```
    pub fn build(points: &[Vector<D>], range: f64) -> Self {
        match Grid::build(points, range) {
            Some(g) => NeighborIndex::Grid(g),
            None => NeighborIndex::Tree(KdTree::build(points)),
        }
    }

    /// Point indices in a spatially coherent order.
    pub fn order(&self) -> &[u32] {
        match self {
            NeighborIndex::Grid(g) => g.order(),
            NeighborIndex::Tree(t) => t.order(),
        }
    }

    /// Same contract as [`KdTree::nearest`].
    #[inline]
    pub fn nearest(
        &self,
        points: &[Vector<D>],
        i: usize,
        range_sq: f64,
        k: usize,
        out: &mut Vec<(f64, u32)>,
    ) {
        match self {
            NeighborIndex::Grid(g) => g.nearest(points, i, range_sq, k, out),
            NeighborIndex::Tree(t) => t.nearest(points, i, range_sq, k, out),
        }
    }

    /// Same contract as [`KdTree::nearest_to`].
    #[inline]
    pub fn nearest_to(
        &self,
        q: &Vector<D>,
        me: u32,
        range_sq: f64,
        k: usize,
        out: &mut Vec<(f64, u32)>,
    ) {
        match self {
            NeighborIndex::Grid(g) => g.nearest_to(q, me, range_sq, k, out),
            NeighborIndex::Tree(t) => t.nearest_to(q, me, range_sq, k, out),
        }
    }
}

/// One world's neighbour table: row `i` of `out` (`k` entries, `-1` padded)
/// lists the `k` nearest agents `j ≠ i` strictly within `range`, nearest
/// first, ties to the smaller index, skipping agents whose `visible` entry
/// is false (hidden agents are never listed; they still get their own row).
/// `points` must be safe to square (no overflow).
///
/// ```
/// use iavoid::neighbors::table;
/// use nalgebra::Vector2;
/// let pts = [Vector2::new(0.0, 0.0), Vector2::new(1.0, 0.0), Vector2::new(2.0, 0.0)];
/// let mut out = vec![0; 3 * 2];
/// table(&pts, Some(&[true, false, true]), 5.0, 2, &mut out);
/// assert_eq!(out, vec![2, -1, 0, 2, 0, -1]);
/// ```
pub fn table<const D: usize>(
    points: &[Vector<D>],
    visible: Option<&[bool]>,
    range: f64,
    k: usize,
    out: &mut [i64],
) {
    out.fill(-1);
    if k == 0 || points.is_empty() {
        return;
    }
    let range_sq = range * range;
    let Some(visible) = visible.filter(|v| !v.iter().all(|&x| x)) else {
        let index = NeighborIndex::build(points, range);
        for_row_blocks(out, k, |first, rows| {
            let mut found = Vec::with_capacity(k);
            for (r, row) in rows.chunks_mut(k).enumerate() {
                index.nearest(points, first + r, range_sq, k, &mut found);
                for (cell, &(_, j)) in row.iter_mut().zip(&found) {
                    *cell = j as i64;
                }
            }
        });
        return;
    };
    // An index over the visible agents only (in index order, so ties still
    // go to the smaller index), queried from every agent.
    let seen: Vec<u32> = (0..points.len() as u32)
        .filter(|&j| visible[j as usize])
        .collect();
    let subset: Vec<Vector<D>> = seen.iter().map(|&j| points[j as usize]).collect();
    let index = NeighborIndex::build(&subset, range);
    for_row_blocks(out, k, |first, rows| {
        let mut found = Vec::with_capacity(k);
        // The next visible agent's place in `seen`.
        let mut at = seen.partition_point(|&j| (j as usize) < first);
        for (r, row) in rows.chunks_mut(k).enumerate() {
            let i = first + r;
            let me = if seen.get(at) == Some(&(i as u32)) {
                at += 1;
                (at - 1) as u32
            } else {
                u32::MAX
            };
            index.nearest_to(&points[i], me, range_sq, k, &mut found);
            for (cell, &(_, j)) in row.iter_mut().zip(&found) {
                *cell = i64::from(seen[j as usize]);
            }
        }
    });
}

/// Rows (agents) per task when one world's queries are split over the
/// thread pool: each query is independent, so the split changes no result
/// (the unit tests split their small worlds into many blocks).
#[cfg(not(test))]
const ROW_BLOCK: usize = 4096;
#[cfg(test)]
const ROW_BLOCK: usize = 7;

/// `f(first_row, rows)` over `out`'s rows of `k` entries, in blocks of
/// [`ROW_BLOCK`] rows on the thread pool (one block: on this thread).
fn for_row_blocks<F>(out: &mut [i64], k: usize, f: F)
where
    F: Fn(usize, &mut [i64]) + Sync,
{
    if out.len() <= ROW_BLOCK * k {
        f(0, out);
        return;
    }
    // Blocks are skipped once the call is abandoned (crate::interrupt).
    let stop = crate::interrupt::Stop::current();
    out.par_chunks_mut(ROW_BLOCK * k)
        .enumerate()
        .for_each(|(b, rows)| {
            if !stop.is_set() {
                f(b * ROW_BLOCK, rows)
            }
        });
}

/// What the metrics need of one world's positions, from one k-d tree.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Proximity {
    /// Every pair `(i, j)`, `i < j`, closer than `r_i + r_j − tolerance`
    /// (centre to centre, `√d² < (r_i + r_j) − tolerance`), in order.
    pub pairs: Vec<(u32, u32)>,
    /// The smallest distance between two agents (`inf` for fewer than two).
    pub min_separation: f64,
    /// The largest distance between two agents (`NaN` for fewer than two).
    pub max_separation: f64,
}

/// [`Proximity`] of one world: O(N log N), not the O(N²) of all pairs.
///
/// ```
/// use iavoid::neighbors::proximity;
/// use nalgebra::Vector2;
/// let pts = [Vector2::new(0.0, 0.0), Vector2::new(0.9, 0.0), Vector2::new(5.0, 0.0)];
/// let p = proximity(&pts, &[0.5, 0.5, 0.5], 1e-3);
/// assert_eq!(p.pairs, vec![(0, 1)]);
/// assert_eq!((p.min_separation, p.max_separation), (0.9, 5.0));
/// ```
pub fn proximity<const D: usize>(
    points: &[Vector<D>],
    radius: &[f64],
    tolerance: f64,
) -> Proximity {
    proximity_above(points, radius, tolerance, f64::NAN)
}

/// [`proximity`] with `max_separation` at least `floor` (a running maximum:
/// `max(floor, diameter)`, the same number, found faster when the diameter
/// is below it; NaN: no floor).
///
/// ```
/// use iavoid::neighbors::proximity_above;
/// use nalgebra::Vector2;
/// let pts = [Vector2::new(0.0, 0.0), Vector2::new(0.9, 0.0), Vector2::new(5.0, 0.0)];
/// assert_eq!(proximity_above(&pts, &[0.5; 3], 1e-3, 7.0).max_separation, 7.0);
/// assert_eq!(proximity_above(&pts, &[0.5; 3], 1e-3, 2.0).max_separation, 5.0);
/// ```
pub fn proximity_above<const D: usize>(
    points: &[Vector<D>],
    radius: &[f64],
    tolerance: f64,
    floor: f64,
) -> Proximity {
    let mut out = Proximity {
        pairs: Vec::new(),
        min_separation: f64::INFINITY,
        max_separation: f64::NAN,
    };
    if points.len() < 2 {
        return out;
    }
    let tree = KdTree::build(points);
    let r_max = radius.iter().fold(f64::NEG_INFINITY, |m, &r| m.max(r));
    // Each block of agents finds its own pairs and closest distance (both
    // exact whatever the blocks: the pairs are sorted below, and a nearest
    // search pruned by a block's closest so far still finds every closer pair).
    let block = |range: std::ops::Range<usize>| {
        let mut pairs = Vec::new();
        let mut min_sq = f64::INFINITY;
        for i in range {
            let q = &points[i];
            // Every pair's threshold is at most r_i + r_max − tolerance
            // (rounding is monotone); the exact test follows. Only a pair
            // closer than the closest so far matters for the minimum: one
            // search prunes by both.
            let reach = (radius[i] + r_max) - tolerance;
            let reach_sq = if reach > 0.0 {
                (reach * reach).next_up()
            } else {
                0.0
            };
            tree.within_and_nearest(q, i as u32, reach_sq, &mut min_sq, |d, j| {
                if (j as usize) > i && d.sqrt() < (radius[i] + radius[j as usize]) - tolerance {
                    pairs.push((i as u32, j));
                }
            });
        }
        (pairs, min_sq)
    };
    let n = points.len();
    let min_sq = if n <= ROW_BLOCK {
        let (pairs, min_sq) = block(0..n);
        out.pairs = pairs;
        min_sq
    } else {
        let parts: Vec<_> = (0..n.div_ceil(ROW_BLOCK))
            .into_par_iter()
            .map(|b| block(b * ROW_BLOCK..((b + 1) * ROW_BLOCK).min(n)))
            .collect();
        let mut min_sq = f64::INFINITY;
        for (pairs, m) in parts {
            out.pairs.extend(pairs);
            min_sq = min_sq.min(m);
        }
        min_sq
    };
    out.pairs.sort_unstable();
    out.min_separation = min_sq.sqrt();
    // (A negative floor is no floor; NaN neither.)
    let floor = if floor >= 0.0 { floor } else { f64::NAN };
    let floor_sq = if floor.is_nan() {
        f64::NEG_INFINITY
    } else {
        floor * floor
    };
    // Above floor² means above floor after the square root (sqrt is monotone
    // and sqrt(fl(x²)) = x): the same number as max(floor, diameter).
    out.max_separation = match tree.diameter_sq_above(floor_sq) {
        Some(d) if floor.is_nan() => d.sqrt(),
        Some(d) => d.sqrt().max(floor),
        None => floor,
    };
    out
}

/// The `k` best candidates so far, kept sorted by (distance², index) in
/// `out` by insertion (k ≈ 10: cheaper than a heap or a rescan); `bound` is
/// the pruning radius², the worst kept distance once `k` are kept.
struct KBest<'a> {
    k: usize,
    bound: f64,
    out: &'a mut Vec<(f64, u32)>,
}

impl<'a> KBest<'a> {
    fn new(k: usize, range_sq: f64, out: &'a mut Vec<(f64, u32)>) -> Self {
        out.clear();
        KBest {
            k,
            bound: range_sq,
            out,
        }
    }

    /// Keep `(dist_sq, j)` if it is among the `k` best (by distance, then
    /// index). Called only with `dist_sq ≤ bound`.
    #[inline(always)]
    fn offer(&mut self, dist_sq: f64, j: u32) {
        let full = self.out.len() == self.k;
        if full {
            // Equal to the bound: it wins only on the index.
            let w = self.out[self.k - 1];
            if dist_sq == w.0 && j > w.1 {
                return;
            }
            self.out.pop();
        } else if dist_sq == self.bound {
            // Not full, the bound is still the range: strictly inside only.
            return;
        }
        // Shift larger entries up by one (no memmove call for ≈ 10 entries).
        self.out.push((dist_sq, j));
        let out = self.out.as_mut_slice();
        let mut at = out.len() - 1;
        while at > 0 && {
            let e = out[at - 1];
            dist_sq < e.0 || (dist_sq == e.0 && j < e.1)
        } {
            out[at] = out[at - 1];
            at -= 1;
        }
        out[at] = (dist_sq, j);
        if self.out.len() == self.k {
            self.bound = self.out[self.k - 1].0;
        }
    }

    /// Offer every point of a contiguous run of `(point, index)` pairs
    /// (skipping the query itself).
    #[inline(always)]
    fn scan_entries<const D: usize>(
        &mut self,
        query: &Vector<D>,
        me: u32,
        run: &[(Vector<D>, u32)],
    ) {
        for (p, j) in run {
            let d = (p - query).norm_squared();
            if d <= self.bound && *j != me {
                self.offer(d, *j);
            }
        }
    }
}

/// One k-d tree query.
struct Search<'t, 'a, const D: usize> {
    tree: &'t KdTree<D>,
    query: Vector<D>,
    self_index: u32,
    best: KBest<'a>,
}

impl<const D: usize> Search<'_, '_, D> {
    /// Squared distance from the query to a node's box.
    #[inline]
    fn box_dist_sq(&self, node: &Node<D>) -> f64 {
        box_dist_sq(&self.query, node)
    }

    fn run(&mut self) {
        // Depth-first with an explicit stack, nearer child on top so the bound
        // tightens early; boxes farther than the bound are pruned (strictly:
        // an equal-distance point with a smaller index may still win a tie).
        let mut stack: [(u32, f64); 64] = [(0, 0.0); 64];
        let mut top = 1;
        stack[0] = (0, self.box_dist_sq(&self.tree.nodes[0]));
        while top > 0 {
            top -= 1;
            let (id, dist) = stack[top];
            if dist > self.best.bound {
                continue;
            }
            let node = &self.tree.nodes[id as usize];
            if node.left == u32::MAX {
                let range = node.begin as usize..node.end as usize;
                self.best
                    .scan_entries(&self.query, self.self_index, &self.tree.sorted[range]);
                continue;
            }
            let (l, r) = (node.left, node.right);
            let dl = self.box_dist_sq(&self.tree.nodes[l as usize]);
            let dr = self.box_dist_sq(&self.tree.nodes[r as usize]);
            let (near, far) = if dl <= dr {
                ((l, dl), (r, dr))
            } else {
                ((r, dr), (l, dl))
            };
            // The tree depth is ≤ log2(u32::MAX) + 1 < 33, and each level
            // adds at most one entry net, so 64 slots never overflow.
            stack[top] = far;
            stack[top + 1] = near;
            top += 2;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;
    use proptest::prelude::*;

    /// The definition, by brute force.
    fn brute(points: &[Vector2<f64>], i: usize, range_sq: f64, k: usize) -> Vec<(f64, u32)> {
        let mut all: Vec<(f64, u32)> = (0..points.len())
            .filter(|&j| j != i)
            .map(|j| ((points[j] - points[i]).norm_squared(), j as u32))
            .filter(|&(d, _)| d < range_sq)
            .collect();
        all.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
        all.truncate(k);
        all
    }

    proptest! {
        #[test]
        fn matches_brute_force(
            pts in prop::collection::vec((-50i32..50, -50i32..50), 0..120),
            range in 0.0f64..40.0,
            k in 0usize..15,
        ) {
            // Integer grid coordinates create many exact distance ties.
            let points: Vec<Vector2<f64>> =
                pts.iter().map(|&(x, y)| Vector2::new(x as f64, y as f64)).collect();
            let tree = KdTree::build(&points);
            let mut out = Vec::new();
            for i in 0..points.len() {
                tree.nearest(&points, i, range * range, k, &mut out);
                prop_assert_eq!(&out, &brute(&points, i, range * range, k));
            }
        }

        /// The grid with a generous cell cap (so it never declines here):
        /// integer points on cell boundaries and ranges that are whole
        /// multiples of the cell size probe the rounding margin.
        #[test]
        fn grid_matches_brute_force(
            pts in prop::collection::vec((-30i32..30, -30i32..30), 1..150),
            range in prop_oneof![0.3f64..40.0, (1u32..20).prop_map(f64::from)],
            k in 0usize..60,
            offset in prop_oneof![Just(0.0f64), -1e6f64..1e6],
        ) {
            let points: Vec<Vector2<f64>> = pts
                .iter()
                .map(|&(x, y)| Vector2::new(x as f64 + offset, y as f64 - offset))
                .collect();
            let grid = Grid::build_limited(&points, range, 1e6).expect("within the cap");
            let mut out = Vec::new();
            for i in 0..points.len() {
                grid.nearest(&points, i, range * range, k, &mut out);
                prop_assert_eq!(&out, &brute(&points, i, range * range, k));
            }
        }
    }

    proptest! {
        /// The masked table against the definition: hidden agents never
        /// listed, every agent (hidden too) still gets its row, 2D and 3D
        /// (grid and tree), many ties and coincident points.
        #[test]
        fn masked_table_matches_brute_force(
            pts in prop::collection::vec((-12i32..12, -12i32..12, -3i32..3, any::<bool>()), 0..100),
            range in prop_oneof![0.5f64..30.0, (1u32..10).prop_map(f64::from)],
            k in 0usize..12,
        ) {
            let p2: Vec<Vector2<f64>> =
                pts.iter().map(|&(x, y, _, _)| Vector2::new(x as f64, y as f64)).collect();
            let visible: Vec<bool> = pts.iter().map(|&(_, _, _, v)| v).collect();
            let mut out = vec![0i64; p2.len() * k];
            table(&p2, Some(&visible), range, k, &mut out);
            for i in 0..p2.len() {
                let want: Vec<i64> = brute_masked(&p2, &visible, i, range * range, k);
                prop_assert_eq!(&out[i * k..(i + 1) * k], &want[..]);
            }
            let p3: Vec<nalgebra::Vector3<f64>> = pts
                .iter()
                .map(|&(x, y, z, _)| nalgebra::Vector3::new(x as f64, y as f64, z as f64))
                .collect();
            table(&p3, Some(&visible), range, k, &mut out);
            for i in 0..p3.len() {
                let want: Vec<i64> = brute_masked(&p3, &visible, i, range * range, k);
                prop_assert_eq!(&out[i * k..(i + 1) * k], &want[..]);
            }
        }

        /// Collision pairs, smallest and largest separation against all pairs.
        #[test]
        fn proximity_matches_all_pairs(
            pts in prop::collection::vec((-20i32..20, -20i32..20, 0u8..4), 0..90),
            scale in prop_oneof![Just(0.25f64), Just(1.0), 0.1f64..3.0],
            tolerance in prop_oneof![Just(1e-3f64), Just(0.0), -0.5f64..0.5],
            floor_frac in prop_oneof![Just(1.0f64), 0.0f64..1.5],
        ) {
            let points: Vec<Vector2<f64>> = pts
                .iter()
                .map(|&(x, y, _)| Vector2::new(x as f64 * scale, y as f64 * scale))
                .collect();
            let radius: Vec<f64> = pts.iter().map(|&(_, _, r)| 0.2 + 0.3 * f64::from(r)).collect();
            let got = proximity(&points, &radius, tolerance);
            let mut pairs = Vec::new();
            let (mut lo, mut hi) = (f64::INFINITY, f64::NAN);
            for i in 0..points.len() {
                for j in i + 1..points.len() {
                    let d = (points[j] - points[i]).norm_squared().sqrt();
                    lo = lo.min(d);
                    hi = if hi.is_nan() { d } else { hi.max(d) };
                    if d < (radius[i] + radius[j]) - tolerance {
                        pairs.push((i as u32, j as u32));
                    }
                }
            }
            prop_assert_eq!(&got.pairs, &pairs);
            prop_assert_eq!(got.min_separation, lo);
            prop_assert!(got.max_separation == hi || (hi.is_nan() && got.max_separation.is_nan()));
            // A running maximum as the floor (at, below and above the
            // diameter): max(floor, diameter), the rest unchanged.
            if !hi.is_nan() {
                let floor = hi * floor_frac;
                let above = proximity_above(&points, &radius, tolerance, floor);
                prop_assert_eq!(above.max_separation, hi.max(floor));
                prop_assert_eq!(&above.pairs, &got.pairs);
                prop_assert_eq!(above.min_separation, lo);
            }
        }

        /// The pair branch and bound against all pairs, 3D, over enough
        /// points for many leaves (clustered, so boxes overlap and nest).
        #[test]
        fn diameter_matches_all_pairs(
            pts in prop::collection::vec((-9i32..9, -9i32..9, -9i32..9, 0u8..3), 2..400),
            spread in prop_oneof![Just(1.0f64), 0.01f64..100.0],
        ) {
            let points: Vec<nalgebra::Vector3<f64>> = pts
                .iter()
                .map(|&(x, y, z, c)| {
                    let s = spread * f64::from(c) + 1.0;
                    nalgebra::Vector3::new(x as f64 * s, y as f64, z as f64 / s)
                })
                .collect();
            let mut want = 0.0f64;
            for i in 0..points.len() {
                for j in i + 1..points.len() {
                    want = want.max((points[j] - points[i]).norm_squared());
                }
            }
            prop_assert_eq!(KdTree::build(&points).diameter_sq(), want);
        }
    }

    fn brute_masked<const D: usize>(
        points: &[Vector<D>],
        visible: &[bool],
        i: usize,
        range_sq: f64,
        k: usize,
    ) -> Vec<i64> {
        let mut all: Vec<(f64, usize)> = (0..points.len())
            .filter(|&j| j != i && visible[j])
            .map(|j| ((points[j] - points[i]).norm_squared(), j))
            .filter(|&(d, _)| d < range_sq)
            .collect();
        all.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
        let mut row: Vec<i64> = all.iter().take(k).map(|&(_, j)| j as i64).collect();
        row.resize(k, -1);
        row
    }

    proptest! {
        /// Extreme scales: at 1e-160 squared distances are subnormal (they
        /// lose bits and tie), at 1e150 the cell arithmetic rounds; the
        /// chosen index and an explicitly built grid must still give the
        /// definition's answer.
        #[test]
        fn index_matches_brute_force_at_extreme_scales(
            pts in prop::collection::vec((-30i32..30, -30i32..30), 1..80),
            range in 1u32..20,
            k in 0usize..60,
            scale in prop_oneof![
                Just(1e-100f64), Just(1e-150), Just(3e-154), Just(1e-158), Just(1e-160),
                Just(1.0), Just(1e100), Just(1e150),
            ],
            jitter in 0.0f64..1.0,
        ) {
            let points: Vec<Vector2<f64>> = pts
                .iter()
                .map(|&(x, y)| Vector2::new((x as f64 + jitter) * scale, y as f64 * scale))
                .collect();
            let range = f64::from(range) * scale;
            let range_sq = range * range;
            let mut out = Vec::new();
            let index = NeighborIndex::build(&points, range);
            for i in 0..points.len() {
                index.nearest(&points, i, range_sq, k, &mut out);
                prop_assert_eq!(&out, &brute(&points, i, range_sq, k));
            }
            if let Some(grid) = Grid::build_limited(&points, range, 1e6) {
                for i in 0..points.len() {
                    grid.nearest(&points, i, range_sq, k, &mut out);
                    prop_assert_eq!(&out, &brute(&points, i, range_sq, k));
                }
            }
        }
    }

    proptest! {
        /// Crowds: a few clusters of points on a coarse lattice around
        /// their centres, so many points coincide, cells hold dozens (the
        /// grid's dense path and its phase 2) and distances tie; both
        /// indexes must still give the definition's answer.
        #[test]
        fn clustered_duplicates_match_brute_force(
            centres in prop::collection::vec((-40i32..40, -40i32..40), 1..4),
            offsets in prop::collection::vec((0usize..4, -3i32..4, -3i32..4), 1..160),
            spacing in prop_oneof![Just(0.5f64), Just(1.0), Just(2.5)],
            range in prop_oneof![1.0f64..30.0, (1u32..12).prop_map(f64::from)],
            k in 0usize..40,
        ) {
            let points: Vec<Vector2<f64>> = offsets
                .iter()
                .map(|&(c, dx, dy)| {
                    let (cx, cy) = centres[c % centres.len()];
                    Vector2::new(
                        f64::from(cx) + f64::from(dx) * spacing,
                        f64::from(cy) + f64::from(dy) * spacing,
                    )
                })
                .collect();
            let range_sq = range * range;
            let mut out = Vec::new();
            let index = NeighborIndex::build(&points, range);
            let grid = Grid::build_limited(&points, range, 1e6).expect("within the cap");
            let tree = KdTree::build(&points);
            for i in 0..points.len() {
                let expected = brute(&points, i, range_sq, k);
                index.nearest(&points, i, range_sq, k, &mut out);
                prop_assert_eq!(&out, &expected);
                grid.nearest(&points, i, range_sq, k, &mut out);
                prop_assert_eq!(&out, &expected);
                tree.nearest(&points, i, range_sq, k, &mut out);
                prop_assert_eq!(&out, &expected);
            }
        }
    }

    /// The case that proptest found before the margin had its absolute
    /// term: at 1e-158 a row's reach `sqrt(bound − ey²)` from subnormal
    /// squares fell short and a neighbour tied with the k-th was dropped.
    #[test]
    fn subnormal_squares_keep_tied_neighbours() {
        let mut pts = vec![(0, -28), (18, -4), (7, -7), (6, -10)];
        pts.extend([(0, 0); 11]);
        pts.extend([
            (14, -11),
            (0, 0),
            (-30, 0),
            (0, 0),
            (0, 0),
            (0, 0),
            (9, -5),
            (0, 0),
        ]);
        let points: Vec<Vector2<f64>> = pts
            .iter()
            .map(|&(x, y)| Vector2::new(x as f64 * 1e-158, y as f64 * 1e-158))
            .collect();
        let range = 18.0 * 1e-158;
        let grid = Grid::build_limited(&points, range, 1e6).expect("within the cap");
        let mut out = Vec::new();
        for i in 0..points.len() {
            grid.nearest(&points, i, range * range, 2, &mut out);
            assert_eq!(out, brute(&points, i, range * range, 2), "query {i}");
        }
    }

    #[test]
    fn grid_declines_sparse_or_degenerate_inputs() {
        let far = vec![Vector2::new(0.0, 0.0), Vector2::new(1e9, 1e9)];
        assert!(Grid::build(&far, 15.0).is_none());
        assert!(Grid::build(&far[..1], 0.0).is_none());
        assert!(Grid::build(&far[..1], f64::INFINITY).is_none());
        assert!(Grid::<2>::build(&[], 1.0).is_none());
        let huge = vec![Vector2::new(-1e308, 0.0), Vector2::new(1e308, 0.0)];
        assert!(Grid::build(&huge, 15.0).is_none());
        let p3 = vec![nalgebra::Vector3::new(0.0, 0.0, 0.0)];
        assert!(Grid::build(&p3, 1.0).is_none());
    }

    #[test]
    fn grid_is_chosen_for_a_dense_crowd() {
        let pts: Vec<Vector2<f64>> = (0..400)
            .map(|i| Vector2::new((i % 20) as f64 * 3.0, (i / 20) as f64 * 3.0))
            .collect();
        assert!(matches!(
            NeighborIndex::build(&pts, 15.0),
            NeighborIndex::Grid(_)
        ));
        let mut out = Vec::new();
        NeighborIndex::build(&pts, 15.0).nearest(&pts, 210, 225.0, 10, &mut out);
        assert_eq!(out, brute(&pts, 210, 225.0, 10));
    }

    /// A crowded line (as the 100 000-agent Circle's ring): the capped grid
    /// would put hundreds of points in a cell, the k-d tree answers.
    #[test]
    fn crowded_cells_fall_back_to_the_tree() {
        let line: Vec<Vector2<f64>> = (0..4000)
            .map(|i| Vector2::new(i as f64 * 0.01, 0.0))
            .collect();
        let index = NeighborIndex::build(&line, 15.0);
        assert!(matches!(index, NeighborIndex::Tree(_)));
        let mut out = Vec::new();
        for i in [0, 1234, 3999] {
            index.nearest(&line, i, 225.0, 10, &mut out);
            assert_eq!(out, brute(&line, i, 225.0, 10));
        }
    }

    #[test]
    fn coincident_points_are_neighbours() {
        let points = vec![Vector2::new(1.0, 1.0); 3];
        let tree = KdTree::build(&points);
        let mut out = Vec::new();
        tree.nearest(&points, 1, 1.0, 5, &mut out);
        assert_eq!(out, vec![(0.0, 0), (0.0, 2)]);
    }

    #[test]
    fn huge_coordinates_work() {
        let points = vec![Vector2::new(1e150, 0.0), Vector2::new(1e150 + 1e135, 0.0)];
        let tree = KdTree::build(&points);
        let mut out = Vec::new();
        tree.nearest(&points, 0, f64::INFINITY, 5, &mut out);
        assert_eq!(out.len(), 1);
    }
}
