//! The options of the robust IA configuration that the thesis does not have:
//! `side = "altitude"` (vertical separation by the sign of `[p_z]`) and
//! `cap_speed` (never faster than the desired speed while avoiding).

use iavoid::agent::{BoxAgent, BoxNeighbor, PointAgent, PointNeighbor, Vector};
use iavoid::ia::{ia, ia_explain, IaParams, IaScratch, Selection, Share, Side};
use iavoid::params::{ParamValue, Params};
use iavoid::vs::{vs, VsParams, VsScratch};
use iavoid_interval::{from_point, IVec, Interval};
use proptest::prelude::*;

fn iv(lo: f64, hi: f64) -> Interval {
    Interval::new(lo, hi).unwrap()
}

/// A box of half-width `w` around `c`.
fn around<const D: usize>(c: Vector<D>, w: f64) -> IVec<D> {
    IVec::<D>::from_fn(|k, _| iv(c[k] - w, c[k] + w))
}

fn agent3(v: Vector<3>, w: f64) -> BoxAgent<3> {
    BoxAgent {
        velocity: around(v, w),
        pref_velocity: v,
        radius: 0.5,
        max_speed: 4.0,
        heading: None,
    }
}

fn nb3(p: Vector<3>, v: Vector<3>, wp: f64, wv: f64) -> BoxNeighbor<3> {
    BoxNeighbor {
        rel_position: around(p, wp),
        rel_velocity: around(v, wv),
        radius: iv(0.5, 0.5),
    }
}

/// The defaults with one parameter set (as a user's keyword would).
fn with(name: &str, value: ParamValue) -> IaParams {
    let mut p = IaParams::thesis();
    p.set(name, &value).unwrap();
    p
}

fn altitude() -> IaParams {
    with("side", ParamValue::Str("altitude".into()))
}

/// A 3D head-on pair at the same height up to 0.6 m, with a relative
/// velocity box too wide to tell the side of passing ([r_m] contains 0):
/// the lower agent descends, the upper one climbs (each sees the other's
/// relative position negated), and the horizontal command is the one of
/// `side = "right"` only when `[p_z]` contains 0.
#[test]
fn altitude_separates_vertically_and_reciprocally() {
    let (wp, wv) = (0.3, 1.5);
    let lower = agent3(Vector::<3>::new(2.0, 0.0, 0.0), 0.5);
    let upper = agent3(Vector::<3>::new(-2.0, 0.0, 0.0), 0.5);
    let seen_by_lower = nb3(
        Vector::<3>::new(12.0, 0.1, 0.6),
        Vector::<3>::new(-4.0, 0.0, 0.0),
        wp,
        wv,
    );
    let seen_by_upper = nb3(
        Vector::<3>::new(-12.0, -0.1, -0.6),
        Vector::<3>::new(4.0, 0.0, 0.0),
        wp,
        wv,
    );
    let p = altitude();
    let mut s = IaScratch::default();
    let (dl, el) = ia_explain(&lower, &[seen_by_lower], &p, &mut s);
    let (du, eu) = ia_explain(&upper, &[seen_by_upper], &p, &mut s);
    assert!(el.neighbors[0].threat && eu.neighbors[0].threat);
    // The correction is vertical: down for the lower agent, up for the upper.
    let cl = el.neighbors[0].correction;
    let cu = eu.neighbors[0].correction;
    assert!(cl[2].inf() < 0.0 && cl[2].sup() <= 0.0, "{cl:?}");
    assert!(cl[0] == Interval::ZERO && cl[1] == Interval::ZERO, "{cl:?}");
    assert!(cu[2].sup() > 0.0 && cu[2].inf() >= 0.0, "{cu:?}");
    assert!(
        dl.velocity[2] < 0.0 && du.velocity[2] > 0.0,
        "{dl:?} {du:?}"
    );

    // [p_z] straddling 0: exactly the "right" rule.
    let level = nb3(
        Vector::<3>::new(12.0, 0.1, 0.1),
        Vector::<3>::new(-4.0, 0.0, 0.0),
        wp,
        wv,
    );
    let right = IaParams {
        side: Side::Right,
        ..IaParams::thesis()
    };
    assert_eq!(
        ia(&lower, &[level], &p, &mut s),
        ia(&lower, &[level], &right, &mut s)
    );
}

