//! `_native.agents_step` and `_native.metrics_step`: the simulation's
//! per-step agent and metric updates in one call each, in place.
//!
//! The models are `iavoid.agents` (`limit_command`, `step`,
//! `advance_waypoints`) and `iavoid.metrics.MetricsAccumulator.update`; these
//! kernels apply the same element-wise operations in the same order (numpy's
//! `remainder`, `clip`, `minimum`, the libm `atan2`/`hypot`/`sin`/`cos` numpy
//! calls, `norm` as `_native.norm`), so they give the numpy code's bits.
//! Worlds are rows of the state arrays; the active ones are listed by `runs`.

use super::arrays::{bool_array, float_array};
use super::errors::{catch_panic, to_py};
use super::world::row_norm;
use crate::error::InvalidArgument;
use numpy::PyUntypedArrayMethods;
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyReadwriteArrayDyn};
use pyo3::prelude::*;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::panic::AssertUnwindSafe;

/// Agents above which the per-agent work is split over the pool.
const PAR_AGENTS: usize = 1 << 15;

fn bad(py: Python<'_>, name: &str, reason: impl Into<String>) -> PyErr {
    to_py(py, &InvalidArgument::new(name, reason))
}

/// `obj` as a writeable C-contiguous array of `T` with exactly `shape`.
fn rw<'py, T: numpy::Element>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    name: &str,
    shape: &[usize],
) -> PyResult<PyReadwriteArrayDyn<'py, T>> {
    let arr = obj.cast::<PyArrayDyn<T>>().map_err(|_| {
        let got = obj
            .cast::<numpy::PyUntypedArray>()
            .ok()
            .and_then(|a| a.dtype().str().ok().map(|s| s.to_string()))
            .unwrap_or_else(|| "no ndarray".to_string());
        bad(
            py,
            name,
            format!("must be an ndarray of the state's dtype, got {got}"),
        )
    })?;
    if arr.shape() != shape || !arr.is_c_contiguous() {
        return Err(bad(
            py,
            name,
            format!(
                "must be C-contiguous of shape {shape:?}, got {:?}",
                arr.shape()
            ),
        ));
    }
    arr.try_readwrite()
        .map_err(|e| bad(py, name, format!("must be writeable and not aliased: {e}")))
}

/// `obj` as a readable C-contiguous array of `T` with exactly `shape`.
fn ro<'py, T: numpy::Element>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    name: &str,
    shape: &[usize],
) -> PyResult<PyReadonlyArrayDyn<'py, T>> {
    let arr = obj
        .cast::<PyArrayDyn<T>>()
        .map_err(|_| bad(py, name, "must be an ndarray of the state's dtype"))?;
    if arr.shape() != shape || !arr.is_c_contiguous() {
        return Err(bad(
            py,
            name,
            format!(
                "must be C-contiguous of shape {shape:?}, got {:?}",
                arr.shape()
            ),
        ));
    }
    arr.try_readonly()
        .map_err(|e| bad(py, name, format!("cannot be read: {e}")))
}

/// numpy's `maximum`/`minimum` as `clip` computes them (NaN first operand
/// kept, ties give the second).
#[inline]
fn np_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || a > b {
        a
    } else {
        b
    }
}

#[inline]
fn np_min(a: f64, b: f64) -> f64 {
    if a.is_nan() || a < b {
        a
    } else {
        b
    }
}

/// `numpy.clip(x, lo, hi)`.
#[inline]
fn clip(x: f64, lo: f64, hi: f64) -> f64 {
    np_min(np_max(x, lo), hi)
}

/// numpy's float `remainder` (`a % b`, the sign of `b`).
#[inline]
fn remainder(a: f64, b: f64) -> f64 {
    let m = a % b;
    if b == 0.0 {
        return m;
    }
    if m != 0.0 {
        if (b < 0.0) != (m < 0.0) {
            m + b
        } else {
            m
        }
    } else {
        0.0f64.copysign(b)
    }
}

/// `iavoid.agents.wrap_angle`: `(x + pi) % (2 pi) - pi`.
#[inline]
fn wrap(x: f64) -> f64 {
    remainder(x + PI, 2.0 * PI) - PI
}

/// The fixed inputs of one agents step.
struct Motion<'a> {
    n: usize,
    d: usize,
    w: usize,
    max_speed: &'a [f64],
    waypoints: &'a [f64],
    counts: &'a [i64],
    reach: &'a [f64],
    max_turn: f64,
    dt: f64,
    idle_at_goal: bool,
}

