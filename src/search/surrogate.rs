//! A Gaussian-process surrogate of the margin over the unit cube, and the batch of points
//! it proposes to simulate next.
//!
//! The process has a constant mean and a Matérn 5/2 kernel with one length scale per
//! axis (Rasmussen and Williams, "Gaussian Processes for Machine Learning", 2006, eq 4.17;
//! the posterior by their algorithm 2.1). The mean and the signal variance are profiled
//! out of the likelihood in closed form; the length scales and the noise are chosen from
//! a grid by the profiled log marginal likelihood, first one scale for every axis, then
//! each axis's own. The noise term lets the surrogate smooth a margin that is rough at a
//! scale finer than the points (an impact whose timing falls between physics steps).
//!
//! A batch is chosen one point at a time, each of greatest probability of a margin below
//! a target (Kushner's probability of improvement, 1964): below zero, a failure, until
//! one is found; below the least margin after. Each point is then taken as observed at
//! its predicted mean (Ginsbourger et al.'s "kriging believer", 2010): its neighbours'
//! probability falls, so the batch spreads over the promising region instead of piling
//! onto its best point. The probability, unlike a confidence bound, spends nothing where
//! the margin is predicted high however little is known there: the search wants a
//! failure, not a map of the margin.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

/// The length scales tried, in the unit cube's units.
const LENGTHS: [f64; 7] = [0.01, 0.03, 0.06, 0.12, 0.25, 0.5, 1.0];
/// The noise variances tried, relative to the signal's.
const NOISES: [f64; 4] = [1e-6, 1e-4, 1e-2, 1e-1];

/// A fitted Gaussian process.
pub struct Surrogate {
    x: Vec<Vec<f64>>,
    lengths: Vec<f64>,
    /// Noise variance relative to the signal variance.
    noise: f64,
    mean: f64,
    variance: f64,
    chol: Cholesky<f64, Dyn>,
    /// `R^-1 (y - mean)`.
    alpha: DVector<f64>,
}

/// The Matérn 5/2 correlation of two points.
fn correlation(a: &[f64], b: &[f64], lengths: &[f64]) -> f64 {
    let r = a
        .iter()
        .zip(b)
        .zip(lengths)
        .map(|((a, b), l)| ((a - b) / l).powi(2))
        .sum::<f64>()
        .sqrt();
    let s = 5f64.sqrt() * r;
    (1.0 + s + s * s / 3.0) * (-s).exp()
}

impl Surrogate {
    /// The process through `y` at `x` (points of the unit cube) of greatest profiled
    /// likelihood; `None` for fewer than two points or values that do not vary.
    pub fn fit(x: &[Vec<f64>], y: &[f64]) -> Option<Self> {
        if x.len() < 2 || y.iter().all(|v| *v == y[0]) {
            return None;
        }
        let d = x[0].len();
        let best = |candidates: &mut dyn Iterator<Item = (Vec<f64>, f64)>| {
            candidates
                .filter_map(|(lengths, noise)| Self::with(x, y, lengths, noise))
                .max_by(|a, b| a.1.total_cmp(&b.1))
        };
        let (mut fitted, mut likelihood) = best(
            &mut LENGTHS
                .iter()
                .flat_map(|&l| NOISES.iter().map(move |&n| (vec![l; d], n))),
        )?;
        if d > 1 {
            for axis in 0..d {
                let base = fitted.lengths.clone();
                let noise = fitted.noise;
                let tried = best(&mut LENGTHS.iter().map(|&l| {
                    let mut lengths = base.clone();
                    lengths[axis] = l;
                    (lengths, noise)
                }));
                if let Some((s, l)) = tried.filter(|t| t.1 > likelihood) {
                    (fitted, likelihood) = (s, l);
                }
            }
        }
        Some(fitted)
    }

    /// The process with these hyperparameters and its profiled log likelihood.
    fn with(x: &[Vec<f64>], y: &[f64], lengths: Vec<f64>, noise: f64) -> Option<(Self, f64)> {
        let n = x.len();
        let r = DMatrix::from_fn(n, n, |i, j| {
            correlation(&x[i], &x[j], &lengths) + if i == j { noise } else { 0.0 }
        });
        let chol = r.cholesky()?;
        let ones = DVector::from_element(n, 1.0);
        let y = DVector::from_column_slice(y);
        let r_ones = chol.solve(&ones);
        let mean = r_ones.dot(&y) / r_ones.dot(&ones);
        let centred = y.add_scalar(-mean);
        let alpha = chol.solve(&centred);
        let variance = centred.dot(&alpha) / n as f64;
        if !(variance > 0.0 && variance.is_finite()) {
            return None;
        }
        let log_det: f64 = 2.0
            * chol
                .l_dirty()
                .diagonal()
                .iter()
                .map(|v| v.ln())
                .sum::<f64>();
        let likelihood = -0.5 * (n as f64 * variance.ln() + log_det);
        let fitted = Self {
            x: x.to_vec(),
            lengths,
            noise,
            mean,
            variance,
            chol,
            alpha,
        };
        Some((fitted, likelihood))
    }

