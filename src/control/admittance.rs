//! An admittance controller on the position interface, with the semantics of
//! ros2_control's `admittance_controller` (its `AdmittanceRule`), every quantity in world
//! axes at the tool frame:
//!
//! ```text
//! F      = alpha_f F_err + (1 - alpha_f) F            the wrench error, smoothed
//! X      = pose(q) - pose(q_ref)                       where the tool is, from its reference
//! Xdd    = M^-1 (S_sel F - D Xd_a - K X)               D = 2 zeta sqrt(M K), per axis
//! qdd_a  = J^+ Xdd - d_j qd_a                          J^+ = (J^T J + a I)^-1 J^T at q
//! qd_a  += qdd_a T,  q_a += qd_a T,  Xd_a = J qd_a     integrated at the control period T
//! q_t    = q_ref + q_a                                 the servo's target
//! ```
//!
//! with `M`, `zeta`, `K` six values each (x, y, z, rx, ry, rz), `S_sel` the selected axes,
//! `d_j` the joint damping and `alpha_f` the sensor filter's coefficient. ros2_control's
//! rule takes the measured wrench; the force task here makes it the wrench error: the
//! force the environment pushes back with less the reaction of the desired force
//! `f_d n`, so the offset moves the tool in when it presses too little. The reference
//! joint positions `q_ref` follow the task's reference pose (the start pose moved along the
//! inward normal by the reference depth, held at contact, and along the surface by the
//! task's path) by one damped least-squares
//! step per control period from `q0` (the role of the joint trajectory ros2_control's
//! controller is chained to).
//!
//! At rest, with `K_n` the stiffness on the normal axis, the force is `f_d - K_n (x -
//! x_ref)` with `x` the tool's depth and `x_ref` the reference's: on an environment of
//! stiffness `K_E` with rest surface at `x_0` it is `K_E (f_d - K_n (x_0 - x_ref)) / (K_E +
//! K_n)`, whatever the servo (tests/admittance.rs). With `K_n = 0` it integrates the force
//! error, damped by the joint damping alone (`D = 0` there, as in ros2_control).

use super::task_space::{damped_inverse, pose_error};
use super::{ContactDetector, Controller, ControllerFault, Observation, Setup};
use crate::model::Arm;
use nalgebra::{DVector, Isometry3, Vector3, Vector6};

/// The admittance controller's settings, ros2_control's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdmittanceConfig {
    /// Virtual mass per axis (x, y, z in kg; rx, ry, rz in kg m^2).
    pub mass: [f64; 6],
    /// Damping ratio per axis: `D = 2 zeta sqrt(M K)`.
    pub damping_ratio: [f64; 6],
    /// Stiffness per axis (N/m; N m/rad).
    pub stiffness: [f64; 6],
    /// The axes the wrench acts on.
    pub selected_axes: [bool; 6],
    /// Damping of the admittance's joint motion, 1/s.
    pub joint_damping: f64,
    /// The sensor filter's coefficient `alpha_f` (1: no smoothing).
    pub filter_coefficient: f64,
    /// The damping `a` of the Jacobian's pseudo-inverse.
    pub alpha: f64,
}

/// The admittance controller.
pub struct AdmittanceController {
    cfg: AdmittanceConfig,
    /// `D` per axis.
    damping: Vector6<f64>,
    signal_names: Vec<String>,
    case: Option<Running>,
}

/// The state of one case.
struct Running {
    model: Arm,
    inward: Vector3<f64>,
    start: Isometry3<f64>,
    period: f64,
    /// The reference joint positions.
    q_ref: DVector<f64>,
    /// The admittance's joint offset and its rate.
    q_a: DVector<f64>,
    qd_a: DVector<f64>,
    /// The admittance's velocity at the tool, `J qd_a`.
    xd_a: Vector6<f64>,
    /// The smoothed wrench error.
    wrench: Vector6<f64>,
    /// The sensor's free-space statistics, for its tare.
    free_space: ContactDetector,
}

