//! The joint-space mass matrix by the composite-rigid-body algorithm.

use super::{Arm, Frames};
use nalgebra::{DMatrix, DVector, Matrix6, Point3, Vector3};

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

    /// The apparent mass of the tool at the world point `p` along the unit direction `n`,
    /// `(w^T M^-1 w)^-1` with `w = J_p^T n`, `J_p` the Jacobian of the point `p` carried
    /// with the tool: the mass that a force along `n` at `p` accelerates while the joint
    /// torques stay as they are (one direction of the operational-space inertia).
    /// Infinite where no joint moves `p` along `n`.
    pub fn apparent_mass(&self, q: &[f64], p: &Point3<f64>, n: &Vector3<f64>) -> f64 {
        let frames = self.frames(q);
        let w = self.point_row(&frames, p, n);
        let inverse = self
            .mass_matrix_at(&frames)
            .cholesky()
            .map_or(0.0, |c| w.dot(&c.solve(&w)));
        1.0 / inverse
    }

    /// The acceleration along the unit direction `n` of the world point `p` carried with
    /// the tool that the joint torques `tau` give the arm at rest at `q`, `w^T M^-1 tau`
    /// with `w = J_p^T n` (0 where the mass matrix is singular).
    pub fn acceleration_along(
        &self,
        q: &[f64],
        p: &Point3<f64>,
        n: &Vector3<f64>,
        tau: &DVector<f64>,
    ) -> f64 {
        let frames = self.frames(q);
        let w = self.point_row(&frames, p, n);
        self.mass_matrix_at(&frames)
            .cholesky()
            .map_or(0.0, |c| w.dot(&c.solve(tau)))
    }

    /// `J_p^T n`: how each joint's rate moves the point `p` carried with the tool along
    /// `n`.
    fn point_row(&self, frames: &Frames, p: &Point3<f64>, n: &Vector3<f64>) -> DVector<f64> {
        let j = self.jacobian_at(frames);
        // the velocity of p is v + w x r, so n . (w x r) = w . (r x n)
        let r = p.coords - frames.world_from_tool.translation.vector;
        let rxn = r.cross(n);
        DVector::from_fn(self.dof(), |i, _| {
            j.fixed_view::<3, 1>(0, i).dot(n) + j.fixed_view::<3, 1>(3, i).dot(&rxn)
        })
    }
}
