//! One neighbour's interval construction: `[τ]`, `[r_m]`, `[r_res]`, the
//! threat test, the correction `[r_vsi]` and the region (eqs. 6.10–6.17).

use super::geom::{heading, left_of};
use super::options::{Disjoint, IaParams, Region, Share, Side};
use crate::agent::{BoxAgent, BoxNeighbor, Vector};
use iavoid_interval::directed::{div_up, mul_up, sub_down};
use iavoid_interval::{contains, dot, from_point, norm, norm_pair, normalize, IVec, Interval};

/// What the construction yields for one neighbour.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Work<const D: usize> {
    /// `[τ]`, unclipped.
    pub tau: Interval,
    /// `[r_m]`, from i to j at closest approach.
    pub miss: IVec<D>,
    /// `[r_res]` (before the clip at 0).
    pub resolution: Interval,
    /// `[r_vsi]` (the empty box for non-threats).
    pub correction: IVec<D>,
    /// The box intersected for this neighbour (the empty box for non-threats).
    pub region: IVec<D>,
    /// The region's offset from the uncorrected course in the region's space
    /// (what [`super::Disjoint::Add`] adds): `[r_vsi]/[τ_c]` for the velocity
    /// and heading regions, `[r_vsi]` for position; zero for held threats,
    /// the empty box for non-threats and unless [`super::Disjoint::Add`]
    /// (the only reader).
    pub shift: IVec<D>,
    /// Judged a threat.
    pub threat: bool,
    /// A threat only through the hold-course rule (zero correction).
    pub held: bool,
    /// `inf‖[p]‖`, the proximity key.
    pub proximity: f64,
}

/// The empty box.
pub(crate) fn empty_box<const D: usize>() -> IVec<D> {
    IVec::<D>::repeat(Interval::EMPTY)
}

/// `[lo, hi]`, or the empty interval when `lo > hi`.
pub(crate) fn between(lo: f64, hi: f64) -> Interval {
    Interval::new(lo, hi).unwrap_or(Interval::EMPTY)
}

/// True when the box contains the zero vector.
pub(crate) fn has_zero<const D: usize>(b: &IVec<D>) -> bool {
    contains(b, &Vector::<D>::zeros())
}

fn scale<const D: usize>(s: Interval, b: &IVec<D>) -> IVec<D> {
    IVec::<D>::from_fn(|k, _| s * b[k])
}

/// `up × a` for a box (see [`left_of`]); `x̂ × a` when the box may be vertical.
fn left_box<const D: usize>(a: &IVec<D>) -> IVec<D> {
    let mut l = IVec::<D>::repeat(Interval::ZERO);
    l[0] = -a[1];
    l[1] = a[0];
    if D >= 3 && l[0].contains(0.0) && l[1].contains(0.0) {
        l[0] = Interval::ZERO;
        l[1] = -a[2];
        l[2] = a[1];
    }
    l
}

/// The enclosure of eq. 6.16's share of agent i.
fn share_box<const D: usize>(
    agent: &BoxAgent<D>,
    v: &IVec<D>,
    share: Share,
    ctx: &Context,
) -> Interval {
    match share {
        Share::Half => Interval::point(0.5),
        Share::Full => Interval::ONE,
        Share::Span => {
            let s = share_box(agent, v, Share::Thesis, ctx);
            between(s.inf(), 1.0)
        }
        Share::Thesis => {
            // f(a, b) = b/(a + b) rises with b = ‖v_j‖ and falls with a = ‖v_i‖,
            // so its range over the boxes is [f(a₂, b₁), f(a₁, b₂)]; 0/0 (both
            // stopped) is given its limit range [0, 1]. Only these two bounds
            // are needed, so they are computed in floating point and pushed
            // outward by a relative margin above the few roundings' error.
            let ni = ctx.speed_box;
            let vj = IVec::<D>::from_fn(|k, _| agent.velocity[k] + v[k]);
            let (nj_lo, nj_hi) = norm_bounds(&vj);
            let lo = if ni.sup() + nj_lo > 0.0 {
                below(nj_lo / (ni.sup() + nj_lo))
            } else {
                0.0
            };
            let hi = if ni.inf() + nj_hi > 0.0 {
                above(nj_hi / (ni.inf() + nj_hi))
            } else {
                1.0
            };
            // NaN (∞/∞) gives the whole range.
            let lo = if lo.is_nan() { 0.0 } else { lo };
            let hi = if hi.is_nan() { 1.0 } else { hi };
            between(lo.max(0.0), hi.min(1.0))
        }
    }
}

/// Relative margin of [`below`] / [`above`]: 16 ε, well above the error of
/// the at most D + 3 correctly rounded operations they follow (each ≤ ε/2
/// relative, all on non-negative operands, so errors do not cancel).
const MARGIN: f64 = 16.0 * f64::EPSILON;

