//! The controller section of a scenario: the paper's target dynamics with its force
//! compensator `H` (given, or synthesised from weights), a Cartesian impedance
//! controller, or the user's own program over the lock-step protocol
//! (docs/controller.md).

use super::{zero, AnyParam, Positive};
use serde::{Deserialize, Serialize};

fn default_posture() -> (f64, f64) {
    (100.0, 20.0)
}

/// The controller under test. A scenario's `controller: (kp: ..., ...)` is the paper's
/// (`TargetDynamics`); `External(command: [...])` runs the user's program.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum ControllerSpec {
    /// The paper's target dynamics with its force compensator `H`.
    TargetDynamics(TargetDynamicsSpec),
    /// A Cartesian impedance controller on the torque interface.
    CartesianImpedance(ImpedanceSpec),
    /// An admittance controller (ros2_control's) on the position interface.
    Admittance(AdmittanceSpec),
    /// A program in any language over the lock-step protocol (docs/controller.md).
    External(ExternalControllerSpec),
    /// An FMI 2.0 co-simulation FMU (docs/controller.md).
    Fmu(FmuControllerSpec),
}

/// When a controller runs and what it reads, the same for every law: each spec declares
/// these fields itself, so that the scenario's errors keep their line, column and "did
/// you mean" (serde's `flatten` would lose them).
#[derive(Clone, Copy, Debug)]
pub struct Timing<'a> {
    /// The control rate, Hz, when given.
    pub control_rate: Option<Positive>,
    /// Whether commands apply one control period late.
    pub delay: bool,
    /// The relative error of the force sensor's gain as the controller reads it.
    pub force_gain_error: &'a AnyParam,
}

impl ControllerSpec {
    /// The controller's timing and sensor gain error.
    pub fn timing(&self) -> Timing<'_> {
        macro_rules! timing {
            ($c:expr) => {
                Timing {
                    control_rate: $c.control_rate,
                    delay: $c.delay,
                    force_gain_error: &$c.force_gain_error,
                }
            };
        }
        match self {
            Self::TargetDynamics(c) => timing!(c),
            Self::CartesianImpedance(c) => timing!(c),
            Self::Admittance(c) => timing!(c),
            Self::External(c) => timing!(c),
            Self::Fmu(c) => timing!(c),
        }
    }

    /// The paper's controller's settings, when it is the one.
    pub fn target_dynamics(&self) -> Option<&TargetDynamicsSpec> {
        match self {
            Self::TargetDynamics(c) => Some(c),
            Self::CartesianImpedance(_)
            | Self::Admittance(_)
            | Self::External(_)
            | Self::Fmu(_) => None,
        }
    }
}

/// A Cartesian impedance controller (Franka's example controller's law): a spring and
/// damper from the tool to its reference pose, the desired force as a feed-forward in
/// contact, a posture spring in the null space.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImpedanceSpec {
    /// Translational stiffness, N/m.
    pub translational_stiffness: Positive,
    /// Rotational stiffness, N m/rad.
    pub rotational_stiffness: Positive,
    /// Translational damping, N s/m (default: `2 sqrt(K)`, as Franka's).
    #[serde(default)]
    pub translational_damping: Option<Positive>,
    /// Rotational damping, N m s/rad (default: `2 sqrt(K)`).
    #[serde(default)]
    pub rotational_damping: Option<Positive>,
    /// The desired force as a wrench along the normal in contact (default); `false`
    /// moves the spring's target `f_d / K` beyond the pose at contact instead.
    #[serde(default = "yes")]
    pub force_feedforward: bool,
    /// Null-space stiffness toward `q0`, N m/rad (damping `2 sqrt` of it).
    #[serde(default = "default_nullspace")]
    pub nullspace_stiffness: Positive,
    /// Control rate, Hz; must divide the physics rate. Default: the physics rate.
    #[serde(default)]
    pub control_rate: Option<Positive>,
    /// One control period of delay between measurement and torque.
    #[serde(default)]
    pub delay: bool,
    /// Relative error of the force sensor's gain as the controller sees it (the
    /// controller reads the sensor only through the contact clock).
    #[serde(default = "zero")]
    pub force_gain_error: AnyParam,
}

fn yes() -> bool {
    true
}

