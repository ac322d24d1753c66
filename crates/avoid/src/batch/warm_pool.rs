//! Short steps without thread wake-ups: the calling thread works beside the
//! pool threads, which stay awake for a moment after a step.

use super::dispatch::Scratch;
use super::schedule::CHUNK;
use crate::agent::Decision;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Bumped when a batch call starts: it ends the pool threads' warm spin
/// ([`keep_warm`]), so no call waits for a spinning thread.
static STEP: AtomicU64 = AtomicU64::new(0);

/// How long pool threads stay awake after a parallel world step, waiting for
/// the next one (as OpenMP runtimes spin before they sleep).
const KEEP_WARM: Duration = Duration::from_micros(1000);

/// A batch call starts: release the threads [`keep_warm`] left spinning.
/// Returns the call's step number.
pub(super) fn pool_call_begins() -> u64 {
    STEP.fetch_add(1, Ordering::SeqCst) + 1
}

/// After a parallel world step: each pool thread but one spins until the
/// next call starts or [`KEEP_WARM`] passes, instead of going to sleep (see
/// [`decide_in_order`]).
pub(super) fn keep_warm(step: u64) {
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
pub(super) fn decide_in_order<const D: usize>(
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