/// One agent's row of the mutable state, as the zipped iterators give it.
type StateRow<'a> = (
    &'a mut [f64],
    &'a mut [f64],
    &'a mut f64,
    &'a mut f64,
    &'a mut i64,
    &'a mut bool,
    &'a mut f64,
    Option<&'a mut [f64]>,
);

/// One agent's row of the running metrics, as the zipped iterators give it.
type MetricTuple<'a> = (
    &'a mut [f64],
    &'a mut f64,
    &'a mut f64,
    &'a mut f64,
    &'a mut i64,
    &'a mut bool,
    &'a mut f64,
);

/// One agent's row of the mutable state.
struct AgentRow<'a> {
    p: &'a mut [f64],
    v: &'a mut [f64],
    yaw: &'a mut f64,
    pitch: &'a mut f64,
    index: &'a mut i64,
    done: &'a mut bool,
    moved: Option<&'a mut [f64]>,
    gap: &'a mut f64,
}

impl Motion<'_> {
    /// The waypoint `index` of agent `i` of world `b` (the last once done).
    fn waypoint(&self, b: usize, i: usize, index: i64) -> &[f64] {
        let mut k = index.min(self.counts[i] - 1);
        if k < 0 {
            k += self.w as i64; // (numpy's negative index)
        }
        let at = ((b * self.n + i) * self.w + k as usize) * self.d;
        &self.waypoints[at..at + self.d]
    }

    /// `limit_command`, `step` and `advance_waypoints` for agent `i` of world
    /// `b` under command `c`, and its distance to its current waypoint after.
    fn agent(&self, b: usize, i: usize, c: &[f64], s: AgentRow<'_>) {
        let d = self.d;
        let (yaw, pitch) = (*s.yaw, *s.pitch);
        let speed = row_norm(c);
        let moving = speed > 0.0;
        let want_yaw = c[1].atan2(c[0]);
        let want_pitch = if d == 3 {
            c[2].atan2(c[0].hypot(c[1]))
        } else {
            0.0
        };
        let mt = self.max_turn;
        let (mut ny, mut np) = if mt.is_finite() {
            let dy = clip(wrap(want_yaw - yaw), -mt, mt);
            (wrap(yaw + dy), pitch + clip(want_pitch - pitch, -mt, mt))
        } else {
            (want_yaw, want_pitch)
        };
        if d == 3 {
            // (A vertical command leaves the yaw undefined: keep it.)
            if c[0].hypot(c[1]).partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                ny = yaw;
            }
        } else {
            np = 0.0;
        }
        if !moving {
            ny = yaw;
            np = pitch;
        }
        let vmax = self.max_speed[b * self.n + i];
        let sp = if speed.is_nan() || speed < vmax {
            speed
        } else {
            vmax
        };
        let mut v = [0.0f64; 3];
        if d == 2 {
            v[0] = ny.cos() * sp;
            v[1] = ny.sin() * sp;
        } else {
            let cp = np.cos();
            v[0] = cp * ny.cos() * sp;
            v[1] = cp * ny.sin() * sp;
            v[2] = np.sin() * sp;
        }
        // Frozen (idle) agents: no move, the heading kept.
        if self.idle_at_goal && *s.done {
            v = [0.0; 3];
            ny = yaw;
            np = pitch;
        }
        for (pk, vk) in s.p.iter_mut().zip(&v) {
            *pk += self.dt * vk;
        }
        *s.yaw = ny;
        *s.pitch = np;
        if let Some(m) = s.moved {
            m.copy_from_slice(&v[..d]);
        }
        // Waypoints.
        let mut delta = [0.0f64; 3];
        let wp = self.waypoint(b, i, *s.index);
        for k in 0..d {
            delta[k] = s.p[k] - wp[k];
        }
        let hit = row_norm(&delta[..d]) < self.reach[b * self.n + i] && !*s.done;
        if hit {
            *s.index += 1;
        }
        if *s.index >= self.counts[i] {
            *s.done = true;
        }
        if self.idle_at_goal && *s.done {
            v = [0.0; 3];
        }
        s.v.copy_from_slice(&v[..d]);
        let goal = self.waypoint(b, i, *s.index);
        for k in 0..d {
            delta[k] = s.p[k] - goal[k];
        }
        *s.gap = row_norm(&delta[..d]);
    }
}

