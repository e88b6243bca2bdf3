//! From a loaded scenario to everything a case needs, resolved once: the controller (the
//! paper's loop from [`super::design`]), the nominal environment, the control rate, the
//! requirement and limits, the parameter table and the number of cases.

use super::admittance::AdmittanceModel;
use super::design::paper_loop;
use super::metrics::Limits;
use super::params::{CaseParams, Parameter, PerParameter};
use crate::control::external::ExternalSpec;
use crate::control::{AdmittanceConfig, Approach, ControllerKind, ImpedanceConfig};
use crate::lti::{parse_tf, Tf};
use crate::robust::cover::{Cover, EnvironmentBox, Uncertainty};
use crate::robust::envelope::{SearchRanges, Theory};
use crate::robust::requirement::Requirement;
use crate::robust::sampled::{ControlLoop, Sampling};
use crate::robust::{Design, Environment};
use crate::scenario::{
    case_rng, locate, ControllerSpec, Loaded, Param, RequirementSpec, ScenarioError,
};
use crate::sim::PhysicsSpec;
use nalgebra::{Isometry3, Point3, Vector3};

/// A scenario ready to run.
#[derive(Clone)]
pub struct Plan {
    /// The scenario and its arm.
    pub loaded: Loaded,
    /// When every case's controller runs: the physics step, the steps per control period,
    /// the delay.
    pub rates: Rates,
    /// The paper's force loop, which its controller, the linear prediction and the
    /// sampled-data analysis read: `G`, `H(s)` and its discretisation, at [`Self::rates`].
    /// `None` for a controller the linear theory cannot model.
    pub control: Option<ControlLoop>,
    /// The controller every case runs an instance of (the paper's reads its loop from
    /// [`Self::control`]).
    pub controller: ControllerKind,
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
    /// The theory each case is judged against; `None` for a controller it cannot model.
    pub theory: Option<Theory>,
    /// The linear loop of an admittance controller on the position interface, which each
    /// case is predicted with; `None` for the other controllers.
    pub admittance: Option<AdmittanceModel>,
    /// The limits each case is judged against.
    pub limits: Limits,
}

/// An error at a field of the scenario.
pub(super) fn at(loaded: &Loaded, field: &str, message: String) -> ScenarioError {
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

/// When a plan's controllers run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates {
    /// The physics step, s.
    pub dt: f64,
    /// Physics steps per control period.
    pub period_steps: usize,
    /// One control period of delay between measurement and command.
    pub delay: bool,
}

impl Rates {
    /// The control period, s.
    pub fn period(&self) -> f64 {
        self.dt * self.period_steps as f64
    }
}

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
        .control_rate()
        .map_or(1, |r| (1.0 / (r.0 * dt)).round() as usize);
    (steps, dt * steps as f64)
}