/// Below this the relative error bound fails (subnormal results carry an
/// absolute error), so [`below`] gives 0 and [`above`] `2 · TINY_RESULT`.
const TINY_RESULT: f64 = 1e-290;

/// A lower bound of the exact non-negative value `x` approximates.
fn below(x: f64) -> f64 {
    if x < TINY_RESULT {
        0.0
    } else {
        x * (1.0 - MARGIN)
    }
}

/// An upper bound of the exact non-negative value `x` approximates.
fn above(x: f64) -> f64 {
    if x < TINY_RESULT {
        2.0 * TINY_RESULT
    } else {
        x * (1.0 + MARGIN)
    }
}

/// `(inf, sup)` of `‖b‖` over the box: `√Σ mig²` and `√Σ mag²` (each
/// component's smallest and largest magnitude), pushed outward. Where the
/// squares could under- or overflow, the cruder `max mig ≤ ‖b‖ ≤ √D·max mag`
/// (below 1e-140, the upper bound `D·2e-140`).
fn norm_bounds<const D: usize>(b: &IVec<D>) -> (f64, f64) {
    let (mut top_mig, mut top_mag) = (0.0f64, 0.0f64);
    for k in 0..D {
        let (a, z) = (b[k].inf(), b[k].sup());
        top_mig = top_mig.max(if a > 0.0 {
            a
        } else if z < 0.0 {
            -z
        } else {
            0.0
        });
        top_mag = top_mag.max(a.abs().max(z.abs()));
    }
    if top_mag < 1e-140 {
        return (top_mig, 2e-140 * (D as f64));
    }
    if top_mag > 1e140 {
        return (top_mig, above(top_mag * (D as f64).sqrt()));
    }
    let (mut lo, mut hi) = (0.0, 0.0);
    for k in 0..D {
        let (a, z) = (b[k].inf(), b[k].sup());
        let mig = if a > 0.0 {
            a
        } else if z < 0.0 {
            -z
        } else {
            0.0
        };
        let mag = a.abs().max(z.abs());
        lo += mig * mig;
        hi += mag * mag;
    }
    // A sum of squares whose terms may have underflowed (a tiny mig beside a
    // large mag; (2e-162)² rounds up to the smallest subnormal) has no
    // relative error bound below TINY_RESULT: the largest mig, exact, is
    // then the lower bound.
    let lo = if lo < TINY_RESULT {
        top_mig
    } else {
        below(lo.sqrt())
    };
    (lo, above(hi.sqrt()))
}

/// The unit correction direction box `[d̂]`: away from the closest-approach
/// point, unless the side of passing is ambiguous (`[r_m]` may vanish).
///
/// - 2D (eq. 6.10): `r_m = s·rot_cw(v̂)` with `s = det(p, v)/‖v‖`, so away is
///   `sign(s)·rot_ccw(v̂) = sign(s)·(up × v̂)`; ambiguous when `[s] ∋ 0`.
/// - 3D: `normalize(−v × (p × v))` (`= normalize(−r_m)`, eq. 7.2 times
///   `‖v‖² > 0`, without the enclosure of `[v̂]`); ambiguous when that box
///   contains 0.
///
/// Ambiguous: `±normalize(up × [v])` (2D: `up × [v̂]`, already unit) by
/// the side rule (`+` = right of the line of approach, so both agents of a
/// head-on pair turn right; `Estimate` takes the side of `mid([r_m])`, in 2D
/// the sign of `mid([s])`); when `[v]` may vanish, straight away from `j`
/// (`normalize(−[p])`); when `[p]` may vanish too, the side rule applied to
/// the agent's own heading. [`Side::Altitude`] in 3D takes `∓ẑ` by the sign
/// of `[p_z]` first (the side rule then only when `[p_z]` contains 0).
fn direction<const D: usize>(
    agent: &BoxAgent<D>,
    p: &IVec<D>,
    v: &IVec<D>,
    geo: &Geometry<D>,
    side: Side,
) -> IVec<D> {
    let neg = |b: &IVec<D>| b.map(|x| -x);
    let estimate_right = match geo.signed_miss {
        // 2D: r_m = s·rot_cw(v̂).
        Some(s) if !geo.v_may_vanish => {
            if !s.contains(0.0) {
                let lateral = left_box(&geo.v_hat);
                return if s.inf() > 0.0 {
                    lateral
                } else {
                    neg(&lateral)
                };
            }
            s.mid() >= 0.0
        }
        _ => {
            if !has_zero(&geo.away) {
                return normalize(&geo.away);
            }
            false
        }
    };
    if let (Side::Altitude, true) = (side, D == 3) {
        // The vertical by the sign of [p_z]: the agent below descends.
        let up = p[2].inf() > 0.0;
        if up || p[2].sup() < 0.0 {
            let mut e = Vector::<D>::zeros();
            e[2] = if up { -1.0 } else { 1.0 };
            return from_point(&e);
        }
    }
    let lateral = if !geo.v_may_vanish {
        if D == 2 {
            // In 2D up × v̂ is already a box of unit vectors.
            left_box(&geo.v_hat)
        } else {
            // The exact set {up × v} normalised: as tight as, or tighter
            // than, normalising up × [v̂].
            normalize(&left_box(v))
        }
    } else if !has_zero(p) {
        return normalize(&neg(p));
    } else {
        let h = heading(&iavoid_interval::mid(&agent.velocity), &agent.pref_velocity);
        let l = left_of(&(-h));
        from_point(&(l / l.norm()))
    };
    let right = match side {
        Side::Right | Side::Selection | Side::Altitude => true,
        Side::Left => false,
        Side::Estimate => match geo.signed_miss {
            Some(_) if !geo.v_may_vanish => estimate_right,
            _ => iavoid_interval::mid(&geo.away).dot(&iavoid_interval::mid(&lateral)) >= 0.0,
        },
    };
    if right {
        lateral
    } else {
        neg(&lateral)
    }
}

