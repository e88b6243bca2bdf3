//! Scenario files (RON): an arm, an uncertain contact environment, a controller, a task,
//! the Monte-Carlo settings and the pass/fail thresholds. Every field is documented in
//! `docs/scenario.md`; unknown fields are rejected; values are checked as they are read,
//! so an error names the file, line, column and field.

mod bare;
mod controller;
mod dist;
mod inputs;
mod load;
mod task;

pub use crate::sim::Integrator;
use crate::sim::Sign;
pub use bare::position;
pub use controller::{
    AdmittanceSpec, CompensatorSpec, ControllerSpec, CoverSpec, Discretization,
    ExternalControllerSpec, FmuControllerSpec, ImpedanceSpec, TargetDynamicsSpec, Timing,
    WeightSpec,
};
pub use dist::{case_rng, Param};
pub use inputs::{content_hash, Input, Role};
pub use load::{from_text, load, locate, locate_offset, Loaded, ScenarioError};
pub use task::{ApproachSpec, ForceProfile, MotionSpec, PathSpec, TaskSpec};

use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// A value the schema rejects, with what was expected (serde reports it at the field).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct InvalidValue(pub String);

/// A scalar checked while reading: positive and finite.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "f64")]
pub struct Positive(pub f64);

/// `v` when it keeps `sign`, or what was expected.
pub fn expect_number(v: f64, sign: Sign) -> Result<f64, InvalidValue> {
    if sign.admits(v) {
        return Ok(v);
    }
    let finite = if v.is_infinite() { " finite" } else { "" };
    Err(InvalidValue(match sign {
        Sign::Positive => format!("expected a{finite} positive number, found {v}"),
        Sign::NonNegative => format!("expected a{finite} number >= 0, found {v}"),
        Sign::Any => format!("expected a finite number, found {v}"),
    }))
}

impl TryFrom<f64> for Positive {
    type Error = InvalidValue;
    fn try_from(v: f64) -> Result<Self, InvalidValue> {
        expect_number(v, Sign::Positive).map(Self)
    }
}

/// A scalar checked while reading: finite and not negative.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "f64")]
pub struct NonNegative(pub f64);

impl TryFrom<f64> for NonNegative {
    type Error = InvalidValue;
    fn try_from(v: f64) -> Result<Self, InvalidValue> {
        expect_number(v, Sign::NonNegative).map(Self)
    }
}

/// Three finite numbers, written `[x, y, z]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Vec<f64>")]
pub struct Vec3(pub [f64; 3]);

impl TryFrom<Vec<f64>> for Vec3 {
    type Error = InvalidValue;
    fn try_from(v: Vec<f64>) -> Result<Self, InvalidValue> {
        match v.as_slice() {
            [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(Self([*x, *y, *z])),
            _ => Err(InvalidValue(format!(
                "expected three finite numbers [x, y, z], found {v:?}"
            ))),
        }
    }
}

macro_rules! checked_param {
    ($name:ident, $sign:expr, $doc:literal) => {
        #[doc = $doc]
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        #[serde(try_from = "Param")]
        pub struct $name(pub Param);

        impl TryFrom<Param> for $name {
            type Error = InvalidValue;
            fn try_from(p: Param) -> Result<Self, InvalidValue> {
                p.validate($sign)?;
                Ok(Self(p))
            }
        }
    };
}

checked_param!(
    PositiveParam,
    Sign::Positive,
    "An uncertain parameter whose values are all positive."
);
checked_param!(
    NonNegativeParam,
    Sign::NonNegative,
    "An uncertain parameter whose values are all >= 0."
);
checked_param!(
    AnyParam,
    Sign::Any,
    "An uncertain parameter (finite, consistent bounds)."
);

fn zero() -> AnyParam {
    AnyParam(Param::Fixed(0.0))
}
fn zero_nn() -> NonNegativeParam {
    NonNegativeParam(Param::Fixed(0.0))
}

/// The whole scenario file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name; the output folder is `out/<name>/`.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// The folder the file's relative paths (the URDF, its packages, the controller
    /// program's working folder) resolve from, itself relative to the file's folder
    /// (default: the file's folder). A search's counterexample, written beside its
    /// results, names the scenario's own folder here.
    #[serde(default)]
    pub folder: Option<PathBuf>,
    /// The robot.
    pub arm: ArmSpec,
    /// The uncertain contact environment and the nominal one the design assumes.
    pub environment: EnvironmentSpec,
    /// The controller under test: the paper's target dynamics and its force
    /// compensator, or the user's program.
    pub controller: ControllerSpec,
    /// What the robot does, and the physics settings.
    pub task: TaskSpec,
    /// Number of cases and the seed.
    pub monte_carlo: MonteCarloSpec,
    /// Pass/fail limits, each optional.
    pub thresholds: Thresholds,
    /// Force-sensor imperfections, each a parameter that may vary across cases.
    #[serde(default)]
    pub sensor: SensorSection,
    /// Which cases go into the recording for the rerun viewer.
    #[serde(default)]
    pub record: RecordSpec,
    /// How the run checks that its verdicts do not depend on the physics step.
    #[serde(default)]
    pub step_check: StepCheckSpec,
}