    /// The posterior mean and standard deviation at `p`.
    pub fn predict(&self, p: &[f64]) -> (f64, f64) {
        let k = DVector::from_iterator(
            self.x.len(),
            self.x.iter().map(|xi| correlation(xi, p, &self.lengths)),
        );
        let mu = self.mean + k.dot(&self.alpha);
        let v = self.chol.solve(&k);
        let var = (1.0 + self.noise - k.dot(&v)).max(0.0) * self.variance;
        (mu, var.sqrt())
    }

    /// The length scales, one per axis.
    pub fn lengths(&self) -> &[f64] {
        &self.lengths
    }

    /// `k` points of `pool`, each of greatest probability of a value below `target` once
    /// the ones before it are taken as observed at their predicted means, with this
    /// process's hyperparameters; fewer if the pool runs out.
    pub fn propose(&self, y: &[f64], target: f64, pool: &[Vec<f64>], k: usize) -> Vec<Vec<f64>> {
        let mut x = self.x.clone();
        let mut y = y.to_vec();
        let mut current = None::<Self>;
        let mut chosen: Vec<Vec<f64>> = Vec::with_capacity(k);
        let mut left: Vec<&Vec<f64>> = pool.iter().collect();
        while chosen.len() < k && !left.is_empty() {
            let gp = current.as_ref().unwrap_or(self);
            // the standardised distance below the target: the probability's order
            let below = |p: &[f64]| {
                let (mu, sd) = gp.predict(p);
                (target - mu) / sd.max(1e-300)
            };
            let (i, _) = left
                .iter()
                .map(|p| below(p))
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .expect("the pool is not empty");
            let p = left.swap_remove(i).clone();
            let (mu, _) = gp.predict(&p);
            x.push(p.clone());
            y.push(mu);
            chosen.push(p);
            current = Self::with(&x, &y, self.lengths.clone(), self.noise).map(|(s, _)| s);
            if current.is_none() {
                break;
            }
        }
        chosen
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Through noiseless samples of a smooth function, the posterior mean interpolates
    /// them and predicts between them; its deviation is small at a sample and grows away
    /// from the samples.
    #[test]
    fn interpolates_a_smooth_function_and_knows_where_it_has_not_looked() {
        let f = |x: f64| (6.0 * x).sin() + 0.5 * x;
        let x: Vec<Vec<f64>> = (0..12).map(|i| vec![i as f64 / 22.0]).collect();
        let y: Vec<f64> = x.iter().map(|p| f(p[0])).collect();
        let gp = Surrogate::fit(&x, &y).expect("a fit");
        for (p, v) in x.iter().zip(&y) {
            let (mu, sd) = gp.predict(p);
            assert!((mu - v).abs() < 1e-2, "{mu} against {v}");
            assert!(sd < 0.05, "{sd}");
        }
        let (mu, sd) = gp.predict(&[0.25]);
        assert!((mu - f(0.25)).abs() < 1e-2, "{mu} against {}", f(0.25));
        assert!(sd < 0.05);
        let (_, far) = gp.predict(&[0.95]);
        assert!(far > 10.0 * sd, "{far} against {sd}");
    }

    /// In two dimensions where the value depends on the first axis only, the second
    /// axis's length scale comes out the longer.
    #[test]
    fn finds_the_axis_that_matters() {
        let sobol = crate::sampling::Sobol::new(2, Some(3));
        let x: Vec<Vec<f64>> = (0..24).map(|i| sobol.point(i)).collect();
        let y: Vec<f64> = x.iter().map(|p| (8.0 * p[0]).cos()).collect();
        let gp = Surrogate::fit(&x, &y).expect("a fit");
        assert!(
            gp.lengths()[1] > 2.0 * gp.lengths()[0],
            "{:?}",
            gp.lengths()
        );
    }

    /// The batch goes where a value below the target is likely, and spreads: no two
    /// points of it coincide, and the first is near the minimum of a function the
    /// samples bracket.
    #[test]
    fn proposes_a_spread_batch_near_the_likely_minimum() {
        let f = |x: f64| -(-((x - 0.62) / 0.08).powi(2)).exp();
        let x: Vec<Vec<f64>> = (0..9).map(|i| vec![i as f64 / 8.0]).collect();
        let y: Vec<f64> = x.iter().map(|p| f(p[0])).collect();
        let gp = Surrogate::fit(&x, &y).expect("a fit");
        let pool: Vec<Vec<f64>> = (0..1001).map(|i| vec![i as f64 / 1000.0]).collect();
        let batch = gp.propose(&y, -1.1, &pool, 4);
        assert_eq!(batch.len(), 4);
        assert!((batch[0][0] - 0.62).abs() < 0.06, "{batch:?}");
        for (i, a) in batch.iter().enumerate() {
            for b in &batch[i + 1..] {
                assert!((a[0] - b[0]).abs() > 1e-3, "{batch:?}");
            }
        }
    }
}
