//! IA's named parameters and the choices the thesis leaves open.
//!
//! Every choice is a named option whose default is the thesis's (Douthwaite
//! 2020, §6.5, ch. 7, Algorithm 2) or, where the text says nothing, the one
//! documented on the field. Vector Sharing ([`crate::vs`]) reuses the enums.
//!
//! The stepping-loop ablation (`crates/avoid/tests/ia_scenarios.rs`,
//! `ablation_table_monte_carlo`: 100 perturbed runs per cell, ideal and
//! representative sensing, heading-rate limits none / 0.25 / 0.5 rad/s)
//! found the thesis defaults collision-free in the exact table starts but
//! not with perturbed starts in the four-agent scenario under ideal sensing
//! (≈ 0.8–1.1 collisions per run: zero-width regions never intersect, so all
//! but the nearest threat are skipped).
//!
//! Through the real simulation (`tests/ia_ablation.py`: `iavoid.run`, the
//! thesis scenarios, representative sensing, turn limit 0.25 rad/s, 1000
//! runs) the defaults give 0.02 / 0.49 / 0.04 / 0.01 / 0.04 collisions per run
//! (2D direct, four-agent, 3D overlapping, direct, concentric). `ia_explain`
//! on the worst runs showed three causes, each now an option:
//! - the side of passing flips with the noise when `[r_m]` straddles 0
//!   (`mid` → [`Side::Estimate`]): fixed by `selection = "pass_right"` (or
//!   `side = "right"`);
//! - the velocity region is anchored on the noisy own-velocity box, whose
//!   midpoint fed back every cycle makes the speed random-walk:
//!   [`IaParams::keep_speed`];
//! - a receding neighbour whose `[v]` contains 0 stays a threat:
//!   [`IaParams::closing_bound`] (on by default; rigorous).
//!
//! `keep_speed = true, share = "span", selection = "pass_right"` gives 0 / 0 /
//! 0.04 / 0 / 0.002 collisions per run (2D minimum separation ≥ 4.5 m in
//! every run, all waypoints), but in 3D both agents turning right can
//! circle each other (overlapping paths: 1.37 of 2 waypoints); the
//! remaining 3D waypoint shortfall (default 1.79 / 1.96 / 2.53) is agents
//! orbiting a waypoint inside their turning circle after the encounter
//! (8 m at 2 m/s and 0.25 rad/s; at the code's 0.5 rad/s: 1.96 / 2.00 / 2.98).
//!
//! Under ideal sensing (`tests/ia_ablation.py` with `"_sensing": "ideal"`,
//! 1000 runs) the defaults collide 2.12 times per run in the four-agent
//! scenario (point regions never intersect: only the nearest threat is
//! avoided). [`IaParams::disjoint`] `= "add"` (superpose the skipped
//! threats' corrections) gives 0.004 there and 0 / 0.01 / 0 / 0 in the
//! other four scenarios (defaults: 0 / 0.01 / 0 / 0.008); with
//! `keep_speed, share = "span", selection = "pass_right"` it lowers the
//! ideal four-agent figure from 1.80 to 0.53. Under representative sensing
//! it changes nothing in either configuration (the boxes overlap).
//!
//! # The robust configuration (Python preset `"robust"`, `iavoid.IA_ROBUST`)
//!
//! `share = "span", selection = "pass_right", side = "altitude", disjoint =
//! "add", tau_max = 6, tau_possible = 1.5, hold = true, hold_possible =
//! false, closing_bound = false, cap_speed = true, safety_factor = 2`,
//! flown with the simulation's `guidance = "fit_turn"` (the preferred speed
//! capped so the waypoint lies outside the turning circle,
//! `iavoid.agents.fit_turn_speed`). Through `tests/ia_ablation.py`, 1000 runs
//! per cell, turn limit 0.25 rad/s: 0 collisions in all five scenarios under
//! both representative and ideal sensing, every waypoint reached, worst
//! minimum separation 1.26 m (representative) and 1.44 m (ideal). The
//! causes `ia_explain` showed in the runs the earlier configurations lost:
//! - two agents whose waypoints lie closer than ~20 m (overlap3d: 11.5 m)
//!   repel each other for ever: with ±1.5 m/s relative-velocity boxes and a
//!   10 s horizon every neighbour within ~20 m may close to a miss below
//!   `r_safe`; `tau_max = 4` shrank that bubble (now `tau_possible` does,
//!   and `tau_max = 6` applies to certain threats only), and `hold_possible =
//!   false` (before it, `hold = false`) stops the hold rule from keeping
//!   both on parallel courses away from their waypoints (1.53 / 1.92 of 2
//!   waypoints without each);
//! - in 3D both agents of a converging pair turning "right" of a noisy
//!   relative velocity can swing the same way round and collide
//!   ([`Side::Altitude`]: 0.016 / 0.004 collisions per run in overlap3d /
//!   three_agent3d without it);
//! - `keep_speed` cannot slow down, which is what clears the four-way
//!   crossing under exact sensing (0.114 collisions per run), while flying
//!   the selected velocity lets the noisy own-velocity feedback run agents
//!   up to `v_max` ([`IaParams::cap_speed`]: neither);
//! - under exact sensing a pass at exactly `r_i + r_j` grazes the collision
//!   distance (0.45–1.6 per run at `safety_factor = 1`), and disjoint point
//!   regions drop all but the nearest threat (0.90 in four_agent without
//!   `disjoint = "add"`);
//! - in the ten-agent crossing (Table 6.7) under representative sensing the
//!   agents did not collide while crossing but afterwards: every neighbour
//!   within `‖[v]‖·tau_max` was a *possible* threat (`[r_res]` straddling 0)
//!   and got the full correction 4 s ahead, so all ten swung right together,
//!   most far enough to need a full loop under the turn limit (a mean 152 s
//!   to their waypoints instead of 15), and on the way back pairs of agents
//!   both turning right at the limit met (no collision in the first 80 steps
//!   of 50 runs, 122 later). [`IaParams::tau_possible`] `= 1.5` acts on a
//!   possible threat only within 1.5 s and leaves certain ones (all of them
//!   under exact sensing) at `tau_max`: ten_agent 3.69 → 1.09 collisions
//!   per run (1000 runs);
//! - under exact sensing the ten-agent collisions were in the crossing
//!   itself: agents slowed close together see a miss flicker around
//!   `r_safe`, and the step it is reached both turn back toward their
//!   waypoints at full speed and meet (the dance the hold rule exists for).
//!   [`IaParams::hold_possible`] `= false` with `hold = true` holds only
//!   certain threats: the full rule under exact sensing, none under noisy
//!   sensing (the representative runs are step for step those of
//!   `hold = false`): ten_agent 0.63 → 0.059 collisions per run (1000 runs);
//! - with `tau_possible` the reach bound `‖[p]‖ − ‖[v]‖·1.5` already
//!   releases a receding noisy neighbour within metres, and the closing-speed
//!   bound ([`IaParams::closing_bound`], needed at a 10 s horizon) releasing
//!   it sooner let the ten-agent pairs that met near their waypoints turn
//!   back into each other: `closing_bound = false` gives 1.09 → 0.55
//!   collisions per run (1000 runs) and no change under exact sensing.
//!
//! Leave-one-out (1000 runs each; collisions per run, in brackets where not
//! all waypoints were reached; all other cells 0 with every waypoint):
//!
//! | change from robust | representative | ideal |
//! |---|---|---|
//! | none | 0 everywhere | 0 everywhere |
//! | guidance `direct` | overlap3d 0.108 (1.74 of 2 waypoints); the others 99.85–99.9 % of waypoints | unchanged |
//! | side `selection` (right) | overlap3d 0.016, three_agent3d 0.004 | unchanged |
//! | selection `mid` | four_agent 0.006, overlap3d 0.004 (1.978) | unchanged |
//! | share `thesis` | overlap3d 0.002 | unchanged |
//! | disjoint `skip` | unchanged | four_agent 0.901 |
//! | tau_max 10 (before tau_possible) | overlap3d 0.006 (1.531) | unchanged |
//! | tau_max 4 (robust before 2026-12-14) | unchanged | 0 everywhere (worst 1.41 m); ten_agent 0.059 |
//! | tau_possible none (robust before 2026-12-14) | 0 everywhere (worst separation 1.84 m); ten_agent 3.69 (9.66 of 10) | unchanged |
//! | tau_possible 1 | 0.008 / 0.008 / 0 / 0 / 0.010 | unchanged |
//! | closing_bound `true` (robust before 2026-12-14) | 0 everywhere (worst 1.25 m); ten_agent 1.09 | unchanged |
//! | tau_possible 1.25 | 0 everywhere over 10 000 runs, but worst separation 1.00 m (three_agent3d); ten_agent 0.595 (200 runs) | unchanged |
//! | tau_possible 2 | 0 everywhere; ten_agent 1.51 (200 runs) | unchanged |
//! | hold `true`, hold_possible `true` | overlap3d 0.016 (1.922); ten_agent 5.52 (0.06 of 10, 200 runs) | unchanged; ten_agent 0.135 (200 runs) |
//! | hold `false` (robust before 2026-12-14) | unchanged | 0 everywhere (worst separation 1.31 m); ten_agent 0.63 |
//! | cap_speed off | overlap3d 0.002 (1.993), three_agent3d 0.004 | unchanged |
//! | keep_speed instead of cap_speed | overlap3d (1.998) | four_agent 0.114 |
//! | safety_factor 1 | overlap3d (1.995) | 0.45–1.6 everywhere |
//! | thesis defaults | 0.020 / 0.485 / 0.038 / 0.008 / 0.042 | 0 / 2.12 / 0.010 / 0 / 0.008 |
//!
//! Over 10 000 runs (seeds 0–9999) the robust configuration gives 0
//! collisions in all five scenarios under representative sensing, every
//! waypoint reached, worst minimum separation 2.00 / 1.80 / 1.48 / 2.12 /
//! 1.06 m (1.25 m in three_agent3d with `closing_bound`, mean 4.00 against
//! 3.90 m); under ideal sensing 0 everywhere (worst 1.50 / 1.43 / 1.44 /
//! 1.50 / 1.50 m; 1.41 m at `tau_max = 4`, 1.22 m with `hold = false`).
//! Without
//! `tau_possible` it gave 0 / 0.0002 / 0.0010 / 0 / 0 and 99.75 % of the
//! overlap3d waypoints: five of the six events (all in overlap3d) an agent
//! flying into one parked, and hidden by `iavoid.run(ignore_idle=True)`,
//! at its last waypoint, the sixth a four-agent run (seed 2560) whose
//! roundabout carried two agents 30 m off course; with `tau_possible = 2`
//! one overlap3d run (seed 3405) still collides.
//!
//! Ten agents (Table 6.7; the thesis's IA collided 3.94 times per run,
//! Table 6.8), 1000 runs: 0.55 collisions per run, 99.96 % of waypoints
//! under representative sensing (1.09 with `closing_bound`; 3.69 and 96.6 %
//! without `tau_possible` either; thesis defaults 8.35, 200 runs), 0.008
//! under ideal sensing (0.059 at `tau_max = 4`, 0.63 with `hold = false`;
//! defaults 9.97, 200 runs) — far fewer than the thesis's,
//! not yet none. The representative residue: agents still scattered by the
//! crossing meet on the way back to their waypoints (and some fly into an
//! agent parked, and hidden, at its waypoint). With `hold = false`,
//! `max_accel = 1` lowered the ideal figure 0.71 → 0.025 but the
//! representative one rose 1.04 → 1.93 (200 runs; the acceleration box is
//! anchored on the noisy own-velocity box).

