//! Running a solver over every agent of `B` independent worlds.
//!
//! Two entry points share one solver core per method:
//! * [`avoid_observations`]: each agent's own (noisy) view of its neighbours,
//!   as interval boxes (the observation API);
//! * [`avoid_world`]: the true world state; neighbours are searched here and
//!   turned into exact (degenerate) observations.
//!
//! Both are two-phase: every decision reads only the inputs, and each agent
//! writes only its own output slot, so results do not depend on agent order or
//! on the number of threads. Arrays are flat, row-major (C order), `f64`.

use crate::agent::{BoxAgent, BoxNeighbor, Decision, PointAgent, PointNeighbor, Vector};
use crate::error::InvalidArgument;
use crate::ia::{self, Explanation, IaScratch};
use crate::method::Solver;
use crate::neighbors::NeighborIndex;
use crate::orca::{self, Obstacles, OrcaScratch};
use crate::vo::{self, VoScratch};
use crate::vs::{self, VsScratch};
use iavoid_interval::{IVec, Interval};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Agents per parallel task: large enough to amortise scratch set-up,
/// small enough to balance two cores on small worlds.
const CHUNK: usize = 128;

/// Array sizes: `worlds` (B), `agents` (N), neighbour `slots` (K), `dim` (D).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dims {
    /// Number of independent worlds (B).
    pub worlds: usize,
    /// Agents per world (N).
    pub agents: usize,
    /// Neighbour slots per agent (K); unused by [`avoid_world`].
    pub slots: usize,
    /// Spatial dimension (2 or 3).
    pub dim: usize,
}

/// The observation API's inputs (see the Python `iavoid.Observations`).
/// Interval arrays carry `[lower, upper]` in a trailing axis of length 2.
#[derive(Clone, Copy, Debug)]
pub struct ObservationBatch<'a> {
    /// Sizes.
    pub dims: Dims,
    /// Own velocity box, `B·N·D·2`.
    pub velocity: &'a [f64],
    /// Preferred velocity, `B·N·D`.
    pub pref_velocity: &'a [f64],
    /// Neighbour position relative to the agent, `B·N·K·D·2`.
    pub rel_position: &'a [f64],
    /// Neighbour velocity relative to the agent, `B·N·K·D·2`.
    pub rel_velocity: &'a [f64],
    /// Neighbour radius, `B·N·K·2`.
    pub neighbor_radius: &'a [f64],
    /// Which slots hold a neighbour, `B·N·K`. Unmasked slots are never read.
    pub mask: &'a [bool],
    /// Own absolute position `B·N·D`, needed only with static obstacles.
    pub position: Option<&'a [f64]>,
    /// Own radius, `B·N` (> 0).
    pub radius: &'a [f64],
    /// Own speed limit, `B·N` (≥ 0).
    pub max_speed: &'a [f64],
}

/// Owned storage for an [`ObservationBatch`]: the same fields in buffers of
/// any type that views as a slice (`Vec` by default; the Python binding uses
/// pooled buffers), borrowed as a batch by [`ObservationBuffers::batch`].
///
/// ```
/// use iavoid::batch::{avoid_observations, Dims, ObservationBuffers};
/// use iavoid::method::{Method, Solver};
/// use iavoid::orca::Obstacles;
/// let obs: ObservationBuffers = ObservationBuffers {
///     dims: Dims { worlds: 1, agents: 1, slots: 0, dim: 2 },
///     velocity: vec![0.0; 4],
///     pref_velocity: vec![1.0, 0.0],
///     rel_position: vec![], rel_velocity: vec![], neighbor_radius: vec![], mask: vec![],
///     position: None, radius: vec![0.5], max_speed: vec![2.0],
/// };
/// let solver = Solver::new(Method::Vo, &[]).unwrap();
/// let out = avoid_observations(&solver, &obs.batch(), &Obstacles::empty()).unwrap();
/// assert_eq!(out.velocity, vec![1.0, 0.0]);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct ObservationBuffers<F = Vec<f64>, M = Vec<bool>> {
    /// Sizes.
    pub dims: Dims,
    /// See [`ObservationBatch::velocity`].
    pub velocity: F,
    /// See [`ObservationBatch::pref_velocity`].
    pub pref_velocity: F,
    /// See [`ObservationBatch::rel_position`].
    pub rel_position: F,
    /// See [`ObservationBatch::rel_velocity`].
    pub rel_velocity: F,
    /// See [`ObservationBatch::neighbor_radius`].
    pub neighbor_radius: F,
    /// See [`ObservationBatch::mask`].
    pub mask: M,
    /// See [`ObservationBatch::position`].
    pub position: Option<F>,
    /// See [`ObservationBatch::radius`].
    pub radius: F,
    /// See [`ObservationBatch::max_speed`].
    pub max_speed: F,
}

impl<F: AsRef<[f64]>, M: AsRef<[bool]>> ObservationBuffers<F, M> {
    /// The buffers as a borrowed batch.
    pub fn batch(&self) -> ObservationBatch<'_> {
        ObservationBatch {
            dims: self.dims,
            velocity: self.velocity.as_ref(),
            pref_velocity: self.pref_velocity.as_ref(),
            rel_position: self.rel_position.as_ref(),
            rel_velocity: self.rel_velocity.as_ref(),
            neighbor_radius: self.neighbor_radius.as_ref(),
            mask: self.mask.as_ref(),
            position: self.position.as_ref().map(AsRef::as_ref),
            radius: self.radius.as_ref(),
            max_speed: self.max_speed.as_ref(),
        }
    }
}

