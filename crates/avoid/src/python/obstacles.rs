//! `_native.convex_hull` and `_native.obstacle_distance`: the 3D convex
//! bodies of `orca::obstacle3` for the Python scenario types and metrics.

use super::arrays::float_array;
use super::errors::{catch_panic, to_py};
use super::solvers::obstacles as parse_obstacles;
use crate::error::InvalidArgument;
use crate::orca::ConvexBody;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use rayon::prelude::*;

/// A hull's vertices and triangles as numpy arrays.
type Hull<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>);

/// `_native.convex_hull(points)` for `(M, 3)` points → `(vertices (V, 3),
/// triangles (T, 3) int64)`: the hull's vertices and its boundary's
/// triangles, counter-clockwise seen from outside. Raises
/// `InvalidArgumentError` (argument `obstacles`) for fewer than 4 points,
/// too many, non-finite ones, or points without a volume.
#[pyfunction]
pub fn convex_hull<'py>(py: Python<'py>, points: &Bound<'py, PyAny>) -> PyResult<Hull<'py>> {
    let a = float_array(points, "points")?;
    if a.shape.len() != 2 || a.shape[1] != 3 {
        return Err(to_py(
            py,
            &InvalidArgument::new(
                "points",
                format!("must have shape (M, 3), got {:?}", a.shape),
            ),
        ));
    }
    let pts: Vec<[f64; 3]> = a.data.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let hull = catch_panic("convex_hull", || {
        ConvexBody::hull(&pts).map(|body| {
            let vertices: Vec<f64> = (0..body.vertex_count())
                .filter_map(|i| body.vertex(i))
                .flatten()
                .collect();
            let triangles: Vec<i64> = body
                .triangles()
                .iter()
                .flat_map(|t| t.map(i64::from))
                .collect();
            (vertices, triangles)
        })
    })?;
    let (vertices, triangles) = hull.map_err(|e| to_py(py, &e))?;
    let (nv, nt) = (vertices.len() / 3, triangles.len() / 3);
    let v = PyArray1::from_vec(py, vertices).reshape([nv, 3])?;
    let t = PyArray1::from_vec(py, triangles).reshape([nt, 3])?;
    Ok((v, t))
}

/// `_native.obstacle_distance(positions, obstacles)` for `(..., 3)` points
/// and a sequence of `(M, 3)` convex-body point sets → flat `(P,)`: the signed
/// distance from each point to the nearest body (negative inside, `inf`
/// with no bodies).
#[pyfunction]
pub fn obstacle_distance<'py>(
    py: Python<'py>,
    positions: &Bound<'py, PyAny>,
    obstacles: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let p = float_array(positions, "positions")?;
    if p.shape.last() != Some(&3) {
        return Err(to_py(
            py,
            &InvalidArgument::new(
                "positions",
                format!("last axis must be 3, got shape {:?}", p.shape),
            ),
        ));
    }
    if let Some(i) = p.data.iter().position(|x| !x.is_finite()) {
        return Err(to_py(
            py,
            &InvalidArgument::new("positions", "must be finite")
                .at(crate::batch::unravel(i, &p.shape)),
        ));
    }
    let obs = parse_obstacles(py, Some(obstacles))?;
    if obs.has_polygons() {
        return Err(to_py(
            py,
            &InvalidArgument::new("obstacles", "must be (M, 3) convex-body point sets"),
        ));
    }
    let data: &[f64] = &p.data;
    let out = py.detach(|| {
        catch_panic("obstacle_distance", || {
            data.par_chunks(3)
                .map(|c| obs.bodies().signed_distance([c[0], c[1], c[2]]))
                .collect::<Vec<f64>>()
        })
    })?;
    Ok(PyArray1::from_vec(py, out))
}

/// Register the functions on `iavoid._native`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(convex_hull, m)?)?;
    m.add_function(wrap_pyfunction!(obstacle_distance, m)?)?;
    Ok(())
}