/// The cheap part of the closest-approach analysis (no normalisation): all
/// the threat test needs.
struct Test {
    tau: Interval,
    /// `inf‖[p]‖`.
    proximity: f64,
    /// 2D: `det([p], [v])/‖[v]‖`, the signed miss distance.
    signed_miss: Option<Interval>,
    /// `[v]·[v]`.
    vv: Interval,
    /// 3D: `[p] × [v]` (zeros otherwise, and when `[v] ≡ 0`).
    cross: [Interval; 3],
    resolution: Interval,
    threat: bool,
}

/// `‖r_m‖ = |det(p, v)|/‖v‖` (2D) or `‖p × v‖/‖v‖` (3D), as an interval,
/// the signed 2D value and the 3D cross product; `None` for other dimensions.
type Perpendicular = (Interval, Option<Interval>, [Interval; 3]);

fn perpendicular<const D: usize>(
    p: &IVec<D>,
    v: &IVec<D>,
    v_norm: Interval,
) -> Option<Perpendicular> {
    match D {
        2 => {
            let s = (p[0] * v[1] - p[1] * v[0]) / v_norm;
            Some((s.abs(), Some(s), [Interval::ZERO; 3]))
        }
        3 => {
            let c = [
                p[1] * v[2] - p[2] * v[1],
                p[2] * v[0] - p[0] * v[2],
                p[0] * v[1] - p[1] * v[0],
            ];
            let n = (c[0].sqr() + c[1].sqr() + c[2].sqr()).sqrt();
            Some((n / v_norm, None, c))
        }
        _ => None,
    }
}

/// `Σ a_k b_k` (as [`iavoid_interval::dot`] without the leading `0 +`: the same interval).
fn dot_<const D: usize>(a: &IVec<D>, b: &IVec<D>) -> Interval {
    (1..D).fold(a[0] * b[0], |acc, k| acc + a[k] * b[k])
}

/// `Σ v_k²` (as [`iavoid_interval::norm_sqr`] without the leading `0 +`).
fn norm_sqr_<const D: usize>(v: &IVec<D>) -> Interval {
    (1..D).fold(v[0].sqr(), |acc, k| acc + v[k].sqr())
}

/// The horizon-free part of the closest-approach analysis of `[p]`, `[v]`
/// (`[τ]`, the norms, the perpendicular distance): formed once per
/// neighbour and judged at every horizon the decision asks about, each
/// piece only when a judgement first needs it.
struct Approach<'a, const D: usize> {
    p: &'a IVec<D>,
    v: &'a IVec<D>,
    pair: Norms,
    /// `[v]·[v]`.
    vv: Interval,
    /// `[p]·[v]`.
    pv: Interval,
    tau: Interval,
    v_is_zero: bool,
    /// `(‖[p]‖, ‖[v]‖)`, once formed.
    lengths: Option<(Interval, Interval)>,
    /// `(‖[r_m]‖, signed 2D miss, 3D cross product)`, once formed.
    miss: Option<Perpendicular>,
}

