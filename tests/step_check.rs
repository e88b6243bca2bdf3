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
    assert!(
        table.contains(
            "set task.dt = 5e-4, with controller.control_rate: 500.0 and sensor.rate: 500.0"
        ),
        "{table}"
    );
    // that advice, followed, gives each checked case the verdict the check's step gave
    let text = std::fs::read_to_string("tests/scenarios/coarse_step.ron").unwrap();
    let advised = text.replace("dt: 0.002,", "dt: 5e-4,").replace(
        "    monte_carlo:",
        "    sensor: (rate: 500.0),\n    monte_carlo:",
    );
    let path = format!(
        "tests/scenarios/coarse_step_advised_{}.ron",
        std::process::id()
    );
    std::fs::write(&path, advised).unwrap();
    let (_, again, rerun, _) = run(&path, &["--no-verify-step"], "advised");
    std::fs::remove_file(&path).unwrap();
    let failed: Vec<u64> = (rerun["failed_cases"].as_array().unwrap().iter())
        .map(|c| c.as_u64().unwrap())
        .collect();
    for k in check["cases"].as_array().unwrap() {
        let case = k["case"].as_u64().unwrap();
        assert_eq!(
            !failed.contains(&case),
            k["fine_passed"].as_bool().unwrap(),
            "case {case}: {again}"
        );
    }
    assert!(junit.contains("name=\"step_check\""), "{junit}");
    // five cases fail at both steps, the sixth flips; and the check itself
    assert!(junit.contains("tests=\"7\" failures=\"6\""), "{junit}");
    assert!(
        table.contains("case 4 (stiffest contact): pass at 2e-3 s, FAIL at 5e-4 s"),
        "{table}"
    );
}

#[test]
fn no_verify_step_skips_the_check_and_keeps_the_verdicts() {
    let (code, _, summary, junit) = run(
        "tests/scenarios/coarse_step.ron",
        &["--no-verify-step"],
        "skipped",
    );
    // five of the six cases fail their probe limits; without the check that is exit 1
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

#[test]
fn cases_that_fail_at_both_steps_keep_exit_1_and_their_moves_are_a_warning() {
    // coarse_step.ron with limits every case fails at both steps, by far: the stiffest
    // contact's impact peak still moves by 27% of its limit between the steps
    let text = std::fs::read_to_string("tests/scenarios/coarse_step.ron").unwrap();
    let urdf = format!("{}/assets/planar3.urdf", env!("CARGO_MANIFEST_DIR"));
    let failing = text.replace("../../assets/planar3.urdf", &urdf).replace(
        "thresholds: (force_rms: 10.0, force_peak: 4.0)",
        "thresholds: (force_rms: 2.0, force_peak: 6.0)",
    );
    assert_ne!(failing, text);
    let dir = std::env::temp_dir().join(format!(
        "testbench-step-failing-scenario-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = dir.join("failing.ron");
    std::fs::write(&scenario, failing).unwrap();
    let (code, table, summary, junit) = run(scenario.to_str().unwrap(), &[], "both");
    assert_eq!(code, Some(1), "{table}");
    let check = &summary["step_check"];
    assert_eq!(check["converged"], true);
    assert_eq!(summary["failed"], 6);
    // the move is still reported, in the table and in summary.json
    assert!(
        table
            .contains("warning: case 4 (stiffest contact) fails at both steps, but its force_peak"),
        "{table}"
    );
    let moved = check["cases"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|c| c["moves"].as_array().unwrap().iter())
        .filter(|m| m["metric"] == "force_peak")
        .filter_map(|m| m["moved"].as_f64())
        .fold(0.0, f64::max);
    assert!(moved > 0.1, "{moved}");
    assert!(!junit.contains("step_check"), "{junit}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The run's rule on a box whose worst failures are artefacts: search_trap.ron gridded to
/// its soft face and two stiff, light bodies. The two stiff ones fail only at the
/// scenario's step and are the worst and the stiffest; the check also takes the soft
/// failure (the best-resolved of its reason), finds it fails at both steps and says that
/// it is not an artefact.
#[test]
fn a_real_failure_behind_artefacts_is_checked_and_named() {
    let text = std::fs::read_to_string("tests/scenarios/search_trap.ron").unwrap();
    let urdf = format!("{}/assets/planar3.urdf", env!("CARGO_MANIFEST_DIR"));
    let gridded = text
        .replace("../../assets/planar3.urdf", &urdf)
        .replace(
            "stiffness: LogUniform(2.3e4, 1.3e6)",
            "stiffness: Grid([2.3e4, 1.2e6, 1.3e6])",
        )
        .replace("damping: Uniform(0.0, 20.0)", "damping: 0.0")
        .replace("mass: Uniform(0.05, 0.45)", "mass: 0.05")
        .replace(
            "monte_carlo: (cases: 16, seed: 7)",
            "monte_carlo: (seed: 7)",
        );
    let dir = std::env::temp_dir().join(format!(
        "testbench-step-trap-scenario-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = dir.join("gridded.ron");
    std::fs::write(&scenario, gridded).unwrap();
    let (code, table, summary, _) = run(scenario.to_str().unwrap(), &[], "trap");
    assert_eq!(summary["failed"], 3, "{table}");
    // the artefacts flip: the check did not converge
    assert_eq!(code, Some(3), "{table}");
    let cases = summary["step_check"]["cases"].as_array().unwrap();
    let soft = cases
        .iter()
        .find(|c| c["case"] == 0)
        .unwrap_or_else(|| panic!("the soft case is checked: {table}"));
    assert_eq!(
        soft["picked"]["best_resolved_failure"], "settle_time",
        "{soft}"
    );
    assert_eq!(soft["fine_passed"], false);
    for stiff in cases.iter().filter(|c| c["case"] != 0) {
        assert_eq!(stiff["fine_passed"], true, "{stiff}");
    }
    assert!(
        table.contains("case 0 (best-resolved settle_time failure): FAIL at both steps: not an artefact of the step"),
        "{table}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