/// The world-state inputs.
#[derive(Clone, Copy, Debug)]
pub struct WorldBatch<'a> {
    /// Sizes (`slots` is ignored: `max_neighbors` sets it).
    pub dims: Dims,
    /// Positions, `B·N·D`.
    pub positions: &'a [f64],
    /// Velocities, `B·N·D`.
    pub velocities: &'a [f64],
    /// Preferred velocities, `B·N·D`.
    pub pref_velocities: &'a [f64],
    /// Radii, `B·N` (> 0).
    pub radius: &'a [f64],
    /// Speed limits, `B·N` (≥ 0).
    pub max_speed: &'a [f64],
    /// Neighbours are strictly closer than this (centre to centre).
    pub neighbor_dist: f64,
    /// At most this many neighbours, nearest first.
    pub max_neighbors: usize,
}

/// Decisions for every agent, flat over `B·N`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DecisionBatch {
    /// New velocities, `B·N·D`.
    pub velocity: Vec<f64>,
    /// Threats seen per agent.
    pub threats: Vec<u32>,
    /// Threats skipped (not honoured) per agent.
    pub threats_skipped: Vec<u32>,
    /// Whether the agent's feasible region was empty (a fallback ran).
    pub region_empty: Vec<bool>,
}

impl DecisionBatch {
    fn zeros(agents: usize, dim: usize) -> Self {
        DecisionBatch {
            velocity: vec![0.0; agents * dim],
            threats: vec![0; agents],
            threats_skipped: vec![0; agents],
            region_empty: vec![false; agents],
        }
    }
}

fn check_len(name: &str, got: usize, want: usize) -> Result<(), InvalidArgument> {
    if got == want {
        Ok(())
    } else {
        Err(InvalidArgument::new(
            name,
            format!("expected {want} values, got {got}"),
        ))
    }
}

fn check_dims(dims: Dims) -> Result<(), InvalidArgument> {
    if dims.dim != 2 && dims.dim != 3 {
        return Err(InvalidArgument::new(
            "dim",
            format!("dimension must be 2 or 3, got {}", dims.dim),
        ));
    }
    Ok(())
}

/// Whether `bad` holds for any of `values`: a branch-free pass (the compiler
/// vectorises it), so the common all-good case costs ~1 instruction per
/// value; the slow `position` search runs only to name the culprit.
#[inline]
fn any_bad(values: &[f64], bad: impl Fn(f64) -> bool) -> bool {
    values.iter().fold(false, |acc, &x| acc | bad(x))
}

/// First element of `values` that is not finite, as a multi-index into `shape`.
fn first_non_finite(name: &str, values: &[f64], shape: &[usize]) -> Result<(), InvalidArgument> {
    if !any_bad(values, |x| !x.is_finite()) {
        return Ok(());
    }
    match values.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(flat) => Err(InvalidArgument::new(
            name,
            format!("must be finite, got {}", values[flat]),
        )
        .at(unravel(flat, shape))),
    }
}

/// Flat index → multi-index for a row-major `shape`.
pub fn unravel(mut flat: usize, shape: &[usize]) -> Vec<usize> {
    let mut ix = vec![0; shape.len()];
    for (slot, &n) in ix.iter_mut().zip(shape).rev() {
        if n > 0 {
            *slot = flat % n;
            flat /= n;
        }
    }
    ix
}

fn check_agent_params(
    radius: &[f64],
    max_speed: &[f64],
    shape: &[usize],
) -> Result<(), InvalidArgument> {
    let bad_radius = |r: f64| !(r.is_finite() && r > 0.0);
    let bad_speed = |s: f64| !(s.is_finite() && s >= 0.0);
    if !any_bad(radius, bad_radius) && !any_bad(max_speed, bad_speed) {
        return Ok(());
    }
    if let Some(i) = radius.iter().position(|&r| bad_radius(r)) {
        return Err(InvalidArgument::new(
            "radius",
            format!("must be finite and > 0, got {}", radius[i]),
        )
        .at(unravel(i, shape)));
    }
    if let Some(i) = max_speed.iter().position(|&s| bad_speed(s)) {
        return Err(InvalidArgument::new(
            "max_speed",
            format!("must be finite and >= 0, got {}", max_speed[i]),
        )
        .at(unravel(i, shape)));
    }
    Ok(())
}

/// Interval bounds: finite and `lower ≤ upper`, checked only where `keep(box)`.
fn check_boxes(
    name: &str,
    values: &[f64],
    shape: &[usize],
    keep: impl Fn(usize) -> bool,
    per_box: usize,
) -> Result<(), InvalidArgument> {
    for (i, pair) in values.chunks_exact(2).enumerate() {
        if !keep(i / per_box) {
            continue;
        }
        let (lo, hi) = (pair[0], pair[1]);
        if !(lo.is_finite() && hi.is_finite()) {
            let bad = if lo.is_finite() { 2 * i + 1 } else { 2 * i };
            return Err(
                InvalidArgument::new(name, format!("must be finite, got {}", values[bad]))
                    .at(unravel(bad, shape)),
            );
        }
        if lo > hi {
            return Err(
                InvalidArgument::new(name, format!("lower bound {lo} > upper bound {hi}"))
                    .at(unravel(2 * i, shape)),
            );
        }
    }
    Ok(())
}

