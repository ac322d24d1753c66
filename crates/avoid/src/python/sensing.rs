//! `_native.observe_boxes`: the sensor model's boxes of many observers in
//! one call (`iavoid.sensors.observe` under the Gaussian noise model with
//! measured relative velocities, the thesis's).
//!
//! Each box is built by the operations `sensors.py` applies through
//! `iavoid.interval`, element by element and in the same order: the same
//! `iavoid-interval` functions (outward-rounded `+`, `×`, certified `sin`,
//! `cos`), the same float arithmetic before them (libm `atan2`/`asin`,
//! `_native.norm`), numpy's `maximum`/`clip` on the bounds. So the boxes are
//! the numpy path's, bit for bit, and as rigorous.

use super::arrays::float_array;
use super::errors::{catch_panic, to_py};
use super::world::row_norm;
use crate::error::InvalidArgument;
use iavoid_interval::Interval;
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use rayon::prelude::*;
use std::panic::AssertUnwindSafe;

/// Observers above which the work is split over the pool.
const PAR_OBSERVERS: usize = 2048;

fn bad(py: Python<'_>, name: &str, reason: impl Into<String>) -> PyErr {
    to_py(py, &InvalidArgument::new(name, reason))
}

/// A float64 input read in place when it is a C-contiguous float64 ndarray
/// (the simulation's state: each of a step's observer blocks reads the whole
/// world, which must not be copied per block), else copied.
enum Input<'py> {
    Borrowed(numpy::PyReadonlyArrayDyn<'py, f64>),
    Copied(super::arrays::FloatArray),
}

impl<'py> Input<'py> {
    fn new(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Self> {
        if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
            if a.is_c_contiguous() {
                if let Ok(ro) = a.try_readonly() {
                    if ro.as_slice().is_ok() {
                        return Ok(Input::Borrowed(ro));
                    }
                }
            }
        }
        Ok(Input::Copied(float_array(obj, name)?))
    }

    fn shape(&self) -> Vec<usize> {
        match self {
            Input::Borrowed(a) => a.shape().to_vec(),
            Input::Copied(a) => a.shape.clone(),
        }
    }

    fn values(&self) -> &[f64] {
        match self {
            // (Checked contiguous and aligned in `new`.)
            Input::Borrowed(a) => a.as_slice().unwrap_or(&[]),
            Input::Copied(a) => &a.data,
        }
    }
}

/// The sensing condition: sigmas and the (rounded-up) box half-widths.
#[derive(Clone, Copy)]
struct Noise {
    sigma_position: f64,
    sigma_velocity: f64,
    sigma_range: f64,
    sigma_angle: f64,
    half_velocity: f64,
    half_range: f64,
    half_angle: f64,
}

/// `sensors.reading_box`: `[x, x] + [-h, h]` (a point when `h = 0`).
#[inline]
fn reading(x: f64, h: f64) -> Interval {
    let p = Interval::new(x, x).unwrap_or(Interval::EMPTY);
    if h == 0.0 {
        return p;
    }
    p + Interval::new(-h, h).unwrap_or(Interval::EMPTY)
}

/// numpy's `maximum(x, 0.0)` (ties give the second operand).
#[inline]
fn at_least_zero(x: f64) -> f64 {
    if x.is_nan() || x > 0.0 {
        x
    } else {
        0.0
    }
}

/// `numpy.clip(x, lo, hi)`.
#[inline]
fn clip(x: f64, lo: f64, hi: f64) -> f64 {
    let m = if x.is_nan() || x > lo { x } else { lo };
    if m.is_nan() || m < hi {
        m
    } else {
        hi
    }
}

/// Both bounds through `f`, as numpy applies an element-wise function to an
/// interval array.
#[inline]
fn bounds(x: Interval, f: impl Fn(f64) -> f64) -> Interval {
    Interval::new(f(x.inf()), f(x.sup())).unwrap_or(Interval::EMPTY)
}

#[inline]
fn put(out: &mut [f64], x: Interval) {
    out[0] = x.inf();
    out[1] = x.sup();
}

/// The smallest float above pi (angular widths lie in [0, pi]).
fn pi_up() -> f64 {
    std::f64::consts::PI.next_up()
}