/// The rows of the active worlds `runs` (None: all `b` in order).
fn active_runs(py: Python<'_>, runs: Option<Vec<i64>>, a: usize, b: usize) -> PyResult<Vec<usize>> {
    let rows: Vec<usize> = match runs {
        None => (0..b).collect(),
        Some(r) => {
            if let Some(x) = r.iter().find(|&&x| x < 0 || x as usize >= b) {
                return Err(bad(
                    py,
                    "runs",
                    format!("must index the {b} worlds, got {x}"),
                ));
            }
            if r.windows(2).any(|p| p[0] >= p[1]) {
                return Err(bad(py, "runs", "must be increasing"));
            }
            r.into_iter().map(|x| x as usize).collect()
        }
    };
    if rows.len() != a {
        return Err(bad(
            py,
            "command",
            format!(
                "must have one row per active world ({}), got {a}",
                rows.len()
            ),
        ));
    }
    Ok(rows)
}

/// `_native.agents_step(position, velocity, yaw, pitch, waypoint_index, done,
/// command, runs, max_speed, waypoints, counts, reach, turn_rate, dt,
/// idle_at_goal, gap, moved=None)`: one step of the agents of the worlds
/// `runs` (increasing indices, None: all) under `command` (A, N, D), the
/// state (B, N, ...) updated in place: the actuator limits, the move, the
/// waypoints (`iavoid.agents.step` then `advance_waypoints`, frozen = the
/// done agents when `idle_at_goal`, which also stop). Writes each agent's
/// distance to its current waypoint after the step into `gap` (A, N) and,
/// when given, the velocity of the move (before a done agent stops) into
/// `moved` (A, N, D).
#[pyfunction]
#[pyo3(signature = (position, velocity, yaw, pitch, waypoint_index, done, command, runs, max_speed, waypoints, counts, reach, turn_rate, dt, idle_at_goal, gap, moved=None))]
#[allow(clippy::too_many_arguments)]
pub fn agents_step<'py>(
    py: Python<'py>,
    position: &Bound<'py, PyAny>,
    velocity: &Bound<'py, PyAny>,
    yaw: &Bound<'py, PyAny>,
    pitch: &Bound<'py, PyAny>,
    waypoint_index: &Bound<'py, PyAny>,
    done: &Bound<'py, PyAny>,
    command: &Bound<'py, PyAny>,
    runs: Option<Vec<i64>>,
    max_speed: &Bound<'py, PyAny>,
    waypoints: &Bound<'py, PyAny>,
    counts: &Bound<'py, PyAny>,
    reach: &Bound<'py, PyAny>,
    turn_rate: f64,
    dt: f64,
    idle_at_goal: bool,
    gap: &Bound<'py, PyAny>,
    moved: Option<&Bound<'py, PyAny>>,
) -> PyResult<()> {
    let shape = position
        .cast::<PyArrayDyn<f64>>()
        .map_err(|_| bad(py, "position", "must be a float64 ndarray"))?
        .shape()
        .to_vec();
    let [b, n, d] = shape[..] else {
        return Err(bad(
            py,
            "position",
            format!("must be (B, N, D), got {shape:?}"),
        ));
    };
    if d != 2 && d != 3 {
        return Err(bad(py, "position", format!("D must be 2 or 3, got {d}")));
    }
    let cmd_arr = command
        .cast::<PyArrayDyn<f64>>()
        .map_err(|_| bad(py, "command", "must be a float64 ndarray"))?;
    let a = cmd_arr.shape().first().copied().unwrap_or(0);
    let rows = active_runs(py, runs, a, b)?;
    let cmd = ro::<f64>(py, command, "command", &[a, n, d])?;
    let wshape = waypoints
        .cast::<PyArrayDyn<f64>>()
        .map_err(|_| bad(py, "waypoints", "must be a float64 ndarray"))?
        .shape()
        .to_vec();
    let w = match wshape[..] {
        [wb, wn, w, wd] if wb == b && wn == n && wd == d && w > 0 => w,
        _ => {
            return Err(bad(
                py,
                "waypoints",
                format!("must be (B, N, W, D) = ({b}, {n}, W > 0, {d}), got {wshape:?}"),
            ))
        }
    };
    let wps = ro::<f64>(py, waypoints, "waypoints", &[b, n, w, d])?;
    let vmax = ro::<f64>(py, max_speed, "max_speed", &[b, n])?;
    let counts = ro::<i64>(py, counts, "counts", &[n])?;
    let reach = ro::<f64>(py, reach, "reach", &[b, n])?;
    let mut p = rw::<f64>(py, position, "position", &[b, n, d])?;
    let mut v = rw::<f64>(py, velocity, "velocity", &[b, n, d])?;
    let mut yaw = rw::<f64>(py, yaw, "yaw", &[b, n])?;
    let mut pitch = rw::<f64>(py, pitch, "pitch", &[b, n])?;
    let mut index = rw::<i64>(py, waypoint_index, "waypoint_index", &[b, n])?;
    let mut done = rw::<bool>(py, done, "done", &[b, n])?;
    let mut gap = rw::<f64>(py, gap, "gap", &[a, n])?;
    let mut moved = match moved {
        Some(m) => Some(rw::<f64>(py, m, "moved", &[a, n, d])?),
        None => None,
    };
    let motion = Motion {
        n,
        d,
        w,
        max_speed: vmax.as_slice()?,
        waypoints: wps.as_slice()?,
        counts: counts.as_slice()?,
        reach: reach.as_slice()?,
        max_turn: turn_rate * dt,
        dt,
        idle_at_goal,
    };
    let cmd = cmd.as_slice()?;
    let (p, v) = (p.as_slice_mut()?, v.as_slice_mut()?);
    let (yaw, pitch) = (yaw.as_slice_mut()?, pitch.as_slice_mut()?);
    let (index, done) = (index.as_slice_mut()?, done.as_slice_mut()?);
    let gap = gap.as_slice_mut()?;
    let moved: Option<&mut [f64]> = match moved.as_mut() {
        Some(m) => Some(m.as_slice_mut()?),
        None => None,
    };
    py.detach(|| {
        catch_panic(
            "agents_step",
            AssertUnwindSafe(|| {
                // One active world at a time: its rows of every array.
                let mut moved = moved;
                for (ai, &bw) in rows.iter().enumerate() {
                    let (s, e) = (bw * n, (bw + 1) * n);
                    let world = (
                        &mut p[s * d..e * d],
                        &mut v[s * d..e * d],
                        &mut yaw[s..e],
                        &mut pitch[s..e],
                        &mut index[s..e],
                        &mut done[s..e],
                    );
                    let c = &cmd[ai * n * d..(ai + 1) * n * d];
                    let g = &mut gap[ai * n..(ai + 1) * n];
                    let mv: Option<&mut [f64]> =
                        moved.as_mut().map(|m| &mut m[ai * n * d..(ai + 1) * n * d]);
                    let one = |i: usize, (pi, vi, yi, ti, ii, di, gi, mi): StateRow<'_>| {
                        motion.agent(
                            bw,
                            i,
                            &c[i * d..(i + 1) * d],
                            AgentRow {
                                p: pi,
                                v: vi,
                                yaw: yi,
                                pitch: ti,
                                index: ii,
                                done: di,
                                moved: mi,
                                gap: gi,
                            },
                        );
                    };
                    let (wp, wv, wy, wt, wi, wd) = world;
                    match mv {
                        Some(mv) if n > PAR_AGENTS => wp
                            .par_chunks_mut(d)
                            .zip(wv.par_chunks_mut(d))
                            .zip(wy.par_iter_mut().zip(wt.par_iter_mut()))
                            .zip(wi.par_iter_mut().zip(wd.par_iter_mut()))
                            .zip(g.par_iter_mut().zip(mv.par_chunks_mut(d)))
                            .enumerate()
                            .for_each(|(i, ((((pi, vi), (yi, ti)), (ii, di)), (gi, mi)))| {
                                one(i, (pi, vi, yi, ti, ii, di, gi, Some(mi)))
                            }),
                        Some(mv) => wp
                            .chunks_mut(d)
                            .zip(wv.chunks_mut(d))
                            .zip(wy.iter_mut().zip(wt.iter_mut()))
                            .zip(wi.iter_mut().zip(wd.iter_mut()))
                            .zip(g.iter_mut().zip(mv.chunks_mut(d)))
                            .enumerate()
                            .for_each(|(i, ((((pi, vi), (yi, ti)), (ii, di)), (gi, mi)))| {
                                one(i, (pi, vi, yi, ti, ii, di, gi, Some(mi)))
                            }),
                        None if n > PAR_AGENTS => wp
                            .par_chunks_mut(d)
                            .zip(wv.par_chunks_mut(d))
                            .zip(wy.par_iter_mut().zip(wt.par_iter_mut()))
                            .zip(wi.par_iter_mut().zip(wd.par_iter_mut()))
                            .zip(g.par_iter_mut())
                            .enumerate()
                            .for_each(|(i, ((((pi, vi), (yi, ti)), (ii, di)), gi))| {
                                one(i, (pi, vi, yi, ti, ii, di, gi, None))
                            }),
                        None => wp
                            .chunks_mut(d)
                            .zip(wv.chunks_mut(d))
                            .zip(wy.iter_mut().zip(wt.iter_mut()))
                            .zip(wi.iter_mut().zip(wd.iter_mut()))
                            .zip(g.iter_mut())
                            .enumerate()
                            .for_each(|(i, ((((pi, vi), (yi, ti)), (ii, di)), gi))| {
                                one(i, (pi, vi, yi, ti, ii, di, gi, None))
                            }),
                    }
                }
            }),
        )
    })
}

