//! `summary.json`: what identifies the run, the distribution of every metric, the worst
//! cases and the robustness section (documented in `docs/scenario.md`).

use crate::run::judge::CaseResult;
use crate::run::judge::Robustness;
use crate::run::judge::StepCheck;
use crate::run::judge::Tally;
use crate::run::plan::Metric;
use crate::run::plan::Plan;
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;

/// What identifies a run, for `summary.json`.
#[derive(Clone, Debug)]
pub struct RunInfo {
    /// The command line as typed.
    pub command_line: Vec<String>,
    /// Threads used.
    pub threads: usize,
    /// Whether the run was stopped (Ctrl-C) before every case ran.
    pub interrupted: bool,
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[k]
}

/// Minimum, median, 95th percentile and maximum of a metric over the cases where it
/// applies (NaN when it applies nowhere).
pub fn distribution(tally: &Tally, metric: Metric) -> [f64; 4] {
    let mut v: Vec<f64> = tally
        .cases()
        .iter()
        .map(|c| c.metrics.get(metric))
        .filter(|x| !x.is_nan())
        .collect();
    v.sort_by(f64::total_cmp);
    [
        v.first().copied().unwrap_or(f64::NAN),
        percentile(&v, 0.5),
        percentile(&v, 0.95),
        v.last().copied().unwrap_or(f64::NAN),
    ]
}

/// A worst case, as `summary.json` lists it.
#[derive(Serialize)]
struct WorstCase {
    case: usize,
    force_rms: f64,
    margin: f64,
    params: BTreeMap<&'static str, f64>,
    passed: bool,
    reasons: Vec<String>,
}

impl WorstCase {
    fn of(r: &CaseResult) -> Self {
        Self {
            case: r.index,
            force_rms: r.metrics.force_rms,
            margin: r.margin,
            params: r.params.iter().map(|(n, v)| (n.name(), v)).collect(),
            passed: r.passed(),
            reasons: r.failures.iter().map(ToString::to_string).collect(),
        }
    }
}

/// A metric's distribution over the cases where it applies.
#[derive(Serialize)]
struct Distribution {
    max: f64,
    median: f64,
    min: f64,
    p95: f64,
}

/// The synthesis, in short.
#[derive(Serialize)]
struct DesignSummary {
    gamma: f64,
    lambda_opt: f64,
    psi: f64,
    stable: bool,
    w2_t_ff: f64,
}

/// `summary.json` but its `failed_cases`, which [`Summary`] writes from the tally (the
/// keys in the document's order, alphabetical; a number that is not finite is `null`).
#[derive(Serialize)]
struct Document<'a> {
    cases: usize,
    command_line: &'a [String],
    compensator: Option<&'a crate::lti::Tf>,
    content_hash: String,
    controller: String,
    cover: Option<&'a crate::robust::cover::Cover>,
    design: Option<DesignSummary>,
    failed: usize,
    file: String,
    inputs: &'a [crate::scenario::Input],
    interrupted: bool,
    least_margin: Option<crate::run::judge::LeastMargin>,
    metrics: BTreeMap<&'static str, Distribution>,
    nominal_environment: crate::robust::Environment,
    passed: usize,
    rapier_version: &'static str,
    requirement: Option<crate::robust::requirement::Requirement>,
    robustness: Option<&'a Robustness>,
    scenario: &'a str,
    seed: u64,
    step_check: &'a StepCheck,
    testbench_version: &'static str,
    thresholds: &'a crate::scenario::Thresholds,
    threads: usize,
    worst: Vec<WorstCase>,
}

impl<'a> Document<'a> {
    fn new(
        plan: &'a Plan,
        tally: &Tally,
        info: &'a RunInfo,
        robustness: Option<&'a Robustness>,
        check: &'a StepCheck,
    ) -> Self {
        let s = &plan.loaded.scenario;
        let failed = tally.failed().count();
        Self {
            cases: tally.len(),
            command_line: &info.command_line,
            compensator: plan.control().map(|c| &c.compensator),
            content_hash: plan.loaded.content_hash(),
            inputs: &plan.loaded.inputs,
            controller: plan.controller.describe(),
            cover: plan.cover(),
            design: plan.design().map(|d| DesignSummary {
                gamma: d.analysis.conditions.gamma.value,
                lambda_opt: d.lambda_opt,
                psi: d.analysis.conditions.psi.value,
                stable: d.analysis.stable,
                w2_t_ff: d.analysis.conditions.w2_t_ff.value,
            }),
            failed,
            file: plan.loaded.path.display().to_string(),
            interrupted: info.interrupted,
            least_margin: tally.least_margin(),
            metrics: plan
                .metrics()
                .into_iter()
                .map(|m| {
                    let [min, median, p95, max] = distribution(tally, m);
                    (
                        m.name(),
                        Distribution {
                            max,
                            median,
                            min,
                            p95,
                        },
                    )
                })
                .collect(),
            nominal_environment: plan.nominal,
            passed: tally.len() - failed,
            rapier_version: env!("TESTBENCH_RAPIER_VERSION"),
            requirement: plan.limits.requirement,
            robustness,
            scenario: &s.name,
            seed: s.monte_carlo.seed,
            step_check: check,
            testbench_version: env!("CARGO_PKG_VERSION"),
            thresholds: &s.thresholds,
            threads: info.threads,
            worst: tally.worst().iter().map(WorstCase::of).collect(),
        }
    }
}

/// `summary.json`: the [`Document`] with `failed_cases` in its place among the sorted
/// keys, written from the tally as it goes (a million failed cases would take 32 bytes
/// each as JSON values). Every nested object's keys are sorted too, as a JSON value's
/// map sorts them.
pub struct Summary<'a> {
    doc: serde_json::Map<String, Value>,
    tally: &'a Tally,
}

impl<'a> Summary<'a> {
    /// The summary of a run.
    pub fn new(
        plan: &Plan,
        tally: &'a Tally,
        info: &RunInfo,
        robustness: Option<&Robustness>,
        check: &StepCheck,
    ) -> Self {
        let doc = match serde_json::to_value(Document::new(plan, tally, info, robustness, check)) {
            Ok(Value::Object(doc)) => doc,
            _ => unreachable!("the summary is an object of serialisable values"),
        };
        Self { doc, tally }
    }
}

/// The failed cases' indices, as a JSON array.
struct FailedCases<'a>(&'a Tally);

impl serde::Serialize for FailedCases<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.failed())
    }
}

impl serde::Serialize for Summary<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        const KEY: &str = "failed_cases";
        let mut map = s.serialize_map(Some(self.doc.len() + 1))?;
        let mut failed = Some(FailedCases(self.tally));
        for (k, v) in &self.doc {
            if k.as_str() > KEY {
                if let Some(f) = failed.take() {
                    map.serialize_entry(KEY, &f)?;
                }
            }
            map.serialize_entry(k, v)?;
        }
        if let Some(f) = failed {
            map.serialize_entry(KEY, &f)?;
        }
        map.end()
    }
}
