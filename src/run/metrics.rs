//! Metrics of a case over its evaluation window, and the verdict against thresholds.

use super::result::CaseFailure;
use crate::robust::requirement::Requirement;
use crate::scenario::{TaskSpec, Thresholds};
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

    /// The metrics a scenario can set a limit on, in the order a verdict checks them.
    pub const JUDGED: [Metric; 9] = [
        Metric::ForceRms,
        Metric::ForcePeak,
        Metric::Overshoot,
        Metric::SteadyState,
        Metric::SettleTime,
        Metric::Penetration,
        Metric::ContactLosses,
        Metric::Saturated,
        Metric::VelocityExceeded,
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
        }
    }

    /// The SI unit (empty for ratios and counts).
    pub fn unit(self) -> &'static str {
        match self {
            Metric::FirstContact | Metric::SettleTime => "s",
            Metric::ForceRms | Metric::ForcePeak | Metric::SteadyState | Metric::FinalForce => "N",
            Metric::Penetration => "m",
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
            Metric::FirstContact | Metric::FinalForce => None,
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
        }
    }
}

/// The time series a case's metrics are computed from.
pub struct Series {
    t: Vec<f64>,
    f: Vec<f64>,
    f_d: Vec<f64>,
    contact: Vec<bool>,
    deflection: f64,
    since: Option<f64>,
    saturated_steps: usize,
    fast_steps: usize,
}

/// One physics step of a case, as the metrics read it.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// Simulated time, s.
    pub t: f64,
    /// The true force along the inward normal, N.
    pub force: f64,
    /// The desired force, N.
    pub desired: f64,
    /// Whether the tool touches the contact body.
    pub in_contact: bool,
    /// The contact body's displacement from rest, m.
    pub deflection: f64,
    /// When force control started, once it has, s.
    pub force_control_since: Option<f64>,
    /// Whether a joint torque was cut to its limit over the step.
    pub saturated: bool,
    /// Whether a joint ended the step over its velocity limit.
    pub too_fast: bool,
}

impl Series {
    /// Room for `n` samples.
    pub fn with_capacity(n: usize) -> Self {
        Self {
            t: Vec::with_capacity(n),
            f: Vec::with_capacity(n),
            f_d: Vec::with_capacity(n),
            contact: Vec::with_capacity(n),
            deflection: 0.0,
            since: None,
            saturated_steps: 0,
            fast_steps: 0,
        }
    }

    /// Adds one physics step's sample.
    pub fn push(&mut self, s: Sample) {
        self.t.push(s.t);
        self.f.push(s.force);
        self.f_d.push(s.desired);
        self.contact.push(s.in_contact);
        self.deflection = self.deflection.max(s.deflection);
        if self.since.is_none() {
            self.since = s.force_control_since;
        }
        self.saturated_steps += usize::from(s.saturated);
        self.fast_steps += usize::from(s.too_fast);
    }

    /// The metrics for `task`'s evaluation window and force profile.
    pub fn metrics(&self, task: &TaskSpec) -> Metrics {
        let nan = f64::NAN;
        let steps = self.t.len().max(1) as f64;
        let (saturated, velocity_exceeded) = (
            self.saturated_steps as f64 / steps,
            self.fast_steps as f64 / steps,
        );
        let Some(tc) = self.since else {
            return Metrics {
                first_contact: nan,
                force_rms: nan,
                force_peak: nan,
                overshoot: nan,
                steady_state: nan,
                settle_time: f64::INFINITY,
                contact_losses: 0,
                penetration: self.deflection,
                final_force: self.f.last().copied().unwrap_or(0.0),
                saturated,
                velocity_exceeded,
            };
        };
        let window: Vec<usize> = (0..self.t.len())
            .filter(|&i| self.t[i] >= tc + task.evaluate_from.0)
            .collect();
        let err = |i: usize| self.f_d[i] - self.f[i];
        let n = window.len().max(1) as f64;
        let force_rms = (window.iter().map(|&i| err(i).powi(2)).sum::<f64>() / n).sqrt();
        let force_peak = window.iter().map(|&i| err(i).abs()).fold(0.0, f64::max);
        let change = tc + task.force.last_change();
        let step = task.force.last_step_size();
        let after: Vec<usize> = (0..self.t.len()).filter(|&i| self.t[i] >= change).collect();
        let overshoot = after
            .iter()
            .map(|&i| (self.f[i] - self.f_d[i]) / step.max(1e-12))
            .fold(0.0, f64::max);
        let end = self.t.last().copied().unwrap_or(0.0);
        let tail: Vec<usize> = (0..self.t.len())
            .filter(|&i| self.t[i] >= tc.max(end - 0.1 * task.duration.0))
            .collect();
        let steady_state =
            (tail.iter().map(|&i| err(i)).sum::<f64>() / tail.len().max(1) as f64).abs();
        let band = task.settle_band.0 * step.max(1e-12);
        let settle_time = match after.iter().rev().find(|&&i| err(i).abs() > band) {
            None => 0.0,
            Some(&i) if i + 1 >= self.t.len() => f64::INFINITY,
            Some(&i) => self.t[i + 1] - change,
        };
        let first = self.t.iter().position(|&t| t >= tc).unwrap_or(0);
        let contact_losses = self.contact[first..]
            .windows(2)
            .filter(|w| w[0] && !w[1])
            .count();
        Metrics {
            first_contact: tc,
            force_rms,
            force_peak,
            overshoot,
            steady_state,
            settle_time,
            contact_losses,
            penetration: self.deflection,
            final_force: self.f.last().copied().unwrap_or(0.0),
            saturated,
            velocity_exceeded,
        }
    }
}

