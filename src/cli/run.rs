//! `testbench run`: a scenario's Monte-Carlo cases, each judged against its thresholds.

use super::progress::Progress;
use super::{Failure, Planner};
use crate::control::ControllerKind;
use crate::recording::{RecordTarget, Recorder};
use crate::run::output::{Partial, TraceWriter};
use crate::run::{
    case_count, case_indices, pipeline, CaseObserver, Cases, Plan, Resolution, RunOptions,
};
use crate::run::{Settings, Shard, MAX_CASES};
use crate::scenario::RecordCases;
use clap::Args;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;

/// Arguments of `testbench run`.
#[derive(Args)]
pub struct RunArgs {
    /// The scenario file (RON).
    scenario: PathBuf,
    /// Number of cases (default: the scenario's).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    cases: Option<u64>,
    /// Run only case I (reproduces row I of cases.csv); its results go to
    /// DIR/<scenario name>/case_NNNN/, beside the full run's.
    #[arg(long, value_name = "I")]
    case: Option<usize>,
    /// Run only the cases i with i mod N = K, and leave shard.ron for `testbench merge`.
    #[arg(long, value_name = "K/N", conflicts_with = "case")]
    shard: Option<Shard>,
    /// Worker threads (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    threads: Option<u64>,
    /// Seed (default: the scenario's).
    #[arg(long)]
    seed: Option<u64>,
    /// Output folder; results go to DIR/<scenario name>/.
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    /// Also write one trace CSV per case (time, x, x_d, f_s, f_d, ...).
    #[arg(long)]
    traces: bool,
    /// No progress bar and no summary table.
    #[arg(long)]
    quiet: bool,
    /// Wall-clock limit per case, in seconds: a case running longer fails as timed out.
    #[arg(long, value_name = "SECONDS")]
    case_timeout: Option<f64>,
    /// Cases in recording.rrd: Worst(N) (the N largest force errors and the nominal
    /// case), All, Cases([I, J, ...]) or None (default: the scenario's record section).
    #[arg(long, value_name = "SELECTION")]
    record: Option<String>,
    /// Record every K-th physics step (default: the scenario's, or one per control period).
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u64).range(1..))]
    decimate: Option<u64>,
    /// Stream every case live to a running rerun viewer while it simulates, with the
    /// run's status (default URL: the viewer's own, rerun+http://127.0.0.1:9876/proxy).
    #[arg(long, value_name = "URL", num_args = 0..=1,
          default_missing_value = crate::recording::DEFAULT_CONNECT_URL)]
    connect: Option<String>,
    /// Do not simulate the worst cases again at a finer physics step to check that the
    /// verdicts have converged (the scenario's `step_check` section sets the check).
    #[arg(long)]
    no_verify_step: bool,
    /// Make case I panic inside its simulation (tests of the runner's isolation).
    #[cfg(feature = "fault-injection")]
    #[arg(long, value_name = "I", hide = true)]
    inject_panic: Option<usize>,
}

impl RunArgs {
    /// The plan with the command line's overrides, checked against them.
    fn plan(&self, planner: Planner) -> Result<Plan, Failure> {
        let mut p = planner.plan(&self.scenario, self.seed)?;
        if let Some(n) = self.cases {
            p.set_cases(n as usize);
        }
        if let Some(i) = self.case.filter(|&i| i >= p.cases) {
            return Err(Failure::input(format!(
                "--case {i}: the scenario has cases 0 to {}",
                p.cases - 1
            )));
        }
        let n = case_count(p.cases, self.case, self.shard);
        if n > MAX_CASES {
            return Err(Failure::input(format!(
                "{n} cases in one run: at most {MAX_CASES}, whose results a run keeps for its summary; split the run with --shard K/N"
            )));
        }
        Ok(p)
    }

    fn case_timeout(&self) -> Result<Option<Duration>, Failure> {
        match self.case_timeout {
            None => Ok(None),
            Some(t) if t.is_finite() && t > 0.0 => Ok(Some(Duration::from_secs_f64(t))),
            Some(t) => Err(Failure::input(format!(
                "--case-timeout {t}: expected a positive number of seconds"
            ))),
        }
    }

    /// The recording's cases: `--record`, or the scenario's record section.
    fn selection(&self, p: &Plan) -> Result<RecordCases, Failure> {
        match &self.record {
            None => Ok(p.loaded.scenario.record.cases.clone()),
            Some(text) => ron::from_str::<RecordCases>(text).map_err(|e| {
                Failure::input(format!(
                    "--record \"{text}\": {e}; expected Worst(N), All, Cases([I, ...]) or None"
                ))
            }),
        }
    }

    /// Where the results go: DIR/<scenario name>/, and a folder of its own for `--case`.
    fn dir(&self, p: &Plan) -> PathBuf {
        let dir = self.out.join(&p.loaded.scenario.name);
        match self.case {
            Some(i) => dir.join(format!("case_{i:04}")),
            None => dir,
        }
    }

    fn options(&self, stop: &Arc<AtomicBool>) -> Result<RunOptions, Failure> {
        Ok(RunOptions {
            threads: self.threads.map(|t| t as usize),
            stop: Some(stop.clone()),
            case_timeout: self.case_timeout()?,
            #[cfg(feature = "fault-injection")]
            fault_panic_case: self.inject_panic,
        })
    }

