//! `_native.neighbors`, `_native.avoid_world`, `_native.avoid`,
//! `_native.ia_explain`: validate, copy, release the GIL, compute, wrap.
//!
//! The friendly signatures (keyword names, defaults, docstrings) live in
//! `python/iavoid/solvers.py`; these functions take everything explicitly.

use super::arrays::{
    bool_array, caller_index, count, expect_shape, float_array, per_agent, scalar, FloatArray,
};
use super::errors::{catch_panic, detach_watched, guard, to_py, try_vec, InternalError};
use super::pool::Pooled;
use crate::batch::{self, DecisionBatch, Dims, ObservationBuffers, WorldBatch};
use crate::error::InvalidArgument;
use crate::ia::Explanation;
use crate::method::{Method, Solver};
use crate::orca::{Bodies, Obstacles};
use crate::params::ParamValue;
use numpy::{
    PyArray, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PySequence, PyString};

fn err(py: Python<'_>, e: InvalidArgument) -> PyErr {
    to_py(py, &e)
}

/// A core error as the caller sees it: without the world index for a call
/// without a B axis (always 0), and indexing the caller's own array for the
/// per-agent parameters (a scalar `radius` has no element index).
fn core_err(
    py: Python<'_>,
    mut e: InvalidArgument,
    batched: bool,
    per_agent: [(&str, usize); 2],
) -> PyErr {
    if !batched {
        if let Some(ix) = e.index.as_mut().filter(|ix| ix.len() > 1) {
            ix.remove(0);
        }
    }
    if let Some(&(_, ndim)) = per_agent.iter().find(|(name, _)| *name == e.name) {
        e.index = caller_index(ndim, e.index.take());
    }
    to_py(py, &e)
}

/// No per-agent parameter (for [`core_err`] in calls without any).
const NONE: (&str, usize) = ("", 0);

/// A new numpy array of `shape` owning `data` (no copy; one array object,
/// not a flat one and a reshaped view of it).
pub(crate) fn array<'py, T: numpy::Element>(
    py: Python<'py>,
    data: Vec<T>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let shaped = numpy::ndarray::ArrayD::from_shape_vec(shape, data).map_err(|e| {
        pyo3::exceptions::PyRuntimeError::new_err(format!("result of shape {shape:?}: {e}"))
    })?;
    Ok(PyArray::from_owned_array(py, shaped).into_any())
}

/// The optional `out=` argument, validated before any work: a writeable,
/// C-contiguous float64 numpy array of exactly `shape` that shares no memory
/// with any of `inputs` (the result is written there after the compute, and
/// rejecting overlap keeps the inputs' meaning independent of that write).
pub(super) fn out_array<'py>(
    py: Python<'py>,
    out: Option<&Bound<'py, PyAny>>,
    shape: &[usize],
    inputs: &[(&str, &Bound<'py, PyAny>)],
) -> PyResult<Option<Bound<'py, PyArrayDyn<f64>>>> {
    let Some(out) = out.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    let bad = |reason: String| err(py, InvalidArgument::new("out", reason));
    let Ok(arr) = out.cast::<PyUntypedArray>() else {
        return Err(bad(format!(
            "must be a numpy array, got {}",
            out.get_type().name()?
        )));
    };
    let Ok(arr) = arr.cast::<PyArrayDyn<f64>>() else {
        return Err(bad(format!(
            "must have dtype float64, got {}",
            arr.dtype().str()?
        )));
    };
    if arr.shape() != shape {
        return Err(bad(format!(
            "must have shape {shape:?}, got {:?}",
            arr.shape()
        )));
    }
    if !arr.is_c_contiguous() {
        return Err(bad("must be C-contiguous".to_string()));
    }
    if arr.try_readwrite().is_err() {
        return Err(bad("must be writeable, got a read-only array".to_string()));
    }
    // Checked now, not when the result is written after the compute.
    if arr.try_readonly().is_ok_and(|r| r.as_slice().is_err()) {
        return Err(bad(
            "must be aligned for float64 (numpy.empty gives such an array)".to_string(),
        ));
    }
    let (lo, hi) = byte_bounds(arr.as_untyped());
    for (name, input) in inputs {
        if let Ok(input) = input.cast::<PyUntypedArray>() {
            let (in_lo, in_hi) = byte_bounds(input);
            if lo < in_hi && in_lo < hi {
                return Err(bad(format!("must not share memory with `{name}`")));
            }
        }
    }
    Ok(Some(arr.clone()))
}

