//! Controllers in the loop. A [`Controller`] is one instance per case: reset at the case's
//! start with what a real controller could know ([`Setup`]), then updated once per control
//! period with an [`Observation`] (time, joint state, the sensed wrench after the sensor
//! model, the task's references for the instant) and answering with a command in the
//! arm's command interface. Between control instants the testbench holds the command
//! ([`CommandHold`]), as a robot's servo interface does.
//!
//! The task's references and the contact clock are the testbench's, not the controller's
//! ([`TaskReference`]): the guarded approach path, and the desired force from the moment
//! the force sensor's stream shows contact. The metrics are timed from that same moment,
//! whatever a controller believes.
//!
//! Implementations: the paper's target dynamics ([`TargetDynamicsController`], eq 2-4), a
//! Cartesian impedance controller ([`ImpedanceController`], Franka's example controller's
//! law), both on joint torques, an admittance controller ([`AdmittanceController`],
//! ros2_control's) on joint positions, and a program in any language over a lock-step
//! protocol ([`external`], docs/controller.md).

mod admittance;
mod approach;
mod contact;
pub mod external;
pub mod fmu;
mod hold;
mod impedance;
mod path;
mod reference;
mod target_dynamics;
mod task_space;

pub use admittance::{AdmittanceConfig, AdmittanceController};
pub use approach::Approach;
pub use contact::ContactDetector;
pub use hold::CommandHold;
pub use impedance::{ImpedanceConfig, ImpedanceController};
pub use path::{Path, PathPoint};
pub use reference::{Reference, TaskReference};
pub use target_dynamics::{TargetDynamicsConfig, TargetDynamicsController};
pub use task_space::{damped_inverse, pose_error, task_rows};

use crate::model::Arm;
use crate::sim::CommandInterface;
use nalgebra::{Point3, Vector3, Vector6};
use std::fmt;
use std::sync::Arc;

/// A force controller under test: one instance per case.
pub trait Controller: Send {
    /// The names of the extra signals it reports with every command (its inner states,
    /// traced beside the forces).
    fn signal_names(&self) -> &[String] {
        &[]
    }

    /// Starts a case: forget the last one, and take what the case lets a controller know.
    fn reset(&mut self, setup: Setup) -> Result<(), ControllerFault>;

    /// Hands over the observation of a control period ahead of [`Self::update`], which
    /// follows with the same observation. A controller that computes elsewhere (a
    /// program) sends it here, so that the cases of a shared world compute at once and
    /// their answers are then collected; the default does nothing, and `update` does all.
    fn post(&mut self, _obs: &Observation<'_>) -> Result<(), ControllerFault> {
        Ok(())
    }

    /// One control period: writes the command for `obs` into `command` (one value per
    /// joint, in the arm's command interface) and the extra signals into `signals` (one
    /// per [`Self::signal_names`]).
    fn update(
        &mut self,
        obs: &Observation<'_>,
        command: &mut [f64],
        signals: &mut [f64],
    ) -> Result<(), ControllerFault>;

    /// The case has ended: how it went. Nothing is expected back.
    fn end(&mut self, _report: &CaseReport) {}
}

/// The `case` of the nominal case (every parameter at the centre of its range), which the
/// recording shows beside the run's and which is not one of the scenario's.
pub const NOMINAL_CASE: usize = usize::MAX;

/// What a controller may know when a case starts: what a real controller could know
/// before touching an environment it can only estimate.
#[derive(Clone, Debug)]
pub struct Setup {
    /// The case's index in its scenario.
    pub case: usize,
    /// The arm as the controller knows it: the scenario's model (with its mass error),
    /// joint names, limits and tool frame.
    pub model: Arm,
    /// The joint positions at the start, at rest.
    pub q0: Vec<f64>,
    /// The control period, s.
    pub period: f64,
    /// The nominal surface's inward unit normal (the direction the tool presses in), world.
    pub inward: Vector3<f64>,
    /// A point of the nominal surface, world.
    pub surface_point: Point3<f64>,
    /// The nominal environment the design assumes.
    pub nominal: NominalEnvironment,
    /// The guarded approach the references follow until contact.
    pub approach: Approach,
    /// The path along the surface the references follow once in contact, if any.
    pub path: Option<Path>,
    /// The sensed force above which the testbench declares contact, N.
    pub contact_threshold: f64,
    /// What a command means: joint torques, or targets for the robot's servo.
    pub interface: CommandInterface,
    /// The controller's parameters in this case, by name: the scenario's fixed ones and
    /// those drawn for the case (an FMU's parameter variables, an External program's).
    pub parameters: Vec<(String, f64)>,
}

/// The environment a controller is designed for: `M_E s^2 + C_E s + K_E`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NominalEnvironment {
    /// `K_E`, N/m.
    pub stiffness: f64,
    /// `C_E`, N s/m.
    pub damping: f64,
    /// `M_E`, kg.
    pub mass: f64,
}

/// What a controller sees at one control instant.
#[derive(Clone, Copy, Debug)]
pub struct Observation<'a> {
    /// Simulated time, s.
    pub time: f64,
    /// Joint positions, chain order.
    pub q: &'a [f64],
    /// Joint velocities.
    pub qd: &'a [f64],
    /// The wrench the force/torque sensor reports.
    pub wrench: SensedWrench,
    /// The task's references for this instant.
    pub reference: Reference,
}

/// The contact wrench the tool applies to the environment, as the force/torque sensor at
/// the tool reports it, in world axes, moment about the tool origin. The scenario's
/// sensor model (bias, noise, filter, gain error) acts on the force along the nominal
/// inward normal; the rest of the wrench is read as it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensedWrench {
    /// The force along the inward normal, N (positive pushing into the environment).
    pub normal: f64,
    /// The force across the normal, N.
    pub tangential: Vector3<f64>,
    /// The moment, N m.
    pub moment: Vector3<f64>,
}

