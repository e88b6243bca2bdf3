//! `testbench design`: synthesise `H(s)` by the modified problem (paper section 5).

use super::{print_report, Failure, LoopArgs};
use crate::report;
use crate::robust::{synthesize, Analysis, Problem, Route};
use clap::Args;

/// Arguments of `testbench design`.
#[derive(Args)]
pub struct DesignArgs {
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

/// Exit code of a report: 1 when the nominal loop is unstable or a force condition fails.
pub fn verdict(a: &Analysis) -> u8 {
    let force_ok = a.conditions.rows().iter().all(|r| r.pass || !r.force);
    u8::from(!(a.stable && force_ok))
}

/// Runs the command.
pub fn design(args: &DesignArgs) -> Result<u8, Failure> {
    let inputs = args.loop_.inputs()?;
    let route = if args.paper_route {
        Route::Paper {
            cancel_tol: args.cancel_tol,
        }
    } else {
        Route::Exact
    };
    let problem = Problem {
        w1: inputs.w1.clone(),
        w2: inputs.w2.clone(),
        env: inputs.env,
        g: inputs.g,
        tau: args.tau,
    };
    let d = synthesize(&problem, route)?;
    print_report(
        args.loop_.format,
        || report::design_text(&d, &inputs),
        || report::design_json(&d, &inputs),
    )?;
    args.loop_.write_plots(&inputs, &d.h)?;
    Ok(verdict(&d.analysis))
}
