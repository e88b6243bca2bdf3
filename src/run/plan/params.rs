//! The uncertain parameters of one case, by name.

use crate::robust::sampled::SensorModel;
use crate::robust::Environment;
use crate::scenario::{ControllerSpec, Loaded, Param, ScenarioError};
use crate::sim::{low_pass_alpha, SensorSpec};
use serde::{Deserialize, Serialize};
use std::ops::Index;

/// What a scenario can vary from case to case. The columns of `cases.csv` follow
/// [`Parameter::ALL`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Parameter {
    /// `K_E`, N/m (`environment.stiffness`).
    Stiffness,
    /// `C_E`, N s/m (`environment.damping`).
    Damping,
    /// `M_E`, kg (`environment.mass`).
    Mass,
    /// Coulomb friction coefficient between tool and surface (`environment.friction`).
    Friction,
    /// Shift of the surface along its outward normal, m (`environment.surface.offset`).
    SurfaceOffset,
    /// Tilt of the surface about its tilt axis, rad (`environment.surface.tilt`).
    SurfaceTilt,
    /// Relative error of the controller's model masses (`arm.mass_error`).
    MassError,
    /// Relative error of the force the controller reads (`controller.force_gain_error`).
    ForceGainError,
    /// The force sensor's bias, N (`sensor.bias`).
    SensorBias,
    /// The standard deviation of its noise, N (`sensor.noise_std`).
    SensorNoiseStd,
    /// The cut-off of its low-pass filter, Hz; infinite without a filter (`sensor.cutoff_hz`).
    SensorCutoffHz,
}

impl Parameter {
    /// Every parameter, in the order they are drawn and written.
    pub const ALL: [Parameter; 11] = [
        Parameter::Stiffness,
        Parameter::Damping,
        Parameter::Mass,
        Parameter::Friction,
        Parameter::SurfaceOffset,
        Parameter::SurfaceTilt,
        Parameter::MassError,
        Parameter::ForceGainError,
        Parameter::SensorBias,
        Parameter::SensorNoiseStd,
        Parameter::SensorCutoffHz,
    ];

    /// Its column in `cases.csv`.
    pub const fn name(self) -> &'static str {
        match self {
            Parameter::Stiffness => "stiffness",
            Parameter::Damping => "damping",
            Parameter::Mass => "mass",
            Parameter::Friction => "friction",
            Parameter::SurfaceOffset => "surface_offset",
            Parameter::SurfaceTilt => "surface_tilt",
            Parameter::MassError => "mass_error",
            Parameter::ForceGainError => "force_gain_error",
            Parameter::SensorBias => "sensor_bias",
            Parameter::SensorNoiseStd => "sensor_noise_std",
            Parameter::SensorCutoffHz => "sensor_cutoff_hz",
        }
    }

    /// The scenario field it is written in.
    pub const fn field(self) -> &'static str {
        match self {
            Parameter::Stiffness => "environment.stiffness",
            Parameter::Damping => "environment.damping",
            Parameter::Mass => "environment.mass",
            Parameter::Friction => "environment.friction",
            Parameter::SurfaceOffset => "environment.surface.offset",
            Parameter::SurfaceTilt => "environment.surface.tilt",
            Parameter::MassError => "arm.mass_error",
            Parameter::ForceGainError => "controller.force_gain_error",
            Parameter::SensorBias => "sensor.bias",
            Parameter::SensorNoiseStd => "sensor.noise_std",
            Parameter::SensorCutoffHz => "sensor.cutoff_hz",
        }
    }

    /// Its SI unit, empty for a ratio.
    pub const fn unit(self) -> &'static str {
        match self {
            Parameter::Stiffness => "N/m",
            Parameter::Damping => "N s/m",
            Parameter::Mass => "kg",
            Parameter::SurfaceOffset => "m",
            Parameter::SurfaceTilt => "rad",
            Parameter::SensorBias | Parameter::SensorNoiseStd => "N",
            Parameter::SensorCutoffHz => "Hz",
            Parameter::Friction | Parameter::MassError | Parameter::ForceGainError => "",
        }
    }

    /// Where it is in [`Parameter::ALL`].
    const fn position(self) -> usize {
        self as usize
    }
}

