//! Helpers shared by the integration tests that run the binary.

use std::process::Command;

/// Runs `testbench` with `args`: exit code, stdout, stderr.
pub fn testbench(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_testbench"))
        .args(args)
        .output()
        .expect("run testbench");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