/// The byte range `[lo, hi)` an ndarray's elements span, empty for an empty
/// array: overlapping ranges are what `numpy.may_share_memory` reports
/// (its default is this bounds check), without the Python call.
fn byte_bounds(a: &Bound<'_, PyUntypedArray>) -> (usize, usize) {
    if a.is_empty() {
        return (0, 0);
    }
    // SAFETY: `a` is a live ndarray, so its object header is readable; the
    // data pointer is only used as a number.
    let data = unsafe { (*a.as_array_ptr()).fields.data } as isize;
    let (mut lo, mut hi) = (data, data);
    for (&n, &stride) in a.shape().iter().zip(a.strides()) {
        let span = (n as isize - 1) * stride;
        if span < 0 {
            lo += span;
        } else {
            hi += span;
        }
    }
    (lo as usize, hi as usize + a.dtype().itemsize())
}

/// The result `values` as the caller asked: written into `out` (returned
/// itself), or moved, not copied, into a new array of `shape`.
pub(super) fn result<'py>(
    py: Python<'py>,
    values: Vec<f64>,
    shape: &[usize],
    out: Option<Bound<'py, PyArrayDyn<f64>>>,
) -> PyResult<Bound<'py, PyAny>> {
    match out {
        Some(out) => {
            // With the GIL held, like any numpy write; validated above.
            out.try_readwrite()?
                .as_slice_mut()?
                .copy_from_slice(&values);
            Ok(out.into_any())
        }
        None => array(py, values, shape),
    }
}

/// Named solver parameters from a dict; `common` (like `dt`) are forwarded
/// only to methods that have them.
pub(crate) fn solver(
    py: Python<'_>,
    method: &str,
    dim: usize,
    common: &[(&str, Option<f64>)],
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<Solver> {
    let m = Method::parse(method).map_err(|e| err(py, e))?;
    if !m.supports_dim(dim) {
        return Err(err(
            py,
            InvalidArgument::new(
                "method",
                format!("{method} exists in 2D only (the thesis has no 3D RVO/HRVO; use vo)"),
            ),
        ));
    }
    let mut named: Vec<(String, ParamValue)> = common
        .iter()
        .filter(|(name, v)| v.is_some() && m.param_names().contains(name))
        .map(|(name, v)| (name.to_string(), ParamValue::Float(v.unwrap_or_default())))
        .collect();
    if let Some(params) = params {
        for (k, v) in params.iter() {
            let name: String = k.extract()?;
            let value = if v.is_instance_of::<PyBool>() {
                ParamValue::Bool(v.extract()?)
            } else if v.is_instance_of::<PyString>() {
                ParamValue::Str(v.extract()?)
            } else if let Ok(x) = v.extract::<f64>() {
                ParamValue::Float(x)
            } else {
                return Err(err(
                    py,
                    InvalidArgument::new(name, "must be a number, a string or a bool"),
                ));
            };
            named.push((name, value));
        }
    }
    Solver::new(m, &named).map_err(|e| err(py, e))
}

pub(crate) fn obstacles(py: Python<'_>, obj: Option<&Bound<'_, PyAny>>) -> PyResult<Obstacles> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Obstacles::empty());
    };
    // Any sequence of polygons (list, tuple, ...), but not a string.
    let not_a_sequence = || {
        err(
            py,
            InvalidArgument::new(
                "obstacles",
                "must be a sequence of (M, 2) polygons or of (M, 3) convex-body point sets",
            ),
        )
    };
    if obj.is_instance_of::<PyString>() {
        return Err(not_a_sequence());
    }
    let list = obj.cast::<PySequence>().map_err(|_| not_a_sequence())?;
    // Not pre-sized from `len()`: a sequence may claim any length.
    let mut polygons: Vec<Vec<[f64; 2]>> = Vec::new();
    let mut bodies: Vec<Vec<[f64; 3]>> = Vec::new();
    for (p, poly) in list.try_iter()?.enumerate() {
        let a = float_array(&poly?, "obstacles")?;
        let dim = if a.shape.len() == 2 { a.shape[1] } else { 0 };
        let want = match (polygons.is_empty(), bodies.is_empty()) {
            (false, _) => 2,
            (_, false) => 3,
            _ => dim,
        };
        if !(dim == 2 || dim == 3) || dim != want {
            return Err(err(
                py,
                InvalidArgument::new(
                    "obstacles",
                    format!(
                        "every obstacle must have shape (M, 2) (a polygon) or every one \
                         (M, 3) (a convex body's points), got {:?}",
                        a.shape
                    ),
                )
                .at(vec![p]),
            ));
        }
        if dim == 2 {
            polygons.push(a.data.chunks_exact(2).map(|c| [c[0], c[1]]).collect());
        } else {
            bodies.push(a.data.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect());
        }
    }
    if !bodies.is_empty() {
        return Bodies::from_points(&bodies)
            .map(Obstacles::from_bodies)
            .map_err(|e| err(py, e));
    }
    // The build (RVO2's BSP tree, quadratic in the vertex count for a
    // convex polygon) is done once for a given set of polygons, not per
    // call: the last one built is kept and reused when the vertices are
    // bit for bit the same (a simulation passes the same obstacles each step).
    type Built = Option<(Vec<Vec<[u64; 2]>>, Obstacles)>;
    static LAST: std::sync::Mutex<Built> = std::sync::Mutex::new(None);
    let key: Vec<Vec<[u64; 2]>> = polygons
        .iter()
        .map(|p| p.iter().map(|v| [v[0].to_bits(), v[1].to_bits()]).collect())
        .collect();
    if let Some((k, built)) = LAST.lock().unwrap_or_else(|e| e.into_inner()).as_ref() {
        if *k == key {
            return Ok(built.clone());
        }
    }
    // Without the GIL, but Ctrl-C still stops a long build: the build asks
    // for pending signals now and then (with the GIL, briefly).
    let mut pending: Option<PyErr> = None;
    let build = std::panic::AssertUnwindSafe(|| {
        Obstacles::new_interruptible(&polygons, &mut || {
            Python::attach(|py| py.check_signals())
                .map_err(|e| pending = Some(e))
                .is_err()
        })
    });
    let built = compute(py, "obstacles", build)?.map_err(|e| err(py, e))?;
    let Some(built) = built else {
        return Err(pending.unwrap_or_else(|| {
            InternalError::new_err("obstacles: the build stopped for no signal")
        }));
    };
    *LAST.lock().unwrap_or_else(|e| e.into_inner()) = Some((key, built.clone()));
    Ok(built)
}

