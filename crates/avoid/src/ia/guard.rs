//! The interval cell guard: the last word on IA's command.
//!
//! IA's regions steer early but cannot promise a safe step when boxes are
//! wide and neighbours many. The guard can: per neighbour `j` it bounds how
//! far the agent may advance toward `j` this step, so that the two agents'
//! steps never close their gap below `R = r_i + sup[r_j] + guard_margin`,
//! whatever relative position in `[p]` is the true one (a buffered Voronoi
//! cell in interval form; see `docs/ia-options.md`).
//!
//! # The bound
//! Let `d = ‖p‖` and `p̂ = p/d` for the true `p ∈ [p]`. Agent `i` keeps its
//! step `x_i` (metres) within `x_i·u ≤ c_i` for every direction `u` a point
//! of `[p]` can have, with `c_i = λ_i·(inf‖[p]‖ − R)`; `j` does the same
//! with its own boxes. Then `‖p + x_j − x_i‖ ≥ (p + x_j − x_i)·p̂ ≥
//! d − (λ_i + λ_j)(d − R) ≥ R` whenever `λ_i + λ_j ≤ 1` and `d ≥ R`, and a
//! pair already closer than `R` does not close further. Steps are straight
//! lines and the constraint set is convex, so the bound holds during the
//! step too.
//!
//! The directions of `[p]` lie in the cone of half-angle `δ` about
//! `n̄ = mid([p])/‖mid([p])‖`, `δ` the largest corner angle (the box is
//! convex, so a corner attains it while `δ < 90°`; otherwise, or when `[p]`
//! may contain 0, every direction counts). Over that cone,
//! `max_u x·u = ‖x‖·cos(max(0, θ − δ))`, `θ` the angle of `x` from `n̄`.
//!
//! # The split (a convention every agent evaluates alike)
//! `λ_i = 1 − yield_share` when `j` is certainly west of `i`
//! (`sup [p_x] < 0`), else `yield_share` (≤ ½). Two agents never both take
//! the large share (that needs `p_x < 0` and `p_x > 0`), so `λ_i + λ_j ≤ 1`
//! holds without communication; the eastern agent of a close pair has right
//! of way, which breaks the symmetric stand-offs an even split deadlocks in.
//!
//! # Picking the step (a heuristic)
//! The proposal `u` is kept when its flown step satisfies every bound.
//! Otherwise candidates are scored by the speed the bounds allow along them
//! (at most `‖u‖`) times their alignment with `u`; when the proposal is
//! blocked (allowed speed below `blocked_fraction·‖u‖`) a bias
//! `escape_right` toward the right of `u` turns the crowd into a roundabout.
//! With a heading and a turn limit, only the fan of directions reachable
//! this step is flown; a better direction outside it is commanded at the
//! speed its fan edge allows, so the heading comes round, creeping at
//! [`CREEP`] when that edge allows nothing. With `blocked_move` a blocked
//! agent ranks every allowed step above a stop (its score's alignment term
//! shifted to be non-negative), so it backs off rather than wait in a jam.

use super::geom::unit;
use super::options::IaParams;
use super::threat::Norms;
use crate::agent::{BoxAgent, BoxNeighbor, Vector};
use iavoid_interval::{mid, Interval};

/// Speed (m/s) commanded to turn toward a direction outside the fan when
/// the fan allows no advance: the heading only turns while moving. Its
/// drift, at most `CREEP·dt` a step, is far below `guard_margin`.
pub const CREEP: f64 = 1e-6;

/// Cosines within this of the exact value: floating-point evaluation of the
/// cone test, pushed the safe way.
const COS_SLACK: f64 = 1e-12;

/// One neighbour's bound: `x·u ≤ advance` for every `u` within `delta` of `axis`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Cell<const D: usize> {
    axis: Vector<D>,
    /// `cos δ`, `sin δ`; `None` when every direction counts.
    cone: Option<(f64, f64)>,
    /// `c_i` (m), a lower bound of `λ_i·(‖p‖ − R)`.
    advance: f64,
}

/// How the agent can move this step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Motion<const D: usize> {
    /// The heading's `(yaw, pitch)` (pitch 0 in 2D), when the turn limit
    /// applies.
    pub heading: Option<(f64, f64)>,
    /// Largest heading change this step (rad; yaw and pitch separately in 3D).
    pub max_turn: f64,
}

