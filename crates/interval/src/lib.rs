//! Rigorous outward-rounded interval arithmetic, IEEE 1788 set-based flavour.
//!
//! Every operation returns an interval that encloses the exact real result.
//! (Being written under issue 2: this is the public skeleton.)

mod interval;

pub use interval::Interval;

/// An interval box of dimension `D`.
pub type IVec<const D: usize> = nalgebra::SVector<Interval, D>;