/// Run `f` without the GIL, turning a panic into `InternalError`.
fn compute<T: Send>(
    py: Python<'_>,
    context: &str,
    f: impl FnOnce() -> T + Send + std::panic::UnwindSafe,
) -> PyResult<T> {
    py.detach(|| catch_panic(context, f))
}

fn info<'py>(py: Python<'py>, out: DecisionBatch, lead: &[usize]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let wide = |v: Vec<u32>| v.into_iter().map(i64::from).collect::<Vec<_>>();
    d.set_item("threats", array(py, wide(out.threats), lead)?)?;
    d.set_item(
        "threats_skipped",
        array(py, wide(out.threats_skipped), lead)?,
    )?;
    d.set_item("region_empty", array(py, out.region_empty, lead)?)?;
    Ok(d)
}

/// `(B, N, D)` or `(N, D)` positions → (worlds, agents, dim, batched).
fn world_dims(py: Python<'_>, name: &str, a: &FloatArray) -> PyResult<(usize, usize, usize, bool)> {
    match a.shape.as_slice() {
        [n, d] => Ok((1, *n, *d, false)),
        [b, n, d] => Ok((*b, *n, *d, true)),
        s => Err(err(
            py,
            InvalidArgument::new(
                name,
                format!("must have shape (N, D) or (B, N, D), got {s:?}"),
            ),
        )),
    }
}

fn check_dim(py: Python<'_>, name: &str, d: usize) -> PyResult<()> {
    if d == 2 || d == 3 {
        Ok(())
    } else {
        Err(err(
            py,
            InvalidArgument::new(name, format!("last axis must be D = 2 or 3, got {d}")),
        ))
    }
}

/// The body of [`neighbors`].
fn neighbors_impl<'py>(
    py: Python<'py>,
    positions: &Bound<'py, PyAny>,
    neighbor_dist: &Bound<'py, PyAny>,
    max_neighbors: &Bound<'py, PyAny>,
    mask: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let p = float_array(positions, "positions")?;
    let (b, n, d, batched) = world_dims(py, "positions", &p)?;
    check_dim(py, "positions", d)?;
    let nd = scalar(neighbor_dist, "neighbor_dist")?;
    let k = count(max_neighbors, "max_neighbors")?;
    let mask = match mask.filter(|m| !m.is_none()) {
        None => None,
        Some(m) => {
            let (values, shape) = bool_array(m, "mask")?;
            let lead = &p.shape[..p.shape.len() - 1];
            if shape != lead {
                return Err(err(
                    py,
                    InvalidArgument::new(
                        "mask",
                        format!("must have shape {lead:?} (positions without D), got {shape:?}"),
                    ),
                ));
            }
            Some(values)
        }
    };
    let work = (b * n).saturating_mul(k.max(1));
    let table = detach_watched(py, "neighbors", work, || {
        batch::neighbors_masked(&p.data, b, n, d, nd, k, mask.as_ref().map(|m| &m[..]))
    })?
    .map_err(|e| core_err(py, e, batched, [NONE, NONE]))?;
    let shape: Vec<usize> = if batched { vec![b, n, k] } else { vec![n, k] };
    array(py, table, &shape)
}

