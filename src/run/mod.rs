//! Running a scenario, in rooms a case passes through once, each using only the rooms
//! before it: [`plan`] (the scenario resolved once: controller, loop, limits, cases),
//! [`judge`] (the rules a case is judged by, pure functions), [`exec`] (simulation only:
//! what happened), [`runner`] (cases in parallel, each judged as it finishes, watched by
//! [`CaseObserver`]s), [`output`] (the files), and [`pipeline`] (all of it as one call,
//! with the step check and the exit status).

pub mod exec;
pub mod judge;
pub mod output;
pub mod pipeline;
pub mod plan;
pub mod runner;

pub use exec::{
    Case, CaseOutcome, CaseTrace, ClosedLoop, Member, PredictedForce, Sample, Series, Stopped, Tap,
    TracePiece, TraceRow, Watch,
};
pub use judge::{
    failures, keep_worst, margin, pick, verdict, worse_first, CaseDigest, CaseFailure, CaseResult,
    CaseTheory, Checked, Compared, Divergence, Finer, LeastMargin, Move, Picked, Robustness,
    StepCheck, Tally, WORST_KEPT,
};
pub use pipeline::{check_step, Cases, ExitStatus, PipelineError, Ran, Settings};
pub use plan::{
    case_count, case_indices, short, uncertainty, AdmittanceModel, CaseParams, CoverRequest, Draws,
    Limits, Loop, Metric, Metrics, PaperLoop, Parameter, PerParameter, Plan, Rates, Resolution,
    Shard, SurfaceProfile, Synthesis, MAX_CASES,
};
pub use runner::{
    in_case, on_threads, run_case, run_cases, stream_cases, CaseObserver, ObserverError, RunError,
    RunOptions,
};