impl ObservationBatch<'_> {
    /// Check sizes, finiteness, `lower ≤ upper` (masked slots only) and the
    /// agent parameters. Errors name the argument and the first bad index.
    pub fn validate(&self) -> Result<(), InvalidArgument> {
        let Dims {
            worlds: b,
            agents: n,
            slots: k,
            dim: d,
        } = self.dims;
        check_dims(self.dims)?;
        check_len("velocity", self.velocity.len(), b * n * d * 2)?;
        check_len("pref_velocity", self.pref_velocity.len(), b * n * d)?;
        check_len("rel_position", self.rel_position.len(), b * n * k * d * 2)?;
        check_len("rel_velocity", self.rel_velocity.len(), b * n * k * d * 2)?;
        check_len("neighbor_radius", self.neighbor_radius.len(), b * n * k * 2)?;
        check_len("mask", self.mask.len(), b * n * k)?;
        check_len("radius", self.radius.len(), b * n)?;
        check_len("max_speed", self.max_speed.len(), b * n)?;
        check_boxes("velocity", self.velocity, &[b, n, d, 2], |_| true, 1)?;
        first_non_finite("pref_velocity", self.pref_velocity, &[b, n, d])?;
        let masked = |slot: usize| self.mask[slot];
        check_boxes(
            "rel_position",
            self.rel_position,
            &[b, n, k, d, 2],
            masked,
            d,
        )?;
        check_boxes(
            "rel_velocity",
            self.rel_velocity,
            &[b, n, k, d, 2],
            masked,
            d,
        )?;
        check_boxes(
            "neighbor_radius",
            self.neighbor_radius,
            &[b, n, k, 2],
            masked,
            1,
        )?;
        for (slot, pair) in self.neighbor_radius.chunks_exact(2).enumerate() {
            if self.mask[slot] && pair[0] < 0.0 {
                return Err(InvalidArgument::new(
                    "neighbor_radius",
                    format!("must be >= 0, got {}", pair[0]),
                )
                .at(unravel(2 * slot, &[b, n, k, 2])));
            }
        }
        if let Some(p) = self.position {
            check_len("position", p.len(), b * n * d)?;
            first_non_finite("position", p, &[b, n, d])?;
        }
        check_agent_params(self.radius, self.max_speed, &[b, n])
    }
}

impl WorldBatch<'_> {
    /// Check sizes, finiteness and parameters.
    pub fn validate(&self) -> Result<(), InvalidArgument> {
        let Dims {
            worlds: b,
            agents: n,
            dim: d,
            ..
        } = self.dims;
        check_dims(self.dims)?;
        for (name, v) in [
            ("positions", self.positions),
            ("velocities", self.velocities),
            ("pref_velocities", self.pref_velocities),
        ] {
            check_len(name, v.len(), b * n * d)?;
            first_non_finite(name, v, &[b, n, d])?;
        }
        check_len("radius", self.radius.len(), b * n)?;
        check_len("max_speed", self.max_speed.len(), b * n)?;
        if self.neighbor_dist.is_nan() || self.neighbor_dist < 0.0 {
            return Err(InvalidArgument::new(
                "neighbor_dist",
                format!("must be >= 0, got {}", self.neighbor_dist),
            ));
        }
        check_agent_params(self.radius, self.max_speed, &[b, n])
    }
}

fn vector<const D: usize>(flat: &[f64], i: usize) -> Vector<D> {
    Vector::<D>::from_column_slice(&flat[i * D..(i + 1) * D])
}

fn interval(pair: &[f64]) -> Interval {
    // Validated: finite and lo ≤ hi, so this never yields EMPTY.
    Interval::new(pair[0], pair[1]).unwrap_or(Interval::EMPTY)
}

fn ibox<const D: usize>(flat: &[f64], i: usize) -> IVec<D> {
    IVec::<D>::from_fn(|a, _| interval(&flat[(i * D + a) * 2..(i * D + a) * 2 + 2]))
}

/// Per-thread buffers reused across the agents of a chunk.
#[derive(Default)]
struct Scratch<const D: usize> {
    points: Vec<PointNeighbor<D>>,
    boxes: Vec<BoxNeighbor<D>>,
    slots: Vec<usize>,
    found: Vec<(f64, u32)>,
    orca: OrcaScratch,
    vo: VoScratch,
    vs: VsScratch,
    ia: IaScratch,
}

/// The one dispatch from a configured solver to its core, per dimension.
trait Dispatch<const D: usize> {
    /// On the neighbours in `scratch.points`.
    fn point(
        solver: &Solver,
        agent: &PointAgent<D>,
        obstacles: &Obstacles,
        scratch: &mut Scratch<D>,
    ) -> Decision<D>;

    /// On neighbours produced one by one (a world step's search results):
    /// 2D ORCA consumes them directly, the others from `scratch.points`.
    fn point_from(
        solver: &Solver,
        agent: &PointAgent<D>,
        obstacles: &Obstacles,
        neighbors: impl Iterator<Item = PointNeighbor<D>>,
        s: &mut Scratch<D>,
    ) -> Decision<D> {
        Self::point(solver, agent, obstacles, listed(neighbors, s))
    }
}

/// `scratch` with `neighbors` stored in its `points`.
fn listed<const D: usize>(
    neighbors: impl Iterator<Item = PointNeighbor<D>>,
    scratch: &mut Scratch<D>,
) -> &mut Scratch<D> {
    scratch.points.clear();
    scratch.points.extend(neighbors);
    scratch
}

struct Dim;

impl Dispatch<2> for Dim {
    fn point(
        solver: &Solver,
        agent: &PointAgent<2>,
        obstacles: &Obstacles,
        s: &mut Scratch<2>,
    ) -> Decision<2> {
        match solver {
            Solver::Vo(p) => vo::vo2(agent, &s.points, p, &mut s.vo),
            Solver::Orca(p) => orca::orca2(agent, &s.points, obstacles, p, &mut s.orca),
            Solver::Vs(p) => vs::vs(agent, &s.points, p, &mut s.vs),
            Solver::Ia(p) => ia_on_points(agent, p, s),
        }
    }