/// The body of [`avoid_world`].
#[allow(clippy::too_many_arguments)]
fn avoid_world_impl<'py>(
    py: Python<'py>,
    method: &str,
    positions: &Bound<'py, PyAny>,
    velocities: &Bound<'py, PyAny>,
    pref_velocities: &Bound<'py, PyAny>,
    radius: &Bound<'py, PyAny>,
    max_speed: &Bound<'py, PyAny>,
    neighbor_dist: &Bound<'py, PyAny>,
    max_neighbors: &Bound<'py, PyAny>,
    dt: &Bound<'py, PyAny>,
    time_horizon: Option<&Bound<'py, PyAny>>,
    time_horizon_obst: Option<&Bound<'py, PyAny>>,
    obstacles: Option<&Bound<'py, PyAny>>,
    params: Option<&Bound<'py, PyDict>>,
    with_info: bool,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
    let p = float_array(positions, "positions")?;
    let (b, n, d, batched) = world_dims(py, "positions", &p)?;
    check_dim(py, "positions", d)?;
    let v = float_array(velocities, "velocities")?;
    let pv = float_array(pref_velocities, "pref_velocities")?;
    for (name, a) in [("velocities", &v), ("pref_velocities", &pv)] {
        if a.shape != p.shape {
            return Err(err(
                py,
                InvalidArgument::new(
                    name,
                    format!(
                        "must have the shape of positions {:?}, got {:?}",
                        p.shape, a.shape
                    ),
                ),
            ));
        }
    }
    let inputs = [
        ("positions", positions),
        ("velocities", velocities),
        ("pref_velocities", pref_velocities),
        ("radius", radius),
        ("max_speed", max_speed),
    ];
    let radius = per_agent(radius, "radius", b, n, batched)?;
    let max_speed = per_agent(max_speed, "max_speed", b, n, batched)?;
    let nd = scalar(neighbor_dist, "neighbor_dist")?;
    let k = count(max_neighbors, "max_neighbors")?;
    let opt = |o: Option<&Bound<'py, PyAny>>, name: &str| -> PyResult<Option<f64>> {
        o.filter(|x| !x.is_none())
            .map(|x| scalar(x, name))
            .transpose()
    };
    let dt = scalar(dt, "dt")?;
    let th = opt(time_horizon, "time_horizon")?;
    let tho = opt(time_horizon_obst, "time_horizon_obst")?.or(th);
    let common = [
        ("dt", Some(dt)),
        ("time_horizon", th),
        ("time_horizon_obst", tho),
    ];
    let solver = solver(py, method, d, &common, params)?;
    let obstacles = self::obstacles(py, obstacles)?;
    let out_array = out_array(py, out, &p.shape, &inputs)?;
    let world = WorldBatch {
        dims: Dims {
            worlds: b,
            agents: n,
            slots: k,
            dim: d,
        },
        positions: &p.data,
        velocities: &v.data,
        pref_velocities: &pv.data,
        radius: &radius.values,
        max_speed: &max_speed.values,
        neighbor_dist: nd,
        max_neighbors: k,
    };
    // Ctrl-C stops a long call (python::errors::detach_watched).
    let work = (b * n).saturating_mul(k.max(1));
    let decided = detach_watched(py, method, work, || {
        batch::avoid_world(&solver, &world, &obstacles)
    })?
    .map_err(|e| {
        core_err(
            py,
            e,
            batched,
            [("radius", radius.ndim), ("max_speed", max_speed.ndim)],
        )
    })?;
    let lead: Vec<usize> = if batched { vec![b, n] } else { vec![n] };
    let mut decided = decided;
    let velocity = result(
        py,
        std::mem::take(&mut decided.velocity),
        &p.shape,
        out_array,
    )?;
    let info = if with_info {
        info(py, decided, &lead)?
    } else {
        PyDict::new(py)
    };
    Ok((velocity, info))
}

/// The observation arrays, copied (into pooled buffers) and shape-checked
/// against each other.
struct Observed {
    buffers: ObservationBuffers<Pooled<f64>, Pooled<bool>>,
    batched: bool,
    /// The caller's axes of `radius` and `max_speed` (0, 1 or 2).
    radius_ndim: usize,
    max_speed_ndim: usize,
}

