//! CMA-ES (Hansen's covariance matrix adaptation evolution strategy, as in his tutorial
//! "The CMA Evolution Strategy", 2016): a population drawn from a normal distribution
//! whose mean, step and covariance follow the best of each generation. It ranks
//! candidates only (a margin of `-inf` ranks like any other), needs no gradient, is
//! invariant to the axes' scaling, and its population is a batch simulated in parallel.
//! Here it searches the unit cube: a point outside is simulated at its projection and
//! ranked behind points inside with the same value.

use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// One CMA-ES run.
pub struct Cma {
    lambda: usize,
    weights: Vec<f64>,
    mueff: f64,
    cc: f64,
    cs: f64,
    c1: f64,
    cmu: f64,
    damps: f64,
    chi_n: f64,
    mean: DVector<f64>,
    sigma: f64,
    c: DMatrix<f64>,
    b: DMatrix<f64>,
    d: DVector<f64>,
    pc: DVector<f64>,
    ps: DVector<f64>,
    generation: usize,
    rng: ChaCha8Rng,
}

impl Cma {
    /// A run from `mean` with step `sigma` and `lambda` points a generation (at least
    /// the default `4 + 3 ln n`), its draws from `seed`.
    pub fn new(mean: &[f64], sigma: f64, lambda: usize, seed: u64) -> Self {
        let n = mean.len();
        let nf = n as f64;
        let lambda = lambda.max(4 + (3.0 * nf.ln()).floor() as usize);
        let mu = lambda / 2;
        let raw: Vec<f64> = (0..mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - ((i + 1) as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mueff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let cc = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
        let cs = (mueff + 2.0) / (nf + mueff + 5.0);
        let c1 = 2.0 / ((nf + 1.3).powi(2) + mueff);
        let cmu = (1.0 - c1).min(2.0 * (mueff - 2.0 + 1.0 / mueff) / ((nf + 2.0).powi(2) + mueff));
        let damps = 1.0 + 2.0 * (((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs;
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Self {
            lambda,
            weights,
            mueff,
            cc,
            cs,
            c1,
            cmu,
            damps,
            chi_n,
            mean: DVector::from_column_slice(mean),
            sigma,
            c: DMatrix::identity(n, n),
            b: DMatrix::identity(n, n),
            d: DVector::from_element(n, 1.0),
            pc: DVector::zeros(n),
            ps: DVector::zeros(n),
            generation: 0,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// The points of the next generation.
    pub fn ask(&mut self) -> Vec<Vec<f64>> {
        let n = self.mean.len();
        (0..self.lambda)
            .map(|_| {
                let z = DVector::from_fn(n, |_, _| StandardNormal.sample(&mut self.rng));
                let y = &self.b * self.d.component_mul(&z);
                (&self.mean + self.sigma * y).iter().copied().collect()
            })
            .collect()
    }

    /// Updates the distribution from the generation `points` and their values (lower is
    /// better; a point outside the cube ranks behind one inside with the same value).
    pub fn tell(&mut self, points: &[Vec<f64>], values: &[f64]) {
        let n = self.mean.len();
        let nf = n as f64;
        let outside = |x: &[f64]| {
            x.iter()
                .map(|v| (v - v.clamp(0.0, 1.0)).powi(2))
                .sum::<f64>()
        };
        let mut order: Vec<usize> = (0..points.len()).collect();
        order.sort_by(|&a, &b| {
            values[a]
                .total_cmp(&values[b])
                .then(outside(&points[a]).total_cmp(&outside(&points[b])))
                .then(a.cmp(&b))
        });
        let old = self.mean.clone();
        let ys: Vec<DVector<f64>> = order
            .iter()
            .take(self.weights.len())
            .map(|&k| (DVector::from_column_slice(&points[k]) - &old) / self.sigma)
            .collect();
        let yw = ys
            .iter()
            .zip(&self.weights)
            .fold(DVector::zeros(n), |acc, (y, w)| acc + y * *w);
        self.mean = &old + self.sigma * &yw;
        // C^(-1/2) yw = B D^-1 B' yw
        let inv_sqrt =
            &self.b * DMatrix::from_diagonal(&self.d.map(|d| 1.0 / d)) * self.b.transpose();
        self.ps = (1.0 - self.cs) * &self.ps
            + (self.cs * (2.0 - self.cs) * self.mueff).sqrt() * (&inv_sqrt * &yw);
        self.generation += 1;
        let ps_norm = self.ps.norm();
        let hsig =
            ps_norm / (1.0 - (1.0 - self.cs).powi(2 * self.generation as i32)).sqrt() / self.chi_n
                < 1.4 + 2.0 / (nf + 1.0);
        let h = if hsig { 1.0 } else { 0.0 };
        self.pc =
            (1.0 - self.cc) * &self.pc + h * (self.cc * (2.0 - self.cc) * self.mueff).sqrt() * &yw;
        let rank_mu = ys
            .iter()
            .zip(&self.weights)
            .fold(DMatrix::zeros(n, n), |acc, (y, w)| {
                acc + *w * y * y.transpose()
            });
        let correction = (1.0 - h) * self.cc * (2.0 - self.cc);
        self.c = (1.0 - self.c1 - self.cmu) * &self.c
            + self.c1 * (&self.pc * self.pc.transpose() + correction * &self.c)
            + self.cmu * rank_mu;
        self.sigma *= ((self.cs / self.damps) * (ps_norm / self.chi_n - 1.0)).exp();
        let sym = (&self.c + self.c.transpose()) * 0.5;
        let eigen = sym.clone().symmetric_eigen();
        self.b = eigen.eigenvectors;
        self.d = eigen.eigenvalues.map(|e| e.max(1e-20).sqrt());
        self.c = sym;
    }

    /// The distribution's spread along its widest axis, in the cube's units: the run
    /// has converged when it is small.
    pub fn spread(&self) -> f64 {
        self.sigma * self.d.max()
    }

    /// The mean.
    #[cfg(test)]
    pub fn mean(&self) -> &[f64] {
        self.mean.as_slice()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An ill-conditioned quadratic with its minimum inside the cube, and one whose
    /// minimum lies beyond a face (the search ends on that face).
    #[test]
    fn finds_the_minimum_of_a_rotated_ellipsoid_and_keeps_to_the_cube() {
        let f = |x: &[f64]| {
            let (u, v) = (x[0] - 0.3 + x[1] - 0.7, x[0] - 0.3 - (x[1] - 0.7));
            u * u + 100.0 * v * v + (x[2] - 0.5).powi(2)
        };
        let mut cma = Cma::new(&[0.5, 0.5, 0.5], 0.3, 0, 1);
        for _ in 0..200 {
            let points = cma.ask();
            let clamped: Vec<Vec<f64>> = points
                .iter()
                .map(|p| p.iter().map(|v| v.clamp(0.0, 1.0)).collect())
                .collect();
            let values: Vec<f64> = clamped.iter().map(|p| f(p)).collect();
            cma.tell(&points, &values);
        }
        let m = cma.mean();
        assert!(
            (m[0] - 0.3).abs() < 1e-4 && (m[1] - 0.7).abs() < 1e-4 && (m[2] - 0.5).abs() < 1e-4,
            "{m:?}"
        );
        assert!(cma.spread() < 1e-4);
        let g = |x: &[f64]| (x[0] - 1.5).powi(2) + (x[1] - 0.2).powi(2);
        let mut cma = Cma::new(&[0.5, 0.5], 0.3, 0, 2);
        for _ in 0..200 {
            let points = cma.ask();
            let values: Vec<f64> = points
                .iter()
                .map(|p| g(&p.iter().map(|v| v.clamp(0.0, 1.0)).collect::<Vec<_>>()))
                .collect();
            cma.tell(&points, &values);
        }
        let m = cma.mean();
        assert!(m[0] > 0.99 && (m[1] - 0.2).abs() < 1e-3, "{m:?}");
    }
}
