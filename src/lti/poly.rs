//! Real polynomials in one variable and their roots.
//!
//! Coefficients are stored in ascending order: `c[0] + c[1] s + c[2] s^2 + ...`.
//! Roots of degree one and two come from closed forms (so `s^2 + 80 s + 1600` has the
//! exact double root `-40`); higher degrees from the eigenvalues of the balanced
//! companion matrix, polished by Newton's method on the original coefficients.

use nalgebra::{linalg::Schur, DMatrix};
use num_complex::Complex64;

/// A real polynomial, coefficients in ascending powers.
#[derive(Clone, Debug, PartialEq)]
pub struct Poly {
    coeffs: Vec<f64>,
}

impl Poly {
    /// The polynomial with the given coefficients, lowest power first. Trailing zero
    /// coefficients are dropped.
    pub fn new(mut coeffs: Vec<f64>) -> Self {
        while coeffs.len() > 1 && coeffs[coeffs.len() - 1] == 0.0 {
            coeffs.pop();
        }
        if coeffs.is_empty() {
            coeffs.push(0.0);
        }
        Self { coeffs }
    }

    /// The polynomial with the given coefficients, highest power first (the order in which
    /// engineers write `s^2 + 80 s + 1600` as `[1, 80, 1600]`).
    pub fn from_descending(coeffs: &[f64]) -> Self {
        Self::new(coeffs.iter().rev().copied().collect())
    }

    /// The constant polynomial `c`.
    pub fn constant(c: f64) -> Self {
        Self::new(vec![c])
    }

    /// The monic polynomial `prod (s - r)` over roots given with their complex conjugates.
    /// Imaginary parts left by rounding are dropped from the coefficients.
    pub fn from_roots(roots: &[Complex64]) -> Self {
        let mut c = vec![Complex64::new(1.0, 0.0)];
        for &r in roots {
            let mut next = vec![Complex64::new(0.0, 0.0); c.len() + 1];
            for (i, &ci) in c.iter().enumerate() {
                next[i + 1] += ci;
                next[i] -= ci * r;
            }
            c = next;
        }
        Self::new(c.into_iter().map(|z| z.re).collect())
    }

    /// Coefficients, lowest power first.
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs
    }

    /// Degree; the zero polynomial has degree 0.
    pub fn degree(&self) -> usize {
        self.coeffs.len() - 1
    }

    /// Whether every coefficient is zero.
    pub fn is_zero(&self) -> bool {
        self.coeffs.iter().all(|&c| c == 0.0)
    }

    /// Leading coefficient.
    pub fn leading(&self) -> f64 {
        self.coeffs[self.coeffs.len() - 1]
    }

    /// Value at a complex point (Horner).
    pub fn eval(&self, s: Complex64) -> Complex64 {
        self.coeffs
            .iter()
            .rev()
            .fold(Complex64::new(0.0, 0.0), |acc, &c| acc * s + c)
    }

    /// First derivative.
    pub fn derivative(&self) -> Self {
        if self.coeffs.len() == 1 {
            return Self::constant(0.0);
        }
        Self::new(
            self.coeffs
                .iter()
                .enumerate()
                .skip(1)
                .map(|(i, &c)| c * i as f64)
                .collect(),
        )
    }

    /// Sum of two polynomials.
    pub fn add(&self, other: &Self) -> Self {
        let n = self.coeffs.len().max(other.coeffs.len());
        Self::new(
            (0..n)
                .map(|i| {
                    self.coeffs.get(i).copied().unwrap_or(0.0)
                        + other.coeffs.get(i).copied().unwrap_or(0.0)
                })
                .collect(),
        )
    }

    /// Product with a scalar.
    pub fn scale(&self, k: f64) -> Self {
        Self::new(self.coeffs.iter().map(|&c| c * k).collect())
    }

    /// Product of two polynomials.
    pub fn mul(&self, other: &Self) -> Self {
        let mut c = vec![0.0; self.coeffs.len() + other.coeffs.len() - 1];
        for (i, &a) in self.coeffs.iter().enumerate() {
            for (j, &b) in other.coeffs.iter().enumerate() {
                c[i + j] += a * b;
            }
        }
        Self::new(c)
    }

    /// The roots, with multiplicity, real ones exactly real and complex ones in exact
    /// conjugate pairs. The zero polynomial and constants have none.
    pub fn roots(&self) -> Vec<Complex64> {
        // Roots at the origin are exact: strip them first.
        let zeros_at_origin = self.coeffs.iter().take_while(|&&c| c == 0.0).count();
        if zeros_at_origin == self.coeffs.len() {
            return Vec::new();
        }
        let c = &self.coeffs[zeros_at_origin..];
        let mut roots = vec![Complex64::new(0.0, 0.0); zeros_at_origin];
        match c.len() - 1 {
            0 => {}
            1 => roots.push(Complex64::new(-c[0] / c[1], 0.0)),
            2 => roots.extend(quadratic_roots(c[2], c[1], c[0])),
            _ => roots.extend(companion_roots(&Poly::new(c.to_vec()))),
        }
        roots
    }
}