use crate::error::InvalidArgument;
use crate::params::{ParamValue, Params};

/// How the correction is split between the agent and its neighbour (eq. 6.16).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Share {
    /// Eq. 6.16 as printed: agent i takes `‖v_j‖ / (‖v_i‖ + ‖v_j‖)` of the
    /// resolution (absolute speeds; `½` when both are zero). Note the printed
    /// equation makes i's share grow with the *neighbour's* speed, so a
    /// stationary neighbour gets no correction from i; the thesis's reference
    /// code uses the same expression.
    Thesis,
    /// Equal halves (RVO / ORCA's reciprocity).
    Half,
    /// The agent takes the whole correction (the neighbour is not assumed to help).
    Full,
    /// The responsibility interval `[share of eq. 6.16, 1]`: i does not know
    /// whether j will take its share, so anything from the cooperative share
    /// to the whole correction is acceptable. Each region is then a segment,
    /// not a point, even for exact sensing, and several threats' regions can
    /// intersect (the fix for the skipped-threat collisions of zero-width
    /// boxes). VS uses its midpoint.
    Span,
}

/// How one velocity is picked from the final region (§6.5.8, §6.6.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Selection {
    /// The box midpoint, `mid([U*])` (§6.5.8, the thesis's default).
    Mid,
    /// From the midpoint, move to the box bound on the agent's right (the
    /// side `ĥ × up`, `ĥ` its heading): "pass on the right" (§6.6.1).
    PassRight,
    /// As [`Selection::PassRight`], to the left bound.
    PassLeft,
}

