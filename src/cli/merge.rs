//! `testbench merge`: combine the partial results of `run --shard K/N` into the files one
//! run of every case writes.

use super::{outputs, Failure};
use crate::run::output::{merge as merge_shards, ResultFiles, RunInfo};
use crate::run::{RunOptions, StepCheck};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `testbench merge`.
#[derive(Args)]
pub struct MergeArgs {
    /// The shards' output folders (each holds shard.ron, or one subfolder that does).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output folder; results go to DIR/<scenario name>/.
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    /// No summary table.
    #[arg(long)]
    quiet: bool,
    /// Do not check the physics step on the merged run's worst cases (as `run` does).
    #[arg(long)]
    no_verify_step: bool,
}

/// Runs the command.
pub fn merge(args: &MergeArgs) -> Result<u8, Failure> {
    let mut shards = merge_shards(&args.dirs)?;
    let interrupted = shards.interrupted;
    let dir = args.out.join(&shards.plan.loaded.scenario.name);
    let info = RunInfo {
        command_line: std::env::args().collect(),
        threads: rayon::current_num_threads(),
        interrupted,
    };
    let mut files = ResultFiles::create(&shards.plan, shards.plan.cases, &dir, None)?;
    shards.cases(&mut |r| files.add(&r))?;
    let plan = &shards.plan;
    let check = if interrupted {
        StepCheck::skipped("a shard was interrupted")
    } else if args.no_verify_step {
        StepCheck::skipped("--no-verify-step")
    } else if !plan.loaded.scenario.step_check.enabled {
        StepCheck::skipped("step_check.enabled is false")
    } else {
        StepCheck::run(plan, files.tally(), &RunOptions::default())?
            .unwrap_or_else(|| StepCheck::skipped("the run was interrupted"))
    };
    let (tally, table, _) = outputs::finish(plan, files, &info, &check, &dir)?;
    if !args.quiet {
        print!("{table}");
        println!("merged {} shards into {}", args.dirs.len(), dir.display());
    }
    Ok(outputs::exit_code(interrupted, &tally, &check))
}