impl<'a, const D: usize> Approach<'a, D> {
    fn new(p: &'a IVec<D>, v: &'a IVec<D>, pair: Norms) -> Approach<'a, D> {
        let vv = pair.map_or_else(|| norm_sqr_(v), |n| n[2]);
        let v_is_zero = vv.sup() == 0.0;
        // eq. 6.11. With v ≡ 0 the separation is constant: every time is a
        // closest approach.
        let pv = dot_(p, v);
        let tau = if v_is_zero {
            Interval::ENTIRE
        } else {
            -(pv / vv)
        };
        Approach {
            p,
            v,
            pair,
            vv,
            pv,
            tau,
            v_is_zero,
            lengths: None,
            miss: None,
        }
    }

    fn lengths(&mut self) -> (Interval, Interval) {
        let (p, vv, pair) = (self.p, self.vv, self.pair);
        *self.lengths.get_or_insert_with(|| {
            pair.map_or_else(|| (norm_sqr_(p).sqrt(), vv.sqrt()), |n| (n[1], n[3]))
        })
    }

    fn miss(&mut self) -> Perpendicular {
        if let Some(m) = self.miss {
            return m;
        }
        let (p_norm, v_norm) = self.lengths();
        let (p, v) = (self.p, self.v);
        let m = if self.v_is_zero {
            (p_norm, None, [Interval::ZERO; 3])
        } else {
            perpendicular(p, v, v_norm).unwrap_or_else(|| {
                let v_hat = normalize(v);
                let pv = dot(p, &v_hat);
                let m = IVec::<D>::from_fn(|k, _| p[k] - v_hat[k] * pv);
                (norm(&m), None, [Interval::ZERO; 3])
            })
        };
        *self.miss.insert(m)
    }

    /// The threat test at `horizon`. With `full` false it stops as soon as
    /// the answer is known to be "no threat" (the remaining fields are then
    /// `EMPTY` / `None` and never read): first when `[τ]` misses
    /// `[0, horizon]`, then when the reach bound `‖[p]‖ − ‖[v]‖·horizon`
    /// alone keeps the miss beyond `r_safe` (before the perpendicular
    /// distance is formed). `closing` adds the closing-speed bound
    /// ([`IaParams::closing_bound`]).
    fn test(&mut self, r_safe: Interval, horizon: f64, closing: bool, full: bool) -> Test {
        let (tau, vv, pv) = (self.tau, self.vv, self.pv);
        let in_window = tau.sup() >= 0.0 && tau.inf() <= horizon;
        let no_threat = |tau| Test {
            tau,
            proximity: f64::INFINITY,
            signed_miss: None,
            vv,
            cross: [Interval::ZERO; 3],
            resolution: Interval::EMPTY,
            threat: false,
        };
        if !in_window && !full {
            return no_threat(tau);
        }
        let (p_norm, v_norm) = self.lengths();
        // Over the velocities whose closest approach lies in [0, horizon],
        // ‖r_m‖ = ‖p + vτ‖ ≥ ‖p‖ − ‖v‖·horizon, which bounds the miss of a
        // box whose [v] contains 0 (pitfall 1). Only lower bounds are
        // needed, so both reach bounds are directed scalar operations (the
        // same bounds as the interval expressions, without the unused upper
        // ones).
        let mut reach = sub_down(p_norm.inf(), mul_up(v_norm.sup(), horizon));
        // The closing-speed bound: for t ∈ [0, horizon],
        // ‖p + vt‖ ≥ ⟨p̂, p + vt⟩ = ‖p‖ + t⟨p, v⟩/‖p‖ ≥ ‖p‖ − horizon·c with
        // c = max(0, −inf[p·v]) / inf‖[p]‖ ≥ the closing speed. Unlike the
        // bound above it ignores the velocity across the line of sight, so
        // it rules out a receding neighbour whose [v] contains 0.
        if closing && p_norm.inf() > 0.0 && pv.inf() > f64::NEG_INFINITY {
            let d = p_norm.inf();
            let c = div_up((-pv.inf()).max(0.0), d);
            reach = reach.max(sub_down(d, mul_up(c, horizon)));
        }
        if !full && reach >= r_safe.sup() {
            return no_threat(tau);
        }
        let (miss_norm, signed_miss, cross) = self.miss();
        // ‖r_m‖ ≤ ‖p‖, and the reach bounds above.
        let distance = between(
            miss_norm.inf().max(reach),
            miss_norm.sup().min(p_norm.sup()),
        );
        let resolution = r_safe - distance;
        let threat = in_window && !distance.is_empty() && resolution.sup() > 0.0;
        Test {
            tau,
            proximity: p_norm.inf(),
            signed_miss,
            vv,
            cross,
            resolution,
            threat,
        }
    }
}

/// True when no state in the boxes can make `[p]` a certain threat
/// (`inf[r_res] > 0`) whatever `[v]` is: every width of `[p]` is at least
/// `2·inf[r_safe]`. The box's extent across any line of approach is at
/// least its smallest width (`Σ w_k·|n_k| ≥ min w_k` for a unit `n`), so
/// some position in it misses by at least half that, and `sup‖[r_m]‖`,
/// `sup‖[p]‖` enclose those misses: `inf[r_res] ≤ inf[r_safe] − min w/2 ≤ 0`.
fn never_certain<const D: usize>(p: &IVec<D>, r_safe: Interval) -> bool {
    let floor = 2.0 * r_safe.inf();
    (0..D).all(|k| sub_down(p[k].sup(), p[k].inf()) >= floor)
}

