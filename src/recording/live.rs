//! The live stream to a running viewer (`testbench run --connect`): every case's traces
//! and 3D scene while it simulates, its verdict and metrics as it finishes, and the run's
//! status. A viewer that goes away ends the stream, not the run.

use super::{case, scene, summary, CaseLabel};
use crate::palette::{GREEN, RED};
use crate::run::{Case, CaseResult, Plan, Tally, TracePiece};
use rerun::sink::{GrpcSink, GrpcSinkConnectionState, LogSink, SinkFlushError};
use rerun::RecordingStream;
use std::collections::BTreeSet;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The gRPC sink, shared with the stream so its connection can be watched.
struct Viewer(Arc<GrpcSink>);

impl LogSink for Viewer {
    fn send(&self, msg: rerun::log::LogMsg) {
        self.0.send(msg);
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        self.0.flush_blocking(timeout)
    }

    fn default_batcher_config(&self) -> rerun::log::ChunkBatcherConfig {
        self.0.default_batcher_config()
    }
}

/// Failures shown in the status, the latest last.
const SHOWN_FAILURES: usize = 12;
/// Finished cases drawn in the live force-error chart (the first this many).
const CHARTED: usize = 10_000;
/// The status is logged at most this often, and when the run ends.
const STATUS_EVERY: Duration = Duration::from_millis(100);

/// What the status document shows.
struct Status {
    total: usize,
    running: BTreeSet<usize>,
    done: usize,
    failed: usize,
    failures: Vec<String>,
    /// `(log10 K_E, force error RMS, passed)` of the charted cases.
    charted: Vec<(f64, f64, bool)>,
    /// When the status was last logged.
    logged: Option<Instant>,
    /// Whether it changed since.
    stale: bool,
}

impl Status {
    /// Whether to log the status at `now`: always when the run has `finished`, otherwise
    /// when it changed and was last logged [`STATUS_EVERY`] ago or more.
    fn due(&self, finished: bool, now: Instant) -> bool {
        finished
            || (self.stale
                && self
                    .logged
                    .is_none_or(|t| now.duration_since(t) >= STATUS_EVERY))
    }

    fn markdown(&self, scenario: &str, finished: bool) -> String {
        use std::fmt::Write;
        let state = if finished { "finished" } else { "running" };
        let mut md = format!("# {scenario}: {state}\n\n");
        let _ = writeln!(
            md,
            "{} of {} cases done: {} pass, {} fail\n",
            self.done,
            self.total,
            self.done - self.failed,
            self.failed
        );
        if !self.running.is_empty() {
            let running: Vec<String> = self.running.iter().map(|i| format!("{i:04}")).collect();
            let _ = writeln!(md, "running: {}\n", running.join(", "));
        }
        if !self.failures.is_empty() {
            let _ = writeln!(md, "## failures (latest {SHOWN_FAILURES})\n");
            for f in &self.failures {
                let _ = writeln!(md, "- {f}");
            }
        }
        md
    }
}

/// The live stream of a run.
pub struct Live {
    rec: RecordingStream,
    sink: Arc<GrpcSink>,
    url: String,
    gone: AtomicBool,
    status: Mutex<Status>,
    scenario: String,
    /// The rows of a trace the stream takes (the file's).
    every: case::Every,
    force_scale: f64,
}

impl Live {
    /// The stream `builder` to the viewer at `uri`, for a run of `total` cases.
    pub fn open(
        builder: rerun::RecordingStreamBuilder,
        (uri, url): (rerun::external::re_uri::ProxyUri, &str),
        p: &Plan,
        total: usize,
        (every, force_scale): (case::Every, f64),
    ) -> rerun::RecordingStreamResult<Self> {
        let sink = Arc::new(GrpcSink::new(uri));
        let rec = builder.set_sinks(vec![Box::new(Viewer(sink.clone())) as Box<dyn LogSink>])?;
        let live = Self {
            rec,
            sink,
            url: url.to_owned(),
            gone: AtomicBool::new(false),
            status: Mutex::new(Status {
                total,
                running: BTreeSet::new(),
                done: 0,
                failed: 0,
                failures: Vec::new(),
                charted: Vec::new(),
                logged: None,
                stale: true,
            }),
            scenario: p.loaded.scenario.name.clone(),
            every,
            force_scale,
        };
        live.log_status(false);
        Ok(live)
    }

