//! The arm's command interface: what a controller's command means to the robot. `Effort`
//! is a joint torque, applied as it is (Franka's torque interface). `Position` and
//! `Velocity` are targets for the robot's own joint servo, which the plant runs at the
//! physics rate on the target held since the last control instant (UR's `servoj`, KUKA's
//! position interfaces, ros2_control's `position` and `velocity` command interfaces).
//!
//! The servo is a computed-torque joint servo on the robot's own model (the URDF, not the
//! controller's model with its mass error), with its bandwidth as the robot maker states
//! it:
//!
//! ```text
//! Position:  v* = clamp(omega/(2 zeta) (clamp(q_t, limits) - q), +-v_max)
//!            tau = M(q) 2 zeta omega (v* - qd) + v(q, qd)
//! Velocity:  v* = clamp(qd_t, +-v_max)
//!            tau = M(q) omega (v* - qd) + v(q, qd)
//! ```
//!
//! Unclamped, each joint of the position servo follows `qdd + 2 zeta omega qd + omega^2 q =
//! omega^2 q_t` (the velocity servo `qdd + omega qd = omega qd_t`) plus `M^-1 J^T` times
//! the contact wrench; the joint's `<limit velocity>` bounds the speed demand, and the
//! plant then cuts the torque to `<limit effort>` as for any command. What the servo does
//! not know are the plant's joint friction and damping.

use crate::model::Arm;
use nalgebra::DVector;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// The arm's command interface (`arm.interface` of a scenario).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum CommandInterface {
    /// Joint torques, N m (N for prismatic joints).
    #[default]
    Effort,
    /// Joint position targets, rad (m), for the robot's position servo.
    Position(PositionServo),
    /// Joint velocity targets, rad/s (m/s), for the robot's velocity servo.
    Velocity(VelocityServo),
}

/// The robot's joint position servo.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PositionServo {
    /// Its bandwidth `omega / 2 pi`, Hz: each joint's natural frequency.
    pub bandwidth: f64,
    /// Its damping ratio `zeta` (default 1: critically damped).
    #[serde(default = "critical")]
    pub damping_ratio: f64,
}

/// The robot's joint velocity servo.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VelocityServo {
    /// Its bandwidth `omega / 2 pi`, Hz: each joint's speed follows its target with time
    /// constant `1 / omega`.
    pub bandwidth: f64,
}

fn critical() -> f64 {
    1.0
}

/// The largest servo gain per physics step the plant accepts, `2 zeta omega dt` (or
/// `omega dt`): an explicit velocity loop is stable below 2, and within a few per cent of
/// its continuous response below 0.5.
pub const MAX_GAIN_PER_STEP: f64 = 0.5;

/// Why a joint servo cannot run as set.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ServoError {
    /// A position servo's damping ratio that is not positive.
    #[error("damping_ratio must be positive, found {0}")]
    DampingRatio(f64),
    /// A bandwidth that is not positive.
    #[error("bandwidth must be positive, found {0}")]
    Bandwidth(f64),
    /// A servo too fast for the physics step.
    #[error(
        "the servo's gain per physics step, {gain:.3}, is over {MAX_GAIN_PER_STEP}: lower {lower}, or use a physics step below {max_step:.3e} s"
    )]
    TooFast {
        /// Its gain per physics step.
        gain: f64,
        /// What to lower.
        lower: &'static str,
        /// The largest physics step it runs at, s.
        max_step: f64,
    },
}

