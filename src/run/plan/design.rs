//! The paper's controller resolved from a scenario: `G(s)` (eq 2), the compensator `H(s)`
//! given or synthesised by the modified problem (section 5) with its weights and the
//! cover of `W2`, its discretisation at the control period, and the theory of the loop.

use super::environment::uncertainty;
use super::field::at;
use super::params::CaseParams;
use super::rates::Rates;
use crate::lti::{parse_tf, Method, Tf};
use crate::robust::cover::{cover, Cover, Uncertainty};
use crate::robust::envelope::Theory;
use crate::robust::sampled::ControlLoop;
use crate::robust::{synthesize, Design, Environment, Problem, Route, TargetDynamics};
use crate::scenario::{
    CompensatorSpec, Discretization, Loaded, Positive, ScenarioError, TargetDynamicsSpec,
    WeightSpec,
};
use num_complex::Complex64;

const COMPENSATOR: &str = "controller.compensator";

/// The paper's controller of the scenario, or an error at its `controller` when the
/// scenario runs another.
pub fn target_dynamics<'a>(
    loaded: &'a Loaded,
    needed_by: &str,
) -> Result<&'a TargetDynamicsSpec, ScenarioError> {
    loaded.scenario.controller.target_dynamics().ok_or_else(|| {
        at(
            loaded,
            "controller",
            format!("{needed_by} needs the paper's controller (TargetDynamics), not this one"),
        )
    })
}

/// `G(s) = s^2 + K_v s + K_p` of the paper's controller.
fn target(c: &TargetDynamicsSpec) -> TargetDynamics {
    TargetDynamics {
        kp: c.kp.0,
        kv: c.kv.0,
    }
}

/// A synthesis without its `W2`: the performance weight, the roll-off and the route.
pub struct Synthesis {
    /// `W1`.
    pub w1: Tf,
    /// Roll-off time constant, s.
    pub tau: f64,
    /// Exact or the paper's.
    pub route: Route,
}

impl Synthesis {
    fn of(
        loaded: &Loaded,
        w1: &str,
        tau: Positive,
        paper_route: bool,
    ) -> Result<Self, ScenarioError> {
        Ok(Self {
            w1: parse_field(loaded, "w1", w1)?,
            tau: tau.0,
            route: if paper_route {
                Route::Paper { cancel_tol: 0.02 }
            } else {
                Route::Exact
            },
        })
    }

    /// The design problem with `w2` for `env` and `g`.
    pub fn problem(&self, w2: Tf, env: Environment, g: TargetDynamics) -> Problem {
        Problem {
            w1: self.w1.clone(),
            w2,
            env,
            g,
            tau: self.tau,
        }
    }
}

fn parse_field(loaded: &Loaded, name: &str, text: &str) -> Result<Tf, ScenarioError> {
    parse_tf(text).map_err(|e| {
        at(
            loaded,
            &format!("{COMPENSATOR}.{name}"),
            format!("{}: {}", e.quoted(), e.at_column()),
        )
    })
}

/// A compensator given as zeros and poles; complex roots must come in conjugate pairs.
fn zpk(
    loaded: &Loaded,
    gain: f64,
    zeros: &[(f64, f64)],
    poles: &[(f64, f64)],
) -> Result<Tf, ScenarioError> {
    let c = |v: &[(f64, f64)]| {
        v.iter()
            .map(|&(re, im)| Complex64::new(re, im))
            .collect::<Vec<_>>()
    };
    let (z, p) = (c(zeros), c(poles));
    for (name, roots) in [("zeros", &z), ("poles", &p)] {
        let symmetric = roots.iter().all(|r| {
            r.im == 0.0
                || roots
                    .iter()
                    .any(|q| (q - r.conj()).norm() <= 1e-12 * r.norm())
        });
        if !symmetric || roots.iter().any(|r| !r.re.is_finite() || !r.im.is_finite()) {
            return Err(at(
                loaded,
                &format!("{COMPENSATOR}.Zpk.{name}"),
                "complex roots must come with their conjugates".into(),
            ));
        }
    }
    Ok(Tf::new(gain, z, p))
}

/// What a compensator section resolves to: `H`, the design with its weights when `H` is
/// synthesised (paper section 5), and the cover when `W2` is one.
type Resolved = (Tf, Option<(Design, (Tf, Tf))>, Option<Cover>);

/// What `testbench cover` needs from a scenario: its box and nominal, the order and
/// margin (the command's, else the scenario's `Cover`, else order 2 and margin 1), and the
/// rest of its synthesis problem when it synthesises `H`.
pub struct CoverRequest {
    /// The box the ranges span, around the design's nominal, seen through the controller's
    /// hold and delay.
    pub uncertainty: Uncertainty,
    /// Order of the weight.
    pub order: usize,
    /// Margin of the weight over the box's relative error.
    pub margin: f64,
    /// `G(s)`.
    pub target: TargetDynamics,
    /// The scenario's synthesis, when it synthesises `H`.
    pub synthesis: Option<Synthesis>,
}

