//! Runs whose controller fails, as a CI job sees them: every way a program can misbehave,
//! in every case before contact, gives exit 1 (not the bad-input code) with every result
//! file complete, figures and recording included; nothing the programs started outlives
//! the run; a program's stderr is kept to a bounded log.

mod common;

use common::{csv_rows, edited_scenario, planar_scenario, scratch, testbench};
use std::path::{Path, PathBuf};

const TASK: &str = "(duration: 0.3, force: Step(value: 10.0), evaluate_from: 0.1)";

/// `tests/controllers/misbehave.py MODE ARGS` as a scenario's controller, with
/// MISBEHAVE_EVERY_CASE=1 in its environment when `every_case`.
fn misbehave(mode: &str, args: &[&str], every_case: bool) -> String {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/controllers/misbehave.py");
    let env = if every_case {
        r#""env", "MISBEHAVE_EVERY_CASE=1", "#
    } else {
        ""
    };
    let args: String = args.iter().map(|a| format!(", {a:?}")).collect();
    format!(r#"["python3", {script:?}, "{mode}"{args}]"#).replacen('[', &format!("[{env}"), 1)
}

/// The time allowed for each command: room for a busy machine, but for the program that
/// hangs, whose cases all wait that long.
fn step_timeout(command: &str) -> f64 {
    if command.contains("\"hang\"") {
        0.5
    } else {
        5.0
    }
}

/// Runs `cases` cases with `command` as it is run from a terminal (figures, recording and
/// step check on, two threads): the exit code, stderr and the results folder.
fn run(out: &Path, name: &str, command: &str, cases: usize) -> (i32, String, PathBuf) {
    let controller = format!(
        "External(command: {command}, control_rate: 1000.0, step_timeout: {:?}, start_timeout: 10.0)",
        step_timeout(command)
    );
    let scenario = planar_scenario(out, name, "", &controller, TASK, cases);
    // a stiffness that varies, so that the run draws its figures
    let text = std::fs::read_to_string(&scenario).unwrap();
    let varied = text.replace("stiffness: 1e5", "stiffness: Uniform(5e4, 2e5)");
    assert_ne!(text, varied);
    std::fs::write(&scenario, varied).unwrap();
    let (code, _, err) = testbench(&[
        "run",
        scenario.to_str().unwrap(),
        "--threads",
        "2",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    (code, err, out.join(name))
}

/// Every result file of a run whose cases all failed before contact is there and
/// complete: the cases' rows, JUnit, the summary, the figures and the recording.
fn assert_complete(dir: &Path, cases: usize, what: &str) {
    assert_eq!(csv_rows(&dir.join("cases.csv")).len(), cases, "{what}");
    let junit = std::fs::read_to_string(dir.join("junit.xml")).unwrap();
    assert_eq!(junit.matches("<testcase").count(), cases, "{what}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
            .unwrap_or_else(|e| panic!("{what}: summary.json: {e}"));
    assert_eq!(summary["failed"], cases, "{what}: {summary}");
    let pngs = std::fs::read_dir(dir.join("plots"))
        .unwrap_or_else(|e| panic!("{what}: plots/: {e}"))
        .filter(|f| {
            f.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|e| e == "png")
        })
        .count();
    assert!(pngs >= 1, "{what}: {pngs} figures");
    let rrd = std::fs::metadata(dir.join("recording.rrd")).map_or(0, |m| m.len());
    assert!(rrd > 1000, "{what}: recording.rrd of {rrd} bytes");
}

#[test]
fn a_run_whose_every_case_fails_before_contact_exits_1_with_every_result_file() {
    let modes = [
        (
            misbehave("crash", &[], true),
            "exited: exit code 1; its stderr ends: RuntimeError: the controller gave up",
        ),
        (
            misbehave("hang", &[], true),
            "no command within 0.5 s (step_timeout)",
        ),
        (
            misbehave("wrong_size", &[], true),
            "command of the wrong size: 3 values, expected 4",
        ),
        (misbehave("nan", &[], true), "command value 0 is NaN"),
        (misbehave("print", &[], true), "print to stderr"),
        (
            misbehave("out_of_turn", &[], true),
            "wrote to stdout out of turn",
        ),
        (
            misbehave("bad_version", &[], false),
            "the hello reply's protocol is 99, the testbench speaks 1",
        ),
        (
            misbehave("exit_at_start", &[], false),
            "exited: exit code 3",
        ),
        (
            misbehave("duplicate_signals", &[], false),
            "the hello reply's signals name \"i\" twice",
        ),
    ];
    let out = scratch("every-case-fails");
    // a few runs at a time: each is mostly waiting on its programs
    let failures: Vec<String> = std::thread::scope(|s| {
        let runs: Vec<_> = modes
            .iter()
            .enumerate()
            .map(|(i, (command, reason))| {
                let out = &out;
                s.spawn(move || {
                    let (code, err, dir) = run(out, &format!("fails_{i}"), command, 3);
                    let what = format!("{command}: {err}");
                    assert_eq!(code, 1, "{what}");
                    assert_complete(&dir, 3, &what);
                    for row in csv_rows(&dir.join("cases.csv")) {
                        assert!(
                            row["reasons"].contains(reason),
                            "{command}: case {} says {:?}",
                            row["case"],
                            row["reasons"]
                        );
                    }
                })
            })
            .collect();
        runs.into_iter()
            .zip(&modes)
            .filter_map(|(r, (command, _))| r.join().err().map(|_| command.clone()))
            .collect()
    });
    assert!(failures.is_empty(), "failed: {failures:?}");
    // the shards of such a run merge into the same verdicts and exit code
    let failing = r#"["false"]"#;
    let controller = format!("External(command: {failing}, control_rate: 1000.0)");
    let scenario = planar_scenario(&out, "sharded", "", &controller, TASK, 4);
    for shard in ["0/2", "1/2"] {
        let dir = out.join(format!("shard_{}", &shard[..1]));
        let (code, _, err) = testbench(&[
            "run",
            scenario.to_str().unwrap(),
            "--shard",
            shard,
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert_eq!(code, 1, "shard {shard}: {err}");
    }
    let merged = out.join("merged");
    let (code, _, err) = testbench(&[
        "merge",
        out.join("shard_0/sharded").to_str().unwrap(),
        out.join("shard_1/sharded").to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "merge: {err}");
    assert_eq!(csv_rows(&merged.join("sharded/cases.csv")).len(), 4);
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn a_bundled_scenario_whose_program_never_starts_exits_1_and_says_it_has_nothing_to_draw() {
    // python_force_pi judges by a requirement, whose error-RMS limit depends on when the
    // case made contact: with no contact, no figure has a point, not even its limit
    for (command, reason) in [
        (r#"["false"]"#, "exited: exit code 1"),
        (
            r#"["sleep", "1000"], start_timeout: 1.0"#,
            "no hello reply within 1 s (start_timeout)",
        ),
    ] {
        let out = scratch("never-starts");
        let edit = (
            r#"["python3", "../examples/controllers/force_pi.py"]"#,
            command,
        );
        let scenario = edited_scenario("python_force_pi", &[edit], &out);
        let (code, _, err) = testbench(&[
            "run",
            scenario.to_str().unwrap(),
            "--cases",
            "4",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 1, "{command}: {err}");
        let dir = out.join("python_force_pi");
        assert_complete(&dir, 4, command);
        for row in csv_rows(&dir.join("cases.csv")) {
            assert!(
                row["reasons"].contains(reason),
                "{command}: {}",
                row["reasons"]
            );
        }
        let svg = std::fs::read_to_string(dir.join("plots/force_rms_vs_stiffness.svg")).unwrap();
        assert!(svg.contains("nothing to draw"), "{command}");
        std::fs::remove_dir_all(&out).unwrap();
    }
}

/// Whether process `pid` still exists (a zombie counts: nothing reaped it).
fn exists(pid: u32) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
}

/// The pids the programs' children left in `folder`.
fn children(folder: &Path) -> Vec<u32> {
    std::fs::read_dir(folder)
        .unwrap()
        .map(|f| {
            let name = f.unwrap().file_name().into_string().unwrap();
            name.strip_prefix("child_").unwrap().parse().unwrap()
        })
        .collect()
}

#[test]
fn a_program_that_forks_and_exits_fails_at_once_and_leaves_no_process() {
    let out = scratch("fork-child");
    let pids = out.join("pids");
    std::fs::create_dir(&pids).unwrap();
    // a case that waited for the child's pipe to close would fail as hung, not as exited
    let command = misbehave("fork_child", &[pids.to_str().unwrap()], true);
    let (code, err, dir) = run(&out, "fork_child", &command, 3);
    assert_eq!(code, 1, "{err}");
    for row in csv_rows(&dir.join("cases.csv")) {
        assert!(
            row["reasons"].contains("exited: exit code 0"),
            "case {}: {}",
            row["case"],
            row["reasons"]
        );
    }
    let left = children(&pids);
    // the three cases and the step check's reruns each started a program
    assert!(left.len() >= 3, "{left:?}");
    let alive: Vec<u32> = left.into_iter().filter(|&p| exists(p)).collect();
    assert!(alive.is_empty(), "left running: {alive:?}");
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn the_children_of_programs_that_serve_well_end_with_the_run() {
    let out = scratch("background-child");
    let pids = out.join("pids");
    std::fs::create_dir(&pids).unwrap();
    let command = misbehave("background_child", &[pids.to_str().unwrap()], false);
    let (_, err, dir) = run(&out, "background_child", &command, 4);
    for row in csv_rows(&dir.join("cases.csv")) {
        assert!(
            !row["reasons"].contains("controller"),
            "case {}: {} ({err})",
            row["case"],
            row["reasons"]
        );
    }
    let left = children(&pids);
    assert!(!left.is_empty());
    let alive: Vec<u32> = left.into_iter().filter(|&p| exists(p)).collect();
    assert!(alive.is_empty(), "left running: {alive:?}");
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn a_program_flooding_stderr_keeps_a_log_of_bounded_size() {
    let out = scratch("stderr-flood");
    // 64 KiB per control period, 300 periods: 19.7 MB per case
    let (_, err, dir) = run(&out, "flood", &misbehave("stderr_flood", &[], false), 2);
    for case in 0..2 {
        let log = dir.join(format!("controller_logs/case_{case:04}.log"));
        let size = std::fs::metadata(&log).unwrap().len();
        assert!(size < 5 << 20, "case {case}: {size} bytes ({err})");
        let text = std::fs::read_to_string(&log).unwrap();
        assert!(
            text[..1 << 20].contains(&format!("reset case {case}\n")),
            "case {case}"
        );
        let dropped: u64 = text
            .split("[testbench: ")
            .nth(1)
            .and_then(|t| t.split(' ').next())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("case {case}: no line on what was dropped"));
        assert!(dropped > 15_000_000, "case {case}: {dropped} bytes dropped");
        // the last MiB follows the line on what was dropped
        let tail = text.split_once("MiB]\n").unwrap().1;
        assert_eq!(tail.len(), 1 << 20, "case {case}: the end kept");
    }
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn a_program_that_crashes_leaves_its_log_with_the_traceback() {
    let out = scratch("crash-log");
    let (code, err, dir) = run(&out, "crash_log", &misbehave("crash", &[], false), 3);
    assert_eq!(code, 1, "{err}");
    let log = std::fs::read_to_string(dir.join("controller_logs/case_0001.log"))
        .unwrap_or_else(|e| panic!("case 1's log: {e}"));
    assert!(log.contains("reset case 1"), "{log}");
    assert!(log.contains("Traceback (most recent call last)"), "{log}");
    assert!(
        log.contains("RuntimeError: the controller gave up"),
        "{log}"
    );
    std::fs::remove_dir_all(&out).unwrap();
}
