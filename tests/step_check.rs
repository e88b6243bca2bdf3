//! The run's own step check: a scenario whose verdicts depend on the physics step is
//! flagged in the table, `summary.json` and `junit.xml`, with exit code 3 and the step that
//! converges; one that converges says so; `--no-verify-step` switches it off.

use std::path::PathBuf;
use std::process::Command;

fn run(
    scenario: &str,
    extra: &[&str],
    name: &str,
) -> (Option<i32>, String, serde_json::Value, String) {
    let d: PathBuf =
        std::env::temp_dir().join(format!("testbench-step-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    let out = Command::new(env!("CARGO_BIN_EXE_testbench"))
        .args([
            "run",
            scenario,
            "--record",
            "None",
            "--out",
            d.to_str().unwrap(),
        ])
        .args(extra)
        .output()
        .unwrap();
    let folder = std::fs::read_dir(&d)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let summary =
        serde_json::from_str(&std::fs::read_to_string(folder.join("summary.json")).unwrap())
            .unwrap();
    let junit = std::fs::read_to_string(folder.join("junit.xml")).unwrap();
    std::fs::remove_dir_all(&d).unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        summary,
        junit,
    )
}

#[test]
fn a_step_too_coarse_for_its_verdicts_is_flagged_with_the_step_that_converges() {
    let (code, table, summary, junit) = run("tests/scenarios/coarse_step.ron", &[], "coarse");
    assert_eq!(code, Some(3), "{table}");
    let check = &summary["step_check"];
    assert_eq!(check["status"], "ran");
    assert_eq!(check["converged"], false);
    assert_eq!(check["dt"], 0.002);
    assert_eq!(check["fine_dt"], 0.0005);
    // the stiffest contact's impact peak moves by more than 10% of its limit
    let moved: Vec<f64> = check["cases"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|c| c["moves"].as_array().unwrap().iter())
        .filter(|m| m["metric"] == "force_peak")
        .map(|m| m["moved"].as_f64().unwrap_or(f64::INFINITY))
        .collect();
    assert!(moved.iter().any(|&m| m > 0.1), "{moved:?}");
    // a step finer again agrees with the check's: that is the step to use
    assert_eq!(check["finer"]["converged"], true);
    assert_eq!(check["finer"]["dt"], 0.000125);
    assert!(table.contains("NOT CONVERGED"), "{table}");
    assert!(table.contains("set task.dt = 5e-4"), "{table}");
    assert!(junit.contains("name=\"step_check\""), "{junit}");
    assert!(junit.contains("tests=\"7\" failures=\"7\""), "{junit}");
}

#[test]
fn no_verify_step_skips_the_check_and_keeps_the_verdicts() {
    let (code, _, summary, junit) = run(
        "tests/scenarios/coarse_step.ron",
        &["--no-verify-step"],
        "skipped",
    );
    // every case fails its probe limits; without the check that is exit 1
    assert_eq!(code, Some(1));
    assert_eq!(summary["step_check"]["status"], "skipped");
    assert_eq!(summary["step_check"]["reason"], "--no-verify-step");
    assert!(!junit.contains("step_check"));
}

#[test]
fn a_converged_step_says_so_and_leaves_junit_as_it_was() {
    let (code, table, summary, junit) = run("tests/scenarios/quick.ron", &[], "quick");
    assert_eq!(code, Some(0), "{table}");
    assert_eq!(summary["step_check"]["converged"], true);
    assert_eq!(summary["step_check"]["cases"].as_array().unwrap().len(), 2);
    assert!(table.contains("every verdict holds"), "{table}");
    assert!(!junit.contains("step_check"));
}
