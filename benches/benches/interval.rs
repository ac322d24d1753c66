//! Criterion bench of the interval arithmetic next to the same operations on
//! plain `f64`: `mul add div sqrt sin cos atan2` and the box functions
//! `dot norm normalize` (3D).
//!
//! Inputs are seeded (splitmix64): a bank of 1024 intervals of mixed signs
//! and widths (|bounds| up to 100, widths up to 2; `sin`/`cos` arguments up to 50
//! rad, widths up to 0.5) is cycled through, one element per iteration, so
//! each figure is the time of one operation (plus an index step and the
//! loads, shared with the `f64` baseline, which uses the midpoints).

use criterion::{criterion_group, criterion_main, Criterion};
use iavoid_benches::SplitMix;
use iavoid_interval::{dot, norm, normalize, IVec, Interval};
use nalgebra::Vector3;
use std::hint::black_box;

const BANK: usize = 1024;

fn bank(seed: u64, scale: f64, max_width: f64) -> Vec<Interval> {
    let mut rng = SplitMix(seed);
    (0..BANK)
        .map(|_| {
            let lo = rng.range(-scale, scale);
            let w = rng.range(0.0, max_width);
            Interval::new(lo, lo + w).expect("ordered bounds")
        })
        .collect()
}

fn boxes(seed: u64) -> Vec<IVec<3>> {
    let a = bank(seed, 10.0, 2.0);
    (0..BANK)
        .map(|k| IVec::<3>::new(a[k], a[(k + 1) % BANK], a[(k + 2) % BANK]))
        .collect()
}

fn bench(c: &mut Criterion) {
    let x = bank(1, 100.0, 2.0);
    let y = bank(2, 100.0, 2.0);
    let pos: Vec<Interval> = bank(3, 100.0, 2.0).iter().map(|v| v.abs() + 0.5).collect();
    let ang = bank(4, 50.0, 0.5);
    let mids = |v: &[Interval]| -> Vec<f64> { v.iter().map(|i| i.mid()).collect() };
    let (xf, yf, pf, af) = (mids(&x), mids(&y), mids(&pos), mids(&ang));
    let va = boxes(5);
    let vb = boxes(6);
    let vaf: Vec<Vector3<f64>> = va.iter().map(iavoid_interval::mid).collect();
    let vbf: Vec<Vector3<f64>> = vb.iter().map(iavoid_interval::mid).collect();

    let mut g = c.benchmark_group("interval");
    macro_rules! pair {
        ($name:literal, $ia:expr, $fa:expr) => {{
            let mut i = 0usize;
            g.bench_function(concat!($name, "/interval"), |b| {
                b.iter(|| {
                    i = (i + 1) % BANK;
                    $ia(i)
                })
            });
            let mut i = 0usize;
            g.bench_function(concat!($name, "/f64"), |b| {
                b.iter(|| {
                    i = (i + 1) % BANK;
                    $fa(i)
                })
            });
        }};
    }
    pair!(
        "mul",
        |i: usize| black_box(x[i]) * black_box(y[i]),
        |i: usize| black_box(xf[i]) * black_box(yf[i])
    );
    pair!(
        "add",
        |i: usize| black_box(x[i]) + black_box(y[i]),
        |i: usize| black_box(xf[i]) + black_box(yf[i])
    );
    pair!(
        "div",
        |i: usize| black_box(x[i]) / black_box(pos[i]),
        |i: usize| black_box(xf[i]) / black_box(pf[i])
    );
    pair!("sqrt", |i: usize| black_box(pos[i]).sqrt(), |i: usize| {
        black_box(pf[i]).sqrt()
    });
    pair!("sin", |i: usize| black_box(ang[i]).sin(), |i: usize| {
        black_box(af[i]).sin()
    });
    pair!("cos", |i: usize| black_box(ang[i]).cos(), |i: usize| {
        black_box(af[i]).cos()
    });
    pair!(
        "atan2",
        |i: usize| black_box(y[i]).atan2(black_box(x[i])),
        |i: usize| { black_box(yf[i]).atan2(black_box(xf[i])) }
    );
    pair!(
        "dot3",
        |i: usize| dot(black_box(&va[i]), black_box(&vb[i])),
        |i: usize| { black_box(&vaf[i]).dot(black_box(&vbf[i])) }
    );
    pair!("norm3", |i: usize| norm(black_box(&va[i])), |i: usize| {
        black_box(&vaf[i]).norm()
    });
    pair!(
        "normalize3",
        |i: usize| normalize(black_box(&va[i])),
        |i: usize| { black_box(&vaf[i]).normalize() }
    );
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
