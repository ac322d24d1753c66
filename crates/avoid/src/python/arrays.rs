//! numpy in, Rust-owned buffers out: dtype and shape checks up front.
//!
//! Anything array-like is accepted if numpy sees it as numbers: float and
//! integer dtypes convert to `f64`; booleans, strings and objects are rejected
//! (strings would otherwise convert silently). Non-contiguous and read-only
//! arrays work: `ascontiguousarray` makes a C-ordered view or copy, which is
//! then copied once into a buffer the compute owns (so the GIL can be released
//! without reading memory another Python thread may write). The buffers come
//! from [`super::pool`], so the copy lands in memory already faulted in.
//! A contiguous float64 (or bool) input is copied exactly once; other dtypes
//! or layouts are first converted by numpy (a second copy). A C-contiguous,
//! aligned float64 ndarray, the common case, is read without calling numpy
//! at all (numpy's round trip is a large share of a small world's call).

use super::errors::{out_of_memory, to_py};
use super::pool::{Pooled, BOOLS, FLOATS};
use crate::error::InvalidArgument;
use numpy::{
    PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyFloat, PyInt, PyModule};

/// A float64 array copied out of Python.
pub struct FloatArray {
    /// Row-major values.
    pub data: Pooled<f64>,
    /// numpy shape.
    pub shape: Vec<usize>,
}

fn bad(py: Python<'_>, name: &str, reason: String) -> PyErr {
    to_py(py, &InvalidArgument::new(name, reason))
}

/// A pooled copy of `values`, or a `MemoryError` naming the argument.
fn copy<T: Copy + 'static>(
    pool: &'static super::pool::Pool<T>,
    values: &[T],
    name: &str,
) -> PyResult<Pooled<T>> {
    pool.try_copy_of(values)
        .ok_or_else(|| out_of_memory(name, values.len(), std::mem::size_of::<T>()))
}

