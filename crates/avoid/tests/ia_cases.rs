//! Hand-checked IA / VS cases: the first decision of the thesis's scenarios
//! (Tables 6.3, 6.5, 7.3, 7.4, 7.5), each neighbour given directly (the
//! 15 m neighbour horizon is the caller's business), exact sensing, default
//! parameters (s_f = 1, share of eq. 6.16, velocity region, mid selection).
//! Expected numbers are derived in the comments from the equations.

use iavoid::agent::{BoxAgent, BoxNeighbor, PointAgent, PointNeighbor, Vector};
use iavoid::ia::{ia, ia_explain, Disjoint, IaParams, IaScratch, Region, Selection, Share, Side};
use iavoid::vs::{vs, VsParams, VsScratch};
use iavoid_interval::{from_point, IVec, Interval};

const TOL: f64 = 1e-9;

fn agent<const D: usize>(v: Vector<D>) -> BoxAgent<D> {
    BoxAgent {
        velocity: from_point(&v),
        pref_velocity: v,
        radius: 0.5,
        max_speed: 4.0,
        heading: None,
    }
}

fn nb<const D: usize>(
    pi: Vector<D>,
    vi: Vector<D>,
    pj: Vector<D>,
    vj: Vector<D>,
) -> BoxNeighbor<D> {
    BoxNeighbor {
        rel_position: from_point(&(pj - pi)),
        rel_velocity: from_point(&(vj - vi)),
        radius: Interval::point(0.5),
    }
}

fn close<const D: usize>(got: Vector<D>, want: Vector<D>) {
    assert!((got - want).norm() < 1e-6, "got {got:?}, want {want:?}");
}

fn v2(x: f64, y: f64) -> Vector<2> {
    Vector::<2>::new(x, y)
}
fn v3(x: f64, y: f64, z: f64) -> Vector<3> {
    Vector::<3>::new(x, y, z)
}

/// Table 6.3, agent 1 at (−10, 0) flying (2, 0), agent 2 at (10, 0) flying
/// (−2, 0). p = (20, 0), v = (−4, 0):
/// τ = −(p·v)/(v·v) = 80/16 = 5 s; r_m = p + vτ = 0: the side is ambiguous
/// and `mid` ties → right of the line of approach, up × v̂ = (−v̂_y, v̂_x) =
/// (0, −1) (agent 1's right). r_safe = 0.5 + 0.5 = 1, r_res = 1,
/// share = ‖v_j‖/(‖v_i‖+‖v_j‖) = 2/4 = ½, r_vsi = (0, −½);
/// velocity region v_i + r_vsi/τ = (2, −0.1).
#[test]
fn direct_2d_first_decision() {
    let (p1, v1, p2, v2_) = (v2(-10.0, 0.0), v2(2.0, 0.0), v2(10.0, 0.0), v2(-2.0, 0.0));
    let mut s = IaScratch::default();
    let params = IaParams::thesis();
    let (d, e) = ia_explain(&agent(v1), &[nb(p1, v1, p2, v2_)], &params, &mut s);
    let n = &e.neighbors[0];
    assert!(n.threat && !n.held && !n.skipped && n.priority == Some(0));
    assert!(n.tau.contains(5.0) && n.tau.wid() < TOL);
    assert!(n.resolution.contains(1.0));
    assert!(n.miss.iter().all(|m| m.contains(0.0)));
    assert!(n.correction[0].contains(0.0) && n.correction[1].contains(-0.5));
    close(d.velocity, v2(2.0, -0.1));
    assert_eq!(
        (d.threats, d.threats_skipped, d.region_empty),
        (1, 0, false)
    );
    // Agent 2 sees the mirror image and turns to its own right, +y.
    let d2 = ia(&agent(v2_), &[nb(p2, v2_, p1, v1)], &params, &mut s);
    close(d2.velocity, v2(-2.0, 0.1));
}

