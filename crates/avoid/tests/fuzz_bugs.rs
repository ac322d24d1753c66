//! Bugs found by fuzzing (`fuzz/`), each as a readable test with the exact
//! failing input, through the public batch API.

use iavoid::batch::{avoid_observations, avoid_world, Dims, ObservationBatch, WorldBatch};
use iavoid::method::{Method, Solver};
use iavoid::orca::Obstacles;
use std::f64::consts::FRAC_PI_2;
use std::sync::mpsc;
use std::time::Duration;

/// Run `f` on another thread; fail if it takes longer than `secs` (a hang).
fn within<T: Send + 'static>(secs: u64, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(Duration::from_secs(secs))
        .expect("did not finish in time (hang)")
}

/// One agent with no neighbour slot: its decision is the preferred velocity
/// passed through the method's speed limit.
fn lone_agent(method: Method, pref: [f64; 2], max_speed: f64) -> Vec<f64> {
    let solver = Solver::new(method, &[]).unwrap();
    let v = [0.0; 4];
    let obs = ObservationBatch {
        dims: Dims {
            worlds: 1,
            agents: 1,
            slots: 0,
            dim: 2,
        },
        velocity: &v,
        pref_velocity: &pref,
        rel_position: &[],
        rel_velocity: &[],
        neighbor_radius: &[],
        mask: &[],
        position: None,
        heading: None,
        radius: &[0.5],
        max_speed: &[max_speed],
    };
    avoid_observations(&solver, &obs, &Obstacles::empty())
        .unwrap()
        .velocity
}

fn norm(v: &[f64]) -> f64 {
    let m = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if m == 0.0 {
        return 0.0;
    }
    m * v.iter().map(|x| (x / m).powi(2)).sum::<f64>().sqrt()
}

/// Fuzz bug (solver_vs): IA/VS's radial speed limit looped for ever when the
/// limit was tiny (3.8e-161): after scaling, the squares of the components
/// are subnormal, so shrinking by 1 − 4ε did not change the computed norm.
#[test]
fn tiny_speed_limit_terminates() {
    for method in [Method::Vs, Method::Ia] {
        let max = 3.8406956686349905e-161;
        let v = within(10, move || lone_agent(method, [FRAC_PI_2, -0.875], max));
        assert!(norm(&v) <= max, "{method:?}: {v:?}");
        // The direction survives the scaling.
        assert!(v[0] > 0.0 && v[1] < 0.0, "{method:?}: {v:?}");
    }
}

/// Fuzz bug (solver_orca2): an overlapping neighbour of radius 1e150 with a
/// tiny time step (8.8e-181) overflows the constraint line; linear program 1
/// then got a NaN discriminant and `f64::clamp` panicked on the NaN bounds.
/// Exact failing input (observation API, one agent, two slots).
#[test]
fn orca2_overflowed_line_does_not_panic() {
    use iavoid::params::ParamValue;
    let solver = Solver::new(
        Method::Orca,
        &[("dt".into(), ParamValue::Float(8.838844778871333e-181))],
    )
    .unwrap();
    let obs = ObservationBatch {
        dims: Dims {
            worlds: 1,
            agents: 1,
            slots: 2,
            dim: 2,
        },
        velocity: &[-FRAC_PI_2, -FRAC_PI_2, -9.03515625, 13.0],
        pref_velocity: &[6.375, 3.375],
        rel_position: &[
            4.337277629620807e-217,
            4.337277629620807e-217,
            6.563347309553353e-31,
            6.563347309553353e-31,
            55.00390625,
            55.00390625,
            4.375,
            4.375,
        ],
        rel_velocity: &[
            -12.0,
            -12.0,
            -1.2908300593422759e-189,
            -1.2908300593422759e-189,
            1.6411502238253904e-209,
            66.93359375,
            0.5,
            1e150,
        ],
        neighbor_radius: &[1e150, 1e150, 6.125, 6.125],
        mask: &[true, true],
        position: Some(&[1e150, -2.455050682611885e-205]),
        heading: None,
        radius: &[2.0],
        max_speed: &[3.0],
    };
    let out = avoid_observations(&solver, &obs, &Obstacles::empty()).unwrap();
    assert!(out.velocity.iter().all(|x| x.is_finite()), "{out:?}");
    assert!(norm(&out.velocity) <= 3.0, "{out:?}");
}

/// Fuzz bug (solver_orca2, solver_orca3): a preferred velocity near
/// `f64::MAX` was returned unclipped: `‖v‖²` and `max_speed²` both overflow to
/// inf, and `inf > inf` is false, so neither the linear program nor the final
/// clip applied the speed limit.
#[test]
fn orca_clips_huge_preferred_velocity() {
    let solver = Solver::new(Method::Orca, &[]).unwrap();
    let v = lone_agent(
        Method::Orca,
        [-12.875, 1.7976931348623157e308],
        2.3498761375270755e210,
    );
    let limit = 2.3498761375270755e210;
    assert!(norm(&v) <= limit * (1.0 + 1e-9), "{v:?}");
    assert!(v[1] > 0.5 * limit, "direction kept: {v:?}");
    // 3D, world API.
    let world = WorldBatch {
        dims: Dims {
            worlds: 1,
            agents: 1,
            slots: 0,
            dim: 3,
        },
        positions: &[0.0; 3],
        velocities: &[0.0; 3],
        pref_velocities: &[1.7976931348623157e308, -5e-324, 12.5],
        radius: &[0.5],
        max_speed: &[2.0010048927834314e182],
        neighbor_dist: 10.0,
        max_neighbors: 4,
    };
    let out = avoid_world(&solver, &world, &Obstacles::empty()).unwrap();
    assert!(
        norm(&out.velocity) <= 2.0010048927834314e182 * (1.0 + 1e-9),
        "{out:?}"
    );
    assert!(out.velocity[0] > 1e182, "direction kept: {out:?}");
}

