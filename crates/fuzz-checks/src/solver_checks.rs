//! Solver invariants through the public batch API.
//!
//! The fuzzer's bytes choose the method's parameters, the sizes (B ≤ 2
//! worlds, N ≤ 5 agents, K ≤ 4 slots), a magnitude class for every number
//! (≤ 1e3, ≤ 1e150, or the whole `f64` range) and the arrays, then call
//! [`avoid_observations`] or [`avoid_world`]. Invariants:
//!
//! * valid input (by construction) → `Ok`; every velocity finite with
//!   `‖v‖ ≤ max_speed + 1e-9·max(1, max_speed)`; the diagnostics arrays have
//!   one entry per agent;
//! * observation API: reversing the agents reverses the output bitwise (no
//!   state leaks between agents through the per-thread scratch);
//! * one planted fault (NaN, ±inf, `lower > upper`, a non-positive radius, a
//!   negative speed or neighbour radius, a bad `neighbor_dist`) → `Err` naming
//!   that argument and the planted element's index, except in a slot the mask
//!   leaves out, which must be ignored (`Ok`, as valid input);
//! * parameters: a valid value is accepted, an invalid one rejected by
//!   `Solver::new`; obstacles: `Obstacles::new` accepts exactly the polygons
//!   with ≥ 2 finite vertices and no zero-length edge.
//!
//! Hangs are caught by libFuzzer's `-timeout`.

use crate::bytes::Bytes;
use iavoid::batch::{
    avoid_observations, avoid_world, unravel, DecisionBatch, Dims, ObservationBuffers, WorldBatch,
};
use iavoid::error::InvalidArgument;
use iavoid::method::{Method, Solver};
use iavoid::orca::Obstacles;
use iavoid::params::ParamValue;

/// One fuzz target per solver family.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// VO / RVO / HRVO in 2D (the kind is fuzzed).
    Vo2,
    /// VO / RVO / HRVO kinds in 3D.
    Vo3,
    /// ORCA 2D without obstacles.
    Orca2,
    /// ORCA 2D with static polygon obstacles.
    Orca2Obstacles,
    /// ORCA 3D.
    Orca3,
    /// Vector Sharing, 2D or 3D.
    Vs,
    /// Interval Avoidance, 2D or 3D.
    Ia,
}

impl Target {
    /// The fuzz target's (and regression directory's) name.
    pub fn name(self) -> &'static str {
        match self {
            Target::Vo2 => "solver_vo2",
            Target::Vo3 => "solver_vo3",
            Target::Orca2 => "solver_orca2",
            Target::Orca2Obstacles => "solver_orca2_obstacles",
            Target::Orca3 => "solver_orca3",
            Target::Vs => "solver_vs",
            Target::Ia => "solver_ia",
        }
    }
}

/// Magnitude classes: everyday numbers, the "huge" 1e150, anything.
const LIMITS: [f64; 3] = [1e3, 1e150, f64::MAX];

/// A float parameter: usually valid (finite, > 0, or ≥ 0 with `zero_ok`).
fn float_param(r: &mut Bytes<'_>, zero_ok: bool) -> (ParamValue, bool) {
    let mut x = r.f64();
    if r.below(8) != 0 {
        x = x.abs();
        if !(x.is_finite() && x > 0.0) {
            x = 0.25;
        }
    }
    let valid = x.is_finite() && (x > 0.0 || (zero_ok && x == 0.0));
    (ParamValue::Float(x), valid)
}

/// A string choice among `options`, or (rarely) a bad one.
fn choice_param(r: &mut Bytes<'_>, options: &[&str]) -> (ParamValue, bool) {
    let i = r.below(options.len() * 8 + 1);
    if i == options.len() * 8 {
        (ParamValue::Str("bogus".into()), false)
    } else {
        (ParamValue::Str(options[i % options.len()].into()), true)
    }
}

