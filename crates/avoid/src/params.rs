//! Named solver parameters, set from any front end (Python kwargs, TOML).
//!
//! Each method's parameter struct implements [`Params`]: defaults are the
//! thesis's (or RVO2's) values and `set` validates one named value.

use crate::error::InvalidArgument;

/// A parameter value as a front end passes it.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    /// A number (integers arrive as floats).
    Float(f64),
    /// A choice among named options.
    Str(String),
    /// A switch.
    Bool(bool),
}

impl ParamValue {
    /// The value as a finite float, or an error naming `name`.
    ///
    /// ```
    /// use iavoid::params::ParamValue;
    /// assert_eq!(ParamValue::Float(2.0).finite("dt").unwrap(), 2.0);
    /// assert!(ParamValue::Float(f64::NAN).finite("dt").is_err());
    /// ```
    pub fn finite(&self, name: &str) -> Result<f64, InvalidArgument> {
        match self {
            ParamValue::Float(x) if x.is_finite() => Ok(*x),
            ParamValue::Float(x) => Err(InvalidArgument::new(
                name,
                format!("must be finite, got {x}"),
            )),
            other => Err(InvalidArgument::new(
                name,
                format!("must be a number, got {other:?}"),
            )),
        }
    }

    /// The value as a finite float `> 0` (or `≥ 0` when `allow_zero`).
    ///
    /// ```
    /// use iavoid::params::ParamValue;
    /// assert!(ParamValue::Float(0.0).positive("dt", false).is_err());
    /// assert!(ParamValue::Float(0.0).positive("tau", true).is_ok());
    /// ```
    pub fn positive(&self, name: &str, allow_zero: bool) -> Result<f64, InvalidArgument> {
        let x = self.finite(name)?;
        if x > 0.0 || (allow_zero && x == 0.0) {
            Ok(x)
        } else {
            let bound = if allow_zero { ">= 0" } else { "> 0" };
            Err(InvalidArgument::new(
                name,
                format!("must be {bound}, got {x}"),
            ))
        }
    }

    /// The value as a string choice.
    pub fn choice(&self, name: &str) -> Result<&str, InvalidArgument> {
        match self {
            ParamValue::Str(s) => Ok(s),
            other => Err(InvalidArgument::new(
                name,
                format!("must be a string, got {other:?}"),
            )),
        }
    }
}

/// A method's parameter set.
pub trait Params: Default + Clone + Send + Sync {
    /// Set parameter `name`; unknown names and bad values are errors.
    fn set(&mut self, name: &str, value: &ParamValue) -> Result<(), InvalidArgument>;
    /// The names `set` accepts (for error messages and docs).
    fn names() -> &'static [&'static str];
}
