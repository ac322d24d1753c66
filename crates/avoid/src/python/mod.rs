//! The Python extension module `iavoid._native` (cargo feature `python`).
//!
//! Each submodule registers one family of functions; `errors` is the single
//! place where Rust errors become Python exceptions.

use pyo3::prelude::*;

pub mod arrays;
pub mod compat;
pub mod errors;
pub mod interval;
pub mod interval_array;
pub mod kinematics;
pub mod methods;
pub mod obstacles;
pub mod pool;
pub mod sensing;
pub mod solvers;
pub mod world;

/// The `iavoid._native` module.
#[pymodule]
#[pyo3(name = "_native")]
fn native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    interval::register(m)?;
    interval_array::register(m)?;
    methods::register(m)?;
    solvers::register(m)?;
    compat::register(m)?;
    world::register(m)?;
    kinematics::register(m)?;
    sensing::register(m)?;
    obstacles::register(m)?;
    Ok(())
}