impl SensedWrench {
    /// The wrench as one vector, force then moment, world axes, with `inward` the normal
    /// the sensor's normal force is read along.
    pub fn in_world(&self, inward: &Vector3<f64>) -> Vector6<f64> {
        let f = self.tangential + inward * self.normal;
        Vector6::new(f.x, f.y, f.z, self.moment.x, self.moment.y, self.moment.z)
    }
}

/// How a case ended, for [`Controller::end`].
#[derive(Clone, Debug, PartialEq)]
pub struct CaseReport {
    /// The case's index.
    pub case: usize,
    /// Its metrics by name (NaN where one does not apply).
    pub metrics: Vec<(&'static str, f64)>,
    /// Why it failed: empty when it passed.
    pub failures: Vec<String>,
}

/// A controller that failed its case.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum ControllerFault {
    /// Its program could not be started.
    Spawn(String),
    /// Its program exited (or closed its output).
    Exited(String),
    /// No answer within the time allowed.
    Hung {
        /// What it was asked for.
        waiting_for: String,
        /// The time allowed, s.
        limit: f64,
        /// The scenario's field that sets it.
        setting: String,
    },
    /// A command with the wrong number of values.
    WrongSize {
        /// Values expected: one per joint, then one per declared signal.
        expected: usize,
        /// Values received.
        got: usize,
    },
    /// A command value that is NaN or infinite.
    NonFinite {
        /// Its index in the command (joints first, then signals).
        index: usize,
        /// The value.
        value: f64,
    },
    /// A message the protocol does not allow here.
    Protocol(String),
    /// It wrote to its output when it was not its turn.
    OutOfTurn,
    /// An FMU stepped in process returned an error from a call.
    Fmu(String),
}

impl fmt::Display for ControllerFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Spawn(why) => write!(f, "could not start: {why}"),
            Self::Exited(how) => write!(f, "exited: {how}"),
            Self::Hung {
                waiting_for,
                limit,
                setting,
            } => write!(f, "no {waiting_for} within {limit} s ({setting})"),
            Self::WrongSize { expected, got } => write!(
                f,
                "command of the wrong size: {got} values, expected {expected} (joints, then signals)"
            ),
            Self::NonFinite { index, value } => {
                write!(f, "command value {index} is {value}")
            }
            Self::Protocol(what) => write!(f, "protocol error: {what}"),
            Self::OutOfTurn => f.write_str("wrote to stdout out of turn"),
            Self::Fmu(what) => f.write_str(what),
        }
    }
}

impl ControllerFault {
    /// A controller asked for a command before its case's reset.
    pub fn not_reset() -> Self {
        Self::Protocol("an update before a reset".into())
    }
}

impl std::error::Error for ControllerFault {}

/// The controller a scenario runs, from which each case gets its own instance.
#[derive(Clone, Debug)]
pub enum ControllerKind {
    /// The paper's target dynamics with its force loop (compensator `H`).
    TargetDynamics(TargetDynamicsConfig),
    /// A Cartesian impedance controller.
    Impedance(ImpedanceConfig),
    /// An admittance controller (ros2_control's semantics) on the position interface.
    Admittance(AdmittanceConfig),
    /// The user's program over the lock-step protocol.
    External(external::ExternalSpec),
    /// A controller written against this library, in process
    /// (`examples/rust_controller.rs`).
    Custom(Custom),
}

/// A controller of the library user's own: its name, and how to make one instance per
/// case.
#[derive(Clone)]
pub struct Custom {
    /// What it is, for the run's summary.
    pub name: String,
    /// Makes a fresh instance; called once per case, from any worker thread.
    pub make: Arc<dyn Fn() -> Box<dyn Controller> + Send + Sync>,
}

impl fmt::Debug for Custom {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Custom").field("name", &self.name).finish()
    }
}

impl ControllerKind {
    /// What the controller is, in a few words.
    pub fn describe(&self) -> String {
        match self {
            Self::TargetDynamics(_) => "the paper's target dynamics".to_string(),
            Self::Impedance(c) => format!(
                "Cartesian impedance: K {} N/m, {} N m/rad{}",
                c.translational_stiffness,
                c.rotational_stiffness,
                if c.force_feedforward {
                    ", force feed-forward"
                } else {
                    ""
                }
            ),
            Self::Admittance(c) => format!(
                "admittance: M {:?}, K {:?}, damping ratio {:?}",
                c.mass, c.stiffness, c.damping_ratio
            ),
            Self::External(spec) => match &spec.fmu {
                Some(fmu) => format!("FMU: {}, isolated", fmu.file.display()),
                None if spec.batch => format!("External, batched: {}", spec.command.join(" ")),
                None => format!("External: {}", spec.command.join(" ")),
            },
            Self::Custom(c) => format!("{} (in process)", c.name),
        }
    }

    /// A fresh instance for one case.
    pub fn instance(&self) -> Box<dyn Controller> {
        match self {
            Self::TargetDynamics(c) => Box::new(TargetDynamicsController::new(c.clone())),
            Self::Impedance(c) => Box::new(ImpedanceController::new(*c)),
            Self::Admittance(c) => Box::new(AdmittanceController::new(*c)),
            Self::External(spec) if spec.batch => Box::new(external::Batched::new(spec.clone())),
            Self::External(spec) => Box::new(external::External::new(spec.clone())),
            Self::Custom(c) => (c.make)(),
        }
    }
}
