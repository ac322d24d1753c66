//! Rust-side time of one ORCA world step on inputs written by
//! `benches/python_overhead.py` (so both sides step the very same arrays):
//! `step_time <file> <worlds> <agents> <reps>`. The file holds raw
//! little-endian f64: positions, velocities, preferred velocities, each
//! `worlds · agents · 2`. Prints the median seconds of `reps` calls, wall
//! clock and this thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`; with one
//! thread the whole step runs on the calling thread, and CPU time is what a
//! loaded machine distorts least), the whole process's CPU time (all threads:
//! with two, `median_cpu` is then the calling thread's serial share) and the
//! calling thread's minor page faults.

use iavoid::batch::{avoid_world, Dims, WorldBatch};
use iavoid::method::{Method, Solver};
use iavoid::orca::Obstacles;
use iavoid::params::ParamValue;
use iavoid_benches::*;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: step_time <file> <worlds> <agents> <reps>";
    let path = args.get(1).expect(usage);
    let num = |i: usize| -> usize { args.get(i).and_then(|a| a.parse().ok()).expect(usage) };
    let (b, n, reps) = (num(2), num(3), num(4).max(1));
    let bytes = std::fs::read(path).expect("readable input file");
    let values: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect();
    let m = b * n * 2;
    assert_eq!(
        values.len(),
        3 * m,
        "file must hold 3 · worlds · agents · 2 values"
    );
    let p = ParamValue::Float;
    let solver = Solver::new(
        Method::Orca,
        &[
            ("time_horizon".into(), p(TIME_HORIZON)),
            ("time_horizon_obst".into(), p(TIME_HORIZON)),
            ("dt".into(), p(DT)),
        ],
    )
    .expect("valid parameters");
    // As the Python binding passes them: scalars expanded per agent.
    let (radius, max_speed) = (vec![RADIUS; b * n], vec![MAX_SPEED; b * n]);
    let world = WorldBatch {
        dims: Dims {
            worlds: b,
            agents: n,
            slots: MAX_NEIGHBORS,
            dim: 2,
        },
        positions: &values[..m],
        velocities: &values[m..2 * m],
        pref_velocities: &values[2 * m..],
        radius: &radius,
        max_speed: &max_speed,
        neighbor_dist: NEIGHBOR_DIST,
        max_neighbors: MAX_NEIGHBORS,
    };
    let (mut wall, mut cpu, mut all_cpu, mut faults) = (vec![], vec![], vec![], vec![]);
    let mut check = 0.0;
    for _ in 0..reps {
        let (t, c, a, f) = (Instant::now(), thread_cpu(), process_cpu(), minor_faults());
        let out = avoid_world(&solver, &world, &Obstacles::empty()).expect("valid input");
        wall.push(t.elapsed().as_secs_f64());
        cpu.push(thread_cpu() - c);
        all_cpu.push(process_cpu() - a);
        faults.push((minor_faults() - f) as f64);
        check += out.velocity[0];
    }
    println!(
        "{{\"median\": {}, \"median_cpu\": {}, \"median_process_cpu\": {}, \
         \"median_minor_faults\": {}, \"check\": {}}}",
        median(wall),
        median(cpu),
        median(all_cpu),
        median(faults),
        check
    );
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// This thread's CPU time in seconds.
fn thread_cpu() -> f64 {
    clock_seconds(libc::CLOCK_THREAD_CPUTIME_ID)
}

/// CPU time of the whole process (every thread) in seconds.
fn process_cpu() -> f64 {
    clock_seconds(libc::CLOCK_PROCESS_CPUTIME_ID)
}

fn clock_seconds(clock: libc::clockid_t) -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid, writable timespec for the duration of the call.
    let rc = unsafe { libc::clock_gettime(clock, &mut t) };
    assert_eq!(rc, 0, "clock_gettime({clock}) failed");
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// Minor page faults of this thread so far (`getrusage(RUSAGE_THREAD)`).
fn minor_faults() -> i64 {
    // SAFETY: an all-zero `rusage` is a valid value of this plain C struct.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: `u` is a valid, writable rusage for the duration of the call.
    let rc = unsafe { libc::getrusage(libc::RUSAGE_THREAD, &mut u) };
    assert_eq!(rc, 0, "getrusage(RUSAGE_THREAD) failed");
    u.ru_minflt
}
