//! A run as one library function: the plan's cases simulated and judged as they finish
//! (or a merge's cases read back from its shards), the nominal case for the observers
//! that want it, the step check's reruns, the result files, the figures and the summary,
//! then the exit status. `testbench run` and `testbench merge` are thin callers.

mod step_check;

pub use step_check::check_step;

use crate::run::exec::Watch;
use crate::run::judge::{CaseResult, Robustness, StepCheck, Tally};
use crate::run::output::{run_figures, summary_table, MergeError, Partial, ResultFiles};
use crate::run::output::{RunInfo, Shards};
use crate::run::plan::Plan;
use crate::run::runner::{on_threads, run_case, stream_cases, CaseObserver, RunError, RunOptions};
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

/// How a run ended, as its exit code says it: where several hold, the first of
/// interrupted, not converged, failed, passed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExitStatus {
    /// Every case passed and the step converged: 0.
    Passed,
    /// A case failed: 1.
    Failed,
    /// The step check found that a verdict depends on the physics step: 3.
    NotConverged,
    /// Ctrl-C stopped the run before every case ran: 130.
    Interrupted,
}

impl ExitStatus {
    /// The status of a run's results.
    pub fn of(interrupted: bool, tally: &Tally, check: &StepCheck) -> Self {
        if interrupted {
            Self::Interrupted
        } else if check.failed() {
            Self::NotConverged
        } else if tally.all_passed() {
            Self::Passed
        } else {
            Self::Failed
        }
    }

    /// The process's exit code (2, bad input, is an error before any of these).
    pub fn code(self) -> u8 {
        match self {
            Self::Passed => 0,
            Self::Failed => 1,
            Self::NotConverged => 3,
            Self::Interrupted => 130,
        }
    }
}

/// Why a run could not complete: its files could not be written, its cases not run,
/// its shards not read.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The cases could not be run (threads, an observer).
    #[error(transparent)]
    Run(#[from] RunError),
    /// A result file could not be written.
    #[error(transparent)]
    Write(#[from] crate::io::WriteError),
    /// A figure could not be made.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// A shard's results could not be read.
    #[error(transparent)]
    Merge(#[from] MergeError),
}

/// Where a run's cases come from.
pub enum Cases<'a> {
    /// Simulated now: these indices of the plan, watched by these observers.
    Simulate {
        /// The cases, in order.
        indices: &'a [usize],
        /// Who watches them (progress, traces, the recording).
        observers: &'a [&'a dyn CaseObserver],
        /// The header of the shard's partial result, when the run is a shard.
        partial: Option<Partial>,
    },
    /// Read back from the shards of a run, for `testbench merge`.
    Merge(&'a mut Shards),
}

/// What a run does beyond its cases.
pub struct Settings<'a> {
    /// Threads, interrupt, wall-clock limit per case.
    pub options: &'a RunOptions,
    /// The results folder.
    pub dir: &'a Path,
    /// Whether the step check runs (`--no-verify-step` says no), where the scenario
    /// enables it.
    pub verify_step: bool,
    /// The command line as typed, for `summary.json`.
    pub command_line: Vec<String>,
}

/// A finished run.
pub struct Ran {
    /// Its cases.
    pub tally: Tally,
    /// The summary table, the step check's lines included.
    pub table: String,
    /// The PNG figures written.
    pub figures: Vec<PathBuf>,
    /// The step check.
    pub check: StepCheck,
    /// Whether Ctrl-C stopped it.
    pub interrupted: bool,
    /// Its exit status.
    pub status: ExitStatus,
}

/// Runs `plan`'s `cases` with `settings`: every result file is written, the figures
/// drawn, the step check run unless it is skipped; an error leaves nothing half-written.
pub fn run(plan: &Plan, cases: Cases<'_>, settings: &Settings<'_>) -> Result<Ran, PipelineError> {
    let options = settings.options;
    let stopped = || {
        options
            .stop
            .as_ref()
            .is_some_and(|f| f.load(Ordering::SeqCst))
    };
    let (files, merged_interrupted, shard, observers) = match cases {
        Cases::Simulate {
            indices,
            observers,
            partial,
        } => {
            let mut files =
                ResultFiles::create(plan, indices.len(), settings.dir, partial.as_ref())?;
            stream_cases(plan, indices, options, observers, &mut |r| {
                Ok(files.add(&r)?)
            })?;
            (files, false, partial.is_some(), observers)
        }
        Cases::Merge(shards) => {
            let mut files = ResultFiles::create(plan, plan.cases, settings.dir, None)?;
            shards.cases(&mut |r| files.add(&r))?;
            (files, shards.interrupted, false, &[][..])
        }
    };
    if !stopped() {
        nominal(plan, options, observers)?;
    }
    let skipped = if merged_interrupted {
        Some("a shard was interrupted")
    } else if stopped() {
        Some("the run was interrupted")
    } else if !settings.verify_step {
        Some("--no-verify-step")
    } else if !plan.loaded.scenario.step_check.enabled {
        Some("step_check.enabled is false")
    } else if shard {
        Some("a shard leaves it to testbench merge")
    } else {
        None
    };
    let check = match skipped {
        Some(reason) => StepCheck::skipped(reason),
        None => {
            observers.iter().for_each(|o| o.checking_step());
            check_step(plan, files.tally(), options)?
                .unwrap_or_else(|| StepCheck::skipped("the run was interrupted"))
        }
    };
    let interrupted = merged_interrupted || stopped();
    let info = RunInfo {
        command_line: settings.command_line.clone(),
        threads: options.threads.unwrap_or_else(rayon::current_num_threads),
        interrupted,
    };
    let robustness = Robustness::new(plan, files.tally());
    let tally = files.commit(plan, &info, robustness.as_ref(), &check)?;
    // a run interrupted before its first case finished has nothing to draw
    let figures = if tally.is_empty() {
        Vec::new()
    } else {
        run_figures(plan, &tally, robustness.as_ref())
    };
    let written = crate::plot::write_figures(&figures, &settings.dir.join("plots"))?;
    let figures = written
        .into_iter()
        .filter(|f| f.extension().is_some_and(|e| e == "png"))
        .collect();
    let table = summary_table(plan, &tally, robustness.as_ref()) + &check.text();
    Ok(Ran {
        status: ExitStatus::of(interrupted, &tally, &check),
        tally,
        table,
        figures,
        check,
        interrupted,
    })
}

/// The nominal case (every parameter at the centre of its range, not one of the run's),
/// simulated with its trace for the observers that want it.
fn nominal(
    plan: &Plan,
    options: &RunOptions,
    observers: &[&dyn CaseObserver],
) -> Result<(), RunError> {
    if !observers.iter().any(|o| o.wants_nominal()) {
        return Ok(());
    }
    let watch = Watch {
        stop: options.stop.clone(),
        ..Watch::default()
    };
    let params = plan.nominal_params();
    let done: Option<(CaseResult, _)> = on_threads(options.threads, || {
        run_case(
            plan,
            crate::control::NOMINAL_CASE,
            params,
            true,
            &watch,
            None,
        )
    })?;
    if let Some((result, trace)) = done {
        for o in observers.iter().filter(|o| o.wants_nominal()) {
            o.nominal_finished(&result, trace.as_ref());
        }
    }
    Ok(())
}
