//! IA in the thesis's scenarios (Tables 6.3, 6.5, 7.3–7.5) with a minimal
//! stepping loop under ideal sensing: no collision, every waypoint reached.

mod ia_support;

use ia_support::*;
use iavoid::agent::Decision;
use iavoid::ia::{ia, IaParams, IaScratch};
use iavoid::params::{ParamValue, Params};
use iavoid::vs::{vs, VsParams, VsScratch};

const MAX_STEPS: usize = 1000;

fn with_dt(mut p: IaParams, dt: f64) -> IaParams {
    p.dt = dt;
    p
}

fn run_ia<const D: usize>(s: &Scenario<D>, params: &IaParams) -> Outcome {
    let params = with_dt(params.clone(), s.dt);
    let mut scratch = IaScratch::default();
    run(s, MAX_STEPS, |v| {
        ia(&v.agent, &v.neighbors, &params, &mut scratch)
    })
}

fn run_vs<const D: usize>(s: &Scenario<D>, params: &IaParams) -> Outcome {
    let mut p = VsParams::from_ia(params);
    p.core.dt = s.dt;
    let mut scratch = VsScratch::default();
    run(s, MAX_STEPS, |v| -> Decision<D> {
        let (a, n) = v.points();
        vs(&a, &n, &p, &mut scratch)
    })
}

fn assert_clean(name: &str, o: &Outcome) {
    assert_eq!(o.collisions, 0, "{name}: {o:?}");
    assert_eq!(o.reached, o.agents, "{name}: {o:?}");
    assert!(o.min_separation >= 2.0 * RADIUS - IOTA, "{name}: {o:?}");
}

#[test]
fn default_ia_is_collision_free_in_2d_scenarios() {
    for s in [direct_2d(), four_2d()] {
        let o = run_ia(&s, &IaParams::thesis());
        assert_clean(s.name, &o);
    }
}

#[test]
fn default_ia_is_collision_free_in_3d_scenarios() {
    for s in [overlapping_3d(), direct_3d(), concentric_3d()] {
        let o = run_ia(&s, &IaParams::thesis());
        assert_clean(s.name, &o);
    }
}

/// The ablation table of the closing note: every option against every
/// scenario (printed; run with `--nocapture`). Asserts only the invariants
/// every run must keep (finite commands, speed limit: checked in the loop).
#[test]
fn ablation_table() {
    let options: &[(&str, ParamValue)] = &[
        ("default", ParamValue::Bool(true)),
        ("region", ParamValue::Str("heading".into())),
        ("region", ParamValue::Str("position".into())),
        ("share", ParamValue::Str("half".into())),
        ("share", ParamValue::Str("full".into())),
        ("selection", ParamValue::Str("pass_right".into())),
        ("selection", ParamValue::Str("pass_left".into())),
        ("side", ParamValue::Str("left".into())),
        ("safety_factor", ParamValue::Float(2.0)),
        ("clip_resolution", ParamValue::Bool(false)),
        ("hold", ParamValue::Bool(false)),
        ("tau_max", ParamValue::Float(4.0)),
        ("max_accel", ParamValue::Float(2.0)),
    ];
    println!("| method | option | scenario | collisions | min sep (m) | waypoints | steps |");
    println!("|---|---|---|---|---|---|---|");
    for (name, value) in options {
        let mut p = IaParams::thesis();
        if *name != "default" {
            p.set(name, value).unwrap();
        }
        let label = if *name == "default" {
            "default".to_string()
        } else {
            format!("{name}={value:?}")
        };
        for method in ["ia", "vs"] {
            let row = |scenario: &str, o: Outcome| {
                println!(
                    "| {method} | {label} | {scenario} | {} | {:.3} | {}/{} | {} |",
                    o.collisions, o.min_separation, o.reached, o.agents, o.steps
                );
            };
            for s in [direct_2d(), four_2d()] {
                let o = if method == "ia" {
                    run_ia(&s, &p)
                } else {
                    run_vs(&s, &p)
                };
                row(s.name, o);
            }
            for s in [overlapping_3d(), direct_3d(), concentric_3d()] {
                let o = if method == "ia" {
                    run_ia(&s, &p)
                } else {
                    run_vs(&s, &p)
                };
                row(s.name, o);
            }
        }
    }
}

