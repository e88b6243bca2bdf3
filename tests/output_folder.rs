//! An output folder holds one run whole: a second run on it is refused, a run that fails
//! leaves the previous one untouched, a run's files replace the previous run's, and a
//! scheduler's signals keep the finished cases.

mod common;

use common::{scratch, testbench};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::Receiver;

const QUICK: &str = "tests/scenarios/quick.ron";

/// `testbench run` of the quick scenario into `out` with `extra` arguments, started with
/// its stderr read line by line.
fn spawn(out: &Path, extra: &[&str]) -> (Child, Receiver<String>) {
    spawn_in_shell(out, extra, "")
}

/// [`spawn`] through `bash -c`, after the shell's `prelude` (a trap, a limit).
fn spawn_in_shell(out: &Path, extra: &[&str], prelude: &str) -> (Child, Receiver<String>) {
    let mut command = Command::new("bash");
    command
        .arg("-c")
        .arg(format!("{prelude} exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_testbench"))
        .args(["run", QUICK, "--out", out.to_str().unwrap()])
        .args(extra);
    let mut child = command
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (send, lines) = std::sync::mpsc::channel();
    let pipe = child.stderr.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(pipe).lines().map_while(Result::ok) {
            let _ = send.send(line);
        }
    });
    (child, lines)
}

/// Waits for the line the run prints as its cases start (its folder claimed, its
/// interrupt handler in place); gives the lines so far.
fn started(lines: &Receiver<String>) -> Vec<String> {
    let mut said = Vec::new();
    loop {
        let line = lines
            .recv_timeout(std::time::Duration::from_secs(600))
            .unwrap_or_else(|e| panic!("the run never said it started ({e}): {said:?}"));
        let starting = line.contains("cases, results in");
        said.push(line);
        if starting {
            return said;
        }
    }
}

