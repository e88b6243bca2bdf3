//! The Monte-Carlo runner: up to sixteen cases to a Rapier world, each giving the numbers
//! it gives in a world of its own, the worlds in parallel with rayon, each case
//! depending on `(seed, index)` alone so results never depend on the thread count; the
//! results come out in index order as they finish, so a run of any length holds few. A panic
//! inside a case is that case's failure; Ctrl-C and wall-clock limits stop cases cleanly.
//! Whatever watches the run (progress bar, trace files, the recording) is a
//! [`CaseObserver`].

use super::exec::{Case, CaseOutcome, CaseTrace, Member, Stopped, Tap, TracePiece, Watch};
use super::judge::{failures, margin, CaseFailure, CaseResult, CaseTheory};
use super::plan::{CaseParams, Metrics, Plan};
use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::Duration;

/// An observer's failure; it stops the run (no new case starts).
pub type ObserverError = Box<dyn std::error::Error + Send + Sync>;

/// Why a run could not complete.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The worker threads could not be started.
    #[error("thread pool: {0}")]
    ThreadPool(#[from] rayon::ThreadPoolBuildError),
    /// An observer failed (a trace file could not be written, say).
    #[error(transparent)]
    Observer(ObserverError),
}

/// Something that watches a run's cases as they run: called from the worker threads.
pub trait CaseObserver: Sync {
    /// Whether this observer needs case `index`'s trace.
    fn wants_trace(&self, _index: usize) -> bool {
        false
    }

    /// Whether this observer follows case `index` while it simulates
    /// ([`CaseObserver::case_progress`]).
    fn follows(&self, _index: usize) -> bool {
        false
    }

    /// Case `index` is about to start.
    fn case_started(&self, _index: usize) {}

    /// Case `index`, which this observer follows, has simulated the rows of `piece`.
    fn case_progress(&self, _index: usize, _piece: TracePiece<'_>) {}

    /// Whether this observer wants the nominal case, which the run simulates after its
    /// own cases for it ([`CaseObserver::nominal_finished`]).
    fn wants_nominal(&self) -> bool {
        false
    }

    /// The nominal case has been simulated, with its trace.
    fn nominal_finished(&self, _result: &CaseResult, _trace: Option<&CaseTrace>) {}

    /// The run's cases are done and its step check starts.
    fn checking_step(&self) {}

    /// A case finished; `trace` is there when some observer asked for it.
    fn case_finished(
        &self,
        result: &CaseResult,
        trace: Option<&CaseTrace>,
    ) -> Result<(), ObserverError>;
}

/// How a run is carried out (which cases is the caller's choice).
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Worker threads (default: all cores).
    pub threads: Option<usize>,
    /// Set by Ctrl-C: no new case starts, running ones stop.
    pub stop: Option<Arc<AtomicBool>>,
    /// Wall-clock limit per case.
    pub case_timeout: Option<Duration>,
    /// Case whose simulation panics, to test that the runner isolates it.
    #[cfg(feature = "fault-injection")]
    pub fault_panic_case: Option<usize>,
}

impl RunOptions {
    fn watch(&self, _index: usize) -> Watch {
        Watch {
            stop: self.stop.clone(),
            timeout: self.case_timeout,
            #[cfg(feature = "fault-injection")]
            fault_panic: self.fault_panic_case == Some(_index),
        }
    }

    fn stopped(&self) -> bool {
        self.stop
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed))
    }
}

/// Runs `work` on `threads` workers, or on rayon's global pool of one worker per core (kept
/// warm from one call to the next) when `threads` is `None`; then ends the controller
/// programs the workers keep between cases, so that none outlives the work.
pub fn on_threads<R: Send>(
    threads: Option<usize>,
    work: impl FnOnce() -> R + Send,
) -> Result<R, RunError> {
    let work = || {
        let r = work();
        rayon::broadcast(|_| crate::control::external::end_idle_programs());
        crate::control::external::end_idle_programs();
        r
    };
    match threads {
        None => Ok(work()),
        Some(t) => Ok(rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()?
            .install(work)),
    }
}

