//! SISO rational transfer functions in zero-pole-gain form.
//!
//! `F(s) = gain * prod(s - z_i) / prod(s - p_j)`: the convention of the paper's printed
//! results (eq 32-35) and of the `--format json` output. Products, quotients and the
//! para-Hermitian conjugate are exact on the zeros, poles and gain; sums and feedback
//! expand one numerator polynomial and find its roots.

use super::poly::Poly;
use num_complex::Complex64;
use serde::Serialize;
use std::fmt;

/// A real-rational SISO transfer function in zpk form.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Tf {
    /// The factor in front of the monic products.
    pub gain: f64,
    /// Finite zeros, complex ones in conjugate pairs.
    #[serde(serialize_with = "serialize_complex")]
    pub zeros: Vec<Complex64>,
    /// Finite poles, complex ones in conjugate pairs.
    #[serde(serialize_with = "serialize_complex")]
    pub poles: Vec<Complex64>,
}

fn serialize_complex<S: serde::Serializer>(v: &[Complex64], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(v.len()))?;
    for z in v {
        seq.serialize_element(&[z.re, z.im])?;
    }
    seq.end()
}

/// Relative distance below which a zero and a pole are the same point in an exact
/// cancellation (they came from the same computation).
pub const EXACT_CANCEL: f64 = 1e-9;

impl Tf {
    /// `gain * prod(s - z) / prod(s - p)`.
    pub fn new(gain: f64, zeros: Vec<Complex64>, poles: Vec<Complex64>) -> Self {
        let mut tf = Self { gain, zeros, poles };
        if gain == 0.0 {
            tf.zeros.clear();
            tf.poles.clear();
        }
        tf
    }

    /// The constant `k`.
    pub fn constant(k: f64) -> Self {
        Self::new(k, vec![], vec![])
    }

    /// The Laplace variable `s` itself.
    pub fn s() -> Self {
        Self::new(1.0, vec![Complex64::new(0.0, 0.0)], vec![])
    }

    /// From real zeros and poles (a convenience for tests and examples).
    pub fn from_real(gain: f64, zeros: &[f64], poles: &[f64]) -> Self {
        let c = |v: &[f64]| v.iter().map(|&x| Complex64::new(x, 0.0)).collect();
        Self::new(gain, c(zeros), c(poles))
    }

    /// `num(s) / den(s)` from polynomial coefficients.
    pub fn from_polys(num: &Poly, den: &Poly) -> Self {
        assert!(!den.is_zero(), "transfer function with a zero denominator");
        if num.is_zero() {
            return Self::constant(0.0);
        }
        Self::new(num.leading() / den.leading(), num.roots(), den.roots())
    }

    /// The polynomial `E(s) = mass s^2 + damping s + stiffness` as a transfer function
    /// (eq 6).
    pub fn environment(mass: f64, damping: f64, stiffness: f64) -> Self {
        Self::from_polys(
            &Poly::new(vec![stiffness, damping, mass]),
            &Poly::constant(1.0),
        )
    }

    /// Whether this is the zero function.
    pub fn is_zero(&self) -> bool {
        self.gain == 0.0
    }

    /// Numerator polynomial `gain * prod(s - z)`.
    pub fn num_poly(&self) -> Poly {
        Poly::from_roots(&self.zeros).scale(self.gain)
    }

    /// Monic denominator polynomial `prod(s - p)`.
    pub fn den_poly(&self) -> Poly {
        Poly::from_roots(&self.poles)
    }

    /// Number of poles minus number of zeros.
    pub fn relative_degree(&self) -> i64 {
        self.poles.len() as i64 - self.zeros.len() as i64
    }

    /// Whether the function is proper (bounded at infinity).
    pub fn is_proper(&self) -> bool {
        self.is_zero() || self.relative_degree() >= 0
    }

    /// Whether every pole is in the open left half-plane.
    pub fn is_stable(&self) -> bool {
        self.poles.iter().all(|p| p.re < 0.0)
    }

