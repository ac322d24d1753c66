//! The one Rust → Python error mapping.
//!
//! * [`InvalidArgument`] → `iavoid.InvalidArgumentError` (a `ValueError`
//!   subclass) with `.argument` (the argument's name) and `.index` (the first
//!   bad element, or `None`).
//! * A panic caught at the boundary → `iavoid.InternalError` (a
//!   `RuntimeError` subclass), never an abort.
//! * A buffer sized by the input that cannot be allocated → `MemoryError`
//!   naming what it was for ([`out_of_memory`]), never an abort.

use crate::error::InvalidArgument;
use pyo3::create_exception;
use pyo3::exceptions::{PyMemoryError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

create_exception!(
    iavoid,
    InvalidArgumentError,
    PyValueError,
    "An argument failed validation; `.argument` names it, `.index` is the first bad element."
);
create_exception!(
    iavoid,
    InternalError,
    PyRuntimeError,
    "A bug inside iavoid (a caught panic); please report it with the message."
);

/// Add the exception types to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add(
        "InvalidArgumentError",
        py.get_type::<InvalidArgumentError>(),
    )?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    Ok(())
}

/// Convert a validation error to the Python exception, with attributes set.
pub fn to_py(py: Python<'_>, e: &InvalidArgument) -> PyErr {
    let err = InvalidArgumentError::new_err(e.to_string());
    let value = err.value(py);
    // Attribute setting on a fresh exception instance cannot fail in practice;
    // if it does, the message still names the argument.
    let _ = value.setattr("argument", e.name.as_str());
    let _ = value.setattr("index", e.index.clone());
    err
}

/// A buffer sized by the caller's input that cannot be allocated: a
/// `MemoryError` naming what it was for (never an abort).
pub fn out_of_memory(what: &str, elements: usize, size: usize) -> PyErr {
    let bytes = (elements as u128) * (size as u128);
    PyMemoryError::new_err(format!(
        "{what}: cannot allocate {elements} elements ({bytes} bytes)"
    ))
}

/// `Vec::with_capacity(len)`, or a `MemoryError` naming `what` when it
/// cannot be allocated.
pub fn try_capacity<T>(what: &str, len: usize) -> PyResult<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len)
        .map_err(|_| out_of_memory(what, len, std::mem::size_of::<T>()))?;
    Ok(v)
}

/// `vec![value; len]`, or a `MemoryError` naming `what` when it cannot be
/// allocated.
pub fn try_vec<T: Clone>(what: &str, value: T, len: usize) -> PyResult<Vec<T>> {
    let mut v = try_capacity(what, len)?;
    v.resize(len, value);
    Ok(v)
}

/// Run `f`, turning a panic into `InternalError` with its message
/// ([`crate::error::catch_panic`], tested there).
pub fn catch_panic<T>(
    context: &str,
    f: impl FnOnce() -> T + std::panic::UnwindSafe,
) -> PyResult<T> {
    crate::error::catch_panic(context, f).map_err(InternalError::new_err)
}

/// Calls estimated at this many units of work or more (agents × neighbour
/// slots, array elements; milliseconds at least) can be stopped by Ctrl-C
/// ([`detach_watched`]); shorter ones are not worth a thread.
pub const WATCHED_WORK: usize = 1 << 16;

/// Run `f` without the GIL, a panic becoming `InternalError`; when `work`
/// is at least [`WATCHED_WORK`], on a helper thread while this one asks
/// for pending signals every 20 ms (taking the GIL briefly): when a handler
/// raises (Ctrl-C: `KeyboardInterrupt`), the call's stop flag is set
/// ([`crate::interrupt`]), its loops skip their remaining chunks, and that
/// exception is returned instead of the (incomplete) result. Signals are
/// only delivered on Python's main thread, so elsewhere this only costs the
/// thread. If no thread can be started, `f` runs here, unwatched.
pub fn detach_watched<T: Send>(
    py: Python<'_>,
    context: &str,
    work: usize,
    f: impl FnOnce() -> T + Send + std::panic::UnwindSafe,
) -> PyResult<T> {
    if work < WATCHED_WORK {
        return py.detach(|| catch_panic(context, f));
    }
    let stop = crate::interrupt::Stop::new();
    let job = std::sync::Mutex::new(Some(f));
    let take = || job.lock().unwrap_or_else(|p| p.into_inner()).take();
    let (result, pending) = py.detach(|| {
        let (done, finished) = std::sync::mpsc::channel::<()>();
        std::thread::scope(|s| {
            let worker = std::thread::Builder::new()
                .name("iavoid-call".into())
                .stack_size(8 << 20)
                .spawn_scoped(s, || {
                    let _done = done; // dropped when the work ends, however it ends
                    let f = take();
                    stop.enter(|| catch_panic(context, move || f.map(|f| f())))
                });
            let Ok(worker) = worker else {
                let r = catch_panic(context, move || take().map(|f| f()));
                return (r, None);
            };
            let mut pending: Option<PyErr> = None;
            while let Err(std::sync::mpsc::RecvTimeoutError::Timeout) =
                finished.recv_timeout(std::time::Duration::from_millis(20))
            {
                if pending.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        stop.stop();
                        pending = Some(e);
                    }
                }
            }
            let r = worker.join().unwrap_or_else(|_| {
                Err(InternalError::new_err(format!(
                    "{context}: the call's thread failed"
                )))
            });
            (r, pending)
        })
    });
    if let Some(e) = pending {
        return Err(e);
    }
    result?.ok_or_else(|| InternalError::new_err(format!("{context}: the call did not run")))
}

/// The body of a Python entry point, with the GIL held: a panic anywhere in
/// it (argument conversion included) becomes `InternalError`, never pyo3's
/// `PanicException` (a `BaseException`).
pub fn guard<T>(context: &str, f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_panic(context, std::panic::AssertUnwindSafe(f))?
}
