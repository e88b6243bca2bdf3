//! The command line of the `testbench` binary ([`main`]), one module per command, and the
//! one place where an error becomes a message and an exit code (2: bad input or an I/O
//! error; a run's own status, [`crate::run::ExitStatus`], gives 0, 1, 3 or 130).
//!
//! [`main_with`] gives a controller written against the library the same command line: a
//! binary of yours whose `main` calls it runs, checks and benches every scenario with your
//! controller in place of the scenario's (`examples/rust_controller.rs`).

mod analyze;
mod arm;
mod bench;
mod check;
mod cover;
mod design;
mod interrupt;
mod merge;
mod progress;
mod run;
mod search;

use crate::control::{ControllerKind, Custom};
use crate::lti::{parse_tf, Tf};
use crate::report::Inputs;
use crate::robust::{Environment, TargetDynamics};
use crate::run::Plan;
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::Path;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "testbench",
    version = concat!(env!("CARGO_PKG_VERSION"), " (rapier3d-f64 ", env!("TESTBENCH_RAPIER_VERSION"),
        ", writes rerun ", env!("TESTBENCH_RERUN_VERSION"), " recordings)"),
    about = "Design, analyse and test robust force controllers against uncertain contact environments"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Synthesise the force compensator H(s) by the modified problem (paper section 5).
    Design(design::DesignArgs),
    /// Analyse a given force compensator H(s) in the nominal loop.
    Analyze(analyze::AnalyzeArgs),
    /// Load a URDF and print its chain, tool pose, Jacobian, mass matrix and bias forces.
    Arm(arm::ArmArgs),
    /// Run a scenario's Monte-Carlo cases and judge each against its thresholds.
    Run(run::RunArgs),
    /// Validate a scenario without running it, and print what it resolves to.
    Check(check::CheckArgs),
    /// Fit the smallest uncertainty weight W2 that covers a scenario's environment box.
    Cover(cover::CoverArgs),
    /// Combine the partial results of `run --shard K/N` into one run's results.
    Merge(merge::MergeArgs),
    /// Time a scenario's cases on one thread and on all threads (nothing is written).
    Bench(bench::BenchArgs),
    /// Search a scenario's uncertain parameters for the environment of least margin: the
    /// one that breaks the controller, if there is one within the budget.
    Search(search::SearchArgs),
    /// An FMU's own process, speaking the lock-step protocol: what the testbench starts
    /// for an isolated `controller: Fmu(...)`, not for users.
    #[command(hide = true, name = "fmu-host")]
    FmuHost {
        /// The host's config, written beside the unpacked FMU.
        config: std::path::PathBuf,
    },
}

/// A panic inside a case is caught at the case boundary and reported in its results;
/// anywhere else it is a bug, reported on one line (never a "panicked at" trace).
fn quiet_panics() {
    std::panic::set_hook(Box::new(|info| {
        if crate::run::in_case() {
            return;
        }
        let payload = info.payload();
        let msg = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        let at = info
            .location()
            .map(|l| format!(" ({}:{})", l.file(), l.line()))
            .unwrap_or_default();
        eprintln!("testbench: internal error: {msg}{at}");
    }));
}

/// Transparent huge pages off for this process. The allocator asks for them on its
/// arenas, and every first touch of a 2 MiB page then zeroes all of it: on stiffness_sweep
/// that was 0.36 s of kernel time of a 2.6 s run, and 1.0 s with its recording
/// (docs/performance.md).
fn no_transparent_huge_pages() {
    #[cfg(target_os = "linux")]
    // SAFETY: PR_SET_THP_DISABLE takes integer arguments and changes only this process's
    // memory policy.
    unsafe {
        libc::prctl(libc::PR_SET_THP_DISABLE, 1, 0, 0, 0);
    }
}

/// This process as the subreaper of what it starts: a child that a controller program
/// forks and leaves behind becomes this process's when the program exits, so that the
/// program's whole group is reaped when it ends (docs/controller.md).
fn reap_orphans() {
    #[cfg(target_os = "linux")]
    // SAFETY: PR_SET_CHILD_SUBREAPER takes integer arguments and changes only whose
    // child an orphaned descendant of this process becomes.
    unsafe {
        libc::prctl(libc::PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0);
    }
}

/// The `testbench` command line, as the `testbench` binary runs it: parses the process's
/// arguments, runs the command, and gives its exit code.
pub fn main() -> ExitCode {
    run_from(std::env::args_os(), None)
}

