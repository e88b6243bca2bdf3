//! The linear loop of a plan's admittance controller ([`AdmittanceLoop`]): the servo of
//! the arm's `Position` interface, the arm's effective mass along the normal and the
//! controller's pseudo-inverse there, both at the configuration where the tool meets the
//! nominal surface, and the admittance's settings on the normal axis. With a case's
//! environment and sensor it is the loop the case is predicted with.

use super::rates::Rates;
use crate::control::{damped_inverse, pose_error, AdmittanceConfig};
use crate::model::Arm;
use crate::robust::admittance::AdmittanceLoop;
use crate::robust::plant::Environment;
use crate::robust::sampled::SensorModel;
use crate::sim::{CommandInterface, Integrator};
use nalgebra::{DVector, Isometry3, Vector3, Vector6};
use std::f64::consts::TAU;

/// What a plan knows of its admittance loop before a case's environment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdmittanceModel {
    servo: (f64, f64),
    compliance: f64,
    projection: f64,
    admittance: (f64, f64, f64),
    joint_damping: f64,
    filter: f64,
}

/// Gauss-Newton steps to the contact configuration (each converges quadratically; the
/// tool moves centimetres).
const IK_STEPS: usize = 50;

impl AdmittanceModel {
    /// The model of `cfg` on `arm` (the URDF's: the robot's own servo and inertia) from
    /// `q0`, the tool moved `depth` along the inward normal `-outward`; `None` unless the
    /// interface is `Position` and the normal lies along a world axis (the admittance's
    /// axes), where the loop along the normal is the axis's own.
    pub fn new(
        cfg: &AdmittanceConfig,
        interface: CommandInterface,
        arm: &Arm,
        q0: &[f64],
        outward: &Vector3<f64>,
        depth: f64,
    ) -> Option<Self> {
        let CommandInterface::Position(servo) = interface else {
            return None;
        };
        let n = outward.normalize();
        let axis = (0..3).find(|&i| (n[i].abs() - 1.0).abs() < 1e-12)?;
        let start = arm.frames(q0).world_from_tool;
        let goal = Isometry3::from_parts(
            (start.translation.vector - n * depth).into(),
            start.rotation,
        );
        let mut q = DVector::from_column_slice(q0);
        for _ in 0..IK_STEPS {
            let frames = arm.frames(q.as_slice());
            let j = arm.jacobian_at(&frames);
            q += damped_inverse(&j, 0.0) * pose_error(&goal, &frames.world_from_tool);
        }
        let frames = arm.frames(q.as_slice());
        let j = arm.jacobian_at(&frames);
        let m_inv = arm.mass_matrix_at(&frames).try_inverse()?;
        let n6 = Vector6::new(n.x, n.y, n.z, 0.0, 0.0, 0.0);
        let jn = j.transpose() * n6;
        let compliance = (jn.transpose() * &m_inv * &jn)[(0, 0)];
        let projection = n6.dot(&(&j * (damped_inverse(&j, cfg.alpha) * n6)));
        let (m, k) = (cfg.mass[axis], cfg.stiffness[axis]);
        Some(Self {
            servo: (TAU * servo.bandwidth, servo.damping_ratio),
            compliance,
            projection,
            admittance: (m, 2.0 * cfg.damping_ratio[axis] * (m * k).sqrt(), k),
            joint_damping: cfg.joint_damping,
            filter: if cfg.selected_axes[axis] {
                cfg.filter_coefficient
            } else {
                0.0
            },
        })
    }

    /// The loop on `env`, read through `sensor`, at `rates`, its body stepped by
    /// `integrator`.
    pub fn at(
        &self,
        env: Environment,
        sensor: SensorModel,
        rates: &Rates,
        integrator: Integrator,
    ) -> AdmittanceLoop {
        AdmittanceLoop {
            servo: self.servo,
            compliance: self.compliance,
            projection: self.projection,
            admittance: self.admittance,
            joint_damping: self.joint_damping,
            filter: self.filter,
            env,
            body_mass: integrator.step_mass(env.mass, env.damping, env.stiffness, rates.dt),
            sensor,
            dt: rates.dt,
            period_steps: rates.period_steps,
            delay: rates.delay,
        }
    }
}