/// Which space the per-neighbour regions are intersected in.
///
/// The default is [`Region::Velocity`]: in the stepping-loop ablation (ideal
/// sensing, `crates/avoid/tests/ia_scenarios.rs`) it is the only one with no
/// collision in all five thesis scenarios at `s_f = 1`; the heading and
/// position boxes coincide on zero-width input and collide in the four-agent
/// and 3D scenarios, and under representative sensing they stall the agents
/// (no waypoint reached: the heading box of a wide `[U_j]` spans most
/// directions, and its midpoint is near zero).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Region {
    /// Per neighbour, the heading box of eq. 6.17's `[U_j]` (its normalised
    /// box) scaled to the desired speed `‖v_pref‖`; the velocity boxes are
    /// intersected (Fig. 6.15b; what the thesis's reference code ran).
    Heading,
    /// Eq. 6.17's position boxes `[U_j] = [v_i][τ] + [r_vsi]` intersected
    /// literally (Algorithm 2 as written); the heading of the result, scaled to
    /// the desired speed, is the command.
    Position,
    /// The implied velocity boxes `[v_i] + [r_vsi]/[τ]` (the velocity that
    /// reaches `[U_j]` at `[τ]`) intersected.
    Velocity,
}

/// What happens to a threat whose region is disjoint from the running
/// intersection `[U*]` (Algorithm 2 leaves no point in common).
///
/// With exact sensing every region is a point, so two threats' regions never
/// intersect and [`Disjoint::Skip`] keeps only the nearest threat's
/// correction (IA becomes nearest-only Vector Sharing): in the four-agent
/// scenario with perturbed starts that collides about twice per run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Disjoint {
    /// Skip the threat and count it in `threats_skipped` (§6.5.7: the
    /// nearest keeps priority; the thesis's rule, the default).
    Skip,
    /// Superpose: translate `[U*]` by the threat's shift, its region's
    /// offset from the uncorrected course (`[r_vsi]/[τ_c]` for the velocity
    /// and heading regions, `[r_vsi]` for position; zero for a held threat),
    /// so both corrections are flown, as Vector Sharing's sum of corrections
    /// (§6.4). A modelling choice, not an enclosure: the sum is computed
    /// rigorously (`[U*] + [shift]`, outward rounding), but the result need
    /// not lie in the threat's own region, and the threat is still counted
    /// as skipped (its region was not intersected).
    Add,
}

