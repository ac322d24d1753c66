//! The neighbour table of every agent: indices of the nearest others, for
//! callers that build their own observations.

use super::inputs::{world_points, Dims};
use super::validate::{check_dims, check_len, first_non_finite};
use super::warm_pool::pool_call_begins;
use crate::agent::Vector;
use crate::error::InvalidArgument;
use crate::neighbors::table;
use rayon::prelude::*;

/// The `max_neighbors` nearest other agents strictly within `neighbor_dist`
/// of every agent, nearest first, `-1` padded: `B·N·K` with `K = max_neighbors`.
///
/// ```
/// use iavoid::batch::neighbors;
/// let pos = [0.0, 0.0, 1.0, 0.0, 9.0, 0.0]; // one world, three agents, 2D
/// let nb = neighbors(&pos, 1, 3, 2, 5.0, 2).unwrap();
/// assert_eq!(nb, vec![1, -1, 0, -1, -1, -1]);
/// ```
pub fn neighbors(
    positions: &[f64],
    worlds: usize,
    agents: usize,
    dim: usize,
    neighbor_dist: f64,
    max_neighbors: usize,
) -> Result<Vec<i64>, InvalidArgument> {
    neighbors_masked(
        positions,
        worlds,
        agents,
        dim,
        neighbor_dist,
        max_neighbors,
        None,
    )
}

/// [`neighbors`] listing only the agents whose `mask` entry (`B·N`, one per
/// agent) is true: a masked agent is never anyone's neighbour, but still
/// gets its own row.
///
/// ```
/// use iavoid::batch::neighbors_masked;
/// let pos = [0.0, 0.0, 1.0, 0.0, 2.0, 0.0];
/// let nb = neighbors_masked(&pos, 1, 3, 2, 5.0, 2, Some(&[true, false, true])).unwrap();
/// assert_eq!(nb, vec![2, -1, 0, 2, 0, -1]);
/// ```
pub fn neighbors_masked(
    positions: &[f64],
    worlds: usize,
    agents: usize,
    dim: usize,
    neighbor_dist: f64,
    max_neighbors: usize,
    mask: Option<&[bool]>,
) -> Result<Vec<i64>, InvalidArgument> {
    pool_call_begins();
    let dims = Dims {
        worlds,
        agents,
        slots: max_neighbors,
        dim,
    };
    check_dims(dims)?;
    check_len("positions", positions.len(), worlds * agents * dim)?;
    first_non_finite("positions", positions, &[worlds, agents, dim])?;
    if neighbor_dist.is_nan() || neighbor_dist < 0.0 {
        return Err(InvalidArgument::new(
            "neighbor_dist",
            format!("must be >= 0, got {neighbor_dist}"),
        ));
    }
    if let Some(m) = mask {
        check_len("mask", m.len(), worlds * agents)?;
    }
    // B·N·K is sized by the caller: an error, not an abort, when it cannot
    // be allocated.
    let len = (worlds * agents).checked_mul(max_neighbors);
    let mut out = Vec::new();
    if len.is_none_or(|len| out.try_reserve_exact(len).is_err()) {
        return Err(InvalidArgument::new(
            "max_neighbors",
            format!(
                "a table of B·N·K = {worlds}·{agents}·{max_neighbors} entries does not fit in memory \
                 (at most N - 1 = {} neighbours can be listed)",
                agents.saturating_sub(1)
            ),
        ));
    }
    out.resize(worlds * agents * max_neighbors, -1i64);
    match dim {
        2 => neighbor_table::<2>(positions, dims, neighbor_dist, mask, &mut out),
        _ => neighbor_table::<3>(positions, dims, neighbor_dist, mask, &mut out),
    }
    Ok(out)
}

/// Squared distances overflow beyond ~1.3e154 and every pair would look
/// out of range: when the coordinates or the range exceed 2^500 (~3e150),
/// the points and the range scaled by a power of two that brings them to
/// 2^500 (exact, so the order of the distances and the range test are
/// those of exact arithmetic; only differences that become subnormal,
/// below ~1e-150 of the largest coordinate, lose bits). `None`: no scaling.
fn squares_safe<const D: usize>(points: &[Vector<D>], range: f64) -> Option<(Vec<Vector<D>>, f64)> {
    const LIMIT: f64 = 3.273390607896142e150; // 2^500
    let big = points
        .iter()
        .fold(if range.is_finite() { range } else { 0.0 }, |m, p| {
            m.max(p.amax())
        });
    if big <= LIMIT {
        return None;
    }
    // 2^500 / (big's power of two), itself a power of two: exact products.
    let unit = f64::from_bits(big.to_bits() & 0x7FF0_0000_0000_0000);
    let scale = LIMIT / unit;
    Some((points.iter().map(|p| p * scale).collect(), range * scale))
}

fn neighbor_table<const D: usize>(
    positions: &[f64],
    dims: Dims,
    neighbor_dist: f64,
    mask: Option<&[bool]>,
    out: &mut [i64],
) {
    let (n, k) = (dims.agents, dims.slots);
    if n == 0 || k == 0 {
        return;
    }
    // The caller's stop flag (crate::interrupt), for the worlds' tasks.
    let stop = crate::interrupt::Stop::current();
    out.par_chunks_mut(n * k)
        .enumerate()
        .for_each(|(w, out_world)| {
            if stop.is_set() {
                return;
            }
            let points = world_points::<D>(positions, n, w);
            let scaled = squares_safe(points, neighbor_dist);
            let (points, neighbor_dist) = match &scaled {
                Some((p, nd)) => (p.as_slice(), *nd),
                None => (points, neighbor_dist),
            };
            stop.enter(|| {
                table(
                    points,
                    mask.map(|m| &m[w * n..(w + 1) * n]),
                    neighbor_dist,
                    k,
                    out_world,
                )
            });
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Coordinates near 1e200 (squares overflow): the same neighbours as
    /// the same layout at 1e0 (scaled by a power of two, so exactly similar).
    #[test]
    fn neighbors_at_huge_coordinates() {
        let small: Vec<f64> = (0..40)
            .flat_map(|i| {
                [
                    (i % 7) as f64 * 1.5 + 0.25,
                    (i / 7) as f64 * 2.0 - (i % 3) as f64,
                ]
            })
            .collect();
        let s = 2f64.powi(660); // ~4.8e198
        let huge: Vec<f64> = small.iter().map(|x| x * s).collect();
        for (nd, k) in [(3.0, 4), (10.0, 10), (f64::INFINITY, 5)] {
            let want = neighbors(&small, 1, 40, 2, nd, k).unwrap();
            assert!(want.iter().any(|&j| j >= 0));
            assert_eq!(neighbors(&huge, 1, 40, 2, nd * s, k).unwrap(), want);
        }
    }
}