impl Observed {
    #[allow(clippy::too_many_arguments)]
    fn read(
        py: Python<'_>,
        velocity: &Bound<'_, PyAny>,
        pref_velocity: &Bound<'_, PyAny>,
        rel_position: &Bound<'_, PyAny>,
        rel_velocity: &Bound<'_, PyAny>,
        neighbor_radius: &Bound<'_, PyAny>,
        mask: &Bound<'_, PyAny>,
        position: Option<&Bound<'_, PyAny>>,
        heading: Option<&Bound<'_, PyAny>>,
        radius: &Bound<'_, PyAny>,
        max_speed: &Bound<'_, PyAny>,
    ) -> PyResult<Observed> {
        let v = float_array(velocity, "velocity")?;
        let (lead, d) = match v.shape.as_slice() {
            [n, d, 2] => (vec![*n], *d),
            [b, n, d, 2] => (vec![*b, *n], *d),
            s => {
                return Err(err(
                    py,
                    InvalidArgument::new(
                        "velocity",
                        format!("must have shape (B, N, D, 2) or (N, D, 2), got {s:?}"),
                    ),
                ))
            }
        };
        check_dim(py, "velocity", d)?;
        let batched = lead.len() == 2;
        let (b, n) = if batched {
            (lead[0], lead[1])
        } else {
            (1, lead[0])
        };
        let with = |tail: &[Option<usize>]| -> Vec<Option<usize>> {
            lead.iter()
                .map(|&x| Some(x))
                .chain(tail.iter().copied())
                .collect()
        };
        let pre = if batched { "(B, N" } else { "(N" };
        let pv = float_array(pref_velocity, "pref_velocity")?;
        expect_shape(
            py,
            "pref_velocity",
            &pv.shape,
            &with(&[Some(d)]),
            &format!("{pre}, D)"),
        )?;
        let (m, mshape) = bool_array(mask, "mask")?;
        expect_shape(py, "mask", &mshape, &with(&[None]), &format!("{pre}, K)"))?;
        let k = mshape.last().copied().unwrap_or(0);
        let rp = float_array(rel_position, "rel_position")?;
        let kd2 = [Some(k), Some(d), Some(2)];
        expect_shape(
            py,
            "rel_position",
            &rp.shape,
            &with(&kd2),
            &format!("{pre}, K, D, 2) with K = {k}"),
        )?;
        let rv = float_array(rel_velocity, "rel_velocity")?;
        expect_shape(
            py,
            "rel_velocity",
            &rv.shape,
            &with(&kd2),
            &format!("{pre}, K, D, 2) with K = {k}"),
        )?;
        let nr = float_array(neighbor_radius, "neighbor_radius")?;
        expect_shape(
            py,
            "neighbor_radius",
            &nr.shape,
            &with(&[Some(k), Some(2)]),
            &format!("{pre}, K, 2)"),
        )?;
        let per_agent_vector = |value: Option<&Bound<'_, PyAny>>, name: &'static str| match value
            .filter(|p| !p.is_none())
        {
            Some(p) => {
                let a = float_array(p, name)?;
                // A position may be a box (sensed obstacles); a heading is a point.
                let boxed = name == "position" && a.shape.len() == lead.len() + 2;
                let tail: &[Option<usize>] = if boxed {
                    &[Some(d), Some(2)]
                } else {
                    &[Some(d)]
                };
                let expected = if name == "position" {
                    format!("{pre}, D) or {pre}, D, 2)")
                } else {
                    format!("{pre}, D)")
                };
                expect_shape(py, name, &a.shape, &with(tail), &expected)?;
                Ok::<_, PyErr>(Some(a.data))
            }
            None => Ok(None),
        };
        let position = per_agent_vector(position, "position")?;
        let heading = per_agent_vector(heading, "heading")?;
        let radius = per_agent(radius, "radius", b, n, batched)?;
        let max_speed = per_agent(max_speed, "max_speed", b, n, batched)?;
        Ok(Observed {
            buffers: ObservationBuffers {
                dims: Dims {
                    worlds: b,
                    agents: n,
                    slots: k,
                    dim: d,
                },
                velocity: v.data,
                pref_velocity: pv.data,
                rel_position: rp.data,
                rel_velocity: rv.data,
                neighbor_radius: nr.data,
                mask: m,
                position,
                heading,
                radius: radius.values,
                max_speed: max_speed.values,
            },
            batched,
            radius_ndim: radius.ndim,
            max_speed_ndim: max_speed.ndim,
        })
    }

    fn dims(&self) -> Dims {
        self.buffers.dims
    }

