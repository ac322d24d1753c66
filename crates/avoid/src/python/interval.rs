//! `iavoid.interval.Interval`: the rigorous interval type of `iavoid-interval`
//! for Python (operators with intervals and floats, IEEE 1788 functions).

use super::errors::{catch_panic, to_py};
use crate::error::InvalidArgument;
use iavoid_interval::Interval;
use pyo3::basic::CompareOp;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

/// A closed real interval `[lo, hi]` with outward-rounded arithmetic
/// (IEEE 1788 set-based: may be empty or unbounded, never NaN bounds).
#[pyclass(name = "Interval", module = "iavoid.interval", frozen, from_py_object)]
#[derive(Clone, Copy)]
pub struct PyInterval(pub Interval);

fn invalid(py: Python<'_>, name: &str, reason: String) -> PyErr {
    to_py(py, &InvalidArgument::new(name, reason))
}

/// The two doubles next to the exact value of a real number `x` (`lo == hi`
/// when it is one): Python's `float(x)` rounds an int, a numpy integer or
/// longdouble, a `Fraction` or a `Decimal` to nearest, and Python compares
/// each of those with a float exactly, which says on which side the exact
/// value lies. `None` when `x` is not a real number.
fn enclose(py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<Option<(f64, f64)>> {
    if let Ok(f) = x.cast::<pyo3::types::PyFloat>() {
        let v = f.value(); // floats (and numpy float64) are exact
        return Ok(Some((v, v)));
    }
    // numpy integers compare with floats in float64: compare their int.
    let x = if !x.is_instance_of::<pyo3::types::PyInt>() && x.hasattr("__index__")? {
        match x.call_method0("__index__") {
            Ok(i) => i,
            Err(_) => x.clone(),
        }
    } else {
        x.clone()
    };
    let f = match x.extract::<f64>() {
        Ok(f) => f,
        Err(e) if e.is_instance_of::<pyo3::exceptions::PyOverflowError>(py) => {
            // Beyond the largest double (an int or a Fraction).
            return Ok(Some(if x.gt(0)? {
                (f64::MAX, f64::INFINITY)
            } else {
                (f64::NEG_INFINITY, -f64::MAX)
            }));
        }
        Err(_) => return Ok(None),
    };
    if f.is_nan() {
        return Ok(Some((f, f)));
    }
    let fo = pyo3::types::PyFloat::new(py, f);
    let below = x.lt(&fo).ok();
    let above = x.gt(&fo).ok();
    Ok(Some(match (below, above) {
        (Some(false), Some(false)) => (f, f),
        (Some(true), _) => (f.next_down(), f),
        (_, Some(true)) => (f, f.next_up()),
        // No exact comparison: float(x) is taken as faithful.
        _ => (f.next_down(), f.next_up()),
    }))
}

/// Whether the exact value enclosed by `(a, b)` ([`enclose`]) lies in `x`:
/// `a` itself when exact, else (strictly between adjacent doubles) when `x`
/// holds both `a` and `b`.
fn member(x: Interval, (a, b): (f64, f64)) -> bool {
    if a == b {
        x.contains(a)
    } else {
        !x.is_empty() && x.inf() <= a && b <= x.sup()
    }
}

/// An arithmetic operand as an interval: an `Interval`, or a real number
/// enclosed exactly (`None`: not a number, so the operator returns
/// `NotImplemented`). NaN and ±inf are not real numbers.
fn operand(py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<Option<Interval>> {
    if let Ok(i) = x.extract::<PyInterval>() {
        return Ok(Some(i.0));
    }
    if x.is_instance_of::<pyo3::types::PyString>() {
        return Ok(None);
    }
    let Some((lo, hi)) = enclose(py, x)? else {
        return Ok(None);
    };
    if lo.is_nan() || (lo == hi && !lo.is_finite()) {
        return Err(invalid(
            py,
            "other",
            format!("must be a finite number, got {lo}"),
        ));
    }
    Ok(Interval::new(lo, hi))
}

/// A constructor bound: any real number (int, float, numpy scalar) but not a
/// bool or a string — a `ValueError` naming the bound, like every other bad
/// argument, rather than Python's conversion `TypeError` — as the doubles
/// enclosing its exact value ([`enclose`]).
fn real(py: Python<'_>, name: &str, x: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
    let not_real = || {
        let shown = x
            .repr()
            .map(|r| r.to_string())
            .unwrap_or_else(|_| "?".into());
        invalid(py, name, format!("must be a real number, got {shown}"))
    };
    if x.is_instance_of::<pyo3::types::PyBool>() || x.is_instance_of::<pyo3::types::PyString>() {
        return Err(not_real());
    }
    enclose(py, x)?.ok_or_else(not_real)
}

/// A named method's interval argument: an `Interval`, else a `ValueError`
/// naming it (a float is not silently taken for a point here).
fn interval_arg(py: Python<'_>, name: &str, x: &Bound<'_, PyAny>) -> PyResult<Interval> {
    x.extract::<PyInterval>().map(|i| i.0).map_err(|_| {
        let shown = x
            .repr()
            .map(|r| r.to_string())
            .unwrap_or_else(|_| "?".into());
        invalid(py, name, format!("must be an Interval, got {shown}"))
    })
}

/// `min`/`max`'s argument: an interval or a finite real number.
fn operand_arg(py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<Interval> {
    if x.is_instance_of::<pyo3::types::PyBool>() || x.is_instance_of::<pyo3::types::PyString>() {
        real(py, "other", x)?; // the "must be a real number" error
    }
    operand(py, x)?.ok_or_else(|| {
        let shown = x
            .repr()
            .map(|r| r.to_string())
            .unwrap_or_else(|_| "?".into());
        invalid(py, "other", format!("must be a real number, got {shown}"))
    })
}

/// `repr` of a bound that `eval` reads back (`float('inf')` for infinities).
fn bound_repr(py: Python<'_>, x: f64) -> PyResult<String> {
    if x.is_infinite() {
        return Ok(if x > 0.0 {
            "float('inf')".to_string()
        } else {
            "float('-inf')".to_string()
        });
    }
    // Python's repr(float): the shortest string that round-trips.
    Ok(pyo3::types::PyFloat::new(py, x).repr()?.to_string())
}

#[pymethods]
impl PyInterval {
    /// `Interval(lo, hi)`, or the point `Interval(x)`.
    ///
    /// Raises `iavoid.InvalidArgumentError` (a `ValueError`) for NaN bounds,
    /// `lo > hi`, or a side that contains no real number (`lo = +inf` or
    /// `hi = -inf`).
    #[new]
    #[pyo3(signature = (lo, hi = None))]
    fn py_new(
        py: Python<'_>,
        lo: &Bound<'_, PyAny>,
        hi: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        // no-panic: conversions, comparisons and a checked constructor only.
        // Each bound's exact value is enclosed: lo rounded down, hi up.
        let (lo, lo_up) = real(py, "lo", lo)?;
        let hi = match hi.filter(|h| !h.is_none()) {
            Some(h) => real(py, "hi", h)?.1,
            None => lo_up,
        };
        if lo.is_nan() {
            return Err(invalid(py, "lo", "must not be NaN".into()));
        }
        if hi.is_nan() {
            return Err(invalid(py, "hi", "must not be NaN".into()));
        }
        if lo > hi {
            return Err(invalid(
                py,
                "lo",
                format!("must be <= hi, got [{lo}, {hi}]"),
            ));
        }
        if lo == f64::INFINITY {
            return Err(invalid(
                py,
                "lo",
                "must be < inf (no real number is >= inf)".into(),
            ));
        }
        if hi == f64::NEG_INFINITY {
            return Err(invalid(
                py,
                "hi",
                "must be > -inf (no real number is <= -inf)".into(),
            ));
        }
        Interval::new(lo, hi)
            .map(PyInterval)
            .ok_or_else(|| invalid(py, "lo", format!("[{lo}, {hi}] is not an interval")))
    }

    /// The empty set.
    #[staticmethod]
    fn empty() -> PyResult<Self> {
        catch_panic("Interval.empty", || PyInterval(Interval::EMPTY))
    }

    /// The whole real line.
    #[staticmethod]
    fn entire() -> PyResult<Self> {
        catch_panic("Interval.entire", || PyInterval(Interval::ENTIRE))
    }

    /// Lower bound (`+inf` for the empty set).
    #[getter]
    fn inf(&self) -> PyResult<f64> {
        catch_panic("Interval.inf", || self.0.inf())
    }

    /// Upper bound (`-inf` for the empty set).
    #[getter]
    fn sup(&self) -> PyResult<f64> {
        catch_panic("Interval.sup", || self.0.sup())
    }

    /// Midpoint, rounded to nearest; finite for nonempty intervals, NaN if empty.
    #[getter]
    fn mid(&self) -> PyResult<f64> {
        catch_panic("Interval.mid", || self.0.mid())
    }

    /// Radius (rounded up) about `mid`; NaN if empty.
    #[getter]
    fn rad(&self) -> PyResult<f64> {
        catch_panic("Interval.rad", || self.0.rad())
    }

    /// Width `sup - inf` rounded up; NaN if empty.
    #[getter]
    fn wid(&self) -> PyResult<f64> {
        catch_panic("Interval.wid", || self.0.wid())
    }

    /// Magnitude `max |x|`; NaN if empty.
    #[getter]
    fn mag(&self) -> PyResult<f64> {
        catch_panic("Interval.mag", || self.0.mag())
    }

    /// Mignitude `min |x|`; NaN if empty.
    #[getter]
    fn mig(&self) -> PyResult<f64> {
        catch_panic("Interval.mig", || self.0.mig())
    }

    /// Whether this is the empty set.
    fn is_empty(&self) -> PyResult<bool> {
        catch_panic("Interval.is_empty", || self.0.is_empty())
    }

    /// Whether this is the whole real line.
    fn is_entire(&self) -> PyResult<bool> {
        catch_panic("Interval.is_entire", || self.0.is_entire())
    }

    /// Whether the real number `x` is a member (False for NaN and ±inf).
    fn contains(&self, py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<bool> {
        let x = real(py, "x", x)?;
        catch_panic("Interval.contains", || member(self.0, x))
    }

    /// `self ⊆ other`.
    fn subset(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<bool> {
        let other = interval_arg(py, "other", other)?;
        catch_panic("Interval.subset", || self.0.subset(other))
    }

    /// Whether `self` lies in the interior of `other`.
    fn interior(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<bool> {
        let other = interval_arg(py, "other", other)?;
        catch_panic("Interval.interior", || self.0.interior(other))
    }

    /// Whether the two sets have no common member.
    fn disjoint(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<bool> {
        let other = interval_arg(py, "other", other)?;
        catch_panic("Interval.disjoint", || self.0.disjoint(other))
    }

    /// The smallest interval containing both.
    fn hull(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Self> {
        let other = interval_arg(py, "other", other)?;
        catch_panic("Interval.hull", || PyInterval(self.0.hull(other)))
    }

    /// The intersection (possibly empty).
    fn intersection(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Self> {
        let other = interval_arg(py, "other", other)?;
        catch_panic("Interval.intersection", || {
            PyInterval(self.0.intersection(other))
        })
    }

    /// `{x² : x ∈ self}`.
    fn sqr(&self) -> PyResult<Self> {
        catch_panic("Interval.sqr", || PyInterval(self.0.sqr()))
    }

    /// `{√x : x ∈ self, x ≥ 0}`.
    fn sqrt(&self) -> PyResult<Self> {
        catch_panic("Interval.sqrt", || PyInterval(self.0.sqrt()))
    }

    /// `{eˣ : x ∈ self}`.
    fn exp(&self) -> PyResult<Self> {
        catch_panic("Interval.exp", || PyInterval(self.0.exp()))
    }

    /// `{ln x : x ∈ self, x > 0}`.
    fn log(&self) -> PyResult<Self> {
        catch_panic("Interval.log", || PyInterval(self.0.ln()))
    }

    /// `{sin x : x ∈ self}`.
    fn sin(&self) -> PyResult<Self> {
        catch_panic("Interval.sin", || PyInterval(self.0.sin()))
    }

    /// `{cos x : x ∈ self}`.
    fn cos(&self) -> PyResult<Self> {
        catch_panic("Interval.cos", || PyInterval(self.0.cos()))
    }

    /// `{tan x : x ∈ self}` (the whole line if it contains a pole).
    fn tan(&self) -> PyResult<Self> {
        catch_panic("Interval.tan", || PyInterval(self.0.tan()))
    }

    /// `{asin x : x ∈ self ∩ [-1, 1]}`.
    fn asin(&self) -> PyResult<Self> {
        catch_panic("Interval.asin", || PyInterval(self.0.asin()))
    }

    /// `{acos x : x ∈ self ∩ [-1, 1]}`.
    fn acos(&self) -> PyResult<Self> {
        catch_panic("Interval.acos", || PyInterval(self.0.acos()))
    }

    /// `{atan x : x ∈ self}`.
    fn atan(&self) -> PyResult<Self> {
        catch_panic("Interval.atan", || PyInterval(self.0.atan()))
    }

    /// `{|x| : x ∈ self}`.
    fn abs(&self) -> PyResult<Self> {
        catch_panic("Interval.abs", || PyInterval(self.0.abs()))
    }

    /// `{min(x, y) : x ∈ self, y ∈ other}`.
    fn min(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Self> {
        let other = operand_arg(py, other)?;
        catch_panic("Interval.min", || PyInterval(self.0.min(other)))
    }

    /// `{max(x, y) : x ∈ self, y ∈ other}`.
    fn max(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Self> {
        let other = operand_arg(py, other)?;
        catch_panic("Interval.max", || PyInterval(self.0.max(other)))
    }

    fn __add__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let Some(other) = operand(py, other)? else {
            return Ok(py.NotImplemented());
        };
        let r = catch_panic("Interval.__add__", || PyInterval(self.0 + other))?;
        Ok(Bound::new(py, r)?.into_any().unbind())
    }

    fn __radd__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let Some(other) = operand(py, other)? else {
            return Ok(py.NotImplemented());
        };
        let r = catch_panic("Interval.__radd__", || PyInterval(other + self.0))?;
        Ok(Bound::new(py, r)?.into_any().unbind())
    }

    fn __sub__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let Some(other) = operand(py, other)? else {
            return Ok(py.NotImplemented());
        };
        let r = catch_panic("Interval.__sub__", || PyInterval(self.0 - other))?;
        Ok(Bound::new(py, r)?.into_any().unbind())
    }

    fn __rsub__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let Some(other) = operand(py, other)? else {
            return Ok(py.NotImplemented());
        };
        let r = catch_panic("Interval.__rsub__", || PyInterval(other - self.0))?;
        Ok(Bound::new(py, r)?.into_any().unbind())
    }

    fn __mul__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let Some(other) = operand(py, other)? else {
            return Ok(py.NotImplemented());
        };
        let r = catch_panic("Interval.__mul__", || PyInterval(self.0 * other))?;
        Ok(Bound::new(py, r)?.into_any().unbind())
    }

    fn __rmul__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let Some(other) = operand(py, other)? else {
            return Ok(py.NotImplemented());
        };
        let r = catch_panic("Interval.__rmul__", || PyInterval(other * self.0))?;
        Ok(Bound::new(py, r)?.into_any().unbind())
    }

    fn __truediv__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let Some(other) = operand(py, other)? else {
            return Ok(py.NotImplemented());
        };
        let r = catch_panic("Interval.__truediv__", || PyInterval(self.0 / other))?;
        Ok(Bound::new(py, r)?.into_any().unbind())
    }

    fn __rtruediv__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let Some(other) = operand(py, other)? else {
            return Ok(py.NotImplemented());
        };
        let r = catch_panic("Interval.__rtruediv__", || PyInterval(other / self.0))?;
        Ok(Bound::new(py, r)?.into_any().unbind())
    }

    fn __neg__(&self) -> PyResult<Self> {
        catch_panic("Interval.__neg__", || PyInterval(-self.0))
    }

    fn __pos__(&self) -> Self {
        // no-panic: a copy.
        *self
    }

    fn __abs__(&self) -> PyResult<Self> {
        catch_panic("Interval.__abs__", || PyInterval(self.0.abs()))
    }

    fn __contains__(&self, py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<bool> {
        // Like `contains`, but a non-number is simply not a member.
        let Some(x) = enclose(py, x)? else {
            return Ok(false);
        };
        catch_panic("Interval.__contains__", || member(self.0, x))
    }

    fn __richcmp__(&self, py: Python<'_>, other: &Bound<'_, PyAny>, op: CompareOp) -> Py<PyAny> {
        // no-panic: bound comparisons; conversion failures map to NotImplemented.
        let Ok(other) = other.extract::<PyInterval>() else {
            return py.NotImplemented();
        };
        match op {
            CompareOp::Eq => (self.0 == other.0).into_pyobject(py).map_or_else(
                |_| py.NotImplemented(),
                |b| b.to_owned().into_any().unbind(),
            ),
            CompareOp::Ne => (self.0 != other.0).into_pyobject(py).map_or_else(
                |_| py.NotImplemented(),
                |b| b.to_owned().into_any().unbind(),
            ),
            _ => py.NotImplemented(),
        }
    }

    fn __hash__(&self) -> u64 {
        // no-panic: hashing two u64s.
        let mut h = DefaultHasher::new();
        // Bounds are stored with +0.0 for zero, so equal intervals hash equal.
        (self.0.inf().to_bits(), self.0.sup().to_bits()).hash(&mut h);
        h.finish()
    }

    /// `Interval(lo, hi)` that `eval` reads back exactly.
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        // no-panic: formatting; Python errors propagate as PyErr.
        if self.0.is_empty() {
            return Ok("Interval.empty()".to_string());
        }
        Ok(format!(
            "Interval({}, {})",
            bound_repr(py, self.0.inf())?,
            bound_repr(py, self.0.sup())?
        ))
    }

    /// `[lo, hi]` (IEEE 1788 notation; `[empty]` for the empty set).
    fn __str__(&self) -> String {
        // no-panic: formatting two floats.
        self.0.to_string()
    }

    /// Pickle support: `Interval(lo, hi)`, or `Interval.empty()`.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        // no-panic: builds a tuple; Python errors propagate as PyErr.
        let cls = py.get_type::<PyInterval>();
        if self.0.is_empty() {
            return Ok((cls.getattr("empty")?, PyTuple::empty(py)));
        }
        let args = PyTuple::new(py, [self.0.inf(), self.0.sup()])?;
        Ok((cls.into_any(), args))
    }
}

/// `atan2(y, x)` over the box `y × x` (values in `(-π, π]`).
#[pyfunction]
fn interval_atan2(
    py: Python<'_>,
    y: &Bound<'_, PyAny>,
    x: &Bound<'_, PyAny>,
) -> PyResult<PyInterval> {
    let (y, x) = (interval_arg(py, "y", y)?, interval_arg(py, "x", x)?);
    catch_panic("atan2", || PyInterval(iavoid_interval::atan2(y, x)))
}

/// Register the class and functions on `iavoid._native`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyInterval>()?;
    m.add_function(wrap_pyfunction!(interval_atan2, m)?)?;
    Ok(())
}