/// The running metrics of one agent (`MetricsAccumulator`'s (B, N) rows).
struct MetricRow<'a> {
    last: &'a mut [f64],
    path: &'a mut f64,
    best: &'a mut f64,
    last_progress: &'a mut f64,
    reached: &'a mut i64,
    done: &'a mut bool,
    done_time: &'a mut f64,
}

/// `MetricsAccumulator.update`'s per-agent part for one agent at position
/// `p` with waypoint index `index`, done flag `done` and waypoint distance
/// `gap`, at `time`.
#[inline]
fn metric(p: &[f64], index: i64, done: bool, gap: f64, time: f64, progress: f64, m: MetricRow<'_>) {
    let mut step = [0.0f64; 3];
    for (k, s) in step.iter_mut().enumerate().take(p.len()) {
        *s = p[k] - m.last[k];
    }
    *m.path += row_norm(&step[..p.len()]);
    m.last.copy_from_slice(p);
    let new_wp = index != *m.reached;
    let best = if new_wp { f64::INFINITY } else { *m.best };
    let improved = gap < best - progress || new_wp;
    *m.best = if improved {
        if best.is_nan() || best < gap {
            best
        } else {
            gap
        }
    } else {
        best
    };
    if improved {
        *m.last_progress = time;
    }
    *m.reached = index;
    if done && !*m.done {
        *m.done_time = time;
    }
    *m.done = done;
}

