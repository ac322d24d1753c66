//! The solver fuzz corpus (`fuzz/regressions/solver_*`) replayed through the
//! fuzz targets' own checks (`iavoid-fuzz-checks`): every input must pass
//! every invariant (no panic, `Ok` for valid input, finite velocities within
//! the speed limit, errors naming the planted fault). The `bug-*` files are
//! the fuzzers' failing inputs of fixed bugs; readable versions are in
//! `fuzz_bugs.rs`.

use iavoid_fuzz_checks::replay::replay;
use iavoid_fuzz_checks::solver_checks::{check_solver, Target};

fn replay_target(target: Target) {
    let n = replay(target.name(), |data| check_solver(target, data));
    assert!(n > 0, "no regression inputs for {}", target.name());
}

#[test]
fn corpus_vo2() {
    replay_target(Target::Vo2);
}

#[test]
fn corpus_vo3() {
    replay_target(Target::Vo3);
}

#[test]
fn corpus_orca2() {
    replay_target(Target::Orca2);
}

#[test]
fn corpus_orca2_obstacles() {
    replay_target(Target::Orca2Obstacles);
}

#[test]
fn corpus_orca3() {
    replay_target(Target::Orca3);
}

#[test]
fn corpus_vs() {
    replay_target(Target::Vs);
}

#[test]
fn corpus_ia() {
    replay_target(Target::Ia);
}