impl<const D: usize> Motion<D> {
    pub(crate) fn new(agent: &BoxAgent<D>, params: &IaParams) -> Motion<D> {
        let max_turn = params.turn_rate * params.dt;
        let heading = agent
            .heading
            .filter(|_| max_turn < std::f64::consts::PI)
            .map(|h| angles(&h));
        Motion { heading, max_turn }
    }
}

/// The neighbour's cell bound; `None` when it cannot bind a step of at
/// most `speed` (the guard never commands more than its proposal's speed).
pub(crate) fn cell<const D: usize>(
    agent: &BoxAgent<D>,
    nb: &BoxNeighbor<D>,
    norms: Norms,
    speed: f64,
    params: &IaParams,
) -> Option<Cell<D>> {
    let p = &nb.rel_position;
    let d_min = norms
        .map_or_else(|| iavoid_interval::norm(p), |n| n[1])
        .inf();
    let reach = (Interval::point(agent.radius) + nb.radius + params.guard_margin).sup();
    let west = p[0].sup() < 0.0;
    let share = if west {
        1.0 - params.yield_share
    } else {
        params.yield_share
    };
    let gap = Interval::point(d_min) - Interval::point(reach);
    let advance = (gap * Interval::point(share)).inf();
    // No step this agent may take can reach the bound: `Cell::speed` is at
    // least `advance / (dt·(1 + 2·COS_SLACK))` in every direction.
    if advance >= speed.min(agent.max_speed) * params.dt * (1.0 + 1e-9) {
        return None;
    }
    let advance = if advance.is_nan() { 0.0 } else { advance };
    let centre = unit(&mid(p));
    let mut axis = Vector::<D>::zeros();
    axis[0] = 1.0;
    let axis = centre.unwrap_or(axis);
    let mut cos_min = if centre.is_some() { 1.0f64 } else { -1.0 };
    if d_min > 0.0 && centre.is_some() {
        for corner in 0..1usize << D {
            let c = Vector::<D>::from_fn(|k, _| {
                if corner >> k & 1 == 0 {
                    p[k].inf()
                } else {
                    p[k].sup()
                }
            });
            let n = c.norm();
            cos_min = if n > 0.0 && n.is_finite() {
                cos_min.min(c.dot(&axis) / n - COS_SLACK)
            } else {
                -1.0
            };
        }
    }
    let cone = (d_min > 0.0 && cos_min > 0.0).then(|| {
        (
            cos_min,
            (1.0 - cos_min * cos_min).max(0.0).sqrt() + COS_SLACK,
        )
    });
    Some(Cell {
        axis,
        cone,
        advance,
    })
}

impl<const D: usize> Cell<D> {
    /// The largest speed along the unit direction `h` this bound allows.
    fn speed(&self, h: &Vector<D>, dt: f64) -> f64 {
        let reach = match self.cone {
            None => 1.0,
            Some((cos_d, sin_d)) => {
                let cos_t = h.dot(&self.axis).clamp(-1.0, 1.0);
                if cos_t >= cos_d {
                    1.0
                } else {
                    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
                    cos_t * cos_d + sin_t * sin_d + COS_SLACK
                }
            }
        };
        if reach <= 0.0 {
            f64::INFINITY
        } else if self.advance <= 0.0 {
            0.0
        } else {
            self.advance / (dt * reach)
        }
    }
}

pub(super) fn allowed<const D: usize>(cells: &[RawCell], h: &Vector<D>, dt: f64) -> f64 {
    cells.iter().fold(f64::INFINITY, |s, c| {
        s.min(Cell::<D>::from_raw(c).speed(h, dt))
    })
}

/// `(yaw, pitch)` of a unit vector (pitch 0 in 2D).
fn angles<const D: usize>(h: &Vector<D>) -> (f64, f64) {
    let yaw = h[1].atan2(h[0]);
    let pitch = if D == 3 {
        h[2].atan2(h[0].hypot(h[1]))
    } else {
        0.0
    };
    (yaw, pitch)
}

fn direction<const D: usize>(yaw: f64, pitch: f64) -> Vector<D> {
    let mut v = Vector::<D>::zeros();
    v[0] = pitch.cos() * yaw.cos();
    v[1] = pitch.cos() * yaw.sin();
    if D == 3 {
        v[2] = pitch.sin();
    }
    v
}

fn wrap(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
}

/// `Cell` as raw numbers, for a dimension-free scratch buffer.
pub(crate) type RawCell = [f64; 6];

