//! Contact detection that survives a biased, noisy force sensor. While the tool moves in
//! free space the true contact force is zero, so the readings there are the sensor's own
//! offset and noise: their running mean is the tare the controller subtracts from then on,
//! and their spread raises the contact threshold. Contact is declared when the tared
//! reading exceeds `threshold + 5 sigma` (a false alarm per sample has a probability of
//! about 3e-7 for Gaussian noise), once the first ten control periods have calibrated the
//! sensor. An ideal sensor reads exactly zero in free space: its tare and spread stay
//! zero and the plain threshold applies.

/// The free-space statistics of the sensor's readings (Welford's running mean and
/// variance).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactDetector {
    samples: usize,
    mean: f64,
    m2: f64,
}

/// Standard deviations of the free-space noise added to the contact threshold.
const MARGIN_SIGMAS: f64 = 5.0;

/// Readings taken as free space before contact can be declared: the first control periods
/// calibrate the sensor (the scenario starts the tool `gap` away from the surface).
const CALIBRATION_SAMPLES: usize = 10;

impl ContactDetector {
    /// The tare: the mean free-space reading, N.
    pub fn tare(&self) -> f64 {
        self.mean
    }

    /// The standard deviation of the free-space readings, N.
    pub fn spread(&self) -> f64 {
        if self.samples < 2 {
            0.0
        } else {
            (self.m2 / (self.samples - 1) as f64).sqrt()
        }
    }

    /// Whether `reading` (raw, N) shows contact against `threshold` (N, after the tare);
    /// a reading that does not is taken into the free-space statistics.
    pub fn touches(&mut self, reading: f64, threshold: f64) -> bool {
        let calibrated = self.samples >= CALIBRATION_SAMPLES;
        if calibrated && reading - self.mean > threshold + MARGIN_SIGMAS * self.spread() {
            return true;
        }
        self.observe(reading);
        false
    }

    /// Takes `reading` (raw, N) into the free-space statistics.
    pub fn observe(&mut self, reading: f64) {
        self.samples += 1;
        let delta = reading - self.mean;
        self.mean += delta / self.samples as f64;
        self.m2 += delta * (reading - self.mean);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};

    #[test]
    fn an_ideal_sensor_keeps_the_plain_threshold() {
        let mut d = ContactDetector::default();
        assert!(!d.touches(5.0, 0.1), "the first readings calibrate");
        let mut d = ContactDetector::default();
        assert!((0..100).all(|_| !d.touches(0.0, 0.1)));
        assert_eq!((d.tare(), d.spread()), (0.0, 0.0));
        let mut at_threshold = d;
        assert!(!at_threshold.touches(0.1, 0.1));
        assert!(d.touches(0.1 + 1e-12, 0.1));
    }

    #[test]
    fn bias_and_noise_are_tared_and_ignored_in_free_space() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let noise = Normal::new(0.1, 0.2).unwrap();
        let mut d = ContactDetector::default();
        let false_alarms = (0..20_000)
            .filter(|_| d.touches(noise.sample(&mut rng), 0.1))
            .count();
        assert_eq!(false_alarms, 0);
        assert!((d.tare() - 0.1).abs() < 0.01, "{}", d.tare());
        assert!((d.spread() - 0.2).abs() < 0.01, "{}", d.spread());
        // a real contact force of 1.2 N stands out of the noise
        assert!(d.touches(0.1 + 1.2, 0.1));
    }
}
