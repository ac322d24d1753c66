//! Interval arrays: numpy arrays whose trailing axis of 2 holds `[lo, hi]`,
//! with every operation of `iavoid-interval` applied element by element
//! (numpy broadcasting, one native call per array, the GIL released).
//!
//! Each element is computed by the very function the scalar `Interval` calls,
//! so an array result is the scalar result bit for bit. The empty set is the
//! pair `[+inf, -inf]` (what `Interval.empty()` reports as `inf, sup`); any
//! other pair with NaN, `lo > hi`, `lo = +inf` or `hi = -inf` is rejected.

use super::arrays::float_array;
use super::errors::{detach_watched, to_py, try_capacity, try_vec};
use super::interval::PyInterval;
use super::pool::{Pooled, FLOATS};
use super::solvers::{out_array, result};
use crate::error::InvalidArgument;
use iavoid_interval::Interval;
use pyo3::prelude::*;
use pyo3::types::{PyFloat, PyInt};
use rayon::prelude::*;

/// An operand: `[lo, hi]` pairs row-major, and its shape without the pair axis.
struct Operand {
    bounds: Pooled<f64>,
    shape: Vec<usize>,
}

fn bad(name: &str, reason: impl Into<String>) -> InvalidArgument {
    InvalidArgument::new(name, reason)
}