    fn point_from(
        solver: &Solver,
        agent: &PointAgent<2>,
        obstacles: &Obstacles,
        neighbors: impl Iterator<Item = PointNeighbor<2>>,
        s: &mut Scratch<2>,
    ) -> Decision<2> {
        match solver {
            Solver::Orca(p) => orca::orca2_from(agent, neighbors, obstacles, p, &mut s.orca),
            _ => Self::point(solver, agent, obstacles, listed(neighbors, s)),
        }
    }
}

impl Dispatch<3> for Dim {
    fn point(
        solver: &Solver,
        agent: &PointAgent<3>,
        _obstacles: &Obstacles,
        s: &mut Scratch<3>,
    ) -> Decision<3> {
        match solver {
            Solver::Vo(p) => vo::vo3(agent, &s.points, p, &mut s.vo),
            Solver::Orca(p) => orca::orca3(agent, &s.points, p, &mut s.orca),
            Solver::Vs(p) => vs::vs(agent, &s.points, p, &mut s.vs),
            Solver::Ia(p) => ia_on_points(agent, p, s),
        }
    }
}

/// IA from exact state: degenerate boxes around the point estimates.
fn ia_on_points<const D: usize>(
    agent: &PointAgent<D>,
    p: &ia::IaParams,
    s: &mut Scratch<D>,
) -> Decision<D> {
    s.boxes.clear();
    s.boxes.extend(s.points.iter().map(|n| BoxNeighbor {
        rel_position: n.rel_position.map(Interval::point),
        rel_velocity: n.rel_velocity.map(Interval::point),
        radius: Interval::point(n.radius),
    }));
    let agent = BoxAgent {
        velocity: agent.velocity.map(Interval::point),
        pref_velocity: agent.pref_velocity,
        radius: agent.radius,
        max_speed: agent.max_speed,
    };
    ia::ia(&agent, &s.boxes, p, &mut s.ia)
}

fn store<const D: usize>(out: &mut DecisionView<'_>, j: usize, d: &Decision<D>) {
    out.velocity[j * D..(j + 1) * D].copy_from_slice(d.velocity.as_slice());
    out.threats[j] = d.threats;
    out.threats_skipped[j] = d.threats_skipped;
    out.region_empty[j] = d.region_empty;
}

/// One chunk's mutable window into a [`DecisionBatch`].
struct DecisionView<'a> {
    velocity: &'a mut [f64],
    threats: &'a mut [u32],
    threats_skipped: &'a mut [u32],
    region_empty: &'a mut [bool],
}

/// Run `decide(agent_index, scratch, out, j)` for every agent in parallel chunks.
fn for_each_agent<const D: usize>(
    out: &mut DecisionBatch,
    decide: impl Fn(usize, &mut Scratch<D>) -> Decision<D> + Sync,
) {
    let total = out.threats.len();
    let views: Vec<DecisionView<'_>> = out
        .velocity
        .chunks_mut(CHUNK * D)
        .zip(out.threats.chunks_mut(CHUNK))
        .zip(out.threats_skipped.chunks_mut(CHUNK))
        .zip(out.region_empty.chunks_mut(CHUNK))
        .map(
            |(((velocity, threats), threats_skipped), region_empty)| DecisionView {
                velocity,
                threats,
                threats_skipped,
                region_empty,
            },
        )
        .collect();
    debug_assert_eq!(views.len(), total.div_ceil(CHUNK));
    let run = |(c, mut view): (usize, DecisionView<'_>)| {
        let mut scratch = Scratch::<D>::default();
        for j in 0..view.threats.len() {
            let d = decide(c * CHUNK + j, &mut scratch);
            store(&mut view, j, &d);
        }
    };
    if parallel(total) {
        views.into_par_iter().enumerate().for_each(run);
    } else {
        views.into_iter().enumerate().for_each(run);
    }
}

/// Whether `agents` decisions are worth handing to the thread pool: not with
/// one thread (a hand-off to the pool costs two context switches, a large
/// share of a small step, and far more on a loaded machine), nor for fewer
/// agents than two chunks.
fn parallel(agents: usize) -> bool {
    agents > CHUNK && rayon::current_num_threads() > 1
}

/// Like [`for_each_agent`], but visiting agents in `order` (a permutation of
/// `0..B·N`): the k-d tree order keeps neighbouring queries on warm cache
/// lines (1.8× faster for 100k randomly numbered agents). Decisions are
/// collected in visiting order (below [`SHORT_STEP`] agents by
/// [`decide_in_order`]) and brought back to index order, serially for small
/// steps, else by a parallel gather through the inverse permutation (a
/// scatter could not be split between threads), so the result is the same
/// as in index order.
fn for_each_agent_in<const D: usize>(
    order: &[usize],
    out: &mut DecisionBatch,
    decide: impl Fn(usize, &mut Scratch<D>) -> Decision<D> + Sync,
) {
    let large = order.len() >= SHORT_STEP;
    let decided: Vec<Decision<D>> = if !parallel(order.len()) {
        let mut scratch = Scratch::<D>::default();
        order.iter().map(|&i| decide(i, &mut scratch)).collect()
    } else if large {
        // Wake-up latency is noise here; rayon's adaptive split balances
        // better and writes the result in place (no serial concatenation).
        let mut decided = Vec::with_capacity(order.len());
        order
            .par_iter()
            .with_min_len(CHUNK)
            .map_init(Scratch::<D>::default, |s, &i| decide(i, s))
            .collect_into_vec(&mut decided);
        decided
    } else {
        decide_in_order(order, &decide)
    };
    if !large {
        let mut view = DecisionView {
            velocity: &mut out.velocity,
            threats: &mut out.threats,
            threats_skipped: &mut out.threats_skipped,
            region_empty: &mut out.region_empty,
        };
        for (d, &i) in decided.iter().zip(order) {
            store(&mut view, i, d);
        }
        return;
    }
    let mut rank = vec![0; order.len()];
    for (k, &i) in order.iter().enumerate() {
        rank[i] = k;
    }
    for_each_agent::<D>(out, |i, _| decided[rank[i]]);
}

