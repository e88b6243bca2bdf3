//! `summary.json`: what identifies the run, the distribution of every metric, the worst
//! cases and the robustness section (documented in `docs/scenario.md`).

use crate::run::judge::CaseResult;
use crate::run::judge::Robustness;
use crate::run::judge::StepCheck;
use crate::run::judge::Tally;
use crate::run::plan::Metric;
use crate::run::plan::Plan;
use serde_json::{json, Value};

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

/// FNV-1a, 64 bits: a stable content hash of the scenario text.
pub fn content_hash(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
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

fn json_number(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

fn worst_json(worst: &[CaseResult]) -> Vec<Value> {
    worst
        .iter()
        .map(|r| {
            let params: serde_json::Map<String, Value> = (r.params.iter())
                .map(|(n, v)| (n.name().to_string(), json!(v)))
                .collect();
            let reasons: Vec<String> = r.failures.iter().map(ToString::to_string).collect();
            json!({"case": r.index, "params": params, "force_rms": json_number(r.metrics.force_rms), "passed": r.passed(), "reasons": reasons})
        })
        .collect()
}

/// The whole document but its `failed_cases`, which [`Summary`] writes from the tally.
fn summary_json(
    plan: &Plan,
    tally: &Tally,
    info: &RunInfo,
    robustness: Option<&Robustness>,
    check: &StepCheck,
) -> Value {
    let s = &plan.loaded.scenario;
    let failed = tally.failed().count();
    let metrics: serde_json::Map<String, Value> = Metric::ALL
        .iter()
        .map(|&m| {
            let [a, b, c, d] = distribution(tally, m).map(json_number);
            (
                m.name().to_string(),
                json!({"min": a, "median": b, "p95": c, "max": d}),
            )
        })
        .collect();
    json!({
        "scenario": s.name,
        "file": plan.loaded.path.display().to_string(),
        "content_hash": content_hash(&plan.loaded.text),
        "testbench_version": env!("CARGO_PKG_VERSION"),
        "rapier_version": env!("TESTBENCH_RAPIER_VERSION"),
        "interrupted": info.interrupted,
        "command_line": info.command_line,
        "threads": info.threads,
        "seed": s.monte_carlo.seed,
        "cases": tally.len(),
        "passed": tally.len() - failed,
        "failed": failed,
        "compensator": plan.control().map(|c| &c.compensator),
        "controller": plan.controller.describe(),
        "design": plan.design().map(|d| json!({
            "lambda_opt": d.lambda_opt,
            "stable": d.analysis.stable,
            "psi": d.analysis.conditions.psi.value,
            "gamma": d.analysis.conditions.gamma.value,
            "w2_t_ff": d.analysis.conditions.w2_t_ff.value,
        })),
        "cover": plan.cover(),
        "nominal_environment": plan.nominal,
        "thresholds": s.thresholds,
        "requirement": plan.limits.requirement,
        "metrics": metrics,
        "worst": worst_json(tally.worst()),
        "robustness": robustness,
        "step_check": check,
    })
}

/// `summary.json`: the document of [`summary_json`] with `failed_cases` in its place
/// among the sorted keys, written from the tally as it goes (a million failed cases would
/// take 32 bytes each as JSON values).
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
        let doc = match summary_json(plan, tally, info, robustness, check) {
            Value::Object(doc) => doc,
            _ => unreachable!("the summary is an object"),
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