/// The direction part: `[r_m]` and what [`direction`] reads.
struct Geometry<const D: usize> {
    /// 2D (and D > 3): `[v̂]`; unused (zeros) in 3D.
    v_hat: IVec<D>,
    v_may_vanish: bool,
    /// `[r_m]` (the empty box when `need_miss` is false and the decision
    /// does not read it).
    miss: IVec<D>,
    /// A box of positive multiples of `−r_m` (3D: `−v × (p × v)`; else
    /// `−[r_m]`): its normalisation is the away direction.
    away: IVec<D>,
    signed_miss: Option<Interval>,
}

/// `[r_m]`, from the quantities the threat test already formed:
/// - 2D, eq. 6.10: `r_m = det(p, v̂)·r̂_m`, `r̂_m = rot_cw(v̂)` (eq. 6.9);
/// - 3D, eq. 7.2: `r_m = v̂ × (p × v̂) = v × (p × v) / ‖v‖²` (one cross
///   product with the test's `p × v`, no `[v̂]`);
/// - `[v] ≡ 0`: `[p]` (the separation never changes).
///
/// `need_miss` asks for `[r_m]` even where the decision does not read it.
fn geometry<const D: usize>(p: &IVec<D>, v: &IVec<D>, t: &Test, need_miss: bool) -> Geometry<D> {
    let v_may_vanish = has_zero(v);
    let neg = |b: &IVec<D>| b.map(|x| -x);
    let v_is_zero = t.tau.is_entire() && t.vv.sup() == 0.0;
    if D == 3 {
        let (miss, away) = if v_is_zero {
            (*p, neg(p))
        } else {
            let c = &t.cross;
            let w = [
                v[1] * c[2] - v[2] * c[1],
                v[2] * c[0] - v[0] * c[2],
                v[0] * c[1] - v[1] * c[0],
            ];
            let away = IVec::<D>::from_fn(|k, _| -w[k]);
            let miss = if need_miss {
                IVec::<D>::from_fn(|k, _| w[k] / t.vv)
            } else {
                empty_box()
            };
            (miss, away)
        };
        return Geometry {
            v_hat: IVec::<D>::repeat(Interval::ZERO),
            v_may_vanish,
            miss,
            away,
            signed_miss: None,
        };
    }
    if D == 2 && !need_miss && v_may_vanish && t.signed_miss.is_some() && !has_zero(p) {
        // [v] ∋ 0, not ≡ 0: each component of [r_m] = [s]·rot_cw([v̂])
        // contains 0 (where [v_k] ≢ 0 the other component of [v̂] contains
        // 0, the exact range's value at a nonzero point with v_other = 0;
        // where [v_k] ≡ 0, det(p, v) ∋ 0 and so [s] ∋ 0), so the side is
        // ambiguous and `direction` steps straight away from [p] (∌ 0):
        // it reads neither [v̂] nor [r_m]. The zero box stands in for
        // `away` (it contains 0 as −[r_m] does).
        return Geometry {
            v_hat: IVec::<D>::repeat(Interval::ZERO),
            v_may_vanish,
            miss: empty_box(),
            away: IVec::<D>::repeat(Interval::ZERO),
            signed_miss: t.signed_miss,
        };
    }
    let v_hat = normalize(v);
    let miss = match (t.signed_miss, D) {
        // 2D, side known from [s]: the decision never reads [r_m].
        (Some(_), 2) if !need_miss && !v_may_vanish => empty_box(),
        (Some(s), 2) => {
            let mut m = IVec::<D>::repeat(Interval::ZERO);
            m[0] = s * v_hat[1];
            m[1] = -(s * v_hat[0]);
            m
        }
        _ if v_is_zero => *p,
        // r_m = p − (p·v̂)v̂.
        _ => {
            let pv = dot(p, &v_hat);
            IVec::<D>::from_fn(|k, _| p[k] - v_hat[k] * pv)
        }
    };
    Geometry {
        v_hat,
        v_may_vanish,
        away: neg(&miss),
        miss,
        signed_miss: t.signed_miss,
    }
}

/// `[‖p‖², ‖p‖, ‖v‖², ‖v‖]` for [`test`]: in 2D and 3D [`norm_pair`] (one
/// four-lane computation), `None` otherwise (`test` then forms `‖[v]‖²`
/// itself and `‖[p]‖` only past the window test).
pub(crate) type Norms = Option<[Interval; 4]>;

/// [`Norms`] of `[p]`, `[v]`.
pub(crate) fn norms<const D: usize>(p: &IVec<D>, v: &IVec<D>) -> Norms {
    (D == 2 || D == 3).then(|| norm_pair(p, v))
}

