//! Interval elementary: see `iavoid_fuzz_checks::interval_checks::check_elementary`.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| iavoid_fuzz_checks::interval_checks::check_elementary(data));