/// Steps of fewer agents are short enough (≲ 2 ms on one thread) that thread
/// wake-ups matter: they run [`decide_in_order`], a serial scatter back to
/// index order and [`keep_warm`]; longer ones a plain parallel iterator and
/// a parallel gather (measured: Circle 250 agents on 2 threads 108 → 39 µs
/// per step, 100 000 unchanged; the 10 000-agent step is at the crossover).
const SHORT_STEP: usize = 1 << 13;

/// Bumped when a batch call starts: it ends the pool threads' warm spin
/// ([`keep_warm`]), so no call waits for a spinning thread.
static STEP: AtomicU64 = AtomicU64::new(0);

/// How long pool threads stay awake after a parallel world step, waiting for
/// the next one (as OpenMP runtimes spin before they sleep).
const KEEP_WARM: Duration = Duration::from_micros(1000);

/// A batch call starts: release the threads [`keep_warm`] left spinning.
/// Returns the call's step number.
fn pool_call_begins() -> u64 {
    STEP.fetch_add(1, Ordering::SeqCst) + 1
}

/// After a parallel world step: each pool thread but one spins until the
/// next call starts or [`KEEP_WARM`] passes, instead of going to sleep (see
/// [`decide_in_order`]).
fn keep_warm(step: u64) {
    for _ in 1..rayon::current_num_threads() {
        rayon::spawn(move || {
            let end = Instant::now() + KEEP_WARM;
            while STEP.load(Ordering::Relaxed) == step && Instant::now() < end {
                std::hint::spin_loop();
            }
        });
    }
}

/// `decide` for every agent of `order`, in that order, on the pool threads
/// *and the calling thread*, which claim chunks of [`CHUNK`] agents from a
/// shared counter; each chunk's decisions land in its own slot, so the
/// result does not depend on which thread decided what.
///
/// Why not a parallel iterator: waking an idle thread takes ~0.2 ms on the
/// VMs we measure on (a pool thread started that long after the caller),
/// which is a third of a 2000-agent step. So the caller never sleeps: it
/// starts at once, then spins until the others' chunks are done; and after
/// the step the pool threads spin for up to [`KEEP_WARM`] (or until the next
/// call starts; [`keep_warm`]) instead of sleeping, so a simulation loop's
/// next step finds them awake.
fn decide_in_order<const D: usize>(
    order: &[usize],
    decide: &(impl Fn(usize, &mut Scratch<D>) -> Decision<D> + Sync),
) -> Vec<Decision<D>> {
    let helpers = rayon::current_num_threads().saturating_sub(1);
    let chunks = order.len().div_ceil(CHUNK);
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let exited = AtomicUsize::new(0);
    let slots: Vec<Mutex<Vec<Decision<D>>>> = (0..chunks).map(|_| Mutex::default()).collect();
    let work = || {
        let mut scratch = Scratch::<D>::default();
        loop {
            let c = next.fetch_add(1, Ordering::Relaxed);
            if c >= chunks {
                break;
            }
            let part = &order[c * CHUNK..((c + 1) * CHUNK).min(order.len())];
            let decided: Vec<Decision<D>> = part.iter().map(|&i| decide(i, &mut scratch)).collect();
            // A slot's lock is taken once, by its only writer.
            *slots[c].lock().unwrap_or_else(|p| p.into_inner()) = decided;
            done.fetch_add(1, Ordering::Release);
        }
    };
    /// Counts a helper as gone even when `decide` panics in it (unwinding
    /// runs the drop), so the caller's spin below always ends.
    struct Exit<'a>(&'a AtomicUsize);
    impl Drop for Exit<'_> {
        fn drop(&mut self) {
            self.0.fetch_add(1, Ordering::Release);
        }
    }
    rayon::in_place_scope(|s| {
        for _ in 0..helpers {
            s.spawn(|_| {
                let _exit = Exit(&exited);
                work();
            });
        }
        work();
        while done.load(Ordering::Acquire) < chunks && exited.load(Ordering::Acquire) < helpers {
            std::hint::spin_loop();
        }
    });
    slots
        .into_iter()
        .flat_map(|m| m.into_inner().unwrap_or_else(|p| p.into_inner()))
        .collect()
}

/// Decide for every agent from its observations.
///
/// ```
/// use iavoid::batch::{avoid_observations, Dims, ObservationBatch};
/// use iavoid::method::{Method, Solver};
/// use iavoid::orca::Obstacles;
/// // One world, one agent, no neighbour slot: the preferred velocity is kept.
/// let obs = ObservationBatch {
///     dims: Dims { worlds: 1, agents: 1, slots: 0, dim: 2 },
///     velocity: &[0.0, 0.0, 0.0, 0.0],
///     pref_velocity: &[1.0, 0.0],
///     rel_position: &[], rel_velocity: &[], neighbor_radius: &[], mask: &[],
///     position: None, radius: &[0.5], max_speed: &[2.0],
/// };
/// let solver = Solver::new(Method::Orca, &[]).unwrap();
/// let out = avoid_observations(&solver, &obs, &Obstacles::empty()).unwrap();
/// assert_eq!(out.velocity, vec![1.0, 0.0]);
/// ```
pub fn avoid_observations(
    solver: &Solver,
    obs: &ObservationBatch<'_>,
    obstacles: &Obstacles,
) -> Result<DecisionBatch, InvalidArgument> {
    pool_call_begins();
    obs.validate()?;
    if !obstacles.is_empty() && (obs.position.is_none() || obs.dims.dim != 2) {
        return Err(InvalidArgument::new(
            "obstacles",
            "static obstacles need 2D and the agents' absolute `position`",
        ));
    }
    let Dims {
        worlds,
        agents,
        dim,
        ..
    } = obs.dims;
    let mut out = DecisionBatch::zeros(worlds * agents, dim);
    match dim {
        2 => for_each_agent::<2>(&mut out, |i, s| observed::<2>(solver, obs, obstacles, i, s)),
        _ => for_each_agent::<3>(&mut out, |i, s| observed::<3>(solver, obs, obstacles, i, s)),
    }
    Ok(out)
}