/// Roots of `a s^2 + b s + c` by the cancellation-free form of the quadratic formula.
fn quadratic_roots(a: f64, b: f64, c: f64) -> [Complex64; 2] {
    let disc = b * b - 4.0 * a * c;
    if disc >= 0.0 {
        let q = -0.5 * (b + b.signum() * disc.sqrt());
        if q == 0.0 {
            return [Complex64::new(0.0, 0.0); 2];
        }
        let (r1, r2) = (q / a, c / q);
        let (lo, hi) = if r1 <= r2 { (r1, r2) } else { (r2, r1) };
        [Complex64::new(lo, 0.0), Complex64::new(hi, 0.0)]
    } else {
        let re = -b / (2.0 * a);
        let im = (-disc).sqrt() / (2.0 * a.abs());
        [Complex64::new(re, -im), Complex64::new(re, im)]
    }
}

/// Eigenvalues of the balanced companion matrix, then Newton polishing, then
/// clean-up of conjugate pairs and of clusters that are one multiple root.
fn companion_roots(p: &Poly) -> Vec<Complex64> {
    let n = p.degree();
    let lead = p.leading();
    let mut m = DMatrix::<f64>::zeros(n, n);
    for i in 1..n {
        m[(i, i - 1)] = 1.0;
    }
    for i in 0..n {
        m[(i, n - 1)] = -p.coeffs[i] / lead;
    }
    balance(&mut m);
    // nalgebra's own `complex_eigenvalues` sets no iteration limit, and the shifted QR
    // iteration can stall on very symmetric root sets (1 + 10 s^8 never finishes):
    // limit it and fall back to Durand-Kerner
    let eig: Vec<Complex64> = match Schur::try_new(m, f64::EPSILON, 200 * n) {
        Some(schur) => schur.complex_eigenvalues().iter().copied().collect(),
        None => durand_kerner(p),
    };
    let dp = p.derivative();
    let mut roots: Vec<Complex64> = eig.iter().map(|&z| polish(p, &dp, z)).collect();
    merge_multiple_roots(p, &mut roots);
    make_conjugate_symmetric(p, &mut roots);
    roots.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    roots
}

/// All roots at once by the Weierstrass (Durand-Kerner) iteration, started on a circle of
/// the roots' geometric-mean radius at angles that break any symmetry of the polynomial.
fn durand_kerner(p: &Poly) -> Vec<Complex64> {
    let n = p.degree();
    let c: Vec<f64> = p.coeffs.iter().map(|x| x / p.leading()).collect();
    let radius = c[0].abs().powf(1.0 / n as f64).max(1e-3);
    let mut z: Vec<Complex64> = (0..n)
        .map(|k| {
            Complex64::from_polar(
                radius,
                0.4 + 2.0 * std::f64::consts::PI * k as f64 / n as f64,
            )
        })
        .collect();
    let monic = Poly::new(c);
    for _ in 0..2000 {
        let mut change: f64 = 0.0;
        for i in 0..n {
            let denom: Complex64 = (0..n).filter(|&j| j != i).map(|j| z[i] - z[j]).product();
            if denom.norm() == 0.0 {
                z[i] += Complex64::new(1e-9 * radius, 1e-9 * radius);
                continue;
            }
            let step = monic.eval(z[i]) / denom;
            z[i] -= step;
            change = change.max(step.norm() / z[i].norm().max(1e-300));
        }
        if change < 1e-14 {
            break;
        }
    }
    z
}