/// What a case is judged against: the scenario's explicit limits and the requirement a
/// performance weight states, with the evaluation window the requirement's error RMS is
/// taken over.
#[derive(Clone, Debug, Default)]
pub struct Limits {
    /// The scenario's thresholds as written.
    pub thresholds: Thresholds,
    /// The requirement, when the scenario states one.
    pub requirement: Option<Requirement>,
    /// Start of the evaluation window after the last force change, s.
    window_start: f64,
    /// End of the run after the last force change, less the time of first contact, s.
    run_end: f64,
}

impl Limits {
    /// The limits of `thresholds` and `requirement` for `task`'s window and profile.
    pub fn new(thresholds: Thresholds, requirement: Option<Requirement>, task: &TaskSpec) -> Self {
        let change = task.force.last_change();
        Self {
            thresholds,
            requirement,
            window_start: task.evaluate_from.0 - change,
            run_end: task.duration.0 - change,
        }
    }

    /// The limit on `metric` for a case that made contact at `first_contact`: the
    /// requirement's error RMS depends on the window the case has.
    pub fn limit(&self, metric: Metric, first_contact: f64) -> Option<f64> {
        match (&self.requirement, metric) {
            (Some(r), Metric::SteadyState) => Some(r.steady_state),
            (Some(r), Metric::SettleTime) => Some(r.settle_time),
            (Some(r), Metric::ForceRms) => {
                Some(r.force_rms(self.window_start, self.run_end - first_contact))
            }
            _ => metric.limit(&self.thresholds),
        }
    }
}

/// Why a case fails its limits, in [`Metric::JUDGED`] order (empty: it passes); a case
/// without contact fails for that alone, and one with a steady-state limit fails when it
/// never settled.
pub fn verdict(m: &Metrics, limits: &Limits) -> Vec<CaseFailure> {
    if m.first_contact.is_nan() {
        return vec![CaseFailure::NoContact];
    }
    let limit = |metric| limits.limit(metric, m.first_contact);
    let mut failures: Vec<CaseFailure> = Metric::JUDGED
        .iter()
        .filter_map(|&metric| {
            let limit = limit(metric)?;
            let value = m.get(metric);
            (value.is_nan() || value > limit).then_some(CaseFailure::Threshold {
                metric,
                value,
                limit,
            })
        })
        .collect();
    let settle_judged = limit(Metric::SettleTime).is_some();
    if limit(Metric::SteadyState).is_some() && !settle_judged && m.settle_time.is_infinite() {
        failures.push(CaseFailure::NeverSettled);
    }
    failures
}

