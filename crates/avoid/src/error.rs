//! Errors for invalid input. The Python binding maps these to `ValueError`
//! subclasses in one place (`python/errors.rs`).

use std::fmt;

/// An argument failed validation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InvalidArgument {
    /// The argument's name as the user wrote it (e.g. `"radius"`).
    pub name: String,
    /// Flat index of the first bad element, when it concerns one element.
    pub index: Option<Vec<usize>>,
    /// What is wrong, in words.
    pub reason: String,
}

impl InvalidArgument {
    /// A new error for argument `name`.
    ///
    /// ```
    /// use iavoid::error::InvalidArgument;
    /// let e = InvalidArgument::new("dt", "must be > 0");
    /// assert_eq!(e.to_string(), "dt: must be > 0");
    /// ```
    pub fn new(name: impl Into<String>, reason: impl Into<String>) -> Self {
        InvalidArgument {
            name: name.into(),
            index: None,
            reason: reason.into(),
        }
    }

    /// The same error, pointing at element `index` (a multi-index).
    pub fn at(mut self, index: Vec<usize>) -> Self {
        self.index = Some(index);
        self
    }
}

impl fmt::Display for InvalidArgument {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.index {
            Some(ix) => write!(f, "{}{:?}: {}", self.name, ix, self.reason),
            None => write!(f, "{}: {}", self.name, self.reason),
        }
    }
}

impl std::error::Error for InvalidArgument {}

/// Run `f`, turning a panic into `Err("{context}: {panic message}")`, so no
/// panic crosses the FFI boundary (the Python binding maps the error to
/// `iavoid.InternalError`).
///
/// ```
/// use iavoid::error::catch_panic;
/// assert_eq!(catch_panic("ok", || 2 + 2), Ok(4));
/// let e = catch_panic("solver orca", || -> u8 { panic!("index {} out of range", 7) });
/// assert_eq!(e, Err("solver orca: index 7 out of range".to_string()));
/// ```
pub fn catch_panic<T>(
    context: &str,
    f: impl FnOnce() -> T + std::panic::UnwindSafe,
) -> Result<T, String> {
    std::panic::catch_unwind(f).map_err(|payload| {
        let msg = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".to_string());
        format!("{context}: {msg}")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catch_panic_keeps_context_and_message() {
        // &str, String and other payloads.
        let a = catch_panic("a", || -> () { panic!("static") });
        assert_eq!(a, Err("a: static".into()));
        let b = catch_panic("b", || -> () { panic!("{}", String::from("formatted")) });
        assert_eq!(b, Err("b: formatted".into()));
        let c = catch_panic("c", || -> () { std::panic::panic_any(42u8) });
        assert_eq!(c, Err("c: unknown panic".into()));
        // A panic deep in a rayon task is caught too (rayon re-raises it).
        use rayon::prelude::*;
        let d = catch_panic("d", || {
            (0..64)
                .into_par_iter()
                .map(|i| if i == 63 { panic!("task {i}") } else { i })
                .sum::<i32>()
        });
        assert_eq!(d, Err("d: task 63".into()));
    }
}
