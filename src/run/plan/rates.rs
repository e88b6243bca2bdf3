//! When a plan's controllers run: the physics step, the steps per control period, the
//! delay.

use crate::scenario::Loaded;

/// When a plan's controllers run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates {
    /// The physics step, s.
    pub dt: f64,
    /// Physics steps per control period.
    pub period_steps: usize,
    /// One control period of delay between measurement and command.
    pub delay: bool,
}

impl Rates {
    /// The control period, s.
    pub fn period(&self) -> f64 {
        self.dt * self.period_steps as f64
    }
}

/// The control period: the physics step times the steps per control period.
pub(super) fn control_period(loaded: &Loaded) -> (usize, f64) {
    let s = &loaded.scenario;
    let dt = s.dt();
    let steps =
        (s.controller.timing().control_rate).map_or(1, |r| (1.0 / (r.0 * dt)).round() as usize);
    (steps, dt * steps as f64)
}