/// The same geometry with the other regions. Position / heading:
/// U = v_i·τ + r_vsi = (10, −0.5); command = U/‖U‖·‖v_pref‖
/// = (10, −0.5)·2/√100.25 = (1.997506, −0.0998752).
/// `pass_left` turns the ambiguous side to the left: (2, +0.1).
#[test]
fn direct_2d_regions_and_sides() {
    let (p1, v1, p2, v2_) = (v2(-10.0, 0.0), v2(2.0, 0.0), v2(10.0, 0.0), v2(-2.0, 0.0));
    let k = 2.0 / 100.25f64.sqrt();
    for region in [Region::Heading, Region::Position] {
        let params = IaParams {
            region,
            ..IaParams::thesis()
        };
        let d = ia(
            &agent(v1),
            &[nb(p1, v1, p2, v2_)],
            &params,
            &mut IaScratch::default(),
        );
        close(d.velocity, v2(10.0 * k, -0.5 * k));
    }
    let left = IaParams {
        selection: Selection::PassLeft,
        ..IaParams::thesis()
    };
    let d = ia(
        &agent(v1),
        &[nb(p1, v1, p2, v2_)],
        &left,
        &mut IaScratch::default(),
    );
    close(d.velocity, v2(2.0, 0.1));
    let right = IaParams {
        side: Side::Right,
        ..left
    };
    let d = ia(
        &agent(v1),
        &[nb(p1, v1, p2, v2_)],
        &right,
        &mut IaScratch::default(),
    );
    close(d.velocity, v2(2.0, -0.1));
}

/// Table 6.5, agent 1 at (−10, 0) flying (2, 0) against agents 2 (0, 10)
/// ↓, 3 (10, 0) ←, 4 (0, −10) ↑. All closest approaches are at τ = 5 with
/// r_m = 0 (everyone meets at the origin), so every side is ambiguous:
/// - j = 2: p = (10, 10), v = (−2, −2), v̂ = (−1, −1)/√2, right =
///   (−v̂_y, v̂_x) = (1, −1)/√2; r_vsi = ½·1·right = (0.353553, −0.353553);
///   region (2, 0) + r_vsi/5 = (2.070711, −0.070711);
/// - j = 4: p = (10, −10), v = (−2, 2), right = (−1, −1)/√2, region
///   (1.929289, −0.070711);
/// - j = 3: the head-on case, region (2, −0.1).
///
/// Priority: ‖p‖ = √200, √200, 20: agents 2 and 4 tie and input order
/// decides (2 first). Zero-width regions do not intersect, so 4 and 3 are
/// skipped: 3 threats, 2 skipped, command (2.070711, −0.070711).
#[test]
fn four_agent_2d_first_decision() {
    let p = [v2(-10.0, 0.0), v2(0.0, 10.0), v2(10.0, 0.0), v2(0.0, -10.0)];
    let v = [v2(2.0, 0.0), v2(0.0, -2.0), v2(-2.0, 0.0), v2(0.0, 2.0)];
    let nbs: Vec<_> = (1..4).map(|j| nb(p[0], v[0], p[j], v[j])).collect();
    let (d, e) = ia_explain(
        &agent(v[0]),
        &nbs,
        &IaParams::thesis(),
        &mut IaScratch::default(),
    );
    let h = 0.5f64.sqrt() / 2.0 / 5.0; // |r_vsi component| / τ = 0.0707107
    close(d.velocity, v2(2.0 + h, -h));
    assert_eq!((d.threats, d.threats_skipped), (3, 2));
    let pri: Vec<_> = e.neighbors.iter().map(|n| n.priority).collect();
    assert_eq!(pri, vec![Some(0), Some(2), Some(1)]);
    let skipped: Vec<_> = e.neighbors.iter().map(|n| n.skipped).collect();
    assert_eq!(skipped, vec![false, true, true]);
    let reg = |n: usize| iavoid_interval::mid(&e.neighbors[n].region);
    close(reg(1), v2(2.0, -0.1));
    close(reg(2), v2(2.0 - h, -h));
}

