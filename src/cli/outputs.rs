//! What `run` and `merge` both leave behind: the result files, the figures, the summary.

use super::Failure;
use crate::run::output::{summary_table, ResultFiles, RunInfo};
use crate::run::{Plan, Robustness, StepCheck, Tally};
use std::path::PathBuf;

/// Completes the result files (`summary.json` with them) and writes `plots/` beside
/// them; returns the cases, the summary table and the PNG figures written.
pub fn finish(
    plan: &Plan,
    files: ResultFiles,
    info: &RunInfo,
    check: &StepCheck,
    dir: &std::path::Path,
) -> Result<(Tally, String, Vec<PathBuf>), Failure> {
    let robustness = Robustness::new(plan, files.tally());
    let tally = files.commit(plan, info, robustness.as_ref(), check)?;
    // a run interrupted before its first case finished has nothing to draw
    let figures = if tally.is_empty() {
        Vec::new()
    } else {
        crate::plot::run_figures(plan, &tally, robustness.as_ref())
    };
    let written = crate::plot::write_figures(&figures, &dir.join("plots"))?;
    let pngs = written
        .into_iter()
        .filter(|f| f.extension().is_some_and(|e| e == "png"))
        .collect();
    let table = summary_table(plan, &tally, robustness.as_ref()) + &check.text();
    Ok((tally, table, pngs))
}

/// The exit code of a run's results: 130 when interrupted, 3 when the step check found
/// that the verdicts depend on the physics step (whatever they are), 1 when a case failed.
pub fn exit_code(interrupted: bool, tally: &Tally, check: &StepCheck) -> u8 {
    if interrupted {
        130
    } else if check.failed() {
        3
    } else if tally.all_passed() {
        0
    } else {
        1
    }
}