fn read_params(method: Method, r: &mut Bytes<'_>) -> (Vec<(String, ParamValue)>, bool) {
    let mut out = Vec::new();
    let mut all_valid = true;
    let mut push = |name: &str, (v, ok): (ParamValue, bool)| {
        all_valid &= ok;
        out.push((name.to_string(), v));
    };
    match method {
        Method::Vo | Method::Rvo | Method::Hrvo => {
            if r.flag() {
                push("kind", choice_param(r, &["vo", "rvo", "hrvo"]));
            }
            if r.flag() {
                push("fallback", choice_param(r, &["least_penetration", "stop"]));
            }
            if r.flag() {
                push("dt", float_param(r, false));
            }
        }
        Method::Orca => {
            for name in ["time_horizon", "time_horizon_obst", "dt"] {
                if r.flag() {
                    push(name, float_param(r, false));
                }
            }
        }
        Method::Vs | Method::Ia => {
            let flags = r.u8();
            let set = |k: u32| flags & (1 << k) != 0;
            if set(0) {
                push("safety_factor", float_param(r, true));
            }
            if set(1) {
                push(
                    "share",
                    choice_param(r, &["thesis", "speed", "half", "full"]),
                );
            }
            if set(2) {
                push(
                    "selection",
                    choice_param(r, &["mid", "pass_right", "pass_left"]),
                );
            }
            if set(3) {
                push(
                    "region",
                    choice_param(r, &["heading", "position", "velocity"]),
                );
            }
            if set(4) {
                push(
                    "side",
                    choice_param(r, &["selection", "estimate", "right", "left"]),
                );
            }
            if set(5) {
                push("tau_max", float_param(r, false));
            }
            if set(6) {
                push("dt", float_param(r, false));
            }
            if set(7) {
                let v = if r.flag() {
                    (ParamValue::Str("none".into()), true)
                } else {
                    float_param(r, false)
                };
                push("max_accel", v);
            }
            let more = r.u8();
            if more & 1 != 0 {
                push("clip_resolution", (ParamValue::Bool(more & 2 != 0), true));
            }
            if more & 4 != 0 {
                push("hold", (ParamValue::Bool(more & 8 != 0), true));
            }
            if method == Method::Vs && more & 16 != 0 {
                push("combine", choice_param(r, &["nearest", "min_deviation"]));
            }
        }
    }
    (out, all_valid)
}

/// Polygons with up to 3 × 5 vertices; whether `Obstacles::new` must accept.
fn read_polygons(r: &mut Bytes<'_>, limit: f64) -> (Vec<Vec<[f64; 2]>>, bool) {
    let count = 1 + r.below(3);
    let mut valid = true;
    let polys: Vec<Vec<[f64; 2]>> = (0..count)
        .map(|_| {
            let n = r.below(6);
            let scale = limit.min(1e3 * (1.0 + f64::from(r.u8())));
            let p: Vec<[f64; 2]> = (0..n)
                .map(|_| {
                    if r.below(32) == 0 {
                        [r.f64(), r.f64()] // occasionally anything, NaN included
                    } else {
                        [r.finite(scale), r.finite(scale)]
                    }
                })
                .collect();
            let finite = p.iter().all(|q| q[0].is_finite() && q[1].is_finite());
            let edges_ok = (0..n).all(|i| {
                let (a, b) = (p[i], p[(i + 1) % n]);
                !(b[0] - a[0] == 0.0 && b[1] - a[1] == 0.0)
            });
            valid &= n >= 2 && finite && edges_ok;
            p
        })
        .collect();
    (polys, valid)
}

/// An interval `[lo, hi]` within `±limit` (often degenerate).
fn read_pair(r: &mut Bytes<'_>, limit: f64, lower_zero: bool) -> [f64; 2] {
    let mut a = r.finite(limit);
    let mut b = if r.flag() { a } else { r.finite(limit) };
    if lower_zero {
        a = a.abs();
        b = b.abs();
    }
    [a.min(b), a.max(b)]
}

