//! Solver target `Ia`: see `iavoid_fuzz_checks::solver_checks`.
#![no_main]
use iavoid_fuzz_checks::solver_checks::{check_solver, Target};
libfuzzer_sys::fuzz_target!(|data: &[u8]| check_solver(Target::Ia, data));