    /// The stream.
    pub fn rec(&self) -> &RecordingStream {
        &self.rec
    }

    /// Whether the viewer is still there (as far as the stream knows).
    pub fn connected(&self) -> bool {
        !self.gone.load(Ordering::Relaxed)
    }

    /// Logs the status document and chart when they are due ([`Status::due`]): a change
    /// held back by the rate limit goes out with a later piece of any case.
    fn log_status(&self, finished: bool) {
        let Ok(mut s) = self.status.lock() else {
            return;
        };
        let now = Instant::now();
        if !s.due(finished, now) {
            return;
        }
        (s.logged, s.stale) = (Some(now), false);
        let doc = rerun::TextDocument::from_markdown(s.markdown(&self.scenario, finished));
        let _ = self.rec.log_static("run/status", &doc);
        for (group, pass, rgb) in [("pass", true, GREEN), ("fail", false, RED)] {
            let (x, y): (Vec<f64>, Vec<f64>) = (s.charted.iter())
                .filter(|c| c.2 == pass && c.1.is_finite())
                .map(|c| (c.0, c.1))
                .unzip();
            let n = x.len();
            let chart = rerun::BarChart::new(y)
                .with_abscissa(x)
                .with_widths(vec![0.004_f32; n])
                .with_color(super::color(rgb));
            let _ = self
                .rec
                .log_static(format!("run/force_rms/{group}"), &chart);
        }
    }

    /// Case `index` starts: its static scene (the arm's visual meshes from `meshes`), and
    /// the status.
    pub fn case_started(
        &self,
        p: &Plan,
        meshes: &scene::Meshes,
        index: usize,
    ) -> rerun::RecordingStreamResult<()> {
        if let Ok(mut s) = self.status.lock() {
            s.running.insert(index);
            s.stale = true;
        }
        self.log_status(false);
        let case = Case::new(p, index);
        case::log_start(&self.rec, (p, meshes), &CaseLabel::Index(index), &case)
    }

    /// Case `index` has simulated `piece`.
    pub fn case_progress(
        &self,
        p: &Plan,
        index: usize,
        piece: TracePiece,
    ) -> rerun::RecordingStreamResult<()> {
        self.log_status(false);
        let case = Case::new(p, index);
        let label = CaseLabel::Index(index);
        case::log_piece(
            &self.rec,
            p,
            &label,
            &case,
            (piece, self.every),
            self.force_scale,
        )
    }

    /// Case `result` finished: its verdict, its metrics in the scatter, and the status.
    /// Returns the warning, once, when the viewer has gone away.
    pub fn case_finished(
        &self,
        p: &Plan,
        result: &CaseResult,
    ) -> rerun::RecordingStreamResult<Option<String>> {
        if let Ok(mut s) = self.status.lock() {
            s.running.remove(&result.index);
            s.done += 1;
            s.stale = true;
            if !result.passed() {
                s.failed += 1;
                s.failures
                    .push(format!("case {:04}: {}", result.index, result.reasons()));
                let excess = s.failures.len().saturating_sub(SHOWN_FAILURES);
                s.failures.drain(..excess);
            }
            if s.charted.len() < CHARTED {
                let r = result;
                let point = (r.params.stiffness.log10(), r.metrics.force_rms, r.passed());
                s.charted.push(point);
            }
        }
        self.log_status(false);
        case::log_info(&self.rec, p, &CaseLabel::Index(result.index), result)?;
        let one: Tally = std::iter::once(result).collect();
        summary::log_metrics(&self.rec, p, &one)?;
        Ok(self.went_away())
    }

