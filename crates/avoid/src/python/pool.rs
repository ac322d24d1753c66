//! A process-wide pool of the buffers that hold the copies of input arrays.
//!
//! Every call copies its numpy inputs into Rust-owned memory (so the GIL can be
//! released without reading memory another Python thread may write). Fresh
//! multi-megabyte allocations come from `mmap` and fault in page by page on
//! first touch: at 100 000 agents that was ~2 000 extra minor faults per call,
//! several percent of the step. Buffers handed back here keep their pages, so
//! the next call's copy is a plain `memcpy` into memory already mapped.
//!
//! Retention is bounded: at most [`MAX_BUFFERS`] buffers and [`MAX_BYTES`]
//! bytes per element type stay pooled; beyond that a returned buffer is freed.

use std::sync::Mutex;

/// At most this many idle buffers per element type.
pub const MAX_BUFFERS: usize = 32;
/// At most this many idle bytes per element type (256 MiB).
pub const MAX_BYTES: usize = 256 << 20;

/// Idle buffers of one element type.
pub struct Pool<T: 'static> {
    idle: Mutex<Vec<Vec<T>>>,
}

/// The pool for `f64` copies (positions, velocities, per-agent parameters, …).
pub static FLOATS: Pool<f64> = Pool::new();
/// The pool for `bool` copies (observation masks).
pub static BOOLS: Pool<bool> = Pool::new();

impl<T: Copy + 'static> Pool<T> {
    const fn new() -> Self {
        Pool {
            idle: Mutex::new(Vec::new()),
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<Vec<T>>> {
        // A panic while holding the lock leaves only a list of spare buffers:
        // still consistent, so a poisoned lock is simply taken over.
        self.idle.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// An empty buffer with room for at least `len` elements: the smallest
    /// idle one that fits, else the largest idle one (grown), else a new one.
    pub fn take(&'static self, len: usize) -> Pooled<T> {
        let mut p = self.pick(len);
        p.buf.reserve(len);
        p
    }

    /// [`Pool::take`], or `None` when the memory cannot be allocated (sizes
    /// that come from the caller's input: never an abort).
    pub fn try_take(&'static self, len: usize) -> Option<Pooled<T>> {
        let mut p = self.pick(len);
        p.buf.try_reserve(len).ok()?;
        Some(p)
    }

    /// [`Pool::copy_of`], or `None` when the memory cannot be allocated.
    pub fn try_copy_of(&'static self, values: &[T]) -> Option<Pooled<T>> {
        let mut p = self.try_take(values.len())?;
        p.buf.extend_from_slice(values);
        Some(p)
    }

    /// A pooled buffer of `len` copies of `value`, or `None` when the memory
    /// cannot be allocated.
    pub fn try_filled(&'static self, value: T, len: usize) -> Option<Pooled<T>> {
        let mut p = self.try_take(len)?;
        p.buf.resize(len, value);
        Some(p)
    }

    fn pick(&'static self, len: usize) -> Pooled<T> {
        let mut idle = self.lock();
        let fits = idle
            .iter()
            .enumerate()
            .filter(|(_, v)| v.capacity() >= len)
            .min_by_key(|(_, v)| v.capacity())
            .map(|(i, _)| i);
        let pick = fits.or_else(|| {
            idle.iter()
                .enumerate()
                .max_by_key(|(_, v)| v.capacity())
                .map(|(i, _)| i)
        });
        let mut buf = pick.map_or_else(Vec::new, |i| idle.swap_remove(i));
        drop(idle);
        buf.clear();
        Pooled {
            buf,
            pool: Some(self),
        }
    }

    /// A pooled copy of `values`.
    pub fn copy_of(&'static self, values: &[T]) -> Pooled<T> {
        let mut p = self.take(values.len());
        p.buf.extend_from_slice(values);
        p
    }

    fn give(&self, buf: Vec<T>) {
        let bytes = |v: &Vec<T>| v.capacity() * std::mem::size_of::<T>();
        if buf.capacity() == 0 || bytes(&buf) > MAX_BYTES {
            return;
        }
        let mut idle = self.lock();
        idle.push(buf);
        // Over the bounds: free the smallest buffers first (the large ones are
        // the ones whose faults matter).
        while idle.len() > MAX_BUFFERS || idle.iter().map(bytes).sum::<usize>() > MAX_BYTES {
            let smallest = idle
                .iter()
                .enumerate()
                .min_by_key(|(_, v)| v.capacity())
                .map(|(i, _)| i);
            match smallest {
                Some(i) => drop(idle.swap_remove(i)),
                None => break,
            }
        }
    }

    /// Number of idle buffers.
    #[cfg(test)]
    fn idle(&self) -> usize {
        self.lock().len()
    }
}

/// A `Vec` borrowed from a [`Pool`], handed back when dropped.
pub struct Pooled<T: Copy + 'static> {
    buf: Vec<T>,
    pool: Option<&'static Pool<T>>,
}

impl<T: Copy + 'static> std::ops::Deref for Pooled<T> {
    type Target = Vec<T>;
    fn deref(&self) -> &Vec<T> {
        &self.buf
    }
}

impl<T: Copy + 'static> AsRef<[T]> for Pooled<T> {
    fn as_ref(&self) -> &[T] {
        &self.buf
    }
}

impl<T: Copy + 'static> std::ops::DerefMut for Pooled<T> {
    fn deref_mut(&mut self) -> &mut Vec<T> {
        &mut self.buf
    }
}

impl<T: Copy + 'static> Drop for Pooled<T> {
    fn drop(&mut self) {
        if let Some(pool) = self.pool {
            pool.give(std::mem::take(&mut self.buf));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    static TEST: Pool<u8> = Pool::new();

    #[test]
    fn buffers_come_back_with_their_memory() {
        let a = TEST.copy_of(&[1, 2, 3]);
        assert_eq!(&a[..], &[1, 2, 3]);
        let ptr = a.as_ptr();
        drop(a);
        assert_eq!(TEST.idle(), 1);
        let b = TEST.try_filled(7, 2).unwrap();
        assert_eq!(&b[..], &[7, 7]);
        assert_eq!(b.as_ptr(), ptr, "the idle buffer is reused");
        assert_eq!(TEST.idle(), 0, "a buffer in use is not idle");
    }

    #[test]
    fn impossible_sizes_are_none_not_an_abort() {
        static HUGE: Pool<u64> = Pool::new();
        assert!(HUGE.try_take(usize::MAX / 8).is_none());
        assert!(HUGE.try_filled(0, usize::MAX / 16).is_none());
        assert_eq!(&HUGE.try_copy_of(&[4, 5]).unwrap()[..], &[4, 5]);
    }

    #[test]
    fn retention_is_bounded() {
        static BOUNDED: Pool<u16> = Pool::new();
        let many: Vec<_> = (0..MAX_BUFFERS + 5)
            .map(|i| BOUNDED.try_filled(0, i + 1).unwrap())
            .collect();
        drop(many);
        assert_eq!(BOUNDED.idle(), MAX_BUFFERS);
        // The survivors are the largest.
        let big = BOUNDED.take(MAX_BUFFERS + 5);
        assert!(big.capacity() >= MAX_BUFFERS + 5);
    }
}
