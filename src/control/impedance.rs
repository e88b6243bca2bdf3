//! A Cartesian impedance controller on the torque interface, with the semantics of
//! Franka's `cartesian_impedance_example_controller`:
//!
//! ```text
//! F   = K (x_d - x) - D xd  (+ f_d n in contact, the force feed-forward)
//! tau = J^T F + (I - J^T J^T+) (k_ns (q0 - q) - d_ns qd) + v_hat(q, qd)
//! ```
//!
//! with `K` and `D` diagonal (one translational and one rotational value, world axes),
//! `x_d` the task's reference pose (the start pose moved along the inward normal by the
//! reference depth, held at contact, and moved along the surface by the task's path), the orientation error the rotation vector of
//! `R_d R^T`, `J^T+` the pseudo-inverse of `J^T` over the task rows the arm can move, and
//! `v_hat` the Coriolis, centrifugal and gravity torques of the controller's model (Franka
//! compensates gravity in the robot; the simulated arm does not).
//!
//! In contact the force is set through the spring and the feed-forward, not fed back: at
//! rest the contact force is `f_d + K_n (x_d - x)` along the normal (`K_n` the
//! translational stiffness, `x_d` the reference depth held at contact, `x` the tool's),
//! that is `K_E (f_d + K_n (x_d - x_0)) / (K_E + K_n)` on an environment of stiffness
//! `K_E` whose rest surface is at `x_0` (less the contact's own microns of penetration), whether `f_d` comes as the feed-forward or as the
//! spring's target moved `f_d / K_n` beyond the pose at contact (tests/impedance.rs). The
//! controller reads the force sensor only through the references' contact clock.

use super::task_space::{orientation_error, posture, task_jacobian, task_rows};
use super::{Controller, ControllerFault, Observation, Setup};
use crate::model::{Arm, ToolMotion};
use nalgebra::{DMatrix, Isometry3, Vector3, Vector6};

/// The impedance controller's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpedanceConfig {
    /// Translational stiffness, N/m.
    pub translational_stiffness: f64,
    /// Rotational stiffness, N m/rad.
    pub rotational_stiffness: f64,
    /// Translational damping, N s/m.
    pub translational_damping: f64,
    /// Rotational damping, N m s/rad.
    pub rotational_damping: f64,
    /// The desired force added as a wrench along the inward normal in contact; without
    /// it, the spring's target moves `f_d / K_n` beyond the pose at contact.
    pub force_feedforward: bool,
    /// Null-space stiffness toward `q0`, N m/rad, and damping, N m s/rad.
    pub nullspace: (f64, f64),
}

/// The Cartesian impedance controller.
pub struct ImpedanceController {
    cfg: ImpedanceConfig,
    signal_names: Vec<String>,
    case: Option<Running>,
}

/// The state of one case.
struct Running {
    model: Arm,
    inward: Vector3<f64>,
    rows: Vec<usize>,
    start: Isometry3<f64>,
    q0: Vec<f64>,
}

impl ImpedanceController {
    /// The controller of `cfg`, to be reset before its first case.
    pub fn new(cfg: ImpedanceConfig) -> Self {
        Self {
            cfg,
            signal_names: vec!["spring_force".to_string()],
            case: None,
        }
    }
}

impl Controller for ImpedanceController {
    /// `spring_force`: the spring and damper's force along the inward normal, N.
    fn signal_names(&self) -> &[String] {
        &self.signal_names
    }

    fn reset(&mut self, setup: Setup) -> Result<(), ControllerFault> {
        let model = setup.model;
        self.case = Some(Running {
            rows: task_rows(&model, &setup.q0),
            start: model.frames(&setup.q0).world_from_tool,
            inward: setup.inward.normalize(),
            q0: setup.q0,
            model,
        });
        Ok(())
    }

    fn update(
        &mut self,
        obs: &Observation<'_>,
        command: &mut [f64],
        signals: &mut [f64],
    ) -> Result<(), ControllerFault> {
        let run = self.case.as_ref().ok_or_else(ControllerFault::not_reset)?;
        let c = &self.cfg;
        let (q, qd) = (obs.q, obs.qd);
        let n = run.model.dof();
        let ToolMotion {
            frames,
            jacobian: j,
            twist,
        } = run.model.tool_motion(q, qd);
        let pose = frames.world_from_tool;
        let v = twist.fixed_rows::<3>(0).into_owned();
        let w = twist.fixed_rows::<3>(3).into_owned();

        let r = obs.reference;
        let inward = run.inward;
        let (push, feedforward) = match (r.contact, c.force_feedforward) {
            (None, _) => (0.0, 0.0),
            (Some(_), true) => (0.0, r.force),
            (Some(_), false) => (r.force / c.translational_stiffness, 0.0),
        };
        let p_d = run.start.translation.vector + inward * (r.depth + push) + r.path.offset;
        let v_d = inward * r.speed + r.path.velocity;
        let spring = (p_d - pose.translation.vector) * c.translational_stiffness
            - (v - v_d) * c.translational_damping;
        let f = spring + inward * feedforward;
        let m = orientation_error(&run.start.rotation, &pose.rotation) * c.rotational_stiffness
            - w * c.rotational_damping;
        let wrench = Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);

        // the posture spring, projected into the null space of the task rows
        let rows = &run.rows;
        let jt = task_jacobian(&j, rows);
        let posture = posture(&run.q0, q, qd, c.nullspace);
        let jt_pinv = jt
            .transpose()
            .pseudo_inverse(1e-9)
            .unwrap_or_else(|_| DMatrix::zeros(rows.len(), n));
        let null = &posture - jt.transpose() * (jt_pinv * &posture);

        let tau = j.transpose() * wrench + null + run.model.bias_at(&frames, qd);
        command.copy_from_slice(tau.as_slice());
        signals[0] = spring.dot(&inward);
        Ok(())
    }
}