/// Table 7.3: agent 1 at (−10, 0, 0) flying (2, 0, 0), agent 2 at
/// (−7.07, 7.07, 0) flying (1.41, −1.41, 0). p = (2.93, 7.07, 0),
/// v = (−0.59, −1.41, 0): p·v = −11.6974, v·v = 2.3362, τ = 5.0070199;
/// r_m = p + vτ = (−0.0241418, 0.0101019, 0), ‖r_m‖ = 0.0261701 (not
/// ambiguous), d̂ = −r_m/‖r_m‖ = (0.922495, −0.386009, 0);
/// r_res = 1 − 0.0261701 = 0.9738299; share = 1.994041/3.994041 = 0.4992540;
/// r_vsi = (0.4485066, −0.1876730, 0); region v_i + r_vsi/τ
/// = (2.0895755, −0.0374820, 0).
#[test]
fn overlapping_3d_first_decision() {
    let (p1, v1) = (v3(-10.0, 0.0, 0.0), v3(2.0, 0.0, 0.0));
    let (p2, v2_) = (v3(-7.07, 7.07, 0.0), v3(1.41, -1.41, 0.0));
    let (d, e) = ia_explain(
        &agent(v1),
        &[nb(p1, v1, p2, v2_)],
        &IaParams::thesis(),
        &mut IaScratch::default(),
    );
    let n = &e.neighbors[0];
    assert!((n.tau.mid() - 5.0070199).abs() < 1e-6);
    assert!((n.resolution.mid() - 0.9738299).abs() < 1e-6);
    close(
        iavoid_interval::mid(&n.correction),
        v3(0.4485066, -0.1876730, 0.0),
    );
    close(d.velocity, v3(2.0895755, -0.0374820, 0.0));
}

/// Table 7.4: the 3D head-on. p = (20, 0, 0), v = (−4, 0, 0): as in 2D,
/// τ = 5, r_m = 0, right = up × v̂ = (0, −1, 0): command (2, −0.1, 0).
#[test]
fn direct_3d_first_decision() {
    let (p1, v1, p2, v2_) = (
        v3(-10.0, 0.0, 0.0),
        v3(2.0, 0.0, 0.0),
        v3(10.0, 0.0, 0.0),
        v3(-2.0, 0.0, 0.0),
    );
    let d = ia(
        &agent(v1),
        &[nb(p1, v1, p2, v2_)],
        &IaParams::thesis(),
        &mut IaScratch::default(),
    );
    close(d.velocity, v3(2.0, -0.1, 0.0));
}

/// Table 7.5: agent 1 at (−10, 0, 0) flying (2, 0, 0); agents 2 at
/// (5, 8.66, 0) flying (−1, −1.73, 0) and 3 at (5, −8.66, 0) flying
/// (−1, 1.73, 0). For j = 2: p = (15, 8.66, 0), v = (−3, −1.73, 0),
/// τ = 59.9818/11.9929 = 5.0014425, r_m = p + vτ = (−0.0043276, 0.0075044, 0)
/// (the table's rounded numbers miss the origin by 8.7 mm), d̂ =
/// (0.4995558, −0.8662817, 0), r_res = 0.9913372, share = 0.4997779,
/// r_vsi = (0.2475041, −0.4291979, 0), region (2.0494866, −0.0858148, 0).
/// j = 3 is the mirror image (region y = +0.0858148); both are √300 away,
/// so input order gives j = 2 priority and j = 3 is skipped.
#[test]
fn concentric_3d_first_decision() {
    let (p1, v1) = (v3(-10.0, 0.0, 0.0), v3(2.0, 0.0, 0.0));
    let others = [
        (v3(5.0, 8.66, 0.0), v3(-1.0, -1.73, 0.0)),
        (v3(5.0, -8.66, 0.0), v3(-1.0, 1.73, 0.0)),
    ];
    let nbs: Vec<_> = others.iter().map(|(p, v)| nb(p1, v1, *p, *v)).collect();
    let (d, e) = ia_explain(
        &agent(v1),
        &nbs,
        &IaParams::thesis(),
        &mut IaScratch::default(),
    );
    close(d.velocity, v3(2.0494866, -0.0858148, 0.0));
    close(
        iavoid_interval::mid(&e.neighbors[1].region),
        v3(2.0494866, 0.0858148, 0.0),
    );
    assert_eq!((d.threats, d.threats_skipped), (2, 1));
    assert!(e.neighbors[1].skipped);
}