/// An admittance controller with ros2_control's `admittance_controller` parameters: per
/// Cartesian axis (x, y, z, rx, ry, rz, world axes at the tool) a virtual mass, damping
/// ratio and stiffness; the wrench error moves the servo's joint targets through the
/// Jacobian. Runs on `arm.interface: Position(...)`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdmittanceSpec {
    /// Virtual mass per axis, kg (kg m^2 for the rotations); each positive.
    pub mass: Vec<f64>,
    /// Damping ratio per axis: the damping is `2 zeta sqrt(M K)`; each >= 0.
    pub damping_ratio: Vec<f64>,
    /// Stiffness per axis, N/m (N m/rad); each >= 0.
    pub stiffness: Vec<f64>,
    /// The axes the wrench acts on (default: all six).
    #[serde(default = "all_axes")]
    pub selected_axes: Vec<bool>,
    /// Damping of the admittance's joint motion, 1/s (ros2_control's default 5).
    #[serde(default = "default_joint_damping")]
    pub joint_damping: f64,
    /// Coefficient of the exponential filter on the wrench, in (0, 1]; 1 does not smooth
    /// (ros2_control's default 0.05).
    #[serde(default = "default_filter_coefficient")]
    pub filter_coefficient: f64,
    /// Damping of the Jacobian's pseudo-inverse (ros2_control's `kinematics.alpha`, 0.01).
    #[serde(default = "default_alpha")]
    pub alpha: f64,
    /// Control rate, Hz; must divide the physics rate. Default: the physics rate.
    #[serde(default)]
    pub control_rate: Option<Positive>,
    /// One control period of delay between measurement and command.
    #[serde(default)]
    pub delay: bool,
    /// Relative error of the force sensor's gain as the controller sees it.
    #[serde(default = "zero")]
    pub force_gain_error: AnyParam,
}

fn all_axes() -> Vec<bool> {
    vec![true; 6]
}

fn default_joint_damping() -> f64 {
    5.0
}

fn default_filter_coefficient() -> f64 {
    0.05
}

fn default_alpha() -> f64 {
    0.01
}

impl AdmittanceSpec {
    /// The first setting out of range: its field and why.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let each = |name: &'static str, v: &[f64], positive: bool| {
            if v.len() != 6 {
                return Err((
                    name,
                    format!(
                        "expected six values (x, y, z, rx, ry, rz), found {}",
                        v.len()
                    ),
                ));
            }
            let bad = v
                .iter()
                .find(|x| !(x.is_finite() && (**x > 0.0 || (!positive && **x == 0.0))));
            match bad {
                Some(x) => Err((
                    name,
                    format!(
                        "expected six {} numbers, found {x}",
                        if positive { "positive" } else { "non-negative" }
                    ),
                )),
                None => Ok(()),
            }
        };
        each("mass", &self.mass, true)?;
        each("damping_ratio", &self.damping_ratio, false)?;
        each("stiffness", &self.stiffness, false)?;
        if self.selected_axes.len() != 6 {
            return Err((
                "selected_axes",
                format!(
                    "expected six values (x, y, z, rx, ry, rz), found {}",
                    self.selected_axes.len()
                ),
            ));
        }
        if !(self.joint_damping.is_finite() && self.joint_damping >= 0.0) {
            return Err((
                "joint_damping",
                format!("expected a number >= 0, found {}", self.joint_damping),
            ));
        }
        let f = self.filter_coefficient;
        if !(f > 0.0 && f <= 1.0) {
            return Err((
                "filter_coefficient",
                format!("expected a number in (0, 1], found {f}"),
            ));
        }
        if !(self.alpha.is_finite() && self.alpha >= 0.0) {
            return Err((
                "alpha",
                format!("expected a number >= 0, found {}", self.alpha),
            ));
        }
        Ok(())
    }
}

fn default_nullspace() -> Positive {
    Positive(10.0)
}

/// A controller program spoken to over its stdin and stdout.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExternalControllerSpec {
    /// The program and its arguments, started in the scenario's folder.
    pub command: Vec<String>,
    /// Control rate, Hz; must divide the physics rate. Default: the physics rate.
    #[serde(default)]
    pub control_rate: Option<Positive>,
    /// One control period of delay between measurement and command.
    #[serde(default)]
    pub delay: bool,
    /// Relative error of the force sensor's gain as the controller sees it.
    #[serde(default = "zero")]
    pub force_gain_error: AnyParam,
    /// The time the program is given for each command, s.
    #[serde(default = "default_step_timeout")]
    pub step_timeout: Positive,
    /// The time it is given to start (its hello reply) and for each reset, s.
    #[serde(default = "default_start_timeout")]
    pub start_timeout: Positive,
    /// One program for every case of a world, each period's observations in one frame.
    #[serde(default)]
    pub batch: bool,
    /// Parameters handed to the program in each case's reset (`parameters`, by name): a
    /// number, or a distribution drawn per case like the environment's parameters.
    #[serde(default)]
    pub parameters: std::collections::BTreeMap<String, AnyParam>,
}

