//! Theory against simulation: per-case verdicts of the linear analysis next to the
//! simulated ones, and the sampled-data instability a slow controller shows.

use std::path::Path;
use std::process::Command;
use testbench::run::{case_indices, run_cases, CaseResult, Plan, RunOptions};

fn plan(path: &str) -> Plan {
    Plan::new(testbench::scenario::load(Path::new(path)).unwrap()).unwrap()
}

/// The plan's first case, run.
fn first_case(p: &Plan) -> CaseResult {
    run_cases(
        p,
        &case_indices(p, Some(0), None),
        &RunOptions::default(),
        &[],
    )
    .unwrap()[0]
        .clone()
}

#[test]
fn slow_controller_is_predicted_unstable_and_simulated_unstable() {
    let r = &first_case(&plan("scenarios/slow_controller.ron"));
    assert!(r.theory.continuous.stable, "the continuous loop is stable");
    assert!(!r.theory.sampled.stable, "the 100 Hz sampled loop is not");
    assert!(r.theory.sampled.least_damping < 0.0);
    assert!(!r.passed());
    assert!(
        r.metrics.contact_losses > 10,
        "the contact bounces: {:?}",
        r.metrics
    );
    assert!(r.metrics.force_peak > 50.0, "{:?}", r.metrics);
    assert_eq!(r.theory.predicted_pass, Some(false));
    // the same design at 1 kHz: stable, passing, and the prediction agrees
    let r = &first_case(&plan("scenarios/paper_example.ron"));
    assert!(r.theory.sampled.stable && r.passed());
    assert_eq!(r.theory.predicted_pass, Some(true));
    assert_eq!(r.metrics.contact_losses, 0);
    let pred = r.theory.predicted.unwrap();
    println!(
        "paper_example: force_rms simulated {} N, predicted {} N",
        r.metrics.force_rms, pred.force_rms
    );
    assert!((pred.force_rms - r.metrics.force_rms).abs() < 0.05 * r.metrics.force_rms);
}

#[test]
fn run_reports_the_robustness_section_and_columns() {
    let dir = std::env::temp_dir().join(format!("testbench-theory-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_testbench"))
        .args([
            "run",
            "tests/scenarios/quick.ron",
            "--out",
            dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("robustness (theory against simulation):"),
        "{stdout}"
    );
    assert!(
        stdout.contains("inside the W2 uncertainty set: 0 cases"),
        "{stdout}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("quick/summary.json")).unwrap())
            .unwrap();
    let rob = &summary["robustness"];
    for key in [
        "inside_set",
        "inside_passed",
        "outside_passed",
        "predicted_unstable",
        "diverged",
        "disagreements",
    ] {
        assert!(!rob[key].is_null(), "{key} missing");
    }
    let g = &rob["stiffness"]["guaranteed"];
    assert!(
        (g[0].as_f64().unwrap() - 9e4).abs() < 1.0 && (g[1].as_f64().unwrap() - 1.1e5).abs() < 1.0,
        "{g}"
    );
    let csv = std::fs::read_to_string(dir.join("quick/cases.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for col in [
        "inside_set",
        "predicted_stable",
        "sampled_stable",
        "predicted_force_rms",
    ] {
        assert!(header.contains(&col), "{col}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
