//! The admittance controller on the position interface against its statics: at rest in
//! contact, each selected axis balances `K X = F` (the wrench error against the stiffness
//! on the tool's offset from its reference), through the robot's servo, the plant and the
//! contact: along the normal `f = f_d - K_n (x - x_d)`, and with `K_n = 0` (the bundled
//! `scenarios/admittance_sweep.ron`) the force error integrates to nothing.

mod common;

use common::{edited_scenario, rest_of_case, scratch};
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The last row of case `case`'s trace from `scenarios/admittance_sweep.ron` with
/// `edits` applied.
fn rest(case: usize, edits: &[(&str, &str)]) -> HashMap<String, f64> {
    rest_of_case("admittance_sweep", edits, case)
}

#[test]
fn without_stiffness_on_the_normal_the_rest_force_is_the_desired_force() {
    // case 0: K_E = 5.2e4 N/m, of the order of the servo's own stiffness; case 1: 9.7e5
    for case in [0, 1] {
        let row = rest(case, &[]);
        // the force as the controller reads it, less the free-space tare (2.6e-5 N here: the
        // contact's first impulses below the threshold); 8 s after contact the slowest
        // mode has 3e-6 N left
        let (f_sensed, f_d) = (row["f_sensed"], row["f_d"]);
        println!(
            "case {case}: f_sensed {f_sensed} N, f_d {f_d} N, offset {} m",
            row["c_offset"]
        );
        assert!(
            (f_sensed - f_d).abs() < 1e-5,
            "case {case}: {f_sensed} N, desired {f_d} N"
        );
        assert!(row["c_force_error"].abs() < 1e-5, "{row:?}");
        assert!((row["f_s"] - f_d).abs() < 1e-4, "{row:?}");
        // the servo holds the force with its target past the surface
        assert!(row["x_d"] + row["c_offset"] > row["x"], "{row:?}");
    }
}

#[test]
fn with_stiffness_on_the_normal_the_rest_force_gives_way_by_the_offset() {
    let stiff = [(
        "stiffness: [5000.0, 5000.0, 0.0,",
        "stiffness: [5000.0, 5000.0, 2000.0,",
    )];
    for case in [0, 1] {
        let row = rest(case, &stiff);
        let (x, x_d, f, f_d) = (row["x"], row["x_d"], row["f_sensed"], row["f_d"]);
        let pull = 2000.0 * (x - x_d);
        println!(
            "case {case}: f_sensed {f} N, f_d - K_n (x - x_d) {} N",
            f_d - pull
        );
        assert!(pull.abs() > 0.05, "the test sees the stiffness: {pull} N");
        assert!((f - (f_d - pull)).abs() < 1e-5, "case {case}: {row:?}");
    }
}

/// Runs `scenarios/admittance_sweep.ron` with `edits` applied and gives back its cases'
/// rows.
fn sweep(edits: &[(&str, &str)]) -> Vec<HashMap<String, String>> {
    sweep_with_summary(edits).0
}

/// [`sweep`], with the run's summary.
fn sweep_with_summary(edits: &[(&str, &str)]) -> (Vec<HashMap<String, String>>, String) {
    static RUNS: AtomicUsize = AtomicUsize::new(0);
    let out = scratch(&format!(
        "admittance-sweep-{}",
        RUNS.fetch_add(1, Ordering::Relaxed)
    ));
    let scenario = edited_scenario("admittance_sweep", edits, &out);
    let (code, stdout, err) = common::testbench(&[
        "run",
        scenario.to_str().unwrap(),
        "--no-verify-step",
        "--record",
        "None",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(code == 0 || code == 1, "{err}");
    assert!(
        stdout.contains("robustness (the admittance loop"),
        "{stdout}"
    );
    let rows = common::csv_rows(&out.join("admittance_sweep/cases.csv"));
    std::fs::remove_dir_all(&out).unwrap();
    (rows, stdout)
}

#[test]
fn the_linear_loop_predicts_the_settling_and_the_verdict_of_every_case() {
    let rows = sweep(&[]);
    assert_eq!(rows.len(), 16);
    for r in &rows {
        let (sim, lin): (f64, f64) = (
            r["settle_time"].parse().unwrap(),
            r["predicted_settle_time"].parse().unwrap(),
        );
        assert_eq!(r["pass"], "true");
        assert_eq!(r["predicted_pass"], "true", "{r:?}");
        assert_eq!(r["sampled_stable"], "true");
        // the force settles as the loop along the normal says (within 15%: the plant's
        // contact is a constraint, the prediction's a spring-damper; the impact differs)
        assert!(
            (sim - lin).abs() < 0.15 * sim,
            "K_E {}: settled in {sim} s, predicted {lin} s",
            r["stiffness"]
        );
    }
}

#[test]
fn outside_its_stable_set_the_plant_bounces_off_where_the_linear_loop_barely_holds() {
    // a 1 kg admittance mass with the default joint damping: the force loop's crossover
    // sqrt(K_s / M) passes the servo's 126 rad/s. The continuous loop is unstable; the
    // sampled one keeps a few per cent of damping, and its force swings to a pull the
    // contact cannot give. Every case bounces off the surface and fails, and the run
    // names the cases whose prediction passed as disagreements
    let (rows, stdout) = sweep_with_summary(&[
        ("mass: [50.0, 50.0, 50.0,", "mass: [50.0, 50.0, 1.0,"),
        ("joint_damping: 50.0,", "joint_damping: 5.0,"),
    ]);
    for r in &rows {
        assert_eq!(r["predicted_stable"], "false", "{r:?}");
        let damping: f64 = r["least_damping"].parse().unwrap();
        assert!(damping < 0.1, "{r:?}");
        assert_eq!(r["pass"], "false", "{r:?}");
        let losses: f64 = r["contact_losses"].parse().unwrap();
        assert!(losses > 0.0, "the tool leaves the surface: {r:?}");
    }
    let disagree = rows
        .iter()
        .filter(|r| r["predicted_pass"] == "true")
        .count();
    assert!(
        stdout.contains(&format!(
            "linear prediction and simulation disagree on {disagree} cases"
        )),
        "{stdout}"
    );
}

#[test]
fn check_names_the_command_interface() {
    let (code, out, err) = common::testbench(&["check", "scenarios/admittance_sweep.ron"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("command interface: joint positions, the robot's servo at 20 Hz, damping ratio 1 (Position)"),
        "{out}"
    );
    assert!(
        out.contains("controller: admittance: M [50.0, 50.0, 50.0,"),
        "{out}"
    );
}