fn pairs(r: &mut Bytes<'_>, n: usize, limit: f64, lower_zero: bool) -> Vec<f64> {
    (0..n)
        .flat_map(|_| read_pair(r, limit, lower_zero))
        .collect()
}

fn values(r: &mut Bytes<'_>, n: usize, limit: f64) -> Vec<f64> {
    (0..n).map(|_| r.finite(limit)).collect()
}

fn radii(r: &mut Bytes<'_>, n: usize, limit: f64) -> Vec<f64> {
    (0..n)
        .map(|_| match r.non_negative(limit) {
            0.0 => 0.5,
            x => x,
        })
        .collect()
}

/// The observation arrays, owned.
type Obs = ObservationBuffers;

/// Valid observations of `dims` from the fuzzer's bytes.
fn read_obs(r: &mut Bytes<'_>, dims: Dims, limit: f64, with_position: bool) -> Obs {
    let (bn, d) = (dims.worlds * dims.agents, dims.dim);
    let bnk = bn * dims.slots;
    Obs {
        dims,
        velocity: pairs(r, bn * d, limit, false),
        pref_velocity: values(r, bn * d, limit),
        rel_position: pairs(r, bnk * d, limit, false),
        rel_velocity: pairs(r, bnk * d, limit, false),
        neighbor_radius: pairs(r, bnk, limit, true),
        mask: (0..bnk).map(|_| r.below(4) != 0).collect(),
        position: with_position.then(|| values(r, bn * d, limit)),
        // Any finite direction: the IA guard's turn-limited fan.
        heading: r.flag().then(|| values(r, bn * d, limit)),
        radius: radii(r, bn, limit),
        max_speed: (0..bn).map(|_| r.non_negative(limit)).collect(),
    }
}

/// The same agents in reverse order (over the flat B·N axis).
fn reversed(o: &Obs) -> Obs {
    let (bn, k, d) = (o.dims.worlds * o.dims.agents, o.dims.slots, o.dims.dim);
    let rev = |v: &[f64], per: usize| -> Vec<f64> {
        (0..bn)
            .rev()
            .flat_map(|i| v[i * per..(i + 1) * per].iter().copied())
            .collect()
    };
    let mask: Vec<bool> = (0..bn)
        .rev()
        .flat_map(|i| o.mask[i * k..(i + 1) * k].iter().copied())
        .collect();
    Obs {
        dims: o.dims,
        velocity: rev(&o.velocity, 2 * d),
        pref_velocity: rev(&o.pref_velocity, d),
        rel_position: rev(&o.rel_position, 2 * k * d),
        rel_velocity: rev(&o.rel_velocity, 2 * k * d),
        neighbor_radius: rev(&o.neighbor_radius, 2 * k),
        mask,
        position: o.position.as_ref().map(|p| rev(p, d)),
        heading: o.heading.as_ref().map(|h| rev(h, d)),
        radius: rev(&o.radius, 1),
        max_speed: rev(&o.max_speed, 1),
    }
}

/// A planted fault: argument, flat element index (into the argument's flat
/// array), and whether validation must report it (false in an unmasked slot).
struct Fault {
    name: &'static str,
    flat: usize,
    shape: Vec<usize>,
    reported: bool,
}

fn bad_float(r: &mut Bytes<'_>) -> f64 {
    [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][r.below(3)]
}

/// Plant one fault in a box array: a non-finite bound, or `lower > upper`
/// (reported at the lower bound). Returns the reported flat index.
fn plant_in_pairs(r: &mut Bytes<'_>, v: &mut [f64]) -> Option<usize> {
    if v.is_empty() {
        return None;
    }
    let pair = r.below(v.len() / 2);
    if r.flag() {
        let at = 2 * pair + usize::from(r.flag());
        v[at] = bad_float(r);
        // A NaN/inf lower bound is reported there even if the upper is bad too.
        Some(at)
    } else {
        v[2 * pair] = 1.0;
        v[2 * pair + 1] = -1.0;
        Some(2 * pair)
    }
}

