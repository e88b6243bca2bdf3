//! What a run keeps of its cases once their rows are written: a [`CaseDigest`] per case
//! (about 110 bytes) for the metric distributions, the figures and the robustness
//! section, and the few worst cases whole for the summary's table. A case's parameters
//! are not kept: they follow from `(seed, index)` ([`Plan::case_params`]).

use super::result::CaseResult;
use crate::run::plan::{Metrics, Parameter, Plan};

/// The worst cases a [`Tally`] keeps whole: the summary's table and `summary.json` list
/// eight, the recording overlays up to six.
pub const WORST_KEPT: usize = 8;

/// The order of the summary's worst cases: the failed cases first, then by force error
/// RMS, largest first (NaN: no contact or no run, first of all), ties by index. A total
/// order.
pub fn worse_first(a: &CaseResult, b: &CaseResult) -> std::cmp::Ordering {
    worse(
        (a.passed(), a.metrics.force_rms, a.index),
        (b.passed(), b.metrics.force_rms, b.index),
    )
}

/// Keeps what `make` gives for case `r` in `kept` (worst first by [`worse_first`], at
/// most `n`; `case` reads each kept item's case) when `r` is among the `n` worst so far.
pub fn keep_worst<T>(
    kept: &mut Vec<T>,
    n: usize,
    r: &CaseResult,
    case: impl Fn(&T) -> &CaseResult,
    make: impl FnOnce() -> T,
) {
    let at = kept.partition_point(|w| worse_first(case(w), r).is_lt());
    if at < n {
        kept.insert(at, make());
        kept.truncate(n);
    }
}

/// [`worse_first`] on `(passed, force_rms, index)`.
fn worse(a: (bool, f64, usize), b: (bool, f64, usize)) -> std::cmp::Ordering {
    let key = |force_rms: f64| {
        if force_rms.is_nan() {
            f64::INFINITY
        } else {
            force_rms
        }
    };
    a.0.cmp(&b.0)
        .then(key(b.1).total_cmp(&key(a.1)))
        .then(a.2.cmp(&b.2))
}

/// What the run's summary needs of one case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CaseDigest {
    /// Case index.
    pub index: usize,
    /// Metrics (NaN where they do not apply).
    pub metrics: Metrics,
    /// Whether the case met every threshold.
    pub passed: bool,
    /// Whether its simulation diverged.
    pub diverged: bool,
    /// Whether its environment is in the `W2` set ([`super::CaseTheory::inside_set`]).
    pub inside_set: Option<bool>,
    /// Whether its sampled-data loop is stable by the linear analysis.
    pub sampled_stable: Option<bool>,
    /// Whether its continuous loop is stable.
    pub continuous_stable: Option<bool>,
    /// The linear prediction's verdict, when the case made contact.
    pub predicted_pass: Option<bool>,
    /// The linear prediction's force error RMS (NaN without a prediction).
    pub predicted_force_rms: f64,
    /// The linear prediction's force error while moving (NaN without a prediction or a
    /// path).
    pub predicted_moving_force_error: f64,
    /// How far the case is from failing ([`super::margin`]).
    pub margin: f64,
}

impl CaseDigest {
    /// The digest of `r`.
    pub fn of(r: &CaseResult) -> Self {
        let t = r.theory.as_ref();
        Self {
            index: r.index,
            metrics: r.metrics,
            passed: r.passed(),
            diverged: r.diverged(),
            inside_set: t.and_then(|t| t.inside_set),
            sampled_stable: t.map(|t| t.sampled.stable),
            continuous_stable: t.map(|t| t.continuous.stable),
            predicted_pass: t.and_then(|t| t.predicted_pass),
            predicted_force_rms: t
                .and_then(|t| t.predicted)
                .map_or(f64::NAN, |m| m.force_rms),
            predicted_moving_force_error: (t.and_then(|t| t.predicted)).map_or(f64::NAN, |m| {
                m.get(crate::run::plan::Metric::MovingForceError)
            }),
            margin: r.margin,
        }
    }

    fn severity(&self) -> (bool, f64, usize) {
        (self.passed, self.metrics.force_rms, self.index)
    }

    /// Whether the linear prediction's verdict differs from the simulation's.
    pub fn disagrees(&self) -> bool {
        self.predicted_pass.is_some_and(|p| p != self.passed)
    }
}

/// A run's cases as its summary needs them, added in index order.
#[derive(Clone, Debug, Default)]
pub struct Tally {
    cases: Vec<CaseDigest>,
    worst: Vec<CaseResult>,
    least_margin: Option<LeastMargin>,
}

/// The case that came closest to failing, or failed by most: the least margin of a run
/// ([`super::margin`]), the first such case on a tie.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct LeastMargin {
    /// The case.
    pub case: usize,
    /// Its margin.
    pub margin: f64,
}

impl Tally {
    /// An empty tally with room for `cases` cases (a million take 120 MB, and growing
    /// into them would hold the old and the new room at once).
    pub fn with_capacity(cases: usize) -> Self {
        Self {
            cases: Vec::with_capacity(cases),
            worst: Vec::new(),
            least_margin: None,
        }
    }

