//! The `testbench` command line: parses arguments and hands each command to its module in
//! `cli/`, which calls the library and maps errors to exit codes.

mod cli;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// mimalloc: Rapier allocates and frees its solver buffers every step, and glibc's
/// allocator took a fifth of a step's instructions (docs/performance.md).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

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
    Design(cli::design::DesignArgs),
    /// Analyse a given force compensator H(s) in the nominal loop.
    Analyze(cli::analyze::AnalyzeArgs),
    /// Load a URDF and print its chain, tool pose, Jacobian, mass matrix and bias forces.
    Arm(cli::arm::ArmArgs),
    /// Run a scenario's Monte-Carlo cases and judge each against its thresholds.
    Run(cli::run::RunArgs),
    /// Validate a scenario without running it, and print what it resolves to.
    Check(cli::check::CheckArgs),
    /// Fit the smallest uncertainty weight W2 that covers a scenario's environment box.
    Cover(cli::cover::CoverArgs),
    /// Combine the partial results of `run --shard K/N` into one run's results.
    Merge(cli::merge::MergeArgs),
    /// Time a scenario's cases on one thread and on all threads (nothing is written).
    Bench(cli::bench::BenchArgs),
}

/// A panic inside a case is caught at the case boundary and reported in its results;
/// anywhere else it is a bug, reported on one line (never a "panicked at" trace).
fn quiet_panics() {
    std::panic::set_hook(Box::new(|info| {
        if testbench::run::in_case() {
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

fn main() -> ExitCode {
    no_transparent_huge_pages();
    quiet_panics();
    let result = match &Cli::parse().command {
        Command::Design(a) => cli::design::design(a),
        Command::Analyze(a) => cli::analyze::analyze(a),
        Command::Arm(a) => cli::arm::arm(a),
        Command::Run(a) => cli::run::run(a),
        Command::Check(a) => cli::check::check(a),
        Command::Cover(a) => cli::cover::cover(a),
        Command::Merge(a) => cli::merge::merge(a),
        Command::Bench(a) => cli::bench::bench(a),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