fn signal(child: &Child, name: &str) {
    let sent = Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// Every file under `dir` with its bytes, by path relative to `dir`.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<(PathBuf, Vec<u8>)>) {
        for e in std::fs::read_dir(dir).unwrap().map(Result::unwrap) {
            let path = e.path();
            if path.is_dir() {
                walk(root, &path, out);
            } else {
                let bytes = std::fs::read(&path).unwrap();
                out.push((path.strip_prefix(root).unwrap().to_path_buf(), bytes));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// Entries of `dir` whose names start with a dot: a run's lock, staging folder or
/// temporary files.
fn hidden(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|r| {
            r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .filter(|n| n.starts_with('.'))
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn a_second_run_on_a_folder_in_use_is_refused_and_the_first_keeps_its_files() {
    let d = scratch("folder-busy");
    let (mut first, lines) = spawn(&d, &["--cases", "8", "--seed", "7", "--threads", "1"]);
    started(&lines);
    let (code, out, err) = testbench(&[
        "run",
        QUICK,
        "--cases",
        "2",
        "--seed",
        "99",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(out.is_empty());
    assert!(
        err.contains(&format!("(process {})", first.id())) && err.contains("--out"),
        "{err}"
    );
    let status = first.wait().unwrap();
    assert_eq!(status.code(), Some(0));
    let run = d.join("quick");
    let s = summary(&run);
    assert_eq!(s["seed"], 7, "{s}");
    assert_eq!(s["cases"], 8, "{s}");
    assert_eq!(common::csv_rows(&run.join("cases.csv")).len(), 8);
    let recording = common::rrd::decode(&run.join("recording.rrd"));
    assert!(!recording.entities.is_empty());
    if let Ok(rerun) = std::env::var("RERUN_VIEWER") {
        // the viewer's own check of the file, where CI installs it
        let cli = Path::new(&rerun);
        let verified = Command::new(cli)
            .args(["rrd", "verify"])
            .arg(run.join("recording.rrd"))
            .output()
            .unwrap();
        assert!(
            verified.status.success(),
            "{}",
            String::from_utf8_lossy(&verified.stderr)
        );
    }
    assert!(hidden(&d).is_empty(), "{:?}", hidden(&d));
    assert!(hidden(&run).is_empty(), "{:?}", hidden(&run));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_run_that_cannot_write_its_files_leaves_the_previous_run_byte_identical() {
    let d = scratch("folder-full");
    let (code, _, err) = testbench(&["run", QUICK, "--seed", "7", "--out", d.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let before = snapshot(&d.join("quick"));
    assert!(before.iter().any(|(p, _)| p.starts_with("plots")));
    // no file may grow past 64 KiB: the recording and the plots cannot be written, as
    // on a full disk (ignoring SIGXFSZ makes the write fail instead of the process)
    let (mut child, lines) = spawn_in_shell(
        &d,
        &["--seed", "99", "--quiet"],
        "trap '' XFSZ; ulimit -f 64;",
    );
    let status = child.wait().unwrap();
    let said: Vec<String> = lines.try_iter().collect();
    let said = said.join("\n");
    assert_eq!(status.code(), Some(2), "{said}");
    assert!(said.contains("File too large"), "{said}");
    assert!(
        said.contains(&format!(
            "{} holds its previous results, untouched",
            d.join("quick").display()
        )),
        "{said}"
    );
    assert!(!said.contains("testbench-staging"), "{said}");
    assert!(
        snapshot(&d.join("quick")) == before,
        "the previous run changed"
    );
    assert!(hidden(&d).is_empty(), "{:?}", hidden(&d));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_run_replaces_every_file_of_the_previous_one_it_owns() {
    let d = scratch("folder-stale");
    let out = d.to_str().unwrap();
    let (code, _, err) = testbench(&[
        "run", QUICK, "--traces", "--shard", "0/2", "--out", out, "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let run = d.join("quick");
    for file in ["shard.ron", "recording.rrd", "traces"] {
        assert!(run.join(file).exists(), "{file}");
    }
    // a reproduction of one case lives beside the run, and is not the run's to remove
    let (code, _, err) = testbench(&["run", QUICK, "--case", "1", "--out", out, "--quiet"]);
    assert_eq!(code, 0, "{err}");
    std::fs::write(run.join("plots/not_a_figure_of_this_run.png"), "stale").unwrap();
    std::fs::write(run.join("notes.txt"), "the user's").unwrap();
    let (code, _, err) = testbench(&["run", QUICK, "--record", "None", "--out", out, "--quiet"]);
    assert_eq!(code, 0, "{err}");
    for file in [
        "shard.ron",
        "recording.rrd",
        "traces",
        "plots/not_a_figure_of_this_run.png",
    ] {
        assert!(
            !run.join(file).exists(),
            "{file} of the previous run stayed"
        );
    }
    assert_eq!(summary(&run)["cases"], 6);
    assert!(run.join("case_0001/summary.json").exists());
    assert!(run.join("notes.txt").exists(), "a file no run writes stays");
    // the merge of the one shard is refused: it is no longer there
    let (code, _, _) = testbench(&["merge", run.to_str().unwrap(), "--out", out]);
    assert_eq!(code, 2);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_merge_into_a_shards_own_folder_is_refused() {
    let d = scratch("folder-merge");
    let out = d.to_str().unwrap();
    let (code, _, err) = testbench(&[
        "run", QUICK, "--shard", "0/1", "--record", "None", "--out", out, "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let before = snapshot(&d.join("quick"));
    let (code, _, err) = testbench(&["merge", d.join("quick").to_str().unwrap(), "--out", out]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("holds a shard's partial result"), "{err}");
    assert!(snapshot(&d.join("quick")) == before);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_killed_runs_leftovers_go_with_the_next_run() {
    let d = scratch("folder-killed");
    let (mut child, lines) = spawn(&d, &["--threads", "1"]);
    started(&lines);
    signal(&child, "KILL");
    child.wait().unwrap();
    assert!(
        hidden(&d).iter().any(|n| n.contains("staging")),
        "{:?}",
        hidden(&d)
    );
    assert!(!d.join("quick/summary.json").exists());
    let (code, _, err) = testbench(&["run", QUICK, "--out", d.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 0, "{err}");
    assert!(hidden(&d).is_empty(), "{:?}", hidden(&d));
    assert_eq!(summary(&d.join("quick"))["cases"], 6);
    std::fs::remove_dir_all(&d).unwrap();
}

/// A run stopped by `name` at the start of its cases: exit 130, the finished cases written
/// and marked interrupted, nothing of the run left half-way.
fn stopped_by(name: &str, prelude: &str) {
    let d = scratch(&format!("signal-{name}"));
    let (mut child, lines) = spawn_in_shell(&d, &["--threads", "1", "--cases", "64"], prelude);
    let mut said = started(&lines);
    signal(&child, name);
    let status = child.wait().unwrap();
    said.extend(lines.try_iter());
    assert_eq!(status.code(), Some(130), "{}", said.join("\n"));
    let run = d.join("quick");
    let s = summary(&run);
    assert_eq!(s["interrupted"], true, "{s}");
    let done = s["cases"].as_u64().unwrap();
    assert!(done < 64, "{done} cases");
    assert_eq!(common::csv_rows(&run.join("cases.csv")).len() as u64, done);
    assert!(hidden(&d).is_empty(), "{:?}", hidden(&d));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn sigterm_keeps_the_finished_cases_as_ctrl_c_does() {
    stopped_by("TERM", "");
}

#[test]
fn sighup_keeps_the_finished_cases_as_ctrl_c_does() {
    stopped_by("HUP", "");
}

#[test]
fn a_run_started_with_sigint_ignored_keeps_it_ignored_and_stops_on_sigterm() {
    let d = scratch("signal-ignored");
    let (mut child, lines) =
        spawn_in_shell(&d, &["--threads", "1", "--cases", "64"], "trap '' INT;");
    let mut said = started(&lines);
    signal(&child, "INT");
    // then SIGTERM: had the SIGINT been taken, this second signal would quit at once,
    // with no summary
    signal(&child, "TERM");
    let status = child.wait().unwrap();
    said.extend(lines.try_iter());
    assert_eq!(status.code(), Some(130), "{}", said.join("\n"));
    let interrupted = said.iter().filter(|l| l.contains("interrupted:")).count();
    assert_eq!(interrupted, 1, "{}", said.join("\n"));
    assert_eq!(summary(&d.join("quick"))["interrupted"], true);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn merge_names_the_shard_that_sigterm_stopped() {
    let d = scratch("signal-shard");
    let (a, b) = (d.join("a"), d.join("b"));
    let shard = ["--shard", "0/2", "--cases", "64", "--threads", "1"];
    let (mut child, lines) = spawn(&a, &shard);
    started(&lines);
    signal(&child, "TERM");
    assert_eq!(child.wait().unwrap().code(), Some(130));
    let (code, _, err) = testbench(&[
        "run",
        QUICK,
        "--shard",
        "1/2",
        "--cases",
        "64",
        "--record",
        "None",
        "--quiet",
        "--out",
        b.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let merged = d.join("merged");
    // from another folder: the shards' scenario is found all the same
    let out = Command::new(env!("CARGO_BIN_EXE_testbench"))
        .current_dir("/")
        .args([
            "merge",
            a.to_str().unwrap(),
            b.to_str().unwrap(),
            "--quiet",
            "--out",
        ])
        .arg(&merged)
        .output()
        .unwrap();
    let (code, err) = (
        out.status.code().unwrap(),
        String::from_utf8_lossy(&out.stderr),
    );
    assert_eq!(code, 130, "{err}");
    assert!(
        err.contains(&format!("shard 0/2 ({}) was interrupted", a.display())),
        "{err}"
    );
    assert!(!err.contains("shard 1/2"), "{err}");
    assert_eq!(summary(&merged.join("quick"))["interrupted"], true);
    std::fs::remove_dir_all(&d).unwrap();
}