thread_local! {
    static IN_CASE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Whether the current thread is running a case (a panic there is the case's failure,
/// and the binary's panic hook stays quiet).
pub fn in_case() -> bool {
    IN_CASE.with(|c| c.get())
}

fn panic_message(p: Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// The result of a simulation (or of its panic), judged against the thresholds.
fn judge(
    plan: &Plan,
    index: usize,
    params: CaseParams,
    outcome: std::thread::Result<Result<CaseOutcome, Stopped>>,
) -> Option<(CaseResult, Option<CaseTrace>)> {
    let (metrics, failures, trace, predicted) = match outcome {
        Ok(Ok(o)) => {
            let failures = failures(o.ended.as_ref(), &o.metrics, &plan.limits);
            let margin = margin(o.ended.as_ref(), &o.metrics, o.settling, &plan.limits);
            (o.metrics, (failures, margin), o.trace, o.predicted)
        }
        Ok(Err(Stopped::Interrupted)) => return None,
        Ok(Err(Stopped::Invalid(e))) => (
            Metrics::none(),
            (vec![CaseFailure::Invalid(e.to_string())], f64::NEG_INFINITY),
            None,
            None,
        ),
        Err(p) => (
            Metrics::none(),
            (
                vec![CaseFailure::Panicked(panic_message(p))],
                f64::NEG_INFINITY,
            ),
            None,
            None,
        ),
    };
    let (failures, margin) = failures;
    let result = CaseResult {
        index,
        params,
        metrics,
        margin,
        failures,
        theory: CaseTheory::of(plan, &params, predicted),
    };
    Some((result, trace))
}

/// Runs one case with parameters `params` and the randomness of case `index`, judged
/// against the plan's thresholds; never panics (a panic inside is the case's failure).
/// The trace goes to `tap` while it is simulated ([`Case::simulate`]). `None` when the run
/// was interrupted before the case finished.
pub fn run_case(
    plan: &Plan,
    index: usize,
    params: CaseParams,
    keep_trace: bool,
    watch: &Watch,
    tap: Option<Tap<'_>>,
) -> Option<(CaseResult, Option<CaseTrace>)> {
    IN_CASE.with(|c| c.set(true));
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        Case::with_params(plan, index, params).simulate(keep_trace, watch, tap)
    }));
    IN_CASE.with(|c| c.set(false));
    judge(plan, index, params, outcome)
}

/// Cases simulated in one Rapier world at most (as many as it has collision groups for):
/// they share its fixed cost per step (docs/performance.md), and give the numbers each
/// gives alone.
const CASES_PER_WORLD: usize = crate::sim::MAX_PLANTS_PER_WORLD;

/// Control periods per piece of a followed case's trace at least (0.25 s at 1 kHz).
const LIVE_PIECE_PERIODS: usize = 250;
/// Wall-clock time between pieces of a followed case at least: the viewer's cost is
/// mostly per message (docs/recording.md).
const LIVE_PIECE_INTERVAL: Duration = Duration::from_millis(50);

