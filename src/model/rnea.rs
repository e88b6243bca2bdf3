//! Inverse dynamics by the recursive Newton-Euler algorithm:
//! `tau = M(q) qdd + v(q, qd)`, with `v` gravity, Coriolis, centrifugal and the URDF's
//! joint damping.

use super::spatial::{cross_force, cross_motion, join};
use super::{Arm, Frames};
use nalgebra::{DVector, Vector3, Vector6};

impl Arm {
    /// Joint torques (forces for prismatic joints) that produce `qdd` at `(q, qd)`.
    pub fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> DVector<f64> {
        self.rnea(&self.frames(q), qd, qdd, &self.gravity)
    }

    /// [`Arm::inverse_dynamics`] at the configuration whose frames are `frames`.
    pub fn inverse_dynamics_at(&self, frames: &Frames, qd: &[f64], qdd: &[f64]) -> DVector<f64> {
        self.rnea(frames, qd, qdd, &self.gravity)
    }

    /// The bias forces `v(q, qd)`: gravity (9.81 m/s^2 along -z of the base), Coriolis,
    /// centrifugal and joint damping (`inverse_dynamics` with `qdd = 0`).
    pub fn bias(&self, q: &[f64], qd: &[f64]) -> DVector<f64> {
        self.bias_at(&self.frames(q), qd)
    }

    /// [`Arm::bias`] at the configuration whose frames are `frames`.
    pub fn bias_at(&self, frames: &Frames, qd: &[f64]) -> DVector<f64> {
        let zeros = vec![0.0; self.dof()];
        self.rnea(frames, qd, &zeros, &self.gravity)
    }

    /// The gravity torques `g(q)` alone.
    pub fn gravity_torques(&self, q: &[f64]) -> DVector<f64> {
        let zeros = vec![0.0; self.dof()];
        self.rnea(&self.frames(q), &zeros, &zeros, &self.gravity)
    }

    fn rnea(
        &self,
        frames: &Frames,
        qd: &[f64],
        qdd: &[f64],
        gravity: &Vector3<f64>,
    ) -> DVector<f64> {
        let n = self.dof();
        // the base accelerates upwards instead of gravity pulling down
        let mut v = Vector6::zeros();
        let mut a = join(&Vector3::zeros(), &(-gravity));
        let mut forces = Vec::with_capacity(n);
        for i in 0..n {
            let s = &frames.motion_subspace[i];
            let vj = s * qd[i];
            v += vj;
            a += s * qdd[i] + cross_motion(&v, &vj);
            let inertia = &frames.spatial_inertia[i];
            forces.push(inertia * a + cross_force(&v, &(inertia * v)));
        }
        let mut tau = DVector::zeros(n);
        let mut f = Vector6::zeros();
        for i in (0..n).rev() {
            f += forces[i];
            tau[i] = frames.motion_subspace[i].dot(&f) + self.joints[i].damping * qd[i];
        }
        tau
    }
}
