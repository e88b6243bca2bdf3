//! The admittance controller on the position interface against its statics: at rest in
//! contact, each selected axis balances `K X = F` (the wrench error against the stiffness
//! on the tool's offset from its reference), through the robot's servo, the plant and the
//! contact: along the normal `f = f_d - K_n (x - x_d)`, and with `K_n = 0` (the bundled
//! `scenarios/admittance_sweep.ron`) the force error integrates to nothing.

mod common;

use common::{edited_scenario, rest_of_case, scratch, Rows};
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

/// Runs `scenarios/admittance_sweep.ron` with `edits` applied and `extra` options, and
/// gives back its cases' rows, the run's summary and, with `--traces`, each case's trace
/// rows.
fn sweep_with_summary(edits: &[(&str, &str)], extra: &[&str]) -> (Rows, String, Vec<Rows>) {
    static RUNS: AtomicUsize = AtomicUsize::new(0);
    let out = scratch(&format!(
        "admittance-sweep-{}",
        RUNS.fetch_add(1, Ordering::Relaxed)
    ));
    let scenario = edited_scenario("admittance_sweep", edits, &out);
    let mut args = vec![
        "run",
        scenario.to_str().unwrap(),
        "--no-verify-step",
        "--record",
        "None",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let (code, stdout, err) = common::testbench(&args);
    assert!(code == 0 || code == 1, "{err}");
    assert!(
        stdout.contains("robustness (the admittance loop"),
        "{stdout}"
    );
    let rows = common::csv_rows(&out.join("admittance_sweep/cases.csv"));
    let traces = if extra.contains(&"--traces") {
        (0..rows.len())
            .map(|i| {
                common::csv_rows(&out.join(format!("admittance_sweep/traces/case_{i:04}.csv")))
            })
            .collect()
    } else {
        Vec::new()
    };
    std::fs::remove_dir_all(&out).unwrap();
    (rows, stdout, traces)
}

/// The force settles as the loop along the normal says: from the predicted settling time
/// on (the prediction's error enters the 2% band then), the simulated error stays within
/// 3% of the 10 N step, one percent of the step from the prediction's. The settling times
/// themselves are no measure where the error crosses the band slowly: at 1.09e5 N/m an
/// error 0.03 N larger crosses it 17 ms later.
#[test]
fn the_linear_loop_predicts_the_settling_and_the_verdict_of_every_case() {
    let (rows, _, traces) = sweep_with_summary(&[], &["--traces"]);
    assert_eq!(rows.len(), 16);
    for (r, trace) in rows.iter().zip(&traces) {
        let num = |k: &str| r[k].parse::<f64>().unwrap();
        assert_eq!(r["pass"], "true");
        assert_eq!(r["predicted_pass"], "true", "{r:?}");
        assert_eq!(r["sampled_stable"], "true");
        let settled = num("first_contact") + num("predicted_settle_time");
        let worst = trace
            .iter()
            .filter(|row| row["t"].parse::<f64>().unwrap() >= settled - 1e-9)
            .map(|row| {
                (row["f_s"].parse::<f64>().unwrap() - row["f_d"].parse::<f64>().unwrap()).abs()
            })
            .fold(0.0, f64::max);
        assert!(
            worst <= 0.3,
            "K_E {}: error {worst} N after the predicted settling at {settled} s",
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
    let (rows, stdout, _) = sweep_with_summary(
        &[
            ("mass: [50.0, 50.0, 50.0,", "mass: [50.0, 50.0, 1.0,"),
            ("joint_damping: 50.0,", "joint_damping: 5.0,"),
        ],
        &[],
    );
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
