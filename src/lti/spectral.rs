//! Para-Hermitian rational functions and their spectral factors.
//!
//! A real-rational para-Hermitian `F` (`F~ = F`, with `F~(s) := F(-s)`) is even in `s`,
//! so it is a rational function of `x = -s^2`, which equals `omega^2` on the imaginary
//! axis. [`Spectrum`] keeps it in that variable, `F = gain prod(x - a_i) / prod(x - b_j)`:
//! sums need roots of polynomials of half the degree, and a spectral factor takes, for
//! each root `a` in `x`, the left-half-plane root `s = -sqrt(-a)` of `-s^2 = a`.

use super::tf::Tf;
use num_complex::Complex64;

/// A para-Hermitian rational function as a function of `x = omega^2`.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrum {
    /// Factor in front of the monic products in `x`.
    pub gain: f64,
    /// Roots of the numerator in `x`.
    pub zeros: Vec<Complex64>,
    /// Roots of the denominator in `x`.
    pub poles: Vec<Complex64>,
}

impl Spectrum {
    /// The constant `k`.
    pub fn constant(k: f64) -> Self {
        Self {
            gain: k,
            zeros: vec![],
            poles: vec![],
        }
    }

    /// `F~ F`, equal to `|F(j omega)|^2` on the axis: each zero `z` of `F` gives the factor
    /// `(s - z)(-s - z) = z^2 - s^2 = x + z^2`, a root at `x = -z^2`; poles likewise.
    pub fn abs_sq(f: &Tf) -> Self {
        // F~F = g^2 prod (z^2 - s^2)/prod (p^2 - s^2) = g^2 prod (x + z^2)/prod (x + p^2)
        Self {
            gain: f.gain * f.gain,
            zeros: f.zeros.iter().map(|z| -z * z).collect(),
            poles: f.poles.iter().map(|p| -p * p).collect(),
        }
    }

    /// Value at `omega` (real for real `omega`).
    pub fn eval(&self, omega: f64) -> f64 {
        if omega.is_infinite() {
            return self.to_x_tf().freq(f64::INFINITY).re;
        }
        self.to_x_tf().eval(Complex64::new(omega * omega, 0.0)).re
    }

    /// The same function as a rational function of `x` (for arithmetic).
    fn to_x_tf(&self) -> Tf {
        Tf::new(self.gain, self.zeros.clone(), self.poles.clone())
    }

    fn from_x_tf(t: Tf) -> Self {
        Self {
            gain: t.gain,
            zeros: t.zeros,
            poles: t.poles,
        }
    }

    /// Sum.
    pub fn add(&self, other: &Self) -> Self {
        Self::from_x_tf(self.to_x_tf().add(&other.to_x_tf()))
    }

    /// Difference.
    pub fn sub(&self, other: &Self) -> Self {
        Self::from_x_tf(self.to_x_tf().sub(&other.to_x_tf()))
    }

    /// Product.
    pub fn mul(&self, other: &Self) -> Self {
        Self::from_x_tf(self.to_x_tf().mul(&other.to_x_tf()))
    }

    /// Quotient.
    pub fn div(&self, other: &Self) -> Self {
        Self::from_x_tf(self.to_x_tf().div(&other.to_x_tf()))
    }

    /// Frequencies `sqrt|a|` of the roots in `x`: the corners of the function in `omega`.
    pub fn corner_frequencies(&self) -> Vec<f64> {
        self.zeros
            .iter()
            .chain(&self.poles)
            .map(|a| a.norm().sqrt())
            .filter(|&w| w > 0.0)
            .collect()
    }

    /// Whether some root of the numerator lies on the positive real `x` axis, that is
    /// `F(j omega) = 0` at a finite nonzero frequency (sign change or touch).
    pub fn vanishes_on_axis(&self) -> bool {
        self.zeros
            .iter()
            .any(|a| a.re >= 0.0 && a.im.abs() <= 1e-9 * a.norm().max(1e-300))
    }

    /// The spectral factor `F_-`: stable, minimum phase (zeros at infinity allowed), with
    /// `F_-~ F_- = F`, and a positive gain. `F` must be positive on
    /// the axis (checked by the caller); roots of `F` on the axis are an error.
    pub fn spectral_factor(&self) -> Result<Tf, SpectralError> {
        if self.gain <= 0.0 && self.zeros.is_empty() && self.poles.is_empty() {
            return Err(SpectralError::NotPositive);
        }
        if self.vanishes_on_axis() {
            return Err(SpectralError::ZeroOnAxis);
        }
        let lhp = |a: &Complex64| -> Complex64 {
            // -s^2 = a  =>  s = ± sqrt(-a); pick Re s < 0
            let r = (-a).sqrt();
            let r = if r.re > 0.0 { -r } else { r };
            if r.im.abs() <= 1e-12 * r.norm() {
                Complex64::new(r.re, 0.0)
            } else {
                r
            }
        };
        let zeros: Vec<Complex64> = self.zeros.iter().map(lhp).collect();
        let poles: Vec<Complex64> = self.poles.iter().map(lhp).collect();
        let shape = Tf::new(1.0, zeros, poles);
        // match the magnitude at a frequency away from every corner
        let corners = self.corner_frequencies();
        let w = reference_frequency(&corners);
        let target = self.eval(w);
        if target <= 0.0 || !target.is_finite() {
            return Err(SpectralError::NotPositive);
        }
        let gain = (target / shape.mag(w).powi(2)).sqrt();
        Ok(shape.scale(gain))
    }
}

