//! The Nevanlinna-Pick problem in the right half-plane (step 6 of the synthesis; Doyle,
//! Francis & Tannenbaum ch. 9): given distinct points `a_i` with `Re a_i > 0` and values
//! `b_i`, find the stable `X` of least H-infinity norm with `X(a_i) = b_i`.
//!
//! The least norm `lambda_opt` is the square root of the largest eigenvalue of the
//! Pick pencil `B - lambda^2 A`, `A_ij = 1/(a_i + conj a_j)`,
//! `B_ij = b_i conj(b_j)/(a_i + conj a_j)`. The optimal interpolant is unique and is
//! `lambda_opt` times an all-pass of degree at most `m - 1`:
//! `X(s) = eps lambda d(-s)/d(s)` with `d` Hurwitz, so the conditions
//! `eps lambda d(-a_i) = b_i d(a_i)` are linear in the coefficients of `d`; their null
//! vector at `lambda_opt` gives `d`.

use crate::lti::{Poly, Tf};
use nalgebra::{Cholesky, DMatrix, SymmetricEigen};
use num_complex::Complex64;

/// The solution of a Nevanlinna-Pick problem.
#[derive(Clone, Debug)]
pub struct PickSolution {
    /// The least achievable norm.
    pub lambda: f64,
    /// The optimal interpolant, `lambda` times an all-pass.
    pub interpolant: Tf,
}

/// Why an interpolation failed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PickError {
    /// Some point is not in the open right half-plane or two points coincide.
    #[error("interpolation points must be distinct and in the open right half-plane")]
    BadPoints,
    /// The extremal polynomial was not Hurwitz (numerical breakdown).
    #[error("the optimal interpolant could not be constructed (lambda = {0})")]
    Breakdown(f64),
}

/// The least norm of a stable interpolant: `lambda_opt` of the Pick matrix.
pub fn lambda_opt(points: &[Complex64], values: &[Complex64]) -> Result<f64, PickError> {
    let m = points.len();
    if points.iter().any(|a| a.re <= 0.0)
        || (0..m)
            .any(|i| (0..i).any(|j| (points[i] - points[j]).norm() <= 1e-12 * points[i].norm()))
    {
        return Err(PickError::BadPoints);
    }
    let a = DMatrix::from_fn(m, m, |i, j| (points[i] + points[j].conj()).inv());
    let b = DMatrix::from_fn(m, m, |i, j| {
        values[i] * values[j].conj() / (points[i] + points[j].conj())
    });
    let l = Cholesky::new(a).ok_or(PickError::BadPoints)?.l();
    let l_inv = l.try_inverse().ok_or(PickError::BadPoints)?;
    let c = &l_inv * b * l_inv.adjoint();
    let c = (&c + c.adjoint()) * Complex64::new(0.5, 0.0);
    let eig = SymmetricEigen::new(c);
    let max = eig.eigenvalues.iter().copied().fold(0.0, f64::max);
    Ok(max.sqrt())
}

/// The Pick matrix `(lambda^2 - b_i conj b_j)/(a_i + conj a_j)`; positive semidefinite
/// exactly when an interpolant of norm at most `lambda` exists.
pub fn pick_matrix(points: &[Complex64], values: &[Complex64], lambda: f64) -> DMatrix<Complex64> {
    let m = points.len();
    DMatrix::from_fn(m, m, |i, j| {
        (lambda * lambda - values[i] * values[j].conj()) / (points[i] + points[j].conj())
    })
}

