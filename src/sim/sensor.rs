//! The force sensor: the true contact force with optional bias, white noise and a
//! first-order low-pass filter, seeded so that a case is reproducible.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

/// Imperfections of the force sensor, per component of the force along the contact normal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSpec {
    /// Constant offset added to the reading, N.
    pub bias: f64,
    /// Standard deviation of white noise added each sample, N.
    pub noise_std: f64,
    /// Cut-off of a first-order low-pass filter, Hz (none when absent).
    pub cutoff_hz: Option<f64>,
}

/// The update factor per sample of the first-order low-pass filter with cut-off `fc` Hz
/// sampled every `dt` s: the exact discretisation of `1/(tau s + 1)` for a held input.
pub fn low_pass_alpha(fc: f64, dt: f64) -> f64 {
    1.0 - (-2.0 * std::f64::consts::PI * fc * dt).exp()
}

/// A running sensor.
#[derive(Clone, Debug)]
pub struct ForceSensor {
    spec: SensorSpec,
    rng: ChaCha8Rng,
    noise: Option<Normal<f64>>,
    alpha: Option<f64>,
    state: Option<f64>,
}

impl ForceSensor {
    /// A sensor sampled every `dt` seconds; `seed` fixes its noise.
    pub fn new(spec: SensorSpec, dt: f64, seed: u64) -> Self {
        let noise = (spec.noise_std > 0.0)
            .then(|| Normal::new(0.0, spec.noise_std).ok())
            .flatten();
        let alpha = spec.cutoff_hz.map(|fc| low_pass_alpha(fc, dt));
        Self {
            spec,
            rng: ChaCha8Rng::seed_from_u64(seed),
            noise,
            alpha,
            state: None,
        }
    }

    /// The reading for the true force `f`.
    pub fn read(&mut self, f: f64) -> f64 {
        let mut y = f + self.spec.bias;
        if let Some(n) = &self.noise {
            y += n.sample(&mut self.rng);
        }
        if let Some(a) = self.alpha {
            let s = self.state.get_or_insert(y);
            *s += a * (y - *s);
            y = *s;
        }
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ideal_sensor_reads_the_truth() {
        let mut s = ForceSensor::new(SensorSpec::default(), 1e-3, 1);
        assert_eq!(s.read(3.25), 3.25);
    }

    #[test]
    fn low_pass_settles_with_its_time_constant() {
        let spec = SensorSpec {
            cutoff_hz: Some(10.0),
            ..SensorSpec::default()
        };
        let mut s = ForceSensor::new(spec, 1e-3, 1);
        s.read(0.0);
        let tau = 1.0 / (2.0 * std::f64::consts::PI * 10.0);
        let steps = (tau / 1e-3).round() as usize;
        let mut y = 0.0;
        for _ in 0..steps {
            y = s.read(1.0);
        }
        // after one time constant: 1 - 1/e, to the rounding of tau to whole steps
        assert!((y - (1.0 - (-(steps as f64) * 1e-3 / tau).exp())).abs() < 1e-12);
    }

    #[test]
    fn noise_is_seeded_and_has_its_spread() {
        let spec = SensorSpec {
            noise_std: 0.5,
            bias: 0.1,
            ..SensorSpec::default()
        };
        let read = |seed| {
            let mut s = ForceSensor::new(spec, 1e-3, seed);
            (0..20_000).map(|_| s.read(1.0)).collect::<Vec<_>>()
        };
        assert_eq!(read(7), read(7));
        assert_ne!(read(7), read(8));
        let v = read(7);
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let std = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
        assert!(
            (mean - 1.1).abs() < 0.02 && (std - 0.5).abs() < 0.02,
            "{mean} {std}"
        );
    }
}
