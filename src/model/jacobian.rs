//! The geometric Jacobian of the tool frame and `Jdot qdot`.

use super::spatial::{bottom, cross_motion, top};
use super::{Arm, Frames};
use nalgebra::{DVector, Matrix6xX, Vector6};

/// The tool's motion at one joint state: what a controller's update starts from.
#[derive(Clone, Debug)]
pub struct ToolMotion {
    /// The arm's frames at `q`.
    pub frames: Frames,
    /// The tool's Jacobian there ([`Arm::jacobian_at`]).
    pub jacobian: Matrix6xX<f64>,
    /// The tool's twist `J qd`: linear velocity of its origin, then angular, world axes.
    pub twist: Vector6<f64>,
}

impl Arm {
    /// The tool's frames, Jacobian and twist at joint positions `q` and velocities `qd`.
    pub fn tool_motion(&self, q: &[f64], qd: &[f64]) -> ToolMotion {
        let frames = self.frames(q);
        let jacobian = self.jacobian_at(&frames);
        let twist = &jacobian * DVector::from_column_slice(qd);
        ToolMotion {
            frames,
            jacobian,
            twist,
        }
    }

    /// The 6 x n Jacobian of the tool frame: rows linear velocity of the tool origin, then
    /// angular velocity, both in world axes.
    pub fn jacobian(&self, q: &[f64]) -> Matrix6xX<f64> {
        self.jacobian_at(&self.frames(q))
    }

    /// [`Arm::jacobian`] at the configuration whose frames are `frames`.
    pub fn jacobian_at(&self, frames: &Frames) -> Matrix6xX<f64> {
        let p = frames.world_from_tool.translation.vector;
        let carriers = self.carrier_count();
        let mut j = Matrix6xX::zeros(self.dof());
        for (i, s) in frames.motion_subspace.iter().enumerate().take(carriers) {
            let w = top(s);
            let lin = bottom(s) + w.cross(&p);
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
            j.fixed_view_mut::<3, 1>(3, i).copy_from(&w);
        }
        j
    }

    /// `Jdot qdot`: the tool's linear and angular acceleration when `qdd = 0`.
    pub fn jacobian_dot_qdot(&self, q: &[f64], qd: &[f64]) -> Vector6<f64> {
        self.jacobian_dot_qdot_at(&self.frames(q), qd)
    }

    /// [`Arm::jacobian_dot_qdot`] at the configuration whose frames are `frames`.
    pub fn jacobian_dot_qdot_at(&self, frames: &Frames, qd: &[f64]) -> Vector6<f64> {
        let p = frames.world_from_tool.translation.vector;
        let mut v = Vector6::zeros();
        let mut a = Vector6::zeros();
        for (s, &qdi) in frames
            .motion_subspace
            .iter()
            .zip(qd)
            .take(self.carrier_count())
        {
            let vj = s * qdi;
            v += vj;
            a += cross_motion(&v, &vj);
        }
        let (w, alpha) = (top(&v), top(&a));
        let point_velocity = bottom(&v) + w.cross(&p);
        let lin = bottom(&a) + alpha.cross(&p) + w.cross(&point_velocity);
        Vector6::new(lin.x, lin.y, lin.z, alpha.x, alpha.y, alpha.z)
    }

    /// How many joints (from the base) move the tool.
    fn carrier_count(&self) -> usize {
        self.tool.body.map_or(0, |b| b + 1)
    }
}
