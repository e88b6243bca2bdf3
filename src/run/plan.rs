//! From a loaded scenario to everything a case needs, resolved once: the compensator
//! (synthesised here when the scenario asks), its weights, the nominal environment, the
//! control rate and discretisation, the parameter table and the number of cases.

use super::metrics::Limits;
use super::params::{CaseParams, Parameter, PerParameter};
use crate::control::Approach;
use crate::lti::{parse_tf, Method, Tf};
use crate::robust::cover::{cover, Cover, EnvironmentBox, Uncertainty};
use crate::robust::envelope::{SearchRanges, Theory};
use crate::robust::requirement::Requirement;
use crate::robust::sampled::{ControlLoop, Sampling};
use crate::robust::{synthesize, Design, Environment, Problem, Route, TargetDynamics};
use crate::scenario::{
    case_rng, locate, CompensatorSpec, Discretization, Loaded, Param, Positive, RequirementSpec,
    ScenarioError, WeightSpec,
};
use crate::sim::PhysicsSpec;
use nalgebra::{Isometry3, Point3, Vector3};
use num_complex::Complex64;

/// A scenario ready to run.
#[derive(Clone)]
pub struct Plan {
    /// The scenario and its arm.
    pub loaded: Loaded,
    /// The force loop every case's controller runs, its linear prediction and the
    /// sampled-data analysis read: `G`, `H(s)` and its discretisation, the rates, the delay.
    pub control: ControlLoop,
    /// The physics settings of every case's world. `physics.sensor_every` is 1, or the
    /// factor a run's step check ([`Plan::refined`]) divides the scenario's step by: the
    /// force sensor samples at the scenario's step whatever the physics step.
    pub physics: PhysicsSpec,
    /// The guarded approach every case's controller runs before contact.
    pub approach: Approach,
    /// The outward unit normal of the untilted surface.
    pub outward: Vector3<f64>,
    /// The tool's farthest point along the inward normal at `q0`, where each case's
    /// surface is placed from.
    pub tool_support: Point3<f64>,
    /// The synthesis report, when `H` was synthesised.
    pub design: Option<Design>,
    /// The design's weights `(W1, W2)`, when `H` was synthesised.
    pub weights: Option<(Tf, Tf)>,
    /// How `W2` covers the scenario's environment box, when the scenario asks for a cover.
    pub cover: Option<Cover>,
    /// The design's nominal environment.
    pub nominal: Environment,
    /// Number of cases.
    pub cases: usize,
    /// The uncertain parameters.
    pub params: PerParameter<Param>,
    /// Grid sizes of the parameters (1 for random or fixed ones).
    pub grid_sizes: PerParameter<usize>,
    /// The theory each case is judged against.
    pub theory: Theory,
    /// The limits each case is judged against.
    pub limits: Limits,
}

/// An error at a field of the scenario.
fn at(loaded: &Loaded, field: &str, message: String) -> ScenarioError {
    ScenarioError {
        file: loaded.path.display().to_string(),
        position: locate(&loaded.text, field),
        path: field.to_string(),
        message,
    }
}

/// The nominal environment: the scenario's, or the centre of each parameter's range.
fn nominal(loaded: &Loaded) -> Environment {
    let env = &loaded.scenario.environment;
    match env.nominal {
        Some(n) => Environment {
            mass: n.mass.0,
            damping: n.damping.0,
            stiffness: n.stiffness.0,
        },
        None => Environment {
            mass: env.mass.0.centre(),
            damping: env.damping.0.centre(),
            stiffness: env.stiffness.0.centre(),
        },
    }
}

const COMPENSATOR: &str = "controller.compensator";

/// `G(s) = s^2 + K_v s + K_p` of the scenario's controller.
fn target(loaded: &Loaded) -> TargetDynamics {
    let c = &loaded.scenario.controller;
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
            format!("\"{text}\": {}", e.at_column()),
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

/// The box of environments the scenario's stiffness, damping and mass ranges span (finite:
/// the scenario's validation refuses ranges that reach below zero or infinity).
pub(super) fn environment_box(loaded: &Loaded) -> EnvironmentBox {
    let env = &loaded.scenario.environment;
    EnvironmentBox {
        stiffness: env.stiffness.0.range(),
        damping: env.damping.0.range(),
        mass: env.mass.0.range(),
    }
}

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
        if let CompensatorSpec::Synthesize {
            w1,
            w2,
            tau,
            paper_route,
        } = &loaded.scenario.controller.compensator
        {
            if let WeightSpec::Cover(c) = w2 {
                spec = Some(*c);
            }
            synthesis = Some(Synthesis::of(loaded, w1, *tau, *paper_route)?);
        }
        Ok(Self {
            uncertainty: uncertainty(loaded),
            target: target(loaded),
            order: order.or(spec.map(|c| c.order)).unwrap_or(2),
            margin: margin.or(spec.map(|c| c.margin)).unwrap_or(1.0),
            synthesis,
        })
    }
}