impl AdmittanceController {
    /// The controller of `cfg`, to be reset before its first case.
    pub fn new(cfg: AdmittanceConfig) -> Self {
        let damping = Vector6::from_fn(|i, _| {
            2.0 * cfg.damping_ratio[i] * (cfg.mass[i] * cfg.stiffness[i]).sqrt()
        });
        Self {
            cfg,
            damping,
            signal_names: vec!["offset".to_string(), "force_error".to_string()],
            case: None,
        }
    }
}

impl Controller for AdmittanceController {
    /// `offset`: the admittance's offset of the target along the inward normal, m;
    /// `force_error`: the smoothed force error along it, `f_d - f`, N.
    fn signal_names(&self) -> &[String] {
        &self.signal_names
    }

    fn reset(&mut self, setup: Setup) -> Result<(), ControllerFault> {
        let model = setup.model;
        let n = model.dof();
        self.case = Some(Running {
            start: model.frames(&setup.q0).world_from_tool,
            inward: setup.inward.normalize(),
            period: setup.period,
            q_ref: DVector::from_column_slice(&setup.q0),
            q_a: DVector::zeros(n),
            qd_a: DVector::zeros(n),
            xd_a: Vector6::zeros(),
            wrench: Vector6::zeros(),
            free_space: ContactDetector::default(),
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
        let run = self.case.as_mut().ok_or_else(ControllerFault::not_reset)?;
        let c = &self.cfg;
        let r = obs.reference;
        if r.contact.is_none() {
            run.free_space.observe(obs.wrench.normal);
        }

        // the reference joint positions: one damped least-squares step to the reference pose
        let goal = Isometry3::from_parts(
            (run.start.translation.vector + run.inward * r.depth + r.path.offset).into(),
            run.start.rotation,
        );
        let at_ref = run.model.frames(run.q_ref.as_slice());
        let j_ref = run.model.jacobian_at(&at_ref);
        let step = damped_inverse(&j_ref, c.alpha) * pose_error(&goal, &at_ref.world_from_tool);
        run.q_ref += step;
        let reference = run.model.frames(run.q_ref.as_slice()).world_from_tool;

        // the wrench error on the robot: the environment's push less the desired force's
        let normal = obs.wrench.normal - run.free_space.tare();
        let push = obs.wrench.tangential + run.inward * normal;
        let error = run.inward * r.force - push;
        let m = -obs.wrench.moment;
        let raw = Vector6::new(error.x, error.y, error.z, m.x, m.y, m.z);
        run.wrench = raw * c.filter_coefficient + run.wrench * (1.0 - c.filter_coefficient);
        let selected = Vector6::from_fn(|i, _| {
            if c.selected_axes[i] {
                run.wrench[i]
            } else {
                0.0
            }
        });

        // the admittance law at the current configuration
        let frames = run.model.frames(obs.q);
        let x = pose_error(&frames.world_from_tool, &reference);
        let stiffness = Vector6::from_column_slice(&c.stiffness);
        let xdd = (selected - self.damping.component_mul(&run.xd_a) - stiffness.component_mul(&x))
            .component_div(&Vector6::from_column_slice(&c.mass));
        let j = run.model.jacobian_at(&frames);
        let qdd_a = damped_inverse(&j, c.alpha) * xdd - &run.qd_a * c.joint_damping;
        run.qd_a += qdd_a * run.period;
        run.q_a += &run.qd_a * run.period;
        run.xd_a = &j * &run.qd_a;

        let target = &run.q_ref + &run.q_a;
        command.copy_from_slice(target.as_slice());
        let at_target = run.model.frames(target.as_slice()).world_from_tool;
        signals[0] = (at_target.translation.vector - reference.translation.vector).dot(&run.inward);
        signals[1] = Vector3::new(run.wrench[0], run.wrench[1], run.wrench[2]).dot(&run.inward);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{Approach, NominalEnvironment, Reference, SensedWrench};
    use crate::sim::CommandInterface;
    use nalgebra::Point3;

    fn planar3() -> Arm {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/planar3.urdf");
        Arm::from_urdf_file(std::path::Path::new(path), Some("ee")).unwrap()
    }

    /// The admittance on planar3 with a perfect servo (the arm at the target at once),
    /// pressed by a force error of 10 N along the inward normal `-z` (the tool in free
    /// space, the references asking for 10 N): where its target comes to rest.
    fn settle(stiffness_z: f64, alpha: f64, seconds: f64) -> (f64, Vector6<f64>) {
        let arm = planar3();
        let q0 = vec![-0.3, 1.2, 0.6707963267948966];
        let cfg = AdmittanceConfig {
            mass: [1.0, 1.0, 1.0, 0.1, 0.1, 0.1],
            damping_ratio: [1.0; 6],
            stiffness: [500.0, 500.0, stiffness_z, 50.0, 50.0, 50.0],
            selected_axes: [true; 6],
            joint_damping: 5.0,
            filter_coefficient: 1.0,
            alpha,
        };
        let mut c = AdmittanceController::new(cfg);
        c.reset(Setup {
            case: 0,
            model: arm.clone(),
            q0: q0.clone(),
            period: 1e-3,
            inward: Vector3::new(0.0, 0.0, -1.0),
            surface_point: Point3::origin(),
            nominal: NominalEnvironment {
                stiffness: 1e5,
                damping: 0.0,
                mass: 0.0,
            },
            approach: Approach {
                distance: 0.0,
                duration: 0.0,
                speed: 1.0,
            },
            path: None,
            contact_threshold: 0.1,
            interface: CommandInterface::Position(crate::sim::PositionServo {
                bandwidth: 20.0,
                damping_ratio: 1.0,
            }),
            parameters: Vec::new(),
        })
        .unwrap();
        let (mut q, qd) = (q0.clone(), vec![0.0; 3]);
        let mut signals = [0.0; 2];
        for k in 0..(seconds * 1e3) as usize {
            let obs = Observation {
                time: k as f64 * 1e-3,
                q: &q,
                qd: &qd,
                wrench: SensedWrench {
                    normal: 0.0,
                    tangential: Vector3::zeros(),
                    moment: Vector3::zeros(),
                },
                reference: Reference {
                    force: 10.0,
                    contact: Some(0.0),
                    ..Reference::default()
                },
            };
            let mut command = vec![0.0; 3];
            c.update(&obs, &mut command, &mut signals).unwrap();
            q = command;
        }
        let start = arm.frames(&q0).world_from_tool;
        (
            signals[0],
            pose_error(&arm.frames(&q).world_from_tool, &start),
        )
    }

    #[test]
    fn at_rest_the_stiffness_balances_the_force_error() {
        // S_z X_z = F_z: the target 10 N / 100 N/m = 0.1 m in, the other axes held
        let (offset, x) = settle(100.0, 0.01, 6.0);
        assert!((offset - 0.1).abs() < 1e-9, "{offset}");
        assert!((x[2] + 0.1).abs() < 1e-9, "{x}");
        for i in [0, 4] {
            assert!(x[i].abs() < 1e-9, "axis {i}: {x}");
        }
    }

    #[test]
    fn without_stiffness_the_force_error_integrates() {
        // along z alone, M xdd = F - M d_j xd, integrated as the controller does at T:
        // v += T (F/M - d_j v), x += T v (the exact pseudo-inverse: alpha = 0), over 30
        // ms: 4 mm, where the arm's curvature (the joint-space integration against the
        // straight line) is within 1e-3 of it (0.4% over 0.1 s)
        let (offset, _) = settle(0.0, 0.0, 0.03);
        let (mut v, mut x) = (0.0, 0.0);
        for _ in 0..30 {
            v += 1e-3 * (10.0 / 1.0 - 5.0 * v);
            x += 1e-3 * v;
        }
        println!("offset {offset} m, the scalar recursion's {x} m");
        assert!((offset - x).abs() < 1e-3 * x, "{offset} vs {x}");
    }
}
