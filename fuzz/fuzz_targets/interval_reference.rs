//! Interval elementary functions over the whole double range against a
//! high-precision reference: see
//! `iavoid_fuzz_checks::interval_checks::check_elementary_reference`.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    iavoid_fuzz_checks::interval_checks::check_elementary_reference(data)
});