    /// The per-agent parameters' axes, for [`core_err`].
    fn per_agent(&self) -> [(&'static str, usize); 2] {
        [
            ("radius", self.radius_ndim),
            ("max_speed", self.max_speed_ndim),
        ]
    }

    /// `(B, N)` or `(N,)`, followed by `tail`.
    fn shape(&self, tail: &[usize]) -> Vec<usize> {
        let dims = self.dims();
        let lead = if self.batched {
            vec![dims.worlds, dims.agents]
        } else {
            vec![dims.agents]
        };
        lead.into_iter().chain(tail.iter().copied()).collect()
    }
}

/// The body of [`avoid`].
#[allow(clippy::too_many_arguments)]
fn avoid_impl<'py>(
    py: Python<'py>,
    method: &str,
    velocity: &Bound<'py, PyAny>,
    pref_velocity: &Bound<'py, PyAny>,
    rel_position: &Bound<'py, PyAny>,
    rel_velocity: &Bound<'py, PyAny>,
    neighbor_radius: &Bound<'py, PyAny>,
    mask: &Bound<'py, PyAny>,
    radius: &Bound<'py, PyAny>,
    max_speed: &Bound<'py, PyAny>,
    dt: &Bound<'py, PyAny>,
    position: Option<&Bound<'py, PyAny>>,
    obstacles: Option<&Bound<'py, PyAny>>,
    params: Option<&Bound<'py, PyDict>>,
    out: Option<&Bound<'py, PyAny>>,
    heading: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
    let o = Observed::read(
        py,
        velocity,
        pref_velocity,
        rel_position,
        rel_velocity,
        neighbor_radius,
        mask,
        position,
        heading,
        radius,
        max_speed,
    )?;
    let dt = scalar(dt, "dt")?;
    let solver = solver(py, method, o.dims().dim, &[("dt", Some(dt))], params)?;
    let obstacles = self::obstacles(py, obstacles)?;
    let shape = o.shape(&[o.dims().dim]);
    let mut inputs = vec![
        ("velocity", velocity),
        ("pref_velocity", pref_velocity),
        ("rel_position", rel_position),
        ("rel_velocity", rel_velocity),
        ("neighbor_radius", neighbor_radius),
        ("mask", mask),
        ("radius", radius),
        ("max_speed", max_speed),
    ];
    inputs.extend(position.map(|p| ("position", p)));
    inputs.extend(heading.map(|h| ("heading", h)));
    let out_array = out_array(py, out, &shape, &inputs)?;
    let obs = o.buffers.batch();
    let work = obs.dims.worlds * obs.dims.agents * obs.dims.slots.max(1);
    let mut decided = detach_watched(py, method, work, || {
        batch::avoid_observations(&solver, &obs, &obstacles)
    })?
    .map_err(|e| core_err(py, e, o.batched, o.per_agent()))?;
    let velocity = result(py, std::mem::take(&mut decided.velocity), &shape, out_array)?;
    Ok((velocity, info(py, decided, &o.shape(&[]))?))
}

/// Flatten IA's per-agent explanations into `(…, K, …)` arrays (NaN where a
/// slot holds no neighbour; empty intervals as `[inf, -inf]`).
fn explanation_arrays<'py, const D: usize>(
    py: Python<'py>,
    o: &Observed,
    rows: Vec<(crate::agent::Decision<D>, Explanation<D>, Vec<usize>)>,
) -> PyResult<Bound<'py, PyDict>> {
    let k = o.dims().slots;
    let total = rows.len();
    let nan = f64::NAN;
    // Sized by the caller's K: a MemoryError, not an abort, when too large.
    let slots = total.saturating_mul(k);
    let mut tau = try_vec("ia_explain tau", nan, slots.saturating_mul(2))?;
    let mut resolution = try_vec("ia_explain resolution", nan, slots.saturating_mul(2))?;
    let mut miss = try_vec("ia_explain miss", nan, slots.saturating_mul(D * 2))?;
    let mut region = try_vec("ia_explain region", nan, slots.saturating_mul(D * 2))?;
    let mut correction = try_vec("ia_explain correction", nan, slots.saturating_mul(D * 2))?;
    let mut threat = try_vec("ia_explain threat", false, slots)?;
    let mut held = try_vec("ia_explain held", false, slots)?;
    let mut skipped = try_vec("ia_explain skipped", false, slots)?;
    let mut priority = try_vec("ia_explain priority", -1i64, slots)?;
    let mut final_region = vec![nan; total * D * 2];
    let mut feasible_region = vec![nan; total * D * 2];
    let mut selected = vec![nan; total * D];
    let mut decisions = DecisionBatch::default();
    let put = |dst: &mut [f64], at: usize, x: iavoid_interval::Interval| {
        dst[2 * at] = x.inf();
        dst[2 * at + 1] = x.sup();
    };
    for (i, (dec, ex, slots)) in rows.into_iter().enumerate() {
        for (nb, &slot) in ex.neighbors.iter().zip(&slots) {
            let s = i * k + slot;
            put(&mut tau, s, nb.tau);
            put(&mut resolution, s, nb.resolution);
            for a in 0..D {
                put(&mut miss, s * D + a, nb.miss[a]);
                put(&mut region, s * D + a, nb.region[a]);
                put(&mut correction, s * D + a, nb.correction[a]);
            }
            threat[s] = nb.threat;
            held[s] = nb.held;
            skipped[s] = nb.skipped;
            priority[s] = nb.priority.map_or(-1, i64::from);
        }
        for a in 0..D {
            put(&mut final_region, i * D + a, ex.final_region[a]);
            put(&mut feasible_region, i * D + a, ex.feasible_region[a]);
            selected[i * D + a] = ex.selected[a];
        }
        decisions
            .velocity
            .extend_from_slice(dec.velocity.as_slice());
        decisions.threats.push(dec.threats);
        decisions.threats_skipped.push(dec.threats_skipped);
        decisions.region_empty.push(dec.region_empty);
    }
    let d = PyDict::new(py);
    d.set_item("tau", array(py, tau, &o.shape(&[k, 2]))?)?;
    d.set_item("miss", array(py, miss, &o.shape(&[k, D, 2]))?)?;
    d.set_item("resolution", array(py, resolution, &o.shape(&[k, 2]))?)?;
    d.set_item("region", array(py, region, &o.shape(&[k, D, 2]))?)?;
    d.set_item("correction", array(py, correction, &o.shape(&[k, D, 2]))?)?;
    d.set_item("threat", array(py, threat, &o.shape(&[k]))?)?;
    d.set_item("held", array(py, held, &o.shape(&[k]))?)?;
    d.set_item("skipped", array(py, skipped, &o.shape(&[k]))?)?;
    d.set_item("priority", array(py, priority, &o.shape(&[k]))?)?;
    d.set_item("final_region", array(py, final_region, &o.shape(&[D, 2]))?)?;
    d.set_item(
        "feasible_region",
        array(py, feasible_region, &o.shape(&[D, 2]))?,
    )?;
    d.set_item("selected", array(py, selected, &o.shape(&[D]))?)?;
    d.set_item(
        "velocity",
        array(py, decisions.velocity.clone(), &o.shape(&[D]))?,
    )?;
    for (key, value) in info(py, decisions, &o.shape(&[]))?.iter() {
        d.set_item(key, value)?;
    }
    Ok(d)
}

