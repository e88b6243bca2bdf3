//! `testbench analyze`: a given `H(s)`, or a scenario's design, in the nominal loop, with
//! the stiffness and damping envelopes of the continuous and sampled-data loops.

use super::design::verdict;
use super::{parse_arg, print_report, stable_weight, Failure, LoopArgs, Planner};
use crate::lti::{Method, Tf};
use crate::report::{self, Inputs};
use crate::robust::envelope::{SearchRanges, Theory};
use crate::robust::sampled::{Sampling, SensorLag};
use crate::robust::Analysis;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `testbench analyze`.
#[derive(Args)]
pub struct AnalyzeArgs {
    /// A scenario: analyse its design, nominal environment and controller sampling over
    /// the same ranges `run` searches (the other flags are then ignored, but --format and
    /// --plots).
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

/// What is analysed: the loop's inputs, `H`, the theory and the ranges searched.
type Subject = (Inputs, Tf, Theory, SearchRanges);

/// A scenario's design: its weights (or the flags' when `H` was given), nominal, `H`,
/// sampling, and the ranges `run` searches.
fn from_scenario(
    args: &AnalyzeArgs,
    path: &std::path::Path,
    planner: Planner,
) -> Result<Subject, Failure> {
    let p = planner.plan(path, None)?;
    let (w1, w2) = match p.weights() {
        Some(w) => w.clone(),
        None => (
            stable_weight("w1", &args.loop_.w1)?,
            stable_weight("w2", &args.loop_.w2)?,
        ),
    };
    let (Some(control), Some(theory)) = (p.control(), p.theory()) else {
        return Err(Failure::input(format!(
            "{}: analyze needs the paper's controller (TargetDynamics): the linear theory does not model {}",
            path.display(),
            p.controller.describe()
        )));
    };
    let inputs = Inputs {
        w1,
        w2,
        env: p.nominal,
        g: control.target,
    };
    let ranges = p.search_ranges();
    Ok((inputs, control.compensator.clone(), theory.clone(), ranges))
}

/// `H` from the flags, sampled at `--control-rate`.
fn from_flags(args: &AnalyzeArgs) -> Result<Subject, Failure> {
    let inputs = args.loop_.inputs()?;
    let text = args.h.clone().unwrap_or_default();
    let h = parse_arg("h", &text)?;
    if !h.is_proper() {
        return Err(Failure::input(format!(
            "--h \"{text}\": the compensator must be proper, got {h}"
        )));
    }
    if !(args.control_rate.is_finite() && args.control_rate > 0.0) {
        return Err(Failure::input(format!(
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
            method: Method::Tustin { prewarp: None },
            delay: args.delay,
            sensor: SensorLag::IDEAL,
            // no arm: the tool follows the commanded acceleration, as in the paper
            arm_mass: f64::INFINITY,
        },
    };
    let k = inputs.env.stiffness;
    let c = inputs.env.damping;
    let ranges = SearchRanges::around(&inputs.env, (k, k), (c, c));
    Ok((inputs, h, theory, ranges))
}

/// Runs the command.
pub fn analyze(args: &AnalyzeArgs, planner: Planner) -> Result<u8, Failure> {
    let (inputs, h, theory, ranges) = match &args.scenario {
        Some(path) => from_scenario(args, path, planner)?,
        None => from_flags(args)?,
    };
    let a = Analysis::new(&h, &inputs.w1, &inputs.w2, &inputs.env, &inputs.g);
    let stiffness = theory.stiffness_envelope(ranges.stiffness);
    let damping = theory.damping_envelope(ranges.damping);
    print_report(
        args.loop_.format,
        || {
            report::analysis_text_report(&a, &inputs)
                + &report::envelope_text(&stiffness, &damping, &theory.sampling, &ranges)
        },
        || {
            let mut v = report::analysis_json_report(&a, &inputs);
            v["envelope"] = serde_json::json!({"stiffness": stiffness, "damping": damping,
                "search": ranges,
                "control_rate": 1.0 / theory.sampling.period, "delay": theory.sampling.delay});
            v
        },
    )?;
    args.loop_.write_plots(&inputs, &h)?;
    Ok(verdict(&a))
}
