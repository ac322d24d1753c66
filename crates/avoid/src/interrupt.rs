//! Stopping a long call early: a flag that another thread sets (the Python
//! binding's, when Ctrl-C arrives during a long native call) and that the
//! long loops (the batch's agent chunks, the neighbour table's row blocks,
//! the interval arrays' chunks) check between chunks of work, skipping the
//! rest once it is set. A stopped call's result is incomplete: the caller
//! that set the flag discards it.
//!
//! The flag is the calling thread's ([`Stop::enter`]); a loop reads it once
//! with [`Stop::current`] on the thread that starts it and moves the clone
//! into its parallel tasks (pool threads do not share the caller's).

use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// The stop flag of one call, or none (a call nobody can stop).
#[derive(Clone, Debug, Default)]
pub(crate) struct Stop(Option<Arc<AtomicBool>>);

thread_local! {
    static CURRENT: RefCell<Stop> = const { RefCell::new(Stop(None)) };
}

impl Stop {
    /// A flag, not set.
    #[cfg_attr(not(feature = "python"), allow(dead_code))]
    pub(crate) fn new() -> Stop {
        Stop(Some(Arc::new(AtomicBool::new(false))))
    }

    /// Set the flag (from any thread).
    #[cfg_attr(not(feature = "python"), allow(dead_code))]
    pub(crate) fn stop(&self) {
        if let Some(flag) = &self.0 {
            flag.store(true, Ordering::Relaxed);
        }
    }

    /// Whether the flag is set.
    #[inline]
    pub(crate) fn is_set(&self) -> bool {
        self.0.as_ref().is_some_and(|f| f.load(Ordering::Relaxed))
    }

    /// The calling thread's flag (none outside [`Stop::enter`]).
    pub(crate) fn current() -> Stop {
        CURRENT.with(|c| c.borrow().clone())
    }

    /// Run `f` with this flag as the calling thread's.
    pub(crate) fn enter<T>(&self, f: impl FnOnce() -> T) -> T {
        struct Restore(Stop);
        impl Drop for Restore {
            fn drop(&mut self) {
                let previous = std::mem::take(&mut self.0);
                CURRENT.with(|c| *c.borrow_mut() = previous);
            }
        }
        let previous = CURRENT.with(|c| std::mem::replace(&mut *c.borrow_mut(), self.clone()));
        let _restore = Restore(previous);
        f()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_flag_is_the_entered_threads_until_it_leaves() {
        assert!(Stop::current().0.is_none());
        let stop = Stop::new();
        stop.enter(|| {
            let seen = Stop::current();
            assert!(!seen.is_set());
            stop.stop();
            assert!(seen.is_set());
            // Another thread does not inherit it.
            std::thread::scope(|s| s.spawn(|| assert!(Stop::current().0.is_none())).join())
                .unwrap();
        });
        assert!(Stop::current().0.is_none());
        assert!(!Stop::default().is_set());
    }
}