fn plant_observation_fault(r: &mut Bytes<'_>, o: &mut Obs) -> Option<Fault> {
    let Dims {
        worlds: b,
        agents: n,
        slots: k,
        dim: d,
    } = o.dims;
    let which = r.below(9);
    let slot_of = |flat: usize, per_slot: usize| flat / per_slot;
    let (name, flat, shape, masked): (&'static str, usize, Vec<usize>, bool) = match which {
        0 => (
            "velocity",
            plant_in_pairs(r, &mut o.velocity)?,
            vec![b, n, d, 2],
            true,
        ),
        1 => {
            if o.pref_velocity.is_empty() {
                return None;
            }
            let at = r.below(o.pref_velocity.len());
            o.pref_velocity[at] = bad_float(r);
            ("pref_velocity", at, vec![b, n, d], true)
        }
        2 | 3 => {
            let (name, v) = if which == 2 {
                ("rel_position", &mut o.rel_position)
            } else {
                ("rel_velocity", &mut o.rel_velocity)
            };
            let at = plant_in_pairs(r, v)?;
            (name, at, vec![b, n, k, d, 2], o.mask[slot_of(at, 2 * d)])
        }
        4 => {
            if o.neighbor_radius.is_empty() {
                return None;
            }
            let at = if r.flag() {
                plant_in_pairs(r, &mut o.neighbor_radius)?
            } else {
                // A negative lower bound (upper kept ≥ lower).
                let pair = r.below(o.neighbor_radius.len() / 2);
                o.neighbor_radius[2 * pair] = -1.0;
                2 * pair
            };
            (
                "neighbor_radius",
                at,
                vec![b, n, k, 2],
                o.mask[slot_of(at, 2)],
            )
        }
        5 => {
            let p = o.position.as_mut()?;
            if p.is_empty() {
                return None;
            }
            let at = r.below(p.len());
            p[at] = bad_float(r);
            ("position", at, vec![b, n, d], true)
        }
        6 | 7 => {
            let (name, v) = if which == 6 {
                ("radius", &mut o.radius)
            } else {
                ("max_speed", &mut o.max_speed)
            };
            if v.is_empty() {
                return None;
            }
            let at = r.below(v.len());
            v[at] = if r.flag() {
                bad_float(r)
            } else if which == 6 {
                -f64::from(r.u8() & 1) // 0 or -1
            } else {
                -1.0
            };
            (name, at, vec![b, n], true)
        }
        _ => return None,
    };
    Some(Fault {
        name,
        flat,
        shape,
        reported: masked,
    })
}

/// `‖v‖` without overflow.
fn speed(v: &[f64]) -> f64 {
    let scale = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if scale == 0.0 || !scale.is_finite() {
        return scale;
    }
    scale * v.iter().map(|x| (x / scale).powi(2)).sum::<f64>().sqrt()
}

/// The first violated output invariant, if any.
fn output_fault(out: &DecisionBatch, max_speed: &[f64], dim: usize) -> Option<String> {
    let agents = max_speed.len();
    let lengths = [
        out.velocity.len() == agents * dim,
        out.threats.len() == agents,
        out.threats_skipped.len() == agents,
        out.region_empty.len() == agents,
    ];
    if lengths.contains(&false) {
        return Some(format!("output lengths wrong for {agents} agents: {out:?}"));
    }
    for (i, v) in out.velocity.chunks(dim).enumerate() {
        if !v.iter().all(|x| x.is_finite()) {
            return Some(format!("agent {i} velocity {v:?} not finite"));
        }
        let (s, limit) = (speed(v), max_speed[i]);
        if s > limit + 1e-9 * limit.max(1.0) {
            return Some(format!(
                "agent {i} speed {s:e} exceeds max_speed {limit:e} (velocity {v:?})"
            ));
        }
    }
    None
}