/// `obj` as an interval array: an array-like of shape `(..., 2)`, an
/// `Interval`, or a real number (a point).
fn operand(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Operand> {
    if let Ok(i) = obj.extract::<PyInterval>() {
        return Ok(Operand {
            bounds: FLOATS.copy_of(&[i.0.inf(), i.0.sup()]),
            shape: vec![],
        });
    }
    if obj.is_exact_instance_of::<PyFloat>() || obj.is_exact_instance_of::<PyInt>() {
        let x: f64 = obj.extract()?;
        if !x.is_finite() {
            return Err(to_py(
                obj.py(),
                &bad(name, format!("must be a finite number, got {x}")),
            ));
        }
        return Ok(Operand {
            bounds: FLOATS.copy_of(&[x, x]),
            shape: vec![],
        });
    }
    let a = float_array(obj, name)?;
    match a.shape.split_last() {
        Some((&2, lead)) => Ok(Operand {
            shape: lead.to_vec(),
            bounds: a.data,
        }),
        _ => Err(to_py(
            obj.py(),
            &bad(
                name,
                format!(
                    "must be an interval array of shape (..., 2), got shape {:?}",
                    a.shape
                ),
            ),
        )),
    }
}

/// The first pair of the operand that is not an interval, as an error naming
/// it (an index into the caller's array, pair axis excluded).
fn check(op: &Operand, name: &str) -> Result<(), InvalidArgument> {
    for (i, c) in op.bounds.chunks_exact(2).enumerate() {
        let (lo, hi) = (c[0], c[1]);
        if Interval::new(lo, hi).is_some() || (lo == f64::INFINITY && hi == f64::NEG_INFINITY) {
            continue;
        }
        let reason = if lo.is_nan() || hi.is_nan() {
            format!("NaN bound in [{lo}, {hi}]")
        } else {
            format!(
                "[{lo}, {hi}] is not an interval (lo <= hi, lo < inf, hi > -inf; \
                 the empty set is [inf, -inf])"
            )
        };
        return Err(bad(name, reason).at(crate::batch::unravel(i, &op.shape)));
    }
    Ok(())
}

/// Element `i` of a checked operand (the only pair `new` refuses is the empty set).
#[inline]
fn at(bounds: &[f64], i: usize) -> Interval {
    Interval::new(bounds[2 * i], bounds[2 * i + 1]).unwrap_or(Interval::EMPTY)
}

/// Results per thread task: large arrays are split over the rayon pool (each
/// element is independent, so the split cannot change a bit).
const GRAIN: usize = 8192;

/// `out[k] = f(k)` for every element, in parallel for large arrays.
fn fill<T: Copy + Send>(out: &mut [T], per: usize, f: impl Fn(usize, &mut [T]) + Sync) {
    if out.len() > per * GRAIN {
        // Chunks are skipped once the call is abandoned (crate::interrupt).
        let stop = crate::interrupt::Stop::current();
        out.par_chunks_mut(per * GRAIN)
            .enumerate()
            .for_each(|(c, chunk)| {
                if stop.is_set() {
                    return;
                }
                for (j, slot) in chunk.chunks_exact_mut(per).enumerate() {
                    f(c * GRAIN + j, slot);
                }
            });
    } else {
        for (k, slot) in out.chunks_exact_mut(per).enumerate() {
            f(k, slot);
        }
    }
}

fn put(slot: &mut [f64], x: Interval) {
    slot[0] = x.inf();
    slot[1] = x.sup();
}

/// numpy's broadcast of two shapes, with each operand's element strides
/// (0 along the axes it is broadcast over).
struct Broadcast {
    shape: Vec<usize>,
    strides: [Vec<usize>; 2],
}

impl Broadcast {
    fn new(a: &[usize], b: &[usize]) -> Option<Broadcast> {
        let nd = a.len().max(b.len());
        let dim = |s: &[usize], i: usize| -> usize {
            // Axis i of the result (right-aligned), 1 where `s` has none.
            (i + s.len()).checked_sub(nd).map_or(1, |j| s[j])
        };
        let mut shape = Vec::with_capacity(nd);
        for i in 0..nd {
            let (x, y) = (dim(a, i), dim(b, i));
            shape.push(match (x, y) {
                _ if x == y => x,
                (1, _) => y,
                (_, 1) => x,
                _ => return None,
            });
        }
        let strides = |s: &[usize]| -> Vec<usize> {
            let mut out = vec![0; nd];
            let mut step = 1;
            for i in (0..nd).rev() {
                let n = dim(s, i);
                out[i] = if n == 1 { 0 } else { step };
                step *= n;
            }
            out
        };
        Some(Broadcast {
            strides: [strides(a), strides(b)],
            shape,
        })
    }

    fn len(&self) -> usize {
        self.shape.iter().product()
    }

    /// `f(i, j)` for each element of the result in row-major order, with
    /// `i`, `j` the elements of the two operands it is computed from.
    fn for_each(&self, mut f: impl FnMut(usize, usize)) {
        if self.len() == 0 {
            return;
        }
        let Some((&inner, outer)) = self.shape.split_last() else {
            f(0, 0);
            return;
        };
        let [sa, sb] = &self.strides;
        let (ia, ib) = (sa[outer.len()], sb[outer.len()]);
        let mut index = vec![0usize; outer.len()];
        let (mut base_a, mut base_b) = (0usize, 0usize);
        loop {
            for j in 0..inner {
                f(base_a + j * ia, base_b + j * ib);
            }
            // Odometer over the outer axes.
            let mut axis = outer.len();
            loop {
                if axis == 0 {
                    return;
                }
                axis -= 1;
                index[axis] += 1;
                base_a += sa[axis];
                base_b += sb[axis];
                if index[axis] < outer[axis] {
                    break;
                }
                base_a -= sa[axis] * outer[axis];
                base_b -= sb[axis] * outer[axis];
                index[axis] = 0;
            }
        }
    }
}

fn unary_fn(op: &str) -> Option<fn(Interval) -> Interval> {
    Some(match op {
        "neg" => |x: Interval| -x,
        "abs" => Interval::abs,
        "sqr" => Interval::sqr,
        "sqrt" => Interval::sqrt,
        "exp" => Interval::exp,
        "log" => Interval::ln,
        "sin" => Interval::sin,
        "cos" => Interval::cos,
        "tan" => Interval::tan,
        "asin" => Interval::asin,
        "acos" => Interval::acos,
        "atan" => Interval::atan,
        _ => return None,
    })
}

fn real_fn(op: &str) -> Option<fn(Interval) -> f64> {
    Some(match op {
        "mid" => Interval::mid,
        "rad" => Interval::rad,
        "width" => Interval::wid,
        "mag" => Interval::mag,
        "mig" => Interval::mig,
        _ => return None,
    })
}

fn binary_fn(op: &str) -> Option<fn(Interval, Interval) -> Interval> {
    Some(match op {
        "add" => |x: Interval, y: Interval| x + y,
        "sub" => |x: Interval, y: Interval| x - y,
        "mul" => |x: Interval, y: Interval| x * y,
        "div" => |x: Interval, y: Interval| x / y,
        "atan2" => iavoid_interval::atan2,
        "hull" => Interval::hull,
        "intersection" => Interval::intersection,
        "min" => Interval::min,
        "max" => Interval::max,
        _ => return None,
    })
}

fn push(out: &mut Vec<f64>, x: Interval) {
    out.extend([x.inf(), x.sup()]);
}

/// `[‖a‖]` or `[a · b]` over the last axis of `values` (length `d > 0`).
fn reduce(values: &[Interval], b: Option<&[Interval]>, d: usize, out: &mut Vec<f64>) {
    match b {
        // The crate's own order: the first term, then the others added in turn.
        None => {
            for v in values.chunks_exact(d) {
                let s = v[1..].iter().fold(v[0].sqr(), |acc, x| acc + x.sqr());
                push(out, s.sqrt());
            }
        }
        Some(b) => {
            for (u, v) in values.chunks_exact(d).zip(b.chunks_exact(d)) {
                let first = u[0] * v[0];
                let s = u[1..]
                    .iter()
                    .zip(&v[1..])
                    .fold(first, |acc, (x, y)| acc + *x * *y);
                push(out, s);
            }
        }
    }
}

fn unknown(py: Python<'_>, op: &str) -> PyErr {
    to_py(py, &bad("op", format!("unknown operation {op:?}")))
}

/// `_native.interval_unary(op, a, out=None)`: an elementwise function of an
/// interval array (`neg abs sqr sqrt exp log sin cos tan asin acos atan`,
/// shape `(..., 2)`) or a real-valued one (`mid rad width mag mig`, shape `(...)`).
#[pyfunction]
#[pyo3(signature = (op, a, out=None))]
pub fn interval_unary<'py>(
    py: Python<'py>,
    op: &str,
    a: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let interval_op = unary_fn(op);
    let real_op = real_fn(op);
    if interval_op.is_none() && real_op.is_none() {
        return Err(unknown(py, op));
    }
    let x = operand(a, "a")?;
    let mut shape = x.shape.clone();
    if interval_op.is_some() {
        shape.push(2);
    }
    let out = out_array(py, out, &shape, &[("a", a)])?;
    let work = x.bounds.len() / 2;
    let values = detach_watched(py, "interval_unary", work, || {
        check(&x, "a")?;
        let (b, n) = (&x.bounds[..], x.bounds.len() / 2);
        let mut o = Vec::new();
        match (interval_op, real_op) {
            (Some(f), _) => {
                o.resize(2 * n, 0.0);
                fill(&mut o, 2, |k, slot| put(slot, f(at(b, k))));
            }
            (_, Some(f)) => {
                o.resize(n, 0.0);
                fill(&mut o, 1, |k, slot| slot[0] = f(at(b, k)));
            }
            _ => {}
        }
        Ok::<_, InvalidArgument>(o)
    })?
    .map_err(|e| to_py(py, &e))?;
    result(py, values, &shape, out)
}

