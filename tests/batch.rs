//! The batched protocol: one program for every case of a world, each period's
//! observations in one frame. Its metrics are the per-case program's, at one thread and
//! two, on plain lists and (ignored, needs NumPy) on NumPy arrays; a batched program that
//! crashes fails the cases of its batch only.

mod common;

use common::{python_force_pi_with, run_scenario, scratch, Rows, CASE_METRICS as METRICS};
use std::path::Path;

/// The python with NumPy (`NUMPY_PYTHON`, or `python3`).
fn numpy_python() -> String {
    std::env::var("NUMPY_PYTHON").unwrap_or_else(|_| "python3".into())
}

/// python_force_pi with `python program` (a path from the repository) as its
/// controller, batched or not, in `dir/<name>/`.
fn scenario(
    dir: &Path,
    name: &str,
    (python, program): (&str, &str),
    batch: bool,
) -> std::path::PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let controller = format!(
        "controller: External(\n        command: [{python:?}, {:?}],{}\n        control_rate: 1000.0,\n    ),",
        root.join(program),
        if batch { "\n        batch: true," } else { "" }
    );
    python_force_pi_with(dir, name, &controller)
}

fn run(
    dir: &Path,
    name: &str,
    program: (&str, &str),
    batch: bool,
    threads: &str,
) -> (i32, Rows, String) {
    let s = scenario(dir, name, program, batch);
    let extra = ["--cases", "6", "--threads", threads];
    run_scenario(&s, name, &dir.join("out"), &extra)
}

/// Runs the batched `program` that misbehaves once case 1 is in contact, on two threads:
/// the run exits 1 and case 1 fails. Every case's row, and the failed ones.
fn failing_case_1(dir: &Path, name: &str, program: (&str, &str)) -> (Rows, Rows) {
    let (code, got, err) = run(dir, name, program, true, "2");
    assert_eq!(code, 1, "{err}");
    let failed: Rows = got
        .iter()
        .filter(|r| r["pass"] == "false")
        .cloned()
        .collect();
    assert!(
        failed.iter().any(|r| r["case"] == "1"),
        "case 1 fails: {got:?}"
    );
    (got, failed)
}

/// Equal to 1e-9 of the value, or of the metric's unit where the value is smaller (a
/// steady-state error of 1e-13 N is rounding either way).
fn same(a: &str, b: &str) -> bool {
    let (a, b): (f64, f64) = (a.parse().unwrap(), b.parse().unwrap());
    a == b || (a - b).abs() <= 1e-9 * b.abs().max(1.0)
}

/// The per-case program's cases, then each batched `program` at `threads`, compared.
fn same_as_per_case(d: &Path, programs: &[(&str, (&str, &str), &str)]) {
    let per_case = ("python3", "examples/controllers/force_pi.py");
    let (code, want, err) = run(d, "per_case", per_case, false, "2");
    assert_eq!(code, 0, "{err}");
    for (name, program, threads) in programs {
        let (code, got, err) = run(d, name, *program, true, threads);
        assert_eq!(code, 0, "{name}: {err}");
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(&want) {
            for m in METRICS {
                let (a, b) = (&g[m], &w[m]);
                assert!(same(a, b), "{name} case {}: {m} {a} against {b}", g["case"]);
            }
        }
    }
}

const LISTS: (&str, &str) = ("python3", "tests/controllers/batch_lists.py");

#[test]
fn a_batched_program_on_lists_gives_the_per_case_programs_metrics_at_one_and_two_threads() {
    let d = scratch("batch-lists");
    same_as_per_case(&d, &[("lists_1", LISTS, "1"), ("lists_2", LISTS, "2")]);
}

#[test]
#[ignore = "needs NumPy: NUMPY_PYTHON=<a python with numpy> (.ci/run installs it)"]
fn the_numpy_example_gives_the_per_case_programs_metrics_at_one_and_two_threads() {
    let d = scratch("batch-numpy");
    let python = numpy_python();
    let numpy = (python.as_str(), "examples/controllers/force_pi_batch.py");
    same_as_per_case(&d, &[("numpy_1", numpy, "1"), ("numpy_2", numpy, "2")]);
}

#[test]
fn a_batched_program_that_crashes_fails_the_cases_of_its_batch_only() {
    let d = scratch("batch-crash");
    let (_, sound, _) = run(&d, "sound", LISTS, true, "2");
    let crash = ("python3", "tests/controllers/batch_crash.py");
    let (got, failed) = failing_case_1(&d, "crash", crash);
    assert!(
        failed.len() < got.len(),
        "the other world's cases pass: {} of {}",
        failed.len(),
        got.len()
    );
    for r in &failed {
        assert!(
            r["reasons"].contains(
                "exited: exit code 3; its stderr ends: case 1 in contact for 0.5 s: exiting"
            ),
            "{}",
            r["reasons"]
        );
    }
    for (g, w) in got.iter().zip(&sound) {
        if g["pass"] == "true" {
            for m in METRICS {
                assert_eq!(g[m], w[m], "case {}: {m}", g["case"]);
            }
        }
    }
}

#[test]
fn a_batched_program_with_a_short_row_is_refused_by_the_client_with_the_documented_message() {
    let d = scratch("batch-wrong-size");
    let short = ("python3", "tests/controllers/batch_wrong_size.py");
    let (_, failed) = failing_case_1(&d, "short", short);
    for r in &failed {
        assert!(
            r["reasons"].contains("testbench_client: commands of the wrong size: ")
                && r["reasons"].contains(" values, expected ")
                && r["reasons"].contains("(a row per case: joints, then signals)"),
            "{}",
            r["reasons"]
        );
    }
}
