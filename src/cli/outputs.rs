//! What `run` and `merge` both leave behind: the result files, the figures, the summary.

use super::Failure;
use std::path::{Path, PathBuf};
use testbench::run::output::{summary_table, write_results, RunInfo};
use testbench::run::{CaseResult, Plan, Robustness};

/// Writes `cases.csv`, `junit.xml`, `summary.json` and `plots/` into `dir`, and returns
/// the summary table and the PNG figures written.
pub fn write(
    plan: &Plan,
    results: &[CaseResult],
    info: &RunInfo,
    dir: &Path,
) -> Result<(String, Vec<PathBuf>), Failure> {
    let robustness = Robustness::new(plan, results);
    write_results(plan, results, info, &robustness, dir)?;
    let figures = testbench::plot::run_figures(plan, results, &robustness);
    let written = testbench::plot::write_figures(&figures, &dir.join("plots"))?;
    let pngs = written
        .into_iter()
        .filter(|f| f.extension().is_some_and(|e| e == "png"))
        .collect();
    Ok((summary_table(plan, results, &robustness), pngs))
}

/// The exit code of a run's results: 130 when interrupted, 1 when a case failed.
pub fn exit_code(interrupted: bool, results: &[CaseResult]) -> u8 {
    if interrupted {
        130
    } else if results.iter().all(CaseResult::passed) {
        0
    } else {
        1
    }
}