/// Per-call quantities shared by every neighbour.
pub(crate) struct Context {
    /// `‖[v_i]‖`.
    pub speed_box: Interval,
    /// `‖v_pref‖`.
    pub pref_speed: f64,
}

impl Context {
    pub(crate) fn new<const D: usize>(agent: &BoxAgent<D>) -> Context {
        Context {
            speed_box: norm(&agent.velocity),
            pref_speed: agent.pref_velocity.norm(),
        }
    }
}

/// The interval construction for neighbour `nb` of `agent`. `side` is the
/// resolved side rule; `record` computes `[r_m]` for non-threats too (for
/// the explanation; the decision never reads it). `pair` is
/// [`norms`]`(rel_position, rel_velocity)`.
pub(crate) fn neighbor_work<const D: usize>(
    agent: &BoxAgent<D>,
    nb: &BoxNeighbor<D>,
    pair: Norms,
    params: &IaParams,
    side: Side,
    ctx: &Context,
    record: bool,
) -> Work<D> {
    let p = &nb.rel_position;
    let v = &nb.rel_velocity;
    let horizon = params.tau_max;
    let r_safe = agent.radius + params.safety_factor * nb.radius;
    let closing = params.closing_bound;
    let mut approach = Approach::new(p, v, pair);
    let uncertain = never_certain(p, r_safe);
    // Only a certain threat holds course unless `hold_possible`.
    let can_hold = params.hold && (params.hold_possible || !uncertain);
    // A possible threat (its box also holds safe misses) only counts within
    // the shorter horizon `tau_possible`. A box that is never a certain
    // threat goes straight to that horizon: a threat there is one at
    // `tau_max` too (the test is monotone in the horizon), so the outcome
    // is the two tests', unless the hold rule needs to know which horizon
    // applied (the explanation still shows both tests).
    let (t, horizon) = match params.tau_possible {
        Some(h) if h < horizon && uncertain && !can_hold && !record => {
            (approach.test(r_safe, h, closing, false), h)
        }
        Some(h) if h < horizon => {
            let t = approach.test(r_safe, horizon, closing, record);
            if t.threat && t.resolution.inf() <= 0.0 {
                (approach.test(r_safe, h, closing, record), h)
            } else {
                (t, horizon)
            }
        }
        _ => (approach.test(r_safe, horizon, closing, record), horizon),
    };
    // Hold course when turning back to the preferred velocity would bring the
    // conflict back, assuming the neighbour (running the same rule) turns back
    // by as much: relative velocity [v] + 2([v_i] − v_pref).
    let moving = || params.hold_at_rest || ctx.speed_box.inf() > 0.0;
    let held =
        !t.threat && can_hold && t.tau.sup() >= 0.0 && t.tau.inf() <= horizon && moving() && {
            let vp = IVec::<D>::from_fn(|k, _| {
                v[k] + (agent.velocity[k] - agent.pref_velocity[k]) * 2.0
            });
            let back = Approach::new(p, &vp, norms(p, &vp)).test(r_safe, horizon, closing, false);
            back.threat && (params.hold_possible || back.resolution.inf() > 0.0)
        };
    let threat = t.threat || held;
    let mut work = Work {
        tau: t.tau,
        miss: empty_box(),
        resolution: t.resolution,
        correction: empty_box(),
        region: empty_box(),
        shift: empty_box(),
        threat,
        held,
        proximity: t.proximity,
    };
    if !threat {
        if record {
            work.miss = geometry(p, v, &t, true).miss;
        }
        return work;
    }
    // [r_vsi] = amount·[d̂] (eq. 6.16); `None` for a held threat (zero).
    let lateral = if held {
        if record {
            work.miss = geometry(p, v, &t, true).miss;
        }
        None
    } else {
        let geo = geometry(p, v, &t, record);
        // Only the explanation reads [r_m].
        if record {
            work.miss = geo.miss;
        }
        let dir = direction(agent, p, v, &geo, side);
        let res = if params.clip_resolution {
            between(t.resolution.inf().max(0.0), t.resolution.sup())
        } else {
            t.resolution
        };
        Some((share_box(agent, v, params.share, ctx) * res, dir))
    };
    let correction = match &lateral {
        None => IVec::<D>::repeat(Interval::ZERO),
        Some(_) if !record && params.region == Region::Velocity => empty_box(),
        Some((amount, dir)) => scale(*amount, dir),
    };
    let tau = t.tau;
    let (floor, top) = params.tau_clip();
    let top = top.min(horizon).max(floor);
    let tau_c = between(tau.inf().clamp(floor, top), tau.sup().clamp(floor, top));
    let vi = &agent.velocity;
    // eq. 6.17: [U_j] = [v_i][τ] + [r_vsi].
    let displacement = || IVec::<D>::from_fn(|k, _| vi[k] * tau_c + correction[k]);
    // The region's offset in the velocity space, `[r_vsi]/[τ_c]` =
    // `[d̂]·(amount/[τ_c])`: one division instead of D.
    let step = match (&lateral, params.region) {
        (Some((amount, dir)), Region::Heading | Region::Velocity) => {
            Some(scale(*amount / tau_c, dir))
        }
        _ => None,
    };
    // Only Disjoint::Add reads the shift.
    if params.disjoint == Disjoint::Add {
        work.shift = match (&lateral, step) {
            (None, _) => IVec::<D>::repeat(Interval::ZERO),
            (Some(_), Some(step)) => step,
            (Some((amount, dir)), None) => scale(*amount, dir),
        };
    }
    work.correction = correction;
    work.region = match params.region {
        Region::Position => displacement(),
        Region::Heading => normalize(&displacement()).map(|x| x * ctx.pref_speed),
        // [v_i] + [r_vsi]/[τ] = [v_i] + [d̂]·(amount/[τ]): each variable
        // once either way, so the same range.
        Region::Velocity => match step {
            None => *vi,
            Some(step) => vi + step,
        },
    };
    work
}