/// `_native.metrics_step(position, waypoint_index, done, gap, runs, last,
/// path, best, last_progress, reached, was_done, done_time, time, progress)`:
/// the per-agent part of `MetricsAccumulator.update` (path length, waypoint
/// progress, done times) for the worlds `runs` (None: all), from the state
/// (B, N, ...) after the step and the waypoint distances `gap` (A, N); the
/// accumulator's (B, N, ...) arrays updated in place.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn metrics_step<'py>(
    py: Python<'py>,
    position: &Bound<'py, PyAny>,
    waypoint_index: &Bound<'py, PyAny>,
    done: &Bound<'py, PyAny>,
    gap: &Bound<'py, PyAny>,
    runs: Option<Vec<i64>>,
    last: &Bound<'py, PyAny>,
    path: &Bound<'py, PyAny>,
    best: &Bound<'py, PyAny>,
    last_progress: &Bound<'py, PyAny>,
    reached: &Bound<'py, PyAny>,
    was_done: &Bound<'py, PyAny>,
    done_time: &Bound<'py, PyAny>,
    time: f64,
    progress: f64,
) -> PyResult<()> {
    let shape = last
        .cast::<PyArrayDyn<f64>>()
        .map_err(|_| bad(py, "last", "must be a float64 ndarray"))?
        .shape()
        .to_vec();
    let [b, n, d] = shape[..] else {
        return Err(bad(py, "last", format!("must be (B, N, D), got {shape:?}")));
    };
    let a = gap
        .cast::<PyArrayDyn<f64>>()
        .map_err(|_| bad(py, "gap", "must be a float64 ndarray"))?
        .shape()
        .first()
        .copied()
        .unwrap_or(0);
    let rows = active_runs(py, runs, a, b)?;
    if d > 3 {
        return Err(bad(py, "last", format!("D must be at most 3, got {d}")));
    }
    // The state arrays hold the active worlds' rows (A, ...) or all (B, ...).
    let full = position
        .cast::<PyArrayDyn<f64>>()
        .map_err(|_| bad(py, "position", "must be a float64 ndarray"))?
        .shape()
        .first()
        .copied()
        == Some(b)
        && a != b;
    let sb = if full { b } else { a };
    let pos = ro::<f64>(py, position, "position", &[sb, n, d])?;
    let index = ro::<i64>(py, waypoint_index, "waypoint_index", &[sb, n])?;
    let dn = ro::<bool>(py, done, "done", &[sb, n])?;
    let gap = ro::<f64>(py, gap, "gap", &[a, n])?;
    let mut last = rw::<f64>(py, last, "last", &[b, n, d])?;
    let mut path = rw::<f64>(py, path, "path", &[b, n])?;
    let mut best = rw::<f64>(py, best, "best", &[b, n])?;
    let mut lp = rw::<f64>(py, last_progress, "last_progress", &[b, n])?;
    let mut reached = rw::<i64>(py, reached, "reached", &[b, n])?;
    let mut was = rw::<bool>(py, was_done, "was_done", &[b, n])?;
    let mut dt = rw::<f64>(py, done_time, "done_time", &[b, n])?;
    let (pos, index, dn, gap) = (
        pos.as_slice()?,
        index.as_slice()?,
        dn.as_slice()?,
        gap.as_slice()?,
    );
    let (last, path, best) = (
        last.as_slice_mut()?,
        path.as_slice_mut()?,
        best.as_slice_mut()?,
    );
    let (lp, reached) = (lp.as_slice_mut()?, reached.as_slice_mut()?);
    let (was, dtime) = (was.as_slice_mut()?, dt.as_slice_mut()?);
    py.detach(|| {
        catch_panic(
            "metrics_step",
            AssertUnwindSafe(|| {
                for (ai, &bw) in rows.iter().enumerate() {
                    let sr = if full { bw } else { ai };
                    let (s, e) = (bw * n, (bw + 1) * n);
                    let (ss, se) = (sr * n, (sr + 1) * n);
                    let p = &pos[ss * d..se * d];
                    let (ix, dn, g) = (&index[ss..se], &dn[ss..se], &gap[ai * n..(ai + 1) * n]);
                    let one = |i: usize, (l, pa, be, lpi, re, wa, dti): MetricTuple<'_>| {
                        metric(
                            &p[i * d..(i + 1) * d],
                            ix[i],
                            dn[i],
                            g[i],
                            time,
                            progress,
                            MetricRow {
                                last: l,
                                path: pa,
                                best: be,
                                last_progress: lpi,
                                reached: re,
                                done: wa,
                                done_time: dti,
                            },
                        )
                    };
                    let it = (
                        &mut last[s * d..e * d],
                        &mut path[s..e],
                        &mut best[s..e],
                        &mut lp[s..e],
                        &mut reached[s..e],
                        &mut was[s..e],
                        &mut dtime[s..e],
                    );
                    if n > PAR_AGENTS {
                        it.0.par_chunks_mut(d)
                            .zip(it.1.par_iter_mut().zip(it.2.par_iter_mut()))
                            .zip(it.3.par_iter_mut().zip(it.4.par_iter_mut()))
                            .zip(it.5.par_iter_mut().zip(it.6.par_iter_mut()))
                            .enumerate()
                            .for_each(|(i, (((l, (pa, be)), (lpi, re)), (wa, dti)))| {
                                one(i, (l, pa, be, lpi, re, wa, dti))
                            });
                    } else {
                        it.0.chunks_mut(d)
                            .zip(it.1.iter_mut().zip(it.2.iter_mut()))
                            .zip(it.3.iter_mut().zip(it.4.iter_mut()))
                            .zip(it.5.iter_mut().zip(it.6.iter_mut()))
                            .enumerate()
                            .for_each(|(i, (((l, (pa, be)), (lpi, re)), (wa, dti)))| {
                                one(i, (l, pa, be, lpi, re, wa, dti))
                            });
                    }
                }
            }),
        )
    })
}