/// The `numpy` module, imported once (an import per call goes through
/// Python's import machinery every time).
pub fn numpy_module(py: Python<'_>) -> PyResult<&Bound<'_, PyModule>> {
    static NUMPY: PyOnceLock<Py<PyModule>> = PyOnceLock::new();
    Ok(NUMPY
        .get_or_try_init(py, || py.import("numpy").map(Bound::unbind))?
        .bind(py))
}

fn as_ndarray<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyUntypedArray>> {
    let py = obj.py();
    let np = numpy_module(py)?;
    let arr = np
        .call_method1("asarray", (obj,))
        .map_err(|e| bad(py, name, format!("cannot be read as an array: {e}")))?;
    arr.cast_into::<PyUntypedArray>()
        .map_err(|_| bad(py, name, "cannot be read as an array".to_string()))
}

/// `obj` as float64 with its shape. Integers convert; other dtypes are errors.
pub fn float_array(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<FloatArray> {
    let py = obj.py();
    if let Ok(f) = obj.cast::<PyArrayDyn<f64>>() {
        // Already float64: copy straight out when contiguous and aligned
        // (`as_slice` checks both), else let numpy convert below.
        if f.is_c_contiguous() {
            let ro = f.readonly();
            if let Ok(values) = ro.as_slice() {
                return Ok(FloatArray {
                    data: copy(&FLOATS, values, name)?,
                    shape: f.shape().to_vec(),
                });
            }
        }
    }
    let arr = as_ndarray(obj, name)?;
    let dtype = arr.dtype();
    let kind = dtype.kind();
    if !matches!(kind, b'f' | b'i' | b'u') {
        return Err(bad(
            py,
            name,
            format!(
                "must hold numbers (float or int), got dtype {}",
                dtype.str()?
            ),
        ));
    }
    let np = numpy_module(py)?;
    // C order and aligned (a float64 view of a byte buffer at an odd offset
    // is contiguous but misaligned): numpy copies whatever is not.
    let f = np.call_method1("require", (&arr, "float64", ("C", "A")))?;
    let f = f
        .cast::<PyArrayDyn<f64>>()
        .map_err(|_| bad(py, name, "could not convert to float64".to_string()))?;
    let ro = f.readonly();
    let values = ro.as_slice().map_err(|e| {
        bad(
            py,
            name,
            format!("could not be read as a C-ordered array: {e}"),
        )
    })?;
    Ok(FloatArray {
        data: copy(&FLOATS, values, name)?,
        shape: arr.shape().to_vec(),
    })
}

/// `obj` as a bool array with its shape (bool dtype, or integers 0/1).
pub fn bool_array(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(Pooled<bool>, Vec<usize>)> {
    let py = obj.py();
    let arr = as_ndarray(obj, name)?;
    let dtype = arr.dtype();
    let kind = dtype.kind();
    if kind == b'b' {
        let np = numpy_module(py)?;
        let b = np.call_method1("ascontiguousarray", (&arr, "bool"))?;
        let b = b
            .cast::<PyArrayDyn<bool>>()
            .map_err(|_| bad(py, name, "could not convert to bool".to_string()))?;
        let ro = b.readonly();
        let values = ro.as_slice().map_err(|e| {
            bad(
                py,
                name,
                format!("could not be read as a C-ordered array: {e}"),
            )
        })?;
        return Ok((copy(&BOOLS, values, name)?, arr.shape().to_vec()));
    }
    if matches!(kind, b'i' | b'u') {
        let f = float_array(obj, name)?;
        if let Some(i) = f.data.iter().position(|&x| x != 0.0 && x != 1.0) {
            let e =
                InvalidArgument::new(name, format!("must be boolean (0 or 1), got {}", f.data[i]))
                    .at(crate::batch::unravel(i, &f.shape));
            return Err(to_py(py, &e));
        }
        let mut b = BOOLS
            .try_take(f.data.len())
            .ok_or_else(|| out_of_memory(name, f.data.len(), 1))?;
        b.extend(f.data.iter().map(|&x| x == 1.0));
        return Ok((b, f.shape));
    }
    Err(bad(
        py,
        name,
        format!("must be a boolean array, got dtype {}", dtype.str()?),
    ))
}

/// A plain Python `float` or `int` (not `bool`, not a numpy scalar) as `f64`,
/// without numpy's round trip; `None` for
/// anything else, and for an int too large for a float (numpy then reports it).
fn plain_number(obj: &Bound<'_, PyAny>) -> Option<f64> {
    let plain = obj.is_exact_instance_of::<PyFloat>() || obj.is_exact_instance_of::<PyInt>();
    plain.then(|| obj.extract::<f64>().ok()).flatten()
}

/// A real scalar (0-d) argument.
pub fn scalar(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    if let Some(x) = plain_number(obj) {
        return Ok(x);
    }
    let a = float_array(obj, name)?;
    if !a.shape.is_empty() {
        return Err(bad(
            obj.py(),
            name,
            format!("must be a scalar, got shape {:?}", a.shape),
        ));
    }
    Ok(a.data[0])
}

/// A non-negative integer count argument, at most `u32::MAX`; the error
/// prints the caller's value as Python does (an integer exactly).
pub fn count(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<usize> {
    let fail = || {
        let shown = obj
            .str()
            .map(|s| s.to_string())
            .unwrap_or_else(|_| "?".to_string());
        bad(
            obj.py(),
            name,
            format!("must be an integer in [0, {}], got {shown}", u32::MAX),
        )
    };
    // Integers (Python's, numpy's) exactly, however large; others as a float.
    let is_int = obj.is_instance_of::<PyInt>()
        || (obj.hasattr("__index__").unwrap_or(false) && !obj.is_instance_of::<PyFloat>());
    if is_int && !obj.is_instance_of::<pyo3::types::PyBool>() {
        if let Ok(i) = obj.extract::<i128>() {
            return u32::try_from(i).map(|k| k as usize).map_err(|_| fail());
        }
        if obj.call_method0("__index__").is_ok() {
            return Err(fail());
        }
    }
    let x = scalar(obj, name)?;
    if !(x >= 0.0 && x.fract() == 0.0 && x <= u32::MAX as f64) {
        return Err(fail());
    }
    Ok(x as usize)
}

/// A per-agent parameter expanded to `B·N` values, with the number of axes
/// the caller gave (0, 1 or 2), so errors can index the caller's array.
pub struct PerAgent {
    /// `B·N` values, row-major.
    pub values: Pooled<f64>,
    /// 0 for a scalar, 1 for `(N,)`, 2 for `(B, N)`.
    pub ndim: usize,
}

/// An index into an expanded `(B, N)` (or `(N,)`) per-agent array, as an
/// index into the caller's array of `ndim` axes: its last `ndim` entries
/// (`None` for a scalar).
pub fn caller_index(ndim: usize, index: Option<Vec<usize>>) -> Option<Vec<usize>> {
    let ix = index?;
    (ndim > 0).then(|| ix[ix.len().saturating_sub(ndim)..].to_vec())
}

/// A per-agent parameter: scalar, `(N,)` (shared by every world) or `(B, N)`,
/// expanded to `B·N` values. `batched` says whether the call has a B axis.
pub fn per_agent(
    obj: &Bound<'_, PyAny>,
    name: &str,
    worlds: usize,
    agents: usize,
    batched: bool,
) -> PyResult<PerAgent> {
    let total = worlds * agents;
    let fill = |x: f64| {
        FLOATS
            .try_filled(x, total)
            .ok_or_else(|| out_of_memory(name, total, 8))
    };
    if let Some(x) = plain_number(obj) {
        return Ok(PerAgent {
            values: fill(x)?,
            ndim: 0,
        });
    }
    let a = float_array(obj, name)?;
    let ndim = a.shape.len();
    let values = match a.shape.as_slice() {
        [] => fill(a.data[0])?,
        [n] if *n == agents => {
            let mut v = FLOATS
                .try_take(total)
                .ok_or_else(|| out_of_memory(name, total, 8))?;
            for _ in 0..worlds {
                v.extend_from_slice(&a.data);
            }
            v
        }
        [b, n] if batched && *b == worlds && *n == agents => a.data,
        shape => {
            let want = if batched {
                format!("a scalar, ({agents},) or ({worlds}, {agents})")
            } else {
                format!("a scalar or ({agents},)")
            };
            return Err(bad(
                obj.py(),
                name,
                format!("must be {want}, got shape {shape:?}"),
            ));
        }
    };
    Ok(PerAgent { values, ndim })
}

/// Check that `shape` is `want` (with `None` entries free), naming `name`.
pub fn expect_shape(
    py: Python<'_>,
    name: &str,
    shape: &[usize],
    want: &[Option<usize>],
    what: &str,
) -> PyResult<()> {
    let ok = shape.len() == want.len()
        && shape
            .iter()
            .zip(want)
            .all(|(s, w)| w.is_none_or(|w| *s == w));
    if ok {
        Ok(())
    } else {
        Err(bad(
            py,
            name,
            format!("must have shape {what}, got {shape:?}"),
        ))
    }
}