/// The body of [`ia_explain`].
#[allow(clippy::too_many_arguments)]
fn ia_explain_impl<'py>(
    py: Python<'py>,
    velocity: &Bound<'py, PyAny>,
    pref_velocity: &Bound<'py, PyAny>,
    rel_position: &Bound<'py, PyAny>,
    rel_velocity: &Bound<'py, PyAny>,
    neighbor_radius: &Bound<'py, PyAny>,
    mask: &Bound<'py, PyAny>,
    radius: &Bound<'py, PyAny>,
    max_speed: &Bound<'py, PyAny>,
    dt: &Bound<'py, PyAny>,
    params: Option<&Bound<'py, PyDict>>,
    heading: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let o = Observed::read(
        py,
        velocity,
        pref_velocity,
        rel_position,
        rel_velocity,
        neighbor_radius,
        mask,
        None,
        heading,
        radius,
        max_speed,
    )?;
    let dt = scalar(dt, "dt")?;
    let Solver::Ia(p) = solver(py, "ia", o.dims().dim, &[("dt", Some(dt))], params)? else {
        unreachable!("Method::Ia always configures Solver::Ia")
    };
    let obs = o.buffers.batch();
    if o.dims().dim == 2 {
        let rows = compute(py, "ia_explain", || {
            batch::explain_observations::<2>(&p, &obs)
        })?
        .map_err(|e| core_err(py, e, o.batched, o.per_agent()))?;
        explanation_arrays::<2>(py, &o, rows)
    } else {
        let rows = compute(py, "ia_explain", || {
            batch::explain_observations::<3>(&p, &obs)
        })?
        .map_err(|e| core_err(py, e, o.batched, o.per_agent()))?;
        explanation_arrays::<3>(py, &o, rows)
    }
}

// The entry points: any panic in a body (argument conversion included) is
// `InternalError`, not pyo3's `PanicException`.

/// `_native.neighbors(positions, neighbor_dist, max_neighbors, mask=None)`;
/// `mask` (the shape of `positions` without its last axis, bool): only the
/// agents it marks true are listed.
#[pyfunction]
#[pyo3(signature = (positions, neighbor_dist, max_neighbors, mask=None))]
pub fn neighbors<'py>(
    py: Python<'py>,
    positions: &Bound<'py, PyAny>,
    neighbor_dist: &Bound<'py, PyAny>,
    max_neighbors: &Bound<'py, PyAny>,
    mask: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    guard("neighbors", || {
        neighbors_impl(py, positions, neighbor_dist, max_neighbors, mask)
    })
}

