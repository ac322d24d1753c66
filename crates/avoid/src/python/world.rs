//! `_native.proximity`: the collision pairs and separations of whole worlds
//! from one spatial index per world (what the simulation's metrics need each
//! step, without the O(N²) pair-distance matrix).

use super::arrays::{float_array, per_agent, scalar};
use super::errors::{catch_panic, to_py};
use crate::agent::Vector;
use crate::error::InvalidArgument;
use crate::neighbors::{proximity as world_proximity, proximity_above, Proximity};
use numpy::{PyArray1, PyArray2, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

fn bad(py: Python<'_>, e: InvalidArgument) -> PyErr {
    to_py(py, &e)
}

fn run<const D: usize>(
    p: &[f64],
    r: &[f64],
    n: usize,
    tolerance: f64,
    floor: &[f64],
) -> Vec<Proximity> {
    p.par_chunks(n * D)
        .zip(r.par_chunks(n))
        .zip(floor.par_iter())
        .map(|((w, rw), &f)| {
            let points: &[Vector<D>] = bytemuck::cast_slice(w);
            proximity_above(points, rw, tolerance, f)
        })
        .collect()
}

/// `_native.proximity(positions, radius, tolerance, at_least=None)` for
/// positions `(B, N, D)` → `{"pairs": (P, 3) int64 rows (world, i, j) with
/// i < j, "min_separation": (B,), "max_separation": (B,)}`; with `at_least`
/// (B,) (a running maximum; NaN: none) each `max_separation` is
/// `max(at_least, diameter)`, found faster when the diameter is below it.
#[pyfunction]
#[pyo3(signature = (positions, radius, tolerance, at_least=None))]
pub fn proximity<'py>(
    py: Python<'py>,
    positions: &Bound<'py, PyAny>,
    radius: &Bound<'py, PyAny>,
    tolerance: &Bound<'py, PyAny>,
    at_least: Option<&Bound<'py, PyAny>>,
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
    let floor: Vec<f64> = match at_least {
        None => vec![f64::NAN; b],
        Some(a) => {
            let f = float_array(a, "at_least")?;
            if f.shape != [b] {
                return Err(bad(
                    py,
                    InvalidArgument::new(
                        "at_least",
                        format!("must have shape ({b},), got {:?}", f.shape),
                    ),
                ));
            }
            f.data.to_vec()
        }
    };
    let worlds = py.detach(|| {
        catch_panic("proximity", || match (n, d) {
            (0, _) => vec![world_proximity::<2>(&[], &[], tolerance); b],
            (_, 2) => run::<2>(&p.data, &r.values, n, tolerance, &floor),
            _ => run::<3>(&p.data, &r.values, n, tolerance, &floor),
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

/// Below this a norm computed from squares may have lost bits to underflow.
const TINY: f64 = 1e-145;
/// Rows above which the norms are split over the pool.
const NORM_PAR_ROWS: usize = 1 << 16;

/// The Euclidean norm of one row: `sqrt((x0² + x1²) + …)` in numpy's
/// order for a short axis (`np.sqrt((v * v).sum(axis=-1))`, the same bits)
/// when that is in `[TINY, inf)`; a finite nonzero row whose squares
/// overflowed or underflowed is rescaled by its largest magnitude `m`:
/// `m · sqrt(Σ (x/m)²)`.
pub(super) fn row_norm(x: &[f64]) -> f64 {
    let Some((&first, rest)) = x.split_first() else {
        return 0.0;
    };
    let s = rest.iter().fold(first * first, |s, &e| s + e * e);
    let d = s.sqrt();
    if (TINY..f64::INFINITY).contains(&d) || d.is_nan() {
        return d;
    }
    if !x.iter().all(|e| e.is_finite()) || x.iter().all(|&e| e == 0.0) {
        return d;
    }
    let m = x.iter().fold(0.0f64, |m, &e| m.max(e.abs()));
    let (f, r) = (first / m, rest);
    let t = r.iter().fold(f * f, |t, &e| {
        let q = e / m;
        t + q * q
    });
    m * t.sqrt()
}

/// `_native.norm(v)`: the Euclidean norms `(...)` over the last axis of
/// `v` `(..., D)` (see `row_norm`), the GIL released.
#[pyfunction]
pub fn norm<'py>(py: Python<'py>, v: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let a = float_array(v, "v")?;
    let Some((&d, lead)) = a.shape.split_last() else {
        return Err(bad(
            py,
            InvalidArgument::new("v", "must have at least one axis"),
        ));
    };
    let rows: usize = lead.iter().product();
    let data: &[f64] = &a.data;
    let out: Vec<f64> = py.detach(|| {
        catch_panic("norm", || {
            if d == 0 {
                vec![0.0; rows]
            } else if rows > NORM_PAR_ROWS {
                data.par_chunks(d).map(row_norm).collect()
            } else {
                data.chunks(d).map(row_norm).collect()
            }
        })
    })?;
    PyArray1::from_vec(py, out).reshape(lead.to_vec())
}

/// Register the functions on `iavoid._native`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(proximity, m)?)?;
    m.add_function(wrap_pyfunction!(norm, m)?)?;
    Ok(())
}
