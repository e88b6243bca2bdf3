//! Helpers shared by the integration tests that run the binary.

use std::process::Command;

#[allow(dead_code)] // not every test binary that includes this module needs it
pub mod rrd;

/// Runs `testbench` with `args`: exit code, stdout, stderr.
#[allow(dead_code)] // not every test binary that includes this module needs it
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

/// An empty scratch folder `testbench-<name>-<pid>` under the temporary directory.
#[allow(dead_code)] // not every test binary that includes this module needs it
pub fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("testbench-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
