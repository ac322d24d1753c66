//! Property tests of IA: inclusion (every point inside the input boxes gets
//! its τ, r_m, r_res, r_vsi and region inside IA's intervals, the point
//! values computed by VS in plain f64), IA ≡ VS on zero-width boxes, speed
//! limit and finiteness for any boxes (coincident agents, zero velocities).

use iavoid::agent::{BoxAgent, BoxNeighbor, PointAgent, PointNeighbor, Vector};
use iavoid::ia::{ia, ia_explain, IaParams, IaScratch, Region, Selection, Share};
use iavoid::vs::{vs, vs_neighbor, VsParams, VsScratch};
use iavoid_interval::{from_point, IVec, Interval};
use proptest::prelude::*;

/// A box as (centre, half-width) per component.
type BoxSpec<const D: usize> = ([f64; D], [f64; D]);

fn make_box<const D: usize>(b: &BoxSpec<D>) -> IVec<D> {
    IVec::<D>::from_fn(|k, _| Interval::around(b.0[k], b.1[k]).unwrap())
}

/// The point at fractions `t ∈ [0, 1]^D` of the box.
fn sample<const D: usize>(b: &IVec<D>, t: &[f64; D]) -> Vector<D> {
    Vector::<D>::from_fn(|k, _| {
        let (lo, hi) = (b[k].inf(), b[k].sup());
        (lo + t[k] * (hi - lo)).clamp(lo, hi)
    })
}

fn inside(x: f64, i: Interval) -> bool {
    let tol = 1e-7 * (1.0 + x.abs());
    i.inf() - tol <= x && x <= i.sup() + tol
}

fn inside_box<const D: usize>(x: &Vector<D>, b: &IVec<D>) -> bool {
    (0..D).all(|k| inside(x[k], b[k]))
}

fn box_spec<const D: usize>(c: f64, w: f64) -> impl Strategy<Value = BoxSpec<D>> {
    (
        prop::array::uniform(-c..c),
        prop::array::uniform(prop_oneof![Just(0.0), 0.0..w]),
    )
        .prop_map(|(a, b): ([f64; D], [f64; D])| (a, b))
}