/// Run `f`, turning a panic into one that carries the decoded input.
fn no_panic<T>(what: &str, input: &dyn std::fmt::Debug, f: impl FnOnce() -> T) -> T {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(t) => t,
        Err(p) => {
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            panic!("{what}: solver panicked: {msg}\ninput: {input:?}")
        }
    }
}

fn expect_fault(res: Result<DecisionBatch, InvalidArgument>, fault: &Fault, what: &str) {
    match res {
        Ok(_) => panic!(
            "{what}: planted fault in {} at {} not reported",
            fault.name, fault.flat
        ),
        Err(e) => {
            assert_eq!(e.name, fault.name, "{what}: wrong argument in {e}");
            assert_eq!(
                e.index,
                Some(unravel(fault.flat, &fault.shape)),
                "{what}: wrong index in {e}"
            );
        }
    }
}

/// What a case runs, for failure messages: the solver and any obstacles.
struct Setup<'a> {
    solver: &'a Solver,
    obstacles: &'a Obstacles,
    polygons: &'a [Vec<[f64; 2]>],
}

fn run_observations(
    setup: &Setup<'_>,
    r: &mut Bytes<'_>,
    dims: Dims,
    limit: f64,
    need_position: bool,
) {
    let (solver, obstacles) = (setup.solver, setup.obstacles);
    let with_position = need_position || r.flag();
    let mut o = read_obs(r, dims, limit, with_position);
    let fault = if r.below(8) == 0 {
        plant_observation_fault(r, &mut o)
    } else {
        None
    };
    let what = format!(
        "avoid_observations({solver:?}, {dims:?}, obstacles {:?})",
        setup.polygons
    );
    let res = no_panic(&what, &o, || {
        avoid_observations(solver, &o.batch(), obstacles)
    });
    if let Some(f) = fault.as_ref().filter(|f| f.reported) {
        expect_fault(res, f, &what);
        return;
    }
    let out = res.unwrap_or_else(|e| panic!("{what}: valid input rejected: {e}\ninput: {o:?}"));
    if let Some(f) = output_fault(&out, &o.max_speed, dims.dim) {
        panic!("{what}: {f}\ninput: {o:?}");
    }
    // Agent order must not matter (results are per agent, scratch reused).
    let reversed = reversed(&o);
    let rev = no_panic(&what, &reversed, || {
        avoid_observations(solver, &reversed.batch(), obstacles)
    })
    .unwrap_or_else(|e| panic!("{what}: reversed input rejected: {e}"));
    let d = dims.dim;
    let total = dims.worlds * dims.agents;
    for i in 0..total {
        let j = total - 1 - i;
        let (a, b) = (
            &out.velocity[i * d..(i + 1) * d],
            &rev.velocity[j * d..(j + 1) * d],
        );
        let same = a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
        assert!(
            same,
            "{what}: agent {i} gives {a:?} in order, {b:?} reversed\ninput: {o:?}"
        );
        assert_eq!(
            out.threats[i], rev.threats[j],
            "{what}: threats of agent {i} depend on order"
        );
    }
}

