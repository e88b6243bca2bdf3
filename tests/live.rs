//! `run --connect` into a real viewer on loopback that saves what it receives
//! (`rerun --port P --save FILE`): cases arrive piece by piece while they simulate, two at
//! a time on two threads, with the same samples as the file recording; a viewer that goes
//! away mid-run leaves the run to finish.
//!
//! `RERUN_VIEWER` names the viewer (`rerun` of rerun-sdk 0.36.3). The tests are ignored
//! by a plain `cargo test`; `.ci/run` installs the viewer and runs them with `--ignored`,
//! where a missing viewer fails them.

use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::rrd::decode;
use common::scratch;

const QUICK: &str = "tests/scenarios/quick.ron";

/// The viewer's command; the test fails where it is not installed.
fn viewer_command() -> PathBuf {
    std::env::var_os("RERUN_VIEWER")
        .map(PathBuf::from)
        .expect("RERUN_VIEWER must name rerun-sdk 0.36.3's rerun (pip install rerun-sdk==0.36.3; see .ci/run)")
}

/// A viewer saving what it receives to `file`, listening on a free port, in a process
/// group of its own (the `rerun` of rerun-sdk is a Python script that starts the viewer).
struct SavingViewer {
    child: Child,
    url: String,
}

impl SavingViewer {
    fn start(command: &Path, file: &Path) -> Self {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let mut viewer = Command::new(command);
        viewer
            .args(["--port", &port.to_string(), "--save"])
            .arg(file)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .process_group(0);
        // A test run started in the background of a shell (`cargo test &`, nohup, some CI
        // runners) ignores SIGINT, and its children inherit that: the viewer would never
        // see the Ctrl-C that completes its file. It gets the default back.
        unsafe {
            viewer.pre_exec(|| {
                libc::signal(libc::SIGINT, libc::SIG_DFL);
                Ok(())
            })
        };
        let child = viewer.spawn().expect("start the viewer");
        // listening three probes in a row, 100 ms apart: once, seen under load, a first
        // probe was answered and the run's own, just after, was not
        let (started, mut answered) = (Instant::now(), 0);
        while answered < 3 {
            let waited = started.elapsed();
            assert!(waited < Duration::from_secs(60), "viewer did not listen");
            std::thread::sleep(Duration::from_millis(100));
            let up = std::net::TcpStream::connect(("127.0.0.1", port)).is_ok();
            answered = if up { answered + 1 } else { 0 };
        }
        Self {
            child,
            url: format!("rerun+http://127.0.0.1:{port}/proxy"),
        }
    }

