//! `_native.METHODS`, `_native.method_params`, `_native.check_params`: the
//! method list and parameter names from [`Method`], and the one check of a
//! method's parameters (and obstacles) that the Python layer runs before any
//! work.

use super::errors::{catch_panic, to_py};
use super::solvers::{obstacles as read_obstacles, solver};
use crate::batch::obstacles_fit;
use crate::method::Method;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// The parameter names `method` accepts, in the order its docs list them.
#[pyfunction]
fn method_params(py: Python<'_>, method: &str) -> PyResult<Py<PyTuple>> {
    // no-panic: a name lookup and a static list of names.
    let m = Method::parse(method).map_err(|e| to_py(py, &e))?;
    Ok(PyTuple::new(py, m.param_names())?.unbind())
}

/// Check `params` for `method` in dimension `dim` exactly as a solver call
/// would (names, types, ranges; `dt` forwarded when the method has one), and
/// `obstacles` as that call would take them (their shapes, and whether the
/// method avoids them in `dim`), without solving anything. Raises
/// `InvalidArgumentError` naming the parameter (or `obstacles`).
#[pyfunction]
#[pyo3(signature = (method, dim, params=None, dt=None, obstacles=None))]
fn check_params(
    py: Python<'_>,
    method: &str,
    dim: usize,
    params: Option<&Bound<'_, PyDict>>,
    dt: Option<f64>,
    obstacles: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    // The solver and the obstacles are only built (so checked), never run.
    let check = std::panic::AssertUnwindSafe(|| {
        let solver = solver(py, method, dim, &[("dt", dt)], params)?;
        let obstacles = read_obstacles(py, obstacles)?;
        obstacles_fit(&solver, &obstacles, dim).map_err(|e| to_py(py, &e))
    });
    catch_panic("check_params", check)?
}

/// Add the method list and the functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
    m.add("METHODS", PyTuple::new(m.py(), names)?)?;
    m.add_function(wrap_pyfunction!(method_params, m)?)?;
    m.add_function(wrap_pyfunction!(check_params, m)?)?;
    Ok(())
}