/// Mean outcome of `runs` seeded runs (σ_r = σ_v = 0: ideal sensing with
/// perturbed starts).
fn monte_carlo<const D: usize>(
    s: &Scenario<D>,
    params: &IaParams,
    runs: u64,
    sigma: (f64, f64),
    turn_rate: Option<f64>,
) -> (f64, f64, f64) {
    let params = with_dt(params.clone(), s.dt);
    let (mut c, mut m, mut w) = (0.0, 0.0, 0.0);
    for seed in 0..runs {
        let opts = Loop {
            noise: Some(Noise {
                sigma_r: sigma.0,
                sigma_v: sigma.1,
                sigma_p: 0.5,
                seed: seed + 1,
            }),
            turn_rate,
        };
        let mut scratch = IaScratch::default();
        let o = run_with(s, MAX_STEPS, opts, |v| {
            ia(&v.agent, &v.neighbors, &params, &mut scratch)
        });
        c += o.collisions as f64;
        m += o.min_separation;
        w += o.reached as f64;
    }
    let r = runs as f64;
    (c / r, m / r, w / r)
}

/// The ablation under perturbed starts (σ_p 0.5 m) with ideal and with
/// (simplified) representative sensing — boxes of ±3σ around noisy
/// measurements, σ_r 0.5 m (2D) / 0.1 m (3D), σ_v 0.5 m/s — with and without
/// the heading-rate limits (0.25 rad/s: the thesis's text; 0.5: its code).
/// Slow in debug builds: run with `IA_RUNS=100 cargo test --release -p iavoid
/// --test ia_scenarios -- --ignored --nocapture` (`IA_OPTIONS` = comma-separated
/// row labels, as printed, to run only those rows).
#[test]
#[ignore]
fn ablation_table_monte_carlo() {
    let runs = std::env::var("IA_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20u64);
    // Each option row sets one or more parameters (`+`-joined).
    let options: &[(&str, ParamValue)] = &[
        ("default", ParamValue::Bool(true)),
        ("share+selection", ParamValue::Str("span+pass_right".into())),
        ("region", ParamValue::Str("heading".into())),
        ("share", ParamValue::Str("half".into())),
        ("share", ParamValue::Str("full".into())),
        ("share", ParamValue::Str("span".into())),
        ("side", ParamValue::Str("right".into())),
        ("selection", ParamValue::Str("pass_right".into())),
        ("hold", ParamValue::Bool(false)),
        ("clip_resolution", ParamValue::Bool(false)),
        ("safety_factor", ParamValue::Float(1.5)),
    ];
    let only: Option<Vec<String>> = std::env::var("IA_OPTIONS")
        .ok()
        .map(|s| s.split(',').map(str::to_string).collect());
    println!(
        "runs per cell: {runs}; cells: mean collisions / mean min separation (m) / mean waypoints"
    );
    let conditions = [
        ("ideal", false, None),
        ("ideal", false, Some(0.25)),
        ("ideal", false, Some(0.5)),
        ("representative", true, None),
        ("representative", true, Some(0.25)),
        ("representative", true, Some(0.5)),
    ];
    for (sensing, noisy, turn) in conditions {
        println!("\n{sensing} sensing, turn-rate limit {turn:?} rad/s");
        println!(
            "| option | 2D direct | 2D four-agent | 3D overlapping | 3D direct | 3D concentric |"
        );
        println!("|---|---|---|---|---|---|");
        for (name, value) in options {
            let mut p = IaParams::thesis();
            if *name != "default" {
                match value {
                    ParamValue::Str(v) if name.contains('+') => {
                        for (n, x) in name.split('+').zip(v.split('+')) {
                            p.set(n, &ParamValue::Str(x.into())).unwrap();
                        }
                    }
                    _ => p.set(name, value).unwrap(),
                }
            }
            let label = if *name == "default" {
                "default".to_string()
            } else {
                format!("{name}={value:?}")
            };
            if only.as_ref().is_some_and(|o| !o.contains(&label)) {
                continue;
            }
            let mut line = format!("| {label} |");
            let mut cell = |(c, m, w): (f64, f64, f64), n: usize| {
                line += &format!(" {c:.2} / {m:.2} / {w:.2} of {n} |");
            };
            let (s2, s3, sv) = if noisy {
                (0.5, 0.1, 0.5)
            } else {
                (0.0, 0.0, 0.0)
            };
            for s in [direct_2d(), four_2d()] {
                cell(monte_carlo(&s, &p, runs, (s2, sv), turn), s.positions.len());
            }
            for s in [overlapping_3d(), direct_3d(), concentric_3d()] {
                cell(monte_carlo(&s, &p, runs, (s3, sv), turn), s.positions.len());
            }
            println!("{line}");
        }
    }
}