/// Gather agent `i`'s masked slots into the scratch (boxes, or their
/// midpoints: [`BoxNeighbor::midpoint`]).
fn gather<const D: usize>(obs: &ObservationBatch<'_>, i: usize, boxes: bool, s: &mut Scratch<D>) {
    let k = obs.dims.slots;
    s.points.clear();
    s.boxes.clear();
    s.slots.clear();
    for slot in i * k..(i + 1) * k {
        if !obs.mask[slot] {
            continue;
        }
        s.slots.push(slot - i * k);
        let nb = BoxNeighbor {
            rel_position: ibox::<D>(obs.rel_position, slot),
            rel_velocity: ibox::<D>(obs.rel_velocity, slot),
            radius: interval(&obs.neighbor_radius[2 * slot..2 * slot + 2]),
        };
        if boxes {
            s.boxes.push(nb);
        } else {
            s.points.push(nb.midpoint());
        }
    }
}

fn box_agent<const D: usize>(obs: &ObservationBatch<'_>, i: usize) -> BoxAgent<D> {
    BoxAgent {
        velocity: ibox::<D>(obs.velocity, i),
        pref_velocity: vector::<D>(obs.pref_velocity, i),
        radius: obs.radius[i],
        max_speed: obs.max_speed[i],
    }
}

fn observed<const D: usize>(
    solver: &Solver,
    obs: &ObservationBatch<'_>,
    obstacles: &Obstacles,
    i: usize,
    s: &mut Scratch<D>,
) -> Decision<D>
where
    Dim: Dispatch<D>,
{
    if let Solver::Ia(p) = solver {
        gather::<D>(obs, i, true, s);
        return ia::ia(&box_agent::<D>(obs, i), &s.boxes, p, &mut s.ia);
    }
    gather::<D>(obs, i, false, s);
    let agent = PointAgent {
        position: obs
            .position
            .map_or_else(Vector::<D>::zeros, |p| vector::<D>(p, i)),
        ..box_agent::<D>(obs, i).midpoint()
    };
    <Dim as Dispatch<D>>::point(solver, &agent, obstacles, s)
}

/// IA's working for every agent: `(decision, explanation, slot of each
/// explained neighbour)` per agent, flat over `B·N`.
pub fn explain_observations<const D: usize>(
    params: &ia::IaParams,
    obs: &ObservationBatch<'_>,
) -> Result<Vec<(Decision<D>, Explanation<D>, Vec<usize>)>, InvalidArgument> {
    pool_call_begins();
    obs.validate()?;
    if obs.dims.dim != D {
        return Err(InvalidArgument::new(
            "dim",
            format!("expected dimension {D}"),
        ));
    }
    let total = obs.dims.worlds * obs.dims.agents;
    Ok((0..total)
        .into_par_iter()
        .map_init(Scratch::<D>::default, |s, i| {
            gather::<D>(obs, i, true, s);
            let (d, e) = ia::ia_explain(&box_agent::<D>(obs, i), &s.boxes, params, &mut s.ia);
            (d, e, s.slots.clone())
        })
        .collect())
}

/// The `max_neighbors` nearest other agents strictly within `neighbor_dist`
/// of every agent, nearest first, `-1` padded: `B·N·K` with `K = max_neighbors`.
///
/// ```
/// use iavoid::batch::neighbors;
/// let pos = [0.0, 0.0, 1.0, 0.0, 9.0, 0.0]; // one world, three agents, 2D
/// let nb = neighbors(&pos, 1, 3, 2, 5.0, 2).unwrap();
/// assert_eq!(nb, vec![1, -1, 0, -1, -1, -1]);
/// ```
pub fn neighbors(
    positions: &[f64],
    worlds: usize,
    agents: usize,
    dim: usize,
    neighbor_dist: f64,
    max_neighbors: usize,
) -> Result<Vec<i64>, InvalidArgument> {
    pool_call_begins();
    let dims = Dims {
        worlds,
        agents,
        slots: max_neighbors,
        dim,
    };
    check_dims(dims)?;
    check_len("positions", positions.len(), worlds * agents * dim)?;
    first_non_finite("positions", positions, &[worlds, agents, dim])?;
    if neighbor_dist.is_nan() || neighbor_dist < 0.0 {
        return Err(InvalidArgument::new(
            "neighbor_dist",
            format!("must be >= 0, got {neighbor_dist}"),
        ));
    }
    let mut out = vec![-1i64; worlds * agents * max_neighbors];
    match dim {
        2 => neighbor_table::<2>(positions, dims, neighbor_dist, &mut out),
        _ => neighbor_table::<3>(positions, dims, neighbor_dist, &mut out),
    }
    Ok(out)
}