/// Parlett-Reinsch balancing by powers of two: scales rows and columns so that the
/// eigenvalues of companion matrices with widely spread roots are computed accurately.
/// A row or column that is not finite is left as it is (its scaling never ends), and the
/// sweeps are bounded.
fn balance(m: &mut DMatrix<f64>) {
    const RADIX: f64 = 2.0;
    const SWEEPS: usize = 100;
    let n = m.nrows();
    let mut converged = false;
    for _ in 0..SWEEPS {
        if converged {
            break;
        }
        converged = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in (0..n).filter(|&j| j != i) {
                c += m[(j, i)].abs();
                r += m[(i, j)].abs();
            }
            if c == 0.0 || r == 0.0 || !(c + r).is_finite() {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            while c < r / RADIX {
                f *= RADIX;
                c *= RADIX * RADIX;
            }
            while c > r * RADIX {
                f /= RADIX;
                c /= RADIX * RADIX;
            }
            if (c + r) / f < 0.95 * s {
                converged = false;
                for j in 0..n {
                    m[(i, j)] /= f;
                    m[(j, i)] *= f;
                }
            }
        }
    }
}

/// A few Newton steps on the original polynomial; a step is kept only while it lowers
/// the residual, so polishing never makes a root worse.
fn polish(p: &Poly, dp: &Poly, mut z: Complex64) -> Complex64 {
    let mut res = p.eval(z).norm();
    for _ in 0..8 {
        let d = dp.eval(z);
        if d.norm() == 0.0 {
            break;
        }
        let next = z - p.eval(z) / d;
        let next_res = p.eval(next).norm();
        if next_res < res {
            z = next;
            res = next_res;
        } else {
            break;
        }
    }
    z
}

/// The size of the rounding error of evaluating `p` at `z` (a backward-error scale).
fn eval_noise(p: &Poly, z: Complex64) -> f64 {
    let r = z.norm();
    p.coeffs
        .iter()
        .enumerate()
        .map(|(i, c)| c.abs() * r.powi(i as i32))
        .sum::<f64>()
        * 64.0
        * f64::EPSILON
}

/// Eigenvalue solvers split a root of multiplicity k into k roots spread by about
/// `eps^(1/k)`. A cluster whose mean, refined as a simple root of the (k-1)-th derivative,
/// leaves `p` and its first k-1 derivatives at rounding level is replaced by that one
/// multiple root.
fn merge_multiple_roots(p: &Poly, roots: &mut [Complex64]) {
    let n = roots.len();
    let mut used = vec![false; n];
    for i in 0..n {
        if used[i] {
            continue;
        }
        let scale = roots[i].norm().max(1e-300);
        let members: Vec<usize> = (i..n)
            .filter(|&j| !used[j] && (roots[j] - roots[i]).norm() <= 1e-4 * scale)
            .collect();
        if members.len() < 2 {
            continue;
        }
        let k = members.len();
        let mean = members.iter().map(|&j| roots[j]).sum::<Complex64>() / k as f64;
        let mut derivs = vec![p.clone()];
        for _ in 0..k {
            let next = derivs[derivs.len() - 1].derivative();
            derivs.push(next);
        }
        let candidate = polish(&derivs[k - 1], &derivs[k], mean);
        let is_multiple = (0..k)
            .all(|d| derivs[d].eval(candidate).norm() <= eval_noise(&derivs[d], candidate) * 1e3);
        if is_multiple {
            for &j in &members {
                roots[j] = candidate;
                used[j] = true;
            }
        }
    }
}