/// One `T` for each [`Parameter`], indexed by it.
#[derive(Clone, Debug, PartialEq)]
pub struct PerParameter<T>([T; 11]);

impl<T> PerParameter<T> {
    /// The table whose entry for `p` is `f(p)`.
    pub fn from_fn(mut f: impl FnMut(Parameter) -> T) -> Self {
        Self(Parameter::ALL.map(&mut f))
    }

    /// Each parameter with its entry, in [`Parameter::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = (Parameter, &T)> {
        Parameter::ALL.into_iter().zip(&self.0)
    }

    /// The table of `f` of each entry.
    pub fn map<U>(&self, mut f: impl FnMut(&T) -> U) -> PerParameter<U> {
        PerParameter::from_fn(|p| f(&self[p]))
    }
}

impl<T> Index<Parameter> for PerParameter<T> {
    type Output = T;
    fn index(&self, p: Parameter) -> &T {
        &self.0[p.position()]
    }
}

/// What a case varies, each drawn from its scenario field (SI units), one field for
/// each [`Parameter`].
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
    /// The values of the controller's parameters set per case, in the order of the
    /// plan's [`ControllerParam`]s (the rest 0).
    pub controller: [f64; MAX_CONTROLLER_PARAMS],
}

/// The most parameters a controller may have set per case (drawn or on a grid).
pub const MAX_CONTROLLER_PARAMS: usize = 8;

/// A parameter of the controller set per case (an FMU's parameter variable, an External
/// program's parameter): drawn per case or on a grid like the environment's, written in
/// `cases.csv` as `controller.<name>`.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerParam {
    /// The controller's name for it.
    pub name: String,
    /// Its distribution or grid.
    pub param: Param,
}

impl ControllerParam {
    /// Its column in `cases.csv`.
    pub fn column(&self) -> String {
        format!("controller.{}", self.name)
    }

    /// The number of values its grid has (1 when it is drawn).
    pub fn grid_size(&self) -> usize {
        self.param.grid().map_or(1, |g| g.len())
    }
}

impl CaseParams {
    /// The value of `p`.
    pub fn get(&self, p: Parameter) -> f64 {
        match p {
            Parameter::Stiffness => self.stiffness,
            Parameter::Damping => self.damping,
            Parameter::Mass => self.mass,
            Parameter::Friction => self.friction,
            Parameter::SurfaceOffset => self.surface_offset,
            Parameter::SurfaceTilt => self.surface_tilt,
            Parameter::MassError => self.mass_error,
            Parameter::ForceGainError => self.force_gain_error,
            Parameter::SensorBias => self.sensor_bias,
            Parameter::SensorNoiseStd => self.sensor_noise_std,
            Parameter::SensorCutoffHz => self.sensor_cutoff_hz,
        }
    }

    /// The parameters whose value for `p` is `f(p)`, drawn in [`Parameter::ALL`] order.
    pub fn from_fn(f: impl FnMut(Parameter) -> f64) -> Self {
        let v = PerParameter::from_fn(f);
        Self {
            stiffness: v[Parameter::Stiffness],
            damping: v[Parameter::Damping],
            mass: v[Parameter::Mass],
            friction: v[Parameter::Friction],
            surface_offset: v[Parameter::SurfaceOffset],
            surface_tilt: v[Parameter::SurfaceTilt],
            mass_error: v[Parameter::MassError],
            force_gain_error: v[Parameter::ForceGainError],
            sensor_bias: v[Parameter::SensorBias],
            sensor_noise_std: v[Parameter::SensorNoiseStd],
            sensor_cutoff_hz: v[Parameter::SensorCutoffHz],
            controller: [0.0; MAX_CONTROLLER_PARAMS],
        }
    }

    /// The same parameters with the controller's `k`-th parameter set per case `f(k)`,
    /// for each of `n`.
    pub fn with_controller(mut self, n: usize, f: impl FnMut(usize) -> f64) -> Self {
        for (k, v) in (0..n).map(f).enumerate() {
            self.controller[k] = v;
        }
        self
    }

    /// Each parameter with its value, in [`Parameter::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = (Parameter, f64)> + '_ {
        Parameter::ALL.into_iter().map(|p| (p, self.get(p)))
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