/// How the side of passing is chosen when it is ambiguous: the miss box
/// `[r_m]` contains the zero vector (a head-on approach, or a box straddling
/// the line of approach).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// Follow the selection strategy: `pass_right` → [`Side::Right`],
    /// `pass_left` → [`Side::Left`], `mid` → [`Side::Estimate`].
    Selection,
    /// The side of the box midpoint `mid([r_m])`; an exact tie passes right
    /// (the thesis's observed right-hand pass, Fig. 6.18).
    Estimate,
    /// Always deviate to the right of the line of approach (both agents of a
    /// head-on pair turn right, as in the rules of the air).
    Right,
    /// Always deviate to the left.
    Left,
    /// 3D: separate vertically. The agent below its neighbour descends, the
    /// one above climbs (`[d̂] = −sign([p_z])·ẑ`, `[p]` the neighbour's
    /// relative position). Under range-and-bearing sensing `[p]` is far
    /// tighter than the relative velocity `[v]` that defines "right of the
    /// line of approach" (`σ_r = 0.1 m` against `σ_v = 0.5 m/s` per agent),
    /// so the two agents of a pair agree on the side, and for any number of
    /// agents the rule is consistent (altitude is a total order). With
    /// [`Side::Right`] both agents of a converging pair whose `[v]` box is
    /// wide can swing the same way round and circle each other (the 3D
    /// overlapping-paths collisions). When `[p_z]` contains 0, and in 2D, as
    /// [`Side::Right`].
    Altitude,
}

impl Side {
    /// The concrete rule once the selection strategy is known.
    pub(crate) fn resolve(self, selection: Selection) -> Side {
        match (self, selection) {
            (Side::Selection, Selection::PassRight) => Side::Right,
            (Side::Selection, Selection::PassLeft) => Side::Left,
            (Side::Selection, Selection::Mid) => Side::Estimate,
            (side, _) => side,
        }
    }
}

