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
