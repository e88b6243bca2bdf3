//! `testbench run` and `testbench check` as CI uses them: files, exit codes,
//! thread-count invariance, single-case reruns, and bad scenarios.

use std::path::Path;

mod common;
use common::{scratch, testbench};

const QUICK: &str = "tests/scenarios/quick.ron";

#[test]
fn run_writes_results_and_is_independent_of_the_thread_count() {
    let d = scratch("run-threads");
    let (one, two) = (d.join("one"), d.join("two"));
    let (c1, out1, err1) = testbench(&[
        "run",
        QUICK,
        "--threads",
        "1",
        "--out",
        one.to_str().unwrap(),
    ]);
    assert_eq!(c1, 0, "{out1}{err1}");
    assert!(
        out1.contains("quick: 6 cases, 6 passed, 0 failed"),
        "{out1}"
    );
    let (c2, _, _) = testbench(&[
        "run",
        QUICK,
        "--threads",
        "2",
        "--quiet",
        "--out",
        two.to_str().unwrap(),
    ]);
    assert_eq!(c2, 0);
    let csv1 = std::fs::read(one.join("quick/cases.csv")).unwrap();
    let csv2 = std::fs::read(two.join("quick/cases.csv")).unwrap();
    assert_eq!(csv1, csv2, "cases.csv differs between 1 and 2 threads");
    let text = String::from_utf8(csv1).unwrap();
    assert_eq!(text.lines().count(), 7);
    assert!(text.starts_with("case,stiffness,damping,mass,"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(one.join("quick/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["cases"], 6);
    assert_eq!(summary["passed"], 6);
    assert_eq!(summary["seed"], 42);
    assert!(summary["content_hash"].as_str().unwrap().len() == 16);
    let junit = std::fs::read_to_string(one.join("quick/junit.xml")).unwrap();
    assert_eq!(junit.matches("<testcase ").count(), 6);
    assert!(junit.contains("failures=\"0\""));
    // each judged metric against each varied parameter, with its limit and the W2 set's
    // interval; no figure for the fixed mass
    let plots = one.join("quick/plots");
    for name in ["stiffness", "damping", "surface_offset"] {
        let svg = std::fs::read_to_string(plots.join(format!("force_rms_vs_{name}.svg")));
        let svg = svg.unwrap_or_else(|e| panic!("force_rms_vs_{name}.svg: {e}"));
        let legend = |label: &str| svg.lines().any(|l| l.trim() == label);
        assert!(legend("limit"), "force_rms_vs_{name}: no limit");
    }
    let svg = std::fs::read_to_string(plots.join("force_rms_vs_stiffness.svg")).unwrap();
    assert!(
        svg.contains("W2 set guarantees (others nominal)"),
        "no guaranteed band"
    );
    assert!(!plots.join("force_rms_vs_mass.png").exists());
    // no temporary files left behind
    for e in std::fs::read_dir(one.join("quick")).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        assert!(!name.starts_with('.'), "left {name}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn single_case_reproduces_its_row_in_its_own_folder() {
    let d = scratch("run-case");
    let out = d.to_str().unwrap();
    let (c, _, _) = testbench(&["run", QUICK, "--quiet", "--out", out]);
    assert_eq!(c, 0);
    let all = std::fs::read_to_string(d.join("quick/cases.csv")).unwrap();
    let (c, _, _) = testbench(&[
        "run", QUICK, "--quiet", "--case", "3", "--traces", "--out", out,
    ]);
    assert_eq!(c, 0);
    let after = std::fs::read_to_string(d.join("quick/cases.csv")).unwrap();
    assert_eq!(after, all, "the full run's results are left as they were");
    let one = std::fs::read_to_string(d.join("quick/case_0003/cases.csv")).unwrap();
    assert_eq!(one.lines().count(), 2);
    assert_eq!(one.lines().nth(1), all.lines().nth(4), "row 3");
    let trace = std::fs::read_to_string(d.join("quick/case_0003/traces/case_0003.csv")).unwrap();
    assert!(trace.starts_with("t,x,x_d,f_s,f_sensed,f_d,deflection"));
    assert_eq!(trace.lines().count(), 4001, "one row per physics step");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_failing_threshold_exits_1_and_names_the_cases() {
    let d = scratch("run-fail");
    // force_rms of these cases is 3.7 to 5.5 N: a 4.5 N limit fails some of them
    let text = std::fs::read_to_string(QUICK)
        .unwrap()
        .replace("force_rms: 20.0", "force_rms: 4.5");
    let path =
        Path::new("tests/scenarios").join(format!("quick_strict_{}.ron", std::process::id()));
    std::fs::write(&path, text).unwrap();
    let (c, out, _) = testbench(&["run", path.to_str().unwrap(), "--out", d.to_str().unwrap()]);
    std::fs::remove_file(&path).unwrap();
    assert_eq!(c, 1, "{out}");
    assert!(out.contains("failed: case"), "{out}");
    assert!(out.contains("FAIL: force_rms"), "{out}");
    let junit = std::fs::read_to_string(d.join("quick/junit.xml")).unwrap();
    assert!(junit.contains("<failure message=\"force_rms"), "{junit}");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn check_prints_the_resolved_scenario() {
    let (c, out, err) = testbench(&["check", "scenarios/stiffness_sweep.ron"]);
    assert_eq!(c, 0, "{err}");
    for want in [
        "scenario 'stiffness_sweep'",
        "3 joints, tool 'ee'",
        "H(s) = 2.79141",
        "lambda = 0.318411",
        "64 cases",
    ] {
        assert!(out.contains(want), "{want} missing from\n{out}");
    }
}

/// Bad scenarios: exit 2, a message with file, line, column and field, nothing written.
#[test]
fn bad_scenarios_name_file_line_and_field_and_write_nothing() {
    let good = std::fs::read_to_string(QUICK).unwrap();
    let cases: [(&str, &str, &str, &str); 7] = [
        (
            "stiffness: LogUniform(3e4, 1e5)",
            "stifness: LogUniform(3e4, 1e5)",
            ":9:",
            "did you mean 'stiffness'",
        ),
        (
            "mass: Fixed(0.1)",
            "mass: Fixed(\"heavy\")",
            "environment.mass.Fixed",
            "Expected float",
        ),
        (
            "stiffness: LogUniform(3e4, 1e5)",
            "stiffness: Fixed(-1e5)",
            "environment.stiffness",
            "positive",
        ),
        (
            "stiffness: LogUniform(3e4, 1e5)",
            "stiffness: LogUniform(1e5, 3e4)",
            "environment.stiffness",
            "above upper bound",
        ),
        (
            "../../assets/planar3.urdf",
            "../../assets/nope.urdf",
            "arm.urdf",
            "no such file",
        ),
        (
            "end_effector: \"ee\"",
            "end_effector: \"hand\"",
            "arm.end_effector",
            "no link named 'hand'",
        ),
        (
            "control_rate: 1000.0",
            "control_rate: 3000.0",
            "controller.control_rate",
            "does not divide",
        ),
    ];
    let d = scratch("run-bad");
    for (k, (from, to, field, words)) in cases.iter().enumerate() {
        assert!(good.contains(from));
        let path = Path::new("tests/scenarios").join(format!("bad_{k}_{}.ron", std::process::id()));
        std::fs::write(&path, good.replacen(from, to, 1)).unwrap();
        let out_dir = d.join(format!("out{k}"));
        let (c, out, err) = testbench(&[
            "run",
            path.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        std::fs::remove_file(&path).unwrap();
        assert_eq!(c, 2, "{to}: {err}");
        let line = err.trim();
        assert!(
            line.starts_with(&format!("error: {}:", path.display())),
            "{line}"
        );
        assert!(line.contains(field) && line.contains(words), "{to}: {line}");
        let position = line.split(':').nth(2).unwrap_or("");
        assert!(
            position.trim().parse::<usize>().is_ok(),
            "no line number in {line}"
        );
        assert!(out.is_empty());
        assert!(!out_dir.exists(), "{to}: something was written");
        assert!(!err.contains("panicked"));
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_trace_that_cannot_be_written_is_an_error_not_a_verdict() {
    let d = scratch("run-trace-error");
    // no file may grow past 64 KiB, and a case's trace is larger: its write fails while
    // the cases run (ignoring SIGXFSZ makes the write fail instead of the process)
    let out = std::process::Command::new("bash")
        .arg("-c")
        .arg("trap '' XFSZ; ulimit -f 64; exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_testbench"))
        .args([
            "run", QUICK, "--quiet", "--traces", "--record", "None", "--out",
        ])
        .arg(&d)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.starts_with("error: ")
            && err.contains("quick/traces/case_")
            && err.contains("File too large"),
        "{err}"
    );
    // nothing of the run: no result files, no staging folder, no lock
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(left.is_empty(), "{left:?}");
    std::fs::remove_dir_all(&d).unwrap();
}

/// A biased, noisy sensor (bias 0.1 N, noise 0.2 N, against a 0.1 N contact threshold)
/// declares no contact in free motion, and each real contact within three control periods
/// of the ideal sensor's.
#[test]
fn contact_detection_survives_sensor_bias_and_noise() {
    use testbench::run::{case_indices, run_cases, Plan, RunOptions};
    let plan = |extra: &str| {
        let path = Path::new(QUICK);
        let text = std::fs::read_to_string(path).unwrap().replacen(
            "    thresholds:",
            &format!("{extra}    thresholds:"),
            1,
        );
        Plan::new(testbench::scenario::from_text(text, path).unwrap()).unwrap()
    };
    let first_contacts = |p: &Plan| -> Vec<f64> {
        run_cases(p, &case_indices(p, None, None), &RunOptions::default(), &[])
            .unwrap()
            .iter()
            .map(|r| r.metrics.first_contact)
            .collect()
    };
    let ideal = first_contacts(&plan(""));
    let noisy = plan("    sensor: (bias: Fixed(0.1), noise_std: Fixed(0.2)),\n");
    assert_eq!(noisy.case_params(0).sensor_noise_std, 0.2);
    let period = 1e-3;
    for (i, (a, b)) in ideal.iter().zip(first_contacts(&noisy)).enumerate() {
        assert!(a.is_finite() && b.is_finite(), "case {i}: {a} {b}");
        assert!(
            b >= *a,
            "case {i}: contact declared at {b} s, before the touch at {a} s"
        );
        assert!(b - a <= 3.0 * period, "case {i}: detected {} s late", b - a);
    }
}

/// The runner hands the results on in index order as they finish, not all at the end: the
/// first arrives before the last case has finished, and they equal a collected run's.
#[test]
fn results_stream_out_in_index_order_while_the_run_goes_on() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use testbench::run::{
        case_indices, run_cases, stream_cases, CaseObserver, CaseResult, CaseTrace, ObserverError,
        Plan, RunOptions,
    };
    struct Finished(AtomicUsize);
    impl CaseObserver for Finished {
        fn case_finished(
            &self,
            _: &CaseResult,
            _: Option<&CaseTrace>,
        ) -> Result<(), ObserverError> {
            self.0.fetch_add(1, Ordering::SeqCst);
            Ok(())
        }
    }
    let mut plan = Plan::new(testbench::scenario::load(Path::new(QUICK)).unwrap()).unwrap();
    plan.cases = 64;
    let indices = case_indices(&plan, None, None);
    let options = RunOptions {
        threads: Some(2),
        ..RunOptions::default()
    };
    let finished = Finished(AtomicUsize::new(0));
    let mut streamed = Vec::new();
    let mut finished_at_first = None;
    stream_cases(&plan, &indices, &options, &[&finished], &mut |r| {
        finished_at_first.get_or_insert(finished.0.load(Ordering::SeqCst));
        streamed.push(r);
        Ok(())
    })
    .unwrap();
    let order: Vec<usize> = streamed.iter().map(|r| r.index).collect();
    assert_eq!(order, indices);
    let at_first = finished_at_first.unwrap();
    assert!(
        at_first < 64,
        "{at_first} of 64 cases had finished when the first result came"
    );
    let collected = run_cases(&plan, &indices, &RunOptions::default(), &[]).unwrap();
    assert_eq!(streamed, collected);
}

/// The table names the first 100 failed cases and counts the rest; summary.json lists
/// every one.
#[test]
fn the_table_names_a_hundred_failed_cases_and_counts_the_rest() {
    let d = scratch("run-many-failed");
    let text = std::fs::read_to_string(QUICK)
        .unwrap()
        .replace("force_rms: 20.0", "force_rms: 1e-6")
        .replace("duration: 1.0", "duration: 0.3");
    let path =
        Path::new("tests/scenarios").join(format!("quick_all_fail_{}.ron", std::process::id()));
    std::fs::write(&path, text).unwrap();
    let args = [
        "run",
        path.to_str().unwrap(),
        "--cases",
        "103",
        "--record",
        "None",
    ];
    let (c, out, _) = testbench(&[&args[..], &["--out", d.to_str().unwrap()]].concat());
    std::fs::remove_file(&path).unwrap();
    assert_eq!(c, 1, "{out}");
    let listed: Vec<String> = (0..100).map(|i| i.to_string()).collect();
    let line = format!(
        "failed: cases {} and 3 more (summary.json and cases.csv list them all)",
        listed.join(", ")
    );
    assert!(out.contains(&line), "{out}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("quick/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["failed_cases"].as_array().unwrap().len(), 103);
    std::fs::remove_dir_all(&d).unwrap();
}