impl CommandInterface {
    /// Its name, as the protocol's hello message gives it.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Effort => "effort",
            Self::Position(_) => "position",
            Self::Velocity(_) => "velocity",
        }
    }

    /// Why its settings cannot run at physics step `dt`, if they cannot.
    pub fn check(&self, dt: f64) -> Result<(), ServoError> {
        // the velocity loop's gain is `2 zeta omega` (position) or `omega` (velocity)
        let (bandwidth, factor, lower) = match self {
            Self::Effort => return Ok(()),
            Self::Position(p) => {
                let zeta = p.damping_ratio;
                if !(zeta.is_finite() && zeta > 0.0) {
                    return Err(ServoError::DampingRatio(zeta));
                }
                (
                    p.bandwidth,
                    2.0 * zeta,
                    "the bandwidth or the damping ratio",
                )
            }
            Self::Velocity(v) => (v.bandwidth, 1.0, "the bandwidth"),
        };
        if !(bandwidth.is_finite() && bandwidth > 0.0) {
            return Err(ServoError::Bandwidth(bandwidth));
        }
        let per_second = factor * TAU * bandwidth;
        let gain = per_second * dt;
        if gain > MAX_GAIN_PER_STEP {
            return Err(ServoError::TooFast {
                gain,
                lower,
                max_step: MAX_GAIN_PER_STEP / per_second,
            });
        }
        Ok(())
    }

    /// The joint torques the robot applies for `command` at joint state `q`, `qd` of
    /// `arm` (the URDF's), with the joints' speed demand bounded by `<limit velocity>`
    /// when `speed_limits`.
    pub fn torques(
        &self,
        arm: &Arm,
        q: &[f64],
        qd: &[f64],
        command: &[f64],
        speed_limits: bool,
    ) -> Vec<f64> {
        // the velocity loop's gain, and the position loop's (position servo only)
        let (omega, position_gain) = match self {
            Self::Effort => return command.to_vec(),
            Self::Position(p) => {
                let omega = TAU * p.bandwidth;
                (
                    2.0 * p.damping_ratio * omega,
                    omega / (2.0 * p.damping_ratio),
                )
            }
            Self::Velocity(v) => (TAU * v.bandwidth, 0.0),
        };
        let acceleration = DVector::from_iterator(
            arm.dof(),
            arm.joints.iter().enumerate().map(|(i, j)| {
                let demand = match self {
                    Self::Position(_) => {
                        let target = match j.limits {
                            Some((lo, hi)) => command[i].clamp(lo, hi),
                            None => command[i],
                        };
                        position_gain * (target - q[i])
                    }
                    _ => command[i],
                };
                let v = match j.velocity.filter(|_| speed_limits) {
                    Some(m) => demand.clamp(-m, m),
                    None => demand,
                };
                omega * (v - qd[i])
            }),
        );
        let frames = arm.frames(q);
        let tau = arm.mass_matrix_at(&frames) * acceleration + arm.bias_at(&frames, qd);
        tau.as_slice().to_vec()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_link() -> Arm {
        let urdf = r#"<robot name="r">
          <link name="base"/>
          <link name="l1"><inertial><origin xyz="0.3 0 0"/><mass value="2"/>
            <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
          <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
            <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="100" velocity="0.5"/></joint>
        </robot>"#;
        Arm::from_urdf_str(urdf, None, "test").unwrap()
    }

    #[test]
    fn effort_commands_are_the_torques() {
        let arm = one_link();
        let tau = CommandInterface::Effort.torques(&arm, &[0.2], &[0.1], &[3.5], true);
        assert_eq!(tau, [3.5]);
    }

    #[test]
    fn the_position_servo_is_a_second_order_system_on_the_arms_model() {
        let arm = one_link();
        let servo = CommandInterface::Position(PositionServo {
            bandwidth: 2.0,
            damping_ratio: 0.7,
        });
        let (q, qd, target) = (0.1, 0.05, 0.3);
        let tau = servo.torques(&arm, &[q], &[qd], &[target], false)[0];
        // a single link about y: M = I_yy + m r^2, gravity m g r cos(q) about the axis
        let w = TAU * 2.0;
        let qdd = w * w * (target - q) - 2.0 * 0.7 * w * qd;
        let m = 0.02 + 2.0 * 0.3 * 0.3;
        let expected = m * qdd + arm.gravity_torques(&[q])[0];
        assert!(
            (tau - expected).abs() < 1e-12 * expected.abs(),
            "{tau} vs {expected}"
        );
        assert!(
            arm.gravity_torques(&[q])[0].abs() > 1.0,
            "gravity is in the test"
        );
    }

    #[test]
    fn targets_are_cut_to_the_joint_limits_and_speeds_to_the_velocity_limit() {
        let arm = one_link();
        let servo = CommandInterface::Position(PositionServo {
            bandwidth: 1.0,
            damping_ratio: 1.0,
        });
        let g = arm.gravity_torques(&[0.0])[0];
        let m = 0.02 + 2.0 * 0.3 * 0.3;
        let w = TAU;
        // a target past the upper limit 1 rad: the demand is w/2 (1 - 0) = 3.14 rad/s,
        // over the 0.5 rad/s limit
        let limited = servo.torques(&arm, &[0.0], &[0.0], &[5.0], true)[0];
        assert!((limited - (m * 2.0 * w * 0.5 + g)).abs() < 1e-12);
        let free = servo.torques(&arm, &[0.0], &[0.0], &[5.0], false)[0];
        assert!((free - (m * w * w * 1.0 + g)).abs() < 1e-12);
        let velocity = CommandInterface::Velocity(VelocityServo { bandwidth: 1.0 });
        let v = velocity.torques(&arm, &[0.0], &[0.1], &[-2.0], true)[0];
        assert!((v - (m * w * (-0.5 - 0.1) + g)).abs() < 1e-12);
    }

    #[test]
    fn a_servo_too_fast_for_the_step_is_refused() {
        let servo = CommandInterface::Position(PositionServo {
            bandwidth: 50.0,
            damping_ratio: 1.0,
        });
        assert!(servo.check(1e-4).is_ok());
        let e = servo.check(1e-3).unwrap_err().to_string();
        assert!(e.contains("0.628") && e.contains("below 7.958e-4 s"), "{e}");
        let bad = CommandInterface::Velocity(VelocityServo { bandwidth: -1.0 });
        assert_eq!(bad.check(1e-3), Err(ServoError::Bandwidth(-1.0)));
    }
}
