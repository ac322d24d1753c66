//! Neighbour search: the `k` nearest other agents strictly within a range.
//!
//! A static k-d tree over one world's positions, rebuilt each step (agents
//! move; a build is O(N log N) and cheaper than maintaining a dynamic index).
//! Unlike a uniform grid it is insensitive to the spread of the positions, so
//! huge coordinates or a dense crowd cannot blow up memory or time.
//!
//! Selection rule (RVO2's): an agent `j ≠ i` is a candidate when
//! `‖p_j − p_i‖² < range²`; the `k` candidates with the smallest squared
//! distance are kept, nearest first, ties broken by the smaller index so the
//! result does not depend on the tree's traversal order.

use crate::agent::Vector;

/// Leaves hold at most this many points: with K = 10, 24 beat 6, 12 and 48 by
/// callgrind instruction counts on the Circle (250 crowded, 10 000 on the ring).
const LEAF_SIZE: usize = 24;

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
    /// The points themselves in tree order, so leaves scan contiguous memory.
    sorted: Vec<Vector<D>>,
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
            tree.build_node(points, 0, points.len());
        }
        tree.sorted = tree.order.iter().map(|&i| points[i as usize]).collect();
        tree
    }

    fn build_node(&mut self, points: &[Vector<D>], begin: usize, end: usize) -> u32 {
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
            self.order[begin..end].select_nth_unstable_by(mid - begin, |&a, &b| {
                points[a as usize][axis]
                    .total_cmp(&points[b as usize][axis])
                    .then(a.cmp(&b))
            });
            let left = self.build_node(points, begin, mid);
            let right = self.build_node(points, mid, end);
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
        out.clear();
        if k == 0 || self.nodes.is_empty() {
            return;
        }
        let mut search = Search {
            tree: self,
            query: points[i],
            self_index: i as u32,
            k,
            range_sq,
            bound: range_sq,
            worst: 0,
            out,
        };
        search.run();
        sort_small(out);
    }
}

/// Insertion sort by (distance², index): `out` holds at most `k` (≈ 10)
/// finite entries, where this beats the general-purpose sort several times.
fn sort_small(out: &mut [(f64, u32)]) {
    for i in 1..out.len() {
        let x = out[i];
        let mut j = i;
        while j > 0 && (x.0 < out[j - 1].0 || (x.0 == out[j - 1].0 && x.1 < out[j - 1].1)) {
            out[j] = out[j - 1];
            j -= 1;
        }
        out[j] = x;
    }
}

/// One query's state. The `k` best so far sit unsorted in `out` (sorted once
/// at the end); `worst` indexes the largest, `bound` is the pruning radius².
struct Search<'a, const D: usize> {
    tree: &'a KdTree<D>,
    query: Vector<D>,
    self_index: u32,
    k: usize,
    range_sq: f64,
    bound: f64,
    worst: usize,
    out: &'a mut Vec<(f64, u32)>,
}

impl<const D: usize> Search<'_, D> {
    /// Squared distance from the query to a node's box.
    #[inline]
    fn box_dist_sq(&self, node: &Node<D>) -> f64 {
        let mut d = 0.0;
        for a in 0..D {
            let q = self.query[a];
            let e = (node.lo[a] - q).max(q - node.hi[a]).max(0.0);
            d += e * e;
        }
        d
    }

    /// Keep `(dist_sq, j)` if it is among the `k` best (by distance, then index).
    #[inline]
    fn offer(&mut self, dist_sq: f64, j: u32) {
        if self.out.len() < self.k {
            // Not full: anything strictly inside the range.
            if dist_sq < self.range_sq {
                self.out.push((dist_sq, j));
                if self.out.len() == self.k {
                    self.rescan();
                }
            }
            return;
        }
        let w = self.out[self.worst];
        if dist_sq < w.0 || (dist_sq == w.0 && j < w.1) {
            self.out[self.worst] = (dist_sq, j);
            self.rescan();
        }
    }

    /// Find the worst kept neighbour; the bound becomes its distance.
    fn rescan(&mut self) {
        let mut worst = 0;
        for (i, e) in self.out.iter().enumerate() {
            let w = self.out[worst];
            if e.0 > w.0 || (e.0 == w.0 && e.1 > w.1) {
                worst = i;
            }
        }
        self.worst = worst;
        self.bound = self.out[worst].0;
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
            if dist > self.bound {
                continue;
            }
            let node = &self.tree.nodes[id as usize];
            if node.left == u32::MAX {
                let range = node.begin as usize..node.end as usize;
                for (p, &j) in self.tree.sorted[range.clone()]
                    .iter()
                    .zip(&self.tree.order[range])
                {
                    let d = (p - self.query).norm_squared();
                    if d <= self.bound && j != self.self_index {
                        self.offer(d, j);
                    }
                }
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
