//! The `testbench` command line: parses arguments, calls the library, maps errors to exit
//! codes (0: all good, 1: a verdict failed, 2: bad input or I/O error).

use clap::{Args, Parser, Subcommand, ValueEnum};

/// mimalloc: Rapier allocates and frees its solver buffers every step, and glibc's
/// allocator took a fifth of a step's instructions (docs/performance.md).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;
use std::path::PathBuf;
use std::process::ExitCode;
use testbench::lti::{parse_tf, Tf};
use testbench::report::{self, Inputs};
use testbench::robust::{synthesize, Analysis, Environment, Route, Sensitivities, TargetDynamics};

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
    Design(DesignArgs),
    /// Analyse a given force compensator H(s) in the nominal loop.
    Analyze(AnalyzeArgs),
    /// Load a URDF and print its chain, tool pose, Jacobian, mass matrix and bias forces.
    Arm(ArmArgs),
    /// Run a scenario's Monte-Carlo cases and judge each against its thresholds.
    Run(RunArgs),
    /// Validate a scenario without running it, and print what it resolves to.
    Check(CheckArgs),
    /// Combine the partial results of `run --shard K/N` into one run's results.
    Merge(MergeArgs),
    /// Time a scenario's cases on one thread and on all threads (nothing is written).
    Bench(BenchArgs),
}

#[derive(Args)]
struct BenchArgs {
    /// The scenario file (RON).
    scenario: PathBuf,
    /// Number of cases (default: the scenario's).
    #[arg(long)]
    cases: Option<usize>,
    /// The most threads to time (default: all cores); one thread is always timed too.
    #[arg(long)]
    threads: Option<usize>,
    /// Repetitions per thread count (the report gives medians).
    #[arg(long, default_value_t = 3)]
    reps: usize,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

#[derive(Args)]
struct MergeArgs {
    /// The shards' output folders (each holds shard.ron, or one subfolder that does).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output folder; results go to DIR/<scenario name>/.
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    /// No summary table.
    #[arg(long)]
    quiet: bool,
}

#[derive(Args)]
struct RunArgs {
    /// The scenario file (RON).
    scenario: PathBuf,
    /// Number of cases (default: the scenario's).
    #[arg(long)]
    cases: Option<usize>,
    /// Run only case I (reproduces row I of cases.csv).
    #[arg(long, value_name = "I")]
    case: Option<usize>,
    /// Run only the cases i with i mod N = K, and leave shard.ron for `testbench merge`.
    #[arg(long, value_name = "K/N", conflicts_with = "case")]
    shard: Option<testbench::run::Shard>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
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
    #[arg(long, value_name = "K")]
    decimate: Option<usize>,
    /// Stream the recording live to a running rerun viewer as well (default URL: the
    /// viewer's own, rerun+http://127.0.0.1:9876/proxy).
    #[arg(long, value_name = "URL", num_args = 0..=1,
          default_missing_value = testbench::recording::DEFAULT_CONNECT_URL)]
    connect: Option<String>,
}

#[derive(Args)]
struct CheckArgs {
    /// The scenario file (RON).
    scenario: PathBuf,
}