/// Found by the hypothesis property `test_avoid_finite_within_speed_limit`
/// (tests/test_api_properties.py): a tiny preferred velocity (7.7e-201 per
/// component) passed a speed limit of 0 unclipped in VO/RVO/HRVO and ORCA:
/// `‖v‖²` underflows to 0, and `0 > 0` is false. The same in 3D.
#[test]
fn tiny_preferred_velocity_respects_a_zero_speed_limit() {
    let tiny = 7.74466439e-201;
    for method in Method::ALL {
        let v = lone_agent(method, [tiny, tiny], 0.0);
        assert_eq!(v, [0.0, 0.0], "{method:?}");
        // A tiny positive limit: clipped onto it, direction kept.
        let max = 1e-201;
        let v = lone_agent(method, [tiny, tiny], max);
        assert!(norm(&v) <= max * (1.0 + 1e-12), "{method:?}: {v:?}");
        assert!(v[0] > 0.0 && v[1] > 0.0, "{method:?}: {v:?}");
    }
}

/// Fuzz bug (solver_orca2, solver_orca2_obstacles; in the new uniform-grid
/// neighbour search): a subnormal detection range (5e-324) makes cells of
/// width 0, so points on a vertical line (width 0, height > 0) needed
/// `inf as usize + 1` cells: an overflow panic (a wrapped, 0-column grid
/// without overflow checks). The grid now declines and the k-d tree answers.
#[test]
fn subnormal_range_neighbour_search() {
    use iavoid::neighbors::{Grid, NeighborIndex};
    use nalgebra::Vector2;
    let pts = [
        Vector2::new(-9.375, -9.375),
        Vector2::new(-9.375, 709.782712893384),
        Vector2::new(-9.375, 3.0),
    ];
    let range = 5e-324;
    assert!(Grid::build(&pts, range).is_none());
    let index = NeighborIndex::build(&pts, range);
    let mut out = Vec::new();
    for i in 0..pts.len() {
        index.nearest(&pts, i, range * range, 4, &mut out);
        assert!(out.is_empty(), "{i}: {out:?}");
    }
    // A coincident pair at distance 0 is within any positive range.
    let same = [
        Vector2::new(1.0, 2.0),
        Vector2::new(1.0, 2.0),
        Vector2::new(1.0, 7.0),
    ];
    let index = NeighborIndex::build(&same, range);
    index.nearest(&same, 0, range, 4, &mut out);
    assert_eq!(out.iter().map(|&(_, j)| j).collect::<Vec<_>>(), vec![1]);
}

/// Found by `solver_orca2_obstacles` (issue 18's ten-minute reruns; input
/// `regressions/solver_orca2_obstacles/bug-units-overflow-at-max-speed`):
/// with a speed limit of `f64::MAX`, ORCA (solved in units of 2^1022 m/s
/// since it became scale-invariant) clipped to the limit with a rounding an
/// ulp above it, and back in m/s that was `+inf`. The same for every method
/// that changes units (VO/RVO/HRVO, ORCA 2D/3D), with or without obstacles.
#[test]
fn a_speed_limit_of_max_comes_back_finite() {
    let wall = Obstacles::new(&[vec![
        [-57.35546875, -213000.0],
        [-5e-324, -12.25],
        [-109.6015625, -6.875],
        [-2.0, 3.349797807812641e-207],
    ]])
    .unwrap();
    for (method, obstacles) in [
        (Method::Orca, &wall),
        (Method::Orca, &Obstacles::empty()),
        (Method::Vo, &wall),
        (Method::Hrvo, &Obstacles::empty()),
    ] {
        let dt = iavoid::params::ParamValue::Float(45.515625);
        let solver = Solver::new(method, &[("dt".into(), dt)]).unwrap();
        let world = WorldBatch {
            dims: Dims {
                worlds: 1,
                agents: 1,
                slots: 0,
                dim: 2,
            },
            positions: &[0.0, 0.0],
            velocities: &[-5.5, 8.875],
            pref_velocities: &[f64::MAX, -93.5078125],
            radius: &[7.25],
            max_speed: &[f64::MAX],
            neighbor_dist: 33.44921875,
            max_neighbors: 1,
        };
        let out = avoid_world(&solver, &world, obstacles).unwrap();
        assert!(
            out.velocity.iter().all(|c| c.is_finite()),
            "{method:?}: {out:?}"
        );
        assert!(
            out.velocity[0] > 1e307,
            "{method:?}: direction kept: {out:?}"
        );
    }
}
