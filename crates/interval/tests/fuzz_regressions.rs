//! The interval fuzz corpus (`fuzz/regressions/interval_*`) replayed through
//! the fuzz targets' own checks (`iavoid-fuzz-checks`): exact-arithmetic
//! enclosure and tightness of `+ − × ÷ sqr sqrt`, libm containment of the
//! elementary functions, and the box functions at sample points.

use iavoid_fuzz_checks::interval_checks::{check_arith, check_elementary, check_vector};
use iavoid_fuzz_checks::replay::replay;

#[test]
fn corpus_interval_arith() {
    assert!(replay("interval_arith", check_arith) > 0);
}

#[test]
fn corpus_interval_elementary() {
    assert!(replay("interval_elementary", check_elementary) > 0);
}

#[test]
fn corpus_interval_vector() {
    assert!(replay("interval_vector", check_vector) > 0);
}

#[test]
fn corpus_interval_reference() {
    use iavoid_fuzz_checks::interval_checks::check_elementary_reference;
    assert!(replay("interval_reference", check_elementary_reference) > 0);
}

/// The reference check on seeded pseudo-random inputs (a stable stand-in for
/// the fuzzer between its runs): every mode of argument, the whole exponent range.
#[test]
fn seeded_interval_reference() {
    use iavoid_fuzz_checks::interval_checks::check_elementary_reference;
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    for _ in 0..150 {
        let data: Vec<u8> = (0..3).flat_map(|_| next().to_le_bytes()).collect();
        check_elementary_reference(&data);
    }
}
