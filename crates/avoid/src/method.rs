//! The methods by name, and a configured solver for one of them.

use crate::error::InvalidArgument;
use crate::ia::IaParams;
use crate::orca::OrcaParams;
use crate::params::{ParamValue, Params};
use crate::vo::{ConeKind, VoParams, VoScratch};
use crate::vs::VsParams;

/// An avoidance method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Velocity Obstacle.
    Vo,
    /// Reciprocal Velocity Obstacle (2D only).
    Rvo,
    /// Hybrid Reciprocal Velocity Obstacle (2D only).
    Hrvo,
    /// Optimal Reciprocal Collision Avoidance.
    Orca,
    /// Vector Sharing (point form of IA).
    Vs,
    /// Interval Avoidance.
    Ia,
}

impl Method {
    /// Every method, in the order reports list them.
    pub const ALL: [Method; 6] = [
        Method::Vo,
        Method::Rvo,
        Method::Hrvo,
        Method::Orca,
        Method::Vs,
        Method::Ia,
    ];

    /// The method called `name` (`"vo" "rvo" "hrvo" "orca" "vs" "ia"`).
    ///
    /// ```
    /// use iavoid::method::Method;
    /// assert_eq!(Method::parse("orca").unwrap(), Method::Orca);
    /// assert!(Method::parse("rrt").is_err());
    /// ```
    pub fn parse(name: &str) -> Result<Method, InvalidArgument> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| {
                InvalidArgument::new(
                    "method",
                    format!("unknown method {name:?}; expected one of vo, rvo, hrvo, orca, vs, ia"),
                )
            })
    }

    /// The method's name.
    pub fn name(self) -> &'static str {
        match self {
            Method::Vo => "vo",
            Method::Rvo => "rvo",
            Method::Hrvo => "hrvo",
            Method::Orca => "orca",
            Method::Vs => "vs",
            Method::Ia => "ia",
        }
    }

    /// The parameter names the method accepts.
    ///
    /// ```
    /// use iavoid::method::Method;
    /// assert!(Method::Orca.param_names().contains(&"time_horizon"));
    /// ```
    pub fn param_names(self) -> &'static [&'static str] {
        match self {
            Method::Vo | Method::Rvo | Method::Hrvo => VoParams::names(),
            Method::Orca => OrcaParams::names(),
            Method::Vs => VsParams::names(),
            Method::Ia => IaParams::names(),
        }
    }

    /// Whether the method exists in dimension `d`. The thesis has no 3D RVO
    /// or HRVO (its code ran them as VO), so they are 2D only here.
    ///
    /// ```
    /// use iavoid::method::Method;
    /// assert!(Method::Orca.supports_dim(3));
    /// assert!(!Method::Hrvo.supports_dim(3));
    /// ```
    pub fn supports_dim(self, d: usize) -> bool {
        match self {
            Method::Rvo | Method::Hrvo => d == 2,
            _ => d == 2 || d == 3,
        }
    }
}

/// A method with its parameters set.
#[derive(Clone, Debug, PartialEq)]
pub enum Solver {
    /// VO, RVO or HRVO (the kind is in the parameters).
    Vo(VoParams),
    /// ORCA.
    Orca(OrcaParams),
    /// Vector Sharing.
    Vs(VsParams),
    /// Interval Avoidance.
    Ia(IaParams),
}

fn configured<P: Params>(mut p: P, params: &[(String, ParamValue)]) -> Result<P, InvalidArgument> {
    for (name, value) in params {
        if !P::names().contains(&name.as_str()) {
            return Err(InvalidArgument::new(
                name.clone(),
                format!("unknown parameter; this method accepts {:?}", P::names()),
            ));
        }
        p.set(name, value)?;
    }
    Ok(p)
}

impl Solver {
    /// Configure `method` from named parameters (defaults for the rest).
    /// Names a method does not accept are errors, so typos never pass silently.
    ///
    /// ```
    /// use iavoid::method::{Method, Solver};
    /// use iavoid::params::ParamValue;
    /// let s = Solver::new(Method::Orca, &[("time_horizon".into(), ParamValue::Float(5.0))]);
    /// assert!(s.is_ok());
    /// let bad = Solver::new(Method::Orca, &[("horizon".into(), ParamValue::Float(5.0))]);
    /// assert_eq!(bad.unwrap_err().name, "horizon");
    /// ```
    pub fn new(method: Method, params: &[(String, ParamValue)]) -> Result<Solver, InvalidArgument> {
        // VO, RVO and HRVO share one parameter set; only the apex differs.
        #[allow(clippy::needless_update)] // VoParams grows other fields
        let vo = |kind| VoParams {
            kind,
            ..VoParams::default()
        };
        Ok(match method {
            Method::Vo => Solver::Vo(configured(vo(ConeKind::Vo), params)?),
            Method::Rvo => Solver::Vo(configured(vo(ConeKind::Rvo), params)?),
            Method::Hrvo => Solver::Vo(configured(vo(ConeKind::Hrvo), params)?),
            Method::Orca => Solver::Orca(configured(OrcaParams::default(), params)?),
            Method::Vs => Solver::Vs(configured(VsParams::default(), params)?),
            Method::Ia => Solver::Ia(configured(IaParams::default(), params)?),
        })
    }

    /// Before one agent's decision in a world step: hands the neighbours'
    /// preferred velocities (`found`: `(distance², j)` of the neighbour
    /// search; `prefs`: the world's flat preferred velocities, agent `j` at
    /// `first + j`) to the VO family's scratch when HRVO's library variant
    /// reads them (`hrvo_variant = "snape"`); otherwise does nothing.
    pub(crate) fn note_neighbor_prefs<const D: usize>(
        &self,
        found: &[(f64, u32)],
        prefs: &[f64],
        first: usize,
        scratch: &mut VoScratch,
    ) {
        if let Solver::Vo(p) = self {
            crate::vo::note_neighbor_prefs::<D>(p, found, prefs, first, scratch);
        }
    }

    /// Whether the solver reads interval boxes (IA) rather than midpoints.
    pub fn uses_boxes(&self) -> bool {
        matches!(self, Solver::Ia(_))
    }

    /// The weight `f` of a neighbour's radius in what a point method keeps
    /// clear (`r_i + f·r_j`: VS's safety factor, 1 for the VO family and
    /// ORCA); `None` for IA, which reads boxes (see
    /// [`crate::obstacle_features::grow_for_statics`]).
    ///
    /// ```
    /// use iavoid::method::{Method, Solver};
    /// assert_eq!(Solver::new(Method::Orca, &[]).unwrap().radius_weight(), Some(1.0));
    /// assert_eq!(Solver::new(Method::Ia, &[]).unwrap().radius_weight(), None);
    /// ```
    pub fn radius_weight(&self) -> Option<f64> {
        match self {
            Solver::Ia(_) => None,
            Solver::Vs(p) => Some(p.core.safety_factor),
            Solver::Vo(_) | Solver::Orca(_) => Some(1.0),
        }
    }
}
