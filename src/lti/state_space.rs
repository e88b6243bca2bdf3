//! State-space realisations of discrete filters, for analyses that need the filter's
//! states: the sampled-data closed loop of the robustness analysis.

use super::Sos;
use nalgebra::DMatrix;

/// A single-input single-output discrete state-space system
/// `x[k+1] = A x[k] + B u[k]`, `y[k] = C x[k] + D u[k]`.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSpace {
    /// `A`, n x n.
    pub a: DMatrix<f64>,
    /// `B`, n x 1.
    pub b: DMatrix<f64>,
    /// `C`, 1 x n.
    pub c: DMatrix<f64>,
    /// `D`.
    pub d: f64,
}

impl StateSpace {
    /// State-space `(A, B, C, D)` of a cascade of second-order sections (transposed direct
    /// form II, two states per section).
    pub fn from_sos(sos: &Sos) -> Self {
        let n = 2 * sos.sections.len();
        let (mut a, mut b, mut c) = (
            DMatrix::zeros(n, n),
            DMatrix::zeros(n, 1),
            DMatrix::zeros(1, n),
        );
        // the input of section j is u_j = C_prev x + D_prev u; build section by section
        let mut c_in = DMatrix::<f64>::zeros(1, n); // u_j as a function of the states
        let mut d_in = 1.0; // and of the input
        for (j, s) in sos.sections.iter().enumerate() {
            let (w1, w2) = (2 * j, 2 * j + 1);
            let [b0, b1, b2] = s.b;
            let [a1, a2] = s.a;
            // y = b0 u + w1; w1+ = (b1 - a1 b0) u - a1 w1 + w2; w2+ = (b2 - a2 b0) u - a2 w1
            for k in 0..n {
                a[(w1, k)] += (b1 - a1 * b0) * c_in[(0, k)];
                a[(w2, k)] += (b2 - a2 * b0) * c_in[(0, k)];
            }
            a[(w1, w1)] -= a1;
            a[(w1, w2)] += 1.0;
            a[(w2, w1)] -= a2;
            b[(w1, 0)] += (b1 - a1 * b0) * d_in;
            b[(w2, 0)] += (b2 - a2 * b0) * d_in;
            let mut c_out = c_in.clone() * b0;
            c_out[(0, w1)] += 1.0;
            c_in = c_out;
            d_in *= b0;
        }
        c.copy_from(&c_in);
        Self { a, b, c, d: d_in }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::{DiscreteTf, Method, Tf};

    #[test]
    fn sos_state_space_reproduces_the_filter() {
        let h = Tf::from_real(3.0, &[-2.0, -30.0], &[-1.0, -50.0, -400.0]);
        let sos = DiscreteTf::from_continuous(&h, 1e-3, Method::Matched).to_sos();
        let StateSpace { a, b, c, d } = StateSpace::from_sos(&sos);
        let mut f = sos.filter();
        let mut x = DMatrix::<f64>::zeros(a.nrows(), 1);
        for k in 0..50 {
            let u = if k % 7 == 0 { 1.0 } else { -0.3 };
            let y = (&c * &x)[(0, 0)] + d * u;
            x = &a * &x + &b * u;
            assert!((y - f.step(u)).abs() < 1e-12);
        }
    }
}
