//! `_native.orca2_constraints`, `_native.obstacle_vertices`,
//! `_native.obstacle_visible`: the ORCA internals RVO2's API exposes
//! (ORCA lines, obstacle neighbours, the processed obstacle outline,
//! visibility queries), for `iavoid.compat`.

use super::arrays::{expect_shape, float_array, scalar};
use super::errors::{catch_panic, to_py};
use super::solvers::{array, obstacles};
use crate::agent::{PointAgent, PointNeighbor, Vector};
use crate::error::InvalidArgument;
use crate::orca::{orca2_constraints as constraints, OrcaParams};
use pyo3::prelude::*;

fn point(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector<2>> {
    let a = float_array(obj, name)?;
    expect_shape(obj.py(), name, &a.shape, &[Some(2)], "(2,)")?;
    if !a.data.iter().all(|x| x.is_finite()) {
        return Err(to_py(
            obj.py(),
            &InvalidArgument::new(name, "must be finite"),
        ));
    }
    Ok(Vector::<2>::new(a.data[0], a.data[1]))
}

fn positive(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let x = scalar(obj, name)?;
    if x > 0.0 && x.is_finite() {
        Ok(x)
    } else {
        Err(to_py(
            obj.py(),
            &InvalidArgument::new(name, format!("must be finite and > 0, got {x}")),
        ))
    }
}

/// `_native.orca2_constraints(position, velocity, pref_velocity, radius,
/// max_speed, rel_positions, rel_velocities, neighbor_radii, time_horizon,
/// time_horizon_obst, dt, obstacles)` → `(lines, n_obstacle_lines, edges)`:
/// `lines` is `(L, 2, 2)` (each `[direction, point]`), obstacle lines first;
/// `edges` the obstacle edges in range (first vertex, nearest first).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn orca2_constraints<'py>(
    py: Python<'py>,
    position: &Bound<'py, PyAny>,
    velocity: &Bound<'py, PyAny>,
    pref_velocity: &Bound<'py, PyAny>,
    radius: &Bound<'py, PyAny>,
    max_speed: &Bound<'py, PyAny>,
    rel_positions: &Bound<'py, PyAny>,
    rel_velocities: &Bound<'py, PyAny>,
    neighbor_radii: &Bound<'py, PyAny>,
    time_horizon: &Bound<'py, PyAny>,
    time_horizon_obst: &Bound<'py, PyAny>,
    dt: &Bound<'py, PyAny>,
    obstacles: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Bound<'py, PyAny>, usize, Bound<'py, PyAny>)> {
    let agent = PointAgent::<2> {
        position: point(position, "position")?,
        velocity: point(velocity, "velocity")?,
        pref_velocity: point(pref_velocity, "pref_velocity")?,
        radius: positive(radius, "radius")?,
        max_speed: scalar(max_speed, "max_speed")?,
    };
    let p = float_array(rel_positions, "rel_positions")?;
    expect_shape(py, "rel_positions", &p.shape, &[None, Some(2)], "(K, 2)")?;
    let k = p.shape[0];
    let v = float_array(rel_velocities, "rel_velocities")?;
    expect_shape(
        py,
        "rel_velocities",
        &v.shape,
        &[Some(k), Some(2)],
        "(K, 2)",
    )?;
    let r = float_array(neighbor_radii, "neighbor_radii")?;
    expect_shape(py, "neighbor_radii", &r.shape, &[Some(k)], "(K,)")?;
    let all_finite = |d: &[f64]| d.iter().all(|x| x.is_finite());
    for (name, d) in [
        ("rel_positions", &p.data[..]),
        ("rel_velocities", &v.data[..]),
        ("neighbor_radii", &r.data[..]),
    ] {
        if !all_finite(d) {
            return Err(to_py(py, &InvalidArgument::new(name, "must be finite")));
        }
    }
    let neighbors: Vec<PointNeighbor<2>> = (0..k)
        .map(|j| PointNeighbor {
            rel_position: Vector::<2>::new(p.data[2 * j], p.data[2 * j + 1]),
            rel_velocity: Vector::<2>::new(v.data[2 * j], v.data[2 * j + 1]),
            radius: r.data[j],
        })
        .collect();
    let params = OrcaParams {
        time_horizon: positive(time_horizon, "time_horizon")?,
        time_horizon_obst: positive(time_horizon_obst, "time_horizon_obst")?,
        dt: positive(dt, "dt")?,
    };
    let obstacles = self::obstacles(py, obstacles)?;
    let c = catch_panic("orca2_constraints", || {
        constraints(&agent, &neighbors, &obstacles, &params)
    })?;
    let flat: Vec<f64> = c
        .lines
        .iter()
        .flat_map(|l| [l.direction.x, l.direction.y, l.point.x, l.point.y])
        .collect();
    let lines = array(py, flat, &[c.lines.len(), 2, 2])?;
    let edges: Vec<i64> = c.edges.iter().map(|&e| i64::from(e)).collect();
    let n_edges = edges.len();
    Ok((lines, c.n_obstacle_lines, array(py, edges, &[n_edges])?))
}

/// `_native.obstacle_vertices(obstacles)` → `(points (M, 2), next (M,),
/// prev (M,))`: the outline after RVO2's processing, split points appended.
#[pyfunction]
pub fn obstacle_vertices<'py>(
    py: Python<'py>,
    obstacles: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let obstacles = self::obstacles(py, obstacles)?;
    let m = obstacles.edge_count();
    let (points, next, prev) = catch_panic("obstacle_vertices", || {
        let (mut points, mut next, mut prev) = (Vec::new(), Vec::new(), Vec::new());
        for (p, n, b) in (0..m).filter_map(|i| obstacles.vertex(i)) {
            points.extend(p);
            next.push(n as i64);
            prev.push(b as i64);
        }
        (points, next, prev)
    })?;
    Ok((
        array(py, points, &[m, 2])?,
        array(py, next, &[m])?,
        array(py, prev, &[m])?,
    ))
}

/// `_native.obstacle_visible(obstacles, q1, q2, radius)`: RVO2's
/// `queryVisibility`.
#[pyfunction]
pub fn obstacle_visible<'py>(
    py: Python<'py>,
    obstacles: Option<&Bound<'py, PyAny>>,
    q1: &Bound<'py, PyAny>,
    q2: &Bound<'py, PyAny>,
    radius: &Bound<'py, PyAny>,
) -> PyResult<bool> {
    let obstacles = self::obstacles(py, obstacles)?;
    let (a, b) = (point(q1, "point1")?, point(q2, "point2")?);
    let r = scalar(radius, "radius")?;
    if !(r >= 0.0 && r.is_finite()) {
        return Err(to_py(
            py,
            &InvalidArgument::new("radius", format!("must be finite and >= 0, got {r}")),
        ));
    }
    catch_panic("obstacle_visible", || {
        obstacles.visible([a.x, a.y], [b.x, b.y], r)
    })
}

/// Register this module's functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(orca2_constraints, m)?)?;
    m.add_function(wrap_pyfunction!(obstacle_vertices, m)?)?;
    m.add_function(wrap_pyfunction!(obstacle_visible, m)?)?;
    Ok(())
}
