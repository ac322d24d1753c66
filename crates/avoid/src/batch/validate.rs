//! Input validation: sizes, finiteness, interval order and agent parameters,
//! each error naming the argument and the first bad multi-index.

use super::inputs::{Dims, ObservationBatch, WorldBatch};
use crate::error::InvalidArgument;
use crate::method::Solver;
use crate::orca::Obstacles;

pub(super) fn check_len(name: &str, got: usize, want: usize) -> Result<(), InvalidArgument> {
    if got == want {
        Ok(())
    } else {
        Err(InvalidArgument::new(
            name,
            format!("expected {want} values, got {got}"),
        ))
    }
}

pub(super) fn check_dims(dims: Dims) -> Result<(), InvalidArgument> {
    if dims.dim != 2 && dims.dim != 3 {
        return Err(InvalidArgument::new(
            "dim",
            format!("dimension must be 2 or 3, got {}", dims.dim),
        ));
    }
    Ok(())
}

/// Polygons belong to 2D batches, convex bodies to 3D ones (every method
/// avoids them).
pub(crate) fn obstacles_fit(
    _solver: &Solver,
    obstacles: &Obstacles,
    dim: usize,
) -> Result<(), InvalidArgument> {
    if obstacles.has_polygons() && dim != 2 {
        return Err(InvalidArgument::new(
            "obstacles",
            "polygons are 2D obstacles; a 3D batch takes convex bodies ((M, 3) point sets)",
        ));
    }
    if !obstacles.bodies().is_empty() && dim != 3 {
        return Err(InvalidArgument::new(
            "obstacles",
            "convex bodies are 3D obstacles; a 2D batch takes polygons ((M, 2) vertex arrays)",
        ));
    }
    Ok(())
}

/// Whether `bad` holds for any of `values`: a branch-free pass (the compiler
/// vectorises it), so the common all-good case costs ~1 instruction per
/// value; the slow `position` search runs only to name the culprit.
#[inline]
fn any_bad(values: &[f64], bad: impl Fn(f64) -> bool) -> bool {
    values.iter().fold(false, |acc, &x| acc | bad(x))
}

/// First element of `values` that is not finite, as a multi-index into `shape`.
pub(super) fn first_non_finite(
    name: &str,
    values: &[f64],
    shape: &[usize],
) -> Result<(), InvalidArgument> {
    if !any_bad(values, |x| !x.is_finite()) {
        return Ok(());
    }
    match values.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(flat) => Err(InvalidArgument::new(
            name,
            format!("must be finite, got {}", values[flat]),
        )
        .at(unravel(flat, shape))),
    }
}

/// Flat index → multi-index for a row-major `shape`.
pub fn unravel(mut flat: usize, shape: &[usize]) -> Vec<usize> {
    let mut ix = vec![0; shape.len()];
    for (slot, &n) in ix.iter_mut().zip(shape).rev() {
        if n > 0 {
            *slot = flat % n;
            flat /= n;
        }
    }
    ix
}

fn check_agent_params(
    radius: &[f64],
    max_speed: &[f64],
    shape: &[usize],
) -> Result<(), InvalidArgument> {
    let bad_radius = |r: f64| !(r.is_finite() && r > 0.0);
    let bad_speed = |s: f64| !(s.is_finite() && s >= 0.0);
    if !any_bad(radius, bad_radius) && !any_bad(max_speed, bad_speed) {
        return Ok(());
    }
    if let Some(i) = radius.iter().position(|&r| bad_radius(r)) {
        return Err(InvalidArgument::new(
            "radius",
            format!("must be finite and > 0, got {}", radius[i]),
        )
        .at(unravel(i, shape)));
    }
    if let Some(i) = max_speed.iter().position(|&s| bad_speed(s)) {
        return Err(InvalidArgument::new(
            "max_speed",
            format!("must be finite and >= 0, got {}", max_speed[i]),
        )
        .at(unravel(i, shape)));
    }
    Ok(())
}

/// Interval bounds: finite and `lower ≤ upper`, checked only where `keep(box)`.
fn check_boxes(
    name: &str,
    values: &[f64],
    shape: &[usize],
    keep: impl Fn(usize) -> bool,
    per_box: usize,
) -> Result<(), InvalidArgument> {
    for (i, pair) in values.chunks_exact(2).enumerate() {
        if !keep(i / per_box) {
            continue;
        }
        let (lo, hi) = (pair[0], pair[1]);
        if !(lo.is_finite() && hi.is_finite()) {
            let bad = if lo.is_finite() { 2 * i + 1 } else { 2 * i };
            return Err(
                InvalidArgument::new(name, format!("must be finite, got {}", values[bad]))
                    .at(unravel(bad, shape)),
            );
        }
        if lo > hi {
            return Err(
                InvalidArgument::new(name, format!("lower bound {lo} > upper bound {hi}"))
                    .at(unravel(2 * i, shape)),
            );
        }
    }
    Ok(())
}

