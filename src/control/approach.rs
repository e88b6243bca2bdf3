//! The guarded approach: depth `s` along the inward normal from the start pose, a quintic
//! from rest to `speed` over `duration` covering `distance`, then constant speed.

/// A guarded-approach depth profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Approach {
    /// Distance covered by the quintic, m.
    pub distance: f64,
    /// Duration of the quintic, s.
    pub duration: f64,
    /// Speed at its end and afterwards, m/s.
    pub speed: f64,
}

impl Approach {
    /// Depth, velocity and acceleration at time `t`.
    pub fn profile(&self, t: f64) -> (f64, f64, f64) {
        let (l, big_t, v) = (self.distance, self.duration, self.speed);
        if t >= big_t {
            return (l + v * (t - big_t), v, 0.0);
        }
        let t = t.max(0.0);
        // s(0) = s'(0) = s''(0) = 0, s(T) = L, s'(T) = v, s''(T) = 0
        let (t2, t3) = (big_t * big_t, big_t * big_t * big_t);
        let c3 = (10.0 * l - 4.0 * v * big_t) / t3;
        let c4 = (-15.0 * l + 7.0 * v * big_t) / (t3 * big_t);
        let c5 = (6.0 * l - 3.0 * v * big_t) / (t3 * t2);
        let s = ((c5 * t + c4) * t + c3) * t * t * t;
        let sd = ((5.0 * c5 * t + 4.0 * c4) * t + 3.0 * c3) * t * t;
        let sdd = ((20.0 * c5 * t + 12.0 * c4) * t + 6.0 * c3) * t;
        (s, sd, sdd)
    }

    /// Depth at time `t`.
    pub fn depth(&self, t: f64) -> f64 {
        self.profile(t).0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quintic_meets_its_boundary_conditions_and_is_smooth() {
        let a = Approach {
            distance: 0.023,
            duration: 0.4,
            speed: 0.02,
        };
        assert_eq!(a.profile(0.0), (0.0, 0.0, 0.0));
        let (s, sd, sdd) = a.profile(0.4 - 1e-12);
        assert!((s - 0.023).abs() < 1e-12 && (sd - 0.02).abs() < 1e-9 && sdd.abs() < 1e-8);
        // derivatives are consistent with finite differences
        let h = 1e-6;
        for t in [0.05, 0.2, 0.33] {
            let (s0, sd0, sdd0) = a.profile(t);
            assert!(((a.depth(t + h) - a.depth(t - h)) / (2.0 * h) - sd0).abs() < 1e-8);
            assert!(((a.profile(t + h).1 - a.profile(t - h).1) / (2.0 * h) - sdd0).abs() < 1e-6);
            assert!(s0 > 0.0);
        }
        assert!((a.depth(1.4) - (0.023 + 0.02)).abs() < 1e-15);
    }
}