/// With sensor boxes the head-on region widens around the exact answer and
/// the midpoint stays near it; the same point inputs give VS's answer.
#[test]
fn boxes_enclose_the_exact_head_on() {
    let i = |c: f64, r: f64| Interval::around(c, r).unwrap();
    let a = BoxAgent::<2> {
        velocity: IVec::<2>::new(i(2.0, 0.01), i(0.0, 0.01)),
        pref_velocity: v2(2.0, 0.0),
        radius: 0.5,
        max_speed: 4.0,
        heading: None,
    };
    let n = BoxNeighbor::<2> {
        rel_position: IVec::<2>::new(i(20.0, 0.05), i(0.0, 0.05)),
        rel_velocity: IVec::<2>::new(i(-4.0, 0.02), i(0.0, 0.02)),
        radius: i(0.5, 0.01),
    };
    let (d, e) = ia_explain(&a, &[n], &IaParams::thesis(), &mut IaScratch::default());
    let r = &e.neighbors[0].region;
    assert!(r[0].contains(2.0) && r[1].contains(-0.1));
    assert!(r[1].wid() > 0.0 && r[1].wid() < 0.1);
    assert!((d.velocity - v2(2.0, -0.1)).norm() < 0.05);
    let pa = PointAgent::<2> {
        position: Vector::<2>::zeros(),
        velocity: v2(2.0, 0.0),
        pref_velocity: v2(2.0, 0.0),
        radius: 0.5,
        max_speed: 4.0,
    };
    let pn = PointNeighbor::<2> {
        rel_position: v2(20.0, 0.0),
        rel_velocity: v2(-4.0, 0.0),
        radius: 0.5,
    };
    let dv = vs(&pa, &[pn], &VsParams::default(), &mut VsScratch::default());
    close(dv.velocity, v2(2.0, -0.1));
}

/// Diverging, far and passed neighbours are no threat; the command is the
/// preferred velocity, clipped to the speed limit.
#[test]
fn no_threat_gives_preferred_velocity() {
    let mut a = agent(v2(2.0, 0.0));
    let behind = nb(v2(0.0, 0.0), v2(2.0, 0.0), v2(-5.0, 0.0), v2(-2.0, 0.0));
    let wide = nb(v2(0.0, 0.0), v2(2.0, 0.0), v2(10.0, 5.0), v2(-2.0, 0.0));
    let d = ia(
        &a,
        &[behind, wide],
        &IaParams::thesis(),
        &mut IaScratch::default(),
    );
    assert_eq!(d.threats, 0);
    assert_eq!(d.velocity, v2(2.0, 0.0));
    a.pref_velocity = v2(30.0, 40.0);
    let d = ia(&a, &[], &IaParams::thesis(), &mut IaScratch::default());
    assert!((d.velocity - v2(2.4, 3.2)).norm() < 1e-12 && d.velocity.norm() <= 4.0);
}

