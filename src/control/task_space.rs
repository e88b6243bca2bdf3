//! Task-space pieces the controllers share: the Jacobian's rows an arm can move, the pose
//! and orientation errors, the posture spring of the null space, the damped inverse.

use crate::model::Arm;
use nalgebra::{DMatrix, DVector, Dyn, Isometry3, Matrix6xX, OMatrix, UnitQuaternion};
use nalgebra::{Vector3, Vector6, U6};

/// The rows of the 6 x n Jacobian that the arm can move at `q`: all six for a spatial arm,
/// x, z and pitch for a planar arm in the x-z plane.
pub fn task_rows(arm: &Arm, q: &[f64]) -> Vec<usize> {
    let j = arm.jacobian(q);
    (0..6).filter(|&r| j.row(r).norm() > 1e-9).collect()
}

/// The rows `rows` of the 6 x n Jacobian `j`.
pub fn task_jacobian(j: &Matrix6xX<f64>, rows: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), j.ncols(), |r, c| j[(rows[r], c)])
}

/// The rotation vector of `R_a R_b^T`: how far `b` is turned from `a`.
pub fn orientation_error(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> Vector3<f64> {
    let r: UnitQuaternion<f64> = a * b.inverse();
    r.scaled_axis()
}

/// The posture spring `k (q0 - q) - d qd`, joint by joint.
pub fn posture(q0: &[f64], q: &[f64], qd: &[f64], (k, d): (f64, f64)) -> DVector<f64> {
    DVector::from_iterator(
        q.len(),
        (0..q.len()).map(|i| k * (q0[i] - q[i]) - d * qd[i]),
    )
}

/// `(J^T J + a I)^-1 J^T`, the damped least-squares inverse of `j`.
pub fn damped_inverse(j: &Matrix6xX<f64>, a: f64) -> OMatrix<f64, Dyn, U6> {
    let n = j.ncols();
    let jt = j.transpose();
    let normal: DMatrix<f64> = &jt * j + DMatrix::identity(n, n) * a;
    match normal.clone().cholesky() {
        Some(c) => c.solve(&jt),
        None => normal
            .pseudo_inverse(1e-12)
            .map(|p| p * &jt)
            .unwrap_or_else(|_| OMatrix::<f64, Dyn, U6>::zeros(n)),
    }
}

/// The pose error `a - b`: translation, then the rotation vector of `R_a R_b^T`.
pub fn pose_error(a: &Isometry3<f64>, b: &Isometry3<f64>) -> Vector6<f64> {
    let p = a.translation.vector - b.translation.vector;
    let w = orientation_error(&a.rotation, &b.rotation);
    Vector6::new(p.x, p.y, p.z, w.x, w.y, w.z)
}
