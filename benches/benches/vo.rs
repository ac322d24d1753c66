//! Criterion bench of the VO family per agent call: VO, RVO, HRVO in 2D and
//! VO in 3D at 1, 3 and 9 neighbours.
//!
//! Inputs are seeded (splitmix64): for each neighbour count, a bank of 64
//! scenes is cycled through, each an agent at the origin heading +x at its
//! preferred 2 m/s (max 4, radius 0.5, thesis Table 6.1) with neighbours
//! 1.5–10 m away, mostly ahead, moving at up to 2 m/s. Two banks: `mixed`
//! (as drawn; the share whose preferred velocity is blocked is printed) and
//! `blocked` (only scenes where it is, so every call runs the clear-path
//! search).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use iavoid::agent::{Decision, PointAgent, PointNeighbor, Vector};
use iavoid::vo::{vo2, vo3, ConeKind, VoParams, VoScratch};
use iavoid_benches::SplitMix;
use std::hint::black_box;

const BANK: usize = 64;
const COUNTS: [usize; 3] = [1, 3, 9];

/// A neighbour in direction (azimuth, elevation) from +x, at `dist`.
fn place<const D: usize>(rng: &mut SplitMix) -> PointNeighbor<D> {
    let dist = rng.range(1.5, 10.0);
    let az = rng.range(-1.2, 1.2);
    let el = if D == 3 { rng.range(-0.6, 0.6) } else { 0.0 };
    let dir = [az.cos() * el.cos(), az.sin() * el.cos(), el.sin()];
    let (speed, heading) = (rng.range(0.0, 2.0), rng.range(0.0, std::f64::consts::TAU));
    let v_j = [speed * heading.cos(), speed * heading.sin(), 0.0];
    let v_i = [2.0, 0.0, 0.0];
    PointNeighbor {
        rel_position: Vector::<D>::from_fn(|k, _| dist * dir[k]),
        rel_velocity: Vector::<D>::from_fn(|k, _| v_j[k] - v_i[k]),
        radius: 0.5,
    }
}

/// A bank of scenes with `n` neighbours; `blocked` keeps only those whose
/// preferred velocity is inside some cone (by the solver's own diagnostics).
fn scenes<const D: usize>(
    n: usize,
    seed: u64,
    blocked: bool,
    solve: impl Fn(&PointAgent<D>, &[PointNeighbor<D>]) -> u32,
) -> Vec<(PointAgent<D>, Vec<PointNeighbor<D>>)> {
    let mut rng = SplitMix(seed);
    let mut e = Vector::<D>::zeros();
    e[0] = 2.0;
    let agent = PointAgent {
        position: Vector::<D>::zeros(),
        velocity: e,
        pref_velocity: e,
        radius: 0.5,
        max_speed: 4.0,
    };
    let mut bank = Vec::with_capacity(BANK);
    while bank.len() < BANK {
        let nbs: Vec<_> = (0..n).map(|_| place::<D>(&mut rng)).collect();
        if !blocked || solve(&agent, &nbs) > 0 {
            bank.push((agent, nbs));
        }
    }
    bank
}

fn run<const D: usize>(
    c: &mut Criterion,
    name: &str,
    solve: impl Fn(&PointAgent<D>, &[PointNeighbor<D>], &mut VoScratch) -> Decision<D>,
) {
    let mut group = c.benchmark_group(name);
    for n in COUNTS {
        for blocked in [false, true] {
            let mut scratch = VoScratch::default();
            let seed = 0x5EED + 100 * D as u64 + n as u64;
            let bank = scenes::<D>(n, seed, blocked, |a, nbs| {
                solve(a, nbs, &mut VoScratch::default()).threats
            });
            let share = bank
                .iter()
                .filter(|(a, nbs)| solve(a, nbs, &mut scratch).threats > 0)
                .count();
            let label = if blocked { "blocked" } else { "mixed" };
            println!("{name}/{label}/{n}: {share}/{BANK} scenes block the preferred velocity");
            let mut i = 0;
            group.bench_with_input(BenchmarkId::new(label, n), &bank, |b, bank| {
                b.iter(|| {
                    let (a, nbs) = &bank[i % BANK];
                    i += 1;
                    black_box(solve(black_box(a), black_box(nbs), &mut scratch))
                })
            });
        }
    }
    group.finish();
}

fn bench_vo(c: &mut Criterion) {
    for (name, kind) in [
        ("vo2/vo", ConeKind::Vo),
        ("vo2/rvo", ConeKind::Rvo),
        ("vo2/hrvo", ConeKind::Hrvo),
    ] {
        let params = VoParams {
            kind,
            ..VoParams::default()
        };
        run::<2>(c, name, |a, nbs, s| vo2(a, nbs, &params, s));
    }
    let params = VoParams::default();
    run::<3>(c, "vo3/vo", |a, nbs, s| vo3(a, nbs, &params, s));
}

criterion_group!(benches, bench_vo);
criterion_main!(benches);