impl Scenario {
    /// The physics time step, s: `task.dt`, or else the control period. A scenario
    /// without either does not load.
    pub fn dt(&self) -> f64 {
        match (self.task.dt, self.controller.timing().control_rate) {
            (Some(dt), _) => dt.0,
            (None, Some(rate)) => 1.0 / rate.0,
            (None, None) => unreachable!("the loader refuses a scenario with neither"),
        }
    }
}

/// The force sensor's imperfections along the contact normal.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSection {
    /// Constant offset added to the reading, N.
    pub bias: AnyParam,
    /// Standard deviation of white noise added to each sample, N.
    pub noise_std: NonNegativeParam,
    /// Cut-off of a first-order low-pass filter, Hz (none when absent).
    pub cutoff_hz: Option<PositiveParam>,
    /// How often the sensor samples, Hz: a divisor of the physics rate (default: every
    /// physics step). Between samples the reading holds.
    pub rate: Option<Positive>,
}

impl Default for SensorSection {
    fn default() -> Self {
        Self {
            bias: zero(),
            noise_std: zero_nn(),
            cutoff_hz: None,
            rate: None,
        }
    }
}

impl Scenario {
    /// The force sensor's sampling period, s: `sensor.rate`'s, or the physics step.
    pub fn sensor_period(&self) -> f64 {
        self.sensor.rate.map_or_else(|| self.dt(), |r| 1.0 / r.0)
    }
}

/// The robot.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmSpec {
    /// URDF path, relative to the scenario file's folder.
    pub urdf: PathBuf,
    /// The tool link (default: the last link of the chain).
    #[serde(default)]
    pub end_effector: Option<String>,
    /// Positions of movable joints off the chain to the tool (a gripper's fingers), rad
    /// or m, e.g. `{"finger_joint1": 0.02}`; the others are locked at 0 and mimic joints
    /// follow their master.
    #[serde(default)]
    pub locked: std::collections::BTreeMap<String, f64>,
    /// Folders searched for `package://` meshes, relative to the scenario's folder (before
    /// `ROS_PACKAGE_PATH` and `AMENT_PREFIX_PATH`).
    #[serde(default)]
    pub package_paths: Vec<PathBuf>,
    /// Which of the URDF's actuator properties the plant models: torques cut to `<limit
    /// effort>`, speeds over `<limit velocity>` reported, `<dynamics friction>`.
    #[serde(default)]
    pub actuators: crate::sim::Actuators,
    /// What the tool's collision meshes collide as (docs/plant.md).
    #[serde(default)]
    pub mesh_contact: crate::sim::MeshContact,
    /// What the controller commands: `Effort` (joint torques, the default), or targets
    /// for the robot's own joint servo, `Position(bandwidth: Hz, damping_ratio: 1.0)` or
    /// `Velocity(bandwidth: Hz)` (docs/controller.md).
    #[serde(default)]
    pub interface: crate::sim::CommandInterface,
    /// Start configuration, one value per movable joint (rad or m), at rest.
    pub q0: Vec<f64>,
    /// Relative error of the controller's model masses and inertias: `M_hat`, `v_hat` use
    /// `(1 + mass_error)` times the URDF's (the plant keeps the URDF's).
    #[serde(default = "zero")]
    pub mass_error: AnyParam,
}

