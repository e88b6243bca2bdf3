//! A CI gate must not crash, hang or pass by accident: the bad-input corpus, a forced
//! divergence, a forced panic, an interrupted run, a timed-out case, and thread-count
//! invariance while another process loads the CPU.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_testbench"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("testbench-rel-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn rows(path: &Path) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    r.records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect()
}

/// Every file in `tests/bad_scenarios/` starts with `// expect: <message>`.
#[test]
fn bad_input_corpus_gives_its_message_exit_2_and_nothing_written() {
    let mut n = 0;
    for entry in std::fs::read_dir("tests/bad_scenarios").unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let expect = text
            .lines()
            .next()
            .unwrap()
            .strip_prefix("// expect: ")
            .unwrap();
        for cmd in ["check", "run"] {
            let out_dir = scratch(&format!("bad-{n}"));
            let out = bin()
                .args(
                    [
                        cmd,
                        path.to_str().unwrap(),
                        "--out",
                        out_dir.to_str().unwrap(),
                    ]
                    .iter()
                    .take(if cmd == "check" { 2 } else { 4 }),
                )
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{}: {err}", path.display());
            assert!(
                err.contains(expect),
                "{}: expected '{expect}', got {err}",
                path.display()
            );
            assert!(
                err.starts_with(&format!("error: {}:", path.display())),
                "{err}"
            );
            assert!(!err.contains("panicked"), "{err}");
            for internal in ["identifier", "r#", "Unexpected missing"] {
                assert!(!err.contains(internal), "RON's wording: {err}");
            }
            assert!(!out_dir.exists(), "{}: output written", path.display());
        }
        n += 1;
    }
    assert!(n >= 20, "the corpus has {n} files");
}

const DIVERGING: &str = include_str!("fixtures/diverging.ron");