/// World `w`'s positions as vectors: a view of the flat array, not a copy
/// (a `Vector<D>` is `D` contiguous `f64`; `bytemuck` checks size and alignment).
fn world_points<const D: usize>(positions: &[f64], agents: usize, w: usize) -> &[Vector<D>] {
    bytemuck::cast_slice(&positions[w * agents * D..(w + 1) * agents * D])
}

/// Squared distances overflow beyond ~1.3e154 and every pair would look
/// out of range: when the coordinates or the range exceed 2^500 (~3e150),
/// the points and the range scaled by a power of two that brings them to
/// 2^500 (exact, so the order of the distances and the range test are
/// those of exact arithmetic; only differences that become subnormal,
/// below ~1e-150 of the largest coordinate, lose bits). `None`: no scaling.
fn squares_safe<const D: usize>(points: &[Vector<D>], range: f64) -> Option<(Vec<Vector<D>>, f64)> {
    const LIMIT: f64 = 3.273390607896142e150; // 2^500
    let big = points
        .iter()
        .fold(if range.is_finite() { range } else { 0.0 }, |m, p| {
            m.max(p.amax())
        });
    if big <= LIMIT {
        return None;
    }
    // 2^500 / (big's power of two), itself a power of two: exact products.
    let unit = f64::from_bits(big.to_bits() & 0x7FF0_0000_0000_0000);
    let scale = LIMIT / unit;
    Some((points.iter().map(|p| p * scale).collect(), range * scale))
}

fn neighbor_table<const D: usize>(
    positions: &[f64],
    dims: Dims,
    neighbor_dist: f64,
    out: &mut [i64],
) {
    let (n, k) = (dims.agents, dims.slots);
    if n == 0 || k == 0 {
        return;
    }
    out.par_chunks_mut(n * k)
        .enumerate()
        .for_each(|(w, table)| {
            let points = world_points::<D>(positions, n, w);
            let scaled = squares_safe(points, neighbor_dist);
            let (points, neighbor_dist) = match &scaled {
                Some((p, nd)) => (p.as_slice(), *nd),
                None => (points, neighbor_dist),
            };
            let range_sq = neighbor_dist * neighbor_dist;
            let tree = NeighborIndex::build(points, neighbor_dist);
            let mut found = Vec::with_capacity(k);
            for (i, row) in table.chunks_mut(k).enumerate() {
                tree.nearest(points, i, range_sq, k, &mut found);
                for (cell, &(_, j)) in row.iter_mut().zip(&found) {
                    *cell = j as i64;
                }
            }
        });
}

/// Decide for every agent from the true world state: neighbour search, then
/// exact observations into the same solver core as [`avoid_observations`].
///
/// ```
/// use iavoid::batch::{avoid_world, Dims, WorldBatch};
/// use iavoid::method::{Method, Solver};
/// use iavoid::orca::Obstacles;
/// let world = WorldBatch {
///     dims: Dims { worlds: 1, agents: 2, slots: 0, dim: 2 },
///     positions: &[-5.0, 0.0, 5.0, 0.0],
///     velocities: &[1.0, 0.0, -1.0, 0.0],
///     pref_velocities: &[1.0, 0.0, -1.0, 0.0],
///     radius: &[0.5, 0.5], max_speed: &[2.0, 2.0],
///     neighbor_dist: 15.0, max_neighbors: 10,
/// };
/// let out = avoid_world(&Solver::new(Method::Orca, &[]).unwrap(), &world, &Obstacles::empty()).unwrap();
/// assert_eq!(out.velocity.len(), 4);
/// assert!(out.velocity.iter().all(|v| v.is_finite()));
/// ```
pub fn avoid_world(
    solver: &Solver,
    world: &WorldBatch<'_>,
    obstacles: &Obstacles,
) -> Result<DecisionBatch, InvalidArgument> {
    let step = pool_call_begins();
    world.validate()?;
    if !obstacles.is_empty() && world.dims.dim != 2 {
        return Err(InvalidArgument::new(
            "obstacles",
            "static obstacles exist in 2D only",
        ));
    }
    let Dims {
        worlds,
        agents,
        dim,
        ..
    } = world.dims;
    let mut out = DecisionBatch::zeros(worlds * agents, dim);
    match dim {
        2 => world_step::<2>(solver, world, obstacles, &mut out),
        _ => world_step::<3>(solver, world, obstacles, &mut out),
    }
    // Only after short steps, where a wake-up is a large share (not when
    // called from a pool thread: the caller's own parallel work keeps the
    // pool busy, and a spin would only delay it).
    let total = worlds * agents;
    if parallel(total) && total < SHORT_STEP && rayon::current_thread_index().is_none() {
        keep_warm(step);
    }
    Ok(out)
}

