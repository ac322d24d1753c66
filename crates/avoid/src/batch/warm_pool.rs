//! Pool threads kept awake for a moment after a short parallel step, so the
//! next step does not wait for them to wake up.

use std::sync::atomic::{AtomicU64, Ordering};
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
/// `schedule::decide_in_order`).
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