/// Interval Avoidance parameters.
///
/// ```
/// use iavoid::ia::{IaParams, Region};
/// use iavoid::params::{ParamValue, Params};
/// let mut p = IaParams::default();
/// p.set("region", &ParamValue::Str("velocity".into())).unwrap();
/// assert_eq!(p.region, Region::Velocity);
/// assert!(p.set("share", &ParamValue::Str("most".into())).is_err());
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct IaParams {
    /// `s_f` of eq. 6.12, `[r_safe] = r_i + s_f·[r_j]` (≥ 0). The thesis gives
    /// no value; its reference code uses 1.
    pub safety_factor: f64,
    /// Responsibility split of eq. 6.16.
    pub share: Share,
    /// Point selection from the final region.
    pub selection: Selection,
    /// Space in which regions are intersected.
    pub region: Region,
    /// Side rule when the side of passing is ambiguous.
    pub side: Side,
    /// Horizon (s, finite, > 0): a neighbour is a threat only if its closest
    /// approach may fall in `[0, tau_max]`, and `[τ]` is clipped to
    /// `[dt, tau_max]` before regions are built (the thesis has no horizon; an
    /// unbounded `[τ]` would make the regions infinite).
    pub tau_max: f64,
    /// Decision period (s, > 0): the lower clip of `[τ]` (a correction cannot
    /// be flown in less than one step) and the acceleration window.
    pub dt: f64,
    /// Acceleration bound (m/s², > 0): when set, the region is intersected with
    /// `[v_i] + dt·[−a, a]^D` (§6.5.8). `None` (default): speed limit only.
    pub max_accel: Option<f64>,
    /// Clip `[r_res]` below at 0 before scaling the correction, so a partly
    /// safe neighbour never pulls the agent toward it (eq. 6.13 asks
    /// `r_res > 0`; the reference code does not clip).
    pub clip_resolution: bool,
    /// Hold course: a neighbour that is not a threat at the current velocity
    /// but would be one if the agent turned back to its preferred velocity —
    /// and the neighbour, running the same rule, turned back by as much
    /// (relative velocity `[v] + 2([v_i] − v_pref)`) — stays a threat with a
    /// zero correction (the region is the current course) until its closest
    /// approach has passed. Without it an agent that has just reached a safe
    /// miss turns back toward its waypoint, re-enters the conflict one step
    /// later, and the miss dips below `r_safe` at each such switch (both
    /// agents of a pair switch together: the reciprocal dance). The thesis
    /// keeps avoiding "until `[τ] < 0`" (§6.6.1); this is that rule,
    /// restricted to neighbours that matter.
    pub hold: bool,
    /// Bound the miss inside the horizon by the closing speed as well:
    /// `‖r_m‖ ≥ inf‖[p]‖ − tau_max·max(0, −inf[p·v])/inf‖[p]‖` (the
    /// component of `[v]` along the line of sight; rigorous for every
    /// closest approach in `[0, tau_max]`, like the speed bound
    /// `‖[p]‖ − ‖[v]‖·tau_max` that is always applied). Without it a
    /// receding neighbour whose relative-velocity box contains 0 (±3σ
    /// velocity noise on both agents) stays a threat until it is
    /// `‖[v]‖·tau_max` away, tens of metres: the agents keep deviating long
    /// after the pass and, under the turn-rate limit, end up orbiting
    /// waypoints they can no longer reach (the 3D waypoint shortfall). The
    /// thesis has no horizon; on by default.
    pub closing_bound: bool,
    /// Lower clip of `[τ]` when regions are built (s, > 0; `None`: `dt`).
    /// The velocity region adds `[r_vsi]/[τ]`: with a wide `[τ]` whose lower
    /// bound is one step, the box reaches `r_res/dt` (5 m/s for a 1 m
    /// resolution at dt = 0.2 s) and its midpoint commands half of that —
    /// far more than the correction flown over the rest of the encounter.
    /// A floor of about a second bounds the correction rate at `r_res` per
    /// second (the thesis has no clip).
    pub tau_min: Option<f64>,
    /// Command the selected heading at the desired speed `‖v_pref‖` instead
    /// of the selected velocity itself (when there is a threat). The
    /// velocity region is anchored on the agent's own velocity box, whose
    /// midpoint is a noisy reading (σ_v per component); flown as is, that
    /// noise is fed back every cycle and the speed random-walks for as
    /// long as a threat persists (the turn-rate limit filters only the
    /// heading). The thesis's reference code flies the heading at the
    /// desired speed (Fig. 6.15b); off by default (§6.5.8 selects a velocity).
    pub keep_speed: bool,
    /// Never command more than the desired speed `‖v_pref‖` while avoiding:
    /// a faster selected velocity is scaled down radially to it, a slower one
    /// is flown as selected (ignored with [`IaParams::keep_speed`]). Slowing
    /// down is what lets four turn-limited agents clear an intersection
    /// under exact sensing (`keep_speed` forbids it), while under noisy
    /// sensing the own-velocity feedback that random-walks the speed can no
    /// longer push agents to `v_max` (three 3D agents at 3.9 m/s with
    /// neither option). Off by default (§6.5.8 selects a velocity).
    pub cap_speed: bool,
    /// What to do with a threat whose region is disjoint from the running
    /// intersection ([`Disjoint`]; default [`Disjoint::Skip`], the thesis's).
    pub disjoint: Disjoint,
    /// Horizon (s, > 0) for a *possible* threat: one whose resolution box
    /// also contains safe misses (`inf[r_res] ≤ 0` at the horizon
    /// `tau_max`). Such a neighbour is re-tested with the horizon
    /// `min(tau_possible, tau_max)` and its `[τ]` clipped to it; a *certain*
    /// threat (`inf[r_res] > 0`: every miss in the box is unsafe) keeps
    /// `tau_max`. Under exact sensing every threat is certain, so nothing
    /// changes; under noisy sensing the ±3σ velocity boxes make every
    /// neighbour within `‖[v]‖·tau_max` a possible threat (the bubble), and
    /// acting on all of them early drives a dense crossing apart into long
    /// loops under the turn-rate limit (ten_agent: the agents spend minutes
    /// returning, and collide on the way back). `None` (default): one
    /// horizon, `tau_max`.
    pub tau_possible: Option<f64>,
    /// Let the hold rule ([`IaParams::hold`]) keep a *possible* threat too
    /// (default). With `false` it keeps only a *certain* one, whose
    /// resolution at the turned-back relative velocity is positive over the
    /// whole box (`inf[r_res] > 0`, the distinction of
    /// [`IaParams::tau_possible`]): under exact sensing that is the full
    /// rule, which stops the dance of two agents slowed close together in
    /// the ten-agent crossing (each turns back the step its miss reaches
    /// `r_safe`, and the pair meets), while under noisy sensing the wide
    /// boxes would hold nearly every neighbour and keep the agents on
    /// parallel courses away from their waypoints (what `hold = false`
    /// avoids).
    pub hold_possible: bool,
}