    /// Whether every finite zero is in the open left half-plane.
    pub fn is_minimum_phase(&self) -> bool {
        self.zeros.iter().all(|z| z.re < 0.0)
    }

    /// Value at a complex point.
    pub fn eval(&self, s: Complex64) -> Complex64 {
        let num: Complex64 = self.zeros.iter().map(|&z| s - z).product();
        let den: Complex64 = self.poles.iter().map(|&p| s - p).product();
        num / den * self.gain
    }

    /// Value on the imaginary axis at `s = j omega`; `omega = inf` gives the limit
    /// (zero, the high-frequency gain, or an infinite magnitude).
    pub fn freq(&self, omega: f64) -> Complex64 {
        if omega.is_infinite() {
            return match self.relative_degree() {
                0 => Complex64::new(self.gain, 0.0),
                r if r > 0 || self.is_zero() => Complex64::new(0.0, 0.0),
                _ => Complex64::new(f64::INFINITY, 0.0),
            };
        }
        self.eval(Complex64::new(0.0, omega))
    }

    /// Magnitude on the imaginary axis, `|F(j omega)|`.
    pub fn mag(&self, omega: f64) -> f64 {
        self.freq(omega).norm()
    }

    /// Product.
    pub fn mul(&self, other: &Self) -> Self {
        let mut zeros = self.zeros.clone();
        zeros.extend_from_slice(&other.zeros);
        let mut poles = self.poles.clone();
        poles.extend_from_slice(&other.poles);
        Self::new(self.gain * other.gain, zeros, poles).cancel(EXACT_CANCEL)
    }

    /// Product with a scalar.
    pub fn scale(&self, k: f64) -> Self {
        Self::new(self.gain * k, self.zeros.clone(), self.poles.clone())
    }

    /// Reciprocal `1/F`. Panics on the zero function (a caller's invariant).
    pub fn inv(&self) -> Self {
        assert!(!self.is_zero(), "reciprocal of the zero transfer function");
        Self::new(1.0 / self.gain, self.poles.clone(), self.zeros.clone())
    }

    /// Quotient `self / other`.
    pub fn div(&self, other: &Self) -> Self {
        self.mul(&other.inv())
    }

    /// Integer power (negative powers invert).
    pub fn powi(&self, n: i32) -> Self {
        let base = if n < 0 { self.inv() } else { self.clone() };
        (0..n.unsigned_abs()).fold(Self::constant(1.0), |acc, _| acc.mul(&base))
    }

    /// Sum. The denominator is the least common multiple of the two pole lists (poles equal
    /// to [`EXACT_CANCEL`] are shared), the numerator is expanded and its roots found.
    pub fn add(&self, other: &Self) -> Self {
        if self.is_zero() {
            return other.clone();
        }
        if other.is_zero() {
            return self.clone();
        }
        let mut only_other = other.poles.clone();
        let mut shared = Vec::new();
        let mut only_self = Vec::new();
        for &p in &self.poles {
            match take_matching(&mut only_other, p, EXACT_CANCEL) {
                Some(q) => shared.push(q),
                None => only_self.push(p),
            }
        }
        let num = self
            .num_poly()
            .mul(&Poly::from_roots(&only_other))
            .add(&other.num_poly().mul(&Poly::from_roots(&only_self)));
        if num.is_zero() {
            return Self::constant(0.0);
        }
        let mut poles = shared;
        poles.extend(only_self);
        poles.extend(only_other);
        Self::new(num.leading(), num.roots(), poles).cancel(EXACT_CANCEL)
    }

    /// Difference `self - other`.
    pub fn sub(&self, other: &Self) -> Self {
        self.add(&other.scale(-1.0))
    }

    /// Negative-feedback closed loop `F / (1 + F)`.
    pub fn feedback(&self) -> Self {
        self.div(&self.add(&Self::constant(1.0)))
    }