/// Solves the problem: `lambda_opt` and the optimal interpolant.
pub fn solve(points: &[Complex64], values: &[Complex64]) -> Result<PickSolution, PickError> {
    let lambda = lambda_opt(points, values)?;
    let m = points.len();
    if m == 1 {
        return Ok(PickSolution {
            lambda,
            interpolant: Tf::constant(values[0].re),
        });
    }
    // scale s so that the Vandermonde entries are of order one
    let sigma = (points.iter().map(|a| a.norm().ln()).sum::<f64>() / m as f64).exp();
    let scaled: Vec<Complex64> = points.iter().map(|a| a / sigma).collect();
    let mut best: Option<(f64, f64, Vec<f64>)> = None;
    for eps in [1.0, -1.0] {
        let mat = DMatrix::from_fn(m, m, |i, j| {
            let a = scaled[i];
            (-a).powi(j as i32) * (eps * lambda) - values[i] * a.powi(j as i32)
        });
        let svd = mat.svd(false, true);
        let Some(v_t) = svd.v_t else { continue };
        let (k, smallest) = svd
            .singular_values
            .iter()
            .enumerate()
            .min_by(|x, y| x.1.total_cmp(y.1))
            .map(|(k, s)| (k, *s))
            .unwrap_or((0, f64::MAX));
        let null: Vec<Complex64> = v_t.row(k).iter().map(|z| z.conj()).collect();
        let pivot = null
            .iter()
            .copied()
            .max_by(|x, y| x.norm().total_cmp(&y.norm()))
            .unwrap_or(Complex64::new(1.0, 0.0));
        let coeffs: Vec<f64> = null.iter().map(|z| (z / pivot).re).collect();
        let scale = svd.singular_values.max();
        let rel = smallest / scale.max(f64::MIN_POSITIVE);
        if best.as_ref().is_none_or(|b| rel < b.0) {
            best = Some((rel, eps, coeffs));
        }
    }
    let (_, eps, mut coeffs) = best.ok_or(PickError::Breakdown(lambda))?;
    // drop leading coefficients that are zero to rounding: the degree is then lower
    let cmax = coeffs.iter().map(|c| c.abs()).fold(0.0, f64::max);
    while coeffs.len() > 1 && coeffs[coeffs.len() - 1].abs() <= 1e-10 * cmax {
        coeffs.pop();
    }
    let d = Poly::new(coeffs);
    let roots: Vec<Complex64> = d.roots().into_iter().map(|r| r * sigma).collect();
    if roots.iter().any(|r| r.re >= 0.0) {
        return Err(PickError::Breakdown(lambda));
    }
    // X = eps lambda d(-s)/d(s) = eps lambda (-1)^k prod(s + r)/prod(s - r)
    let sign = if roots.len().is_multiple_of(2) {
        1.0
    } else {
        -1.0
    };
    let interpolant = Tf::new(
        eps * lambda * sign,
        roots.iter().map(|r| -r).collect(),
        roots.clone(),
    );
    Ok(PickSolution {
        lambda,
        interpolant,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::hinf_norm;

    fn c(x: f64) -> Complex64 {
        Complex64::new(x, 0.0)
    }

    #[test]
    fn one_point_is_the_constant() {
        let s = solve(&[c(3.81)], &[c(-0.42)]).unwrap();
        assert!((s.lambda - 0.42).abs() < 1e-15);
        assert_eq!(s.interpolant, Tf::constant(-0.42));
    }

    #[test]
    fn two_points_interpolate_with_least_norm() {
        let points = [c(3.81), c(1.01)];
        let values = [c(0.3), c(-0.2)];
        let s = solve(&points, &values).unwrap();
        for (a, b) in points.iter().zip(&values) {
            assert!(
                (s.interpolant.eval(*a) - b).norm() < 1e-12,
                "{}",
                s.interpolant
            );
        }
        let norm = hinf_norm(&s.interpolant).value;
        assert!((norm - s.lambda).abs() < 1e-12);
        // the Pick matrix is singular at lambda_opt, positive definite above, indefinite below
        let min_eig = |l: f64| {
            SymmetricEigen::new(pick_matrix(&points, &values, l))
                .eigenvalues
                .min()
        };
        assert!(min_eig(s.lambda).abs() < 1e-12);
        assert!(min_eig(s.lambda * 1.001) > 0.0);
        assert!(min_eig(s.lambda * 0.999) < 0.0);
    }

    #[test]
    fn two_point_closed_form() {
        // For real points a1, a2 and values b1, b2 the optimum solves
        // det[(l^2 - b_i b_j)/(a_i + a_j)] = 0, a quadratic in l^2.
        let (a1, a2, b1, b2): (f64, f64, f64, f64) = (2.0, 0.5, 0.7, 0.1);
        let l2 = {
            // (l^2 - b1^2)(l^2 - b2^2)/(4 a1 a2) = (l^2 - b1 b2)^2/(a1 + a2)^2
            let k = 4.0 * a1 * a2 / (a1 + a2) * 1.0 / (a1 + a2);
            // (l2 - b1^2)(l2 - b2^2) = k (l2 - b1 b2)^2
            let qa = 1.0 - k;
            let qb = -(b1 * b1 + b2 * b2) + 2.0 * k * b1 * b2;
            let qc = b1 * b1 * b2 * b2 - k * b1 * b1 * b2 * b2;
            (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa)
        };
        let s = solve(&[c(a1), c(a2)], &[c(b1), c(b2)]).unwrap();
        assert!(
            (s.lambda - l2.sqrt()).abs() < 1e-12,
            "{} vs {}",
            s.lambda,
            l2.sqrt()
        );
    }

    #[test]
    fn three_points_with_a_conjugate_pair() {
        let points = [c(2.0), Complex64::new(1.0, 3.0), Complex64::new(1.0, -3.0)];
        let v = Complex64::new(0.2, -0.1);
        let values = [c(0.5), v, v.conj()];
        let s = solve(&points, &values).unwrap();
        assert_eq!(s.interpolant.poles.len(), 2);
        for (a, b) in points.iter().zip(&values) {
            assert!((s.interpolant.eval(*a) - b).norm() < 1e-10);
        }
        assert!((hinf_norm(&s.interpolant).value - s.lambda).abs() < 1e-10);
    }
}