/// `_native.interval_binary(op, a, b, out=None)`: `add sub mul div atan2 hull
/// intersection min max` of two broadcast interval arrays (`atan2(a, b)` is
/// `atan2(y=a, x=b)`).
#[pyfunction]
#[pyo3(signature = (op, a, b, out=None))]
pub fn interval_binary<'py>(
    py: Python<'py>,
    op: &str,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let f = binary_fn(op).ok_or_else(|| unknown(py, op))?;
    // Errors name the arguments as the Python function does.
    let (na, nb) = if op == "atan2" {
        ("y", "x")
    } else {
        ("a", "b")
    };
    let (x, y) = (operand(a, na)?, operand(b, nb)?);
    let cast = broadcast(py, &x, &y, nb)?;
    let mut shape = cast.shape.clone();
    shape.push(2);
    let out = out_array(py, out, &shape, &[(na, a), (nb, b)])?;
    let mut o = try_vec("interval_binary result", 0.0, 2 * cast.len())?;
    let work = cast.len();
    let values = detach_watched(py, "interval_binary", work, move || {
        check(&x, na)?;
        check(&y, nb)?;
        let (u, v) = (&x.bounds[..], &y.bounds[..]);
        let (nu, nv) = (u.len() / 2, v.len() / 2);
        if nu == cast.len() && nv == cast.len() {
            // Same shapes, or a scalar operand: no index arithmetic.
            fill(&mut o, 2, |k, slot| put(slot, f(at(u, k), at(v, k))));
        } else if nu == 1 && nv == cast.len() {
            let a = at(u, 0);
            fill(&mut o, 2, |k, slot| put(slot, f(a, at(v, k))));
        } else if nv == 1 && nu == cast.len() {
            let c = at(v, 0);
            fill(&mut o, 2, |k, slot| put(slot, f(at(u, k), c)));
        } else {
            let mut slots = o.chunks_exact_mut(2);
            cast.for_each(|i, j| {
                if let Some(slot) = slots.next() {
                    put(slot, f(at(u, i), at(v, j)));
                }
            });
        }
        Ok::<_, InvalidArgument>(o)
    })?
    .map_err(|e| to_py(py, &e))?;
    result(py, values, &shape, out)
}

