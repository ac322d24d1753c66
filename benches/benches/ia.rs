//! IA and VS decision times on seeded inputs, beside the thesis's MATLAB
//! figures (Table 6.4 / 6.6 / 6.8: 1.03 / 2.73 / 6.26 ms per call in 2D with
//! 1 / 3 / 9 neighbours; Table 7.6: 1.99 ms in 3D with 2).
//!
//! Inputs: representative sensing boxes (±1.5 m position, ±1.5 m/s velocity,
//! ±0.1 m radius, the thesis's 3σ widths), neighbours within 15 m heading for
//! the agent, so most are threats and the whole algorithm runs. One iteration
//! is one agent's decision (cycling over 64 seeded agents).
//!
//! Time is the thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`), not
//! wall-clock: the benches share two cores with other jobs, and CPU time does
//! not count the time the thread waits to be scheduled.

use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use iavoid::agent::{BoxAgent, BoxNeighbor, PointAgent, PointNeighbor, Vector};
use iavoid::ia::{ia, IaParams, IaScratch};
use iavoid::vs::{vs, VsParams, VsScratch};
use iavoid_benches::SplitMix;
use iavoid_interval::{IVec, Interval};
use std::hint::black_box;

const AGENTS: usize = 64;

/// CPU time of the current thread, in nanoseconds.
struct CpuTime;

fn cpu_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "CLOCK_THREAD_CPUTIME_ID unavailable");
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

impl Measurement for CpuTime {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        cpu_ns()
    }
    fn end(&self, start: u64) -> u64 {
        cpu_ns().saturating_sub(start)
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &CpuFormatter
    }
}

struct CpuFormatter;

impl ValueFormatter for CpuFormatter {
    fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
        let (div, unit) = if typical < 1e3 {
            (1.0, "ns (cpu)")
        } else if typical < 1e6 {
            (1e3, "µs (cpu)")
        } else {
            (1e6, "ms (cpu)")
        };
        values.iter_mut().for_each(|v| *v /= div);
        unit
    }
    fn scale_throughputs(&self, _typical: f64, t: &Throughput, values: &mut [f64]) -> &'static str {
        let n = match t {
            Throughput::Elements(n) | Throughput::Bytes(n) | Throughput::BytesDecimal(n) => *n,
            _ => 1,
        } as f64;
        values.iter_mut().for_each(|v| *v = n * 1e9 / *v);
        "elem/s (cpu)"
    }
    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns"
    }
}

fn around<const D: usize>(c: Vector<D>, r: f64) -> IVec<D> {
    IVec::<D>::from_fn(|k, _| Interval::around(c[k], r).unwrap())
}

/// One agent and `k` neighbours as boxes.
fn scene<const D: usize>(rng: &mut SplitMix, k: usize) -> (BoxAgent<D>, Vec<BoxNeighbor<D>>) {
    let mut heading = Vector::<D>::zeros();
    heading[0] = 2.0;
    let agent = BoxAgent {
        velocity: around(heading, 1.5),
        pref_velocity: heading,
        radius: 0.5,
        max_speed: 4.0,
        // The simulation passes the heading: the guard then searches the
        // turn fan as well (the costlier case).
        heading: Some(heading / 2.0),
    };
    let neighbors = (0..k)
        .map(|_| {
            let p = Vector::<D>::from_fn(|_, _| rng.range(-10.0, 10.0));
            // Closing in on the agent, with some miss.
            let aim = Vector::<D>::from_fn(|_, _| rng.range(-1.5, 1.5));
            let v = (aim - p).normalize() * rng.range(1.0, 4.0);
            BoxNeighbor {
                rel_position: around(p, 1.5),
                rel_velocity: around(v, 1.5),
                radius: Interval::around(0.5, 0.1).unwrap(),
            }
        })
        .collect();
    (agent, neighbors)
}

fn scenes<const D: usize>(seed: u64, k: usize) -> Vec<(BoxAgent<D>, Vec<BoxNeighbor<D>>)> {
    let mut rng = SplitMix(seed);
    (0..AGENTS).map(|_| scene::<D>(&mut rng, k)).collect()
}

fn point_scenes<const D: usize>(
    seed: u64,
    k: usize,
) -> Vec<(PointAgent<D>, Vec<PointNeighbor<D>>)> {
    scenes::<D>(seed, k)
        .into_iter()
        .map(|(a, n)| (a.midpoint(), n.iter().map(BoxNeighbor::midpoint).collect()))
        .collect()
}

fn bench_ia<const D: usize>(c: &mut Criterion<CpuTime>, group: &str, cases: &[(usize, f64)]) {
    // The default with the thesis scenarios' turn limit.
    let params = IaParams {
        turn_rate: 0.25,
        ..IaParams::default()
    };
    let mut g = c.benchmark_group(group);
    for &(k, thesis_ms) in cases {
        let input = scenes::<D>(0x1A_u64 + k as u64, k);
        let mut scratch = IaScratch::default();
        let threats: u32 = input
            .iter()
            .map(|(a, n)| ia(a, n, &params, &mut scratch).threats)
            .sum();
        println!(
            "{group}: {k} neighbours, {:.1} threats per call on average; thesis MATLAB {thesis_ms} ms per call",
            threats as f64 / AGENTS as f64
        );
        let id = BenchmarkId::new(format!("thesis {thesis_ms} ms"), format!("{k} neighbours"));
        g.bench_with_input(id, &input, |b, input| {
            let mut next = 0;
            b.iter(|| {
                let (a, n) = &input[next % AGENTS];
                next += 1;
                black_box(ia(black_box(a), black_box(n), &params, &mut scratch))
            })
        });
    }
    g.finish();
}

fn ia_2d(c: &mut Criterion<CpuTime>) {
    bench_ia::<2>(c, "ia2d", &[(1, 1.03), (3, 2.73), (9, 6.26)]);
}

fn ia_3d(c: &mut Criterion<CpuTime>) {
    bench_ia::<3>(c, "ia3d", &[(2, 1.99)]);
}

fn vs_2d(c: &mut Criterion<CpuTime>) {
    let params = VsParams::default();
    let mut g = c.benchmark_group("vs2d");
    let input = point_scenes::<2>(0x5A, 9);
    let mut scratch = VsScratch::default();
    // Thesis VS figures are per scenario (0.25 ms direct, 0.14 ms four-agent).
    let id = BenchmarkId::new("thesis 0.14-0.25 ms", "9 neighbours");
    g.bench_with_input(id, &input, |b, input| {
        let mut next = 0;
        b.iter(|| {
            let (a, n) = &input[next % AGENTS];
            next += 1;
            black_box(vs(black_box(a), black_box(n), &params, &mut scratch))
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().with_measurement(CpuTime);
    targets = ia_2d, ia_3d, vs_2d
}
criterion_main!(benches);
