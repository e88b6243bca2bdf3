//! `testbench merge`: combine the partial results of `run --shard K/N` into the files one
//! run of every case writes.

use super::{Failure, Planner};
use crate::run::output::merge as merge_shards;
use crate::run::{pipeline, Cases, RunOptions, Settings};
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
pub fn merge(args: &MergeArgs, planner: Planner) -> Result<u8, Failure> {
    let mut shards = merge_shards(&args.dirs)?;
    for shard in &shards.interrupted_shards {
        eprintln!(
            "{shard} was interrupted: the cases it finished are merged, the rest are missing"
        );
    }
    let plan = planner.apply(shards.plan.clone());
    let dir = args.out.join(&plan.loaded.scenario.name);
    if dir.join(crate::run::output::PARTIAL_FILE).exists() {
        return Err(Failure::input(format!(
            "--out {}: {} holds a shard's partial result, which the merged run would replace; give another --out",
            args.out.display(),
            dir.display()
        )));
    }
    let ran = super::into_folder(&dir, &super::run::RUN_FILES, |staging| {
        let settings = Settings {
            options: &RunOptions::default(),
            dir: staging,
            verify_step: !args.no_verify_step,
            command_line: std::env::args().collect(),
        };
        Ok(pipeline::run(&plan, Cases::Merge(&mut shards), &settings)?)
    })?;
    if !args.quiet {
        print!("{}", ran.table);
        println!("merged {} shards into {}", args.dirs.len(), dir.display());
    }
    Ok(ran.status.code())
}