impl IaParams {
    /// `(floor, top)`: the clip of `[τ]` before regions are built.
    pub(crate) fn tau_clip(&self) -> (f64, f64) {
        let floor = self.tau_min.map_or(self.dt, |t| t.max(self.dt));
        (floor, self.tau_max.max(floor))
    }
}

impl Default for IaParams {
    fn default() -> Self {
        IaParams {
            safety_factor: 1.0,
            share: Share::Thesis,
            selection: Selection::Mid,
            region: Region::Velocity,
            side: Side::Selection,
            tau_max: 10.0,
            dt: 0.25,
            max_accel: None,
            clip_resolution: true,
            hold: true,
            closing_bound: true,
            tau_min: None,
            keep_speed: false,
            cap_speed: false,
            disjoint: Disjoint::Skip,
            tau_possible: None,
            hold_possible: true,
        }
    }
}

/// The names [`IaParams`] accepts (VS adds `combine`).
pub(crate) const IA_NAMES: &[&str] = &[
    "safety_factor",
    "share",
    "selection",
    "region",
    "side",
    "tau_max",
    "dt",
    "max_accel",
    "clip_resolution",
    "hold",
    "closing_bound",
    "tau_min",
    "keep_speed",
    "cap_speed",
    "disjoint",
    "tau_possible",
    "hold_possible",
];

fn bool_value(name: &str, value: &ParamValue) -> Result<bool, InvalidArgument> {
    match value {
        ParamValue::Bool(b) => Ok(*b),
        other => Err(InvalidArgument::new(
            name,
            format!("must be a bool, got {other:?}"),
        )),
    }
}

