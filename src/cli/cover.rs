//! `testbench cover`: the smallest uncertainty weight `W2` of a given order that covers a
//! scenario's environment box, and whether any compensator can meet robust performance
//! for it.

use super::Failure;
use crate::report::cover::CoverReport;
use crate::robust::cover::{cover as fit, performance_limit};
use crate::robust::synthesize;
use crate::run::CoverRequest;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `testbench cover`.
#[derive(Args)]
pub struct CoverArgs {
    /// The scenario file (RON): its stiffness, damping and mass ranges make the box.
    scenario: PathBuf,
    /// Order of the weight (default: the scenario's Cover, else 2).
    #[arg(long, value_parser = clap::value_parser!(u64).range(0..=6))]
    order: Option<u64>,
    /// Factor by which the weight stays above the box's relative error, >= 1 (default:
    /// the scenario's Cover, else 1).
    #[arg(long)]
    margin: Option<f64>,
}

/// Runs the command: 0 when the cover's design meets robust performance (or the scenario
/// does not synthesise), 1 when it does not or cannot.
pub fn cover(args: &CoverArgs) -> Result<u8, Failure> {
    let loaded = crate::scenario::load(&args.scenario)?;
    let order = args.order.map(|n| n as usize);
    let request = CoverRequest::new(&loaded, order, args.margin)?;
    let u = &request.uncertainty;
    let c = fit(u, request.order, request.margin)
        .map_err(|e| Failure::input(format!("{}: {e}", args.scenario.display())))?;
    let performance = request
        .synthesis
        .as_ref()
        .map(|syn| (&syn.w1, performance_limit(u, &syn.w1)));
    let design = request.synthesis.as_ref().map(|syn| {
        let problem = syn.problem(c.w2.clone(), u.nominal, request.target);
        synthesize(&problem, syn.route)
    });
    let report = CoverReport {
        uncertainty: u,
        cover: &c,
        performance,
        design: design.as_ref(),
    };
    print!("{}", report.text());
    Ok(if report.holds() { 0 } else { 1 })
}
