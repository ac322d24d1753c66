//! IA's named parameters and the choices the thesis leaves open.
//!
//! [`IaParams::default`] is iavoid's tested configuration (the thesis's
//! regions and priorities, made robust and followed by the interval cell
//! guard, [`super::guard`]); [`IaParams::thesis`] is the thesis's method as
//! printed (Douthwaite 2020, §6.5, ch. 7, Algorithm 2), with the choices the
//! text leaves open documented on each field. Vector Sharing ([`crate::vs`])
//! reuses the enums. Why each default is what it is, and the Monte-Carlo
//! ablations behind it: `docs/ia-options.md`.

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
/// correction (IA becomes nearest-only Vector Sharing), which collides in
/// the four-agent scenario (the figures: `docs/ia-options.md`).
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
    /// longer push agents to `v_max`. Off by default (§6.5.8 selects a
    /// velocity).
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
    /// Let the hold rule keep an agent whose velocity box may be zero on
    /// that course (default in [`IaParams::thesis`]). With `false` a threat
    /// is held only while `inf‖[v_i]‖ > 0`: holding a standstill holds it
    /// for ever (two stopped agents inside each other's `r_safe`, each
    /// holding because turning back would close the pair: a dead-lock seen
    /// under exact sensing in the four-agent crossing).
    pub hold_at_rest: bool,
    /// Follow the selection with the interval cell guard ([`super::guard`]):
    /// a step never closes a gap below `r_i + sup[r_j] + guard_margin` for
    /// any relative position in the boxes, provided the neighbour runs the
    /// guard too. Off in [`IaParams::thesis`].
    pub guard: bool,
    /// The guard's buffer on top of the two radii (m, ≥ 0).
    pub guard_margin: f64,
    /// The share of a close gap an agent may close when it does not have
    /// right of way (in `[0, ½]`; the agent with right of way takes the
    /// rest; `½` is an even split).
    pub yield_share: f64,
    /// Weight of the rightward bias when the guard blocks the proposal
    /// (≥ 0; a heuristic that turns a jam into a roundabout).
    pub escape_right: f64,
    /// The proposal counts as blocked when the guard allows less than this
    /// fraction of its speed (in `[0, 1]`).
    pub blocked_fraction: f64,
    /// When the proposal is blocked, rank every allowed step above a stop
    /// (the score's alignment shifted to be non-negative), so an agent
    /// boxed in toward its goal backs off instead of waiting for ever (a
    /// heuristic against dead-locks of several stopped agents).
    pub blocked_move: bool,
    /// The agent's heading-rate limit (rad/s, > 0; `inf`: none): with a
    /// heading in the observation the guard flies only the directions
    /// reachable within `turn_rate·dt` of it.
    pub turn_rate: f64,
}

impl IaParams {
    /// `(floor, top)`: the clip of `[τ]` before regions are built.
    pub(crate) fn tau_clip(&self) -> (f64, f64) {
        let floor = self.tau_min.map_or(self.dt, |t| t.max(self.dt));
        (floor, self.tau_max.max(floor))
    }
}

impl IaParams {
    /// The thesis's method as printed: no guard, regions and priorities of
    /// Algorithm 2 with the text's choices (`params="thesis"` in Python).
    ///
    /// ```
    /// use iavoid::ia::{IaParams, Share};
    /// let t = IaParams::thesis();
    /// assert!(!t.guard && t.share == Share::Thesis && t.tau_max == 10.0);
    /// ```
    pub fn thesis() -> Self {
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
            hold_at_rest: true,
            guard: false,
            guard_margin: 0.1,
            yield_share: 0.1,
            escape_right: 0.5,
            blocked_fraction: 0.5,
            blocked_move: false,
            turn_rate: f64::INFINITY,
        }
    }
}

impl Default for IaParams {
    /// iavoid's tested configuration: see `docs/ia-options.md`.
    ///
    /// ```
    /// use iavoid::ia::{IaParams, Selection};
    /// let d = IaParams::default();
    /// assert!(d.guard && d.blocked_move && d.selection == Selection::PassRight);
    /// assert_eq!(d.tau_possible, Some(0.1));
    /// ```
    fn default() -> Self {
        IaParams {
            safety_factor: 2.0,
            share: Share::Span,
            selection: Selection::PassRight,
            side: Side::Altitude,
            tau_max: 6.0,
            closing_bound: false,
            cap_speed: true,
            disjoint: Disjoint::Add,
            tau_possible: Some(0.1),
            hold_possible: false,
            hold_at_rest: false,
            guard: true,
            blocked_move: true,
            ..IaParams::thesis()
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
    "hold_at_rest",
];

/// The guard's names: IA's own (VS has no guard).
pub(crate) const GUARD_NAMES: &[&str] = &[
    "guard",
    "guard_margin",
    "yield_share",
    "escape_right",
    "blocked_fraction",
    "blocked_move",
    "turn_rate",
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

/// A number in `[0, top]`.
fn fraction(name: &str, value: &ParamValue, top: f64) -> Result<f64, InvalidArgument> {
    let x = value.positive(name, true)?;
    if x <= top {
        Ok(x)
    } else {
        Err(InvalidArgument::new(
            name,
            format!("must be in [0, {top}], got {x}"),
        ))
    }
}

/// A rate `> 0`, `inf` allowed (no limit).
fn rate(name: &str, value: &ParamValue) -> Result<f64, InvalidArgument> {
    match value {
        ParamValue::Float(x) if *x == f64::INFINITY => Ok(*x),
        v => v.positive(name, false),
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
            "hold_at_rest" => self.hold_at_rest = bool_value(name, value)?,
            "guard" => self.guard = bool_value(name, value)?,
            "guard_margin" => self.guard_margin = value.positive(name, true)?,
            "yield_share" => self.yield_share = fraction(name, value, 0.5)?,
            "escape_right" => self.escape_right = value.positive(name, true)?,
            "blocked_fraction" => self.blocked_fraction = fraction(name, value, 1.0)?,
            "blocked_move" => self.blocked_move = bool_value(name, value)?,
            "turn_rate" => self.turn_rate = rate(name, value)?,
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
        static NAMES: std::sync::OnceLock<Vec<&'static str>> = std::sync::OnceLock::new();
        NAMES.get_or_init(|| [IA_NAMES, GUARD_NAMES].concat())
    }
}
