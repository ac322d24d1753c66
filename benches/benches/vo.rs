//! Criterion bench of the VO family per agent call: VO, RVO, HRVO in 2D and
//! VO in 3D at 1, 3 and 9 neighbours.
//!
//! Inputs are seeded (splitmix64): for each neighbour count, a bank of 64
//! scenes is cycled through, each an agent at the origin heading +x at its
//! preferred 2 m/s (max 4, radius 0.5, thesis Table 6.1) with neighbours
//! 1.5–10 m away, mostly ahead, moving at up to 2 m/s. Most scenes block the
//! preferred velocity, so the clear-path search runs (the share is printed).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use iavoid::agent::{PointAgent, PointNeighbor, Vector};
use iavoid::vo::{vo2, vo3, ConeKind, VoParams, VoScratch};
use std::hint::black_box;

const BANK: usize = 64;
const COUNTS: [usize; 3] = [1, 3, 9];

/// splitmix64: a seeded stream of u64, mapped to [0, 1).
struct SplitMix(u64);

impl SplitMix {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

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

fn scenes<const D: usize>(n: usize, seed: u64) -> Vec<(PointAgent<D>, Vec<PointNeighbor<D>>)> {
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
    (0..BANK)
        .map(|_| (agent, (0..n).map(|_| place::<D>(&mut rng)).collect()))
        .collect()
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
        let mut group = c.benchmark_group(name);
        for n in COUNTS {
            let bank = scenes::<2>(n, 0x5EED + n as u64);
            let mut scratch = VoScratch::default();
            let blocked = bank
                .iter()
                .filter(|(a, nbs)| vo2(a, nbs, &params, &mut scratch).threats > 0)
                .count();
            println!("{name} n={n}: {blocked}/{BANK} scenes block the preferred velocity");
            let mut i = 0;
            group.bench_with_input(BenchmarkId::from_parameter(n), &bank, |b, bank| {
                b.iter(|| {
                    let (a, nbs) = &bank[i % BANK];
                    i += 1;
                    black_box(vo2(black_box(a), black_box(nbs), &params, &mut scratch))
                })
            });
        }
        group.finish();
    }
    let params = VoParams::default();
    let mut group = c.benchmark_group("vo3/vo");
    for n in COUNTS {
        let bank = scenes::<3>(n, 0x5EED3 + n as u64);
        let mut scratch = VoScratch::default();
        let blocked = bank
            .iter()
            .filter(|(a, nbs)| vo3(a, nbs, &params, &mut scratch).threats > 0)
            .count();
        println!("vo3/vo n={n}: {blocked}/{BANK} scenes block the preferred velocity");
        let mut i = 0;
        group.bench_with_input(BenchmarkId::from_parameter(n), &bank, |b, bank| {
            b.iter(|| {
                let (a, nbs) = &bank[i % BANK];
                i += 1;
                black_box(vo3(black_box(a), black_box(nbs), &params, &mut scratch))
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_vo);
criterion_main!(benches);
