//! Neighbour search at extreme coordinate scales against the definition
//! (brute force over squared distances, ties by index).
//!
//! The grid's cell coordinates come from a product with `1 / cell` and its
//! row pruning from cell boxes widened by a margin relative to the
//! coordinates' magnitude; at tiny scales squared distances lose precision
//! (subnormal) and tie, at large offsets the cell arithmetic rounds. Both
//! the chosen index and an explicitly built grid must still agree with the
//! definition.

use iavoid::neighbors::{Grid, NeighborIndex};
use nalgebra::Vector2;
use proptest::prelude::*;

fn brute(points: &[Vector2<f64>], i: usize, range_sq: f64, k: usize) -> Vec<(f64, u32)> {
    let mut all: Vec<(f64, u32)> = (0..points.len())
        .filter(|&j| j != i)
        .map(|j| ((points[j] - points[i]).norm_squared(), j as u32))
        .filter(|&(d, _)| d < range_sq)
        .collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    all.truncate(k);
    all
}

proptest! {
    #[test]
    fn index_matches_brute_force_at_extreme_scales(
        pts in prop::collection::vec((-30i32..30, -30i32..30), 1..80),
        range in 1u32..20,
        k in 0usize..12,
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
        if let Some(grid) = Grid::build(&points, range) {
            for i in 0..points.len() {
                grid.nearest(&points, i, range_sq, k, &mut out);
                prop_assert_eq!(&out, &brute(&points, i, range_sq, k));
            }
        }
    }
}