    /// Sends `signal` to the viewer's process group and waits for it to exit (a viewer
    /// still there after a minute fails the test, and is killed, rather than hang it).
    fn signal(mut self, signal: i32) {
        let group = -(self.child.id() as i32);
        unsafe { libc::kill(group, signal) };
        let started = Instant::now();
        while self.child.try_wait().unwrap().is_none() {
            if started.elapsed() > Duration::from_secs(60) {
                unsafe { libc::kill(group, libc::SIGKILL) };
                panic!("the viewer did not exit on signal {signal}");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

fn run(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_testbench"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run testbench")
}

#[test]
#[ignore = "needs RERUN_VIEWER (pip install rerun-sdk==0.36.3; .ci/run runs it)"]
fn cases_stream_while_they_run_with_the_file_recordings_samples() {
    let command = viewer_command();
    let d = scratch("live");
    // quick.ron's cases, 5 s long: a case streams a piece every 50 ms of wall time at most
    let text = std::fs::read_to_string(QUICK).unwrap();
    let assets = concat!(env!("CARGO_MANIFEST_DIR"), "/assets");
    let long = text
        .replace("../../assets", assets)
        .replace("duration: 1.0", "duration: 5.0");
    let scenario = d.join("quick.ron");
    std::fs::write(&scenario, long).unwrap();
    let saved = d.join("live.rrd");
    let viewer = SavingViewer::start(&command, &saved);
    let out = d.to_str().unwrap();
    let scenario = scenario.to_str().unwrap();
    let args = [
        "run",
        scenario,
        "--cases",
        "12",
        "--threads",
        "2",
        "--quiet",
    ];
    let child = run(&[
        &args[..],
        &["--record", "All", "--out", out, "--connect", &viewer.url],
    ]
    .concat());
    let done = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("viewer"), "{stderr}");
    // Ctrl-C: the viewer completes its file and quits
    viewer.signal(libc::SIGINT);

    let live = decode(&saved);
    let file = decode(&d.join("quick/recording.rrd"));
    // each case's force is logged in pieces while it runs, all of them before its verdict
    // (times from the row ids: when each row was logged)
    let logged = |entity: &str| -> Vec<(u64, u64)> {
        (live.chunks.iter())
            .filter(|(e, _, _)| e == entity)
            .map(|&(_, first, last)| (first, last))
            .collect()
    };
    let mut spans = Vec::new();
    for i in 0..12 {
        let mut pieces = logged(&format!("/cases/{i:04}/force/f_s"));
        pieces.sort();
        let info = logged(&format!("/cases/{i:04}/info"));
        assert_eq!(info.len(), 1, "case {i}");
        let finished = info[0].0;
        assert!(pieces.iter().all(|p| p.1 < finished), "case {i}");
        // the series' style when the case starts, then its samples
        let distinct: std::collections::BTreeSet<_> = pieces.iter().map(|p| p.0).collect();
        assert!(
            distinct.len() >= 4,
            "case {i}: logged at {} times",
            distinct.len()
        );
        spans.push((pieces[0].0, finished));
    }
    // the first case's samples come before the last case has finished, and two cases
    // stream at once
    let last_finish = spans.iter().map(|s| s.1).max().unwrap();
    assert!(spans[0].0 < last_finish);
    let overlapping =
        (0..12).any(|a| (0..a).any(|b| spans[a].0 < spans[b].1 && spans[b].0 < spans[a].1));
    assert!(
        overlapping,
        "no two cases streamed at the same time: {spans:?}"
    );
    // the samples: every series of every case as in the file
    let cases = |d: &common::rrd::Decoded| -> Vec<(String, Vec<(i64, f64)>)> {
        (d.scalars.iter())
            .filter(|(e, _)| e.starts_with("/cases/"))
            .map(|(e, v)| (e.clone(), v.clone()))
            .collect()
    };
    let (streamed, recorded) = (cases(&live), cases(&file));
    assert_eq!(streamed.len(), recorded.len());
    // nine force and position series, three joints, the controller's h_out
    assert_eq!(streamed.len(), 12 * (9 + 3 + 1));
    assert!(
        streamed == recorded,
        "the streamed samples differ from the file's"
    );
    for name in ["force_rms", "steady_state"] {
        let path = format!("/summary/{name}/pass");
        assert_eq!(live.scalars.get(&path), file.scalars.get(&path), "{path}");
    }
    assert!(live.entities.iter().any(|e| e == "/run/status"));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
#[ignore = "needs RERUN_VIEWER (pip install rerun-sdk==0.36.3; .ci/run runs it)"]
fn a_viewer_that_goes_away_leaves_the_run_to_finish() {
    let command = viewer_command();
    let d = scratch("live-gone");
    let saved = d.join("live.rrd");
    let viewer = SavingViewer::start(&command, &saved);
    let out = d.to_str().unwrap();
    let args = ["run", QUICK, "--cases", "200", "--threads", "1", "--quiet"];
    let child = run(&[&args[..], &["--out", out, "--connect", &viewer.url]].concat());
    // the viewer dies once the stream has begun
    let started = Instant::now();
    while std::fs::metadata(&saved).map_or(0, |m| m.len()) < 100_000 {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "nothing streamed"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    viewer.signal(libc::SIGKILL);
    let done = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(0), "{stderr}");
    assert_eq!(stderr.matches("went away").count(), 1, "{stderr}");
    let table = std::fs::read_to_string(d.join("quick/cases.csv")).unwrap();
    assert_eq!(table.lines().count(), 201, "every case in cases.csv");
    assert!(d.join("quick/recording.rrd").exists());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
#[ignore = "needs RERUN_VIEWER (pip install rerun-sdk==0.36.3; .ci/run runs it)"]
fn record_none_with_connect_streams_and_writes_no_file() {
    let command = viewer_command();
    let d = scratch("live-none");
    let saved = d.join("live.rrd");
    let viewer = SavingViewer::start(&command, &saved);
    let out = d.to_str().unwrap();
    let args = ["run", QUICK, "--cases", "2", "--quiet", "--record", "None"];
    let done = run(&[&args[..], &["--out", out, "--connect", &viewer.url]].concat())
        .wait_with_output()
        .unwrap();
    assert_eq!(
        done.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    viewer.signal(libc::SIGINT);
    assert!(!d.join("quick/recording.rrd").exists());
    assert!(d.join("quick/cases.csv").exists());
    let live = decode(&saved);
    for i in 0..2 {
        assert!(
            live.scalars
                .contains_key(&format!("/cases/{i:04}/force/f_s")),
            "case {i}"
        );
    }
    std::fs::remove_dir_all(&d).unwrap();
}