/// Four significant digits.
pub fn short(v: f64) -> String {
    if v.is_infinite() {
        return "inf".into();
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{ForceProfile, NonNegative, Positive, TaskSpec};

    fn task(force: ForceProfile, evaluate_from: f64) -> TaskSpec {
        TaskSpec {
            duration: Positive(10.0),
            dt: Some(Positive(0.01)),
            integrator: Default::default(),
            force,
            approach: Default::default(),
            contact_threshold: NonNegative(0.1),
            evaluate_from: NonNegative(evaluate_from),
            settle_band: Positive(0.02),
        }
    }

    /// A first-order response `f = 10 (1 - exp(-t/tau))` from contact at t = 1 s.
    fn first_order(tau: f64) -> Series {
        let mut s = Series::with_capacity(1000);
        for i in 1..=1000 {
            let t = i as f64 * 0.01;
            let since = (t >= 1.0).then_some(1.0);
            let f = if t >= 1.0 {
                10.0 * (1.0 - (-(t - 1.0) / tau).exp())
            } else {
                0.0
            };
            let f_d = if t >= 1.0 { 10.0 } else { 0.0 };
            s.push(Sample {
                t,
                force: f,
                desired: f_d,
                in_contact: t >= 1.0,
                deflection: f * 1e-5,
                force_control_since: since,
                saturated: false,
                too_fast: false,
            });
        }
        s
    }

    #[test]
    fn first_order_step_metrics_match_closed_forms() {
        let tau = 0.5;
        let m = first_order(tau).metrics(&task(
            ForceProfile::Step {
                value: 10.0,
                at: 0.0,
                from: 0.0,
            },
            0.0,
        ));
        assert_eq!(m.first_contact, 1.0);
        // RMS of 10 exp(-t/tau) over 9 s: 10 sqrt(tau/2 (1 - exp(-18/tau)) / 9)
        let rms = 10.0 * (tau / 2.0 / 9.0).sqrt();
        assert!(
            (m.force_rms - rms).abs() < 0.02 * rms,
            "{} vs {rms}",
            m.force_rms
        );
        assert!((m.force_peak - 10.0).abs() < 1e-12);
        assert_eq!(m.overshoot, 0.0);
        // leaves the 2% band at t = tau ln 50
        assert!(
            (m.settle_time - tau * 50f64.ln()).abs() < 0.011,
            "{}",
            m.settle_time
        );
        assert!(m.steady_state < 1e-6);
        assert_eq!(m.contact_losses, 0);
        assert!((m.penetration - 1e-4).abs() < 1e-9);
    }

    #[test]
    fn window_losses_and_no_contact() {
        let mut s = first_order(0.5);
        // drop contact twice
        s.contact[500] = false;
        s.contact[700] = false;
        let m = s.metrics(&task(
            ForceProfile::Step {
                value: 10.0,
                at: 0.0,
                from: 0.0,
            },
            5.0,
        ));
        assert_eq!(m.contact_losses, 2);
        assert!(m.force_rms < 1e-3, "the window starts 5 s after contact");
        let mut none = Series::with_capacity(3);
        none.push(Sample {
            t: 0.1,
            force: 0.0,
            desired: 0.0,
            in_contact: false,
            deflection: 0.0,
            force_control_since: None,
            saturated: false,
            too_fast: false,
        });
        let m = none.metrics(&task(
            ForceProfile::Step {
                value: 10.0,
                at: 0.0,
                from: 0.0,
            },
            0.0,
        ));
        assert!(m.first_contact.is_nan());
        assert_eq!(
            verdict(&m, &Limits::default()),
            vec![CaseFailure::NoContact]
        );
    }

    #[test]
    fn verdict_names_each_exceeded_limit() {
        let m = first_order(0.5).metrics(&task(
            ForceProfile::Step {
                value: 10.0,
                at: 0.0,
                from: 0.0,
            },
            0.0,
        ));
        let th = Thresholds {
            force_rms: Some(0.5),
            settle_time: Some(10.0),
            ..Thresholds::default()
        };
        let r = verdict(
            &m,
            &Limits::new(
                th,
                None,
                &task(
                    ForceProfile::Step {
                        value: 10.0,
                        at: 0.0,
                        from: 0.0,
                    },
                    0.0,
                ),
            ),
        );
        assert_eq!(r.len(), 1);
        let text = r[0].to_string();
        assert!(
            text.starts_with("force_rms 1.6") && text.ends_with("N > 0.5 N"),
            "{r:?}"
        );
    }

    #[test]
    fn force_profiles() {
        let ramp = ForceProfile::Ramp {
            from: 2.0,
            to: 12.0,
            at: 1.0,
            duration: Positive(2.0),
        };
        assert_eq!((ramp.at(0.5), ramp.at(2.0), ramp.at(5.0)), (2.0, 7.0, 12.0));
        assert_eq!(ramp.last_change(), 3.0);
        let pw = ForceProfile::Piecewise(vec![(0.0, 0.0), (1.0, 10.0), (2.0, 5.0)]);
        assert_eq!((pw.at(0.5), pw.at(1.5), pw.at(9.0)), (5.0, 7.5, 5.0));
        assert_eq!(pw.last_step_size(), 5.0);
    }
}