/// Coincident agents and zero relative velocity: finite commands, and a
/// stationary-relative neighbour inside r_safe is stepped away from.
#[test]
fn degenerate_geometry_is_finite() {
    let a = agent(v2(1.0, 0.0));
    let zero = IVec::<2>::repeat(Interval::ZERO);
    let coincident = BoxNeighbor::<2> {
        rel_position: zero,
        rel_velocity: zero,
        radius: Interval::point(0.5),
    };
    let alongside = BoxNeighbor::<2> {
        rel_position: from_point(&v2(0.0, 0.8)),
        rel_velocity: zero,
        radius: Interval::point(0.5),
    };
    for region in [Region::Heading, Region::Position, Region::Velocity] {
        let params = IaParams {
            region,
            ..IaParams::thesis()
        };
        for n in [coincident, alongside] {
            let d = ia(&a, &[n], &params, &mut IaScratch::default());
            assert!(
                d.velocity.iter().all(|x| x.is_finite()),
                "{region:?}: {d:?}"
            );
            assert!(d.velocity.norm() <= 4.0);
            assert_eq!(d.threats, 1);
        }
    }
    // Alongside, 0.8 m to the left: the correction points away (−y).
    let d = ia(
        &a,
        &[alongside],
        &IaParams::thesis(),
        &mut IaScratch::default(),
    );
    assert!(d.velocity[1] < 0.0);
    // A stopped agent with a stopped neighbour on top of it.
    let mut still = agent(v2(0.0, 0.0));
    still.pref_velocity = v2(0.0, 0.0);
    let d = ia(
        &still,
        &[coincident],
        &IaParams::thesis(),
        &mut IaScratch::default(),
    );
    assert!(d.velocity.iter().all(|x| x.is_finite()));
}

/// Unbounded and empty boxes (never produced by the batch layer, which
/// validates its input) still give a finite command within the limit.
#[test]
fn unbounded_and_empty_boxes_are_finite() {
    let entire = IVec::<3>::repeat(Interval::ENTIRE);
    let empty = IVec::<3>::repeat(Interval::EMPTY);
    let wild = BoxAgent::<3> {
        velocity: entire,
        pref_velocity: v3(1.0, 2.0, 0.0),
        radius: 0.5,
        max_speed: 3.0,
        heading: None,
    };
    let cases = [
        (entire, entire, Interval::ENTIRE),
        (empty, empty, Interval::EMPTY),
        (from_point(&v3(5.0, 0.0, 0.0)), entire, Interval::point(0.5)),
        (
            entire,
            from_point(&v3(-1.0, 0.0, 0.0)),
            Interval::point(0.5),
        ),
    ];
    for region in [Region::Heading, Region::Position, Region::Velocity] {
        for selection in [Selection::Mid, Selection::PassRight] {
            let params = IaParams {
                region,
                selection,
                max_accel: Some(1.0),
                ..IaParams::thesis()
            };
            for a in [wild, agent(v3(2.0, 0.0, 0.0))] {
                for (p, v, r) in cases {
                    let n = BoxNeighbor::<3> {
                        rel_position: p,
                        rel_velocity: v,
                        radius: r,
                    };
                    let d = ia(&a, &[n, n], &params, &mut IaScratch::default());
                    assert!(d.velocity.iter().all(|x| x.is_finite()), "{d:?}");
                    assert!(d.velocity.norm() <= a.max_speed);
                }
            }
        }
    }
}

/// `closing_bound`: a receding neighbour whose relative-velocity box contains
/// 0 (3D, 12 m away, moving off at ≈ 1 m/s ± 1.5 per axis): `[τ]` is
/// unbounded and the speed bound `‖[p]‖ − ‖[v]‖·10 ≤ 12.1 − 10·√(2.5² + 2·1.5²)`
/// `< 0` (sup‖[v]‖ = 3.3), so without the closing bound it is a threat.
/// Closing bound: `inf[p·v] = −12.1·0.5 − 2·0.1·1.5 = −6.35`, closing speed
/// ≤ 6.35/11.9 = 0.534, miss ≥ 11.9 − 5.34 = 6.56 > r_safe = 1: no threat.
/// A closing neighbour (the mirrored velocity) stays a threat either way.
#[test]
fn closing_bound_releases_receding_neighbours() {
    let i = |lo: f64, hi: f64| Interval::new(lo, hi).unwrap();
    let a = agent(v3(2.0, 0.0, 0.0));
    let receding = BoxNeighbor::<3> {
        rel_position: IVec::<3>::new(i(11.9, 12.1), i(-0.1, 0.1), i(-0.1, 0.1)),
        rel_velocity: IVec::<3>::new(i(-0.5, 2.5), i(-1.5, 1.5), i(-1.5, 1.5)),
        radius: Interval::point(0.5),
    };
    let closing = BoxNeighbor::<3> {
        rel_velocity: IVec::<3>::new(i(-2.5, 0.5), i(-1.5, 1.5), i(-1.5, 1.5)),
        ..receding
    };
    let mut s = IaScratch::default();
    let off = IaParams {
        closing_bound: false,
        ..IaParams::thesis()
    };
    let on = IaParams::thesis();
    assert!(on.closing_bound);
    assert_eq!(ia(&a, &[receding], &off, &mut s).threats, 1);
    assert_eq!(ia(&a, &[receding], &on, &mut s).threats, 0);
    assert_eq!(ia(&a, &[closing], &on, &mut s).threats, 1);
    // With no threat the command is the preferred velocity.
    close(ia(&a, &[receding], &on, &mut s).velocity, v3(2.0, 0.0, 0.0));
}

