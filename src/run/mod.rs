//! The Monte-Carlo runner: every case its own world, in parallel with rayon, each case
//! depending on `(seed, index)` alone so results never depend on the thread count.

mod case;
mod figures;
mod metrics;
mod output;
mod prepare;
mod robustness;
mod shard;

pub use case::{CaseOutcome, Divergence, Stopped, TraceRow, Watch};
pub use figures::figures;
pub use metrics::{short, verdict, Metrics};
pub use output::{content_hash, summary_table, worst_first, write_results, RunInfo};
pub use prepare::{describe, Prepared, PARAM_NAMES};
pub use robustness::Robustness;
pub use shard::{merge, write_partial, Partial, Shard, PARTIAL_FILE};

use crate::recording::{CaseLabel, Recorder};
use crate::robust::envelope::{continuous_stability, sampled_stability, set_ratio, LoopStability};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

/// Options of `testbench run`.
#[derive(Clone, Default)]
pub struct RunOptions {
    /// Only case `i`.
    pub only_case: Option<usize>,
    /// Worker threads (default: all cores).
    pub threads: Option<usize>,
    /// Write one trace CSV per case into this folder.
    pub traces: Option<PathBuf>,
    /// No progress bar.
    pub quiet: bool,
    /// Set by Ctrl-C: no new case starts, running ones stop.
    pub stop: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// Wall-clock limit per case.
    pub case_timeout: Option<std::time::Duration>,
    /// The recording the chosen cases stream to.
    pub recorder: Option<Recorder>,
    /// Run only this shard's cases.
    pub shard: Option<Shard>,
}

/// What the theory says of a case's environment.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseTheory {
    /// Whether the environment is in the design's `W2` uncertainty set (eq 12); `None`
    /// when the compensator was not synthesised (no `W2`).
    pub inside_set: Option<bool>,
    /// `max_w |E_k/E - 1| / |W2|`.
    pub set_ratio: Option<f64>,
    /// The continuous loop `1 + P_k H`.
    pub continuous: LoopStability,
    /// The sampled-data loop at the controller's rate and delay.
    pub sampled: LoopStability,
    /// The linear prediction's metrics from the simulated contact state.
    pub predicted: Option<Metrics>,
    /// Whether the prediction meets the thresholds (and the sampled loop is stable).
    pub predicted_pass: Option<bool>,
}

/// One case's result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    /// Case index.
    pub index: usize,
    /// Sampled parameters, in [`PARAM_NAMES`] order.
    pub params: Vec<f64>,
    /// Metrics (NaN where they do not apply).
    pub metrics: Metrics,
    /// Why it failed; empty when it passed.
    pub reasons: Vec<String>,
    /// Set when the case stopped early or could not run (divergence, invalid physics, a
    /// panic in the testbench).
    pub error: Option<String>,
    /// The theory's verdicts for the case's environment.
    pub theory: CaseTheory,
}

impl CaseResult {
    /// Whether the case met every threshold.
    pub fn passed(&self) -> bool {
        self.reasons.is_empty()
    }
}

/// A pool of `threads` workers (default: one per core).
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, String> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        builder = builder.num_threads(t);
    }
    builder.build().map_err(|e| format!("thread pool: {e}"))
}

