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
//! Families, one module each: the type and its numeric functions
//! (`inf sup mid rad wid mag mig`), arithmetic (`+ − × ÷ sqr sqrt recip`, with
//! `f64` operands too), set operations (`is_empty contains subset interior
//! disjoint hull intersection`), elementary functions (`exp ln sin cos tan asin
//! acos atan atan2 abs min max`: libm values widened by [`LIBM_ULPS`] ulps (sin,
//! cos, tan of `|x| ≥ 2^19` from a proven reduction of our own), with
//! a certified quadrant reduction for the trigonometric ones; the error
//! argument is in that module's source), and boxes ([`IVec`]: `dot norm
//! norm_sqr normalize cross det hull intersection mid from_point contains
//! is_empty`, re-exported at the crate root). `IVec` also works with
//! nalgebra's own `+ − ×`, `dot` and `component_mul`.
//!
//! # Speed and portability
//!
//! `+ − × ÷ sqr sqrt` are inlined, branch-free fast paths (finite, not tiny,
//! not huge bounds; the sign cases are selects, and `×` takes the min and max
//! of the four corner products, which the compiler vectorises), with every
//! other case out of line. Each exact residual is one FMA instruction when
//! the build targets FMA, else Dekker's TwoProduct; either is exact, so the
//! results are identical (the tests force both forms, and the suite is run
//! under both builds). The workspace's `.cargo/config.toml` enables FMA on
//! x86_64 (`-C target-feature=+fma`, which implies AVX: every x86-64 CPU
//! since 2013); there is no run-time dispatch, which would keep the
//! operations from inlining. The Python package checks the CPU before loading
//! the native module and raises a clear `ImportError` on one without FMA. A
//! portable build: `RUSTFLAGS="-C target-feature=-fma"` (RUSTFLAGS replaces
//! the configured flags).

mod arithmetic;
pub mod directed;
mod elementary;
mod interval;
#[cfg(all(target_arch = "x86_64", target_feature = "avx", target_feature = "fma"))]
mod mul_avx;
mod reduction;
mod rounding;
mod set_ops;
#[cfg(all(target_arch = "x86_64", target_feature = "avx", target_feature = "fma"))]
mod unit_avx;
mod vector;

pub use elementary::{atan2, LIBM_ULPS};
pub use interval::Interval;
pub use vector::{
    contains, cross, det, dot, from_point, hull, intersection, is_empty, mid, norm, norm_pair,
    norm_sqr, normalize,
};

/// An interval box of dimension `D`.
pub type IVec<const D: usize> = nalgebra::SVector<Interval, D>;