/// The closing bound is sound: sampled exact states of a box around a
/// near-miss approach whose closest approach falls inside the horizon never
/// miss by less than the box's distance bound (`r_safe − sup[r_res]`).
#[test]
fn closing_bound_encloses_sampled_misses() {
    let i = |lo: f64, hi: f64| Interval::new(lo, hi).unwrap();
    let a = agent(v2(2.0, 0.0));
    let n = BoxNeighbor::<2> {
        rel_position: IVec::<2>::new(i(7.0, 8.0), i(0.5, 2.0)),
        rel_velocity: IVec::<2>::new(i(-3.0, 0.5), i(-1.0, 0.2)),
        radius: Interval::point(0.5),
    };
    let (_, e) = ia_explain(&a, &[n], &IaParams::thesis(), &mut IaScratch::default());
    let bound = 1.0 - e.neighbors[0].resolution.sup();
    let steps = 12;
    for ix in 0..=steps {
        for iy in 0..=steps {
            for jx in 0..=steps {
                for jy in 0..=steps {
                    let f = |k: usize| k as f64 / steps as f64;
                    let p = v2(7.0 + f(ix), 0.5 + 1.5 * f(iy));
                    let v = v2(-3.0 + 3.5 * f(jx), -1.0 + 1.2 * f(jy));
                    let vv = v.dot(&v);
                    if vv == 0.0 {
                        continue;
                    }
                    let tau = -p.dot(&v) / vv;
                    if (0.0..=10.0).contains(&tau) {
                        let miss = (p + v * tau).norm();
                        assert!(miss >= bound - 1e-9, "{p:?} {v:?}: {miss} < {bound}");
                    }
                }
            }
        }
    }
}

/// `keep_speed`: the command keeps the selected heading at `‖v_pref‖`;
/// without threats it changes nothing; `tau_min` parses and bounds the
/// correction rate (a larger floor never gives a larger correction here).
#[test]
fn keep_speed_and_tau_min() {
    use iavoid::params::{ParamValue, Params};
    let a = agent(v2(2.0, 0.0));
    let n = nb(v2(0.0, 0.0), v2(2.0, 0.0), v2(15.0, 0.3), v2(-2.0, 0.0));
    let mut s = IaScratch::default();
    let mut p = IaParams::thesis();
    p.set("keep_speed", &ParamValue::Bool(true)).unwrap();
    let d = ia(&a, &[n], &p, &mut s);
    assert_eq!(d.threats, 1);
    assert!((d.velocity.norm() - 2.0).abs() < 1e-12, "{d:?}");
    let plain = ia(&a, &[n], &IaParams::thesis(), &mut s).velocity;
    let cos = d.velocity.dot(&plain) / (d.velocity.norm() * plain.norm());
    assert!(cos > 1.0 - 1e-12, "same heading: {plain:?} {d:?}");
    let far = nb(v2(0.0, 0.0), v2(2.0, 0.0), v2(0.0, 14.0), v2(0.0, 2.0));
    close(ia(&a, &[far], &p, &mut s).velocity, v2(2.0, 0.0));

    let mut q = IaParams::thesis();
    q.set("tau_min", &ParamValue::Float(2.0)).unwrap();
    assert_eq!(q.tau_min, Some(2.0));
    q.set("tau_min", &ParamValue::Str("none".into())).unwrap();
    assert_eq!(q.tau_min, None);
    assert!(q.set("tau_min", &ParamValue::Float(-1.0)).is_err());
    // Imminent head-on (τ = 0.5 s): the floor of 2 s quarters the lateral rate.
    let near = nb(v2(0.0, 0.0), v2(2.0, 0.0), v2(2.0, 0.3), v2(-2.0, 0.0));
    let mut lateral = |t: Option<f64>| {
        let r = IaParams {
            tau_min: t,
            ..IaParams::thesis()
        };
        ia(&a, &[near], &r, &mut s).velocity[1].abs()
    };
    let (floored, plain) = (lateral(Some(2.0)), lateral(None));
    assert!(floored < plain, "{floored} vs {plain}");
}

