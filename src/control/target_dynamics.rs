//! The target-dynamics controller of the paper (eq 2-4; docs/math.md section 2):
//!
//! ```text
//! a   = xdd_d + K_v xd_e + K_p x_e - n (h * (f_s - f_d))     task-space acceleration
//! qdd = J^+ (a - Jdot qdot) + (I - J^+ J) (posture)           (pseudo-inverse if redundant)
//! tau = M_hat(q) qdd + v_hat(q, qdot) + J^T F_s                F_s: sensed contact wrench
//! ```
//!
//! with `G = s^2 + K_v s + K_p` on every task axis, the force compensator `H` on the
//! contact normal `n` only, and the sensed wrench cancelled; `x_d` is the task's reference
//! (the approach, the depth held at contact, and the path along the surface). `H` runs as a discrete
//! second-order-section filter at the control rate, from the testbench's contact on; the
//! position target is the task's reference. It commands joint torques (`Effort`).

use super::task_space::{orientation_error, posture, task_jacobian, task_rows};
use super::{ContactDetector, Controller, ControllerFault, Observation, Setup};
use crate::lti::{DiscreteTf, SosFilter};
use crate::model::{Arm, ToolMotion};
use crate::robust::sampled::ControlLoop;
use nalgebra::{DMatrix, DVector, Isometry3, Vector3, Vector6};

/// The paper's controller's own settings.
#[derive(Clone, Debug)]
pub struct TargetDynamicsConfig {
    /// The force loop: `K_p`, `K_v`, `H(s)` and its discretisation, the rates, the delay.
    pub control: ControlLoop,
    /// Null-space posture gains `(K_p, K_v)`.
    pub posture: (f64, f64),
}

/// The paper's target-dynamics controller with its force compensator `H`.
pub struct TargetDynamicsController {
    cfg: TargetDynamicsConfig,
    signal_names: Vec<String>,
    case: Option<Running>,
}

/// The state of one case.
struct Running {
    model: Arm,
    inward: Vector3<f64>,
    rows: Vec<usize>,
    filter: SosFilter,
    start: Isometry3<f64>,
    q0: Vec<f64>,
    /// The sensor's free-space statistics, for its tare.
    free_space: ContactDetector,
}

impl TargetDynamicsController {
    /// The controller of `cfg`, to be reset before its first case.
    pub fn new(cfg: TargetDynamicsConfig) -> Self {
        Self {
            cfg,
            signal_names: vec!["h_out".to_string()],
            case: None,
        }
    }
}

impl Controller for TargetDynamicsController {
    /// `h_out`: the compensator's output `h * (f_s - f_d)`, m/s^2.
    fn signal_names(&self) -> &[String] {
        &self.signal_names
    }

    fn reset(&mut self, setup: Setup) -> Result<(), ControllerFault> {
        let c = &self.cfg.control;
        let filter = DiscreteTf::from_continuous(&c.compensator, c.period(), c.method)
            .to_sos()
            .filter();
        let model = setup.model;
        self.case = Some(Running {
            rows: task_rows(&model, &setup.q0),
            start: model.frames(&setup.q0).world_from_tool,
            model,
            inward: setup.inward.normalize(),
            filter,
            q0: setup.q0,
            free_space: ContactDetector::default(),
        });
        Ok(())
    }

    fn update(
        &mut self,
        obs: &Observation<'_>,
        command: &mut [f64],
        signals: &mut [f64],
    ) -> Result<(), ControllerFault> {
        let run = self.case.as_mut().ok_or_else(ControllerFault::not_reset)?;
        let (q, qd) = (obs.q, obs.qd);
        let ToolMotion {
            frames,
            jacobian: j,
            twist,
        } = run.model.tool_motion(q, qd);
        let pose = frames.world_from_tool;
        let jd_qd = run.model.jacobian_dot_qdot_at(&frames, qd);
        let (p, v) = (
            pose.translation.vector,
            Vector3::new(twist[0], twist[1], twist[2]),
        );
        let w = Vector3::new(twist[3], twist[4], twist[5]);

        let r = obs.reference;
        let reading = obs.wrench.normal;
        if r.contact.is_none() {
            run.free_space.observe(reading);
        }
        let f_s = reading - run.free_space.tare();
        let h_out = match r.contact {
            None => 0.0,
            Some(_) => run.filter.step(f_s - r.force),
        };
        let (kp, kv) = (self.cfg.control.target.kp, self.cfg.control.target.kv);
        let inward = run.inward;
        // position target: the start pose moved along the inward normal by the reference,
        // and along the surface by the path
        let p_d = run.start.translation.vector + inward * r.depth + r.path.offset;
        let v_d = inward * r.speed + r.path.velocity;
        let a_d = inward * r.acceleration + r.path.acceleration;
        let a_lin = a_d + (v_d - v) * kv + (p_d - p) * kp - inward * h_out;
        let a_ang = orientation_error(&run.start.rotation, &pose.rotation) * kp - w * kv;
        let a = Vector6::new(a_lin.x, a_lin.y, a_lin.z, a_ang.x, a_ang.y, a_ang.z) - jd_qd;

        let rows = &run.rows;
        let jt = task_jacobian(&j, rows);
        let at = DVector::from_iterator(rows.len(), rows.iter().map(|&r| a[r]));
        let posture = posture(&run.q0, q, qd, self.cfg.posture);
        let qdd = resolve_redundancy(&jt, &at, &posture);

        // cancel the sensed contact wrench: the normal force tared, the rest as read
        let sensed = obs.wrench.tangential + inward * f_s;
        let m = obs.wrench.moment;
        let wrench = Vector6::new(sensed.x, sensed.y, sensed.z, m.x, m.y, m.z);
        // M qdd + v in one Newton-Euler pass
        let tau =
            run.model.inverse_dynamics_at(&frames, qd, qdd.as_slice()) + j.transpose() * wrench;
        command.copy_from_slice(tau.as_slice());
        signals[0] = h_out;
        Ok(())
    }
}