#[cfg(test)]
mod tests {
    use super::*;

    fn i(a: f64, b: f64) -> Interval {
        Interval::new(a, b).unwrap()
    }

    /// The float bounds of ‖b‖ enclose the rigorous interval norm (tight up
    /// to outward rounding) in the normal range, and the exact range where
    /// squares under- or overflow.
    #[test]
    fn norm_bounds_enclose_the_norm() {
        let boxes = [
            IVec::<3>::new(i(-1.0, 2.0), i(0.5, 3.0), i(-4.0, -0.25)),
            IVec::<3>::new(i(0.1, 0.3), i(0.7, f64::INFINITY), i(-2.0, -1.0)),
            IVec::<3>::new(i(3.0, 3.0), i(4.0, 4.0), i(0.0, 0.0)),
        ];
        for b in boxes {
            let (lo, hi) = norm_bounds(&b);
            let exact = norm(&b);
            assert!(
                lo <= exact.inf() && exact.sup() <= hi,
                "{b:?}: [{lo}, {hi}] vs {exact:?}"
            );
            if hi.is_finite() {
                assert!(
                    exact.inf() - lo <= 1e-12 * exact.inf(),
                    "{b:?}: {lo} vs {exact:?}"
                );
                assert!(hi - exact.sup() <= 1e-12 * exact.sup());
            }
        }
        // Exact ranges: [1e-200, ≈1e-180] and [1e200, ≈3e200·(1 + 1e-20)].
        let tiny = IVec::<3>::new(i(1e-200, 3e-200), i(0.0, 1e-190), i(-1e-180, 0.0));
        let (lo, hi) = norm_bounds(&tiny);
        assert!(lo <= 1e-200 && hi >= 1.000_001e-180, "[{lo}, {hi}]");
        let huge = IVec::<3>::new(i(1e200, 3e200), i(-1e190, 1.0), i(0.0, 1e180));
        let (lo, hi) = norm_bounds(&huge);
        assert!(lo <= 1e200 && hi >= 3.000_001e200, "[{lo}, {hi}]");
        assert_eq!(norm_bounds(&IVec::<2>::repeat(Interval::ZERO)).0, 0.0);
        // A tiny mig beside a large mag: (2e-162)² rounds up to the smallest
        // subnormal, whose root (2.2e-162) exceeded the exact minimum 2e-162.
        let mixed = IVec::<2>::new(i(2e-162, 1.0), i(0.0, 0.0));
        let (lo, hi) = norm_bounds(&mixed);
        assert!(lo <= 2e-162 && hi >= 1.0, "[{lo}, {hi}]");
        assert!(lo >= 1e-162, "{lo}");
    }

    /// Seeded xorshift boxes for the 2D geometry tests: bounds from a mix
    /// of zeros, small and large magnitudes, so components are often
    /// `[0, 0]`, straddle 0 or touch it.
    fn boxes_2d(state: &mut u64) -> IVec<2> {
        let mut next = || {
            *state ^= *state << 13;
            *state ^= *state >> 7;
            *state ^= *state << 17;
            *state
        };
        let mut bound = || {
            let r = next();
            let m = match r % 8 {
                0 => 0.0,
                1 => 1e-200,
                2 => 1e200,
                _ => (r >> 11) as f64 / (1u64 << 53) as f64 * 4.0,
            };
            if r & (1 << 60) == 0 {
                m
            } else {
                -m
            }
        };
        IVec::<2>::from_fn(|_, _| {
            let (a, b) = (bound(), bound());
            i(a.min(b), a.max(b))
        })
    }

