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