/// An FMI 2.0 co-simulation FMU, wired to the observation and the command by its
/// variables' names.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FmuControllerSpec {
    /// The `.fmu` file, from the scenario's folder.
    pub path: std::path::PathBuf,
    /// Each input variable and the observation's value it is set to: `"wrench[2]"`
    /// (a field and its 0-based index) or `"jacobian"` (the whole field, into the
    /// variables `J[1]`, `J[2]`, ...).
    #[serde(default)]
    pub inputs: std::collections::BTreeMap<String, String>,
    /// The output variables that are the command, one per joint (an array's name, `tau`,
    /// stands for `tau[1]`, `tau[2]`, ...).
    pub outputs: Vec<String>,
    /// Values for parameter variables, set at every case's start: a number, or a
    /// distribution drawn per case like the environment's parameters.
    #[serde(default)]
    pub parameters: std::collections::BTreeMap<String, AnyParam>,
    /// Whether the FMU runs in a process of its own, where a crash fails its case only
    /// (default), or in the testbench's.
    #[serde(default = "yes")]
    pub isolated: bool,
    /// Control rate, Hz; must divide the physics rate. Default: the physics rate.
    #[serde(default)]
    pub control_rate: Option<Positive>,
    /// One control period of delay between measurement and command.
    #[serde(default)]
    pub delay: bool,
    /// Relative error of the force sensor's gain as the controller sees it.
    #[serde(default = "zero")]
    pub force_gain_error: AnyParam,
    /// The time each step is given when isolated, s.
    #[serde(default = "default_step_timeout")]
    pub step_timeout: Positive,
    /// The time an isolated FMU is given to load and for each reset, s.
    #[serde(default = "default_start_timeout")]
    pub start_timeout: Positive,
}

fn default_step_timeout() -> Positive {
    Positive(2.0)
}

fn default_start_timeout() -> Positive {
    Positive(30.0)
}

/// The target-dynamics controller (eq 2-4).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetDynamicsSpec {
    /// `K_p` of `G(s) = s^2 + K_v s + K_p`, 1/s^2.
    pub kp: Positive,
    /// `K_v`, 1/s.
    pub kv: Positive,
    /// The force compensator `H(s)` on the contact normal.
    pub compensator: CompensatorSpec,
    /// Control rate, Hz; must divide the physics rate. Default: the physics rate.
    #[serde(default)]
    pub control_rate: Option<Positive>,
    /// One control period of delay between measurement and torque (real controllers have it).
    #[serde(default)]
    pub delay: bool,
    /// How `H` is discretised for the control rate.
    #[serde(default)]
    pub discretization: Discretization,
    /// Relative error of the force sensor's gain as the controller sees it.
    #[serde(default = "zero")]
    pub force_gain_error: AnyParam,
    /// Null-space posture gains `(K_p, K_v)` for redundant arms.
    #[serde(default = "default_posture")]
    pub posture: (f64, f64),
}

/// The force compensators a scenario can name.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum CompensatorSpec {
    /// Synthesised at load time by the modified problem (section 5) for the nominal
    /// environment.
    Synthesize {
        /// `W_1(s)` as text.
        w1: String,
        /// `W_2(s)` as text, or `Cover(order: n, margin: m)`: the smallest weight of order
        /// `n` that covers the environment box the scenario's ranges span, times `m`.
        w2: WeightSpec,
        /// Roll-off time constant, s.
        #[serde(default = "default_tau")]
        tau: Positive,
        /// Use the paper's simplification (`--paper-route`).
        #[serde(default)]
        paper_route: bool,
    },
    /// Zero-pole-gain: `gain prod(s - z)/prod(s - p)`, roots as `(re, im)`.
    Zpk {
        /// Gain.
        gain: f64,
        /// Zeros.
        zeros: Vec<(f64, f64)>,
        /// Poles.
        poles: Vec<(f64, f64)>,
    },
    /// A transfer function as text, e.g. `"0.05/s"`.
    Tf(String),
    /// `H = ki / s`: integral force control.
    Integral(f64),
    /// `H = kp + ki / s`.
    Pi {
        /// Proportional gain.
        kp: f64,
        /// Integral gain.
        ki: f64,
    },
    /// `H = 0`: pure impedance control.
    None,
}

/// The uncertainty weight of a synthesis.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum WeightSpec {
    /// A transfer function as text, e.g. `"(1.2s+1)/(s+10)"`.
    Text(String),
    /// The cover of the scenario's stiffness, damping and mass ranges (`robust::cover`).
    Cover(CoverSpec),
}

/// `Cover(order: n, margin: m)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoverSpec {
    /// Order of the weight (0 to 6).
    pub order: usize,
    /// Factor by which the weight stays above the box's relative error (>= 1).
    #[serde(default = "one")]
    pub margin: f64,
}

fn one() -> f64 {
    1.0
}

impl<'de> Deserialize<'de> for WeightSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = WeightSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a transfer function as text or Cover(order: n, margin: m)")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<WeightSpec, E> {
                Ok(WeightSpec::Text(v.to_string()))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, a: A) -> Result<WeightSpec, A::Error> {
                let d = serde::de::value::MapAccessDeserializer::new(a);
                Ok(WeightSpec::Cover(CoverSpec::deserialize(d)?))
            }
        }
        // RON hands a named struct `Cover(...)` to `visit_map` without its name
        d.deserialize_any(Visit)
    }
}

fn default_tau() -> Positive {
    Positive(0.001)
}

/// Discretisation of `H` for the control rate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum Discretization {
    /// Bilinear transform.
    #[default]
    Tustin,
    /// Bilinear transform prewarped at this frequency, rad/s.
    TustinPrewarp(f64),
    /// Matched pole-zero.
    Matched,
}