/// Case 1's model error makes the loop unstable (a runaway); case 0 is the same loop with
/// an exact model.
#[test]
fn a_diverging_case_fails_with_its_reason_and_time_and_the_others_are_unaffected() {
    let path = Path::new("tests/scenarios").join(format!("diverging_{}.ron", std::process::id()));
    std::fs::write(&path, DIVERGING).unwrap();
    let d = scratch("diverge");
    let out = bin()
        .args([
            "run",
            path.to_str().unwrap(),
            "--quiet",
            "--out",
            d.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    std::fs::remove_file(&path).unwrap();
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = rows(&d.join("diverging/cases.csv"));
    assert_eq!(r.len(), 2);
    let reasons = |row: &Vec<String>| row[row.len() - 1].clone();
    assert_eq!(r[0][0], "0");
    assert!(
        reasons(&r[0]).is_empty(),
        "the exact model passes: {}",
        reasons(&r[0])
    );
    assert!(
        reasons(&r[1]).starts_with("diverged at t = "),
        "{}",
        reasons(&r[1])
    );
    assert!(
        reasons(&r[1]).contains("runaway") || reasons(&r[1]).contains("deflected"),
        "{}",
        reasons(&r[1])
    );
    // a joint's runaway names the joint
    if reasons(&r[1]).contains("rad/s") {
        assert!(
            reasons(&r[1]).contains(" of joint 'j"),
            "{}",
            reasons(&r[1])
        );
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("diverging/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["robustness"]["diverged"], 1);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_panicking_case_is_reported_and_the_run_completes() {
    let d = scratch("panic");
    let out = bin()
        .args([
            "run",
            "tests/scenarios/quick.ron",
            "--inject-panic",
            "2",
            "--out",
            d.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1));
    assert!(!stderr.contains("panicked"), "{stderr}");
    let r = rows(&d.join("quick/cases.csv"));
    assert_eq!(r.len(), 6, "every other case's results are written");
    for row in &r {
        let reasons = &row[row.len() - 1];
        if row[0] == "2" {
            assert!(
                reasons.contains("testbench error (panic): fault injected"),
                "{reasons}"
            );
        } else {
            assert!(reasons.is_empty(), "case {}: {reasons}", row[0]);
        }
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn ctrl_c_writes_the_finished_cases_and_exits_130() {
    let d = scratch("interrupt");
    let mut child = bin()
        .args([
            "run",
            "scenarios/stiffness_sweep.ron",
            "--threads",
            "1",
            "--out",
            d.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // the run says on stderr when its interrupt handler is in place and the cases start:
    // interrupt at that line, whatever the machine's speed
    let (lines, stderr) = std::sync::mpsc::channel();
    let pipe = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        for line in BufReader::new(pipe).lines().map_while(Result::ok) {
            let _ = lines.send(line);
        }
    });
    let mut said = Vec::new();
    loop {
        let line = stderr
            .recv_timeout(std::time::Duration::from_secs(600))
            .unwrap_or_else(|e| panic!("the run never said it started ({e}): {said:?}"));
        let starting = line.contains("cases, results in");
        said.push(line);
        if starting {
            break;
        }
    }
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    reader.join().unwrap();
    said.extend(stderr.try_iter());
    assert_eq!(status.code(), Some(130), "{}", said.join("\n"));
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(d.join("stiffness_sweep/summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(summary["interrupted"], true);
    let done = summary["cases"].as_u64().unwrap();
    assert!(done < 64, "{done} cases");
    assert_eq!(
        rows(&d.join("stiffness_sweep/cases.csv")).len() as u64,
        done
    );
    assert_eq!(summary["step_check"]["status"], "skipped");
    // a figure needs a finished case; none is drawn half
    let plots = d.join("stiffness_sweep/plots");
    assert_eq!(plots.is_dir(), done > 0, "{done} cases");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_case_past_its_time_limit_fails_as_timed_out() {
    let d = scratch("timeout");
    let out = bin()
        .args([
            "run",
            "tests/scenarios/quick.ron",
            "--case-timeout",
            "0.001",
            "--quiet",
            "--out",
            d.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let r = rows(&d.join("quick/cases.csv"));
    assert!(
        r.iter().all(|row| row[row.len() - 1].contains("timed out")),
        "{r:?}"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn results_do_not_depend_on_threads_or_load() {
    // two busy processes compete for the two cores while the runs go on
    let load: Vec<_> = (0..2)
        .map(|_| {
            Command::new("sh")
                .args(["-c", "while :; do :; done"])
                .spawn()
                .unwrap()
        })
        .collect();
    let d = scratch("load");
    let mut csvs = Vec::new();
    for threads in ["1", "2", "4"] {
        let out_dir = d.join(threads);
        let out = bin()
            .args([
                "run",
                "tests/scenarios/quick.ron",
                "--threads",
                threads,
                "--quiet",
                "--out",
                out_dir.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0));
        csvs.push(std::fs::read(out_dir.join("quick/cases.csv")).unwrap());
    }
    for mut p in load {
        let _ = p.kill();
        let _ = p.wait();
    }
    assert_eq!(csvs[0], csvs[1], "1 vs 2 threads");
    assert_eq!(csvs[0], csvs[2], "1 vs 4 threads");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn version_names_the_physics_engine() {
    let out = bin().arg("--version").output().unwrap();
    let v = String::from_utf8_lossy(&out.stdout);
    assert!(v.contains("rapier3d-f64 0.36"), "{v}");
}

/// Every file and folder under `dir`, with its permission bits.
fn modes(dir: &Path, out: &mut Vec<(PathBuf, u32)>) {
    use std::os::unix::fs::PermissionsExt;
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        out.push((
            p.clone(),
            p.metadata().unwrap().permissions().mode() & 0o777,
        ));
        if p.is_dir() {
            modes(&p, out);
        }
    }
}

#[test]
fn outputs_have_the_mode_a_plain_create_gives() {
    let d = scratch("modes");
    // a shell sets the umask a CI job or a teammate's login typically has
    let out = Command::new("sh")
        .arg("-c")
        .arg("umask 022; exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_testbench"))
        .args([
            "run",
            "tests/scenarios/quick.ron",
            "--traces",
            "--record",
            "All",
            "--quiet",
            "--out",
            d.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut found = Vec::new();
    modes(&d.join("quick"), &mut found);
    assert!(found.iter().any(|(p, _)| p.ends_with("summary.json")));
    assert!(found
        .iter()
        .any(|(p, _)| p.ends_with("plots/force_rms_vs_stiffness.png")));
    for (path, mode) in &found {
        let expected = if path.is_dir() { 0o755 } else { 0o644 };
        assert_eq!(*mode, expected, "{}: {mode:o}", path.display());
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn an_fmu_host_without_a_readable_config_is_bad_input() {
    for config in ["/dev/null", "/nonexistent/fmu.json"] {
        let out = bin().args(["fmu-host", config]).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{config}: {err}");
        assert!(err.starts_with(config), "{err}");
    }
}

#[test]
fn inputs_beyond_the_numerics_are_bad_input_at_once() {
    // each once hung, panicked or printed NaN poles as a verdict
    // (a command-line argument is at most 128 KiB; the parser's own test nests 100 000)
    let deep = format!("{}s+1{}", "(".repeat(60_000), ")".repeat(60_000));
    let cases: [(&[&str], &str); 8] = [
        (&["design", "--env", "1e-300"], "outside the range"),
        (&["design", "--env", "1e-310"], "outside the range"),
        (&["design", "--env", "1e300"], "outside the range"),
        (
            &["design", "--env", "1e-100"],
            "outside the range the analysis handles",
        ),
        (
            &["analyze", "--h", "1/(s-1e200)"],
            "beyond the supported magnitude",
        ),
        (
            &["analyze", "--h", "1/(s+1e300)"],
            "beyond the supported magnitude",
        ),
        (
            &["analyze", "--h", "1e308*(s+1)/(s+2)"],
            "outside the range",
        ),
        (&["design", "--w1", &deep], "nested more than 100 deep"),
    ];
    for (args, expect) in cases {
        let (code, err, kib) = run_measured(args);
        assert_eq!(code, Some(2), "{}: {err}", args[2].len());
        assert!(err.contains(expect), "{err}");
        assert!(err.len() < 400, "a one-line message: {err}");
        assert!(kib < 100 * 1024, "{}: {kib} KiB", args[2].len());
    }
}

/// A URDF whose joint is its own link's parent and child, and one whose joints form a
/// cycle, through `arm` and through a scenario's `check` and `run`: exit 2 naming the
/// joints, under 100 MB (each once grew to 2 GB, or panicked).
#[test]
fn urdf_cycles_are_bad_input_at_once() {
    let dir = scratch("urdf-cycles");
    std::fs::create_dir_all(&dir).unwrap();
    let planar = std::fs::read_to_string("assets/planar3.urdf").unwrap();
    let own = planar.replace(r#"<parent link="link2"/>"#, r#"<parent link="link3"/>"#);
    let cycle = planar.replace(r#"<parent link="base_link"/>"#, r#"<parent link="link2"/>"#);
    assert!(own != planar && cycle != planar);
    for (name, text) in [("own", own), ("cycle", cycle)] {
        let urdf = dir.join(format!("{name}.urdf"));
        std::fs::write(&urdf, text).unwrap();
        let scenario = std::fs::read_to_string("scenarios/stiffness_sweep.ron")
            .unwrap()
            .replace("\"../assets/planar3.urdf\"", &format!("{urdf:?}"));
        let ron = dir.join(format!("{name}.ron"));
        std::fs::write(&ron, scenario).unwrap();
        let out = dir.join(format!("{name}-out"));
        let (urdf, ron, out) = (
            urdf.to_str().unwrap(),
            ron.to_str().unwrap(),
            out.to_str().unwrap(),
        );
        for args in [
            &["arm", urdf][..],
            &["check", ron],
            &["run", ron, "--out", out],
        ] {
            let (code, err, kib) = run_measured(args);
            assert_eq!(code, Some(2), "{name} {args:?}: {err}");
            assert!(
                err.contains("cycle") || err.contains("both its parent and its child"),
                "{name}: {err}"
            );
            assert!(kib < 100 * 1024, "{name} {args:?}: {kib} KiB");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Runs the testbench with `args` and gives back its exit code, its stderr and its peak
/// resident memory in KiB (`wait4`'s `ru_maxrss`, of that child alone).
#[expect(
    clippy::zombie_processes,
    reason = "wait4 reaps it, with its resource usage"
)]
fn run_measured(args: &[&str]) -> (Option<i32>, String, i64) {
    use std::io::Read;
    use std::os::unix::process::ExitStatusExt;
    let mut child = bin()
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let mut status = 0;
    // SAFETY: a zeroed rusage is a valid value, and the pid is our own unwaited child.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let pid = unsafe { libc::wait4(child.id() as i32, &mut status, 0, &mut usage) };
    assert_eq!(pid, child.id() as i32, "wait4");
    let code = std::process::ExitStatus::from_raw(status).code();
    (code, err, usage.ru_maxrss)
}

#[test]
fn check_warns_of_cases_that_take_hours() {
    let d = scratch("long-case");
    std::fs::create_dir_all(&d).unwrap();
    let text = std::fs::read_to_string("tests/scenarios/quick.ron")
        .unwrap()
        .replace(
            "../../assets",
            &format!("{}/assets", env!("CARGO_MANIFEST_DIR")),
        );
    for (dt, warned) in [("0.00025", false), ("1e-9", true)] {
        let path = d.join("quick.ron");
        std::fs::write(&path, text.replace("dt: 0.00025", &format!("dt: {dt}"))).unwrap();
        let out = bin()
            .args(["check", path.to_str().unwrap()])
            .output()
            .unwrap();
        let said = String::from_utf8_lossy(&out.stdout);
        assert_eq!(out.status.code(), Some(0), "{said}");
        assert_eq!(
            said.contains("physics steps per case"),
            warned,
            "dt {dt}: {said}"
        );
        if warned {
            assert!(said.contains("1.00e9 physics steps per case"), "{said}");
            assert!(said.contains("hours or more"), "{said}");
        }
    }
    std::fs::remove_dir_all(&d).unwrap();
}
