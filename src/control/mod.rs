//! The target-dynamics controller of the paper (eq 2-4; docs/math.md section 2):
//!
//! ```text
//! a   = xdd_d + K_v xd_e + K_p x_e - n (h * (f_s - f_d))     task-space acceleration
//! qdd = J^+ (a - Jdot qdot) + (I - J^+ J) (posture)           (pseudo-inverse if redundant)
//! tau = M_hat(q) qdd + v_hat(q, qdot) + J^T F_s                F_s: sensed contact wrench
//! ```
//!
//! with `G = s^2 + K_v s + K_p` on every task axis, the force compensator `H` on the
//! contact normal `n` only, and the sensed wrench cancelled. `H` runs as a discrete
//! second-order-section filter at the control rate; torques are held between control
//! instants and optionally delayed by one control period.

mod approach;
mod contact;

pub use approach::Approach;
pub use contact::ContactDetector;

use crate::lti::{DiscreteTf, SosFilter};
use crate::model::Arm;
use crate::robust::sampled::ControlLoop;
use crate::sim::Measurement;
use nalgebra::{DMatrix, DVector, Isometry3, UnitQuaternion, Vector3, Vector6};

/// Everything the controller is configured with.
#[derive(Clone, Debug)]
pub struct ControllerConfig {
    /// The force loop: `K_p`, `K_v`, `H(s)` and its discretisation, the rates, the delay.
    pub control: ControlLoop,
    /// Null-space posture gains `(K_p, K_v)`.
    pub posture: (f64, f64),
    /// Factor on the sensed force as the controller reads it (`1 + gain error`).
    pub force_gain: f64,
    /// The guarded approach.
    pub approach: Approach,
    /// Sensed force above which contact is declared, N.
    pub contact_threshold: f64,
}

/// What the controller knows about the task's progress.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Phase {
    /// Moving towards the surface under position control.
    Approach,
    /// In force control since `since` (simulated time, s).
    Force {
        /// Time of first contact.
        since: f64,
    },
}

/// The controller's view of one control instant, for traces.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControlSignals {
    /// Desired depth along the inward normal, m (relative to the start).
    pub x_d: f64,
    /// Measured depth, m (relative to the start).
    pub x: f64,
    /// Desired force, N.
    pub f_d: f64,
    /// Force as the controller reads it, N.
    pub f_s: f64,
    /// Compensator output `h * (f_s - f_d)`, m/s^2.
    pub h_out: f64,
}

/// The running controller.
pub struct Controller {
    model: Arm,
    cfg: ControllerConfig,
    inward: Vector3<f64>,
    rows: Vec<usize>,
    filter: SosFilter,
    start: Isometry3<f64>,
    q0: Vec<f64>,
    phase: Phase,
    frozen_depth: f64,
    step: usize,
    held: DVector<f64>,
    queued: Option<DVector<f64>>,
    signals: ControlSignals,
    force_profile: Box<dyn Fn(f64) -> f64 + Send>,
    contact: ContactDetector,
}

/// The rows of the 6 x n Jacobian that the arm can move at `q`: all six for a spatial arm,
/// x, z and pitch for a planar arm in the x-z plane.
pub fn task_rows(arm: &Arm, q: &[f64]) -> Vec<usize> {
    let j = arm.jacobian(q);
    (0..6).filter(|&r| j.row(r).norm() > 1e-9).collect()
}