impl<const D: usize> Cell<D> {
    pub(crate) fn raw(&self) -> RawCell {
        let mut r = [0.0; 6];
        r[..D].copy_from_slice(self.axis.as_slice());
        let (c, s) = self.cone.unwrap_or((f64::NAN, f64::NAN));
        r[3] = c;
        r[4] = s;
        r[5] = self.advance;
        r
    }

    pub(crate) fn from_raw(r: &RawCell) -> Cell<D> {
        Cell {
            axis: Vector::<D>::from_fn(|k, _| r[k]),
            cone: (!r[3].is_nan()).then_some((r[3], r[4])),
            advance: r[5],
        }
    }
}

/// The direction flown when commanding the unit direction `want`: the
/// heading turned toward it by at most `max_turn` in yaw (and pitch).
fn flown<const D: usize>(motion: &Motion<D>, want: &Vector<D>) -> Vector<D> {
    let Some((yaw, pitch)) = motion.heading else {
        return *want;
    };
    let (want_yaw, want_pitch) = angles(want);
    let m = motion.max_turn;
    let vertical = D == 3 && want[0] == 0.0 && want[1] == 0.0;
    let yaw = if vertical {
        yaw
    } else {
        wrap(yaw + wrap(want_yaw - yaw).clamp(-m, m))
    };
    direction(yaw, pitch + (want_pitch - pitch).clamp(-m, m))
}

/// The fixed directions searched around the circle (2D: every 15°) or the
/// sphere (3D: the 26 neighbours of a cube's centre, normalised), computed
/// once (the same values `direction` and `v / ‖v‖` give), `z` = 0 in 2D.
fn fixed_directions<const D: usize>() -> &'static [[f64; 3]] {
    static CIRCLE: std::sync::OnceLock<Vec<[f64; 3]>> = std::sync::OnceLock::new();
    static SPHERE: std::sync::OnceLock<Vec<[f64; 3]>> = std::sync::OnceLock::new();
    if D == 2 {
        CIRCLE.get_or_init(|| {
            (0..24)
                .map(|k| {
                    let h = direction::<2>(k as f64 * std::f64::consts::PI / 12.0, 0.0);
                    [h[0], h[1], 0.0]
                })
                .collect()
        })
    } else {
        SPHERE.get_or_init(|| {
            let mut out = Vec::with_capacity(26);
            for x in -1i32..=1 {
                for y in -1i32..=1 {
                    for z in -1i32..=1 {
                        if x != 0 || y != 0 || z != 0 {
                            let v = Vector::<3>::new(x as f64, y as f64, z as f64);
                            let v = v / v.norm();
                            out.push([v[0], v[1], v[2]]);
                        }
                    }
                }
            }
            out
        })
    }
}

fn from_fixed<const D: usize>(d: &[f64; 3]) -> Vector<D> {
    Vector::<D>::from_fn(|k, _| d[k])
}

/// Visit the directions of the fan reachable this step, in a fixed order
/// (without a turn limit there is no fan).
fn fan<const D: usize>(motion: &Motion<D>, mut visit: impl FnMut(Vector<D>)) {
    const FAN2: [f64; 7] = [-1.0, -2.0 / 3.0, -1.0 / 3.0, 0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0];
    const FAN3: [f64; 5] = [-1.0, -0.5, 0.0, 0.5, 1.0];
    let Some((yaw, pitch)) = motion.heading else {
        return;
    };
    let m = motion.max_turn;
    let half = std::f64::consts::FRAC_PI_2;
    if D == 2 {
        FAN2.iter().for_each(|f| visit(direction(yaw + f * m, 0.0)));
    } else {
        // `direction(yaw', pitch')` is (cos p'·cos y', cos p'·sin y', sin p'):
        // each angle's sine and cosine formed once for the 5 × 5 grid.
        let yaws = FAN3.map(|f| (yaw + f * m).sin_cos());
        let pitches = FAN3.map(|f| (pitch + f * m).clamp(-half, half).sin_cos());
        for (sy, cy) in yaws {
            for (sp, cp) in pitches {
                let mut v = Vector::<D>::zeros();
                v[0] = cp * cy;
                v[1] = cp * sy;
                v[2] = sp;
                visit(v);
            }
        }
    }
}