/// `_native.preferred_velocity(position, waypoint, speed, arrival_time=None,
/// idle=None)`: `iavoid.agents.preferred_velocity` (eq. 6.4) for positions
/// and waypoints `(..., D)` and speeds `(...)`, zero for the `idle` agents:
/// the same operations, the same bits.
#[pyfunction]
#[pyo3(signature = (position, waypoint, speed, arrival_time=None, idle=None))]
pub fn preferred_velocity<'py>(
    py: Python<'py>,
    position: &Bound<'py, PyAny>,
    waypoint: &Bound<'py, PyAny>,
    speed: &Bound<'py, PyAny>,
    arrival_time: Option<f64>,
    idle: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let p = float_array(position, "position")?;
    let w = float_array(waypoint, "waypoint")?;
    let sp = float_array(speed, "speed")?;
    let Some((&d, lead)) = p.shape.split_last() else {
        return Err(bad(py, "position", "must have at least one axis"));
    };
    if w.shape != p.shape {
        return Err(bad(
            py,
            "waypoint",
            format!(
                "must have the positions' shape {:?}, got {:?}",
                p.shape, w.shape
            ),
        ));
    }
    if sp.shape != lead {
        return Err(bad(
            py,
            "speed",
            format!("must have shape {lead:?}, got {:?}", sp.shape),
        ));
    }
    let idle = match idle {
        Some(i) => {
            let (v, shape) = bool_array(i, "idle")?;
            if shape != lead {
                return Err(bad(
                    py,
                    "idle",
                    format!("must have shape {lead:?}, got {shape:?}"),
                ));
            }
            Some(v)
        }
        None => None,
    };
    if d > 3 {
        return Err(bad(py, "position", format!("D must be at most 3, got {d}")));
    }
    let rows: usize = lead.iter().product();
    let mut out = vec![0.0f64; rows * d];
    let (pd, wd, sd): (&[f64], &[f64], &[f64]) = (&p.data, &w.data, &sp.data);
    let idle: Option<&[bool]> = idle.as_deref().map(|v| &**v);
    py.detach(|| {
        catch_panic(
            "preferred_velocity",
            AssertUnwindSafe(|| {
                for (i, o) in out.chunks_mut(d.max(1)).enumerate().take(rows) {
                    let mut delta = [0.0f64; 3];
                    for k in 0..d {
                        delta[k] = wd[i * d + k] - pd[i * d + k];
                    }
                    let dist = row_norm(&delta[..d]);
                    let mut s = sd[i];
                    if let Some(t) = arrival_time {
                        let r = dist / t;
                        // numpy's minimum (NaN kept).
                        s = if s.is_nan() || r.is_nan() {
                            f64::NAN
                        } else if r < s {
                            r
                        } else {
                            s
                        };
                    }
                    let scale = if dist > 0.0 { s / dist } else { 0.0 };
                    let still = idle.is_some_and(|m| m[i]);
                    for (k, ok) in o.iter_mut().enumerate() {
                        *ok = if still { 0.0 } else { delta[k] * scale };
                    }
                }
            }),
        )
    })?;
    PyArray1::from_vec(py, out).reshape(p.shape.clone())
}

/// Register the functions on `iavoid._native`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(agents_step, m)?)?;
    m.add_function(wrap_pyfunction!(metrics_step, m)?)?;
    m.add_function(wrap_pyfunction!(preferred_velocity, m)?)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn remainder_is_numpys() {
        // numpy: np.remainder(-1.0, 3.0) == 2.0, (1.0, -3.0) == -2.0,
        // (-0.0, 2.0) == 0.0, (6.0, 3.0) == 0.0, (-6.0, -3.0) == -0.0.
        assert_eq!(remainder(-1.0, 3.0), 2.0);
        assert_eq!(remainder(1.0, -3.0), -2.0);
        assert!(remainder(-0.0, 2.0).to_bits() == 0.0f64.to_bits());
        assert!(remainder(-6.0, -3.0).to_bits() == (-0.0f64).to_bits());
        assert!((wrap(1.5 * PI) + 0.5 * PI).abs() < 1e-15);
    }

    #[test]
    fn clip_keeps_numpys_ties() {
        assert!(clip(0.0, -0.0, 0.0).to_bits() == 0.0f64.to_bits());
        assert_eq!(clip(5.0, -1.0, 1.0), 1.0);
        assert!(clip(f64::NAN, -1.0, 1.0).is_nan());
    }
}
