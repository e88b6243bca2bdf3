//! `cases.csv`: one row per case, its parameters, metrics, the theory's verdicts, and
//! its verdict with the reasons.

use crate::run::metrics::Metric;
use crate::run::params::CaseParams;
use crate::run::result::CaseResult;

/// The theory's columns.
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

fn row(r: &CaseResult) -> Vec<String> {
    let opt = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
    let flag = |v: Option<bool>| v.map_or(String::new(), |b| b.to_string());
    let t = &r.theory;
    let mut row: Vec<String> = vec![r.index.to_string()];
    row.extend(r.params.values().iter().map(f64::to_string));
    row.extend(Metric::ALL.iter().map(|&m| r.metrics.get(m).to_string()));
    row.extend([
        flag(t.inside_set),
        opt(t.set_ratio),
        t.continuous.stable.to_string(),
        t.sampled.stable.to_string(),
        t.sampled.least_damping.to_string(),
        opt(t.predicted.map(|m| m.force_rms)),
        opt(t.predicted.map(|m| m.settle_time)),
        flag(t.predicted_pass),
        r.passed().to_string(),
        r.reasons(),
    ]);
    row
}

/// Writes the table.
pub fn write_cases(out: &mut dyn std::io::Write, results: &[CaseResult]) -> std::io::Result<()> {
    let mut w = ::csv::Writer::from_writer(out);
    let mut header: Vec<&str> = vec!["case"];
    header.extend(CaseParams::NAMES);
    header.extend(Metric::ALL.map(Metric::name));
    header.extend(THEORY);
    header.extend(["pass", "reasons"]);
    w.write_record(&header)?;
    for r in results {
        w.write_record(row(r))?;
    }
    w.flush()
}