/// Runs cases `batch` of one plan in one world ([`Case::simulate_together`]), each with
/// its parameters, whether its trace is kept, its watch and its tap; never panics: after a
/// panic inside, the batch's cases run again one world each ([`run_case`]), so that the
/// panic is its own case's failure.
fn run_batch(
    plan: &Plan,
    batch: Vec<(usize, CaseParams, bool, Watch, Option<Tap<'_>>)>,
) -> Vec<Option<(CaseResult, Option<CaseTrace>)>> {
    if let [(index, params, keep, watch, tap)] = &batch[..] {
        return vec![run_case(plan, *index, *params, *keep, watch, *tap)];
    }
    let members = batch
        .iter()
        .map(|(index, params, keep, watch, tap)| Member {
            case: Case::with_params(plan, *index, *params),
            trace: *keep,
            watch: watch.clone(),
            tap: *tap,
        })
        .collect();
    IN_CASE.with(|c| c.set(true));
    let outcomes = catch_unwind(AssertUnwindSafe(|| Case::simulate_together(members)));
    IN_CASE.with(|c| c.set(false));
    match outcomes {
        Ok(outcomes) => batch
            .into_iter()
            .zip(outcomes)
            .map(|((index, params, ..), o)| judge(plan, index, params, Ok(o)))
            .collect(),
        Err(_) => batch
            .into_iter()
            .map(|(index, params, keep, watch, tap)| {
                run_case(plan, index, params, keep, &watch, tap)
            })
            .collect(),
    }
}

/// Runs cases `indices` in one world with every observer told of them; `None` for a case
/// the run stopped before it finished (interrupted, or an observer failed).
fn observed_batch(
    plan: &Plan,
    indices: &[usize],
    options: &RunOptions,
    observers: &[&dyn CaseObserver],
    failed: &Mutex<Option<ObserverError>>,
) -> Vec<Option<CaseResult>> {
    let fail = |e: ObserverError| {
        if let Ok(mut f) = failed.lock() {
            f.get_or_insert(e);
        }
    };
    let following: Vec<Vec<&&dyn CaseObserver>> = indices
        .iter()
        .map(|&i| observers.iter().filter(|o| o.follows(i)).collect())
        .collect();
    let sinks: Vec<_> = indices
        .iter()
        .zip(&following)
        .map(|(&i, f)| {
            move |piece: TracePiece<'_>| f.iter().for_each(|o| o.case_progress(i, piece))
        })
        .collect();
    let batch = indices
        .iter()
        .zip(&following)
        .zip(&sinks)
        .map(|((&i, f), sink)| {
            observers.iter().for_each(|o| o.case_started(i));
            let keep = observers.iter().any(|o| o.wants_trace(i));
            let tap = (!f.is_empty()).then_some(Tap {
                piece: LIVE_PIECE_PERIODS * plan.rates.period_steps,
                interval: LIVE_PIECE_INTERVAL,
                sink,
            });
            (i, plan.case_params(i), keep, options.watch(i), tap)
        })
        .collect();
    run_batch(plan, batch)
        .into_iter()
        .map(|done| {
            let (result, trace) = done?;
            for o in observers {
                if let Err(e) = o.case_finished(&result, trace.as_ref()) {
                    fail(e);
                }
            }
            trace.into_iter().for_each(CaseTrace::recycle);
            Some(result)
        })
        .collect()
}

/// The cases to a world: as many worlds as keep every worker equally busy, each of at
/// most [`CASES_PER_WORLD`] cases (6 cases on 2 workers: 3 a world; 40: 10; 64: 16); one
/// with a wall-clock limit per case, which cases sharing a world would share.
fn cases_per_world(cases: usize, options: &RunOptions) -> usize {
    if options.case_timeout.is_some() {
        return 1;
    }
    let workers = options
        .threads
        .unwrap_or_else(rayon::current_num_threads)
        .max(1);
    let worlds = workers * cases.div_ceil(workers * CASES_PER_WORLD);
    cases.div_ceil(worlds.max(1)).clamp(1, CASES_PER_WORLD)
}

/// Runs the cases `indices` in parallel and hands each result to `each`, on the calling
/// thread and in the order of `indices`, once it and every case before it have finished.
/// A run holds only the results that wait for an earlier case (the workers take the
/// cases in order, a world's worth at a time, so about a world's worth per worker), never
/// all of them. Each finished case goes
/// to every observer first, on its worker; the first error of an observer or of `each`
/// stops the run (no new case starts).
pub fn stream_cases(
    plan: &Plan,
    indices: &[usize],
    options: &RunOptions,
    observers: &[&dyn CaseObserver],
    each: &mut dyn FnMut(CaseResult) -> Result<(), ObserverError>,
) -> Result<(), RunError> {
    let failed: Mutex<Option<ObserverError>> = Mutex::new(None);
    let has_failed = || failed.lock().map_or(true, |f| f.is_some());
    let next = AtomicUsize::new(0);
    let per_world = cases_per_world(indices.len(), options);
    let (done, finished) = mpsc::channel::<(usize, Option<CaseResult>)>();
    let pool = std::thread::scope(|s| {
        let (failed, next) = (&failed, &next);
        let workers = s.spawn(move || {
            on_threads(options.threads, || {
                rayon::broadcast(|_| loop {
                    if options.stopped() || has_failed() {
                        break;
                    }
                    let k = next.fetch_add(per_world, Ordering::Relaxed);
                    let Some(batch) = indices.get(k..(k + per_world).min(indices.len())) else {
                        break;
                    };
                    if batch.is_empty() {
                        break;
                    }
                    let results = observed_batch(plan, batch, options, observers, failed);
                    let sent = results
                        .into_iter()
                        .enumerate()
                        .all(|(j, r)| done.send((k + j, r)).is_ok());
                    if !sent {
                        break;
                    }
                })
            })
        });
        let mut waiting = BTreeMap::new();
        let mut due = 0;
        for (k, result) in finished {
            waiting.insert(k, result);
            while let Some(result) = waiting.remove(&due) {
                due += 1;
                let Some(result) = result.filter(|_| !has_failed()) else {
                    continue;
                };
                if let Err(e) = each(result) {
                    if let Ok(mut f) = failed.lock() {
                        f.get_or_insert(e);
                    }
                }
            }
        }
        workers.join()
    });
    match pool {
        Ok(pool) => pool?,
        Err(panic) => std::panic::resume_unwind(panic),
    };
    match failed.into_inner() {
        Ok(None) => Ok(()),
        Ok(Some(e)) => Err(RunError::Observer(e)),
        Err(poisoned) => Err(RunError::Observer(
            poisoned
                .into_inner()
                .unwrap_or_else(|| "an observer panicked".into()),
        )),
    }
}

/// [`stream_cases`] with every result collected, in the order of `indices`.
pub fn run_cases(
    plan: &Plan,
    indices: &[usize],
    options: &RunOptions,
    observers: &[&dyn CaseObserver],
) -> Result<Vec<CaseResult>, RunError> {
    let mut results = Vec::with_capacity(indices.len());
    stream_cases(plan, indices, options, observers, &mut |r| {
        results.push(r);
        Ok(())
    })?;
    Ok(results)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn worlds_keep_the_workers_equally_busy() {
        let on = |threads| RunOptions {
            threads: Some(threads),
            ..RunOptions::default()
        };
        let k = |cases, threads| cases_per_world(cases, &on(threads));
        assert_eq!(
            [k(1, 2), k(6, 2), k(40, 2), k(64, 2), k(65, 2)],
            [1, 3, 10, 16, 11]
        );
        assert_eq!(
            [k(1_000_000, 2), k(64, 1), k(64, 8), k(0, 2)],
            [16, 16, 8, 1]
        );
        let timed = RunOptions {
            case_timeout: Some(Duration::from_secs(1)),
            ..on(2)
        };
        assert_eq!(cases_per_world(64, &timed), 1);
    }
}