/// One neighbour slot's boxes (`sensors._neighbour_boxes`): relative
/// position (D, 2), radius (2), relative velocity (D, 2), from the true
/// relative position and velocity, the radius and the slot's deviates
/// (range, bearing, [elevation], width, velocity (D)).
#[allow(clippy::too_many_arguments)]
fn slot<const D: usize>(
    n: &Noise,
    rel_p: &[f64; D],
    rel_v: &[f64; D],
    r_j: f64,
    z: &[f64],
    out_p: &mut [f64],
    out_r: &mut [f64],
    out_v: &mut [f64],
) {
    let (z_range, z_bearing) = (z[0], z[1]);
    let (z_elev, z_width, z_vel) = if D == 3 {
        (z[2], z[3], &z[4..])
    } else {
        (0.0, z[2], &z[3..])
    };
    if n.sigma_range == 0.0 && n.sigma_angle == 0.0 {
        for k in 0..D {
            out_p[2 * k] = rel_p[k];
            out_p[2 * k + 1] = rel_p[k];
        }
        out_r[0] = r_j;
        out_r[1] = r_j;
    } else {
        // sensors.true_measurements.
        let dist = row_norm(rel_p);
        let bearing = rel_p[1].atan2(rel_p[0]);
        let (elevation, ratio) = if dist > 0.0 {
            let e = if D == 3 {
                clip(rel_p[D - 1] / dist, -1.0, 1.0).asin()
            } else {
                0.0
            };
            (e, clip(r_j / dist, 0.0, 1.0))
        } else {
            (0.0, 1.0)
        };
        let width = 2.0 * ratio.asin();
        let d = bounds(
            reading(dist + n.sigma_range * z_range, n.half_range),
            at_least_zero,
        );
        let psi = reading(bearing + n.sigma_angle * z_bearing, n.half_angle);
        // sensors.position_box.
        let (c, s) = (psi.cos(), psi.sin());
        if D == 3 {
            let theta = reading(elevation + n.sigma_angle * z_elev, n.half_angle);
            let ct = theta.cos();
            put(&mut out_p[0..2], d * (c * ct));
            put(&mut out_p[2..4], d * (s * ct));
            put(&mut out_p[4..6], d * theta.sin());
        } else {
            put(&mut out_p[0..2], d * c);
            put(&mut out_p[2..4], d * s);
        }
        // sensors.radius_box.
        let alpha = reading(width + n.sigma_angle * z_width, n.half_angle);
        let a = bounds(alpha, |x| clip(x, 0.0, pi_up()));
        let half = bounds(
            (a * Interval::new(0.5, 0.5).unwrap_or(Interval::EMPTY)).sin(),
            at_least_zero,
        );
        put(out_r, bounds(d * half, at_least_zero));
    }
    for k in 0..D {
        let x = rel_v[k] + n.sigma_velocity * z_vel[k];
        put(&mut out_v[2 * k..2 * k + 2], reading(x, n.half_velocity));
    }
}

/// Inputs shared by every observer.
struct World<'a> {
    positions: &'a [f64],
    velocities: &'a [f64],
    radii: &'a [f64],
    agents: usize,
    slots: usize,
}

/// One observer's outputs (rows of the result arrays).
struct Rows<'a> {
    velocity: &'a mut [f64],
    estimate: &'a mut [f64],
    rel_position: &'a mut [f64],
    rel_velocity: &'a mut [f64],
    radius: &'a mut [f64],
}

/// Observer `(w, i)` with neighbour slots `idx` and deviates `z`.
fn observer<const D: usize>(
    n: &Noise,
    world: &World<'_>,
    (w, i): (usize, usize),
    idx: &[i64],
    z: &[f64],
    out: Rows<'_>,
) {
    let at = |j: usize| (w * world.agents + j) * D;
    let mut own_p = [0.0f64; D];
    let mut own_v = [0.0f64; D];
    own_p.copy_from_slice(&world.positions[at(i)..at(i) + D]);
    own_v.copy_from_slice(&world.velocities[at(i)..at(i) + D]);
    for k in 0..D {
        out.estimate[k] = own_p[k] + n.sigma_position * z[k];
        let v = own_v[k] + n.sigma_velocity * z[D + k];
        put(
            &mut out.velocity[2 * k..2 * k + 2],
            reading(v, n.half_velocity),
        );
    }
    let per = if D == 3 { D + 4 } else { D + 3 };
    for (s, &j) in idx.iter().enumerate().take(world.slots) {
        let (po, vo, ro) = (
            &mut out.rel_position[s * 2 * D..(s + 1) * 2 * D],
            &mut out.rel_velocity[s * 2 * D..(s + 1) * 2 * D],
            &mut out.radius[2 * s..2 * s + 2],
        );
        if j < 0 {
            po.fill(0.0);
            vo.fill(0.0);
            ro.fill(0.0);
            continue;
        }
        let j = j as usize;
        let mut rel_p = [0.0f64; D];
        let mut rel_v = [0.0f64; D];
        for k in 0..D {
            rel_p[k] = world.positions[at(j) + k] - own_p[k];
            rel_v[k] = world.velocities[at(j) + k] - own_v[k];
        }
        let r_j = world.radii[w * world.agents + j];
        let zs = &z[2 * D + s * per..2 * D + (s + 1) * per];
        slot::<D>(n, &rel_p, &rel_v, r_j, zs, po, ro, vo);
    }
}

