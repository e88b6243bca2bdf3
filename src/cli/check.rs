//! `testbench check`: validate a scenario without running it, and print what it resolves
//! to.

use super::{Failure, Planner};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `testbench check`.
#[derive(Args)]
pub struct CheckArgs {
    /// The scenario file (RON).
    scenario: PathBuf,
}

/// Runs the command.
pub fn check(args: &CheckArgs, planner: Planner) -> Result<u8, Failure> {
    let p = planner.plan(&args.scenario, None)?;
    print!("{}", crate::report::describe(&p));
    Ok(0)
}