/// The tool's farthest point along `inward` at `q0`: of its contact shapes, or its frame
/// when it has none.
fn tool_support(loaded: &Loaded, inward: Vector3<f64>) -> Point3<f64> {
    let arm = &loaded.arm;
    let frames = arm.frames(&loaded.scenario.arm.q0);
    let carrier = arm
        .tool
        .body
        .map_or(Isometry3::identity(), |b| frames.world_from_body[b]);
    arm.contact_shapes()
        .into_iter()
        .map(|sh| carrier * sh.support(&(carrier.rotation.inverse() * inward)))
        .max_by(|a, b| a.coords.dot(&inward).total_cmp(&b.coords.dot(&inward)))
        .unwrap_or_else(|| frames.world_from_tool.translation.vector.into())
}

/// The control period: the physics step times the steps per control period.
fn control_period(loaded: &Loaded) -> (usize, f64) {
    let s = &loaded.scenario;
    let dt = s.dt();
    let steps = s
        .controller
        .control_rate
        .map_or(1, |r| (1.0 / (r.0 * dt)).round() as usize);
    (steps, dt * steps as f64)
}

/// What a cover must cover: the box around the nominal, seen through the hold (half a
/// control period) and the scenario's one-period delay when it has one.
pub fn uncertainty(loaded: &Loaded) -> Uncertainty {
    let (_, period) = control_period(loaded);
    let delayed = if loaded.scenario.controller.delay {
        period
    } else {
        0.0
    };
    Uncertainty {
        bx: environment_box(loaded),
        nominal: nominal(loaded),
        delay: 0.5 * period + delayed,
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
    nominal: Environment,
    target: TargetDynamics,
) -> Result<Resolved, ScenarioError> {
    let integral = |ki: f64| Tf::new(ki, vec![], vec![Complex64::new(0.0, 0.0)]);
    let h = match &loaded.scenario.controller.compensator {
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
fn method(loaded: &Loaded, period: f64) -> Result<Method, ScenarioError> {
    Ok(match loaded.scenario.controller.discretization {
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

const REQUIREMENT: &str = "thresholds.requirement";

/// The requirement the scenario states, if it does: from the design's `W1` or from a
/// weight of its own, for the force profile's last step.
fn requirement(
    loaded: &Loaded,
    weights: Option<&(Tf, Tf)>,
) -> Result<Option<Requirement>, ScenarioError> {
    let s = &loaded.scenario;
    let w1 = match &s.thresholds.requirement {
        None => return Ok(None),
        Some(RequirementSpec::FromDesign) => match weights {
            Some((w1, _)) => w1.clone(),
            None => {
                return Err(at(
                    loaded,
                    REQUIREMENT,
                    "FromDesign needs a synthesised compensator (its W1); name the weight with W1(\"...\")".into(),
                ))
            }
        },
        Some(RequirementSpec::W1(text)) => parse_tf(text).map_err(|e| {
            at(loaded, REQUIREMENT, format!("\"{text}\": {}", e.at_column()))
        })?,
    };
    let th = &s.thresholds;
    for (name, given) in [
        ("steady_state", th.steady_state),
        ("settle_time", th.settle_time),
        ("force_rms", th.force_rms),
    ] {
        if given.is_some() {
            return Err(at(
                loaded,
                &format!("thresholds.{name}"),
                "set by thresholds.requirement: give one or the other".into(),
            ));
        }
    }
    if s.task.evaluate_from.0 < s.task.force.last_change() {
        return Err(at(
            loaded,
            "task.evaluate_from",
            format!(
                "the requirement judges the response to the last force change, at {} s after contact: the window must not start before it",
                s.task.force.last_change()
            ),
        ));
    }
    let band = s.task.settle_band.0;
    let r = Requirement::from_weight(&w1, s.task.force.last_step_size(), band)
        .map_err(|e| at(loaded, REQUIREMENT, e.to_string()))?;
    let change = s.task.force.last_change();
    if s.task.duration.0 <= change + r.settle_time {
        return Err(at(
            loaded,
            "task.duration",
            format!(
                "the requirement lets the force settle until {} s after the last change, which comes {change} s after contact: a run of {} s ends before a case could settle",
                crate::run::short(r.settle_time),
                s.task.duration.0
            ),
        ));
    }
    Ok(Some(r))
}

/// The scenario's uncertain parameters, each from its field. A sensor without a filter
/// has an infinite cut-off.
fn param_table(loaded: &Loaded) -> PerParameter<Param> {
    let s = &loaded.scenario;
    let env = &s.environment;
    PerParameter::from_fn(|p| match p {
        Parameter::Stiffness => env.stiffness.0.clone(),
        Parameter::Damping => env.damping.0.clone(),
        Parameter::Mass => env.mass.0.clone(),
        Parameter::Friction => env.friction.0.clone(),
        Parameter::SurfaceOffset => env.surface.offset.0.clone(),
        Parameter::SurfaceTilt => env.surface.tilt.0.clone(),
        Parameter::MassError => s.arm.mass_error.0.clone(),
        Parameter::ForceGainError => s.controller.force_gain_error.0.clone(),
        Parameter::SensorBias => s.sensor.bias.0.clone(),
        Parameter::SensorNoiseStd => s.sensor.noise_std.0.clone(),
        Parameter::SensorCutoffHz => {
            (s.sensor.cutoff_hz.as_ref()).map_or(Param::Fixed(f64::INFINITY), |c| c.0.clone())
        }
    })
}

impl Plan {
    /// Resolves the scenario; design errors are scenario errors at the compensator.
    pub fn new(loaded: Loaded) -> Result<Self, ScenarioError> {
        let s = &loaded.scenario;
        let nominal = nominal(&loaded);
        let target = target(&loaded);
        let (compensator, design, cover) = compensator(&loaded, nominal, target)?;
        if !compensator.is_proper() {
            return Err(at(
                &loaded,
                COMPENSATOR,
                format!("the compensator {compensator} is not proper: it cannot run as a filter"),
            ));
        }
        let (period_steps, period) = control_period(&loaded);
        let dt = s.dt();
        let method = method(&loaded, period)?;
        let params = param_table(&loaded);
        let grid_sizes = params.map(|p| p.grid().map_or(1, |g| g.len()));
        let cases = (s.monte_carlo.cases).unwrap_or(grid_sizes.iter().map(|(_, n)| n).product());
        let (design, weights) = design.unzip();
        let limits = Limits::new(
            s.thresholds.clone(),
            requirement(&loaded, weights.as_ref())?,
            &s.task,
        );
        let centre = CaseParams::from_fn(|p| params[p].centre());
        let control = ControlLoop {
            target,
            compensator,
            method,
            dt,
            period_steps,
            delay: s.controller.delay,
        };
        let theory = Theory {
            nominal,
            g: target,
            h: control.compensator.clone(),
            w2: weights.as_ref().map(|(_, w2)| w2.clone()),
            sampling: control.sampling(centre.sensor_model(dt, 0.0).lag(period_steps)),
        };
        let physics = PhysicsSpec {
            dt,
            integrator: s.task.integrator,
            actuators: s.arm.actuators,
            mesh_contact: s.arm.mesh_contact,
            sensor_every: 1,
            ..PhysicsSpec::default()
        };
        let approach = Approach {
            distance: (s.environment.surface.gap.0 - s.task.approach.margin).max(0.0),
            duration: s.task.approach.duration,
            speed: s.task.approach.speed,
        };
        let outward = Vector3::from(s.environment.surface.normal.0).normalize();
        let tool_support = tool_support(&loaded, -outward);
        Ok(Self {
            theory,
            control,
            physics,
            approach,
            outward,
            tool_support,
            design,
            weights,
            cover,
            nominal,
            cases,
            params,
            grid_sizes,
            limits,
            loaded,
        })
    }

    /// The sampled parameters of case `index`. Grid parameters take the case's position in
    /// the full factorial (mixed radix, first parameter fastest); the others are drawn
    /// from the case's own generator.
    pub fn case_params(&self, index: usize) -> CaseParams {
        let mut rng = case_rng(self.loaded.scenario.monte_carlo.seed, index);
        let mut rest = index;
        CaseParams::from_fn(|p| {
            let size = self.grid_sizes[p];
            let k = rest % size;
            rest /= size;
            self.params[p].sample(&mut rng, k)
        })
    }

    /// How the controller samples case `params`' loop: the plan's rate, discretisation and
    /// delay, with the case's own force-gain error and sensor filter.
    pub fn sampling(&self, params: &CaseParams) -> Sampling {
        let c = &self.control;
        let sensor = params.sensor_model(c.dt, 0.0).lag(c.period_steps);
        Sampling {
            sensor,
            ..self.theory.sampling
        }
    }

    /// The nominal case: every parameter at the centre of its range.
    pub fn nominal_params(&self) -> CaseParams {
        CaseParams::from_fn(|p| self.params[p].centre())
    }

    /// The seed of case `index`'s own randomness (sensor noise).
    pub fn case_seed(&self, index: usize) -> u64 {
        self.loaded
            .scenario
            .monte_carlo
            .seed
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ index as u64
    }

    /// The same plan with a physics step `factor` times finer: the same cases, controller
    /// and control period (`factor` times as many physics steps to it), and the same force
    /// sensor, which keeps sampling at the scenario's step. For the step check
    /// ([`super::StepCheck`]).
    pub fn refined(&self, factor: usize) -> Self {
        let mut fine = self.clone();
        let dt = self.loaded.scenario.dt() / factor as f64;
        fine.loaded.scenario.task.dt = Some(crate::scenario::Positive(dt));
        fine.control.dt = dt;
        fine.control.period_steps *= factor;
        fine.physics.dt = dt;
        fine.physics.sensor_every *= factor;
        fine
    }

    /// The stiffness and damping ranges the envelopes are searched over: the sampled
    /// ranges, widened around the nominal ([`SearchRanges::around`]).
    pub fn search_ranges(&self) -> SearchRanges {
        SearchRanges::around(
            &self.nominal,
            self.params[Parameter::Stiffness].range(),
            self.params[Parameter::Damping].range(),
        )
    }
}