#[derive(Args)]
struct ArmArgs {
    /// The URDF file.
    urdf: PathBuf,
    /// The tool link (default: the last link of the chain).
    #[arg(long)]
    tool: Option<String>,
    /// Joint positions, one per movable joint in URDF order (rad or m); default zeros.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    q: Option<Vec<f64>>,
    /// Joint velocities, same order; default zeros.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    qd: Option<Vec<f64>>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

#[derive(Args)]
struct LoopArgs {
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
    format: Format,
    /// Write the paper's Figs. 2-5 (SVG and PNG) and design.rrd into this folder.
    #[arg(long, value_name = "DIR")]
    plots: Option<PathBuf>,
    /// Write the recording of the design's frequency responses for the rerun viewer here.
    #[arg(long, value_name = "FILE")]
    rrd: Option<PathBuf>,
}

#[derive(Args)]
struct DesignArgs {
    #[command(flatten)]
    loop_: LoopArgs,
    /// Roll-off time constant tau of Q1 = Q/(tau s + 1)^k, in seconds (eq 33).
    #[arg(long, default_value_t = 0.001, allow_hyphen_values = true)]
    tau: f64,
    /// Reproduce the paper's simplification: cancel near pole-zero pairs of U1 (and of Q)
    /// before interpolating, as eq 32 does. The default is the exact optimum.
    #[arg(long)]
    paper_route: bool,
    /// Relative distance under which --paper-route cancels a pole-zero pair.
    #[arg(long, default_value_t = 0.02, requires = "paper_route")]
    cancel_tol: f64,
}

#[derive(Args)]
struct AnalyzeArgs {
    /// A scenario: analyse its design, nominal environment and controller sampling over
    /// its parameter ranges (the other flags are then ignored, but --format and --plots).
    scenario: Option<PathBuf>,
    /// The force compensator H(s), e.g. "2.79*(s+40)^2(s+10)(s+1.38)/((s+1527)(s+475)(s+2.28)(s-0.0113))".
    #[arg(long, allow_hyphen_values = true, required_unless_present = "scenario")]
    h: Option<String>,
    #[command(flatten)]
    loop_: LoopArgs,
    /// Control rate for the sampled-data analysis, Hz (default 1000).
    #[arg(long, default_value_t = 1000.0)]
    control_rate: f64,
    /// One control period of delay in the sampled-data analysis.
    #[arg(long)]
    delay: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Text,
    Json,
}

/// An error for the user: the message, and the exit code it maps to.
struct Failure {
    message: String,
    code: u8,
}

fn bad_input(message: String) -> Failure {
    Failure { message, code: 2 }
}

fn parse_arg(name: &str, text: &str) -> Result<Tf, Failure> {
    parse_tf(text).map_err(|e| {
        bad_input(format!(
            "--{name} \"{text}\": {} at column {}",
            e.message,
            e.position + 1
        ))
    })
}

fn stable_weight(name: &str, text: &str) -> Result<Tf, Failure> {
    let w = parse_arg(name, text)?;
    if w.is_zero() || !w.is_stable() || !w.is_proper() {
        return Err(bad_input(format!(
            "--{name} \"{text}\": a weight must be nonzero, stable and proper, got {w}"
        )));
    }
    Ok(w)
}

fn loop_inputs(a: &LoopArgs) -> Result<Inputs, Failure> {
    let w1 = stable_weight("w1", &a.w1)?;
    let w2 = stable_weight("w2", &a.w2)?;
    let env_tf = parse_arg("env", &a.env)?;
    let env = Environment::from_tf(&env_tf)
        .map_err(|e| bad_input(format!("--env \"{}\": {e}", a.env)))?;
    let g = TargetDynamics { kp: a.kp, kv: a.kv };
    g.validate()
        .map_err(|e| bad_input(format!("--kp {} --kv {}: {e}", a.kp, a.kv)))?;
    Ok(Inputs { w1, w2, env, g })
}

fn write_plots(a: &LoopArgs, inputs: &Inputs, h: &Tf) -> Result<(), Failure> {
    let loop_ = Sensitivities::new(&inputs.env.tf(), &inputs.g.tf(), h);
    let mut rrd = a.rrd.clone();
    if let Some(dir) = &a.plots {
        let figures = testbench::plots::design_figures(&loop_, &inputs.w1, &inputs.w2, "H(jw)");
        let written = testbench::plots::write_figures(&figures, dir).map_err(bad_input)?;
        for p in written {
            eprintln!("wrote {}", p.display());
        }
        rrd = rrd.or_else(|| Some(dir.join("design.rrd")));
    }
    if let Some(file) = rrd {
        testbench::recording::record_design(&file, "design", &loop_, &inputs.w1, &inputs.w2)
            .map_err(bad_input)?;
        eprintln!("wrote {}", file.display());
    }
    Ok(())
}

/// Exit code of a report: 1 when the nominal loop is unstable or a force condition fails.
fn verdict(a: &Analysis) -> u8 {
    let force_ok = a.conditions.rows().iter().all(|r| r.pass || !r.force);
    if a.stable && force_ok {
        0
    } else {
        1
    }
}

fn design(args: &DesignArgs) -> Result<u8, Failure> {
    let inputs = loop_inputs(&args.loop_)?;
    let route = if args.paper_route {
        Route::Paper {
            cancel_tol: args.cancel_tol,
        }
    } else {
        Route::Exact
    };
    let problem = testbench::robust::Problem {
        w1: inputs.w1.clone(),
        w2: inputs.w2.clone(),
        env: inputs.env,
        g: inputs.g,
        tau: args.tau,
    };
    let d = synthesize(&problem, route).map_err(|e| bad_input(e.to_string()))?;
    match args.loop_.format {
        Format::Text => print!("{}", report::design_text(&d, &inputs)),
        Format::Json => println!(
            "{}",
            serde_json::to_string_pretty(&report::design_json(&d, &inputs)).unwrap_or_default()
        ),
    }
    write_plots(&args.loop_, &inputs, &d.h)?;
    Ok(verdict(&d.analysis))
}

fn analyze(args: &AnalyzeArgs) -> Result<u8, Failure> {
    use testbench::robust::envelope::{Sampling, Theory};
    let (inputs, h, theory, ranges) = match &args.scenario {
        Some(path) => {
            let p = prepare(path, None)?;
            let (w1, w2) = match &p.design {
                Some(_) => match &p.loaded.scenario.controller.compensator {
                    testbench::scenario::CompensatorSpec::Synthesize { w1, w2, .. } => {
                        (parse_arg("w1", w1)?, parse_arg("w2", w2)?)
                    }
                    _ => unreachable!("a design comes from Synthesize"),
                },
                None => (
                    stable_weight("w1", &args.loop_.w1)?,
                    stable_weight("w2", &args.loop_.w2)?,
                ),
            };
            let inputs = Inputs {
                w1,
                w2,
                env: p.nominal,
                g: p.target,
            };
            let wide = |c: f64, r: (f64, f64), floor: f64| {
                if r.1 > r.0 {
                    (r.0.min(c), r.1.max(c))
                } else {
                    ((c * 1e-3).max(floor), (c * 1e3).max(1e3))
                }
            };
            let ranges = (
                wide(p.nominal.stiffness, p.params[0].1.range(), 0.0),
                wide(p.nominal.damping, p.params[1].1.range(), 0.0),
            );
            (inputs, p.compensator.clone(), p.theory.clone(), ranges)
        }
        None => {
            let inputs = loop_inputs(&args.loop_)?;
            let text = args.h.clone().unwrap_or_default();
            let h = parse_arg("h", &text)?;
            if !h.is_proper() {
                return Err(bad_input(format!(
                    "--h \"{text}\": the compensator must be proper, got {h}"
                )));
            }
            if !(args.control_rate.is_finite() && args.control_rate > 0.0) {
                return Err(bad_input(format!(
                    "--control-rate {}: expected a positive rate in Hz",
                    args.control_rate
                )));
            }
            let theory = Theory {
                nominal: inputs.env,
                g: inputs.g,
                h: h.clone(),
                w2: Some(inputs.w2.clone()),
                sampling: Sampling {
                    period: 1.0 / args.control_rate,
                    method: testbench::lti::Method::Tustin { prewarp: None },
                    delay: args.delay,
                },
            };
            let k = inputs.env.stiffness;
            let c_max =
                (2.0 * (k * inputs.env.mass.max(1e-3)).sqrt()).max(inputs.env.damping) * 1e3;
            (inputs, h, theory, ((k * 1e-3, k * 1e3), (0.0, c_max)))
        }
    };
    let a = Analysis::new(&h, &inputs.w1, &inputs.w2, &inputs.env, &inputs.g);
    let envelopes = (
        theory.stiffness_envelope(ranges.0),
        theory.damping_envelope(ranges.1),
    );
    match args.loop_.format {
        Format::Text => {
            print!("{}", report::analysis_text_report(&a, &inputs));
            print!(
                "{}",
                report::envelope_text(&envelopes.0, &envelopes.1, &theory.sampling, ranges)
            );
        }
        Format::Json => {
            let mut v = report::analysis_json_report(&a, &inputs);
            v["envelope"] = serde_json::json!({"stiffness": envelopes.0, "damping": envelopes.1,
                "search": {"stiffness": [ranges.0 .0, ranges.0 .1], "damping": [ranges.1 .0, ranges.1 .1]},
                "control_rate": 1.0 / theory.sampling.period, "delay": theory.sampling.delay});
            println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
        }
    }
    write_plots(&args.loop_, &inputs, &h)?;
    Ok(verdict(&a))
}

fn arm(args: &ArmArgs) -> Result<u8, Failure> {
    let arm = testbench::model::Arm::from_urdf_file(&args.urdf, args.tool.as_deref())
        .map_err(|e| bad_input(e.to_string()))?;
    let n = arm.dof();
    let vector = |name: &str, v: &Option<Vec<f64>>| -> Result<Vec<f64>, Failure> {
        match v {
            None => Ok(vec![0.0; n]),
            Some(v) if v.len() == n && v.iter().all(|x| x.is_finite()) => Ok(v.clone()),
            Some(v) => Err(bad_input(format!(
                "--{name}: expected {n} finite numbers (one per movable joint: {}), got {}",
                arm.joints
                    .iter()
                    .map(|j| j.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
                v.len()
            ))),
        }
    };
    let q = vector("q", &args.q)?;
    let qd = vector("qd", &args.qd)?;
    match args.format {
        Format::Text => print!("{}", testbench::arm_report::arm_text(&arm, &q, &qd)),
        Format::Json => println!(
            "{}",
            serde_json::to_string_pretty(&testbench::arm_report::arm_json(&arm, &q, &qd))
                .unwrap_or_default()
        ),
    }
    Ok(0)
}

fn prepare(path: &std::path::Path, seed: Option<u64>) -> Result<testbench::run::Prepared, Failure> {
    let mut loaded = testbench::scenario::load(path).map_err(|e| bad_input(e.to_string()))?;
    if let Some(seed) = seed {
        loaded.scenario.monte_carlo.seed = seed;
    }
    testbench::run::Prepared::new(loaded).map_err(|e| bad_input(e.to_string()))
}

fn run(args: &RunArgs) -> Result<u8, Failure> {
    let mut prepared = prepare(&args.scenario, args.seed)?;
    if let Some(n) = args.cases {
        if n == 0 {
            return Err(bad_input("--cases: expected at least one case".into()));
        }
        prepared.cases = n;
    }
    if let Some(i) = args.case {
        if i >= prepared.cases {
            return Err(bad_input(format!(
                "--case {i}: the scenario has cases 0 to {}",
                prepared.cases - 1
            )));
        }
    }
    if args.threads == Some(0) {
        return Err(bad_input("--threads: expected at least one thread".into()));
    }
    let dir = args.out.join(&prepared.loaded.scenario.name);
    let case_timeout = match args.case_timeout {
        None => None,
        Some(t) if t.is_finite() && t > 0.0 => Some(std::time::Duration::from_secs_f64(t)),
        Some(t) => {
            return Err(bad_input(format!(
                "--case-timeout {t}: expected a positive number of seconds"
            )))
        }
    };
    // Ctrl-C: finish cleanly with the cases done so far; a second Ctrl-C quits at once
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flag = stop.clone();
    let _ = ctrlc::set_handler(move || {
        if flag.swap(true, std::sync::atomic::Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("\ninterrupted: writing the cases finished so far (Ctrl-C again to quit now)");
    });
    let record = &prepared.loaded.scenario.record;
    let selection = match &args.record {
        None => record.cases.clone(),
        Some(text) => ron::from_str::<testbench::scenario::RecordCases>(text).map_err(|e| {
            bad_input(format!(
                "--record \"{text}\": {e}; expected Worst(N), All, Cases([I, ...]) or None"
            ))
        })?,
    };
    if args.decimate == Some(0) {
        return Err(bad_input("--decimate: expected at least 1".into()));
    }
    let decimate = args.decimate.or(record.decimate.map(|d| d.0));
    let target = testbench::recording::RecordTarget {
        file: dir.join("recording.rrd"),
        connect: args.connect.clone(),
    };
    let recorder = testbench::recording::Recorder::open(&prepared, &selection, decimate, &target)
        .map_err(bad_input)?;
    let options = testbench::run::RunOptions {
        recorder: recorder.clone(),
        shard: args.shard,
        stop: Some(stop.clone()),
        case_timeout,
        only_case: args.case,
        threads: args.threads,
        traces: args.traces.then(|| dir.join("traces")),
        quiet: args.quiet,
    };
    let results = prepared.run(&options).map_err(bad_input)?;
    let info = testbench::run::RunInfo {
        command_line: std::env::args().collect(),
        threads: args.threads.unwrap_or_else(rayon::current_num_threads),
        interrupted: stop.load(std::sync::atomic::Ordering::SeqCst),
    };
    let robustness = testbench::run::Robustness::new(&prepared, &results);
    testbench::run::write_results(&prepared, &results, &info, &robustness, &dir)
        .map_err(bad_input)?;
    if let Some(shard) = args.shard {
        let partial = testbench::run::Partial {
            shard,
            scenario_path: prepared.loaded.path.clone(),
            scenario_text: prepared.loaded.text.clone(),
            seed: prepared.loaded.scenario.monte_carlo.seed,
            cases: prepared.cases,
            interrupted: info.interrupted,
            results: results.clone(),
        };
        testbench::run::write_partial(&dir, &partial).map_err(bad_input)?;
    }
    let figures = testbench::run::figures(&prepared, &results);
    testbench::plots::write_figures(&figures, &dir.join("plots")).map_err(bad_input)?;
    drop(options);
    let recording = match recorder {
        Some(r) => Some(
            r.finish(&prepared, &results, args.threads, Some(stop.clone()))
                .map_err(bad_input)?,
        ),
        None => None,
    };
    if !args.quiet {
        print!(
            "{}",
            testbench::run::summary_table(&prepared, &results, &robustness)
        );
        println!("results in {}", dir.display());
        if let Some(r) = recording {
            println!("recording: rerun {}", r.display());
        }
    }
    Ok(run_code(info.interrupted, &results))
}

/// The exit code of a run's results: 130 when interrupted, 1 when a case failed.
fn run_code(interrupted: bool, results: &[testbench::run::CaseResult]) -> u8 {
    if interrupted {
        130
    } else if results.iter().all(|r| r.passed()) {
        0
    } else {
        1
    }
}

fn merge(args: &MergeArgs) -> Result<u8, Failure> {
    let (prepared, results, interrupted) = testbench::run::merge(&args.dirs).map_err(bad_input)?;
    let dir = args.out.join(&prepared.loaded.scenario.name);
    let info = testbench::run::RunInfo {
        command_line: std::env::args().collect(),
        threads: rayon::current_num_threads(),
        interrupted,
    };
    let robustness = testbench::run::Robustness::new(&prepared, &results);
    testbench::run::write_results(&prepared, &results, &info, &robustness, &dir)
        .map_err(bad_input)?;
    let figures = testbench::run::figures(&prepared, &results);
    testbench::plots::write_figures(&figures, &dir.join("plots")).map_err(bad_input)?;
    if !args.quiet {
        print!(
            "{}",
            testbench::run::summary_table(&prepared, &results, &robustness)
        );
        println!("merged {} shards into {}", args.dirs.len(), dir.display());
    }
    Ok(run_code(interrupted, &results))
}

fn bench(args: &BenchArgs) -> Result<u8, Failure> {
    let mut prepared = prepare(&args.scenario, None)?;
    match args.cases {
        Some(0) => return Err(bad_input("--cases: expected at least one case".into())),
        Some(n) => prepared.cases = n,
        None => {}
    }
    let all = match args.threads {
        Some(0) => return Err(bad_input("--threads: expected at least one thread".into())),
        Some(t) => t,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let threads: Vec<usize> = if all > 1 { vec![1, all] } else { vec![1] };
    let report = testbench::bench::bench(&prepared, &threads, args.reps).map_err(bad_input)?;
    match args.format {
        Format::Text => print!("{}", testbench::bench::text(&report)),
        Format::Json => println!(
            "{}",
            serde_json::to_string_pretty(&report).unwrap_or_default()
        ),
    }
    Ok(0)
}

fn check(args: &CheckArgs) -> Result<u8, Failure> {
    let p = prepare(&args.scenario, None)?;
    print!("{}", testbench::run::describe(&p));
    Ok(0)
}

fn main() -> ExitCode {
    // A panic inside a case is caught at the case boundary and reported in its results;
    // anywhere else it is a bug, reported on one line (never a "panicked at" trace).
    std::panic::set_hook(Box::new(|info| {
        if !testbench::run::in_case() {
            let msg = info
                .payload()
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| info.payload().downcast_ref::<String>().cloned())
                .unwrap_or_default();
            let at = info
                .location()
                .map(|l| format!(" ({}:{})", l.file(), l.line()))
                .unwrap_or_default();
            eprintln!("testbench: internal error: {msg}{at}");
        }
    }));
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Design(a) => design(a),
        Command::Analyze(a) => analyze(a),
        Command::Arm(a) => arm(a),
        Command::Run(a) => run(a),
        Command::Check(a) => check(a),
        Command::Merge(a) => merge(a),
        Command::Bench(a) => bench(a),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
