//! ORCA's linear programs on nearly parallel constraints (tilted by up to
//! 1e-5 rad against another one, either way round, slightly shifted): when
//! `solve` reports success, every constraint holds to 1e-9 m/s. RVO2's
//! parallel tests skipped such constraints and the answers violated them by
//! up to 1e-5 (2D) and 3e-3 m/s (3D); the exact cases are unit tests in
//! `orca::lp2` and `orca::lp3`.

use iavoid::orca::lp2::{self, Line, V2};
use iavoid::orca::lp3::{self, Plane, V3};
use proptest::prelude::*;
use std::f64::consts::{PI, TAU};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn lp2_nearly_parallel_lines_hold_when_feasible(
        base in prop::collection::vec((-3.0..3.0f64, -3.0..3.0f64, 0.0..TAU), 1..4),
        tilted in prop::collection::vec((0usize..4, -1e-5..1e-5f64, -1e-3..1e-3f64, any::<bool>()), 1..4),
        ox in -4.0..4.0f64, oy in -4.0..4.0f64, radius in 0.1..3.0f64,
    ) {
        let mut lines: Vec<Line> = base
            .iter()
            .map(|&(x, y, a)| Line { point: V2::new(x, y), direction: V2::new(a.cos(), a.sin()) })
            .collect();
        for &(j, tilt, shift, flip) in &tilted {
            let l = lines[j % lines.len()];
            let a = l.direction.y.atan2(l.direction.x) + tilt + if flip { PI } else { 0.0 };
            let normal = V2::new(-l.direction.y, l.direction.x);
            lines.push(Line { point: l.point + shift * normal, direction: V2::new(a.cos(), a.sin()) });
        }
        let mut v = V2::zeros();
        let n = lp2::solve(&lines, radius, V2::new(ox, oy), false, &mut v);
        prop_assert!(v.norm() <= radius + 1e-9);
        if n == lines.len() {
            for l in &lines {
                prop_assert!(l.violation(v) <= 1e-9, "violated by {:e}", l.violation(v));
            }
        }
    }

    #[test]
    fn lp3_nearly_parallel_planes_hold_when_feasible(
        base in prop::collection::vec((-2.0..2.0f64, -2.0..2.0f64, -2.0..2.0f64, 0.0..TAU, -1.0..1.0f64), 1..4),
        tilted in prop::collection::vec((0usize..4, -3e-3..3e-3f64, 0.0..TAU, -1e-3..1e-3f64, any::<bool>()), 1..4),
        opt in (-3.0..3.0f64, -3.0..3.0f64, -3.0..3.0f64), radius in 0.1..3.0f64,
    ) {
        let mut planes: Vec<Plane> = base
            .iter()
            .map(|&(x, y, z, az, cz)| {
                let s = (1.0 - cz * cz).sqrt();
                Plane { point: V3::new(x, y, z), normal: V3::new(s * az.cos(), s * az.sin(), cz) }
            })
            .collect();
        for &(j, tilt, axis, shift, flip) in &tilted {
            let p = planes[j % planes.len()];
            // Tilt the normal by `tilt` rad towards a direction orthogonal to it.
            let helper = if p.normal.x.abs() < 0.9 { V3::x() } else { V3::y() };
            let u = p.normal.cross(&helper).normalize();
            let w = p.normal.cross(&u);
            let towards = axis.cos() * u + axis.sin() * w;
            let n = (p.normal * tilt.cos() + towards * tilt.sin()).normalize();
            let n = if flip { -n } else { n };
            planes.push(Plane { point: p.point + shift * p.normal, normal: n });
        }
        let mut v = V3::zeros();
        let n = lp3::solve(&planes, radius, V3::new(opt.0, opt.1, opt.2), false, &mut v);
        prop_assert!(v.norm() <= radius + 1e-9);
        if n == planes.len() {
            for p in &planes {
                prop_assert!(p.violation(v) <= 1e-9, "violated by {:e}", p.violation(v));
            }
        }
    }
}