/// Parameters; `span` (whose VS form is its midpoint, so IA ≡ VS holds only
/// for one threat) only when `with_span`.
fn params_strategy(with_span: bool) -> impl Strategy<Value = IaParams> {
    let mut shares = vec![Share::Thesis, Share::Half, Share::Full];
    if with_span {
        shares.push(Share::Span);
    }
    (
        prop_oneof![
            Just(Region::Heading),
            Just(Region::Position),
            Just(Region::Velocity)
        ],
        prop::sample::select(shares),
        prop_oneof![
            Just(Selection::Mid),
            Just(Selection::PassRight),
            Just(Selection::PassLeft)
        ],
        prop_oneof![Just(None), Just(Some(2.0))],
        0.5..2.5f64,
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(
            |(region, share, selection, max_accel, safety_factor, hold, clip)| IaParams {
                region,
                share,
                selection,
                max_accel,
                safety_factor,
                hold,
                clip_resolution: clip,
                ..IaParams::thesis()
            },
        )
}

/// Inclusion for one neighbour: the point quantities lie in IA's intervals.
fn check_inclusion<const D: usize>(
    params: &IaParams,
    vi: &BoxSpec<D>,
    pref: [f64; D],
    p: &BoxSpec<D>,
    v: &BoxSpec<D>,
    rj: (f64, f64),
    t: ([f64; D], [f64; D], [f64; D], f64),
) -> Result<(), TestCaseError> {
    let agent = BoxAgent::<D> {
        velocity: make_box(vi),
        pref_velocity: Vector::<D>::from(pref),
        radius: 0.5,
        max_speed: 4.0,
        heading: None,
    };
    let nb = BoxNeighbor::<D> {
        rel_position: make_box(p),
        rel_velocity: make_box(v),
        radius: Interval::around(rj.0, rj.1).unwrap(),
    };
    let (_, e) = ia_explain(&agent, &[nb], params, &mut IaScratch::default());
    let ex = &e.neighbors[0];
    let pa = PointAgent::<D> {
        position: Vector::<D>::zeros(),
        velocity: sample(&agent.velocity, &t.0),
        pref_velocity: agent.pref_velocity,
        radius: 0.5,
        max_speed: 4.0,
    };
    let pn = PointNeighbor::<D> {
        rel_position: sample(&nb.rel_position, &t.1),
        rel_velocity: sample(&nb.rel_velocity, &t.2),
        radius: nb.radius.inf() + t.3 * nb.radius.wid(),
    };
    prop_assume!(pn.rel_velocity.norm() > 1e-3);
    let pt = vs_neighbor(&pa, &pn, params);
    prop_assert!(inside(pt.tau, ex.tau), "tau {} ∉ {}", pt.tau, ex.tau);
    prop_assert!(
        inside_box(&pt.miss, &ex.miss),
        "miss {:?} ∉ {:?}",
        pt.miss,
        ex.miss
    );
    if (0.0..=params.tau_max).contains(&pt.tau) {
        prop_assert!(inside(pt.resolution, ex.resolution));
    }
    if !pt.threat {
        return Ok(());
    }
    prop_assert!(ex.threat, "point threat, box not: {pt:?} {ex:?}");
    // The correction direction is only comparable where neither side rule ran.
    let ambiguous = ex.miss.iter().all(|m| m.contains(0.0));
    prop_assume!(!ambiguous && pt.miss.norm() > 1e-3);
    prop_assert!(
        inside_box(&pt.correction, &ex.correction),
        "r_vsi {:?} ∉ {:?}",
        pt.correction,
        ex.correction
    );
    if params.region == Region::Heading {
        // unit(U) is ill-conditioned where U nearly vanishes.
        let tau_c = pt.tau.clamp(params.dt, params.tau_max);
        prop_assume!((pa.velocity * tau_c + pt.correction).norm() > 1e-3);
    }
    prop_assert!(
        inside_box(&pt.region, &ex.region),
        "region {:?} ∉ {:?}",
        pt.region,
        ex.region
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn inclusion_2d(
        params in params_strategy(true),
        vi in box_spec::<2>(3.0, 0.5),
        pref in prop::array::uniform2(-3.0..3.0f64),
        p in box_spec::<2>(15.0, 2.0),
        v in box_spec::<2>(5.0, 1.0),
        rj in (0.2..1.0f64, 0.0..0.3f64),
        t in (prop::array::uniform2(0.0..=1.0f64), prop::array::uniform2(0.0..=1.0f64),
              prop::array::uniform2(0.0..=1.0f64), 0.0..=1.0f64),
    ) {
        check_inclusion(&params, &vi, pref, &p, &v, rj, t)?;
    }

    #[test]
    fn inclusion_3d(
        params in params_strategy(true),
        vi in box_spec::<3>(3.0, 0.5),
        pref in prop::array::uniform3(-3.0..3.0f64),
        p in box_spec::<3>(15.0, 2.0),
        v in box_spec::<3>(5.0, 1.0),
        rj in (0.2..1.0f64, 0.0..0.3f64),
        t in (prop::array::uniform3(0.0..=1.0f64), prop::array::uniform3(0.0..=1.0f64),
              prop::array::uniform3(0.0..=1.0f64), 0.0..=1.0f64),
    ) {
        check_inclusion(&params, &vi, pref, &p, &v, rj, t)?;
    }
}

/// Point inputs away from every decision boundary of VS (threat tests, side
/// ambiguity, proximity ties), where zero-width IA must agree with VS.
fn well_posed<const D: usize>(a: &PointAgent<D>, nbs: &[PointNeighbor<D>], p: &IaParams) -> bool {
    let margin = 1e-6;
    let away = |tau: f64| (tau.abs() > margin) && ((tau - p.tau_max).abs() > margin);
    for (k, n) in nbs.iter().enumerate() {
        let w = vs_neighbor(a, n, p);
        if !away(w.tau) || w.resolution.abs() < margin || w.miss.norm() < margin {
            return false;
        }
        // The hold test at the preferred velocity.
        let held = PointNeighbor {
            rel_velocity: n.rel_velocity + (a.velocity - a.pref_velocity) * 2.0,
            ..*n
        };
        let h = vs_neighbor(a, &held, p);
        if !away(h.tau) || h.resolution.abs() < margin || n.rel_velocity.norm() < margin {
            return false;
        }
        for m in &nbs[k + 1..] {
            if (m.rel_position.norm() - n.rel_position.norm()).abs() < margin {
                return false;
            }
        }
    }
    true
}

fn check_equivalence<const D: usize>(
    params: &IaParams,
    vi: [f64; D],
    pref: [f64; D],
    nbs: &[([f64; D], [f64; D], f64)],
) -> Result<(), TestCaseError> {
    let pa = PointAgent::<D> {
        position: Vector::<D>::zeros(),
        velocity: Vector::<D>::from(vi),
        pref_velocity: Vector::<D>::from(pref),
        radius: 0.5,
        max_speed: 4.0,
    };
    let pn: Vec<_> = nbs
        .iter()
        .map(|(p, v, r)| PointNeighbor::<D> {
            rel_position: Vector::<D>::from(*p),
            rel_velocity: Vector::<D>::from(*v),
            radius: *r,
        })
        .collect();
    prop_assume!(well_posed(&pa, &pn, params));
    let ba = BoxAgent::<D> {
        velocity: from_point(&pa.velocity),
        pref_velocity: pa.pref_velocity,
        radius: pa.radius,
        max_speed: pa.max_speed,
        heading: None,
    };
    let bn: Vec<_> = pn
        .iter()
        .map(|n| BoxNeighbor::<D> {
            rel_position: from_point(&n.rel_position),
            rel_velocity: from_point(&n.rel_velocity),
            radius: Interval::point(n.radius),
        })
        .collect();
    let di = ia(&ba, &bn, params, &mut IaScratch::default());
    let dv = vs(
        &pa,
        &pn,
        &VsParams::from_ia(params),
        &mut VsScratch::default(),
    );
    prop_assert_eq!(di.threats, dv.threats);
    prop_assert_eq!(di.threats_skipped, dv.threats_skipped);
    prop_assert!(
        (di.velocity - dv.velocity).norm() <= 1e-9 * (1.0 + dv.velocity.norm()),
        "ia {:?} vs vs {:?}",
        di,
        dv
    );
    Ok(())
}

fn neighbor_points<const D: usize>() -> impl Strategy<Value = Vec<([f64; D], [f64; D], f64)>> {
    prop::collection::vec(
        (
            prop::array::uniform(-12.0..12.0f64),
            prop::array::uniform(-5.0..5.0f64),
            0.2..1.0f64,
        ),
        1..6,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn ia_equals_vs_on_points_2d(
        params in params_strategy(false),
        vi in prop::array::uniform2(-3.0..3.0f64),
        pref in prop::array::uniform2(-3.0..3.0f64),
        nbs in neighbor_points::<2>(),
    ) {
        check_equivalence(&params, vi, pref, &nbs)?;
    }

    #[test]
    fn ia_equals_vs_on_points_3d(
        params in params_strategy(false),
        vi in prop::array::uniform3(-3.0..3.0f64),
        pref in prop::array::uniform3(-3.0..3.0f64),
        nbs in neighbor_points::<3>(),
    ) {
        check_equivalence(&params, vi, pref, &nbs)?;
    }
}

/// Any boxes, including ones containing zero (coincident agents, zero or
/// unknown relative velocity) and wide ones: a finite command within the
/// speed limit, and `ia` is `ia_explain` without the record.
fn check_limits<const D: usize>(
    params: &IaParams,
    vi: &BoxSpec<D>,
    pref: [f64; D],
    max_speed: f64,
    nbs: &[(BoxSpec<D>, BoxSpec<D>, f64)],
) -> Result<(), TestCaseError> {
    let agent = BoxAgent::<D> {
        velocity: make_box(vi),
        pref_velocity: Vector::<D>::from(pref),
        radius: 0.5,
        max_speed,
        heading: None,
    };
    let bn: Vec<_> = nbs
        .iter()
        .map(|(p, v, r)| BoxNeighbor::<D> {
            rel_position: make_box(p),
            rel_velocity: make_box(v),
            radius: Interval::around(*r, 0.1).unwrap(),
        })
        .collect();
    let mut s = IaScratch::default();
    let d = ia(&agent, &bn, params, &mut s);
    prop_assert!(d.velocity.iter().all(|x| x.is_finite()), "{:?}", d);
    prop_assert!(d.velocity.norm() <= max_speed + 1e-9, "{:?}", d);
    // Bit for bit (the signs of zeros too): the decision path's shortcuts
    // (a box too wide to be a certain threat goes straight to
    // `tau_possible`) leave the command as the recorded path, which runs
    // every test, computes it.
    let (d2, e) = ia_explain(&agent, &bn, params, &mut s);
    let bits = |v: &Vector<D>| v.map(f64::to_bits);
    prop_assert_eq!(bits(&d.velocity), bits(&d2.velocity));
    prop_assert_eq!(d, d2);
    prop_assert_eq!(e.selected, d.velocity);
    prop_assert_eq!(e.neighbors.len(), bn.len());
    prop_assert!(d.threats_skipped <= d.threats);
    // VS on the midpoints keeps the same guarantees.
    let pa = PointAgent::<D> {
        position: Vector::<D>::zeros(),
        velocity: iavoid_interval::mid(&agent.velocity),
        pref_velocity: agent.pref_velocity,
        radius: 0.5,
        max_speed,
    };
    let pn: Vec<_> = bn
        .iter()
        .map(|n| PointNeighbor::<D> {
            rel_position: iavoid_interval::mid(&n.rel_position),
            rel_velocity: iavoid_interval::mid(&n.rel_velocity),
            radius: n.radius.mid(),
        })
        .collect();
    let dv = vs(
        &pa,
        &pn,
        &VsParams::from_ia(params),
        &mut VsScratch::default(),
    );
    prop_assert!(dv.velocity.iter().all(|x| x.is_finite()), "{:?}", dv);
    prop_assert!(dv.velocity.norm() <= max_speed + 1e-9, "{:?}", dv);
    Ok(())
}

fn small_box<const D: usize>() -> impl Strategy<Value = BoxSpec<D>> {
    prop_oneof![
        Just(([0.0; D], [0.0; D])),
        box_spec::<D>(1.0, 3.0),
        box_spec::<D>(20.0, 5.0),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn command_is_finite_and_limited_2d(
        params in params_strategy(false),
        vi in small_box::<2>(),
        pref in prop::array::uniform2(-6.0..6.0f64),
        max_speed in prop_oneof![Just(0.0), 0.0..5.0f64],
        nbs in prop::collection::vec((small_box::<2>(), small_box::<2>(), 0.1..1.0f64), 0..8),
    ) {
        check_limits(&params, &vi, pref, max_speed, &nbs)?;
    }

    #[test]
    fn command_is_finite_and_limited_3d(
        params in params_strategy(false),
        vi in small_box::<3>(),
        pref in prop::array::uniform3(-6.0..6.0f64),
        max_speed in prop_oneof![Just(0.0), 0.0..5.0f64],
        nbs in prop::collection::vec((small_box::<3>(), small_box::<3>(), 0.1..1.0f64), 0..8),
    ) {
        check_limits(&params, &vi, pref, max_speed, &nbs)?;
    }
}

/// The default's options, with the hold and horizon choices varied.
fn default_variants() -> impl Strategy<Value = IaParams> {
    (any::<bool>(), any::<bool>(), any::<bool>(), any::<bool>()).prop_map(
        |(hold, hold_possible, closing_bound, possible)| IaParams {
            hold,
            hold_possible,
            closing_bound,
            tau_possible: possible.then_some(0.1),
            ..IaParams::default()
        },
    )
}

/// Position boxes from points to a few metres wide, around the `2·r_safe`
/// width where the shortcut starts to apply.
fn wide_box<const D: usize>() -> impl Strategy<Value = BoxSpec<D>> {
    prop_oneof![
        Just(([0.0; D], [0.0; D])),
        box_spec::<D>(8.0, 0.4),
        box_spec::<D>(8.0, 2.5),
        box_spec::<D>(2.0, 2.5),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn explain_decides_as_ia_2d(
        params in default_variants(),
        vi in small_box::<2>(),
        pref in prop::array::uniform2(-3.0..3.0f64),
        nbs in prop::collection::vec((wide_box::<2>(), small_box::<2>(), 0.1..1.0f64), 0..8),
    ) {
        check_limits(&params, &vi, pref, 4.0, &nbs)?;
    }

    #[test]
    fn explain_decides_as_ia_3d(
        params in default_variants(),
        vi in small_box::<3>(),
        pref in prop::array::uniform3(-3.0..3.0f64),
        nbs in prop::collection::vec((wide_box::<3>(), small_box::<3>(), 0.1..1.0f64), 0..6),
    ) {
        check_limits(&params, &vi, pref, 4.0, &nbs)?;
    }
}