impl ObservationBatch<'_> {
    /// Check sizes, finiteness, `lower ≤ upper` (masked slots only) and the
    /// agent parameters. Errors name the argument and the first bad index.
    pub fn validate(&self) -> Result<(), InvalidArgument> {
        let Dims {
            worlds: b,
            agents: n,
            slots: k,
            dim: d,
        } = self.dims;
        check_dims(self.dims)?;
        check_len("velocity", self.velocity.len(), b * n * d * 2)?;
        check_len("pref_velocity", self.pref_velocity.len(), b * n * d)?;
        check_len("rel_position", self.rel_position.len(), b * n * k * d * 2)?;
        check_len("rel_velocity", self.rel_velocity.len(), b * n * k * d * 2)?;
        check_len("neighbor_radius", self.neighbor_radius.len(), b * n * k * 2)?;
        check_len("mask", self.mask.len(), b * n * k)?;
        check_len("radius", self.radius.len(), b * n)?;
        check_len("max_speed", self.max_speed.len(), b * n)?;
        check_boxes("velocity", self.velocity, &[b, n, d, 2], |_| true, 1)?;
        first_non_finite("pref_velocity", self.pref_velocity, &[b, n, d])?;
        let masked = |slot: usize| self.mask[slot];
        check_boxes(
            "rel_position",
            self.rel_position,
            &[b, n, k, d, 2],
            masked,
            d,
        )?;
        check_boxes(
            "rel_velocity",
            self.rel_velocity,
            &[b, n, k, d, 2],
            masked,
            d,
        )?;
        check_boxes(
            "neighbor_radius",
            self.neighbor_radius,
            &[b, n, k, 2],
            masked,
            1,
        )?;
        for (slot, pair) in self.neighbor_radius.chunks_exact(2).enumerate() {
            if self.mask[slot] && pair[0] < 0.0 {
                return Err(InvalidArgument::new(
                    "neighbor_radius",
                    format!("must be >= 0, got {}", pair[0]),
                )
                .at(unravel(2 * slot, &[b, n, k, 2])));
            }
        }
        if let Some(p) = self.position {
            if p.len() == b * n * d * 2 && d > 0 {
                check_boxes("position", p, &[b, n, d, 2], |_| true, 1)?;
            } else {
                check_len("position", p.len(), b * n * d)?;
                first_non_finite("position", p, &[b, n, d])?;
            }
        }
        if let Some(h) = self.heading {
            check_len("heading", h.len(), b * n * d)?;
            first_non_finite("heading", h, &[b, n, d])?;
        }
        check_agent_params(self.radius, self.max_speed, &[b, n])
    }
}

impl WorldBatch<'_> {
    /// Check sizes, finiteness and parameters.
    pub fn validate(&self) -> Result<(), InvalidArgument> {
        let Dims {
            worlds: b,
            agents: n,
            dim: d,
            ..
        } = self.dims;
        check_dims(self.dims)?;
        for (name, v) in [
            ("positions", self.positions),
            ("velocities", self.velocities),
            ("pref_velocities", self.pref_velocities),
        ] {
            check_len(name, v.len(), b * n * d)?;
            first_non_finite(name, v, &[b, n, d])?;
        }
        check_len("radius", self.radius.len(), b * n)?;
        check_len("max_speed", self.max_speed.len(), b * n)?;
        if self.neighbor_dist.is_nan() || self.neighbor_dist < 0.0 {
            return Err(InvalidArgument::new(
                "neighbor_dist",
                format!("must be >= 0, got {}", self.neighbor_dist),
            ));
        }
        check_agent_params(self.radius, self.max_speed, &[b, n])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unravel_is_row_major() {
        assert_eq!(unravel(0, &[2, 3]), vec![0, 0]);
        assert_eq!(unravel(5, &[2, 3]), vec![1, 2]);
        assert_eq!(unravel(7, &[2, 2, 2]), vec![1, 1, 1]);
    }

    #[test]
    fn bad_box_names_argument_and_index() {
        let v = [0.0, 0.0, 1.0, 0.5]; // second component lower > upper
        let obs = ObservationBatch {
            dims: Dims {
                worlds: 1,
                agents: 1,
                slots: 0,
                dim: 2,
            },
            velocity: &v,
            pref_velocity: &[0.0, 0.0],
            rel_position: &[],
            rel_velocity: &[],
            neighbor_radius: &[],
            mask: &[],
            position: None,
            heading: None,
            radius: &[1.0],
            max_speed: &[1.0],
        };
        let e = obs.validate().unwrap_err();
        assert_eq!(e.name, "velocity");
        assert_eq!(e.index, Some(vec![0, 0, 1, 0]));
    }
}
