//! Recordings for the rerun viewer: one `.rrd` per run, the chosen cases' traces and 3D
//! scenes, the design's Bode plots and the per-case metrics, optionally streamed live to
//! a running viewer. The entity layout is documented in `docs/recording.md`.

mod blueprint;
mod case;
mod scene;
mod summary;

use crate::run::{CaseResult, Prepared, Watch};
use crate::scenario::RecordCases;
use rayon::prelude::*;
use rerun::RecordingStream;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// The rerun version whose `.rrd` format this build writes.
pub const RERUN_VERSION: &str = env!("TESTBENCH_RERUN_VERSION");

/// The timeline of every trace: simulated time, seconds.
pub const SIM_TIME: &str = "sim_time";

/// How a recorded case is named in entity paths (`/cases/<label>/...`).
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum CaseLabel {
    /// Monte-Carlo case `i`: `/cases/0042`.
    Index(usize),
    /// Every parameter at the centre of its range: `/cases/nominal`.
    Nominal,
}

impl std::fmt::Display for CaseLabel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Index(i) => write!(f, "{i:04}"),
            Self::Nominal => f.write_str("nominal"),
        }
    }
}

/// Where a recording goes.
#[derive(Clone, Debug)]
pub struct RecordTarget {
    /// The `.rrd` file, written under a temporary name and renamed when complete.
    pub file: PathBuf,
    /// A running viewer's gRPC proxy URL to stream to as well.
    pub connect: Option<String>,
}

struct Inner {
    rec: RecordingStream,
    cases: RecordCases,
    decimate: usize,
    streamed: BTreeSet<usize>,
    stream_all: bool,
    partial: PathBuf,
    file: PathBuf,
    recorded: Mutex<BTreeSet<CaseLabel>>,
    /// Arrow length per newton of contact force, m/N.
    force_scale: f64,
}

/// A run's recording; cheap to clone and shared by the worker threads.
#[derive(Clone)]
pub struct Recorder(Arc<Inner>);

/// The default viewer address (`rerun` started without arguments listens there).
pub const DEFAULT_CONNECT_URL: &str = rerun::DEFAULT_CONNECT_URL;

/// Whether something accepts connections at the host and port of a
/// `rerun+http://host:port/proxy` URL.
fn viewer_listening(url: &str) -> Result<(), String> {
    use std::net::ToSocketAddrs;
    let rest = url
        .split_once("://")
        .map(|(_, r)| r)
        .ok_or_else(|| format!("'{url}' is not a URL like {}", rerun::DEFAULT_CONNECT_URL))?;
    let host_port = rest.split('/').next().unwrap_or(rest);
    let addrs: Vec<_> = host_port
        .to_socket_addrs()
        .map_err(|e| format!("{host_port}: {e}"))?
        .collect();
    for a in &addrs {
        if std::net::TcpStream::connect_timeout(a, Duration::from_millis(500)).is_ok() {
            return Ok(());
        }
    }
    Err(format!("no viewer answers at {host_port}"))
}

impl Recorder {
    /// Opens the recording of a run of `p`, or `None` when `cases` is `None`. The
    /// application id is `testbench_<scenario>`; the recording id adds the scenario's
    /// content hash, seed and number of cases, so runs of different scenarios or settings
    /// open side by side in one viewer. Streaming that cannot start is reported once on
    /// stderr and the run records to the file alone.
    pub fn open(
        p: &Prepared,
        cases: &RecordCases,
        decimate: Option<usize>,
        target: &RecordTarget,
    ) -> Result<Option<Self>, String> {
        if *cases == RecordCases::None {
            return Ok(None);
        }
        let s = &p.loaded.scenario;
        if let RecordCases::Cases(list) = cases {
            if let Some(i) = list.iter().find(|&&i| i >= p.cases) {
                return Err(format!(
                    "record: case {i} does not exist (the run has cases 0 to {})",
                    p.cases - 1
                ));
            }
        }
        let app = format!("testbench_{}", s.name);
        let id = format!(
            "{}-{}-seed{}-n{}",
            s.name,
            crate::run::content_hash(&p.loaded.text),
            s.monte_carlo.seed,
            p.cases
        );
        if let Some(dir) = target.file.parent() {
            std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        }
        let partial = target.file.with_extension("rrd.partial");
        // the footer's chunk manifest grows with every chunk written: a recording of every
        // case goes without it (the viewer reads the file all the same)
        let options = rerun::sink::FileSinkOptions {
            write_footer: *cases != RecordCases::All,
        };
        let file_sink = rerun::sink::FileSink::with_options(&partial, options)
            .map_err(|e| format!("{}: {e}", partial.display()))?;
        let builder = rerun::RecordingStreamBuilder::new(rerun::ApplicationId::new_or_unknown(app))
            .recording_id(id)
            .recording_name(format!(
                "{} (seed {}, {} cases)",
                s.name, s.monte_carlo.seed, p.cases
            ));
        let grpc = match &target.connect {
            None => None,
            Some(url) => {
                match viewer_listening(url).and_then(|()| {
                    url.parse::<rerun::external::re_uri::ProxyUri>()
                        .map_err(|e| format!("{url}: {e}"))
                }) {
                    Ok(uri) => Some(rerun::sink::GrpcSink::new(uri)),
                    Err(e) => {
                        eprintln!("streaming to the viewer not possible ({e}): recording to the file only");
                        None
                    }
                }
            }
        };
        let rec = match grpc {
            Some(g) => builder.set_sinks((file_sink, g)),
            None => builder.set_sinks((file_sink,)),
        }
        .map_err(|e| format!("recording: {e}"))?;
        let (streamed, stream_all) = match cases {
            RecordCases::All => (BTreeSet::new(), true),
            RecordCases::Cases(list) => (list.iter().copied().collect(), false),
            _ => (BTreeSet::new(), false),
        };
        let peak_force = s.task.force.peak().abs().max(1.0);
        let recorder = Self(Arc::new(Inner {
            rec,
            cases: cases.clone(),
            decimate: decimate.unwrap_or(p.period_steps).max(1),
            streamed,
            stream_all,
            partial,
            file: target.file.clone(),
            recorded: Mutex::new(BTreeSet::new()),
            force_scale: 0.1 / peak_force,
        }));
        summary::log_design(&recorder.0.rec, p).map_err(|e| format!("recording: {e}"))?;
        Ok(Some(recorder))
    }

