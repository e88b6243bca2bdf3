//! The time series of a case as it simulates, and the metrics computed from it over the
//! evaluation window.

use crate::control::Path;
use crate::run::plan::{Metrics, MotionMetrics};
use crate::scenario::TaskSpec;

/// The time series a case's metrics are computed from.
pub struct Series {
    t: Vec<f64>,
    f: Vec<f64>,
    f_d: Vec<f64>,
    contact: Vec<bool>,
    path_error: Vec<f64>,
    friction: Vec<f64>,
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
    /// The tool's distance from the path's point in the tangent plane, m (0 without a
    /// path).
    pub path_error: f64,
    /// The friction force on the tool, N.
    pub friction: f64,
}

impl Series {
    /// Room for `n` samples.
    pub fn with_capacity(n: usize) -> Self {
        Self {
            t: Vec::with_capacity(n),
            f: Vec::with_capacity(n),
            f_d: Vec::with_capacity(n),
            contact: Vec::with_capacity(n),
            path_error: Vec::with_capacity(n),
            friction: Vec::with_capacity(n),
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
        self.path_error.push(s.path_error);
        self.friction.push(s.friction);
        self.deflection = self.deflection.max(s.deflection);
        if self.since.is_none() {
            self.since = s.force_control_since;
        }
        self.saturated_steps += usize::from(s.saturated);
        self.fast_steps += usize::from(s.too_fast);
    }

    /// The metrics for `task`'s evaluation window and force profile, and over the motion
    /// along `path` when the task has one.
    pub fn metrics(&self, task: &TaskSpec, path: Option<&Path>) -> Metrics {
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
                motion: None,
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
            motion: self.motion_metrics(tc, path),
        }
    }

    /// The metrics of the motion along `path` from first contact at `tc`: the path
    /// error and the force error over the motion, the force error and the friction over
    /// the cruise's second half; none without a path, NaN where the run ended first.
    fn motion_metrics(&self, tc: f64, path: Option<&Path>) -> Option<MotionMetrics> {
        let path = path?;
        let within = |from: f64, to: f64| -> Vec<usize> {
            (0..self.t.len())
                .filter(|&i| self.t[i] >= tc + from && self.t[i] <= tc + to)
                .collect()
        };
        let mean = |v: &[usize], x: &dyn Fn(usize) -> f64| {
            v.iter().map(|&i| x(i)).sum::<f64>() / v.len() as f64
        };
        let err = |i: usize| self.f_d[i] - self.f[i];
        if self.t.last().is_none_or(|&t| t < tc + path.end()) {
            return Some(MotionMetrics::NOT_MEASURED);
        }
        let moving = within(path.start, path.end());
        let (cruise_from, cruise_to) = path.cruise();
        let cruise = within((cruise_from + cruise_to) / 2.0, cruise_to);
        Some(MotionMetrics {
            path_rms: mean(&moving, &|i| self.path_error[i].powi(2)).sqrt(),
            path_peak: (moving.iter().map(|&i| self.path_error[i])).fold(f64::NAN, f64::max),
            moving_force_error: mean(&cruise, &err).abs(),
            moving_force_rms: mean(&moving, &|i| err(i).powi(2)).sqrt(),
            friction: mean(&cruise, &|i| self.friction[i]),
        })
    }
}

impl Series {
    /// How well the force error keeps to the settling band where a limit judges it, as a
    /// signal's robustness: the least of `(band - |f_d - f_s|) / band` over the samples a
    /// settling-time limit of `settle_limit` s judges, those after the last force change
    /// whose leaving the band would make the settling time exceed it; without that limit,
    /// the last sample alone (a case that ends outside the band never settled). Negative
    /// exactly when [`Series::metrics`]' settling time exceeds `settle_limit` (or is
    /// infinite); NaN without contact, infinite when no sample is judged.
    pub fn settling_margin(&self, task: &TaskSpec, settle_limit: Option<f64>) -> f64 {
        let Some(tc) = self.since else {
            return f64::NAN;
        };
        let change = tc + task.force.last_change();
        let band = task.settle_band.0 * task.force.last_step_size().max(1e-12);
        let n = self.t.len();
        let judged = |i: usize| match settle_limit {
            Some(limit) => i + 1 == n || self.t[i + 1] - change > limit,
            None => i + 1 == n,
        };
        (0..n)
            .filter(|&i| self.t[i] >= change && judged(i))
            .map(|i| (band - (self.f_d[i] - self.f[i]).abs()) / band)
            .fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{ForceProfile, Positive, TaskSpec};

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
                path_error: 0.0,
                friction: 0.0,
            });
        }
        s
    }

    #[test]
    fn first_order_step_metrics_match_closed_forms() {
        let tau = 0.5;
        let m = first_order(tau).metrics(
            &TaskSpec::for_tests(
                ForceProfile::Step {
                    value: 10.0,
                    at: 0.0,
                    from: 0.0,
                },
                0.0,
            ),
            None,
        );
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
        let m = s.metrics(
            &TaskSpec::for_tests(
                ForceProfile::Step {
                    value: 10.0,
                    at: 0.0,
                    from: 0.0,
                },
                5.0,
            ),
            None,
        );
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
            path_error: 0.0,
            friction: 0.0,
        });
        let m = none.metrics(
            &TaskSpec::for_tests(
                ForceProfile::Step {
                    value: 10.0,
                    at: 0.0,
                    from: 0.0,
                },
                0.0,
            ),
            None,
        );
        assert!(m.first_contact.is_nan());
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