/// Joint accelerations that give the task acceleration `a` on the rows `j` of the
/// Jacobian (rows <= joints) and follow the posture acceleration `p` in the null space:
/// `J^+ a + (I - J^+ J) p`, computed as `p + J^+ (a - J p)`. `J^+ = J^T (J J^T)^-1` by a
/// Cholesky factorisation while `J J^T` is well conditioned (the cheap path: one solve,
/// no matrix inverse), the SVD's pseudo-inverse (singular values under 1e-9 dropped) near
/// a singularity.
fn resolve_redundancy(j: &DMatrix<f64>, a: &DVector<f64>, p: &DVector<f64>) -> DVector<f64> {
    let e = a - j * p;
    if let Some(c) = (j * j.transpose()).cholesky() {
        let d = c.l_dirty().diagonal();
        let (lo, hi) = d
            .iter()
            .fold((f64::INFINITY, 0.0_f64), |(a, b), &x| (a.min(x), b.max(x)));
        // squared diagonal of L bounds the conditioning of J J^T from below
        if lo > 1e-6 * hi && lo * lo > 1e-18 {
            return p + j.tr_mul(&c.solve(&e));
        }
    }
    let pinv = j
        .clone()
        .pseudo_inverse(1e-9)
        .unwrap_or_else(|_| DMatrix::zeros(j.ncols(), j.nrows()));
    p + pinv * e
}

#[cfg(test)]
mod redundancy_tests {
    use super::resolve_redundancy;
    use nalgebra::{DMatrix, DVector};

    /// `J^+ a + (I - J^+ J) p` with the SVD's pseudo-inverse, written out.
    fn by_svd(j: &DMatrix<f64>, a: &DVector<f64>, p: &DVector<f64>) -> DVector<f64> {
        let pinv = j.clone().pseudo_inverse(1e-9).unwrap();
        let null = DMatrix::identity(j.ncols(), j.ncols()) - &pinv * j;
        &pinv * a + null * p
    }

    #[test]
    fn cholesky_path_equals_the_svd_pseudo_inverse() {
        let j = DMatrix::from_row_slice(2, 3, &[0.3, -0.7, 0.2, 0.5, 0.1, -0.9]);
        let a = DVector::from_column_slice(&[1.5, -0.4]);
        let p = DVector::from_column_slice(&[0.2, 0.9, -1.1]);
        let fast = resolve_redundancy(&j, &a, &p);
        let svd = by_svd(&j, &a, &p);
        assert!(
            (&fast - &svd).norm() < 1e-13 * svd.norm(),
            "{fast} vs {svd}"
        );
        // the task is met exactly, the posture only acts in the null space
        assert!((&j * &fast - &a).norm() < 1e-14);
    }

    #[test]
    fn singular_jacobian_falls_back_to_the_svd() {
        // two parallel rows: rank 1
        let j = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 3.0, 2.0, 4.0, 6.0]);
        // a task acceleration the arm can give (in the range of J)
        let a = &j * DVector::from_column_slice(&[0.5, -1.0, 0.25]);
        let p = DVector::from_column_slice(&[0.3, 0.1, -0.2]);
        let qdd = resolve_redundancy(&j, &a, &p);
        assert!(qdd.iter().all(|v| v.is_finite()));
        assert!((&j * &qdd - &a).norm() < 1e-12);
        assert!((&qdd - by_svd(&j, &a, &p)).norm() < 1e-12);
    }
}