/// The contact environment `E(s) = M_E s^2 + C_E s + K_E` and its surface.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentSpec {
    /// `K_E`, N/m.
    pub stiffness: PositiveParam,
    /// `C_E`, N s/m.
    pub damping: NonNegativeParam,
    /// `M_E`, kg (the simulated body needs a positive mass).
    pub mass: PositiveParam,
    /// Coulomb friction between tool and surface.
    #[serde(default = "zero_nn")]
    pub friction: NonNegativeParam,
    /// Where the surface is.
    pub surface: SurfaceSpec,
    /// The environment the compensator is designed for (eq 31c); by default the centre of
    /// each parameter's range.
    #[serde(default)]
    pub nominal: Option<NominalSpec>,
}

/// The nominal environment of the design.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NominalSpec {
    /// N/m.
    pub stiffness: Positive,
    /// N s/m.
    pub damping: NonNegative,
    /// kg (0: a pure stiffness, as in the paper).
    pub mass: NonNegative,
}

fn default_normal() -> Vec3 {
    Vec3([0.0, 0.0, 1.0])
}
fn default_tilt_axis() -> Vec3 {
    Vec3([0.0, 1.0, 0.0])
}
fn default_half_extents() -> Vec3 {
    Vec3([0.05, 0.05, 0.02])
}

/// The contact surface, placed relative to the tool at `q0`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceSpec {
    /// Nominal outward normal (from the environment towards the robot), world.
    #[serde(default = "default_normal")]
    pub normal: Vec3,
    /// Nominal distance from the tool's collision shape to the surface along the normal
    /// at `q0`, m.
    pub gap: Positive,
    /// Shift of the surface along the normal, towards the robot, m.
    #[serde(default = "zero")]
    pub offset: AnyParam,
    /// Tilt of the surface about `tilt_axis`, rad.
    #[serde(default = "zero")]
    pub tilt: AnyParam,
    /// Axis of the tilt, world.
    #[serde(default = "default_tilt_axis")]
    pub tilt_axis: Vec3,
    /// Half extents of the contact body's box (tangent, tangent, normal), m.
    #[serde(default = "default_half_extents")]
    pub half_extents: Vec3,
    /// The face's shape: flat, with a step across the path, or a cylinder.
    #[serde(default)]
    pub shape: SurfaceShape,
}

/// The shape of the contact body's face.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum SurfaceShape {
    /// Flat.
    #[default]
    Plane,
    /// A straight step across the path (`task.motion`'s line), perpendicular to it in the
    /// face: the face rises by `height` (falls, where negative) `at` m along the path from
    /// where the tool first touches.
    Edge {
        /// Height of the step, m: positive up towards the robot, negative down.
        height: f64,
        /// Its distance along the path from where the tool first touches, m.
        at: Positive,
    },
    /// A convex cylinder whose axis lies in the face across the path (`task.motion`'s
    /// line), its top along the line through where the tool first touches: the face
    /// curves away from the tool as the path goes on.
    Cylinder {
        /// Its radius, m.
        radius: Positive,
    },
}

impl SurfaceShape {
    /// The shape in words: `a step of 0.002 m (up) across the path, 0.05 m along it`.
    pub fn describe(&self) -> String {
        match self {
            Self::Plane => "flat".into(),
            Self::Edge { height, at } => format!(
                "a step of {height} m ({}) across the path, {} m along it",
                if *height > 0.0 { "up" } else { "down" },
                at.0
            ),
            Self::Cylinder { radius } => format!(
                "a convex cylinder of radius {} m, its axis across the path",
                radius.0
            ),
        }
    }
}

/// Number of cases and the seed.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonteCarloSpec {
    /// Number of cases (default: the size of the grid, or 1).
    #[serde(default)]
    pub cases: Option<usize>,
    /// Seed of every case's generator.
    pub seed: u64,
    /// How the random parameters are drawn: independent draws, or a quasi-random design.
    #[serde(default)]
    pub sampler: Sampler,
}

/// How a Monte-Carlo run draws its random (not grid) parameters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Sampler {
    /// Each case from its own generator keyed by `(seed, index)`.
    #[default]
    Random,
    /// Sobol's low-discrepancy sequence, digitally shifted by the seed: point `i` of the
    /// sequence, mapped through each parameter's quantile function.
    Sobol,
    /// A Latin hypercube of the run's cases: each parameter's range cut into as many
    /// strata of equal probability as cases, one case in each.
    LatinHypercube,
}