impl Controller {
    /// A controller for `model` (the arm as the controller knows it), pushing along the
    /// inward normal `inward`, starting at rest at `q0`; `force_profile` gives `f_d` as a
    /// function of the time since contact.
    pub fn new(
        model: Arm,
        q0: &[f64],
        inward: Vector3<f64>,
        cfg: ControllerConfig,
        force_profile: Box<dyn Fn(f64) -> f64 + Send>,
    ) -> Self {
        let c = &cfg.control;
        let filter = DiscreteTf::from_continuous(&c.compensator, c.period(), c.method)
            .to_sos()
            .filter();
        let rows = task_rows(&model, q0);
        let start = model.frames(q0).world_from_tool;
        let n = model.dof();
        Self {
            model,
            inward: inward.normalize(),
            rows,
            filter,
            start,
            q0: q0.to_vec(),
            phase: Phase::Approach,
            frozen_depth: 0.0,
            step: 0,
            held: DVector::zeros(n),
            queued: None,
            signals: ControlSignals::default(),
            force_profile,
            contact: ContactDetector::default(),
            cfg,
        }
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The sensor's tare: its mean reading in free space, subtracted from every reading
    /// in force control (N).
    pub fn tare(&self) -> f64 {
        self.contact.tare()
    }

    /// The signals of the last control instant.
    pub fn signals(&self) -> ControlSignals {
        self.signals
    }

    /// The torque to apply during the coming physics step, given the latest measurement.
    pub fn torque(&mut self, m: &Measurement) -> &[f64] {
        if self.step.is_multiple_of(self.cfg.control.period_steps) {
            let fresh = self.compute(m);
            self.held = if self.cfg.control.delay {
                self.queued
                    .replace(fresh)
                    .unwrap_or_else(|| self.held.clone())
            } else {
                fresh
            };
        }
        self.step += 1;
        self.held.as_slice()
    }

    fn compute(&mut self, m: &Measurement) -> DVector<f64> {
        let (q, qd) = (&m.q, &m.qd);
        let n = self.model.dof();
        let frames = self.model.frames(q);
        let pose = frames.world_from_tool;
        let j = self.model.jacobian_at(&frames);
        let jd_qd = self.model.jacobian_dot_qdot_at(&frames, qd);
        let qd_v = DVector::from_column_slice(qd);
        let twist: Vector6<f64> = &j * &qd_v;
        let (p, v) = (
            pose.translation.vector,
            Vector3::new(twist[0], twist[1], twist[2]),
        );
        let w = Vector3::new(twist[3], twist[4], twist[5]);
        let depth = (p - self.start.translation.vector).dot(&self.inward);

        let reading = self.cfg.force_gain * m.sensed_force;
        if self.phase == Phase::Approach
            && self.contact.touches(reading, self.cfg.contact_threshold)
        {
            self.phase = Phase::Force { since: m.time };
            self.frozen_depth = self.cfg.approach.depth(m.time);
        }
        let f_s = reading - self.contact.tare();
        let (s_d, sd_d, sdd_d, f_d, h_out) = match self.phase {
            Phase::Approach => {
                let (s, sd, sdd) = self.cfg.approach.profile(m.time);
                (s, sd, sdd, 0.0, 0.0)
            }
            Phase::Force { since } => {
                let f_d = (self.force_profile)(m.time - since);
                let h_out = self.filter.step(f_s - f_d);
                (self.frozen_depth, 0.0, 0.0, f_d, h_out)
            }
        };
        let (kp, kv) = (self.cfg.control.target.kp, self.cfg.control.target.kv);
        // position target: the start pose moved along the inward normal by s_d
        let p_d = self.start.translation.vector + self.inward * s_d;
        let a_lin = self.inward * sdd_d + (self.inward * sd_d - v) * kv + (p_d - p) * kp
            - self.inward * h_out;
        let rot_err: UnitQuaternion<f64> = self.start.rotation * pose.rotation.inverse();
        let a_ang = rot_err.scaled_axis() * kp - w * kv;
        let a = Vector6::new(a_lin.x, a_lin.y, a_lin.z, a_ang.x, a_ang.y, a_ang.z) - jd_qd;

        let rows = &self.rows;
        let jt = DMatrix::from_fn(rows.len(), n, |r, c| j[(rows[r], c)]);
        let at = DVector::from_iterator(rows.len(), rows.iter().map(|&r| a[r]));
        let (kpn, kvn) = self.cfg.posture;
        let posture =
            DVector::from_iterator(n, (0..n).map(|i| kpn * (self.q0[i] - q[i]) - kvn * qd[i]));
        let qdd = resolve_redundancy(&jt, &at, &posture);

        // cancel the sensed contact wrench: the normal force from the sensor, the rest of
        // the wrench as a six-axis sensor sees it
        let mut wrench = m.wrench_in_world;
        let f_lin = Vector3::new(wrench[0], wrench[1], wrench[2]);
        let tangential = f_lin - self.inward * f_lin.dot(&self.inward);
        let sensed = tangential + self.inward * f_s;
        wrench[0] = sensed.x;
        wrench[1] = sensed.y;
        wrench[2] = sensed.z;
        // M qdd + v in one Newton-Euler pass
        let tau =
            self.model.inverse_dynamics_at(&frames, qd, qdd.as_slice()) + j.transpose() * wrench;
        self.signals = ControlSignals {
            x_d: s_d,
            x: depth,
            f_d,
            f_s,
            h_out,
        };
        tau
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
