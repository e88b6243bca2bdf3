//! What a run leaves behind: the summary table on stdout, and in `out/<scenario>/`
//! `summary.json`, `cases.csv`, `junit.xml` and, with `--traces`, `traces/case_NNNN.csv`.
//! Every file is written to a temporary name and renamed.

use super::metrics::short;
use super::prepare::{Prepared, PARAM_NAMES};
use super::robustness::Robustness;
use super::CaseResult;
use crate::io::{write_atomic, write_atomic_with};
use serde_json::{json, Value};
use std::fmt::Write;
use std::path::Path;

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

const METRICS: [&str; 9] = [
    "first_contact",
    "force_rms",
    "force_peak",
    "overshoot",
    "steady_state",
    "settle_time",
    "contact_losses",
    "penetration",
    "final_force",
];

/// The theory's columns of `cases.csv`.
const THEORY: [&str; 8] = [
    "inside_set",
    "set_ratio",
    "predicted_stable",
    "sampled_stable",
    "least_damping",
    "predicted_force_rms",
    "predicted_settle_time",
    "predicted_pass",
];

fn metric_values(r: &CaseResult) -> [f64; 9] {
    let m = &r.metrics;
    [
        m.first_contact,
        m.force_rms,
        m.force_peak,
        m.overshoot,
        m.steady_state,
        m.settle_time,
        m.contact_losses as f64,
        m.penetration,
        m.final_force,
    ]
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

fn distribution(results: &[CaseResult], k: usize) -> (f64, f64, f64, f64) {
    let mut v: Vec<f64> = results
        .iter()
        .map(|r| metric_values(r)[k])
        .filter(|x| !x.is_nan())
        .collect();
    v.sort_by(f64::total_cmp);
    (
        v.first().copied().unwrap_or(f64::NAN),
        percentile(&v, 0.5),
        percentile(&v, 0.95),
        v.last().copied().unwrap_or(f64::NAN),
    )
}

/// Cases ordered from worst to best: failures first, then by force error RMS.
/// The cases failed first, then by force error RMS, largest first (NaN: no contact or
/// no run, first of all), ties by index.
pub fn worst_first(results: &[CaseResult]) -> Vec<&CaseResult> {
    let mut v: Vec<&CaseResult> = results.iter().collect();
    let key = |r: &CaseResult| {
        if r.metrics.force_rms.is_nan() {
            f64::INFINITY
        } else {
            r.metrics.force_rms
        }
    };
    v.sort_by(|a, b| {
        a.passed()
            .cmp(&b.passed())
            .then(key(b).total_cmp(&key(a)))
            .then(a.index.cmp(&b.index))
    });
    v
}

fn json_number(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

/// The summary printed after a run.
pub fn summary_table(p: &Prepared, results: &[CaseResult], robustness: &Robustness) -> String {
    let s = &p.loaded.scenario;
    let failed = results.iter().filter(|r| !r.passed()).count();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{}: {} cases, {} passed, {} failed",
        s.name,
        results.len(),
        results.len() - failed,
        failed
    );
    let _ = writeln!(out, "compensator H = {}", p.compensator);
    let _ = writeln!(
        out,
        "\n  {:<15} {:>11} {:>11} {:>11} {:>11}",
        "metric", "min", "median", "p95", "max"
    );
    for (k, name) in METRICS.iter().enumerate() {
        let (a, b, c, d) = distribution(results, k);
        let _ = writeln!(
            out,
            "  {name:<15} {:>11} {:>11} {:>11} {:>11}",
            short(a),
            short(b),
            short(c),
            short(d)
        );
    }
    let worst = worst_first(results);
    let shown = worst.iter().take(8);
    let _ = writeln!(out, "\nworst cases:");
    let _ = write!(out, "  {:>5}", "case");
    for n in &PARAM_NAMES[..3] {
        let _ = write!(out, " {n:>10}");
    }
    let _ = writeln!(out, " {:>10} {:>10}  verdict", "force_rms", "steady");
    for r in shown {
        let _ = write!(out, "  {:>5}", r.index);
        for v in &r.params[..3] {
            let _ = write!(out, " {:>10}", short(*v));
        }
        let verdict = if r.passed() {
            "pass".to_string()
        } else {
            format!("FAIL: {}", r.reasons.join("; "))
        };
        let _ = writeln!(
            out,
            " {:>10} {:>10}  {verdict}",
            short(r.metrics.force_rms),
            short(r.metrics.steady_state)
        );
    }
    out.push_str(&robustness.text(p, results));
    if failed > 0 {
        let idx: Vec<String> = results
            .iter()
            .filter(|r| !r.passed())
            .map(|r| r.index.to_string())
            .collect();
        let _ = writeln!(out, "\nfailed cases: {}", idx.join(", "));
    }
    out
}

fn write_csv(out: &mut dyn std::io::Write, results: &[CaseResult]) -> std::io::Result<()> {
    let mut w = csv::Writer::from_writer(out);
    let mut header: Vec<&str> = vec!["case"];
    header.extend(PARAM_NAMES);
    header.extend(METRICS);
    header.extend(THEORY);
    header.extend(["pass", "reasons"]);
    w.write_record(&header)?;
    for r in results {
        let mut row: Vec<String> = vec![r.index.to_string()];
        row.extend(r.params.iter().map(|v| v.to_string()));
        row.extend(metric_values(r).iter().map(|v| v.to_string()));
        let t = &r.theory;
        let opt = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
        row.push(t.inside_set.map_or(String::new(), |b| b.to_string()));
        row.push(opt(t.set_ratio));
        row.push(t.continuous.stable.to_string());
        row.push(t.sampled.stable.to_string());
        row.push(t.sampled.least_damping.to_string());
        row.push(opt(t.predicted.map(|m| m.force_rms)));
        row.push(opt(t.predicted.map(|m| m.settle_time)));
        row.push(t.predicted_pass.map_or(String::new(), |b| b.to_string()));
        row.push(r.passed().to_string());
        row.push(r.reasons.join("; "));
        w.write_record(&row)?;
    }
    w.flush()
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn write_junit(
    out: &mut dyn std::io::Write,
    name: &str,
    results: &[CaseResult],
) -> std::io::Result<()> {
    let failed = results.iter().filter(|r| !r.passed()).count();
    writeln!(out, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>")?;
    writeln!(
        out,
        "<testsuites tests=\"{}\" failures=\"{failed}\">",
        results.len()
    )?;
    writeln!(
        out,
        "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{failed}\">",
        xml_escape(name),
        results.len()
    )?;
    for r in results {
        let params: Vec<String> = PARAM_NAMES
            .iter()
            .zip(&r.params)
            .map(|(n, v)| format!("{n}={}", short(*v)))
            .collect();
        write!(
            out,
            "    <testcase classname=\"{}\" name=\"case_{:04} ({})\"",
            xml_escape(name),
            r.index,
            xml_escape(&params.join(", "))
        )?;
        if r.passed() {
            writeln!(out, "/>")?;
        } else {
            let msg = xml_escape(&r.reasons.join("; "));
            writeln!(
                out,
                ">\n      <failure message=\"{msg}\">{msg}</failure>\n    </testcase>"
            )?;
        }
    }
    out.write_all(b"  </testsuite>\n</testsuites>\n")
}

fn summary_json(
    p: &Prepared,
    results: &[CaseResult],
    info: &RunInfo,
    robustness: &Robustness,
) -> Value {
    let s = &p.loaded.scenario;
    let failed: Vec<usize> = results
        .iter()
        .filter(|r| !r.passed())
        .map(|r| r.index)
        .collect();
    let metrics: serde_json::Map<String, Value> = METRICS
        .iter()
        .enumerate()
        .map(|(k, n)| {
            let (a, b, c, d) = distribution(results, k);
            (n.to_string(), json!({"min": json_number(a), "median": json_number(b), "p95": json_number(c), "max": json_number(d)}))
        })
        .collect();
    let worst: Vec<Value> = worst_first(results)
        .iter()
        .take(8)
        .map(|r| {
            let params: serde_json::Map<String, Value> =
                PARAM_NAMES.iter().zip(&r.params).map(|(n, v)| (n.to_string(), json!(v))).collect();
            json!({"case": r.index, "params": params, "force_rms": json_number(r.metrics.force_rms), "passed": r.passed(), "reasons": r.reasons})
        })
        .collect();
    json!({
        "scenario": s.name,
        "file": p.loaded.path.display().to_string(),
        "content_hash": content_hash(&p.loaded.text),
        "testbench_version": env!("CARGO_PKG_VERSION"),
        "rapier_version": env!("TESTBENCH_RAPIER_VERSION"),
        "interrupted": info.interrupted,
        "command_line": info.command_line,
        "threads": info.threads,
        "seed": s.monte_carlo.seed,
        "cases": results.len(),
        "passed": results.len() - failed.len(),
        "failed": failed.len(),
        "failed_cases": failed,
        "compensator": p.compensator,
        "design": p.design.as_ref().map(|d| json!({
            "lambda_opt": d.lambda_opt,
            "stable": d.analysis.stable,
            "psi": d.analysis.conditions.psi.value,
            "gamma": d.analysis.conditions.gamma.value,
            "w2_t_ff": d.analysis.conditions.w2_t_ff.value,
        })),
        "nominal_environment": p.nominal,
        "thresholds": s.thresholds,
        "metrics": metrics,
        "worst": worst,
        "robustness": robustness,
    })
}

/// Writes `summary.json`, `cases.csv` and `junit.xml` into `dir` (created if needed).
pub fn write_results(
    p: &Prepared,
    results: &[CaseResult],
    info: &RunInfo,
    robustness: &Robustness,
    dir: &Path,
) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let summary = serde_json::to_string_pretty(&summary_json(p, results, info, robustness))
        .map_err(|e| e.to_string())?;
    write_atomic_with(&dir.join("cases.csv"), |w| write_csv(w, results))?;
    write_atomic_with(&dir.join("junit.xml"), |w| {
        write_junit(w, &p.loaded.scenario.name, results)
    })?;
    write_atomic(&dir.join("summary.json"), summary.as_bytes())
}

/// Writes one case's trace as `case_NNNN.csv` in `dir`: the rows, then one column per
/// joint angle (`q_<joint name>`, rad or m).
pub fn write_trace(
    dir: &Path,
    index: usize,
    arm: &crate::model::Arm,
    trace: &super::CaseTrace,
) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut text = String::from("t,x,x_d,f_s,f_sensed,f_d,deflection");
    for j in &arm.joints {
        let _ = write!(text, ",q_{}", j.name);
    }
    text.push('\n');
    let dof = arm.dof();
    for (r, q) in trace.rows.iter().zip(trace.joints.chunks_exact(dof.max(1))) {
        let _ = write!(
            text,
            "{},{},{},{},{},{},{}",
            r.t, r.x, r.x_d, r.f_s, r.f_sensed, r.f_d, r.deflection
        );
        for v in q {
            let _ = write!(text, ",{v}");
        }
        text.push('\n');
    }
    write_atomic(&dir.join(format!("case_{index:04}.csv")), text.as_bytes())
}