    /// The para-Hermitian conjugate `F~(s) = F(-s)` (real coefficients).
    pub fn para(&self) -> Self {
        let sign = if (self.zeros.len() + self.poles.len()).is_multiple_of(2) {
            1.0
        } else {
            -1.0
        };
        Self::new(
            self.gain * sign,
            self.zeros.iter().map(|z| -z).collect(),
            self.poles.iter().map(|p| -p).collect(),
        )
    }

    /// Removes pole-zero pairs closer than `tol` relative to their magnitude (absolute
    /// `tol` near the origin).
    pub fn cancel(&self, tol: f64) -> Self {
        let mut poles = self.poles.clone();
        let mut zeros = Vec::with_capacity(self.zeros.len());
        for &z in &self.zeros {
            if take_matching(&mut poles, z, tol).is_none() {
                zeros.push(z);
            }
        }
        Self::new(self.gain, zeros, poles)
    }

    /// Magnitudes of all nonzero finite poles and zeros: the corner frequencies.
    pub fn corner_frequencies(&self) -> Vec<f64> {
        self.zeros
            .iter()
            .chain(&self.poles)
            .map(|z| z.norm())
            .filter(|&w| w > 0.0)
            .collect()
    }
}

/// Relative distance between two points: `|a - b| / max(|a|, |b|, 1)`.
pub fn rel_dist(a: Complex64, b: Complex64) -> f64 {
    (a - b).norm() / a.norm().max(b.norm()).max(1.0)
}

/// Removes and returns the element of `list` closest to `x` if it is within `tol`.
fn take_matching(list: &mut Vec<Complex64>, x: Complex64, tol: f64) -> Option<Complex64> {
    let (i, d) = list
        .iter()
        .enumerate()
        .map(|(i, &y)| (i, rel_dist(x, y)))
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    (d <= tol).then(|| list.swap_remove(i))
}

/// Formats a number to six significant digits, as the design report prints them.
pub fn sig6(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-3..1e6).contains(&a) {
        let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{x:.5e}")
    }
}

/// Formats a complex number to six significant digits.
pub fn complex6(z: Complex64) -> String {
    if z.im == 0.0 {
        sig6(z.re)
    } else {
        let sign = if z.im < 0.0 { '-' } else { '+' };
        format!("{}{}{}j", sig6(z.re), sign, sig6(z.im.abs()))
    }
}

/// One factor `(s + a)`, `(s - a)`, `s`, or a quadratic for a conjugate pair.
fn factor_text(z: Complex64, out: &mut Vec<String>) {
    if z.im < 0.0 {
        return; // printed with its conjugate
    }
    if z.im > 0.0 {
        let b = -2.0 * z.re;
        let c = z.norm_sqr();
        let bs = if b < 0.0 {
            format!(" - {}s", sig6(-b))
        } else {
            format!(" + {}s", sig6(b))
        };
        out.push(format!("(s^2{bs} + {})", sig6(c)));
    } else if z.re == 0.0 {
        out.push("s".into());
    } else if z.re < 0.0 {
        out.push(format!("(s + {})", sig6(-z.re)));
    } else {
        out.push(format!("(s - {})", sig6(z.re)));
    }
}

fn product_factors(roots: &[Complex64]) -> Vec<String> {
    let mut factors = Vec::new();
    let mut sorted = roots.to_vec();
    sorted.sort_by(|a, b| a.norm().total_cmp(&b.norm()).then(a.im.total_cmp(&b.im)));
    for z in sorted {
        factor_text(z, &mut factors);
    }
    // collapse repeated factors into powers
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < factors.len() {
        let mut j = i;
        while j < factors.len() && factors[j] == factors[i] {
            j += 1;
        }
        if j - i > 1 {
            out.push(format!("{}^{}", factors[i], j - i));
        } else {
            out.push(factors[i].clone());
        }
        i = j;
    }
    out
}