fn world_step<const D: usize>(
    solver: &Solver,
    world: &WorldBatch<'_>,
    obstacles: &Obstacles,
    out: &mut DecisionBatch,
) where
    Dim: Dispatch<D>,
{
    let n = world.dims.agents;
    let worlds = world.dims.worlds;
    let index_of = |w: usize| {
        let pts = world_points::<D>(world.positions, n, w);
        let vels = world_points::<D>(world.velocities, n, w);
        let index = NeighborIndex::build(pts, world.neighbor_dist);
        (pts, vels, index)
    };
    type WorldIndex<'a, const D: usize> = (&'a [Vector<D>], &'a [Vector<D>], NeighborIndex<D>);
    let indexes: Vec<WorldIndex<'_, D>> = if worlds > 1 && parallel(worlds * n) {
        (0..worlds).into_par_iter().map(index_of).collect()
    } else {
        (0..worlds).map(index_of).collect()
    };
    let range_sq = world.neighbor_dist * world.neighbor_dist;
    let order: Vec<usize> = indexes
        .iter()
        .enumerate()
        .flat_map(|(w, (_, _, t))| t.order().iter().map(move |&j| w * n + j as usize))
        .collect();
    for_each_agent_in::<D>(&order, out, |i, s| {
        // (No division for the common single world.)
        let (w, a) = if worlds == 1 { (0, i) } else { (i / n, i % n) };
        let (pts, vels, index) = &indexes[w];
        let radius = &world.radius[w * n..(w + 1) * n];
        let mut found = std::mem::take(&mut s.found);
        index.nearest(pts, a, range_sq, world.max_neighbors, &mut found);
        let (position, velocity) = (pts[a], vels[a]);
        let neighbors = found.iter().map(|&(_, j)| {
            let j = j as usize;
            PointNeighbor {
                rel_position: pts[j] - position,
                rel_velocity: vels[j] - velocity,
                radius: radius[j],
            }
        });
        let agent = PointAgent {
            position,
            velocity,
            pref_velocity: vector::<D>(world.pref_velocities, i),
            radius: radius[a],
            max_speed: world.max_speed[i],
        };
        let decision = <Dim as Dispatch<D>>::point_from(solver, &agent, obstacles, neighbors, s);
        s.found = found;
        decision
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::method::Method;

    /// Coordinates near 1e200 (squares overflow): the same neighbours as
    /// the same layout at 1e0 (scaled by a power of two, so exactly similar).
    #[test]
    fn neighbors_at_huge_coordinates() {
        let small: Vec<f64> = (0..40)
            .flat_map(|i| {
                [
                    (i % 7) as f64 * 1.5 + 0.25,
                    (i / 7) as f64 * 2.0 - (i % 3) as f64,
                ]
            })
            .collect();
        let s = 2f64.powi(660); // ~4.8e198
        let huge: Vec<f64> = small.iter().map(|x| x * s).collect();
        for (nd, k) in [(3.0, 4), (10.0, 10), (f64::INFINITY, 5)] {
            let want = neighbors(&small, 1, 40, 2, nd, k).unwrap();
            assert!(want.iter().any(|&j| j >= 0));
            assert_eq!(neighbors(&huge, 1, 40, 2, nd * s, k).unwrap(), want);
        }
    }

    #[test]
    fn unravel_is_row_major() {
        assert_eq!(unravel(0, &[2, 3]), vec![0, 0]);
        assert_eq!(unravel(5, &[2, 3]), vec![1, 2]);
        assert_eq!(unravel(7, &[2, 2, 2]), vec![1, 1, 1]);
    }

    #[test]
    fn bad_box_names_argument_and_index() {
        let v = [0.0, 0.0, 1.0, 0.5]; // second component lower > upper
        let obs = ObservationBatch {
            dims: Dims {
                worlds: 1,
                agents: 1,
                slots: 0,
                dim: 2,
            },
            velocity: &v,
            pref_velocity: &[0.0, 0.0],
            rel_position: &[],
            rel_velocity: &[],
            neighbor_radius: &[],
            mask: &[],
            position: None,
            radius: &[1.0],
            max_speed: &[1.0],
        };
        let e = obs.validate().unwrap_err();
        assert_eq!(e.name, "velocity");
        assert_eq!(e.index, Some(vec![0, 0, 1, 0]));
    }

    #[test]
    fn world_and_observation_paths_agree() {
        // Three agents in one world; build the exact observations by hand.
        let pos = [0.0, 0.0, 3.0, 0.5, -1.0, 4.0];
        let vel = [1.0, 0.0, -1.0, 0.0, 0.0, -1.0];
        let pref = [1.0, 0.1, -1.0, 0.0, 0.2, -1.0];
        let world = WorldBatch {
            dims: Dims {
                worlds: 1,
                agents: 3,
                slots: 0,
                dim: 2,
            },
            positions: &pos,
            velocities: &vel,
            pref_velocities: &pref,
            radius: &[0.5; 3],
            max_speed: &[2.0; 3],
            neighbor_dist: 15.0,
            max_neighbors: 2,
        };
        let table = neighbors(&pos, 1, 3, 2, 15.0, 2).unwrap();
        let (mut rp, mut rv, mut rr, mut mask) = (vec![], vec![], vec![], vec![]);
        for i in 0..3 {
            for s in 0..2 {
                let j = table[i * 2 + s];
                mask.push(j >= 0);
                let j = j.max(0) as usize;
                for a in 0..2 {
                    let p = pos[j * 2 + a] - pos[i * 2 + a];
                    let v = vel[j * 2 + a] - vel[i * 2 + a];
                    rp.extend([p, p]);
                    rv.extend([v, v]);
                }
                rr.extend([0.5, 0.5]);
            }
        }
        let vbox: Vec<f64> = vel.iter().flat_map(|&x| [x, x]).collect();
        let obs = ObservationBatch {
            dims: Dims {
                worlds: 1,
                agents: 3,
                slots: 2,
                dim: 2,
            },
            velocity: &vbox,
            pref_velocity: &pref,
            rel_position: &rp,
            rel_velocity: &rv,
            neighbor_radius: &rr,
            mask: &mask,
            position: Some(&pos),
            radius: &[0.5; 3],
            max_speed: &[2.0; 3],
        };
        for m in Method::ALL {
            let solver = Solver::new(m, &[]).unwrap();
            let a = avoid_world(&solver, &world, &Obstacles::empty()).unwrap();
            let b = avoid_observations(&solver, &obs, &Obstacles::empty()).unwrap();
            assert_eq!(a, b, "method {}", m.name());
        }
    }
}
