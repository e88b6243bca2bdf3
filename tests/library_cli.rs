//! A controller written against the library gets testbench's own command line
//! (`testbench::cli::main_with`, `examples/rust_controller.rs`): `run` with its controller
//! in place of the scenario's writes the same output files as the binary does for any
//! controller, judges the cases, and checks the step. One test: the command line's
//! interrupt handler and panic hook are the process's.

#[allow(dead_code)] // its main is the example's, not the test's
#[path = "../examples/rust_controller.rs"]
mod rust_controller;

use std::process::ExitCode;

#[test]
fn a_library_controller_runs_under_testbenchs_command_line() {
    let out = std::env::temp_dir().join(format!("testbench-library-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let code = testbench::cli::run_from(
        [
            "rust_controller",
            "run",
            "scenarios/python_force_pi.ron",
            "--cases",
            "4",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
        Some(rust_controller::controller()),
    );
    assert_eq!(code, ExitCode::SUCCESS);
    let dir = out.join("python_force_pi");
    for file in ["cases.csv", "junit.xml", "summary.json", "recording.rrd"] {
        assert!(dir.join(file).is_file(), "{file}");
    }
    let summary = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    assert!(summary.contains("ForcePi, Rust (in process)"), "{summary}");
    assert!(
        summary.contains("\"step_check\""),
        "the step check ran: {summary}"
    );
    let cases = std::fs::read_to_string(dir.join("cases.csv")).unwrap();
    assert_eq!(cases.lines().count(), 5, "{cases}");
    // no program was started: there is no controller log
    assert!(!dir.join("controller_logs").exists());
    std::fs::remove_dir_all(&out).unwrap();
}