    /// Whether case `index` is recorded while the run goes on.
    pub fn streams(&self, index: usize) -> bool {
        self.0.stream_all || self.0.streamed.contains(&index)
    }

    /// Logs one case: its traces, its 3D scene and its verdict. A failure to log is
    /// reported on stderr and does not stop the run.
    pub fn log_case(
        &self,
        p: &Prepared,
        label: &CaseLabel,
        result: &CaseResult,
        trace: Option<&crate::run::CaseTrace>,
    ) {
        let inner = &self.0;
        let logged = case::log_case(
            &inner.rec,
            p,
            label,
            result,
            trace,
            inner.decimate,
            inner.force_scale,
        );
        match logged {
            Ok(()) => {
                if let Ok(mut r) = inner.recorded.lock() {
                    r.insert(label.clone());
                }
            }
            Err(e) => eprintln!("recording case {label}: {e}"),
        }
    }

    /// After the run: records the `Worst(n)` cases and the nominal case (simulated again:
    /// a case depends on `(seed, index)` alone), the per-case metrics and the default
    /// view, then completes the file. Returns its path.
    pub fn finish(
        self,
        p: &Prepared,
        results: &[CaseResult],
        threads: Option<usize>,
        stop: Option<Arc<std::sync::atomic::AtomicBool>>,
    ) -> Result<PathBuf, String> {
        if let RecordCases::Worst(n) = self.0.cases {
            let mut labels: Vec<CaseLabel> = worst(results, n)
                .into_iter()
                .map(CaseLabel::Index)
                .collect();
            labels.push(CaseLabel::Nominal);
            let pool = crate::run::thread_pool(threads)?;
            let watch = Watch {
                stop,
                ..Watch::default()
            };
            pool.install(|| {
                labels.par_iter().for_each(|label| {
                    let (index, params) = match label {
                        CaseLabel::Index(i) => (*i, p.case_params(*i)),
                        CaseLabel::Nominal => (usize::MAX, p.nominal_params()),
                    };
                    if let Some((result, trace)) = p.run_params(index, params, true, &watch) {
                        self.log_case(p, label, &result, trace.as_ref());
                    }
                })
            });
        }
        let inner = &self.0;
        summary::log_metrics(&inner.rec, results).map_err(|e| format!("recording: {e}"))?;
        let recorded: Vec<CaseLabel> = inner
            .recorded
            .lock()
            .map(|r| r.iter().cloned().collect())
            .unwrap_or_default();
        let first = worst(results, 1).first().copied().map(CaseLabel::Index);
        blueprint::send(&inner.rec, &recorded, first.as_ref())
            .map_err(|e| format!("recording: {e}"))?;
        inner
            .rec
            .flush_with_timeout(Duration::from_secs(30))
            .map_err(|e| format!("recording: {e}"))?;
        inner.rec.disconnect();
        std::fs::rename(&inner.partial, &inner.file)
            .map_err(|e| format!("{}: {e}", inner.file.display()))?;
        Ok(inner.file.clone())
    }
}

/// The indices of the `n` worst cases ([`crate::run::worst_first`]).
fn worst(results: &[CaseResult], n: usize) -> Vec<usize> {
    crate::run::worst_first(results)
        .into_iter()
        .take(n)
        .map(|r| r.index)
        .collect()
}

/// Writes the recording of a design (`testbench design --plots DIR`): its Bode plots.
pub fn record_design(
    file: &Path,
    name: &str,
    loop_: &crate::robust::Sensitivities,
    w1: &crate::lti::Tf,
    w2: &crate::lti::Tf,
) -> Result<(), String> {
    let partial = file.with_extension("rrd.partial");
    let rec = rerun::RecordingStreamBuilder::new(rerun::ApplicationId::new_or_unknown(format!(
        "testbench_design_{name}"
    )))
    .recording_id(format!("design-{name}"))
    .save(&partial)
    .map_err(|e| format!("{}: {e}", partial.display()))?;
    let figures = crate::plots::design_figures(loop_, w1, w2, "H(jw)");
    summary::log_bode(&rec, &figures).map_err(|e| format!("recording: {e}"))?;
    blueprint::send_design(&rec).map_err(|e| format!("recording: {e}"))?;
    rec.flush_with_timeout(Duration::from_secs(30))
        .map_err(|e| format!("recording: {e}"))?;
    rec.disconnect();
    std::fs::rename(&partial, file).map_err(|e| format!("{}: {e}", file.display()))
}
