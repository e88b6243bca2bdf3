//! What a case is measured by: its metrics, by name ([`Metric`]) and as values
//! ([`Metrics`]), each judged metric's limit taken from the scenario's thresholds.

use crate::scenario::Thresholds;
use serde::{Deserialize, Serialize};

/// One of a case's metrics, by name: the columns of `cases.csv` and the rows of the
/// summary table, in [`Metric::ALL`] order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Metric {
    /// [`Metrics::first_contact`].
    FirstContact,
    /// [`Metrics::force_rms`].
    ForceRms,
    /// [`Metrics::force_peak`].
    ForcePeak,
    /// [`Metrics::overshoot`].
    Overshoot,
    /// [`Metrics::steady_state`].
    SteadyState,
    /// [`Metrics::settle_time`].
    SettleTime,
    /// [`Metrics::contact_losses`].
    ContactLosses,
    /// [`Metrics::penetration`].
    Penetration,
    /// [`Metrics::final_force`].
    FinalForce,
    /// [`Metrics::saturated`].
    Saturated,
    /// [`Metrics::velocity_exceeded`].
    VelocityExceeded,
    /// [`Metrics::path_rms`].
    PathRms,
    /// [`Metrics::path_peak`].
    PathPeak,
    /// [`Metrics::moving_force_error`].
    MovingForceError,
    /// [`Metrics::moving_force_rms`].
    MovingForceRms,
    /// [`Metrics::friction`].
    Friction,
}

impl Metric {
    /// Every metric, in column order.
    pub const ALL: [Metric; 11] = [
        Metric::FirstContact,
        Metric::ForceRms,
        Metric::ForcePeak,
        Metric::Overshoot,
        Metric::SteadyState,
        Metric::SettleTime,
        Metric::ContactLosses,
        Metric::Penetration,
        Metric::FinalForce,
        Metric::Saturated,
        Metric::VelocityExceeded,
    ];

    /// The metrics of a task with a path along the surface, in column order after
    /// [`Metric::ALL`].
    pub const MOTION: [Metric; 5] = [
        Metric::PathRms,
        Metric::PathPeak,
        Metric::MovingForceError,
        Metric::MovingForceRms,
        Metric::Friction,
    ];

    /// The metrics of a task, in column order: [`Metric::ALL`], then [`Metric::MOTION`]
    /// when it has a path (a task without one has the columns it always had).
    pub fn of_task(motion: bool) -> Vec<Metric> {
        let extra = if motion { &Self::MOTION[..] } else { &[] };
        Self::ALL.iter().chain(extra).copied().collect()
    }

    /// The metrics a scenario can set a limit on, in the order a verdict checks them.
    pub const JUDGED: [Metric; 13] = [
        Metric::ForceRms,
        Metric::ForcePeak,
        Metric::Overshoot,
        Metric::SteadyState,
        Metric::SettleTime,
        Metric::Penetration,
        Metric::ContactLosses,
        Metric::Saturated,
        Metric::VelocityExceeded,
        Metric::PathRms,
        Metric::PathPeak,
        Metric::MovingForceError,
        Metric::MovingForceRms,
    ];

    /// The column name.
    pub fn name(self) -> &'static str {
        match self {
            Metric::FirstContact => "first_contact",
            Metric::ForceRms => "force_rms",
            Metric::ForcePeak => "force_peak",
            Metric::Overshoot => "overshoot",
            Metric::SteadyState => "steady_state",
            Metric::SettleTime => "settle_time",
            Metric::ContactLosses => "contact_losses",
            Metric::Penetration => "penetration",
            Metric::FinalForce => "final_force",
            Metric::Saturated => "saturated",
            Metric::VelocityExceeded => "velocity_exceeded",
            Metric::PathRms => "path_rms",
            Metric::PathPeak => "path_peak",
            Metric::MovingForceError => "moving_force_error",
            Metric::MovingForceRms => "moving_force_rms",
            Metric::Friction => "friction_force",
        }
    }

    /// What it is, in words, for a reader.
    pub fn label(self) -> &'static str {
        match self {
            Metric::FirstContact => "first contact",
            Metric::ForceRms => "force error RMS",
            Metric::ForcePeak => "force error peak",
            Metric::Overshoot => "overshoot",
            Metric::SteadyState => "steady-state error",
            Metric::SettleTime => "settling time",
            Metric::ContactLosses => "contact losses",
            Metric::Penetration => "penetration",
            Metric::FinalForce => "final force",
            Metric::Saturated => "steps with a torque at its limit",
            Metric::VelocityExceeded => "steps with a joint over its speed limit",
            Metric::PathRms => "path error RMS",
            Metric::PathPeak => "path error peak",
            Metric::MovingForceError => "force error while moving",
            Metric::MovingForceRms => "force error RMS while moving",
            Metric::Friction => "friction while moving",
        }
    }

    /// The SI unit (empty for ratios and counts).
    pub fn unit(self) -> &'static str {
        match self {
            Metric::FirstContact | Metric::SettleTime => "s",
            Metric::ForceRms
            | Metric::ForcePeak
            | Metric::SteadyState
            | Metric::FinalForce
            | Metric::MovingForceError
            | Metric::MovingForceRms
            | Metric::Friction => "N",
            Metric::Penetration | Metric::PathRms | Metric::PathPeak => "m",
            Metric::Overshoot
            | Metric::ContactLosses
            | Metric::Saturated
            | Metric::VelocityExceeded => "",
        }
    }

    /// The scenario's limit on this metric, if it sets one.
    pub fn limit(self, th: &Thresholds) -> Option<f64> {
        match self {
            Metric::ForceRms => th.force_rms,
            Metric::ForcePeak => th.force_peak,
            Metric::Overshoot => th.overshoot,
            Metric::SteadyState => th.steady_state,
            Metric::SettleTime => th.settle_time,
            Metric::Penetration => th.penetration,
            Metric::ContactLosses => th.contact_losses.map(|l| l as f64),
            Metric::Saturated => th.saturated,
            Metric::VelocityExceeded => th.velocity_exceeded,
            Metric::PathRms => th.path_rms,
            Metric::PathPeak => th.path_peak,
            Metric::MovingForceError => th.moving_force_error,
            Metric::MovingForceRms => th.moving_force_rms,
            Metric::FirstContact | Metric::FinalForce | Metric::Friction => None,
        }
    }
}

