//! The force requirement a performance weight states, read in the time domain
//! (`docs/theory.md`, "Requirements from W1").
//!
//! The nominal-performance condition `|S_ff(jw)| < 1/|W1(jw)|` (eq 14) bounds the force
//! error of a desired-force step of size `D` through two numbers of `W1`:
//!
//! - its DC gain: the steady-state error is `|S_ff(0)| D < D / |W1(0)|`;
//! - its crossover `w_c`, where `|W1(j w_c)| = 1`: below `w_c` the loop must attenuate the
//!   error, so it must decay at least as fast as that of a first-order loop of bandwidth
//!   `w_c`, `e(t) = D exp(-w_c t)`. That reference error enters a band `b D` after
//!   `ln(1/b)/w_c`, and its RMS over an evaluation window `[t0, t1]` after the step is
//!   `D sqrt((exp(-2 w_c t0) - exp(-2 w_c t1)) / (2 w_c (t1 - t0)))`.
//!
//! The frequency bound does not imply the time-domain ones for every loop; they are the
//! time-domain statement of what the weight asks, and each is checked against the linear
//! loop in `tests/theory.rs`.

use crate::lti::Tf;
use serde::Serialize;

/// Why a weight states no time-domain requirement.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RequirementError {
    /// `|W1(0)| <= 1`: the weight allows a steady-state error as large as the step.
    #[error("|W1(0)| = {0} is not above 1: the weight asks for no steady-state accuracy")]
    NoDcGain(f64),
    /// `|W1(jw)|` does not fall to 1 at high frequency.
    #[error("|W1| = {0} at high frequency: the weight has no crossover, so no bandwidth")]
    NoCrossover(f64),
    /// The settling band is not in `(0, 1)`.
    #[error("the settling band {0} must be between 0 and 1")]
    Band(f64),
}

/// The limits a performance weight sets on a desired-force step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Requirement {
    /// `|W1(0)|`.
    pub dc_gain: f64,
    /// `w_c`, rad/s: where `|W1(jw)|` falls to 1.
    pub crossover: f64,
    /// The step `D`, N.
    pub step: f64,
    /// `D / |W1(0)|`, N.
    pub steady_state: f64,
    /// `ln(1/b) / w_c`, s, for the settling band `b`.
    pub settle_time: f64,
}

/// `w` where `|W1(jw)| = 1`, by bisection in `log w` (the magnitude of a stable
/// minimum-phase weight with `|W1(0)| > 1 > |W1(inf)|` crosses 1 there).
fn crossover(w1: &Tf) -> f64 {
    let (mut lo, mut hi) = (1e-9f64, 1e9f64);
    for _ in 0..200 {
        let mid = (lo * hi).sqrt();
        if w1.mag(mid) > 1.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo * hi).sqrt()
}

impl Requirement {
    /// The requirement `w1` states for a step of `step` N and a settling band `band`
    /// (a fraction of the step).
    pub fn from_weight(w1: &Tf, step: f64, band: f64) -> Result<Self, RequirementError> {
        if !(band > 0.0 && band < 1.0) {
            return Err(RequirementError::Band(band));
        }
        let dc_gain = w1.mag(0.0);
        if dc_gain.is_nan() || dc_gain <= 1.0 {
            return Err(RequirementError::NoDcGain(dc_gain));
        }
        let at_infinity = w1.mag(f64::INFINITY);
        if at_infinity.is_nan() || at_infinity >= 1.0 {
            return Err(RequirementError::NoCrossover(at_infinity));
        }
        let crossover = crossover(w1);
        let step = step.abs();
        Ok(Self {
            dc_gain,
            crossover,
            step,
            steady_state: step / dc_gain,
            settle_time: (1.0 / band).ln() / crossover,
        })
    }

    /// The RMS of the reference error `D exp(-w_c t)` over `[t0, t1]`, times after the
    /// step (N).
    pub fn force_rms(&self, t0: f64, t1: f64) -> f64 {
        let w = self.crossover;
        let t0 = t0.max(0.0);
        if t1 <= t0 {
            return self.step * (-w * t0).exp();
        }
        let mean_square = ((-2.0 * w * t0).exp() - (-2.0 * w * t1).exp()) / (2.0 * w * (t1 - t0));
        self.step * mean_square.sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_w1() -> Tf {
        Tf::from_real(0.5, &[-1.0], &[-0.01])
    }

    #[test]
    fn the_paper_weight_asks_two_percent_and_its_crossover() {
        let r = Requirement::from_weight(&paper_w1(), 10.0, 0.02).unwrap();
        assert!((r.dc_gain - 50.0).abs() < 1e-12);
        assert!((r.steady_state - 0.2).abs() < 1e-12);
        // |W1(jw)|^2 = 0.25 (w^2 + 1)/(w^2 + 1e-4) = 1  =>  w^2 = (0.25 - 1e-4)/0.75
        let w_c = ((0.25f64 - 1e-4) / 0.75).sqrt();
        assert!((r.crossover - w_c).abs() < 1e-9 * w_c, "{}", r.crossover);
        assert!((r.settle_time - 50f64.ln() / w_c).abs() < 1e-9);
        // the RMS of D exp(-w t) over [0, T] against a fine quadrature
        let (t0, t1) = (0.5, 4.0);
        let n = 200_000;
        let dt = (t1 - t0) / n as f64;
        let sum: f64 = (0..n)
            .map(|k| (10.0 * (-w_c * (t0 + (k as f64 + 0.5) * dt)).exp()).powi(2))
            .sum();
        let rms = (sum / n as f64).sqrt();
        assert!((r.force_rms(t0, t1) - rms).abs() < 1e-6 * rms);
    }

    #[test]
    fn weights_without_dc_gain_or_crossover_state_nothing() {
        let flat = Tf::constant(0.5);
        assert!(matches!(
            Requirement::from_weight(&flat, 10.0, 0.02),
            Err(RequirementError::NoDcGain(_))
        ));
        let high = Tf::from_real(2.0, &[-1.0], &[-0.01]);
        assert!(matches!(
            Requirement::from_weight(&high, 10.0, 0.02),
            Err(RequirementError::NoCrossover(_))
        ));
    }
}
