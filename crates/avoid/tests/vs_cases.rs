//! Vector Sharing: hand-checked cases, the combination rules and parameter
//! validation.

use iavoid::agent::{PointAgent, PointNeighbor, Vector};
use iavoid::params::{ParamValue, Params};
use iavoid::vs::{vs, vs_neighbor, Combine, VsParams, VsScratch};

fn agent(v: Vector<2>) -> PointAgent<2> {
    PointAgent {
        position: Vector::<2>::zeros(),
        velocity: v,
        pref_velocity: v,
        radius: 0.5,
        max_speed: 4.0,
    }
}

fn nb(p: Vector<2>, v: Vector<2>) -> PointNeighbor<2> {
    PointNeighbor {
        rel_position: p,
        rel_velocity: v,
        radius: 0.5,
    }
}

/// A crossing with a real miss: agent flying (2, 0); neighbour 10 m ahead
/// and 0.4 m to the left, closing at (−4, 0). τ = 40/16 = 2.5 s;
/// r_m = (0, 0.4) (j passes 0.4 m to the left), r_res = 1 − 0.4 = 0.6;
/// d̂ = −r_m/‖r_m‖ = (0, −1); share = 2/(2 + 2) = ½ (v_j = (−2, 0));
/// r_vsi = (0, −0.3); velocity region (2, 0) + (0, −0.3)/2.5 = (2, −0.12).
#[test]
fn crossing_with_a_miss() {
    let a = agent(Vector::<2>::new(2.0, 0.0));
    let n = nb(Vector::<2>::new(10.0, 0.4), Vector::<2>::new(-4.0, 0.0));
    let w = vs_neighbor(&a, &n, &VsParams::default().core);
    assert!((w.tau - 2.5).abs() < 1e-12 && (w.resolution - 0.6).abs() < 1e-12);
    assert!((w.correction - Vector::<2>::new(0.0, -0.3)).norm() < 1e-12);
    let d = vs(&a, &[n], &VsParams::default(), &mut VsScratch::default());
    assert!((d.velocity - Vector::<2>::new(2.0, -0.12)).norm() < 1e-12);
    // A stationary neighbour: eq. 6.16 gives i a zero share; "full" avoids it.
    let still = nb(Vector::<2>::new(10.0, 0.4), Vector::<2>::new(-2.0, 0.0));
    let d = vs(
        &a,
        &[still],
        &VsParams::default(),
        &mut VsScratch::default(),
    );
    assert_eq!(d.velocity, Vector::<2>::new(2.0, 0.0));
    let mut full = VsParams::default();
    full.set("share", &ParamValue::Str("full".into())).unwrap();
    let d = vs(&a, &[still], &full, &mut VsScratch::default());
    // τ = 5, r_vsi = (0, −0.6), region (2, −0.12).
    assert!((d.velocity - Vector::<2>::new(2.0, -0.12)).norm() < 1e-12);
}

/// Nearest decides by default; `min_deviation` takes the threat point
/// closest to v_pref (the reference code's rule).
#[test]
fn combination_rules() {
    let a = agent(Vector::<2>::new(2.0, 0.0));
    // Near: head-on 8 m ahead (τ = 2, region (2, −0.25)).
    // Far: 12 m ahead, 0.9 m left (τ = 3, r_res = 0.1, region (2, −0.0167)).
    let near = nb(Vector::<2>::new(8.0, 0.0), Vector::<2>::new(-4.0, 0.0));
    let far = nb(Vector::<2>::new(12.0, 0.9), Vector::<2>::new(-4.0, 0.0));
    let d = vs(
        &a,
        &[far, near],
        &VsParams::default(),
        &mut VsScratch::default(),
    );
    assert!((d.velocity - Vector::<2>::new(2.0, -0.25)).norm() < 1e-12);
    assert_eq!((d.threats, d.threats_skipped), (2, 1));
    let p = VsParams {
        combine: Combine::MinDeviation,
        ..VsParams::default()
    };
    let d = vs(&a, &[far, near], &p, &mut VsScratch::default());
    assert!((d.velocity - Vector::<2>::new(2.0, -0.05 / 3.0)).norm() < 1e-12);
}

#[test]
fn parameters_are_validated() {
    let mut p = VsParams::default();
    assert!(p.set("combine", &ParamValue::Str("sum".into())).is_err());
    assert!(p.set("tau_max", &ParamValue::Float(-1.0)).is_err());
    assert!(p.set("max_accel", &ParamValue::Str("none".into())).is_ok());
    assert!(p.set("hold", &ParamValue::Float(1.0)).is_err());
    let e = p.set("horizon", &ParamValue::Float(1.0)).unwrap_err();
    assert_eq!(e.name, "horizon");
    assert!(VsParams::names().contains(&"combine") && VsParams::names().contains(&"share"));
}
