//! The uncertain parameters of one case, by name.

use crate::robust::Environment;
use crate::sim::SensorSpec;
use serde::{Deserialize, Serialize};

/// What a case varies, each drawn from its scenario field (SI units). The columns of
/// `cases.csv` follow [`CaseParams::NAMES`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseParams {
    /// `K_E`, N/m (`environment.stiffness`).
    pub stiffness: f64,
    /// `C_E`, N s/m (`environment.damping`).
    pub damping: f64,
    /// `M_E`, kg (`environment.mass`).
    pub mass: f64,
    /// Coulomb friction coefficient between tool and surface (`environment.friction`).
    pub friction: f64,
    /// Shift of the surface along its outward normal, m (`environment.surface.offset`).
    pub surface_offset: f64,
    /// Tilt of the surface about its tilt axis, rad (`environment.surface.tilt`).
    pub surface_tilt: f64,
    /// Relative error of the controller's model masses (`arm.mass_error`).
    pub mass_error: f64,
    /// Relative error of the force the controller reads (`controller.force_gain_error`).
    pub force_gain_error: f64,
    /// The force sensor's bias, N (`sensor.bias`).
    pub sensor_bias: f64,
    /// The standard deviation of its noise, N (`sensor.noise_std`).
    pub sensor_noise_std: f64,
    /// The cut-off of its low-pass filter, Hz; infinite without a filter (`sensor.cutoff_hz`).
    pub sensor_cutoff_hz: f64,
}

impl CaseParams {
    /// The parameters' names, in the order they are drawn and written.
    pub const NAMES: [&'static str; 11] = [
        "stiffness",
        "damping",
        "mass",
        "friction",
        "surface_offset",
        "surface_tilt",
        "mass_error",
        "force_gain_error",
        "sensor_bias",
        "sensor_noise_std",
        "sensor_cutoff_hz",
    ];

    /// Where the stiffness is in [`CaseParams::NAMES`] and [`CaseParams::values`].
    pub const STIFFNESS: usize = 0;
    /// Where the damping is.
    pub const DAMPING: usize = 1;

    /// The values in [`CaseParams::NAMES`] order.
    pub fn values(&self) -> [f64; 11] {
        [
            self.stiffness,
            self.damping,
            self.mass,
            self.friction,
            self.surface_offset,
            self.surface_tilt,
            self.mass_error,
            self.force_gain_error,
            self.sensor_bias,
            self.sensor_noise_std,
            self.sensor_cutoff_hz,
        ]
    }

    /// The parameters from values in [`CaseParams::NAMES`] order.
    pub fn from_values(v: [f64; 11]) -> Self {
        let [stiffness, damping, mass, friction, surface_offset, surface_tilt, mass_error, force_gain_error, sensor_bias, sensor_noise_std, sensor_cutoff_hz] =
            v;
        Self {
            stiffness,
            damping,
            mass,
            friction,
            surface_offset,
            surface_tilt,
            mass_error,
            force_gain_error,
            sensor_bias,
            sensor_noise_std,
            sensor_cutoff_hz,
        }
    }

    /// The case's force sensor.
    pub fn sensor(&self) -> SensorSpec {
        SensorSpec {
            bias: self.sensor_bias,
            noise_std: self.sensor_noise_std,
            cutoff_hz: self
                .sensor_cutoff_hz
                .is_finite()
                .then_some(self.sensor_cutoff_hz),
        }
    }

    /// The case's environment `E_k(s) = M_E s^2 + C_E s + K_E` (eq 5-6).
    pub fn environment(&self) -> Environment {
        Environment {
            mass: self.mass,
            damping: self.damping,
            stiffness: self.stiffness,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_round_trip_in_name_order() {
        let v = [
            1e5,
            20.0,
            0.05,
            0.3,
            -1e-3,
            0.01,
            0.1,
            -0.02,
            0.1,
            0.2,
            f64::INFINITY,
        ];
        let p = CaseParams::from_values(v);
        assert_eq!(p.values(), v);
        assert_eq!((p.stiffness, p.force_gain_error), (1e5, -0.02));
        assert_eq!(CaseParams::NAMES[4], "surface_offset");
        assert_eq!(p.values()[CaseParams::STIFFNESS], p.stiffness);
        assert_eq!(CaseParams::NAMES[CaseParams::DAMPING], "damping");
        assert_eq!(
            p.sensor().cutoff_hz,
            None,
            "an infinite cut-off is no filter"
        );
    }
}