/// Which cases a run records (`record` section; `--record` overrides `cases`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordSpec {
    /// The recorded cases.
    #[serde(default)]
    pub cases: RecordCases,
    /// Log every k-th physics step (default: one sample per control period).
    #[serde(default)]
    pub decimate: Option<Count>,
}

/// The cases of a recording.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum RecordCases {
    /// The `n` cases with the largest force error RMS (failed runs first), and the
    /// nominal case: every parameter at the centre of its range.
    Worst(usize),
    /// Every case, streamed as it finishes.
    All,
    /// These case indices.
    Cases(Vec<usize>),
    /// No recording.
    None,
}

impl Default for RecordCases {
    fn default() -> Self {
        Self::Worst(8)
    }
}

/// The step check (`step_check` section): after the run, a few of its cases are
/// simulated again with the physics step `refine` times finer, and the run's verdicts
/// count as converged when none flips and no judged metric moves by more than
/// `tolerance` of its limit (docs/reliability.md).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StepCheckSpec {
    /// Whether the run checks its step (`--no-verify-step` switches it off too).
    pub enabled: bool,
    /// How many times finer the check's physics step is (at least 2).
    pub refine: Count,
    /// How many cases are checked: the worst, the stiffest contact, the one nearest a
    /// limit, then the next worst.
    pub cases: Count,
    /// The largest move of a judged metric, as a fraction of its limit, that still counts
    /// as converged.
    pub tolerance: Positive,
}

impl Default for StepCheckSpec {
    fn default() -> Self {
        Self {
            enabled: true,
            refine: Count(4),
            cases: Count(2),
            tolerance: Positive(0.1),
        }
    }
}

/// A count checked while reading: at least 1.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "u64")]
pub struct Count(pub usize);

impl TryFrom<u64> for Count {
    type Error = InvalidValue;
    fn try_from(v: u64) -> Result<Self, InvalidValue> {
        if v >= 1 {
            usize::try_from(v)
                .map(Self)
                .map_err(|e| InvalidValue(e.to_string()))
        } else {
            Err(InvalidValue(
                "expected a count of at least 1, found 0".into(),
            ))
        }
    }
}

/// Where a scenario's force requirement comes from (`thresholds.requirement`): the
/// limits on steady-state error, settling time and error RMS that a performance weight
/// `W1` states (`docs/theory.md`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum RequirementSpec {
    /// The design's own `W1` (the compensator must be synthesised).
    FromDesign,
    /// This weight, e.g. `W1("(0.5s+0.5)/(s+0.01)")`.
    W1(String),
}

/// Pass/fail limits; a case fails when any given limit is exceeded.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Thresholds {
    /// The requirement a performance weight states: it sets `steady_state`,
    /// `settle_time` and `force_rms`, and with a `task.motion` `moving_force_error` (the
    /// same steady state), which are then not given here.
    pub requirement: Option<RequirementSpec>,
    /// RMS of `f_d - f_s` over the evaluation window, N.
    pub force_rms: Option<f64>,
    /// Largest `|f_d - f_s|` over the window, N.
    pub force_peak: Option<f64>,
    /// Overshoot of `f_s` beyond the final `f_d`, as a fraction of the last step.
    pub overshoot: Option<f64>,
    /// `|f_d - f_s|` averaged over the last 10% of the run, N.
    pub steady_state: Option<f64>,
    /// Time from the last desired-force change until `f_s` stays in the band, s.
    pub settle_time: Option<f64>,
    /// Contact losses after first contact.
    pub contact_losses: Option<usize>,
    /// Deepest deflection of the environment, m.
    pub penetration: Option<f64>,
    /// Fraction of the time a joint's torque is cut to its `<limit effort>`.
    pub saturated: Option<f64>,
    /// Fraction of the time a joint is faster than its `<limit velocity>`.
    pub velocity_exceeded: Option<f64>,
    /// RMS of the tool's distance from the path over the motion, m (`task.motion`).
    pub path_rms: Option<f64>,
    /// Largest distance of the tool from the path over the motion, m.
    pub path_peak: Option<f64>,
    /// `|mean(f_d - f_s)|` over the second half of the cruise, N.
    pub moving_force_error: Option<f64>,
    /// RMS of `f_d - f_s` over the motion, N.
    pub moving_force_rms: Option<f64>,
}
