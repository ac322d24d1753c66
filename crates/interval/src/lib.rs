//! Rigorous outward-rounded interval arithmetic, IEEE 1788 set-based flavour.
//!
//! Every operation returns an interval that encloses the exact real result of
//! applying the operation to every member of its arguments; `+ − × ÷ sqr sqrt`
//! return the tightest such interval of `f64` bounds. No global rounding mode
//! is touched: results are computed in round-to-nearest and corrected with
//! error-free transforms (TwoSum, FMA residuals) and a one-ulp step when needed.
//!
//! ```
//! use iavoid_interval::{norm, normalize, IVec, Interval};
//! let x = Interval::new(1.0, 2.0).unwrap();
//! assert_eq!(x * Interval::new(-1.0, 3.0).unwrap(), Interval::new(-2.0, 6.0).unwrap());
//! let v = IVec::<2>::new(x, Interval::point(0.0));
//! assert_eq!(norm(&v), x);
//! assert_eq!(normalize(&v)[0], Interval::point(1.0));
//! ```
//!
//! Families, one module each: the type and numeric functions (`interval`),
//! arithmetic, set operations, elementary functions, and boxes ([`IVec`],
//! functions re-exported at the crate root).

mod arithmetic;
mod elementary;
mod interval;
mod rounding;
mod set_ops;
mod vector;

pub use elementary::{atan2, LIBM_ULPS};
pub use interval::Interval;
pub use vector::{
    contains, cross, det, dot, from_point, hull, intersection, is_empty, mid, norm, norm_sqr,
    normalize,
};

/// An interval box of dimension `D`.
pub type IVec<const D: usize> = nalgebra::SVector<Interval, D>;
