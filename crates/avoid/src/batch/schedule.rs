//! Which thread decides which agent: parallel chunks in index order, or a
//! visiting order (the neighbour index's) brought back to index order, with
//! the calling thread working beside the pool on short steps.

use super::decisions::{store, DecisionBatch, DecisionView};
use super::dispatch::Scratch;
use crate::agent::{Decision, Vector};
use crate::interrupt::Stop;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Agents per parallel task: large enough to amortise scratch set-up,
/// small enough to balance two cores on small worlds.
pub(super) const CHUNK: usize = 128;

/// Run `decide(agent_index, scratch, out, j)` for every agent in parallel chunks.
pub(super) fn for_each_agent<const D: usize>(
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
    let stop = Stop::current();
    let run = |(c, mut view): (usize, DecisionView<'_>)| {
        if stop.is_set() {
            return; // the call is abandoned (crate::interrupt)
        }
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
pub(super) fn parallel(agents: usize) -> bool {
    agents > CHUNK && rayon::current_num_threads() > 1
}

/// Like [`for_each_agent`], but visiting agents in `order` (a permutation of
/// `0..B·N`): the neighbour index's order keeps neighbouring queries on
/// warm cache lines (docs/performance.md, "Tuning notes"). Decisions are
/// collected in visiting order (below [`SHORT_STEP`] agents by
/// [`decide_in_order`]) and brought back to index order, serially for small
/// steps, else by a parallel gather through the inverse permutation (a
/// scatter could not be split between threads), so the result is the same
/// as in index order.
pub(super) fn for_each_agent_in<const D: usize>(
    order: &[usize],
    out: &mut DecisionBatch,
    decide: impl Fn(usize, &mut Scratch<D>) -> Decision<D> + Sync,
) {
    let large = order.len() >= SHORT_STEP;
    // Once the call is abandoned (crate::interrupt), placeholders.
    let stop = Stop::current();
    let skipped = Decision::<D>::free(Vector::<D>::zeros());
    let decide = |i: usize, s: &mut Scratch<D>| {
        if stop.is_set() {
            skipped
        } else {
            decide(i, s)
        }
    };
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

/// Steps of fewer agents are short enough that thread wake-ups matter: they
/// run [`decide_in_order`], a serial scatter back to index order and
/// [`keep_warm`](super::warm_pool::keep_warm); longer ones a plain parallel
/// iterator and a parallel gather (the crossover: docs/performance.md).
pub(super) const SHORT_STEP: usize = 1 << 13;

/// `decide` for every agent of `order`, in that order, on the pool threads
/// *and the calling thread*, which claim chunks of [`CHUNK`] agents from a
/// shared counter; each chunk's decisions land in its own slot, so the
/// result does not depend on which thread decided what.
///
/// Why not a parallel iterator: waking an idle thread is a large share of a
/// short step (docs/performance.md). So the caller never sleeps: it
/// starts at once, then spins until the others' chunks are done; and after
/// the step the pool threads spin for up to `KEEP_WARM` (or until the next
/// call starts; [`keep_warm`](super::warm_pool::keep_warm)) instead of sleeping, so a simulation loop's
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