impl CoverRequest {
    /// Reads the request from a scenario.
    pub fn new(
        loaded: &Loaded,
        order: Option<usize>,
        margin: Option<f64>,
    ) -> Result<Self, ScenarioError> {
        let (mut spec, mut synthesis) = (None, None);
        let td = target_dynamics(loaded, "a cover")?;
        if let CompensatorSpec::Synthesize {
            w1,
            w2,
            tau,
            paper_route,
        } = &td.compensator
        {
            if let WeightSpec::Cover(c) = w2 {
                spec = Some(*c);
            }
            synthesis = Some(Synthesis::of(loaded, w1, *tau, *paper_route)?);
        }
        Ok(Self {
            uncertainty: uncertainty(loaded),
            target: target(td),
            order: order.or(spec.map(|c| c.order)).unwrap_or(2),
            margin: margin.or(spec.map(|c| c.margin)).unwrap_or(1.0),
            synthesis,
        })
    }
}

fn weight(loaded: &Loaded, spec: &WeightSpec) -> Result<(Tf, Option<Cover>), ScenarioError> {
    match spec {
        WeightSpec::Text(text) => Ok((parse_field(loaded, "w2", text)?, None)),
        WeightSpec::Cover(c) => {
            let fit = cover(&uncertainty(loaded), c.order, c.margin)
                .map_err(|e| at(loaded, &format!("{COMPENSATOR}.w2"), e.to_string()))?;
            Ok((fit.w2.clone(), Some(fit)))
        }
    }
}

fn compensator(
    loaded: &Loaded,
    td: &TargetDynamicsSpec,
    nominal: Environment,
) -> Result<Resolved, ScenarioError> {
    let target = target(td);
    let integral = |ki: f64| Tf::new(ki, vec![], vec![Complex64::new(0.0, 0.0)]);
    let h = match &td.compensator {
        CompensatorSpec::Synthesize {
            w1,
            w2,
            tau,
            paper_route,
        } => {
            let (w2, cover) = weight(loaded, w2)?;
            let synthesis = Synthesis::of(loaded, w1, *tau, *paper_route)?;
            let problem = synthesis.problem(w2, nominal, target);
            let d = synthesize(&problem, synthesis.route)
                .map_err(|e| at(loaded, COMPENSATOR, e.to_string()))?;
            return Ok((d.h.clone(), Some((d, (problem.w1, problem.w2))), cover));
        }
        CompensatorSpec::Zpk { gain, zeros, poles } => zpk(loaded, *gain, zeros, poles)?,
        CompensatorSpec::Tf(text) => parse_field(loaded, "Tf", text)?,
        CompensatorSpec::Integral(ki) => integral(*ki),
        CompensatorSpec::Pi { kp, ki } => Tf::constant(*kp).add(&integral(*ki)),
        CompensatorSpec::None => Tf::constant(0.0),
    };
    Ok((h, None, None))
}

/// The discretisation of `H` at the control period `period`.
fn method(loaded: &Loaded, td: &TargetDynamicsSpec, period: f64) -> Result<Method, ScenarioError> {
    Ok(match td.discretization {
        Discretization::Tustin => Method::Tustin { prewarp: None },
        Discretization::TustinPrewarp(w) => {
            let nyquist = std::f64::consts::PI / period;
            if !(w > 0.0 && w < nyquist) {
                return Err(at(
                    loaded,
                    "controller.discretization",
                    format!(
                        "prewarp frequency {w} rad/s must be in (0, {nyquist:.1}) (the Nyquist frequency)"
                    ),
                ));
            }
            Method::Tustin { prewarp: Some(w) }
        }
        Discretization::Matched => Method::Matched,
    })
}

/// The paper's loop beside its force loop: the theory of it, and the design when `H` is
/// synthesised.
#[derive(Clone)]
pub struct PaperLoop {
    /// What the linear theory judges each case by: `G`, `H`, the nominal, `W2` and the
    /// sampling.
    pub theory: Theory,
    /// The synthesis report, when `H` was synthesised.
    pub design: Option<Design>,
    /// The design's weights `(W1, W2)`, when `H` was synthesised.
    pub weights: Option<(Tf, Tf)>,
    /// How `W2` covers the scenario's environment box, when the scenario asks for a cover.
    pub cover: Option<Cover>,
}

/// The paper's controller resolved: its force loop, and the theory and design of it, for
/// the design's `nominal` environment on an arm of apparent mass `arm_mass` along the
/// normal.
pub(super) fn paper_loop(
    loaded: &Loaded,
    td: &TargetDynamicsSpec,
    (nominal, arm_mass): (Environment, f64),
    rates: Rates,
    centre: &CaseParams,
) -> Result<(ControlLoop, PaperLoop), ScenarioError> {
    let target = target(td);
    let (compensator, design, cover) = compensator(loaded, td, nominal)?;
    if !compensator.is_proper() {
        return Err(at(
            loaded,
            COMPENSATOR,
            format!("the compensator {compensator} is not proper: it cannot run as a filter"),
        ));
    }
    let method = method(loaded, td, rates.period())?;
    let (design, weights) = design.unzip();
    let control = ControlLoop {
        target,
        compensator,
        method,
        dt: rates.dt,
        period_steps: rates.period_steps,
        delay: rates.delay,
    };
    let theory = Theory {
        nominal,
        g: target,
        h: control.compensator.clone(),
        w2: weights.as_ref().map(|(_, w2)| w2.clone()),
        sampling: control.sampling(
            centre.sensor_model(rates.dt, 0.0).lag(rates.period_steps),
            arm_mass,
        ),
    };
    Ok((
        control,
        PaperLoop {
            theory,
            design,
            weights,
            cover,
        },
    ))
}
