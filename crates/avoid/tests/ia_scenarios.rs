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
        let o = run_ia(&s, &IaParams::default());
        assert_clean(s.name, &o);
    }
}

#[test]
fn default_ia_is_collision_free_in_3d_scenarios() {
    for s in [overlapping_3d(), direct_3d(), concentric_3d()] {
        let o = run_ia(&s, &IaParams::default());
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
        let mut p = IaParams::default();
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
