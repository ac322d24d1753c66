//! Interval arith: see `iavoid_fuzz_checks::interval_checks::check_arith`.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| iavoid_fuzz_checks::interval_checks::check_arith(data));