/// `_native.observe_boxes(positions, velocities, radii, worlds, agents,
/// neighbor_idx, noise, sigmas, half_widths)`: the observations of the P
/// observers `(worlds[p], agents[p])` of worlds `(B, N, D)` with radii
/// `(B, N)`, neighbour slots `neighbor_idx` `(P, K)` (-1: empty) and
/// standard normal deviates `noise` `(P, M)` (`sensors.noise_layout`);
/// `sigmas` = (position, velocity, range, angle), `half_widths` the
/// rounded-up `k sigma` of (velocity, range, angle). Returns `(velocity (P,
/// D, 2), position_estimate (P, D), rel_position (P, K, D, 2),
/// rel_velocity (P, K, D, 2), neighbor_radius (P, K, 2))`, empty slots zero.
#[pyfunction]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn observe_boxes<'py>(
    py: Python<'py>,
    positions: &Bound<'py, PyAny>,
    velocities: &Bound<'py, PyAny>,
    radii: &Bound<'py, PyAny>,
    worlds: &Bound<'py, PyAny>,
    agents: &Bound<'py, PyAny>,
    neighbor_idx: &Bound<'py, PyAny>,
    noise: &Bound<'py, PyAny>,
    sigmas: (f64, f64, f64, f64),
    half_widths: (f64, f64, f64),
) -> PyResult<(
    Bound<'py, PyArrayDyn<f64>>,
    Bound<'py, PyArrayDyn<f64>>,
    Bound<'py, PyArrayDyn<f64>>,
    Bound<'py, PyArrayDyn<f64>>,
    Bound<'py, PyArrayDyn<f64>>,
)> {
    let p = Input::new(positions, "positions")?;
    let v = Input::new(velocities, "velocities")?;
    let r = Input::new(radii, "radii")?;
    let (p_shape, v_shape, r_shape) = (p.shape(), v.shape(), r.shape());
    let [b, na, d] = p_shape[..] else {
        return Err(bad(
            py,
            "positions",
            format!("must be (B, N, D), got {p_shape:?}"),
        ));
    };
    if d != 2 && d != 3 {
        return Err(bad(py, "positions", format!("D must be 2 or 3, got {d}")));
    }
    if v_shape != p_shape {
        return Err(bad(
            py,
            "velocities",
            format!("must have shape {p_shape:?}"),
        ));
    }
    if r_shape != [b, na] {
        return Err(bad(py, "radii", format!("must have shape ({b}, {na})")));
    }
    let index_of = |obj: &Bound<'py, PyAny>, name: &str| -> PyResult<Vec<i64>> {
        let a = obj
            .cast::<PyArrayDyn<i64>>()
            .map_err(|_| bad(py, name, "must be an int64 ndarray"))?;
        let ro = a.try_readonly()?;
        let values = ro
            .as_slice()
            .map_err(|_| bad(py, name, "must be C-contiguous"))?;
        Ok(values.to_vec())
    };
    let ws = index_of(worlds, "worlds")?;
    let ags = index_of(agents, "agents")?;
    let obs = ws.len();
    if ags.len() != obs {
        return Err(bad(py, "agents", "must have one entry per observer"));
    }
    if let Some(x) = ws.iter().find(|&&x| x < 0 || x as usize >= b) {
        return Err(bad(
            py,
            "worlds",
            format!("must index the {b} worlds, got {x}"),
        ));
    }
    if let Some(x) = ags.iter().find(|&&x| x < 0 || x as usize >= na) {
        return Err(bad(
            py,
            "agents",
            format!("must index the {na} agents, got {x}"),
        ));
    }
    let idx_arr = neighbor_idx
        .cast::<PyArrayDyn<i64>>()
        .map_err(|_| bad(py, "neighbor_idx", "must be an int64 ndarray"))?;
    let idx_ro = idx_arr.try_readonly()?;
    let idx = idx_ro
        .as_slice()
        .map_err(|_| bad(py, "neighbor_idx", "must be C-contiguous"))?;
    let k = match idx_arr.shape() {
        [pp, k] if *pp == obs => *k,
        s => {
            return Err(bad(
                py,
                "neighbor_idx",
                format!("must have shape ({obs}, K), got {s:?}"),
            ))
        }
    };
    if let Some(x) = idx.iter().find(|&&x| x >= na as i64) {
        return Err(bad(
            py,
            "neighbor_idx",
            format!("must index the {na} agents, got {x}"),
        ));
    }
    let z = float_array(noise, "noise")?;
    let per = if d == 3 { d + 4 } else { d + 3 };
    let m = 2 * d + k * per;
    if z.shape != [obs, m] {
        return Err(bad(
            py,
            "noise",
            format!("must have shape ({obs}, {m}), got {:?}", z.shape),
        ));
    }
    let n = Noise {
        sigma_position: sigmas.0,
        sigma_velocity: sigmas.1,
        sigma_range: sigmas.2,
        sigma_angle: sigmas.3,
        half_velocity: half_widths.0,
        half_range: half_widths.1,
        half_angle: half_widths.2,
    };
    let world = World {
        positions: p.values(),
        velocities: v.values(),
        radii: r.values(),
        agents: na,
        slots: k,
    };
    let mut vel = vec![0.0f64; obs * d * 2];
    let mut est = vec![0.0f64; obs * d];
    let mut rp = vec![0.0f64; obs * k * d * 2];
    let mut rv = vec![0.0f64; obs * k * d * 2];
    let mut rr = vec![0.0f64; obs * k * 2];
    let zd: &[f64] = &z.data;
    py.detach(|| {
        catch_panic(
            "observe_boxes",
            AssertUnwindSafe(|| {
                let one = |o: usize, rows: Rows<'_>| {
                    let who = (ws[o] as usize, ags[o] as usize);
                    let (idx, z) = (&idx[o * k..(o + 1) * k], &zd[o * m..(o + 1) * m]);
                    if d == 2 {
                        observer::<2>(&n, &world, who, idx, z, rows);
                    } else {
                        observer::<3>(&n, &world, who, idx, z, rows);
                    }
                };
                let (kd, dd) = ((k * d * 2).max(1), (d * 2).max(1));
                let it = vel
                    .par_chunks_mut(dd)
                    .zip(est.par_chunks_mut(d))
                    .zip(rp.par_chunks_mut(kd).zip(rv.par_chunks_mut(kd)))
                    .zip(rr.par_chunks_mut((k * 2).max(1)));
                if obs > PAR_OBSERVERS && k > 0 {
                    it.enumerate().for_each(|(o, (((vo, eo), (po, wo)), ro))| {
                        one(
                            o,
                            Rows {
                                velocity: vo,
                                estimate: eo,
                                rel_position: po,
                                rel_velocity: wo,
                                radius: ro,
                            },
                        )
                    });
                } else {
                    let (kd, dd) = (k * d * 2, d * 2);
                    for o in 0..obs {
                        let (vo, eo) =
                            (&mut vel[o * dd..(o + 1) * dd], &mut est[o * d..(o + 1) * d]);
                        let (po, wo, ro) = (
                            &mut rp[o * kd..(o + 1) * kd],
                            &mut rv[o * kd..(o + 1) * kd],
                            &mut rr[o * 2 * k..(o + 1) * 2 * k],
                        );
                        one(
                            o,
                            Rows {
                                velocity: vo,
                                estimate: eo,
                                rel_position: po,
                                rel_velocity: wo,
                                radius: ro,
                            },
                        );
                    }
                }
            }),
        )
    })?;
    Ok((
        PyArray1::from_vec(py, vel).reshape(vec![obs, d, 2])?,
        PyArray1::from_vec(py, est).reshape(vec![obs, d])?,
        PyArray1::from_vec(py, rp).reshape(vec![obs, k, d, 2])?,
        PyArray1::from_vec(py, rv).reshape(vec![obs, k, d, 2])?,
        PyArray1::from_vec(py, rr).reshape(vec![obs, k, 2])?,
    ))
}

/// Register the functions on `iavoid._native`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(observe_boxes, m)?)?;
    Ok(())
}