    /// The 2D shortcut of `geometry` (`[v] ∋ 0`, `[p] ∌ 0`, no `[r_m]`
    /// asked) gives the same direction as the full construction, whose
    /// `−[r_m]` always contains 0 there (the lemma the shortcut rests on).
    #[test]
    fn geometry_shortcut_when_v_may_vanish_is_the_full_direction_2d() {
        let agent = BoxAgent::<2> {
            velocity: IVec::<2>::new(i(1.0, 2.0), i(-0.5, 0.5)),
            pref_velocity: Vector::<2>::new(1.5, 0.0),
            radius: 0.5,
            max_speed: 4.0,
            heading: None,
        };
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        let mut seen = 0;
        for _ in 0..100_000 {
            let (p, mut v) = (boxes_2d(&mut state), boxes_2d(&mut state));
            // Mostly boxes around the zero vector.
            for k in 0..2 {
                if !v[k].contains(0.0) && !state.is_multiple_of(4) {
                    v[k] = v[k].hull(-v[k]);
                }
            }
            let t = Approach::new(&p, &v, norms(&p, &v)).test(i(0.5, 1.5), 10.0, true, true);
            let short = t.signed_miss.is_some() && has_zero(&v) && !has_zero(&p);
            if !short {
                continue;
            }
            seen += 1;
            let full = geometry(&p, &v, &t, true);
            let fast = geometry(&p, &v, &t, false);
            assert!(has_zero(&full.away), "{p:?} {v:?}: {:?}", full.away);
            for side in [Side::Estimate, Side::Right, Side::Left] {
                let a = direction(&agent, &p, &v, &full, side);
                let b = direction(&agent, &p, &v, &fast, side);
                let bits = |d: &IVec<2>| d.map(|x| (x.inf().to_bits(), x.sup().to_bits()));
                assert_eq!(bits(&a), bits(&b), "{p:?} {v:?} {side:?}");
            }
        }
        assert!(seen > 5_000, "{seen}");
    }

    /// `never_certain` is a sound claim: whenever it holds, the full test
    /// (every stage, any horizon) finds `inf[r_res] ≤ 0`, over seeded boxes
    /// of every kind; and it does hold for boxes a little wider than
    /// `2·inf[r_safe]` (hand case: 3 m boxes against `r_safe = [1.3, 1.7]`).
    #[test]
    fn never_certain_boxes_are_never_certain_threats() {
        let r_safe = i(1.3, 1.7);
        let wide = IVec::<2>::new(i(4.0, 7.0), i(-1.5, 1.5));
        assert!(never_certain(&wide, r_safe));
        assert!(!never_certain(
            &IVec::<2>::new(i(4.0, 7.0), i(-1.0, 1.0)),
            r_safe
        ));
        let mut state = 0x5DEE_CE66_D1CE_4E5Du64;
        let mut claimed = 0;
        for _ in 0..200_000 {
            let (p, v) = (boxes_2d(&mut state), boxes_2d(&mut state));
            let r = (state >> 12) as f64 / (1u64 << 52) as f64;
            let r_safe = i(r, r + 0.4);
            if !never_certain(&p, r_safe) {
                continue;
            }
            claimed += 1;
            for horizon in [0.1, 6.0, f64::INFINITY] {
                let t = Approach::new(&p, &v, norms(&p, &v)).test(r_safe, horizon, true, true);
                assert!(
                    t.resolution.is_empty() || t.resolution.inf() <= 0.0,
                    "{p:?} {v:?} {r_safe:?}: {:?}",
                    t.resolution
                );
            }
        }
        assert!(claimed > 10_000, "{claimed}");
        // 3D: a cube 3 m wide, every velocity box.
        let p = IVec::<3>::new(i(2.0, 5.0), i(-1.5, 1.5), i(-1.5, 1.5));
        assert!(never_certain(&p, r_safe));
        for v in [
            IVec::<3>::new(i(-2.0, -1.0), i(-0.1, 0.1), i(0.0, 0.0)),
            IVec::<3>::new(i(0.0, 0.0), i(0.0, 0.0), i(0.0, 0.0)),
            IVec::<3>::new(i(-1.0, 1.0), i(-1.0, 1.0), i(-1.0, 1.0)),
        ] {
            let t = Approach::new(&p, &v, norms(&p, &v)).test(r_safe, 6.0, true, true);
            assert!(t.resolution.inf() <= 0.0, "{v:?}: {:?}", t.resolution);
        }
    }

    /// Quotients in the subnormal range have no relative error bound.
    #[test]
    fn below_and_above_enclose_tiny_values() {
        for x in [0.0, 5e-324, 1e-310, 9e-291] {
            assert_eq!(below(x), 0.0);
            assert!(above(x) >= 1e-290);
        }
        assert!(below(1.0) < 1.0 && above(1.0) > 1.0);
    }
}
