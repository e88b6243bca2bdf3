//! The one verdict on a case: how its simulation ended, then each judged metric against
//! its limit.

use super::failure::CaseFailure;
use crate::run::plan::{Limits, Metric, Metrics};

/// Why a case failed: how its simulation ended early, if it did, then why it fails its
/// limits ([`verdict`]). Empty when it passed. The case's result, its row and the end
/// message its controller gets all read this.
pub fn failures(ended: Option<&CaseFailure>, m: &Metrics, limits: &Limits) -> Vec<CaseFailure> {
    let mut failures = verdict(m, limits);
    if let Some(ended) = ended {
        failures.insert(0, ended.clone());
    }
    failures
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{ForceProfile, TaskSpec, Thresholds};

    #[test]
    fn a_case_without_contact_fails_for_that_alone() {
        assert_eq!(
            verdict(&Metrics::none(), &Limits::default()),
            vec![CaseFailure::NoContact]
        );
    }

    #[test]
    fn how_a_case_ended_comes_before_its_limits() {
        let ended = CaseFailure::Panicked("boom".into());
        assert_eq!(
            failures(Some(&ended), &Metrics::none(), &Limits::default()),
            vec![ended, CaseFailure::NoContact]
        );
        assert_eq!(
            failures(None, &Metrics::none(), &Limits::default()),
            vec![CaseFailure::NoContact]
        );
    }

    #[test]
    fn verdict_names_each_exceeded_limit() {
        let m = Metrics {
            first_contact: 1.0,
            force_rms: 1.667,
            force_peak: 10.0,
            overshoot: 0.0,
            steady_state: 0.0,
            settle_time: 1.956,
            contact_losses: 0,
            penetration: 1e-4,
            final_force: 10.0,
            saturated: 0.0,
            velocity_exceeded: 0.0,
            motion: None,
        };
        let th = Thresholds {
            force_rms: Some(0.5),
            settle_time: Some(10.0),
            ..Thresholds::default()
        };
        let step = ForceProfile::Step {
            value: 10.0,
            at: 0.0,
            from: 0.0,
        };
        let r = verdict(&m, &Limits::new(th, None, &TaskSpec::for_tests(step, 0.0)));
        assert_eq!(r.len(), 1);
        let text = r[0].to_string();
        assert!(
            text.starts_with("force_rms 1.6") && text.ends_with("N > 0.5 N"),
            "{r:?}"
        );
    }
}