/// The guarded command: `proposal` when its step keeps every cell bound,
/// else the best step that does (see the [module docs](self)). `cells`
/// holds the binding neighbours' bounds. The candidates are the direct
/// command, the fan, then the fixed directions; the first best one wins.
pub(crate) fn guard<const D: usize>(
    proposal: Vector<D>,
    cells: &[RawCell],
    motion: &Motion<D>,
    params: &IaParams,
) -> Vector<D> {
    let dt = params.dt;
    let speed = proposal.norm();
    let Some(u) = unit(&proposal) else {
        return proposal;
    };
    if cells.is_empty() {
        return proposal;
    }
    let direct = flown(motion, &u);
    let direct_speed = allowed(cells, &direct, dt);
    if direct_speed >= speed {
        return proposal;
    }
    let blocked = direct_speed < params.blocked_fraction * speed;
    let right = {
        let mut r = Vector::<D>::zeros();
        r[0] = u[1];
        r[1] = -u[0];
        unit(&r).unwrap_or(r)
    };
    let bias = if blocked { params.escape_right } else { 0.0 };
    // Shifted so that every allowed step outranks a stop.
    let offset = if blocked && params.blocked_move {
        1.0 + bias
    } else {
        0.0
    };
    let mut best = (f64::NEG_INFINITY, u, 0.0, true);
    let mut consider = |h: Vector<D>, flyable: bool| {
        let weight = offset + h.dot(&u) + bias * h.dot(&right);
        // The score is at most `speed·weight` (or 0 when weight ≤ 0): a
        // direction that cannot beat the best so far is not evaluated.
        if speed * weight.max(0.0) <= best.0 {
            return;
        }
        let s = allowed(cells, &h, dt).min(speed);
        let score = s * weight;
        if score > best.0 {
            best = (score, h, s, flyable);
        }
    };
    consider(direct, true);
    fan(motion, |h| consider(h, true));
    let free = motion.heading.is_none();
    for d in fixed_directions::<D>() {
        consider(from_fixed(d), free);
    }
    let (_, h, s, flyable) = best;
    if flyable {
        return h * s;
    }
    // Outside the fan: fly its edge toward `h`, at what the edge allows.
    let edge = allowed(cells, &flown(motion, &h), dt).min(s);
    h * if edge > 0.0 { edge } else { CREEP.min(speed) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use iavoid_interval::{from_point, IVec};

    fn i(a: f64, b: f64) -> Interval {
        Interval::new(a, b).unwrap()
    }

    fn agent(heading: Option<Vector<2>>) -> BoxAgent<2> {
        BoxAgent {
            velocity: from_point(&Vector::<2>::new(2.0, 0.0)),
            pref_velocity: Vector::<2>::new(2.0, 0.0),
            radius: 0.5,
            max_speed: 4.0,
            heading,
        }
    }

    fn neighbor(p: IVec<2>) -> BoxNeighbor<2> {
        BoxNeighbor {
            rel_position: p,
            rel_velocity: from_point(&Vector::<2>::zeros()),
            radius: Interval::point(0.5),
        }
    }

    /// Hand-derived: a neighbour 3 m east (exact), margin 0.1, the agent
    /// east-ward of nothing (its neighbour is east, so it yields): advance
    /// `0.1·(3 − 1.1) = 0.19` m, so at dt = 0.25 at most 0.76 m/s toward it,
    /// and a step straight away is free.
    #[test]
    fn hand_derived_bound() {
        let params = IaParams::default();
        let a = agent(None);
        let nb = neighbor(IVec::<2>::new(i(3.0, 3.0), i(0.0, 0.0)));
        let c = cell(&a, &nb, None, f64::INFINITY, &params).unwrap();
        assert!((c.advance - 0.19).abs() < 1e-12, "{}", c.advance);
        let east = Vector::<2>::new(1.0, 0.0);
        assert!((c.speed(&east, 0.25) - 0.76).abs() < 1e-9);
        assert_eq!(c.speed(&-east, 0.25), f64::INFINITY);
        // With right of way (the neighbour lies west) 0.9 of the gap, which
        // at 3 m no step of 1 m can use: no bound; at 1.5 m 0.9·0.4.
        let west = |x| neighbor(IVec::<2>::new(i(x, x), i(0.0, 0.0)));
        assert!(cell(&a, &west(-3.0), None, f64::INFINITY, &params).is_none());
        let c = cell(&a, &west(-1.5), None, f64::INFINITY, &params).unwrap();
        assert!((c.advance - 0.9 * 0.4).abs() < 1e-12, "{}", c.advance);
    }

    /// A proposal into a close neighbour is replaced by a step within the
    /// bound (here a full-speed sidestep to the right: the proposal is
    /// blocked); one away from it is kept bit for bit.
    #[test]
    fn guard_cuts_only_unsafe_steps() {
        let params = IaParams::default();
        let a = agent(None);
        let nb = neighbor(IVec::<2>::new(i(2.0, 2.5), i(-0.1, 0.1)));
        let c = cell(&a, &nb, None, f64::INFINITY, &params).unwrap();
        let cells = [c.raw()];
        let motion = Motion::new(&a, &params);
        let away = Vector::<2>::new(-2.0, 0.0);
        assert_eq!(guard(away, &cells, &motion, &params), away);
        let into = Vector::<2>::new(2.0, 0.0);
        let v = guard(into, &cells, &motion, &params);
        assert!(v[1] < 0.0 && v.norm() <= 2.0, "{v:?}");
        let step = v * params.dt;
        // The advance toward any point of the box stays within the bound.
        for (x, y) in [(2.0, -0.1), (2.5, 0.1), (2.0, 0.1), (2.25, 0.0)] {
            let u = Vector::<2>::new(x, y).normalize();
            assert!(step.dot(&u) <= c.advance + 1e-12, "{v:?}");
        }
    }

    /// Hand-derived: exact neighbours at the reach (1.1 m) south-west and
    /// south, a third 1.42 m south-east; the proposal points south. Every
    /// step with a southward part is closed (advance 0), so the aligned
    /// candidates score 0 and, without `blocked_move`, the agent stops for
    /// ever; with it, it backs off north (a step away from all three).
    #[test]
    fn blocked_move_backs_off_instead_of_stopping() {
        let mut params = IaParams {
            blocked_move: false,
            ..IaParams::default()
        };
        let a = agent(None);
        let at = |x: f64, y: f64| neighbor(IVec::<2>::new(i(x, x), i(y, y)));
        let nbs = [at(-0.989, -0.481), at(-0.078, -1.097), at(1.017, -0.992)];
        let cells: Vec<RawCell> = nbs
            .iter()
            .filter_map(|nb| cell(&a, nb, None, f64::INFINITY, &params).map(|c| c.raw()))
            .collect();
        let motion = Motion::new(&a, &params);
        let south = Vector::<2>::new(0.0, -2.0);
        assert_eq!(guard(south, &cells, &motion, &params).norm(), 0.0);
        params.blocked_move = true;
        let v = guard(south, &cells, &motion, &params);
        assert!(v.norm() > 0.5 && v[1] > 0.0, "{v:?}");
        for nb in &nbs {
            let p = nb.rel_position.map(|x| x.mid());
            let c = cell(&a, nb, None, f64::INFINITY, &params).unwrap();
            let advance = (v * params.dt).dot(&p.normalize());
            assert!(advance <= c.advance + 1e-12, "{v:?} closes on {p:?}");
        }
    }

    /// Dropping the cells a step of the proposal's speed cannot reach
    /// changes nothing: over random crowds the guarded command equals the
    /// one computed from every cell.
    #[test]
    fn pruning_leaves_the_command_unchanged() {
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let params = IaParams {
            turn_rate: 0.25,
            ..IaParams::default()
        };
        for _ in 0..2000 {
            let h = Vector::<2>::new(next() - 0.5, next() - 0.5).normalize();
            let a = agent(Some(h));
            let nbs: Vec<BoxNeighbor<2>> = (0..6)
                .map(|_| {
                    let (x, y, w) = (8.0 * next() - 4.0, 8.0 * next() - 4.0, next());
                    neighbor(IVec::<2>::new(i(x - w, x + w), i(y - w, y + w)))
                })
                .collect();
            let proposal = Vector::<2>::new(4.0 * next() - 2.0, 4.0 * next() - 2.0);
            let motion = Motion::new(&a, &params);
            let cells = |speed: f64| -> Vec<RawCell> {
                nbs.iter()
                    .filter_map(|nb| cell(&a, nb, None, speed, &params).map(|c| c.raw()))
                    .collect()
            };
            let pruned = guard(proposal, &cells(proposal.norm()), &motion, &params);
            let full = guard(proposal, &cells(f64::INFINITY), &motion, &params);
            assert_eq!(pruned, full, "{proposal:?} {nbs:?}");
        }
    }
}
