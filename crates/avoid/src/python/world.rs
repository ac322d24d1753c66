//! `_native.proximity`: the collision pairs and separations of whole worlds
//! from one spatial index per world (what the simulation's metrics need each
//! step, without the O(N²) pair-distance matrix).

use super::arrays::{float_array, per_agent, scalar};
use super::errors::{catch_panic, to_py};
use crate::agent::Vector;
use crate::error::InvalidArgument;
use crate::neighbors::{proximity as world_proximity, Proximity};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

fn bad(py: Python<'_>, e: InvalidArgument) -> PyErr {
    to_py(py, &e)
}

fn run<const D: usize>(p: &[f64], r: &[f64], n: usize, tolerance: f64) -> Vec<Proximity> {
    p.par_chunks(n * D)
        .zip(r.par_chunks(n))
        .map(|(w, rw)| {
            let points: &[Vector<D>] = bytemuck::cast_slice(w);
            world_proximity(points, rw, tolerance)
        })
        .collect()
}

/// `_native.proximity(positions, radius, tolerance)` for positions `(B, N, D)`
/// → `{"pairs": (P, 3) int64 rows (world, i, j) with i < j, "min_separation":
/// (B,), "max_separation": (B,)}`.
#[pyfunction]
pub fn proximity<'py>(
    py: Python<'py>,
    positions: &Bound<'py, PyAny>,
    radius: &Bound<'py, PyAny>,
    tolerance: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = float_array(positions, "positions")?;
    let [b, n, d] = p.shape[..] else {
        return Err(bad(
            py,
            InvalidArgument::new(
                "positions",
                format!("must have shape (B, N, D), got {:?}", p.shape),
            ),
        ));
    };
    if d != 2 && d != 3 {
        return Err(bad(
            py,
            InvalidArgument::new(
                "positions",
                format!("last axis must be D = 2 or 3, got {d}"),
            ),
        ));
    }
    if let Some(i) = p.data.iter().position(|x| !x.is_finite()) {
        return Err(bad(
            py,
            InvalidArgument::new("positions", "must be finite")
                .at(crate::batch::unravel(i, &p.shape)),
        ));
    }
    let r = per_agent(radius, "radius", b, n, true)?;
    if let Some(i) = r.values.iter().position(|x| !(x.is_finite() && *x >= 0.0)) {
        return Err(bad(
            py,
            InvalidArgument::new(
                "radius",
                format!("must be finite and >= 0, got {}", r.values[i]),
            ),
        ));
    }
    let tolerance = scalar(tolerance, "tolerance")?;
    if !tolerance.is_finite() {
        return Err(bad(
            py,
            InvalidArgument::new("tolerance", format!("must be finite, got {tolerance}")),
        ));
    }
    let worlds = py.detach(|| {
        catch_panic("proximity", || match (n, d) {
            (0, _) => vec![world_proximity::<2>(&[], &[], tolerance); b],
            (_, 2) => run::<2>(&p.data, &r.values, n, tolerance),
            _ => run::<3>(&p.data, &r.values, n, tolerance),
        })
    })?;
    let mut pairs = Vec::new();
    for (w, prox) in worlds.iter().enumerate() {
        for &(i, j) in &prox.pairs {
            pairs.push([w as i64, i64::from(i), i64::from(j)]);
        }
    }
    let out = PyDict::new(py);
    let rows: Vec<Vec<i64>> = pairs.iter().map(|r| r.to_vec()).collect();
    let pairs = if rows.is_empty() {
        PyArray2::<i64>::zeros(py, [0, 3], false)
    } else {
        PyArray2::from_vec2(py, &rows)?
    };
    out.set_item("pairs", pairs)?;
    let min: Vec<f64> = worlds.iter().map(|w| w.min_separation).collect();
    let max: Vec<f64> = worlds.iter().map(|w| w.max_separation).collect();
    out.set_item("min_separation", PyArray1::from_vec(py, min))?;
    out.set_item("max_separation", PyArray1::from_vec(py, max))?;
    Ok(out)
}

/// Register the functions on `iavoid._native`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(proximity, m)?)?;
    Ok(())
}