/// A case's force-tracking metrics. Times in s, forces in N, deflection in m. Values that
/// do not apply (no contact) are NaN.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Time of first contact (controller switched to force control).
    pub first_contact: f64,
    /// RMS of `f_d - f_s` over the window.
    pub force_rms: f64,
    /// Largest `|f_d - f_s|` over the window.
    pub force_peak: f64,
    /// `max(f_s) - f_d` after the last change, as a fraction of the last step (>= 0).
    pub overshoot: f64,
    /// `|mean(f_d - f_s)|` over the last 10% of the run.
    pub steady_state: f64,
    /// Time from the last desired-force change until `|f_d - f_s|` stays in the band
    /// (infinite if it never does).
    pub settle_time: f64,
    /// Contact losses after first contact.
    pub contact_losses: usize,
    /// Largest deflection of the environment.
    pub penetration: f64,
    /// `f_s` at the end.
    pub final_force: f64,
    /// Fraction of the physics steps (each within one held control period) in which a
    /// joint's torque was cut to its `<limit effort>`.
    pub saturated: f64,
    /// Fraction of the physics steps that ended with a joint faster than its
    /// `<limit velocity>`.
    pub velocity_exceeded: f64,
    /// The motion's, when the task has a path along the surface and the case touched.
    pub motion: Option<MotionMetrics>,
}

impl MotionMetrics {
    /// The motion of a case whose run ended before the motion did: nothing of it is
    /// measured.
    pub const NOT_MEASURED: Self = Self {
        path_rms: f64::NAN,
        path_peak: f64::NAN,
        moving_force_error: f64::NAN,
        moving_force_rms: f64::NAN,
        friction: f64::NAN,
    };
}

/// The metrics of a case's motion along the task's path.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotionMetrics {
    /// RMS of the tool's distance from the path's point, in the tangent plane, over the
    /// motion (from its start until it is back at rest), m.
    pub path_rms: f64,
    /// Largest such distance over the motion, m.
    pub path_peak: f64,
    /// `|mean(f_d - f_s)|` over the second half of the cruise at constant speed: the
    /// steady-state error while moving, N.
    pub moving_force_error: f64,
    /// RMS of `f_d - f_s` over the motion, N.
    pub moving_force_rms: f64,
    /// Mean friction force on the tool over the cruise, N.
    pub friction: f64,
}

impl Metrics {
    /// The metrics of a case that produced none (it could not run): NaN, and an infinite
    /// settling time.
    pub fn none() -> Self {
        Self {
            first_contact: f64::NAN,
            force_rms: f64::NAN,
            force_peak: f64::NAN,
            overshoot: f64::NAN,
            steady_state: f64::NAN,
            settle_time: f64::INFINITY,
            contact_losses: 0,
            penetration: f64::NAN,
            final_force: f64::NAN,
            saturated: f64::NAN,
            velocity_exceeded: f64::NAN,
            motion: None,
        }
    }

    /// The value of one metric.
    pub fn get(&self, metric: Metric) -> f64 {
        match metric {
            Metric::FirstContact => self.first_contact,
            Metric::ForceRms => self.force_rms,
            Metric::ForcePeak => self.force_peak,
            Metric::Overshoot => self.overshoot,
            Metric::SteadyState => self.steady_state,
            Metric::SettleTime => self.settle_time,
            Metric::ContactLosses => self.contact_losses as f64,
            Metric::Penetration => self.penetration,
            Metric::FinalForce => self.final_force,
            Metric::Saturated => self.saturated,
            Metric::VelocityExceeded => self.velocity_exceeded,
            Metric::PathRms => self.motion.map_or(f64::NAN, |m| m.path_rms),
            Metric::PathPeak => self.motion.map_or(f64::NAN, |m| m.path_peak),
            Metric::MovingForceError => self.motion.map_or(f64::NAN, |m| m.moving_force_error),
            Metric::MovingForceRms => self.motion.map_or(f64::NAN, |m| m.moving_force_rms),
            Metric::Friction => self.motion.map_or(f64::NAN, |m| m.friction),
        }
    }
}

/// Four significant digits.
pub fn short(v: f64) -> String {
    if v.is_infinite() {
        return if v > 0.0 { "inf" } else { "-inf" }.into();
    }
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let mag = v.abs().log10().floor() as i32;
    if (-3..5).contains(&mag) {
        format!("{:.*}", (3 - mag).max(0) as usize, v)
    } else {
        format!("{v:.3e}")
    }
}
