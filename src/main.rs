//! The `testbench` command line ([`testbench::cli`]).

use std::process::ExitCode;

/// mimalloc: Rapier allocates and frees its solver buffers every step, and glibc's
/// allocator took a fifth of a step's instructions (docs/performance.md).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    testbench::cli::main()
}