/// Real coefficients give real roots and conjugate pairs; make them exactly so.
fn make_conjugate_symmetric(p: &Poly, roots: &mut [Complex64]) {
    for z in roots.iter_mut() {
        if z.im != 0.0 && z.im.abs() <= 1e-8 * z.norm() {
            let real = Complex64::new(z.re, 0.0);
            if p.eval(real).norm() <= p.eval(*z).norm().max(eval_noise(p, real)) * 10.0 {
                *z = real;
            }
        }
    }
    let n = roots.len();
    let mut paired = vec![false; n];
    for i in 0..n {
        if paired[i] || roots[i].im <= 0.0 {
            continue;
        }
        let target = roots[i].conj();
        let best = (0..n)
            .filter(|&j| !paired[j] && j != i && roots[j].im < 0.0)
            .min_by(|&a, &b| {
                (roots[a] - target)
                    .norm()
                    .total_cmp(&(roots[b] - target).norm())
            });
        if let Some(j) = best {
            let avg = (roots[i] + roots[j].conj()) * 0.5;
            roots[i] = avg;
            roots[j] = avg.conj();
            paired[i] = true;
            paired[j] = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sorted_re(mut v: Vec<Complex64>) -> Vec<f64> {
        v.sort_by(|a, b| a.re.total_cmp(&b.re));
        v.into_iter().map(|z| z.re).collect()
    }

    #[test]
    fn quadratic_double_root_is_exact() {
        let g = Poly::from_descending(&[1.0, 80.0, 1600.0]);
        let r = g.roots();
        assert_eq!(r, vec![Complex64::new(-40.0, 0.0); 2]);
    }

    #[test]
    fn roots_spanning_five_decades_are_recovered() {
        let want = [-1527.0, -475.3, -2.284, 0.0113, -40.0];
        let roots: Vec<Complex64> = want.iter().map(|&r| Complex64::new(r, 0.0)).collect();
        let p = Poly::from_roots(&roots);
        let got = sorted_re(p.roots());
        let mut want_sorted = want.to_vec();
        want_sorted.sort_by(f64::total_cmp);
        for (g, w) in got.iter().zip(&want_sorted) {
            assert!((g - w).abs() <= 1e-9 * w.abs(), "{g} vs {w}");
        }
        assert!(p.roots().iter().all(|z| z.im == 0.0));
    }

    #[test]
    fn complex_roots_come_in_exact_conjugate_pairs() {
        let roots = [
            Complex64::new(-1.0, 3.0),
            Complex64::new(-1.0, -3.0),
            Complex64::new(-200.0, 50.0),
            Complex64::new(-200.0, -50.0),
            Complex64::new(-0.5, 0.0),
        ];
        let p = Poly::from_roots(&roots);
        let got = p.roots();
        assert_eq!(got.len(), 5);
        for w in &roots {
            let best = got.iter().map(|g| (g - w).norm()).fold(f64::MAX, f64::min);
            assert!(best <= 1e-10 * w.norm(), "{w}: {best}");
        }
        for g in &got {
            assert!(got.iter().any(|h| *h == g.conj()));
        }
    }

    #[test]
    fn triple_root_is_merged() {
        let p = Poly::from_roots(&[Complex64::new(-10.0, 0.0); 3])
            .mul(&Poly::from_descending(&[1.0, 1.0]));
        let got = p.roots();
        assert_eq!(
            got.iter()
                .filter(|z| **z == Complex64::new(-10.0, 0.0))
                .count(),
            3,
            "{got:?}"
        );
    }

    #[test]
    fn symmetric_root_sets_do_not_stall_the_eigenvalue_solver() {
        // found by the fuzzer: the QR iteration never converged on this companion matrix
        let p = Poly::new(vec![1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 10.0]);
        let roots = p.roots();
        assert_eq!(roots.len(), 8);
        let r = 0.1f64.powf(1.0 / 8.0);
        for z in &roots {
            assert!((z.norm() - r).abs() < 1e-12, "{z}");
            assert!(p.eval(*z).norm() < 1e-12);
        }
        for k in 0..4 {
            // every root of s^8 = -0.1 is there, with its conjugate
            let want = Complex64::from_polar(r, std::f64::consts::PI * (2 * k + 1) as f64 / 8.0);
            assert!(roots.iter().any(|z| (z - want).norm() < 1e-10));
            assert!(roots.iter().any(|z| (z - want.conj()).norm() < 1e-10));
        }
    }

    #[test]
    fn roots_at_origin_are_exact() {
        let p = Poly::from_descending(&[1.0, 3.0, 2.0, 0.0, 0.0]);
        let got = sorted_re(p.roots());
        assert_eq!(got, vec![-2.0, -1.0, 0.0, 0.0]);
    }

    /// A coefficient that overflowed (the square of `s + 4e302` in a sum the parser builds)
    /// once kept the balancing's scaling loop going for ever; the roots come back, not
    /// finite, for the caller to refuse.
    #[test]
    fn an_overflowed_coefficient_gives_roots_and_returns() {
        let p = Poly::from_descending(&[1.0, f64::INFINITY, 3.0, 1.0]);
        let roots = p.roots();
        assert_eq!(roots.len(), 3);
        assert!(roots.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()));
    }

    #[test]
    fn eval_and_derivative_agree_with_hand_values() {
        let p = Poly::from_descending(&[2.0, -3.0, 1.0]);
        assert_eq!(p.eval(Complex64::new(2.0, 0.0)), Complex64::new(3.0, 0.0));
        assert_eq!(p.derivative(), Poly::from_descending(&[4.0, -3.0]));
        let q = p.mul(&Poly::from_descending(&[1.0, 1.0]));
        assert_eq!(q, Poly::from_descending(&[2.0, -1.0, -2.0, 1.0]));
    }
}
