//! What a run leaves behind: the summary table on stdout, and in its output folder
//! `summary.json`, `cases.csv`, `junit.xml`, with `--traces` one `traces/case_NNNN.csv`
//! per case, and with `--shard` the partial result for `testbench merge`. Every file is
//! written to a temporary name and renamed.

mod csv;
mod junit;
mod shard;
mod summary;
mod table;
mod trace;

pub use shard::{merge, write_partial, MergeError, Partial, Shard, ShardParseError, PARTIAL_FILE};
pub use summary::{content_hash, RunInfo};
pub use table::summary_table;
pub use trace::TraceWriter;

use super::plan::Plan;
use super::result::CaseResult;
use super::robustness::Robustness;
use crate::io::{create_dir, write_atomic, write_atomic_with, WriteError};
use std::path::Path;

/// Cases ordered from worst to best ([`worse_first`]).
pub fn worst_first(results: &[CaseResult]) -> Vec<&CaseResult> {
    let mut v: Vec<&CaseResult> = results.iter().collect();
    v.sort_by(|a, b| worse_first(a, b));
    v
}

/// The order of [`worst_first`]: the failed cases first, then by force error RMS, largest
/// first (NaN: no contact or no run, first of all), ties by index. A total order.
pub fn worse_first(a: &CaseResult, b: &CaseResult) -> std::cmp::Ordering {
    let key = |r: &CaseResult| {
        if r.metrics.force_rms.is_nan() {
            f64::INFINITY
        } else {
            r.metrics.force_rms
        }
    };
    a.passed()
        .cmp(&b.passed())
        .then(key(b).total_cmp(&key(a)))
        .then(a.index.cmp(&b.index))
}

/// Writes `summary.json`, `cases.csv` and `junit.xml` into `dir` (created if needed).
pub fn write_results(
    plan: &Plan,
    results: &[CaseResult],
    info: &RunInfo,
    robustness: &Robustness,
    dir: &Path,
) -> Result<(), WriteError> {
    create_dir(dir)?;
    let summary = summary::summary_json(plan, results, info, robustness);
    write_atomic_with(&dir.join("cases.csv"), |w| csv::write_cases(w, results))?;
    write_atomic_with(&dir.join("junit.xml"), |w| {
        junit::write_junit(w, &plan.loaded.scenario.name, results)
    })?;
    let text = serde_json::to_string_pretty(&summary)
        .map_err(|e| WriteError::at(&dir.join("summary.json"), e.into()))?;
    write_atomic(&dir.join("summary.json"), text.as_bytes())
}