fn broadcast(py: Python<'_>, x: &Operand, y: &Operand, name: &str) -> PyResult<Broadcast> {
    let cast = Broadcast::new(&x.shape, &y.shape).ok_or_else(|| {
        to_py(
            py,
            &bad(
                name,
                format!(
                    "shape {:?} does not broadcast with {:?} (pair axes excluded)",
                    y.shape, x.shape
                ),
            ),
        )
    })?;
    // Two arrays numpy holds can broadcast to more elements than any memory.
    let elements = cast.shape.iter().try_fold(1usize, |n, &m| n.checked_mul(m));
    if elements.and_then(|n| n.checked_mul(32)).is_none() {
        return Err(to_py(
            py,
            &bad(
                name,
                format!(
                    "shapes {:?} and {:?} broadcast to {:?}: too many elements",
                    x.shape, y.shape, cast.shape
                ),
            ),
        ));
    }
    Ok(cast)
}

/// `_native.interval_vector(op, a, b=None, out=None)`: `norm` of the vectors
/// along the axis before the pair axis (shape `(..., D, 2)` → `(..., 2)`), or
/// `dot` of two broadcast arrays of such vectors.
#[pyfunction]
#[pyo3(signature = (op, a, b=None, out=None))]
pub fn interval_vector<'py>(
    py: Python<'py>,
    op: &str,
    a: &Bound<'py, PyAny>,
    b: Option<&Bound<'py, PyAny>>,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let x = operand(a, "a")?;
    let y = match (op, b) {
        ("norm", None) => None,
        ("dot", Some(b)) => Some(operand(b, "b")?),
        ("norm", Some(_)) => return Err(to_py(py, &bad("b", "norm takes one array"))),
        ("dot", None) => return Err(to_py(py, &bad("b", "dot takes two arrays"))),
        _ => return Err(unknown(py, op)),
    };
    let cast = match &y {
        Some(y) => broadcast(py, &x, y, "b")?,
        None => Broadcast::new(&x.shape, &x.shape).ok_or_else(|| unknown(py, op))?,
    };
    let Some((&d, lead)) = cast.shape.split_last().filter(|(&d, _)| d > 0) else {
        return Err(to_py(
            py,
            &bad(
                "a",
                format!(
                    "must hold vectors, shape (..., D, 2) with D >= 1, got {:?} (pair axis excluded)",
                    cast.shape
                ),
            ),
        ));
    };
    let mut shape = lead.to_vec();
    shape.push(2);
    let mut inputs = vec![("a", a)];
    if let Some(b) = b {
        inputs.push(("b", b));
    }
    let out = out_array(py, out, &shape, &inputs)?;
    // Both operands expanded to the broadcast shape, then reduced.
    let mut ue = try_capacity("interval_vector a", cast.len())?;
    let mut ve = try_capacity(
        "interval_vector b",
        if y.is_some() { cast.len() } else { 0 },
    )?;
    let mut o = try_capacity("interval_vector result", 2 * cast.len() / d)?;
    let work = cast.len();
    let values = detach_watched(py, "interval_vector", work, move || {
        check(&x, "a")?;
        if let Some(y) = &y {
            check(y, "b")?;
        }
        cast.for_each(|i, j| {
            ue.push(at(&x.bounds, i));
            if let Some(y) = &y {
                ve.push(at(&y.bounds, j));
            }
        });
        reduce(&ue, y.as_ref().map(|_| ve.as_slice()), d, &mut o);
        Ok::<_, InvalidArgument>(o)
    })?
    .map_err(|e| to_py(py, &e))?;
    result(py, values, &shape, out)
}

/// Register the functions on `iavoid._native`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(interval_unary, m)?)?;
    m.add_function(wrap_pyfunction!(interval_binary, m)?)?;
    m.add_function(wrap_pyfunction!(interval_vector, m)?)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::Broadcast;

    fn pairs(a: &[usize], b: &[usize]) -> Vec<(usize, usize)> {
        let cast = Broadcast::new(a, b).expect("broadcastable");
        let mut v = Vec::new();
        cast.for_each(|i, j| v.push((i, j)));
        v
    }

    #[test]
    fn broadcast_matches_numpy_rules() {
        assert_eq!(pairs(&[], &[]), vec![(0, 0)]);
        assert_eq!(pairs(&[3], &[]), vec![(0, 0), (1, 0), (2, 0)]);
        assert_eq!(
            pairs(&[2, 1], &[3]),
            vec![(0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2)]
        );
        assert_eq!(pairs(&[2, 0], &[1]), vec![]);
        assert!(Broadcast::new(&[2], &[3]).is_none());
        let cast = Broadcast::new(&[4, 1, 3], &[2, 1]).expect("broadcastable");
        assert_eq!(cast.shape, vec![4, 2, 3]);
    }
}