thread_local! {
    static IN_CASE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Whether the current thread is running a case (a panic there is the case's error, and
/// the binary's panic hook stays quiet).
pub fn in_case() -> bool {
    IN_CASE.with(|c| c.get())
}

fn panic_message(p: Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// A case's trace, kept for the trace CSV or the recording.
pub struct CaseTrace {
    /// One row per physics step.
    pub rows: Vec<TraceRow>,
    /// The joint angles of every row, row after row.
    pub joints: Vec<f64>,
}

impl Prepared {
    /// The seed of case `index`'s own randomness (sensor noise).
    pub fn case_seed(&self, index: usize) -> u64 {
        self.loaded
            .scenario
            .monte_carlo
            .seed
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ index as u64
    }

    /// The nominal case: every parameter at the centre of its range.
    pub fn nominal_params(&self) -> Vec<f64> {
        self.params.iter().map(|(_, p)| p.centre()).collect()
    }

    /// Runs one case with parameters `params` and the randomness of case `index`; never
    /// panics (a panic inside is the case's error). `None` when the run was interrupted
    /// before the case finished. The trace is kept when `keep_trace` is set.
    pub fn run_params(
        &self,
        index: usize,
        params: Vec<f64>,
        keep_trace: bool,
        watch: &Watch,
    ) -> Option<(CaseResult, Option<CaseTrace>)> {
        let seed = self.case_seed(index);
        let thresholds = self.loaded.scenario.thresholds;
        IN_CASE.with(|c| c.set(true));
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            self.simulate_with(&params, seed, keep_trace, watch)
        }));
        IN_CASE.with(|c| c.set(false));
        let (metrics, reasons, error, trace, predicted) = match outcome {
            Ok(Ok(o)) => {
                let mut reasons = verdict(&o.metrics, &thresholds);
                let error = o.divergence.map(|d| {
                    let e = format!("diverged at t = {} s: {}", short(d.time), d.reason);
                    reasons.insert(0, e.clone());
                    e
                });
                let trace = o
                    .trace
                    .zip(o.joints)
                    .map(|(rows, joints)| CaseTrace { rows, joints });
                (o.metrics, reasons, error, trace, o.predicted)
            }
            Ok(Err(Stopped::Interrupted)) => return None,
            Ok(Err(Stopped::Invalid(e))) => {
                (Self::no_metrics(), vec![e.clone()], Some(e), None, None)
            }
            Err(p) => {
                let e = format!("testbench error (panic): {}", panic_message(p));
                (Self::no_metrics(), vec![e.clone()], Some(e), None, None)
            }
        };
        let theory = self.case_theory(&params, predicted);
        let result = CaseResult {
            index,
            params,
            metrics,
            reasons,
            error,
            theory,
        };
        Some((result, trace))
    }

    /// Runs case `index`, writes its trace CSV into `traces` and streams it to `recorder`
    /// when that records it.
    pub fn run_case(
        &self,
        index: usize,
        traces: Option<&PathBuf>,
        recorder: Option<&Recorder>,
        watch: &Watch,
    ) -> Option<CaseResult> {
        let record = recorder.filter(|r| r.streams(index));
        let keep = traces.is_some() || record.is_some();
        let (mut result, trace) = self.run_params(index, self.case_params(index), keep, watch)?;
        if let (Some(dir), Some(t)) = (traces, &trace) {
            if let Err(e) = output::write_trace(dir, index, &self.loaded.arm, t) {
                result.reasons.push(format!("trace not written: {e}"));
            }
        }
        if let Some(r) = record {
            r.log_case(self, &CaseLabel::Index(index), &result, trace.as_ref());
        }
        Some(result)
    }

    /// The theory's verdicts for the environment of parameters `p`.
    pub fn case_theory(&self, p: &[f64], predicted: Option<Metrics>) -> CaseTheory {
        let t = &self.theory;
        let env = Self::environment(p);
        let ratio =
            t.w2.as_ref()
                .map(|w2| set_ratio(&env, &t.nominal, w2).value);
        let sampled = sampled_stability(&env, &t.g, &t.h, &t.sampling);
        let thresholds = self.loaded.scenario.thresholds;
        CaseTheory {
            inside_set: ratio.map(|r| r <= 1.0),
            set_ratio: ratio,
            continuous: continuous_stability(&env, &t.g, &t.h),
            sampled,
            predicted_pass: predicted
                .map(|m| sampled.stable && verdict(&m, &thresholds).is_empty()),
            predicted,
        }
    }

    fn no_metrics() -> Metrics {
        Metrics {
            first_contact: f64::NAN,
            force_rms: f64::NAN,
            force_peak: f64::NAN,
            overshoot: f64::NAN,
            steady_state: f64::NAN,
            settle_time: f64::INFINITY,
            contact_losses: 0,
            penetration: f64::NAN,
            final_force: f64::NAN,
        }
    }

    /// Runs the cases (all, or `options.only_case`) in parallel, in index order.
    pub fn run(&self, options: &RunOptions) -> Result<Vec<CaseResult>, String> {
        let indices: Vec<usize> = match options.only_case {
            Some(i) => vec![i],
            None => (0..self.cases)
                .filter(|&i| options.shard.is_none_or(|s| s.contains(i)))
                .collect(),
        };
        let bar = if options.quiet {
            ProgressBar::hidden()
        } else {
            let b = ProgressBar::with_draw_target(
                Some(indices.len() as u64),
                ProgressDrawTarget::stderr(),
            );
            if let Ok(style) = ProgressStyle::with_template(
                "{bar:40} {pos}/{len} cases  {elapsed} elapsed, ~{eta} left",
            ) {
                b.set_style(style);
            }
            b
        };
        let pool = thread_pool(options.threads)?;
        let traces = options.traces.as_ref();
        let fault: Option<usize> = std::env::var("TESTBENCH_FAULT_PANIC_CASE")
            .ok()
            .and_then(|v| v.parse().ok());
        let stopped = || {
            options
                .stop
                .as_ref()
                .is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
        };
        let results = pool.install(|| {
            indices
                .par_iter()
                .filter_map(|&i| {
                    if stopped() {
                        return None;
                    }
                    let watch = Watch {
                        stop: options.stop.clone(),
                        timeout: options.case_timeout,
                        fault_panic: fault == Some(i),
                    };
                    let r = self.run_case(i, traces, options.recorder.as_ref(), &watch);
                    bar.inc(1);
                    r
                })
                .collect::<Vec<_>>()
        });
        bar.finish_and_clear();
        Ok(results)
    }
}