fn run_world(setup: &Setup<'_>, r: &mut Bytes<'_>, dims: Dims, limit: f64) {
    let (solver, obstacles) = (setup.solver, setup.obstacles);
    let Dims {
        worlds: b,
        agents: n,
        dim: d,
        ..
    } = dims;
    let mut positions = values(r, b * n * d, limit);
    let mut velocities = values(r, b * n * d, limit);
    let mut pref = values(r, b * n * d, limit);
    let mut radius = radii(r, b * n, limit);
    let mut max_speed: Vec<f64> = (0..b * n).map(|_| r.non_negative(limit)).collect();
    let mut neighbor_dist = if r.below(8) == 0 {
        f64::INFINITY
    } else {
        r.non_negative(limit)
    };
    let max_neighbors = r.below(6);
    let mut fault: Option<(&'static str, Option<Vec<usize>>)> = None;
    if r.below(8) == 0 {
        let which = r.below(6);
        let bad = bad_float(r);
        let arrays: [(&'static str, &mut Vec<f64>, Vec<usize>); 5] = [
            ("positions", &mut positions, vec![b, n, d]),
            ("velocities", &mut velocities, vec![b, n, d]),
            ("pref_velocities", &mut pref, vec![b, n, d]),
            ("radius", &mut radius, vec![b, n]),
            ("max_speed", &mut max_speed, vec![b, n]),
        ];
        if which == 5 {
            neighbor_dist = if r.flag() { f64::NAN } else { -1.0 };
            fault = Some(("neighbor_dist", None));
        } else if let Some((name, v, shape)) = arrays.into_iter().nth(which) {
            if !v.is_empty() {
                let at = r.below(v.len());
                v[at] = bad;
                fault = Some((name, Some(unravel(at, &shape))));
            }
        }
    }
    let world = WorldBatch {
        dims,
        positions: &positions,
        velocities: &velocities,
        pref_velocities: &pref,
        radius: &radius,
        max_speed: &max_speed,
        neighbor_dist,
        max_neighbors,
    };
    let what = format!(
        "avoid_world({solver:?}, {dims:?}, nd {neighbor_dist}, k {max_neighbors}, obstacles {:?})",
        setup.polygons
    );
    let res = no_panic(&what, &world, || avoid_world(solver, &world, obstacles));
    match fault {
        Some((name, index)) => match res {
            Ok(_) => panic!("{what}: planted fault in {name} not reported"),
            Err(e) => {
                assert_eq!(e.name, name, "{what}: wrong argument in {e}");
                assert_eq!(e.index, index, "{what}: wrong index in {e}");
            }
        },
        None => {
            let out = res
                .unwrap_or_else(|e| panic!("{what}: valid input rejected: {e}\ninput: {world:?}"));
            if let Some(f) = output_fault(&out, &max_speed, d) {
                panic!("{what}: {f}\ninput: {world:?}");
            }
        }
    }
}

/// Decode one case for `target` from `data` and check every invariant above.
pub fn check_solver(target: Target, data: &[u8]) {
    let mut r = Bytes::new(data);
    let limit = LIMITS[r.below(LIMITS.len())];
    let (method, dim) = match target {
        Target::Vo2 => (Method::Vo, 2),
        Target::Vo3 => (Method::Vo, 3),
        Target::Orca2 | Target::Orca2Obstacles => (Method::Orca, 2),
        Target::Orca3 => (Method::Orca, 3),
        Target::Vs => (Method::Vs, 2 + usize::from(r.flag())),
        Target::Ia => (Method::Ia, 2 + usize::from(r.flag())),
    };
    let (params, params_valid) = read_params(method, &mut r);
    let solver = match Solver::new(method, &params) {
        Ok(s) => {
            assert!(params_valid, "invalid parameters accepted: {params:?}");
            s
        }
        Err(e) => {
            assert!(!params_valid, "valid parameters rejected: {params:?}: {e}");
            return;
        }
    };
    let (polygons, obstacles) = if target == Target::Orca2Obstacles {
        let (polys, valid) = read_polygons(&mut r, limit);
        match Obstacles::new(&polys) {
            Ok(o) => {
                assert!(valid, "invalid obstacles accepted: {polys:?}");
                (polys, o)
            }
            Err(e) => {
                assert!(!valid, "valid obstacles rejected: {polys:?}: {e}");
                assert_eq!(e.name, "obstacles");
                return;
            }
        }
    } else {
        (Vec::new(), Obstacles::empty())
    };
    let dims = Dims {
        worlds: 1 + r.below(2),
        agents: r.below(6),
        slots: r.below(5),
        dim,
    };
    let setup = Setup {
        solver: &solver,
        obstacles: &obstacles,
        polygons: &polygons,
    };
    if r.flag() {
        run_world(&setup, &mut r, dims, limit);
    } else {
        let need_position = target == Target::Orca2Obstacles;
        run_observations(&setup, &mut r, dims, limit, need_position);
    }
}