    /// What the controller reads of the force in this case, its filter updated every
    /// physics step `dt`, less the controller's `tare`: the one place the force-gain error
    /// and the filter's factor are computed, for the prediction and the analysis alike.
    pub fn sensor_model(&self, dt: f64, tare: f64) -> SensorModel {
        let sensor = self.sensor();
        SensorModel {
            gain: 1.0 + self.force_gain_error,
            bias: sensor.bias,
            alpha: sensor.cutoff_hz.map(|fc| low_pass_alpha(fc, dt)),
            tare,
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

/// The scenario's uncertain parameters, each from its field. A sensor without a filter
/// has an infinite cut-off.
pub(super) fn param_table(loaded: &Loaded) -> PerParameter<Param> {
    let s = &loaded.scenario;
    let env = &s.environment;
    PerParameter::from_fn(|p| match p {
        Parameter::Stiffness => env.stiffness.0.clone(),
        Parameter::Damping => env.damping.0.clone(),
        Parameter::Mass => env.mass.0.clone(),
        Parameter::Friction => env.friction.0.clone(),
        Parameter::SurfaceOffset => env.surface.offset.0.clone(),
        Parameter::SurfaceTilt => env.surface.tilt.0.clone(),
        Parameter::MassError => s.arm.mass_error.0.clone(),
        Parameter::ForceGainError => s.controller.timing().force_gain_error.0.clone(),
        Parameter::SensorBias => s.sensor.bias.0.clone(),
        Parameter::SensorNoiseStd => s.sensor.noise_std.0.clone(),
        Parameter::SensorCutoffHz => {
            (s.sensor.cutoff_hz.as_ref()).map_or(Param::Fixed(f64::INFINITY), |c| c.0.clone())
        }
    })
}

/// The parameters a controller is given (an FMU's parameter variables, an External
/// program's `parameters`), by name: the fixed ones, and those given a distribution or a
/// grid (set per case, at most [`MAX_CONTROLLER_PARAMS`]).
pub(super) fn controller_params(loaded: &Loaded) -> Result<Given, ScenarioError> {
    let given = match &loaded.scenario.controller {
        ControllerSpec::Fmu(f) => &f.parameters,
        ControllerSpec::External(e) => &e.parameters,
        _ => return Ok(Given::default()),
    };
    let (mut fixed, mut out) = (Vec::new(), Vec::new());
    for (name, p) in given {
        match &p.0 {
            Param::Fixed(v) => fixed.push((name.clone(), *v)),
            p => out.push(ControllerParam {
                name: name.clone(),
                param: p.clone(),
            }),
        }
    }
    if out.len() > MAX_CONTROLLER_PARAMS {
        let why = format!(
            "{} parameters set per case; a controller may have at most {MAX_CONTROLLER_PARAMS}",
            out.len()
        );
        return Err(super::field::at(loaded, "controller.parameters", why));
    }
    Ok(Given { fixed, drawn: out })
}

/// A controller's parameters: the fixed ones by name, and those set per case (drawn or
/// on a grid).
#[derive(Default)]
pub(super) struct Given {
    pub fixed: Vec<(String, f64)>,
    pub drawn: Vec<ControllerParam>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_parameter_has_its_own_field_and_position() {
        let p = CaseParams::from_fn(|q| q.position() as f64 + 0.5);
        for (k, q) in Parameter::ALL.into_iter().enumerate() {
            assert_eq!(q.position(), k);
            assert_eq!(p.get(q), k as f64 + 0.5, "{}", q.name());
        }
        assert_eq!((p.stiffness, p.force_gain_error), (0.5, 7.5));
        assert_eq!(Parameter::SurfaceOffset.name(), "surface_offset");
        let names: std::collections::BTreeSet<_> = Parameter::ALL.map(Parameter::name).into();
        assert_eq!(names.len(), 11);
        // serde's field names are the columns
        let json = serde_json::to_value(p).unwrap();
        for q in Parameter::ALL {
            assert_eq!(json[q.name()], p.get(q), "{}", q.name());
        }
        let unfiltered = CaseParams {
            sensor_cutoff_hz: f64::INFINITY,
            ..p
        };
        assert_eq!(
            unfiltered.sensor().cutoff_hz,
            None,
            "an infinite cut-off is no filter"
        );
    }
}