impl fmt::Display for Tf {
    /// `2.7914 (s + 40)^2 (s + 10) / ((s + 1527) (s - 0.0113))`, six significant digits.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let num = product_factors(&self.zeros);
        let den = product_factors(&self.poles);
        write!(f, "{}", sig6(self.gain))?;
        if !num.is_empty() {
            write!(f, " {}", num.join(" "))?;
        }
        match den.len() {
            0 => Ok(()),
            1 => write!(f, " / {}", den[0]),
            _ => write!(f, " / ({})", den.join(" ")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(re: f64) -> Complex64 {
        Complex64::new(re, 0.0)
    }

    fn close(a: Complex64, b: Complex64, tol: f64) -> bool {
        (a - b).norm() <= tol * b.norm().max(1.0)
    }

    #[test]
    fn sum_matches_pointwise_sum() {
        let a = Tf::from_real(2.0, &[-1.0], &[-3.0, -0.01]);
        let b = Tf::from_real(-0.5, &[-40.0, 2.0], &[-3.0, -100.0]);
        let sum = a.add(&b);
        assert_eq!(sum.poles.len(), 3, "the shared pole -3 is kept once");
        for s in [c(0.0), Complex64::new(0.3, 2.0), Complex64::new(-5.0, 17.0)] {
            assert!(close(sum.eval(s), a.eval(s) + b.eval(s), 1e-12));
        }
    }

    #[test]
    fn para_conjugate_is_f_of_minus_s() {
        let a = Tf::new(
            3.0,
            vec![
                c(-1.0),
                Complex64::new(-2.0, 5.0),
                Complex64::new(-2.0, -5.0),
            ],
            vec![c(-10.0), c(0.5)],
        );
        for s in [Complex64::new(0.1, 0.7), Complex64::new(-3.0, 2.0)] {
            assert!(close(a.para().eval(s), a.eval(-s), 1e-14));
        }
    }

    #[test]
    fn feedback_is_f_over_one_plus_f() {
        let f = Tf::from_real(1e5, &[], &[-40.0, -40.0]).mul(&Tf::from_real(0.3, &[-1.0], &[-2.0]));
        let cl = f.feedback();
        for s in [Complex64::new(0.0, 1.0), Complex64::new(0.0, 300.0)] {
            let v = f.eval(s);
            assert!(close(cl.eval(s), v / (v + 1.0), 1e-12));
        }
    }

    #[test]
    fn display_prints_factored_form() {
        let h = Tf::from_real(2.7914, &[-40.0, -40.0, -10.0, -1.3849], &[-1527.0, 0.0113]);
        assert_eq!(
            h.to_string(),
            "2.7914 (s + 1.3849) (s + 10) (s + 40)^2 / ((s - 0.0113) (s + 1527))"
        );
        let pair = Tf::new(
            1.0,
            vec![],
            vec![Complex64::new(-1.0, 2.0), Complex64::new(-1.0, -2.0)],
        );
        assert_eq!(pair.to_string(), "1 / (s^2 + 2s + 5)");
    }

    #[test]
    fn cancel_removes_only_near_pairs() {
        let f = Tf::from_real(1.0, &[1.0, -5.0], &[1.01, -5.0 + 1e-12]);
        assert_eq!(f.cancel(1e-9).poles, vec![c(1.01)]);
        assert!(f.cancel(0.02).poles.is_empty());
    }

    #[test]
    fn frequency_limits_at_infinity() {
        assert_eq!(
            Tf::from_real(1.2, &[-1.0 / 1.2], &[-10.0])
                .freq(f64::INFINITY)
                .re,
            1.2
        );
        assert_eq!(Tf::from_real(3.0, &[], &[-1.0]).mag(f64::INFINITY), 0.0);
        assert!(Tf::from_real(3.0, &[-1.0], &[])
            .mag(f64::INFINITY)
            .is_infinite());
    }
}