/// A frequency between the corners, away from all of them (their geometric mean, nudged
/// off any corner it happens to hit).
fn reference_frequency(corners: &[f64]) -> f64 {
    if corners.is_empty() {
        return 1.0;
    }
    let mean = (corners.iter().map(|w| w.ln()).sum::<f64>() / corners.len() as f64).exp();
    let mut w = mean;
    while corners.iter().any(|&c| (c - w).abs() < 1e-3 * c) {
        w *= 1.37;
    }
    w
}

/// Why a spectral factor does not exist.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SpectralError {
    /// `F(j omega) <= 0` somewhere.
    #[error("the function is not positive on the imaginary axis")]
    NotPositive,
    /// `F(j omega) = 0` at a finite frequency: no strictly minimum-phase factor.
    #[error("the function vanishes on the imaginary axis")]
    ZeroOnAxis,
}

/// The all-pass `prod (s - p_i)/(s + conj(p_i))` whose zeros are the given right-half-plane
/// points: `|V(j omega)| = 1`, and `V U` is stable when the `p_i` are the unstable poles of
/// `U` (step 4 of the synthesis).
pub fn all_pass(points: &[Complex64]) -> Tf {
    Tf::new(
        1.0,
        points.to_vec(),
        points.iter().map(|p| -p.conj()).collect(),
    )
}

/// Polynomial helper for tests of this module: the even polynomial in `s` with the given
/// coefficients in `x = -s^2`.
#[cfg(test)]
fn even_poly_in_s(px: &super::poly::Poly) -> super::poly::Poly {
    let mut c = vec![0.0; 2 * px.coeffs().len() - 1];
    for (k, &a) in px.coeffs().iter().enumerate() {
        c[2 * k] = a * if k % 2 == 0 { 1.0 } else { -1.0 };
    }
    super::poly::Poly::new(c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::poly::Poly;

    fn w1() -> Tf {
        Tf::from_real(0.5, &[-1.0], &[-0.01])
    }
    fn w2() -> Tf {
        Tf::from_real(1.2, &[-1.0 / 1.2], &[-10.0])
    }

    #[test]
    fn paper_weight_sum_has_the_printed_numerator() {
        // docs/math.md section 6: numerator 1.69 s^4 - 26.25 s^2 + 25 (in s), roots ±3.81, ±1.01
        let sum = Spectrum::abs_sq(&w1()).add(&Spectrum::abs_sq(&w2()));
        let num_x = Poly::from_roots(&sum.zeros).scale(sum.gain);
        let num_s = even_poly_in_s(&num_x);
        let c = num_s.coeffs();
        assert!((c[4] - 1.69).abs() < 1e-12);
        assert!((c[2] + 26.250144).abs() < 1e-9);
        assert!((c[0] - 25.0001).abs() < 1e-9);
        let f = sum.spectral_factor().unwrap();
        let mut z: Vec<f64> = f.zeros.iter().map(|z| z.re).collect();
        z.sort_by(f64::total_cmp);
        assert!(
            (z[0] + 3.8102).abs() < 1e-3 && (z[1] + 1.0101).abs() < 1e-3,
            "{z:?}"
        );
    }

    #[test]
    fn spectral_factor_reproduces_the_spectrum() {
        let f = Tf::new(
            -4.0,
            vec![
                Complex64::new(2.0, 0.0),
                Complex64::new(-0.2, 5.0),
                Complex64::new(-0.2, -5.0),
            ],
            vec![
                Complex64::new(-1.0, 0.0),
                Complex64::new(-30.0, 0.0),
                Complex64::new(-0.5, 0.0),
            ],
        );
        let spec = Spectrum::abs_sq(&f).add(&Spectrum::constant(0.3));
        let g = spec.spectral_factor().unwrap();
        assert!(g.is_stable() && g.is_minimum_phase());
        for s in [
            Complex64::new(0.0, 0.7),
            Complex64::new(1.0, 3.0),
            Complex64::new(-2.0, 0.4),
        ] {
            let lhs = g.para().eval(s) * g.eval(s);
            let rhs = f.para().eval(s) * f.eval(s) + 0.3;
            assert!((lhs - rhs).norm() <= 1e-10 * rhs.norm(), "{lhs} vs {rhs}");
        }
    }

    #[test]
    fn all_pass_has_unit_magnitude() {
        let v = all_pass(&[
            Complex64::new(3.81, 0.0),
            Complex64::new(1.0, 2.0),
            Complex64::new(1.0, -2.0),
        ]);
        for w in [0.0, 0.3, 7.0, 1e4] {
            assert!((v.mag(w) - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn vanishing_spectrum_has_no_factor() {
        // 1 - |W2|^2 crosses zero where |W2| = 1
        let s = Spectrum::constant(1.0).sub(&Spectrum::abs_sq(&w2()));
        assert_eq!(s.spectral_factor(), Err(SpectralError::ZeroOnAxis));
    }
}
