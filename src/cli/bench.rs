//! `testbench bench`: time a scenario's cases on one thread and on all threads.

use super::{print_report, Failure, Format, Planner};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `testbench bench`.
#[derive(Args)]
pub struct BenchArgs {
    /// The scenario file (RON).
    scenario: PathBuf,
    /// Number of cases (default: the scenario's).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    cases: Option<u64>,
    /// The most threads to time (default: all cores); one thread is always timed too.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    threads: Option<u64>,
    /// Repetitions per thread count (the report gives medians).
    #[arg(long, default_value_t = 3)]
    reps: usize,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

/// Runs the command.
pub fn bench(args: &BenchArgs, planner: Planner) -> Result<u8, Failure> {
    let mut p = planner.plan(&args.scenario, None)?;
    if let Some(n) = args.cases {
        p.set_cases(n as usize);
    }
    let all = match args.threads {
        Some(t) => t as usize,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let threads: Vec<usize> = if all > 1 { vec![1, all] } else { vec![1] };
    let report = crate::bench::bench(&p, &threads, args.reps)?;
    print_report(args.format, || crate::bench::text(&report), || &report)?;
    Ok(0)
}