/// [`main`] with `controller` in every case of every scenario in place of the scenario's
/// controller (its control rate, delay, force-gain error and requirement stay): the same
/// commands, output files, step check and exit codes. The linear theory does not model a
/// library controller: its columns read n/a.
pub fn main_with(controller: Custom) -> ExitCode {
    run_from(std::env::args_os(), Some(controller))
}

/// The command line on `args` (the program's name first), with `controller` in place of
/// every scenario's when given. Once per process: the interrupt handler and the panic hook
/// are the process's.
pub fn run_from<I, T>(args: I, controller: Option<Custom>) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = Cli::parse_from(args);
    if let Command::Run(_) | Command::Search(_) = &cli.command {
        // before any work, so that a signal at any moment gives a complete result set
        interrupt::flag();
    }
    if let Command::FmuHost { config } = &cli.command {
        let code = crate::control::fmu::host::serve(config);
        return ExitCode::from(u8::try_from(code).unwrap_or(1));
    }
    no_transparent_huge_pages();
    reap_orphans();
    quiet_panics();
    let planner = Planner {
        controller: controller.as_ref(),
    };
    let result = match &cli.command {
        Command::Design(a) => design::design(a),
        Command::Analyze(a) => analyze::analyze(a, planner),
        Command::Arm(a) => arm::arm(a),
        Command::Run(a) => run::run(a, planner),
        Command::Check(a) => check::check(a, planner),
        Command::Cover(a) => cover::cover(a),
        Command::Merge(a) => merge::merge(a, planner),
        Command::Bench(a) => bench::bench(a, planner),
        Command::Search(a) => search::search_command(a, planner),
        Command::FmuHost { .. } => unreachable!("served above"),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}

/// An error for the user: the message, and the exit code it maps to.
pub struct Failure {
    /// What to print after `error: `.
    pub message: String,
    /// The exit code.
    pub code: u8,
}

impl Failure {
    /// Bad input, usage or I/O: exit 2.
    pub fn input(message: impl std::fmt::Display) -> Self {
        Self {
            message: message.to_string(),
            code: 2,
        }
    }
}

/// Runs `work` on the staging folder of output folder `dir`, claimed for a run that owns
/// its entries `owned`, and puts the files in `dir` when it succeeds. On a failure `dir`
/// is as it was, and the message, which names `dir`'s files, says so.
fn into_folder<T>(
    dir: &Path,
    owned: &[&str],
    work: impl FnOnce(&Path) -> Result<T, Failure>,
) -> Result<T, Failure> {
    let claim = crate::io::Claim::take(dir, owned.iter().map(|&n| n.into()).collect())?;
    let staging = claim.staging().display().to_string();
    let untouched = |f: Failure| Failure {
        message: format!(
            "{}\n(nothing written: {} holds its previous results, untouched)",
            f.message.replace(&staging, &dir.display().to_string()),
            dir.display()
        ),
        code: f.code,
    };
    let out = work(claim.staging()).map_err(untouched)?;
    claim.commit().map_err(|e| untouched(e.into()))?;
    Ok(out)
}

/// Every library error is bad input or an I/O error, exit 2, with the error's own text.
macro_rules! exit_2 {
    ($($error:ty),*) => {$(
        impl From<$error> for Failure {
            fn from(e: $error) -> Self {
                Self::input(e)
            }
        }
    )*};
}

exit_2!(
    crate::io::ClaimError,
    crate::scenario::ScenarioError,
    crate::model::ModelError,
    crate::io::WriteError,
    crate::plot::PlotError,
    crate::recording::RecordingError,
    crate::run::RunError,
    crate::run::PipelineError,
    crate::run::output::MergeError,
    crate::robust::SynthesisError,
    serde_json::Error
);

/// Output format of a report.
#[derive(Clone, Copy, ValueEnum)]
pub enum Format {
    /// For people.
    Text,
    /// For scripts.
    Json,
}

/// Prints a report in the chosen format.
fn print_report<J: serde::Serialize>(
    format: Format,
    text: impl FnOnce() -> String,
    json: impl FnOnce() -> J,
) -> Result<(), Failure> {
    match format {
        Format::Text => print!("{}", text()),
        Format::Json => println!("{}", serde_json::to_string_pretty(&json())?),
    }
    Ok(())
}

