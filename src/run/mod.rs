//! Running a scenario: the [`Plan`] resolved from it, one [`Case`] per index simulated
//! by the [`runner`] in parallel, each judged into a [`CaseResult`], and the run's
//! [`output`] files. Data flows one way: plan, cases, results, outputs; whatever watches
//! a run from outside (a progress bar, trace files, a recording) is a [`CaseObserver`].

mod admittance;
mod case;
mod closed_loop;
mod design;
mod metrics;
pub mod output;
mod params;
mod plan;
mod resolution;
mod result;
mod robustness;
mod runner;
mod step_check;
mod stepping;
mod tally;

pub use admittance::AdmittanceModel;
pub use case::{Case, CaseOutcome, Member, PredictedForce, Stopped, Tap, Watch};
pub use closed_loop::ClosedLoop;
pub use design::{CoverRequest, Synthesis};
pub use metrics::{short, verdict, Limits, Metric, Metrics, Sample, Series};
pub use output::{keep_worst, worse_first, Shard};
pub use params::{CaseParams, Parameter, PerParameter};
pub use plan::{uncertainty, Plan};
pub use resolution::Resolution;
pub use result::{
    CaseFailure, CaseResult, CaseTheory, CaseTrace, Divergence, TracePiece, TraceRow,
};
pub use robustness::Robustness;
pub use runner::{
    case_indices, in_case, on_threads, run_case, run_cases, stream_cases, CaseObserver,
    ObserverError, RunError, RunOptions,
};
pub use step_check::{pick, Checked, Compared, Finer, Move, Picked, StepCheck};
pub use tally::{CaseDigest, Tally, WORST_KEPT};