    /// The warning, the first time the stream finds its viewer gone.
    fn went_away(&self) -> Option<String> {
        let gone = matches!(self.sink.status(), GrpcSinkConnectionState::Disconnected(_));
        (gone && !self.gone.swap(true, Ordering::Relaxed)).then(|| {
            let done = self.status.lock().map_or(0, |s| s.done);
            format!(
                "the viewer at {} went away after {done} cases: the run went on, recording to \
                 the file only",
                self.url
            )
        })
    }

    /// The run ended: the final status, then everything sent within `timeout`. Returns the
    /// warning when the viewer did not take it all.
    pub fn finish(&self, timeout: Duration) -> Option<String> {
        self.log_status(true);
        let flushed = self.rec.flush_with_timeout(timeout);
        self.rec.disconnect();
        let gone = self.went_away();
        match flushed {
            Ok(()) => gone,
            Err(e) if self.connected() => Some(format!(
                "the viewer at {} did not take the whole stream: {e}",
                self.url
            )),
            Err(_) => gone,
        }
    }
}

/// Why streaming to a viewer cannot start.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub(super) struct Unreachable(String);

/// How long a run waits for a viewer to answer: `rerun & testbench run --connect` starts
/// the run before the viewer listens.
pub(super) const VIEWER_WAIT: Duration = Duration::from_secs(3);

/// The viewer's address, when something accepts connections at the host and port of a
/// `rerun+http://host:port/proxy` URL within `wait` (asked every 100 ms).
pub(super) fn viewer_at(
    url: &str,
    wait: Duration,
) -> Result<rerun::external::re_uri::ProxyUri, Unreachable> {
    use std::net::ToSocketAddrs;
    let rest = url.split_once("://").map(|(_, r)| r).ok_or_else(|| {
        Unreachable(format!(
            "'{url}' is not a URL like {}",
            rerun::DEFAULT_CONNECT_URL
        ))
    })?;
    let host_port = rest.split('/').next().unwrap_or(rest);
    let addrs: Vec<_> = host_port
        .to_socket_addrs()
        .map_err(|e| Unreachable(format!("{host_port}: {e}")))?
        .collect();
    let asked = std::time::Instant::now();
    let answers = || {
        addrs
            .iter()
            .any(|a| std::net::TcpStream::connect_timeout(a, Duration::from_millis(100)).is_ok())
    };
    while !answers() {
        if asked.elapsed() >= wait {
            return Err(Unreachable(format!(
                "no viewer answers at {host_port} within {} s",
                wait.as_secs_f64()
            )));
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    url.parse().map_err(|e| Unreachable(format!("{url}: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_change_goes_out_once_the_rate_limit_allows() {
        let t0 = Instant::now();
        let mut s = Status {
            total: 2,
            running: BTreeSet::new(),
            done: 0,
            failed: 0,
            failures: Vec::new(),
            charted: Vec::new(),
            logged: Some(t0),
            stale: false,
        };
        let later = |ms| t0 + Duration::from_millis(ms);
        assert!(!s.due(false, later(500)), "nothing changed");
        s.stale = true;
        assert!(!s.due(false, later(50)), "held back by the rate limit");
        assert!(s.due(false, later(100)));
        assert!(s.due(true, later(1)), "the final status always goes out");
    }

    #[test]
    fn a_viewer_that_starts_listening_late_is_waited_for() {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .unwrap()
            .port();
        let url = format!("rerun+http://127.0.0.1:{port}/proxy");
        let late = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(400));
            let l = std::net::TcpListener::bind(("127.0.0.1", port)).unwrap();
            let _ = l.accept();
        });
        assert!(viewer_at(&url, Duration::from_secs(5)).is_ok());
        late.join().unwrap();
        let e = viewer_at(&url, Duration::from_millis(300)).unwrap_err();
        assert!(
            e.0.starts_with("no viewer answers at 127.0.0.1:"),
            "{}",
            e.0
        );
        assert!(viewer_at("not a url", Duration::ZERO).is_err());
    }
}