    /// Adds case `r`, the next in index order.
    pub fn add(&mut self, r: &CaseResult) {
        self.cases.push(CaseDigest::of(r));
        keep_worst(&mut self.worst, WORST_KEPT, r, |w| w, || r.clone());
        if self.least_margin.is_none_or(|l| r.margin < l.margin) {
            self.least_margin = Some(LeastMargin {
                case: r.index,
                margin: r.margin,
            });
        }
    }

    /// The least margin of the cases and its case; `None` before the first case.
    pub fn least_margin(&self) -> Option<LeastMargin> {
        self.least_margin
    }

    /// Every case, in index order.
    pub fn cases(&self) -> &[CaseDigest] {
        &self.cases
    }

    /// The [`WORST_KEPT`] worst cases, worst first ([`worse_first`]).
    pub fn worst(&self) -> &[CaseResult] {
        &self.worst
    }

    /// The indices of the `n` worst cases, worst first ([`worse_first`]).
    pub fn worst_indices(&self, n: usize) -> Vec<usize> {
        if n <= self.worst.len() {
            return self.worst.iter().take(n).map(|r| r.index).collect();
        }
        let mut v: Vec<&CaseDigest> = self.cases.iter().collect();
        v.sort_by(|a, b| worse(a.severity(), b.severity()));
        v.into_iter().take(n).map(|c| c.index).collect()
    }

    /// The number of cases.
    pub fn len(&self) -> usize {
        self.cases.len()
    }

    /// Whether no case was added.
    pub fn is_empty(&self) -> bool {
        self.cases.is_empty()
    }

    /// The indices of the failed cases, in order.
    pub fn failed(&self) -> impl Iterator<Item = usize> + '_ {
        self.cases.iter().filter(|c| !c.passed).map(|c| c.index)
    }

    /// Whether every case passed.
    pub fn all_passed(&self) -> bool {
        self.cases.iter().all(|c| c.passed)
    }

    /// One parameter of every case, in index order, drawn again from each case's
    /// `(seed, index)`.
    pub fn param(&self, plan: &Plan, param: Parameter) -> Vec<f64> {
        self.cases
            .iter()
            .map(|c| plan.case_params(c.index).get(param))
            .collect()
    }
}

impl<'a> FromIterator<&'a CaseResult> for Tally {
    fn from_iter<I: IntoIterator<Item = &'a CaseResult>>(iter: I) -> Self {
        let mut t = Self::default();
        iter.into_iter().for_each(|r| t.add(r));
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::{worse_first, CaseFailure, CaseParams, CaseTheory};

    fn result(index: usize, force_rms: f64, passed: bool) -> CaseResult {
        let stab = crate::robust::envelope::LoopStability {
            stable: true,
            least_damping: 0.5,
        };
        CaseResult {
            index,
            params: CaseParams::from_fn(|_| 1.0),
            metrics: Metrics {
                force_rms,
                ..Metrics::none()
            },
            margin: if passed { 0.5 } else { -0.5 },
            failures: if passed {
                vec![]
            } else {
                vec![CaseFailure::NoContact]
            },
            theory: Some(CaseTheory {
                inside_set: None,
                set_ratio: None,
                continuous: stab,
                sampled: stab,
                predicted: None,
                predicted_pass: None,
            }),
        }
    }

    #[test]
    fn keeps_the_worst_cases_as_a_full_sort_orders_them() {
        // a deterministic shuffle of forces, with ties, NaN and failures
        let results: Vec<CaseResult> = (0..200)
            .map(|i| {
                let f = ((i * 37) % 23) as f64;
                result(i, if i % 41 == 5 { f64::NAN } else { f }, i % 17 != 3)
            })
            .collect();
        let tally: Tally = results.iter().collect();
        let mut sorted: Vec<&CaseResult> = results.iter().collect();
        sorted.sort_by(|a, b| worse_first(a, b));
        let kept: Vec<usize> = tally.worst().iter().map(|r| r.index).collect();
        let expected: Vec<usize> = sorted.iter().take(WORST_KEPT).map(|r| r.index).collect();
        assert_eq!(kept, expected);
        let all: Vec<usize> = sorted.iter().map(|r| r.index).collect();
        assert_eq!(tally.worst_indices(3), all[..3]);
        assert_eq!(tally.worst_indices(64), all[..64]);
        assert_eq!(tally.len(), 200);
        assert_eq!(
            tally.failed().collect::<Vec<_>>(),
            (0..200).filter(|i| i % 17 == 3).collect::<Vec<_>>()
        );
        assert!(!tally.all_passed());
        let least = tally.least_margin().unwrap();
        assert_eq!(
            (least.case, least.margin),
            (3, -0.5),
            "the first of the least"
        );
        // the press's eleven metrics, the motion's five, the theory's flags and numbers
        assert_eq!(std::mem::size_of::<CaseDigest>(), 176);
    }
}