    /// The recording of the run of `selection`, when it has one.
    fn recorder(
        &self,
        p: &Plan,
        (selection, indices): (&RecordCases, &[usize]),
        dir: &Path,
    ) -> Result<Option<Recorder>, Failure> {
        let decimate =
            self.decimate
                .map(|d| d as usize)
                .or(p.loaded.scenario.record.decimate.map(|d| d.0));
        let target = RecordTarget {
            file: dir.join("recording.rrd"),
            connect: self.connect.clone(),
        };
        Ok(Recorder::open(p, (selection, indices), decimate, &target)?)
    }
}

/// Runs the command.
pub fn run(args: &RunArgs, planner: Planner) -> Result<u8, Failure> {
    let stop = super::interrupt::flag();
    let p = args.plan(planner)?;
    Ok(execute(args, p, &stop)?.status.code())
}

impl RunArgs {
    /// The arguments that run `scenario`'s one case quietly into `out`, recorded: the
    /// reproduction of a search's counterexample.
    pub(super) fn reproduce(scenario: PathBuf, out: PathBuf, threads: Option<u64>) -> Self {
        Self {
            scenario,
            cases: None,
            case: None,
            shard: None,
            threads,
            seed: None,
            out,
            traces: false,
            quiet: true,
            case_timeout: None,
            record: Some("Cases([0])".into()),
            decimate: None,
            connect: None,
            no_verify_step: false,
            #[cfg(feature = "fault-injection")]
            inject_panic: None,
        }
    }
}

/// The entries of a run's output folder that a run owns: a run replaces them, and removes
/// those it does not write again (`case_NNNN/` of `--case` and `search/` are not a run's).
pub(super) const RUN_FILES: [&str; 8] = [
    "cases.csv",
    "junit.xml",
    "summary.json",
    crate::run::output::PARTIAL_FILE,
    "plots",
    "recording.rrd",
    "traces",
    "controller_logs",
];

/// Runs plan `p` as `args` say, `stop` its interrupt flag: its files are built beside its
/// output folder and put in it whole when complete ([`super::into_folder`]).
pub(super) fn execute(
    args: &RunArgs,
    mut p: Plan,
    stop: &Arc<AtomicBool>,
) -> Result<pipeline::Ran, Failure> {
    if let Some(w) = Resolution::of(&p.loaded).warning(&p.loaded) {
        eprintln!("{w}");
    }
    let options = args.options(stop)?;
    // bad input before the folder is claimed
    let selection = args.selection(&p)?;
    let dir = args.dir(&p);
    let indices = case_indices(&p, args.case, args.shard);
    let partial = args.shard.map(|shard| Partial {
        shard,
        // absolute: `merge` may run from another folder
        scenario_path: std::fs::canonicalize(&p.loaded.path).unwrap_or(p.loaded.path.clone()),
        scenario_text: p.loaded.text.clone(),
        seed: p.loaded.scenario.monte_carlo.seed,
        cases: p.cases,
        inputs: p.loaded.inputs.clone(),
    });
    let (ran, recorded) = super::into_folder(&dir, &RUN_FILES, |staging| {
        if let ControllerKind::External(spec) = &mut p.controller {
            spec.log_dir = Some(staging.join("controller_logs"));
        }
        let recorder = args.recorder(&p, (&selection, &indices), staging)?;
        let warn = |r: &Recorder| r.take_warnings().iter().for_each(|w| eprintln!("{w}"));
        recorder.iter().for_each(warn);
        if !args.quiet {
            // the cases start now: where their results go, and how to stop them
            eprintln!(
                "{}: {} cases, results in {} (Ctrl-C stops and keeps the cases finished)",
                p.loaded.scenario.name,
                indices.len(),
                dir.display()
            );
        }
        let settings = Settings {
            options: &options,
            dir: staging,
            verify_step: !args.no_verify_step,
            command_line: std::env::args().collect(),
        };
        let ran = {
            let progress = Progress::new(indices.len(), args.quiet);
            let traces = args.traces.then(|| TraceWriter {
                dir: staging.join("traces"),
                arm: &p.loaded.arm,
                motion: p.path.is_some(),
            });
            let stream = recorder.as_ref().map(|r| r.observer(&p));
            let mut observers: Vec<&dyn CaseObserver> = vec![&progress];
            observers.extend(traces.as_ref().map(|t| t as &dyn CaseObserver));
            observers.extend(stream.as_ref().map(|s| s as &dyn CaseObserver));
            let cases = Cases::Simulate {
                indices: &indices,
                observers: &observers,
                partial,
            };
            pipeline::run(&p, cases, &settings)?
        };
        let recorded = match recorder {
            Some(r) => {
                let finished = r.finish(&p, &ran.tally, &ran.figures)?;
                finished.warnings.iter().for_each(|w| eprintln!("{w}"));
                finished.file.is_some()
            }
            None => false,
        };
        Ok((ran, recorded))
    })?;
    if !args.quiet {
        print!("{}", ran.table);
        println!("results in {}", dir.display());
        if recorded {
            println!("recording: rerun {}", dir.join("recording.rrd").display());
        }
    }
    Ok(ran)
}
