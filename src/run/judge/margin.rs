//! How far a case is from failing: one dimensionless number whose sign is the verdict's
//! ([`failures`](super::failures)), continuous in the environment where the metrics are.

use super::failure::CaseFailure;
use crate::run::plan::{Limits, Metric, Metrics};

/// The case's margin: the least, over its judged metrics, of `(limit - value) / limit`,
/// with the settling requirement counted as a signal's robustness (`settling`, the least
/// of `(band - |e(t)|) / band` over the samples a settling-time limit judges, from
/// [`Series::settling_margin`](crate::run::exec::Series::settling_margin)).
///
/// Non-negative exactly when the case passes: zero on the boundary (a value at its limit
/// passes), negative when it fails. A limit of 0 (no saturation, no contact loss) is a
/// constraint that holds or not: it counts only when broken, by `-value`. A case that
/// ended early (diverged, timed out, a controller fault, a panic, invalid physics) or
/// never touched the surface ranks below every finite margin: `-inf`. A case judged by no
/// limit has an infinite margin.
pub fn margin(ended: Option<&CaseFailure>, m: &Metrics, settling: f64, limits: &Limits) -> f64 {
    if ended.is_some() || m.first_contact.is_nan() {
        return f64::NEG_INFINITY;
    }
    let limit = |metric| limits.limit(metric, m.first_contact);
    let settle_judged = limit(Metric::SettleTime).is_some();
    let mut least = Metric::JUDGED
        .iter()
        .filter(|&&metric| metric != Metric::SettleTime)
        .filter_map(|&metric| Some(term(m.get(metric), limit(metric)?)))
        .fold(f64::INFINITY, f64::min);
    // the settling time's own term, or the never-settled rule's (a steady-state limit
    // without a settling-time limit): both read the band robustness
    if settle_judged || limit(Metric::SteadyState).is_some() {
        least = least.min(if settling.is_nan() {
            f64::NEG_INFINITY
        } else {
            settling
        });
    }
    least
}

/// One metric's term: `(limit - value) / limit`; for a limit of 0, nothing while the
/// value is 0 and `-value` once it is not; `-inf` for a value that could not be computed.
fn term(value: f64, limit: f64) -> f64 {
    if value.is_nan() {
        f64::NEG_INFINITY
    } else if limit > 0.0 {
        (limit - value) / limit
    } else if value <= limit {
        f64::INFINITY
    } else {
        limit - value
    }
}

#[cfg(test)]
mod tests {
    use super::super::verdict::verdict;
    use super::*;
    use crate::scenario::{ForceProfile, TaskSpec, Thresholds};

    fn metrics(force_rms: f64, settle_time: f64, saturated: f64) -> Metrics {
        Metrics {
            first_contact: 1.0,
            force_rms,
            force_peak: 10.0,
            overshoot: 0.0,
            steady_state: 0.01,
            settle_time,
            contact_losses: 0,
            penetration: 1e-4,
            final_force: 10.0,
            saturated,
            velocity_exceeded: 0.0,
            motion: None,
        }
    }

    fn limits(th: Thresholds) -> Limits {
        let step = ForceProfile::Step {
            value: 10.0,
            at: 0.0,
            from: 0.0,
        };
        Limits::new(th, None, &TaskSpec::for_tests(step, 0.0))
    }

    #[test]
    fn the_least_relative_distance_to_a_limit() {
        let l = limits(Thresholds {
            force_rms: Some(0.5),
            force_peak: Some(20.0),
            ..Thresholds::default()
        });
        // force_rms 0.4 of 0.5: 0.2; force_peak 10 of 20: 0.5
        let m = margin(None, &metrics(0.4, 1.0, 0.0), f64::INFINITY, &l);
        assert!((m - 0.2).abs() < 1e-15, "{m}");
        let m = margin(None, &metrics(0.6, 1.0, 0.0), f64::INFINITY, &l);
        assert!((m + 0.2).abs() < 1e-15, "{m}");
        assert_eq!(margin(None, &metrics(0.5, 1.0, 0.0), 1.0, &l), 0.0);
        assert!(
            verdict(&metrics(0.5, 1.0, 0.0), &l).is_empty(),
            "at the limit passes"
        );
    }

    #[test]
    fn settling_counts_by_its_band_robustness_not_its_time() {
        let l = limits(Thresholds {
            settle_time: Some(2.0),
            ..Thresholds::default()
        });
        assert_eq!(margin(None, &metrics(0.1, 1.0, 0.0), 0.25, &l), 0.25);
        assert_eq!(margin(None, &metrics(0.1, 3.0, 0.0), -0.5, &l), -0.5);
        // a steady-state limit alone judges the last sample's band robustness
        let l = limits(Thresholds {
            steady_state: Some(1.0),
            ..Thresholds::default()
        });
        assert_eq!(margin(None, &metrics(0.1, 3.0, 0.0), -0.5, &l), -0.5);
    }

    #[test]
    fn a_zero_limit_counts_only_when_broken() {
        let l = limits(Thresholds {
            force_rms: Some(1.0),
            saturated: Some(0.0),
            ..Thresholds::default()
        });
        assert_eq!(margin(None, &metrics(0.5, 1.0, 0.0), 0.0, &l), 0.5);
        assert_eq!(margin(None, &metrics(0.5, 1.0, 0.01), 0.0, &l), -0.01);
        assert!(!verdict(&metrics(0.5, 1.0, 0.01), &l).is_empty());
    }

    #[test]
    fn early_endings_and_no_contact_rank_below_every_finite_margin() {
        let l = limits(Thresholds {
            force_rms: Some(1.0),
            ..Thresholds::default()
        });
        let diverged = CaseFailure::Diverged {
            t: 1.0,
            what: super::super::Divergence::NonFinite,
            joint: None,
        };
        let m = metrics(0.1, 1.0, 0.0);
        assert_eq!(margin(Some(&diverged), &m, 1.0, &l), f64::NEG_INFINITY);
        assert_eq!(
            margin(None, &Metrics::none(), f64::NAN, &l),
            f64::NEG_INFINITY
        );
        assert_eq!(
            margin(None, &m, 1.0, &limits(Thresholds::default())),
            f64::INFINITY,
            "no limit, no margin to speak of"
        );
    }
}