/// What a cover must cover: the box around the nominal, seen through the hold (half a
/// control period) and the scenario's one-period delay when it has one.
pub fn uncertainty(loaded: &Loaded) -> Uncertainty {
    let (_, period) = control_period(loaded);
    let delayed = if loaded.scenario.controller.delay() {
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
        Parameter::ForceGainError => s.controller.force_gain_error().0.clone(),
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
        let (period_steps, _) = control_period(&loaded);
        let dt = s.dt();
        let rates = Rates {
            dt,
            period_steps,
            delay: s.controller.delay(),
        };
        let params = param_table(&loaded);
        let grid_sizes = params.map(|p| p.grid().map_or(1, |g| g.len()));
        let cases = (s.monte_carlo.cases).unwrap_or(grid_sizes.iter().map(|(_, n)| n).product());
        let centre = CaseParams::from_fn(|p| params[p].centre());
        let (controller, paper) = match &s.controller {
            ControllerSpec::TargetDynamics(td) => {
                let paper = paper_loop(&loaded, td, nominal, rates, &centre)?;
                let kind = ControllerKind::TargetDynamics {
                    posture: td.posture,
                };
                (kind, Some(paper))
            }
            ControllerSpec::CartesianImpedance(c) => {
                let damping = |d: Option<crate::scenario::Positive>, k: f64| {
                    d.map_or(2.0 * k.sqrt(), |d| d.0)
                };
                let k_ns = c.nullspace_stiffness.0;
                let cfg = ImpedanceConfig {
                    translational_stiffness: c.translational_stiffness.0,
                    rotational_stiffness: c.rotational_stiffness.0,
                    translational_damping: damping(
                        c.translational_damping,
                        c.translational_stiffness.0,
                    ),
                    rotational_damping: damping(c.rotational_damping, c.rotational_stiffness.0),
                    force_feedforward: c.force_feedforward,
                    nullspace: (k_ns, 2.0 * k_ns.sqrt()),
                };
                (ControllerKind::Impedance(cfg), None)
            }
            ControllerSpec::Admittance(a) => {
                // six values each: checked at load
                let six = |v: &[f64]| std::array::from_fn(|i| v[i]);
                let cfg = AdmittanceConfig {
                    mass: six(&a.mass),
                    damping_ratio: six(&a.damping_ratio),
                    stiffness: six(&a.stiffness),
                    selected_axes: std::array::from_fn(|i| a.selected_axes[i]),
                    joint_damping: a.joint_damping,
                    filter_coefficient: a.filter_coefficient,
                    alpha: a.alpha,
                };
                (ControllerKind::Admittance(cfg), None)
            }
            ControllerSpec::External(ext) => {
                let dir = loaded
                    .path
                    .parent()
                    .filter(|d| !d.as_os_str().is_empty())
                    .unwrap_or(std::path::Path::new("."))
                    .to_path_buf();
                let spec = ExternalSpec::new(
                    ext.command.clone(),
                    dir.clone(),
                    (ext.step_timeout.0, ext.start_timeout.0),
                    &loaded.arm,
                    &dir.join(&s.arm.urdf),
                    rates.period(),
                    s.arm.interface,
                );
                (ControllerKind::External(spec), None)
            }
        };
        let (control, theory, design, weights, cover) = match paper {
            Some(p) => (
                Some(p.control),
                Some(p.theory),
                p.design,
                p.weights,
                p.cover,
            ),
            None => (None, None, None, None, None),
        };
        let limits = Limits::new(
            s.thresholds.clone(),
            requirement(&loaded, weights.as_ref())?,
            &s.task,
        );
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
        let admittance = match &controller {
            ControllerKind::Admittance(cfg) => AdmittanceModel::new(
                cfg,
                s.arm.interface,
                &loaded.arm,
                &s.arm.q0,
                &outward,
                s.environment.surface.gap.0,
            ),
            _ => None,
        };
        Ok(Self {
            theory,
            admittance,
            rates,
            control,
            controller,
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
    pub fn sampling(&self, params: &CaseParams) -> Option<Sampling> {
        let r = &self.rates;
        let sensor = params.sensor_model(r.dt, 0.0).lag(r.period_steps);
        Some(Sampling {
            sensor,
            ..self.theory.as_ref()?.sampling
        })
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
        fine.rates.dt = dt;
        fine.rates.period_steps *= factor;
        if let Some(c) = fine.control.as_mut() {
            c.dt = dt;
            c.period_steps = fine.rates.period_steps;
        }
        fine.physics.dt = dt;
        fine.physics.sensor_every *= factor;
        // the reruns' stderr would overwrite the cases' own logs
        if let ControllerKind::External(spec) = &mut fine.controller {
            spec.log_dir = None;
        }
        fine
    }

    /// The same plan with another controller in every case. The linear theory models
    /// only the built-in controllers' loops, so the plan keeps no loop and no theory: the
    /// cases' theory columns read n/a. The scenario's limits and requirement stay.
    pub fn with_controller(mut self, controller: ControllerKind) -> Self {
        self.controller = controller;
        self.control = None;
        self.theory = None;
        self.admittance = None;
        self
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