/// The design loop's inputs, shared by `design` and `analyze`.
#[derive(Args)]
pub struct LoopArgs {
    /// Performance weight W1(s), e.g. "(0.5s+0.5)/(s+0.01)".
    #[arg(
        long,
        default_value = "(0.5s+0.5)/(s+0.01)",
        allow_hyphen_values = true
    )]
    w1: String,
    /// Uncertainty weight W2(s), e.g. "(1.2s+1)/(s+10)".
    #[arg(long, default_value = "(1.2s+1)/(s+10)", allow_hyphen_values = true)]
    w2: String,
    /// Nominal environment E(s) = M s^2 + C s + K, e.g. "1e5" or "0.5s^2 + 50s + 1e5".
    #[arg(long, default_value = "1e5", allow_hyphen_values = true)]
    env: String,
    /// Position gain K_p of G(s) = s^2 + K_v s + K_p, in 1/s^2.
    #[arg(long, default_value_t = 1600.0, allow_hyphen_values = true)]
    kp: f64,
    /// Velocity gain K_v of G(s), in 1/s.
    #[arg(long, default_value_t = 80.0, allow_hyphen_values = true)]
    kv: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Write the paper's Figs. 2-5 (SVG and PNG) and design.rrd into this folder.
    #[arg(long, value_name = "DIR")]
    plots: Option<std::path::PathBuf>,
    /// Write the recording of the design's frequency responses for the rerun viewer here.
    #[arg(long, value_name = "FILE")]
    rrd: Option<std::path::PathBuf>,
}

fn parse_arg(name: &str, text: &str) -> Result<Tf, Failure> {
    parse_tf(text)
        .map_err(|e| Failure::input(format!("--{name} {}: {}", e.quoted(), e.at_column())))
}

fn stable_weight(name: &str, text: &str) -> Result<Tf, Failure> {
    let w = parse_arg(name, text)?;
    if w.is_zero() || !w.is_stable() || !w.is_proper() {
        return Err(Failure::input(format!(
            "--{name} \"{text}\": a weight must be nonzero, stable and proper, got {w}"
        )));
    }
    Ok(w)
}

impl LoopArgs {
    /// The weights, nominal environment and target dynamics the flags give.
    fn inputs(&self) -> Result<Inputs, Failure> {
        let w1 = stable_weight("w1", &self.w1)?;
        let w2 = stable_weight("w2", &self.w2)?;
        let env_tf = parse_arg("env", &self.env)?;
        let env = Environment::from_tf(&env_tf)
            .map_err(|e| Failure::input(format!("--env \"{}\": {e}", self.env)))?;
        let g = TargetDynamics {
            kp: self.kp,
            kv: self.kv,
        };
        g.validate()
            .map_err(|e| Failure::input(format!("--kp {} --kv {}: {e}", self.kp, self.kv)))?;
        Ok(Inputs { w1, w2, env, g })
    }

    /// Writes the figures and the recording of the loop with compensator `h`, as asked.
    fn write_plots(&self, inputs: &Inputs, h: &Tf) -> Result<(), Failure> {
        let loop_ = crate::robust::Sensitivities::new(&inputs.env.tf(), &inputs.g.tf(), h);
        let mut rrd = self.rrd.clone();
        if let Some(dir) = &self.plots {
            let weights = Some((&inputs.w1, &inputs.w2));
            let figures = crate::plot::design_figures(&loop_, weights, "H(jw)");
            for p in crate::plot::write_figures(&figures, dir)? {
                eprintln!("wrote {}", p.display());
            }
            rrd = rrd.or_else(|| Some(dir.join("design.rrd")));
        }
        if let Some(file) = rrd {
            crate::recording::record_design(&file, "design", &loop_, &inputs.w1, &inputs.w2)?;
            eprintln!("wrote {}", file.display());
        }
        Ok(())
    }
}

/// How the commands plan a scenario: with its own controller, or with a library
/// controller in its place ([`main_with`]).
#[derive(Clone, Copy)]
pub struct Planner<'a> {
    controller: Option<&'a Custom>,
}

impl Planner<'_> {
    /// Loads and plans a scenario, with the seed overridden when given.
    fn plan(self, path: &Path, seed: Option<u64>) -> Result<Plan, Failure> {
        let mut loaded = crate::scenario::load(path)?;
        if let Some(seed) = seed {
            loaded.scenario.monte_carlo.seed = seed;
        }
        Ok(self.apply(Plan::new(loaded)?))
    }

    /// `plan` with the library controller in place of its own, when there is one.
    fn apply(self, plan: Plan) -> Plan {
        match self.controller {
            Some(c) => plan.with_controller(ControllerKind::Custom(c.clone())),
            None => plan,
        }
    }
}
