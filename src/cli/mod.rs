//! The commands of the `testbench` binary, one module each, and the one place where an
//! error becomes a message and an exit code (0: all good, 1: a verdict failed, 2: bad
//! input or an I/O error, 130: interrupted).

pub mod analyze;
pub mod arm;
pub mod bench;
pub mod check;
pub mod cover;
pub mod design;
pub mod merge;
mod outputs;
mod progress;
pub mod run;

use clap::{Args, ValueEnum};
use std::path::Path;
use testbench::lti::{parse_tf, Tf};
use testbench::report::Inputs;
use testbench::robust::{Environment, TargetDynamics};
use testbench::run::Plan;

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
    testbench::scenario::ScenarioError,
    testbench::model::ModelError,
    testbench::io::WriteError,
    testbench::plot::PlotError,
    testbench::recording::RecordingError,
    testbench::run::RunError,
    testbench::run::output::MergeError,
    testbench::robust::SynthesisError,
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
    parse_tf(text).map_err(|e| Failure::input(format!("--{name} \"{text}\": {}", e.at_column())))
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
        let loop_ = testbench::robust::Sensitivities::new(&inputs.env.tf(), &inputs.g.tf(), h);
        let mut rrd = self.rrd.clone();
        if let Some(dir) = &self.plots {
            let weights = Some((&inputs.w1, &inputs.w2));
            let figures = testbench::plot::design_figures(&loop_, weights, "H(jw)");
            for p in testbench::plot::write_figures(&figures, dir)? {
                eprintln!("wrote {}", p.display());
            }
            rrd = rrd.or_else(|| Some(dir.join("design.rrd")));
        }
        if let Some(file) = rrd {
            testbench::recording::record_design(&file, "design", &loop_, &inputs.w1, &inputs.w2)?;
            eprintln!("wrote {}", file.display());
        }
        Ok(())
    }
}

/// Loads and plans a scenario, with the seed overridden when given.
fn plan(path: &Path, seed: Option<u64>) -> Result<Plan, Failure> {
    let mut loaded = testbench::scenario::load(path)?;
    if let Some(seed) = seed {
        loaded.scenario.monte_carlo.seed = seed;
    }
    Ok(Plan::new(loaded)?)
}
