//! The invariants checked by the fuzz targets in `fuzz/` (cargo-fuzz), in one
//! place so that the libFuzzer targets and the stable corpus replay tests
//! (`crates/*/tests/fuzz_regressions.rs`) run exactly the same code.
//!
//! Every `check_*` function takes raw fuzzer bytes, decodes them into inputs
//! ([`bytes::Bytes`]), runs the operation and panics with a message when an
//! invariant fails:
//!
//! * [`interval_checks`]: `+ − × ÷ sqr sqrt` against exact rational
//!   arithmetic (enclosure and tightness), the elementary functions against
//!   libm at sample points (widened by 1 ulp for libm's own error) and
//!   against the high-precision [`reference`](mod@reference) over the whole double range, the set
//!   and numeric functions against their definitions, the box functions
//!   against exact values at sample points; never a NaN bound.
//! * [`solver_checks`]: every solver through the public batch API
//!   (`avoid_observations`, `avoid_world`): valid input gives `Ok`, finite
//!   velocities within the speed limit; invalid input gives an error naming
//!   the argument (and the index) where the fault was planted.
//!
//! ```
//! // Empty input decodes to zeros: a valid, trivial case.
//! iavoid_fuzz_checks::interval_checks::check_arith(&[]);
//! iavoid_fuzz_checks::solver_checks::check_solver(iavoid_fuzz_checks::solver_checks::Target::Orca2, &[]);
//! ```

pub mod bytes;
pub mod exact;
pub mod interval_checks;
pub mod reference;
pub mod replay;
pub mod solver_checks;