/// `_native.avoid_world(method, positions, velocities, pref_velocities, radius,
/// max_speed, neighbor_dist, max_neighbors, dt, time_horizon, time_horizon_obst,
/// obstacles, params, with_info=True, out=None)` → `(v_new, info)`; `info` is
/// empty without `with_info` (callers that drop it skip building three
/// arrays); with `out`, `v_new` is written there and `out` itself returned.
#[pyfunction]
#[pyo3(signature = (method, positions, velocities, pref_velocities, radius, max_speed,
    neighbor_dist, max_neighbors, dt, time_horizon=None, time_horizon_obst=None,
    obstacles=None, params=None, with_info=true, out=None))]
#[allow(clippy::too_many_arguments)]
pub fn avoid_world<'py>(
    py: Python<'py>,
    method: &str,
    positions: &Bound<'py, PyAny>,
    velocities: &Bound<'py, PyAny>,
    pref_velocities: &Bound<'py, PyAny>,
    radius: &Bound<'py, PyAny>,
    max_speed: &Bound<'py, PyAny>,
    neighbor_dist: &Bound<'py, PyAny>,
    max_neighbors: &Bound<'py, PyAny>,
    dt: &Bound<'py, PyAny>,
    time_horizon: Option<&Bound<'py, PyAny>>,
    time_horizon_obst: Option<&Bound<'py, PyAny>>,
    obstacles: Option<&Bound<'py, PyAny>>,
    params: Option<&Bound<'py, PyDict>>,
    with_info: bool,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
    guard("avoid_world", || {
        avoid_world_impl(
            py,
            method,
            positions,
            velocities,
            pref_velocities,
            radius,
            max_speed,
            neighbor_dist,
            max_neighbors,
            dt,
            time_horizon,
            time_horizon_obst,
            obstacles,
            params,
            with_info,
            out,
        )
    })
}

/// `_native.avoid(method, velocity, pref_velocity, rel_position, rel_velocity,
/// neighbor_radius, mask, radius, max_speed, dt, position, obstacles, params,
/// out=None, heading=None)`; with `out`, `v_new` is written there and `out`
/// itself returned.
#[pyfunction]
#[pyo3(signature = (method, velocity, pref_velocity, rel_position, rel_velocity,
    neighbor_radius, mask, radius, max_speed, dt, position=None, obstacles=None, params=None,
    out=None, heading=None))]
#[allow(clippy::too_many_arguments)]
pub fn avoid<'py>(
    py: Python<'py>,
    method: &str,
    velocity: &Bound<'py, PyAny>,
    pref_velocity: &Bound<'py, PyAny>,
    rel_position: &Bound<'py, PyAny>,
    rel_velocity: &Bound<'py, PyAny>,
    neighbor_radius: &Bound<'py, PyAny>,
    mask: &Bound<'py, PyAny>,
    radius: &Bound<'py, PyAny>,
    max_speed: &Bound<'py, PyAny>,
    dt: &Bound<'py, PyAny>,
    position: Option<&Bound<'py, PyAny>>,
    obstacles: Option<&Bound<'py, PyAny>>,
    params: Option<&Bound<'py, PyDict>>,
    out: Option<&Bound<'py, PyAny>>,
    heading: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
    guard("avoid", || {
        avoid_impl(
            py,
            method,
            velocity,
            pref_velocity,
            rel_position,
            rel_velocity,
            neighbor_radius,
            mask,
            radius,
            max_speed,
            dt,
            position,
            obstacles,
            params,
            out,
            heading,
        )
    })
}

/// `_native.ia_explain(velocity, …, radius, max_speed, dt, params, heading)` → dict.
#[pyfunction]
#[pyo3(signature = (velocity, pref_velocity, rel_position, rel_velocity, neighbor_radius,
    mask, radius, max_speed, dt, params=None, heading=None))]
#[allow(clippy::too_many_arguments)]
pub fn ia_explain<'py>(
    py: Python<'py>,
    velocity: &Bound<'py, PyAny>,
    pref_velocity: &Bound<'py, PyAny>,
    rel_position: &Bound<'py, PyAny>,
    rel_velocity: &Bound<'py, PyAny>,
    neighbor_radius: &Bound<'py, PyAny>,
    mask: &Bound<'py, PyAny>,
    radius: &Bound<'py, PyAny>,
    max_speed: &Bound<'py, PyAny>,
    dt: &Bound<'py, PyAny>,
    params: Option<&Bound<'py, PyDict>>,
    heading: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    guard("ia_explain", || {
        ia_explain_impl(
            py,
            velocity,
            pref_velocity,
            rel_position,
            rel_velocity,
            neighbor_radius,
            mask,
            radius,
            max_speed,
            dt,
            params,
            heading,
        )
    })
}

/// Add the functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(neighbors, m)?)?;
    m.add_function(wrap_pyfunction!(avoid_world, m)?)?;
    m.add_function(wrap_pyfunction!(avoid, m)?)?;
    m.add_function(wrap_pyfunction!(ia_explain, m)?)?;
    Ok(())
}