fn bad_choice(name: &str, got: &str, allowed: &str) -> InvalidArgument {
    InvalidArgument::new(name, format!("must be one of {allowed}, got {got:?}"))
}

/// Parse `share`.
fn parse_share(name: &str, value: &ParamValue) -> Result<Share, InvalidArgument> {
    match value.choice(name)? {
        "thesis" | "speed" => Ok(Share::Thesis),
        "half" => Ok(Share::Half),
        "full" => Ok(Share::Full),
        "span" => Ok(Share::Span),
        s => Err(bad_choice(
            name,
            s,
            "\"thesis\", \"half\", \"full\", \"span\"",
        )),
    }
}

/// Parse `side`.
fn parse_side(name: &str, value: &ParamValue) -> Result<Side, InvalidArgument> {
    match value.choice(name)? {
        "selection" => Ok(Side::Selection),
        "estimate" => Ok(Side::Estimate),
        "right" => Ok(Side::Right),
        "left" => Ok(Side::Left),
        "altitude" => Ok(Side::Altitude),
        s => Err(bad_choice(
            name,
            s,
            "\"selection\", \"estimate\", \"right\", \"left\", \"altitude\"",
        )),
    }
}

/// Parse `region`.
fn parse_region(name: &str, value: &ParamValue) -> Result<Region, InvalidArgument> {
    match value.choice(name)? {
        "heading" => Ok(Region::Heading),
        "position" => Ok(Region::Position),
        "velocity" => Ok(Region::Velocity),
        s => Err(bad_choice(
            name,
            s,
            "\"heading\", \"position\", \"velocity\"",
        )),
    }
}

/// Parse `selection`.
fn parse_selection(name: &str, value: &ParamValue) -> Result<Selection, InvalidArgument> {
    match value.choice(name)? {
        "mid" => Ok(Selection::Mid),
        "pass_right" => Ok(Selection::PassRight),
        "pass_left" => Ok(Selection::PassLeft),
        s => Err(bad_choice(
            name,
            s,
            "\"mid\", \"pass_right\", \"pass_left\"",
        )),
    }
}

/// Parse `disjoint`.
fn parse_disjoint(name: &str, value: &ParamValue) -> Result<Disjoint, InvalidArgument> {
    match value.choice(name)? {
        "skip" => Ok(Disjoint::Skip),
        "add" => Ok(Disjoint::Add),
        s => Err(bad_choice(name, s, "\"skip\", \"add\"")),
    }
}

/// Parse `max_accel` / `tau_min` / `tau_possible`: a positive number or `"none"`.
fn parse_optional_positive(name: &str, value: &ParamValue) -> Result<Option<f64>, InvalidArgument> {
    match value {
        ParamValue::Str(s) if s == "none" => Ok(None),
        v => v.positive(name, false).map(Some),
    }
}

impl Params for IaParams {
    fn set(&mut self, name: &str, value: &ParamValue) -> Result<(), InvalidArgument> {
        match name {
            "safety_factor" => self.safety_factor = value.positive(name, true)?,
            "share" => self.share = parse_share(name, value)?,
            "selection" => self.selection = parse_selection(name, value)?,
            "region" => self.region = parse_region(name, value)?,
            "side" => self.side = parse_side(name, value)?,
            "tau_max" => self.tau_max = value.positive(name, false)?,
            "dt" => self.dt = value.positive(name, false)?,
            "max_accel" => self.max_accel = parse_optional_positive(name, value)?,
            "clip_resolution" => self.clip_resolution = bool_value(name, value)?,
            "hold" => self.hold = bool_value(name, value)?,
            "closing_bound" => self.closing_bound = bool_value(name, value)?,
            "tau_min" => self.tau_min = parse_optional_positive(name, value)?,
            "keep_speed" => self.keep_speed = bool_value(name, value)?,
            "cap_speed" => self.cap_speed = bool_value(name, value)?,
            "disjoint" => self.disjoint = parse_disjoint(name, value)?,
            "tau_possible" => self.tau_possible = parse_optional_positive(name, value)?,
            "hold_possible" => self.hold_possible = bool_value(name, value)?,
            _ => {
                return Err(InvalidArgument::new(
                    name,
                    format!("unknown parameter (known: {})", Self::names().join(", ")),
                ))
            }
        }
        Ok(())
    }

    fn names() -> &'static [&'static str] {
        IA_NAMES
    }
}
