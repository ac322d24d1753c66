//! IA among static obstacles: a piece's region (built as a neighbour's at
//! rest, share 1) encloses VS's point construction for every state in the
//! boxes, and the static guard's step never comes within `r + margin` of
//! any point of a piece.

use iavoid::agent::{BoxAgent, PointAgent, Vector};
use iavoid::ia::{ia_explain, IaParams, IaScratch, Region, Share};
use iavoid::obstacle_features::{guard_statics, Piece, GUARD_MARGIN};
use iavoid::vs::vs_neighbor;
use iavoid_interval::{IVec, Interval};
use proptest::prelude::*;

fn inside(x: f64, i: Interval) -> bool {
    let tol = 1e-7 * (1.0 + x.abs());
    i.inf() - tol <= x && x <= i.sup() + tol
}

fn at(lo: f64, hi: f64, t: f64) -> f64 {
    (lo + t * (hi - lo)).clamp(lo, hi)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// Every agent position in its box, every point of the piece and every
    /// velocity in the box give a VS region point inside IA's region box.
    #[test]
    fn piece_region_encloses_the_point_construction(
        lo in prop::array::uniform2(-8.0..8.0f64),
        ext in prop::array::uniform2(prop_oneof![Just(0.0), 0.0..1.0f64]),
        pos_w in prop::array::uniform2(prop_oneof![Just(0.0), 0.0..0.5f64]),
        vel in prop::array::uniform2(-2.0..2.0f64),
        vel_w in prop::array::uniform2(prop_oneof![Just(0.0), 0.0..0.3f64]),
        region in prop_oneof![Just(Region::Heading), Just(Region::Position), Just(Region::Velocity)],
        t in prop::array::uniform6(0.0..=1.0f64),
    ) {
        let hi = [lo[0] + ext[0], lo[1] + ext[1]];
        let piece = Piece::<2> {
            lo: Vector::<2>::from(lo),
            hi: Vector::<2>::from(hi),
            near: Vector::<2>::from(lo),
        };
        let position = IVec::<2>::from_fn(|k, _| Interval::around(0.0, pos_w[k]).unwrap());
        let velocity = IVec::<2>::from_fn(|k, _| Interval::around(vel[k], vel_w[k]).unwrap());
        let agent = BoxAgent::<2> {
            velocity,
            pref_velocity: Vector::<2>::from(vel),
            radius: 0.5,
            max_speed: 4.0,
            heading: None,
        };
        // The thesis construction, VS's (the default's possible-threat and
        // closing rules have no point form).
        let params = IaParams { share: Share::Full, region, hold: false, ..IaParams::thesis() };
        let nb = piece.box_neighbor(&position, &velocity);
        let (_, e) = ia_explain(&agent, &[nb], &params, &mut IaScratch::default());
        let ex = &e.neighbors[0];
        // A point state: agent position, surface point, velocity.
        let p = Vector::<2>::new(at(-pos_w[0], pos_w[0], t[0]), at(-pos_w[1], pos_w[1], t[1]));
        let q = Vector::<2>::new(at(lo[0], hi[0], t[2]), at(lo[1], hi[1], t[3]));
        let v = Vector::<2>::new(
            at(vel[0] - vel_w[0], vel[0] + vel_w[0], t[4]),
            at(vel[1] - vel_w[1], vel[1] + vel_w[1], t[5]),
        );
        prop_assume!(v.norm() > 1e-3);
        let pa = PointAgent::<2> { position: p, velocity: v, pref_velocity: agent.pref_velocity, radius: 0.5, max_speed: 4.0 };
        let pt = Piece::<2> { lo: q, hi: q, near: q }.point_neighbor(&p, &v);
        let w = vs_neighbor(&pa, &pt, &params);
        prop_assert!(inside(w.tau, ex.tau), "tau {} ∉ {}", w.tau, ex.tau);
        if !w.threat {
            return Ok(());
        }
        prop_assert!(ex.threat, "point threat, box not");
        let ambiguous = ex.miss.iter().all(|m| m.contains(0.0));
        prop_assume!(!ambiguous && w.miss.norm() > 1e-3);
        if region == Region::Heading {
            let tau_c = w.tau.clamp(params.dt, params.tau_max);
            prop_assume!((v * tau_c + w.correction).norm() > 1e-3);
        }
        prop_assert!((0..2).all(|k| inside(w.region[k], ex.region[k])),
            "region {:?} ∉ {:?}", w.region, ex.region);
    }

    /// The guarded step keeps every point of every piece at least
    /// `r + GUARD_MARGIN` away, all along the step, for every position in
    /// the box.
    #[test]
    fn guarded_steps_never_come_close(
        pieces in prop::collection::vec(
            (prop::array::uniform3(-3.0..3.0f64), prop::array::uniform3(0.0..1.0f64)), 1..5),
        pos_w in prop::array::uniform3(prop_oneof![Just(0.0), 0.0..0.3f64]),
        vel in prop::array::uniform3(-3.0..3.0f64),
        t in prop::collection::vec(prop::array::uniform3(0.0..=1.0f64), 8),
    ) {
        let r = 0.4;
        let dt = 0.25;
        let position = IVec::<3>::from_fn(|k, _| Interval::around(0.0, pos_w[k]).unwrap());
        let velocity = IVec::<3>::from_fn(|k, _| Interval::point(vel[k]));
        let boxes: Vec<_> = pieces.iter().map(|(lo, ext)| Piece::<3> {
            lo: Vector::<3>::from(*lo),
            hi: Vector::<3>::new(lo[0] + ext[0], lo[1] + ext[1], lo[2] + ext[2]),
            near: Vector::<3>::from(*lo),
        }).collect();
        let statics: Vec<_> = boxes.iter().map(|p| p.box_neighbor(&position, &velocity)).collect();
        let v = guard_statics(Vector::<3>::from(vel), &statics, r, dt);
        prop_assert!(v.norm() <= Vector::<3>::from(vel).norm() + 1e-12);
        for b in &boxes {
            for s in &t {
                let q = Vector::<3>::new(at(b.lo[0], b.hi[0], s[0]), at(b.lo[1], b.hi[1], s[1]), at(b.lo[2], b.hi[2], s[2]));
                for s2 in &t {
                    let p = Vector::<3>::new(at(-pos_w[0], pos_w[0], s2[0]), at(-pos_w[1], pos_w[1], s2[1]), at(-pos_w[2], pos_w[2], s2[2]));
                    let start = (q - p).norm();
                    if start < r + GUARD_MARGIN {
                        continue; // already too close: only not closing further is promised
                    }
                    for k in 0..=8 {
                        let x = p + v * dt * (k as f64 / 8.0);
                        prop_assert!((q - x).norm() >= r + GUARD_MARGIN - 1e-9,
                            "{} < {}", (q - x).norm(), r + GUARD_MARGIN);
                    }
                }
            }
        }
    }
}
