//! The user's own controller in the loop: the bundled Python example over the lock-step
//! protocol, judged and traced like the paper's; and programs that misbehave in every way
//! the protocol names, each failing its own case with its reason while the run goes on.

mod common;

use common::{csv_rows, planar_scenario, scratch, testbench};
use std::path::Path;

/// The cases' rows of a `cases.csv`.
fn cases(dir: &Path) -> Vec<std::collections::HashMap<String, String>> {
    csv_rows(&dir.join("cases.csv"))
}

#[test]
fn the_python_example_is_traced_with_its_signals_and_no_theory() {
    let out = scratch("python-example");
    let (code, _, err) = testbench(&[
        "run",
        "scenarios/python_force_pi.ron",
        "--case",
        "3",
        "--traces",
        "--no-verify-step",
        "--quiet",
        "--record",
        "None",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let dir = out.join("python_force_pi/case_0003");
    let rows = cases(&dir);
    assert_eq!(rows.len(), 1);
    for column in [
        "inside_set",
        "predicted_stable",
        "sampled_stable",
        "predicted_pass",
    ] {
        assert_eq!(rows[0][column], "n/a", "{column}");
    }
    // the controller's own signal beside the forces, and the force it reached
    let mut trace = csv::Reader::from_path(dir.join("traces/case_0003.csv")).unwrap();
    let header = trace.headers().unwrap().clone();
    assert_eq!(header.iter().next_back(), Some("c_integral"));
    let last = trace.records().last().unwrap().unwrap();
    let f_s: f64 = last[header.iter().position(|h| h == "f_s").unwrap()]
        .parse()
        .unwrap();
    assert!((f_s - 10.0).abs() < 0.2, "final force {f_s} N");
    let integral: f64 = last[header.len() - 1].parse().unwrap();
    assert!(integral.is_finite());
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn an_external_controller_gives_the_same_cases_at_one_and_two_threads() {
    let out = scratch("python-threads");
    let mut tables = Vec::new();
    for threads in ["1", "2"] {
        let dir = out.join(threads);
        let (code, _, err) = testbench(&[
            "run",
            "scenarios/python_force_pi.ron",
            "--cases",
            "6",
            "--threads",
            threads,
            "--no-verify-step",
            "--quiet",
            "--record",
            "None",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        tables.push(std::fs::read(dir.join("python_force_pi/cases.csv")).unwrap());
    }
    assert_eq!(
        tables[0], tables[1],
        "cases.csv differs between 1 and 2 threads"
    );
    std::fs::remove_dir_all(&out).unwrap();
}

/// Runs three short cases with `tests/controllers/misbehave.py MODE` (case 1 misbehaves)
/// on one thread, and gives back the cases' rows and the output folder.
fn misbehaving(
    mode: &str,
) -> (
    Vec<std::collections::HashMap<String, String>>,
    std::path::PathBuf,
) {
    misbehaving_with(mode, &[], 0.5)
}

/// [`misbehaving`] with `args` after the mode and `step_timeout` s for each command.
fn misbehaving_with(
    mode: &str,
    args: &[&str],
    step_timeout: f64,
) -> (
    Vec<std::collections::HashMap<String, String>>,
    std::path::PathBuf,
) {
    let out = scratch(&format!("misbehave-{mode}"));
    let args: String = args.iter().map(|a| format!(", {a:?}")).collect();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/controllers/misbehave.py");
    let controller = format!(
        r#"External(command: ["python3", {script:?}, "{mode}"{args}], control_rate: 1000.0, step_timeout: {step_timeout:?})"#
    );
    let task = "(duration: 0.3, force: Step(value: 10.0), evaluate_from: 0.1)";
    let dir = short_run(&out, "misbehave", "", &controller, task, 3);
    (cases(&dir), dir)
}

/// Runs scenario `name` in `out`: `cases` cases on the planar arm (`arm` added to its
/// section) with `controller` and `task`, on one thread with traces and no step check;
/// the cases fail by their thresholds, the run does not (exit 1). Gives back the results
/// folder.
fn short_run(
    out: &Path,
    name: &str,
    arm: &str,
    controller: &str,
    task: &str,
    cases: usize,
) -> std::path::PathBuf {
    let scenario = planar_scenario(out, name, arm, controller, task, cases);
    let (code, _, err) = testbench(&[
        "run",
        scenario.to_str().unwrap(),
        "--threads",
        "1",
        "--traces",
        "--no-verify-step",
        "--quiet",
        "--record",
        "None",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "the cases fail, the run does not: {err}");
    out.join(name)
}

#[test]
fn the_cases_of_a_world_get_their_observations_before_any_answer_is_awaited() {
    // each program answers its first observation only once all three have had theirs
    // (or after 30 s): a testbench that awaited each answer before the next case's
    // observation would time out (step_timeout 5 s, room for a busy machine) on the first
    let folder = scratch("rendezvous-marks");
    let (rows, dir) = misbehaving_with("rendezvous", &[folder.to_str().unwrap(), "3"], 5.0);
    assert_eq!(std::fs::read_dir(&folder).unwrap().count(), 3);
    for r in &rows {
        assert!(
            !r["reasons"].contains("controller"),
            "case {}: {}",
            r["case"],
            r["reasons"]
        );
        assert!(
            !r["reasons"].contains("within"),
            "case {}: {}",
            r["case"],
            r["reasons"]
        );
    }
    std::fs::remove_dir_all(dir.parent().unwrap()).unwrap();
    std::fs::remove_dir_all(&folder).unwrap();
}

#[test]
fn a_controller_that_misbehaves_fails_its_own_case_with_the_reason() {
    for (mode, reason) in [
        (
            "crash",
            "exited: exit code 1; its stderr ends: RuntimeError: the controller gave up",
        ),
        ("hang", "no command within 0.5 s (step_timeout)"),
        (
            "wrong_size",
            "command of the wrong size: 3 values, expected 4",
        ),
        (
            "client_wrong_size",
            "its stderr ends: testbench_client: command of the wrong size: 3 values, expected 4",
        ),
        ("nan", "command value 0 is NaN (joint 'j1')"),
        ("print", "print to stderr"),
        ("out_of_turn", "wrote to stdout out of turn"),
    ] {
        let (rows, dir) = misbehaving(mode);
        assert_eq!(rows.len(), 3, "{mode}: every case has its row");
        let failed = &rows[1]["reasons"];
        assert!(
            failed.starts_with("controller failed at t = 0.0") && failed.contains(reason),
            "{mode}: case 1 says {failed:?}"
        );
        for i in [0, 2] {
            assert!(
                !rows[i]["reasons"].contains("controller"),
                "{mode}: case {i} ran to its end: {:?}",
                rows[i]["reasons"]
            );
            // each case's stderr in a log of its own
            let log = std::fs::read_to_string(dir.join(format!("controller_logs/case_000{i}.log")))
                .unwrap_or_default();
            assert!(
                log.contains(&format!("reset case {i}")),
                "{mode}: log {i}: {log:?}"
            );
        }
        std::fs::remove_dir_all(dir.parent().unwrap()).unwrap();
    }
}

#[test]
fn a_program_runs_its_numerical_libraries_on_one_thread_unless_told_otherwise() {
    // the worker threads keep the cores busy already: a program's BLAS gets one thread,
    // unless the testbench's own environment says how many
    let out = scratch("thread-env");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/controllers/misbehave.py");
    let controller = format!(
        r#"External(command: ["python3", {script:?}, "thread_env"], control_rate: 1000.0)"#
    );
    let task = "(duration: 0.05, force: Step(value: 10.0), evaluate_from: 0.0)";
    let scenario = planar_scenario(&out, "thread_env", "", &controller, task, 1);
    for (set, want) in [
        (
            None,
            "OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1",
        ),
        (
            Some("3"),
            "OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=3 MKL_NUM_THREADS=1",
        ),
    ] {
        let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_testbench"));
        command.args([
            "run",
            scenario.to_str().unwrap(),
            "--no-verify-step",
            "--quiet",
        ]);
        command.args(["--record", "None", "--out", out.to_str().unwrap()]);
        for var in ["OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"] {
            command.env_remove(var);
        }
        if let Some(n) = set {
            command.env("OPENBLAS_NUM_THREADS", n);
        }
        let status = command.status().unwrap();
        assert!(status.code().is_some_and(|c| c <= 1), "{status}");
        let log = out.join("thread_env/controller_logs/case_0000.log");
        let log = std::fs::read_to_string(&log).unwrap();
        assert!(log.contains(want), "{set:?}: {log:?}");
    }
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn an_external_program_gets_its_parameters_fixed_and_drawn_in_each_reset() {
    let out = scratch("external-parameters");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/controllers/misbehave.py");
    let controller = format!(
        r#"External(command: ["python3", {script:?}, "parameters"], control_rate: 1000.0,
            parameters: {{"gain": Uniform(1.0, 2.0), "fixed": 3.0}})"#
    );
    let task = "(duration: 0.05, force: Step(value: 10.0), evaluate_from: 0.0)";
    let dir = short_run(&out, "parameters", "", &controller, task, 3);
    let rows = cases(&dir);
    let gains: Vec<f64> = rows
        .iter()
        .map(|r| r["controller.gain"].parse().unwrap())
        .collect();
    assert!(
        gains[0] != gains[1] && gains.iter().all(|g| (1.0..=2.0).contains(g)),
        "{gains:?}"
    );
    for (i, gain) in gains.iter().enumerate() {
        let log = std::fs::read_to_string(dir.join(format!("controller_logs/case_000{i}.log")));
        let log = log.unwrap();
        let line = log
            .lines()
            .find_map(|l| l.strip_prefix("parameters "))
            .unwrap();
        let got: std::collections::BTreeMap<String, f64> = serde_json::from_str(line).unwrap();
        assert_eq!(
            got,
            [("fixed".into(), 3.0), ("gain".into(), *gain)].into(),
            "case {i}"
        );
    }
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn the_python_clients_frame_reader_reads_joined_split_and_large_frames_whole() {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/client/frames.py");
    let out = std::process::Command::new("python3")
        .arg(&script)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_controller_that_cannot_start_fails_every_case() {
    for (mode, reason) in [
        (
            "bad_version",
            "the hello reply's protocol is 99, the testbench speaks 1",
        ),
        ("exit_at_start", "exited: exit code 3"),
    ] {
        let (rows, dir) = misbehaving(mode);
        assert_eq!(rows.len(), 3);
        for row in &rows {
            assert!(
                row["reasons"].contains(reason),
                "{mode}: {:?}",
                row["reasons"]
            );
        }
        std::fs::remove_dir_all(dir.parent().unwrap()).unwrap();
    }
}

#[allow(dead_code)] // its main is the example's, not the test's
#[path = "../examples/rust_controller.rs"]
mod rust_controller;

#[test]
fn the_python_example_and_its_rust_port_give_the_same_metrics() {
    use testbench::run::{case_indices, run_cases, Metric, RunOptions};
    // the Python program sees the model only through the protocol's observation (the
    // tool's pose and twist, the Jacobian and the bias torques the testbench computes);
    // the port computes them from the library's model: the same law, the same numbers to
    // 1e-9 (relative, or absolute in N and m below 1; the summation orders differ)
    let mut rust = rust_controller::plan();
    rust.cases = 3;
    let mut python = testbench::run::Plan::new(
        testbench::scenario::load(Path::new("scenarios/python_force_pi.ron")).unwrap(),
    )
    .unwrap();
    python.cases = 3;
    let run = |p: &testbench::run::Plan| {
        run_cases(p, &case_indices(p, None, None), &RunOptions::default(), &[]).unwrap()
    };
    let (a, b) = (run(&python), run(&rust));
    for (x, y) in a.iter().zip(&b) {
        assert!(x.passed() && y.passed(), "case {}", x.index);
        for m in [
            Metric::ForceRms,
            Metric::SteadyState,
            Metric::FinalForce,
            Metric::Penetration,
        ] {
            let (u, v) = (x.metrics.get(m), y.metrics.get(m));
            assert!(
                (u - v).abs() <= 1e-9 * u.abs().max(1.0),
                "case {}: {} {u} (Python) against {v} (Rust)",
                x.index,
                m.name()
            );
        }
        for m in [
            Metric::FirstContact,
            Metric::SettleTime,
            Metric::ContactLosses,
        ] {
            assert_eq!(
                x.metrics.get(m),
                y.metrics.get(m),
                "case {}: {}",
                x.index,
                m.name()
            );
        }
    }
}

#[test]
fn an_external_controller_commands_the_position_interface_it_is_greeted_with() {
    // the program holds q0 as the servo's target: no contact (the cases fail by their
    // thresholds, not their controller), the arm held against gravity by the servo
    let out = scratch("hold-position");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/controllers/hold_position.py");
    let dir = short_run(
        &out,
        "hold",
        "interface: Position(bandwidth: 10.0)",
        &format!(r#"External(command: ["python3", {script:?}], control_rate: 1000.0)"#),
        "(duration: 0.5, force: Step(value: 10.0))",
        2,
    );
    for r in cases(&dir) {
        assert!(r["reasons"].contains("no contact"), "{}", r["reasons"]);
        assert!(!r["reasons"].contains("controller"), "{}", r["reasons"]);
    }
    let q0 = [-0.3, 1.2, 0.6707963267948966];
    for row in csv_rows(&dir.join("traces/case_0000.csv")) {
        for (i, q) in q0.iter().enumerate() {
            let value: f64 = row[&format!("q_j{}", i + 1)].parse().unwrap();
            assert!(
                (value - q).abs() < 1e-6,
                "t = {}: joint {} at {value}",
                row["t"],
                i + 1
            );
        }
        assert_eq!(row["c_target_0"], "-0.3");
    }
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn a_program_between_cases_serves_only_the_command_it_was_started_with() {
    // two plans of one scenario and one hello, two programs: a case of the second on the
    // same thread gets a program of its own command, not the first's idle one
    use testbench::control::ControllerKind;
    use testbench::run::{Case, Plan, Watch};
    let plan = |command: Vec<String>| {
        let mut p = Plan::new(
            testbench::scenario::load(Path::new("scenarios/python_force_pi.ron")).unwrap(),
        )
        .unwrap();
        match &mut p.controller {
            ControllerKind::External(spec) => spec.command = command,
            _ => unreachable!("the example is external"),
        }
        p
    };
    let script = |name: &str| {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(name)
            .display()
            .to_string()
    };
    let good = plan(vec![
        "python3".into(),
        script("examples/controllers/force_pi.py"),
    ]);
    let crashing = plan(vec![
        "python3".into(),
        script("tests/controllers/misbehave.py"),
        "crash".into(),
    ]);
    let first = Case::new(&good, 1)
        .simulate(false, &Watch::default(), None)
        .unwrap();
    assert!(first.ended.is_none(), "{:?}", first.ended);
    // case 1 of misbehave.py crashes 50 control periods in
    let second = Case::new(&crashing, 1)
        .simulate(false, &Watch::default(), None)
        .unwrap();
    let why = second.ended.map(|e| e.to_string()).unwrap_or_default();
    assert!(why.contains("the controller gave up"), "{why}");
}