/// `disjoint`: exact sensing, agent flying (2, 0), `share = "full"`, two
/// oncoming neighbours closing at (−4, 0) (r_safe = 1):
/// - A at (10, 0.5): τ = 40/16 = 2.5 s, r_m = (0, 0.5), r_res = 0.5,
///   r_vsi = (0, −0.5) (away from j), region (2, 0) + r_vsi/τ = (2, −0.2);
/// - B at (20, 0.75): τ = 5 s, r_m = (0, 0.75), r_res = 0.25,
///   r_vsi = (0, −0.25), shift r_vsi/τ = (0, −0.05), region (2, −0.05);
/// - C at (20, −0.75): the mirror of B, shift (0, +0.05).
///
/// The point regions are disjoint: `skip` flies A's (2, −0.2) whichever the
/// second threat; `add` flies (2, −0.25) with B (same side: both
/// corrections) and (2, −0.15) with C (opposite sides: partly cancelling).
/// Either way the second threat counts as skipped (not intersected).
#[test]
fn disjoint_threats_skip_or_add() {
    use iavoid::params::{ParamValue, Params};
    let a = agent(v2(2.0, 0.0));
    let (o, vi, vj) = (v2(0.0, 0.0), v2(2.0, 0.0), v2(-2.0, 0.0));
    let na = nb(o, vi, v2(10.0, 0.5), vj);
    let nb_ = nb(o, vi, v2(20.0, 0.75), vj);
    let nc = nb(o, vi, v2(20.0, -0.75), vj);
    let mut s = IaScratch::default();
    let skip = IaParams {
        share: Share::Full,
        ..IaParams::thesis()
    };
    assert_eq!(skip.disjoint, Disjoint::Skip);
    let mut add = skip.clone();
    add.set("disjoint", &ParamValue::Str("add".into())).unwrap();
    assert_eq!(add.disjoint, Disjoint::Add);
    assert!(add.set("disjoint", &ParamValue::Str("sum".into())).is_err());
    assert!(add.set("disjoint", &ParamValue::Bool(true)).is_err());
    for (second, want_add) in [(nb_, v2(2.0, -0.25)), (nc, v2(2.0, -0.15))] {
        // Input order does not matter: A is nearer either way.
        for pair in [[na, second], [second, na]] {
            let d = ia(&a, &pair, &skip, &mut s);
            assert_eq!((d.threats, d.threats_skipped), (2, 1));
            close(d.velocity, v2(2.0, -0.2));
            let d = ia(&a, &pair, &add, &mut s);
            assert_eq!((d.threats, d.threats_skipped), (2, 1));
            close(d.velocity, want_add);
            let (e_d, e) = ia_explain(&a, &pair, &add, &mut s);
            assert_eq!(e_d, d);
            assert_eq!(e.neighbors.iter().filter(|n| n.skipped).count(), 1);
        }
    }
    // One threat, or overlapping regions: `add` is `skip`.
    assert_eq!(ia(&a, &[na], &add, &mut s), ia(&a, &[na], &skip, &mut s));
    assert_eq!(
        ia(&a, &[na, na], &add, &mut s),
        ia(&a, &[na, na], &skip, &mut s)
    );
}