/// In 2D there is no vertical: `altitude` is `right`.
#[test]
fn altitude_is_right_in_2d() {
    let a = BoxAgent::<2> {
        velocity: around(Vector::<2>::new(2.0, 0.0), 0.5),
        pref_velocity: Vector::<2>::new(2.0, 0.0),
        radius: 0.5,
        max_speed: 4.0,
        heading: None,
    };
    let n = BoxNeighbor::<2> {
        rel_position: around(Vector::<2>::new(12.0, 0.1), 0.3),
        rel_velocity: around(Vector::<2>::new(-4.0, 0.0), 1.5),
        radius: iv(0.5, 0.5),
    };
    let right = IaParams {
        side: Side::Right,
        ..IaParams::thesis()
    };
    let mut s = IaScratch::default();
    let d = ia(&a, &[n], &altitude(), &mut s);
    assert_eq!(d.threats, 1);
    assert_eq!(d, ia(&a, &[n], &right, &mut s));
}

/// `cap_speed`: with a threat the command is never faster than `‖v_pref‖`
/// and a slower selection is flown as is; without a threat nothing changes.
#[test]
fn cap_speed_only_slows() {
    let mut s = IaScratch::default();
    let capped = with("cap_speed", ParamValue::Bool(true));
    assert!(capped.cap_speed && !IaParams::thesis().cap_speed);
    assert!(IaParams::thesis()
        .set("cap_speed", &ParamValue::Float(1.0))
        .is_err());
    let mut geometries = Vec::new();
    for k in 0..40 {
        // Converging from every bearing (corrections mostly across track).
        let t = k as f64 / 40.0 * std::f64::consts::TAU;
        geometries.push((
            Vector::<3>::new(8.0 * t.cos(), 8.0 * t.sin(), 0.2),
            Vector::<3>::new(-3.0 * t.cos() - 1.0, -3.0 * t.sin(), 0.0),
        ));
    }
    for k in 1..5 {
        // Crossing just ahead from the right: the correction points back.
        let d = 0.2 * k as f64;
        geometries.push((
            Vector::<3>::new(d, -4.0, 0.1),
            Vector::<3>::new(0.0, 2.0, 0.0),
        ));
    }
    let mut slower = 0;
    for (pos, vel) in geometries {
        let a = agent3(Vector::<3>::new(2.0, 0.0, 0.0), 0.4);
        let n = nb3(pos, vel, 0.2, 0.5);
        let free = ia(&a, &[n], &IaParams::thesis(), &mut s);
        let d = ia(&a, &[n], &capped, &mut s);
        assert_eq!(d.threats, free.threats);
        if free.threats == 0 {
            assert_eq!(d, free);
        } else if free.velocity.norm() > 2.0 {
            assert!((d.velocity.norm() - 2.0).abs() < 1e-12, "{d:?}");
            let cos = d.velocity.dot(&free.velocity) / (2.0 * free.velocity.norm());
            assert!(cos > 1.0 - 1e-12, "same heading: {free:?} {d:?}");
        } else {
            slower += 1;
            assert_eq!(d.velocity, free.velocity);
        }
    }
    assert!(slower > 0, "some geometry must select a slower velocity");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Exact head-on approaches (`v = −p/2`, integer `p`: `[r_m]` is exactly
    /// 0, the side is ambiguous) on zero-width boxes: IA is Vector Sharing
    /// with the altitude rule too, and the agent below descends.
    #[test]
    fn altitude_head_on_ia_equals_vs(
        share in prop::sample::select(vec![Share::Thesis, Share::Half, Share::Full]),
        selection in prop::sample::select(vec![Selection::Mid, Selection::PassRight]),
        p in prop::array::uniform3(-12i32..12),
        vi in prop::array::uniform2(-2.0..2.0f64),
    ) {
        let p = Vector::<3>::new(p[0] as f64, p[1] as f64, p[2] as f64);
        prop_assume!(p.norm() > 2.0);
        let params = IaParams { share, selection, side: Side::Altitude, ..IaParams::thesis() };
        let v_i = Vector::<3>::new(vi[0], vi[1], 0.0);
        let pa = PointAgent::<3> {
            position: Vector::<3>::zeros(),
            velocity: v_i,
            pref_velocity: v_i,
            radius: 0.5,
            max_speed: 4.0,
        };
        let pn = [PointNeighbor::<3> { rel_position: p, rel_velocity: -p / 2.0, radius: 0.5 }];
        let ba = BoxAgent::<3> {
            velocity: from_point(&v_i),
            pref_velocity: v_i,
            radius: 0.5,
            max_speed: 4.0,
            heading: None,
        };
        let bn = [BoxNeighbor::<3> {
            rel_position: from_point(&p),
            rel_velocity: from_point(&(-p / 2.0)),
            radius: Interval::point(0.5),
        }];
        let di = ia(&ba, &bn, &params, &mut IaScratch::default());
        let dv = vs(&pa, &pn, &VsParams::from_ia(&params), &mut VsScratch::default());
        prop_assert_eq!(di.threats, 1);
        prop_assert_eq!(di.threats, dv.threats);
        prop_assert!(
            (di.velocity - dv.velocity).norm() <= 1e-9 * (1.0 + dv.velocity.norm()),
            "ia {:?} vs vs {:?}", di, dv
        );
        if p[2] != 0.0 {
            prop_assert!(di.velocity[2] * p[2] < 0.0, "{:?} for p {:?}", di, p);
        }
    }
}

fn agent2(v: Vector<2>, w: f64) -> BoxAgent<2> {
    BoxAgent {
        velocity: around(v, w),
        pref_velocity: v,
        radius: 0.5,
        max_speed: 4.0,
        heading: None,
    }
}

fn nb2(p: Vector<2>, v: Vector<2>, wp: f64, wv: f64) -> BoxNeighbor<2> {
    BoxNeighbor {
        rel_position: around(p, wp),
        rel_velocity: around(v, wv),
        radius: iv(0.5, 0.5),
    }
}

/// A 2D agent and its neighbours on zero-width boxes (exact sensing).
fn exact_2d(
    vi: [f64; 2],
    pref: [f64; 2],
    p: &[[f64; 2]],
    v: &[[f64; 2]],
) -> (BoxAgent<2>, Vec<BoxNeighbor<2>>) {
    let a = BoxAgent::<2> {
        velocity: from_point(&Vector::<2>::new(vi[0], vi[1])),
        pref_velocity: Vector::<2>::new(pref[0], pref[1]),
        radius: 0.5,
        max_speed: 4.0,
        heading: None,
    };
    let nbs = p
        .iter()
        .zip(v)
        .map(|(p, v)| BoxNeighbor::<2> {
            rel_position: from_point(&Vector::<2>::new(p[0], p[1])),
            rel_velocity: from_point(&Vector::<2>::new(v[0], v[1])),
            radius: Interval::point(0.5),
        })
        .collect();
    (a, nbs)
}

fn possible(h: f64) -> IaParams {
    with("tau_possible", ParamValue::Float(h))
}

/// `tau_possible`: a possible threat (its `[r_res]` also holds safe misses)
/// whose closest approach cannot come before the short horizon is no threat;
/// a certain one at the same range is still avoided; inside the short
/// horizon the possible threat is avoided again.
#[test]
fn tau_possible_defers_only_possible_threats() {
    let mut s = IaScratch::default();
    let a = agent2(Vector::<2>::new(2.0, 0.0), 0.5);
    // 12 m ahead closing at 3.5-4.5 m/s ([τ] from about 2 s: beyond 1.5 s).
    let wide = nb2(
        Vector::<2>::new(12.0, 0.4),
        Vector::<2>::new(-4.0, 0.0),
        0.3,
        0.5,
    );
    let narrow = nb2(
        Vector::<2>::new(12.0, 0.4),
        Vector::<2>::new(-4.0, 0.0),
        0.01,
        0.01,
    );
    let long = IaParams::thesis();
    let short = possible(1.5);
    let (_, e) = ia_explain(&a, &[wide], &long, &mut s);
    let n = &e.neighbors[0];
    assert!(
        n.threat && n.resolution.inf() <= 0.0 && n.tau.inf() > 1.5,
        "{n:?}"
    );
    let (d, e) = ia_explain(&a, &[wide], &short, &mut s);
    assert!(!e.neighbors[0].threat, "{:?}", e.neighbors[0]);
    assert_eq!(d.threats, 0);
    assert_eq!(d.velocity, a.pref_velocity);
    // The certain threat keeps the long horizon: the same decision.
    let (_, e) = ia_explain(&a, &[narrow], &long, &mut s);
    assert!(e.neighbors[0].threat && e.neighbors[0].resolution.inf() > 0.0);
    assert_eq!(
        ia(&a, &[narrow], &short, &mut s),
        ia(&a, &[narrow], &long, &mut s)
    );
    // Closer in, the possible threat is one again, with [τ] clipped to 1.5 s.
    let near = nb2(
        Vector::<2>::new(4.0, 0.4),
        Vector::<2>::new(-4.0, 0.0),
        0.3,
        0.5,
    );
    let (d, e) = ia_explain(&a, &[near], &short, &mut s);
    assert!(
        e.neighbors[0].threat && d.threats == 1,
        "{:?}",
        e.neighbors[0]
    );
    // A horizon longer than tau_max changes nothing.
    assert_eq!(
        ia(&a, &[wide], &possible(20.0), &mut s),
        ia(&a, &[wide], &long, &mut s)
    );
    // Parsing: "none" or a positive number.
    let mut p = IaParams::thesis();
    assert!(p.set("tau_possible", &ParamValue::Float(0.0)).is_err());
    assert!(p.set("tau_possible", &ParamValue::Bool(true)).is_err());
    p.set("tau_possible", &ParamValue::Str("none".into()))
        .unwrap();
    assert_eq!(p, IaParams::thesis());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// On zero-width boxes (exact sensing) every threat whose resolution is
    /// positive is certain, so `tau_possible` changes nothing.
    #[test]
    fn tau_possible_is_inert_on_exact_boxes(
        h in 0.3..3.9f64,
        p in prop::collection::vec(prop::array::uniform2(-15.0..15.0f64), 1..5),
        v in prop::collection::vec(prop::array::uniform2(-4.0..4.0f64), 1..5),
        vi in prop::array::uniform2(-2.0..2.0f64),
    ) {
        let robust = |tau_possible| IaParams {
            share: Share::Span,
            selection: Selection::PassRight,
            tau_max: 4.0,
            tau_possible,
            ..IaParams::thesis()
        };
        let (a, nbs) = exact_2d(vi, vi, &p, &v);
        let mut s = IaScratch::default();
        let (long, e) = ia_explain(&a, &nbs, &robust(None), &mut s);
        // Rounding can leave a grazing threat's [r_res] straddling 0.
        prop_assume!(e.neighbors.iter().all(|n| !n.threat || n.held || n.resolution.inf() > 0.0));
        let short = ia(&a, &nbs, &robust(Some(h)), &mut s);
        prop_assert_eq!(short, long);
    }
}

/// `hold_possible = false`: the hold rule keeps a certain threat (exact
/// boxes) as before, and no longer a possible one (wide boxes). The agent
/// flies right of its preferred velocity; the neighbour 10 m ahead, 3.5 m to
/// the left, is safe on this course but, with both turning back, would
/// pass 0.48 m off (exact) or anywhere within the boxes (wide).
#[test]
fn hold_possible_off_holds_only_certain_threats() {
    let mut s = IaScratch::default();
    let certain_only = with("hold_possible", ParamValue::Bool(false));
    assert!(IaParams::thesis().hold && IaParams::thesis().hold_possible);
    assert!(IaParams::thesis()
        .set("hold_possible", &ParamValue::Float(0.0))
        .is_err());
    let deviated = |w: f64| BoxAgent::<2> {
        velocity: around(Vector::<2>::new(2.0, -0.6), w),
        pref_velocity: Vector::<2>::new(2.0, 0.0),
        radius: 0.5,
        max_speed: 4.0,
        heading: None,
    };
    let ahead = |wp: f64, wv: f64| {
        nb2(
            Vector::<2>::new(10.0, 3.5),
            Vector::<2>::new(-4.0, 0.0),
            wp,
            wv,
        )
    };
    // Exact: held either way, the same decision (the current course).
    let (a, n) = (deviated(0.0), ahead(0.0, 0.0));
    let (d, e) = ia_explain(&a, &[n], &IaParams::thesis(), &mut s);
    assert!(
        e.neighbors[0].held && d.threats == 1,
        "{:?}",
        e.neighbors[0]
    );
    assert_eq!(ia(&a, &[n], &certain_only, &mut s), d);
    // Wide boxes: held only while possible threats may be held.
    let (a, n) = (deviated(0.5), ahead(0.3, 0.5));
    let (_, e) = ia_explain(&a, &[n], &IaParams::thesis(), &mut s);
    assert!(e.neighbors[0].held, "{:?}", e.neighbors[0]);
    let (d, e) = ia_explain(&a, &[n], &certain_only, &mut s);
    assert!(!e.neighbors[0].threat && !e.neighbors[0].held && d.threats == 0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// On zero-width boxes every held threat is certain, so
    /// `hold_possible = false` changes nothing.
    #[test]
    fn hold_possible_is_inert_on_exact_boxes(
        p in prop::collection::vec(prop::array::uniform2(-15.0..15.0f64), 1..5),
        v in prop::collection::vec(prop::array::uniform2(-4.0..4.0f64), 1..5),
        vi in prop::array::uniform2(-2.0..2.0f64),
        pref in prop::array::uniform2(-2.0..2.0f64),
    ) {
        let (a, nbs) = exact_2d(vi, pref, &p, &v);
        let mut s = IaScratch::default();
        let full = ia(&a, &nbs, &IaParams::thesis(), &mut s);
        let certain = IaParams { hold_possible: false, ..IaParams::thesis() };
        prop_assert_eq!(ia(&a, &nbs, &certain, &mut s), full);
    }
}
