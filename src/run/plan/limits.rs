//! The limits a case is judged against: the scenario's thresholds, or the requirement a
//! performance weight states, over the case's evaluation window.

use super::field::at;
use super::metrics::Metric;
use crate::lti::{parse_tf, Tf};
use crate::robust::requirement::Requirement;
use crate::scenario::{Loaded, RequirementSpec, ScenarioError, TaskSpec, Thresholds};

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
    /// Whether the task moves along a path, where the requirement's steady state bounds
    /// the force error while moving too.
    moving: bool,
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
            moving: task.motion.is_some(),
        }
    }

    /// The limit on `metric` for a case that made contact at `first_contact`: the
    /// requirement's error RMS depends on the window the case has.
    pub fn limit(&self, metric: Metric, first_contact: f64) -> Option<f64> {
        match (&self.requirement, metric) {
            (Some(r), Metric::SteadyState) => Some(r.steady_state),
            (Some(r), Metric::MovingForceError) if self.moving => Some(r.steady_state),
            (Some(r), Metric::SettleTime) => Some(r.settle_time),
            (Some(r), Metric::ForceRms) => {
                Some(r.force_rms(self.window_start, self.run_end - first_contact))
            }
            _ => metric.limit(&self.thresholds),
        }
    }

    /// The limit on the settling time, when the case is judged by one.
    pub fn settle_limit(&self) -> Option<f64> {
        self.limit(Metric::SettleTime, f64::NAN)
    }
}

const REQUIREMENT: &str = "thresholds.requirement";

/// The requirement the scenario states, if it does: from the design's `W1` or from a
/// weight of its own, for the force profile's last step.
pub(super) fn requirement(
    loaded: &Loaded,
    weights: Option<&(Tf, Tf)>,
) -> Result<Option<Requirement>, ScenarioError> {
    let s = &loaded.scenario;
    let w1 = match &s.thresholds.requirement {
        None => return Ok(None),
        Some(RequirementSpec::FromDesign) => match weights {
            Some((w1, _)) => w1.clone(),
            None => {
                return Err(at(
                    loaded,
                    REQUIREMENT,
                    "FromDesign needs a synthesised compensator (its W1); name the weight with W1(\"...\")".into(),
                ))
            }
        },
        Some(RequirementSpec::W1(text)) => parse_tf(text).map_err(|e| {
            at(loaded, REQUIREMENT, format!("{}: {}", e.quoted(), e.at_column()))
        })?,
    };
    let th = &s.thresholds;
    let moving = th.moving_force_error.filter(|_| s.task.motion.is_some());
    for (name, given) in [
        ("steady_state", th.steady_state),
        ("settle_time", th.settle_time),
        ("force_rms", th.force_rms),
        ("moving_force_error", moving),
    ] {
        if given.is_some() {
            return Err(at(
                loaded,
                &format!("thresholds.{name}"),
                "set by thresholds.requirement: give one or the other".into(),
            ));
        }
    }
    if s.task.evaluate_from.0 < s.task.force.last_change() {
        return Err(at(
            loaded,
            "task.evaluate_from",
            format!(
                "the requirement judges the response to the last force change, at {} s after contact: the window must not start before it",
                s.task.force.last_change()
            ),
        ));
    }
    let band = s.task.settle_band.0;
    let r = Requirement::from_weight(&w1, s.task.force.last_step_size(), band)
        .map_err(|e| at(loaded, REQUIREMENT, e.to_string()))?;
    let change = s.task.force.last_change();
    if s.task.duration.0 <= change + r.settle_time {
        return Err(at(
            loaded,
            "task.duration",
            format!(
                "the requirement lets the force settle until {} s after the last change, which comes {change} s after contact: a run of {} s ends before a case could settle",
                super::metrics::short(r.settle_time),
                s.task.duration.0
            ),
        ));
    }
    Ok(Some(r))
}
