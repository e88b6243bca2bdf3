//! The joint-space mass matrix by the composite-rigid-body algorithm.

use super::{Arm, Frames};
use nalgebra::{DMatrix, Matrix6};

impl Arm {
    /// `M(q)`, symmetric positive definite.
    pub fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        self.mass_matrix_at(&self.frames(q))
    }

    /// [`Arm::mass_matrix`] at the configuration whose frames are `frames`.
    pub fn mass_matrix_at(&self, frames: &Frames) -> DMatrix<f64> {
        let n = self.dof();
        let mut m = DMatrix::zeros(n, n);
        let mut composite = Matrix6::zeros();
        for i in (0..n).rev() {
            composite += frames.spatial_inertia[i];
            let f = composite * frames.motion_subspace[i];
            for j in 0..=i {
                let mij = frames.motion_subspace[j].dot(&f);
                m[(i, j)] = mij;
                m[(j, i)] = mij;
            }
        }
        m
    }
}
