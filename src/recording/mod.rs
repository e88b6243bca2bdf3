//! Recordings for the rerun viewer: one `.rrd` per run, the chosen cases' traces and 3D
//! scenes, the design's Bode plots and the per-case metrics, optionally streamed live to
//! a running viewer. The entity layout is documented in `docs/recording.md`.

mod blueprint;
mod case;
mod live;
mod observer;
mod scene;
mod summary;

pub use observer::CaseStream;

use crate::io::WriteError;
use crate::palette::Rgb;
use crate::run::{keep_worst, Case, CaseResult, CaseTrace, Plan, Tally};
use crate::scenario::RecordCases;
use live::{viewer_at, Live, VIEWER_WAIT};
use rayon::prelude::*;
use rerun::RecordingStream;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Why a recording cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// The selection names a case the run does not have.
    #[error("record: case {index} does not exist (the run has cases 0 to {last})")]
    UnknownCase {
        /// The case named.
        index: usize,
        /// The run's last case.
        last: usize,
    },
    /// The recording stream failed.
    #[error("recording: {0}")]
    Stream(#[from] rerun::RecordingStreamError),
    /// The recording could not be flushed to its sinks.
    #[error("recording: {0}")]
    Flush(#[from] rerun::sink::SinkFlushError),
    /// The `.rrd` file or its folder could not be written.
    #[error(transparent)]
    Write(#[from] WriteError),
}

/// A palette colour as rerun's.
fn color(c: Rgb) -> rerun::Color {
    rerun::Color::from_rgb(c.0, c.1, c.2)
}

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
    /// A running viewer's gRPC proxy URL to stream every case to, live.
    pub connect: Option<String>,
}

struct Inner {
    /// The file's stream.
    rec: RecordingStream,
    /// The viewer's stream, when one was reached.
    live: Option<Live>,
    cases: RecordCases,
    /// The rows of a trace the recording takes.
    every: case::Every,
    streamed: BTreeSet<usize>,
    stream_all: bool,
    /// The `.rrd` file being written and its final name; `None` with `RecordCases::None`
    /// (a live stream alone).
    file: Option<(PathBuf, PathBuf)>,
    recorded: Mutex<BTreeSet<CaseLabel>>,
    /// With `Worst(n)`: the `n` worst cases so far with their decimated traces, worst
    /// first, recorded when the run ends (so no case is simulated twice).
    worst: Mutex<Vec<(CaseResult, CaseTrace)>>,
    /// What went wrong without stopping the run, for the caller to report.
    warnings: Mutex<Vec<String>>,
    /// Arrow length per newton of contact force, m/N.
    force_scale: f64,
    /// How a case tab is laid out: the 3D eye, the joints plotted.
    view: blueprint::CaseView,
    /// The arm's visual meshes, read once.
    meshes: scene::Meshes,
}

impl Drop for Inner {
    /// A recording that was not finished (the run failed) leaves no partial file.
    fn drop(&mut self) {
        if let Some((partial, _)) = &self.file {
            let _ = std::fs::remove_file(partial);
        }
    }
}

/// A run's recording; cheap to clone and shared by the worker threads.
#[derive(Clone)]
pub struct Recorder(Arc<Inner>);

/// The default viewer address (`rerun` started without arguments listens there).
pub const DEFAULT_CONNECT_URL: &str = rerun::DEFAULT_CONNECT_URL;

/// The recording of a run of `p`: application `testbench_<scenario>`, and a recording id
/// of its inputs' content hash, seed and number of cases, then `suffix`.
fn stream_builder(p: &Plan, suffix: &str) -> rerun::RecordingStreamBuilder {
    let s = &p.loaded.scenario;
    let app = format!("testbench_{}", s.name);
    let id = format!(
        "{}-{}-seed{}-n{}{suffix}",
        s.name,
        p.loaded.content_hash(),
        s.monte_carlo.seed,
        p.cases
    );
    rerun::RecordingStreamBuilder::new(rerun::ApplicationId::new_or_unknown(app))
        .recording_id(id)
        .recording_name(format!(
            "{} (seed {}, {} cases){}",
            s.name,
            s.monte_carlo.seed,
            p.cases,
            if suffix.is_empty() { "" } else { " live" }
        ))
}

/// A case to log: its label, its result, and its trace with the rows to log.
#[derive(Clone, Copy)]
struct CaseRecord<'a> {
    label: &'a CaseLabel,
    result: &'a CaseResult,
    trace: Option<&'a CaseTrace>,
    every: case::Every,
}

impl Recorder {
    /// Opens the recording of a run of `p`, or `None` when `cases` is `None`. The
    /// application id is `testbench_<scenario>`; the recording id adds the scenario's
    /// content hash, seed and number of cases, so runs of different scenarios or settings
    /// open side by side in one viewer. Streaming that cannot start is a warning
    /// ([`Recorder::take_warnings`]) and the run records to the file alone.
    pub fn open(
        p: &Plan,
        (cases, indices): (&RecordCases, &[usize]),
        decimate: Option<usize>,
        target: &RecordTarget,
    ) -> Result<Option<Self>, RecordingError> {
        let total = indices.len();
        if *cases == RecordCases::None && target.connect.is_none() {
            return Ok(None);
        }
        let s = &p.loaded.scenario;
        if let RecordCases::Cases(list) = cases {
            if let Some(&index) = list.iter().find(|&&i| i >= p.cases) {
                return Err(RecordingError::UnknownCase {
                    index,
                    last: p.cases - 1,
                });
            }
        }
        let (rec, file) = match cases {
            RecordCases::None => (RecordingStream::disabled(), None),
            _ => {
                let (rec, partial) = Self::file_stream(p, cases, &target.file)?;
                (rec, Some((partial, target.file.clone())))
            }
        };
        let every = case::Every::of(s.dt(), decimate.unwrap_or(p.rates.period_steps));
        let force_scale = 0.1 / s.task.force.peak().abs().max(1.0);
        let mut warnings = Vec::new();
        let live = match target
            .connect
            .as_deref()
            .map(|url| (url, viewer_at(url, VIEWER_WAIT)))
        {
            None => None,
            Some((url, Ok(uri))) => Some(Live::open(
                stream_builder(p, "-live"),
                (uri, url),
                p,
                total,
                (every, force_scale),
            )?),
            Some((_, Err(e))) => {
                warnings.push(format!(
                    "streaming to the viewer not possible ({e}): recording to the file only"
                ));
                None
            }
        };
        let (streamed, stream_all) = match cases {
            RecordCases::All => (BTreeSet::new(), true),
            RecordCases::Cases(list) => (list.iter().copied().collect(), false),
            _ => (BTreeSet::new(), false),
        };
        let recorder = Self(Arc::new(Inner {
            rec,
            live,
            cases: cases.clone(),
            every,
            streamed,
            stream_all,
            file,
            recorded: Mutex::new(BTreeSet::new()),
            worst: Mutex::new(Vec::new()),
            warnings: Mutex::new(warnings),
            force_scale,
            meshes: scene::Meshes::default(),
            view: blueprint::CaseView {
                eye: scene::Eye::framing(
                    &p.loaded.arm,
                    &s.arm.q0,
                    &Case::with_params(p, crate::control::NOMINAL_CASE, p.nominal_params())
                        .contact_body(),
                ),
                joints: p.loaded.arm.dof(),
                motion: p.path.is_some(),
            },
        }));
        for rec in recorder.all_streams() {
            summary::log_design(rec, p)?;
        }
        if let Some(live) = &recorder.0.live {
            blueprint::send_live(live.rec(), indices, &recorder.0.view)?;
        }
        Ok(Some(recorder))
    }

    /// The stream to `file`, written under a temporary name (returned) until complete.
    fn file_stream(
        p: &Plan,
        cases: &RecordCases,
        file: &Path,
    ) -> Result<(RecordingStream, PathBuf), RecordingError> {
        if let Some(dir) = file.parent() {
            crate::io::create_dir(dir)?;
        }
        let partial = file.with_extension("rrd.partial");
        // the footer's chunk manifest grows with every chunk written: a recording of every
        // case goes without it (the viewer reads the file all the same)
        let options = rerun::sink::FileSinkOptions {
            write_footer: *cases != RecordCases::All,
        };
        let file_sink = rerun::sink::FileSink::with_options(&partial, options)
            .map_err(|e| WriteError::at(&partial, std::io::Error::other(e)))?;
        Ok((stream_builder(p, "").set_sinks((file_sink,))?, partial))
    }

    /// The warnings so far (a viewer that could not be reached, a case that could not be
    /// logged), each once.
    pub fn take_warnings(&self) -> Vec<String> {
        self.0
            .warnings
            .lock()
            .map(|mut w| std::mem::take(&mut *w))
            .unwrap_or_default()
    }

    /// Whether case `index` is recorded while the run goes on.
    pub fn streams(&self, index: usize) -> bool {
        self.0.stream_all || self.0.streamed.contains(&index)
    }

    /// The file's stream, and the viewer's while it is connected.
    fn all_streams(&self) -> impl Iterator<Item = &RecordingStream> {
        let live = self.0.live.iter().filter(|l| l.connected());
        std::iter::once(&self.0.rec).chain(live.map(Live::rec))
    }

    /// A warning for the caller to report.
    fn warn(&self, warning: String) {
        if let Ok(mut w) = self.0.warnings.lock() {
            w.push(warning);
        }
    }

    /// Logs one case to `rec`: its traces and its 3D scene at the rows `every` picks, and
    /// its verdict. A failure to log is a warning and does not stop the run.
    fn log_case(&self, rec: &RecordingStream, p: &Plan, logged: CaseRecord) {
        let CaseRecord {
            label,
            result,
            trace,
            every,
        } = logged;
        let case = Case::with_params(p, result.index, result.params);
        let force_scale = self.0.force_scale;
        let logged = case::log_start(rec, (p, &self.0.meshes), label, &case)
            .and_then(|()| match trace {
                Some(t) => case::log_piece(rec, p, label, &case, (t.piece(), every), force_scale),
                None => Ok(()),
            })
            .and_then(|()| case::log_info(rec, p, label, result));
        match logged {
            Ok(()) => {
                if let Ok(mut r) = self.0.recorded.lock() {
                    r.insert(label.clone());
                }
            }
            Err(e) => self.warn(format!("recording case {label}: {e}")),
        }
    }

    /// With `Worst(n)`, whether `result` is among the `n` worst so far: then it keeps the
    /// case with its trace decimated as the recording decimates it, and drops the case it
    /// displaces. Memory: `n` decimated traces.
    fn offer_worst(&self, result: &CaseResult, trace: &CaseTrace) {
        let RecordCases::Worst(n) = self.0.cases else {
            return;
        };
        let Ok(mut kept) = self.0.worst.lock() else {
            return;
        };
        let every = self.0.every.series;
        keep_worst(
            &mut kept,
            n,
            result,
            |(r, _)| r,
            || (result.clone(), trace.decimated(every)),
        );
    }

    /// Records the `Worst(n)` cases kept during the run, on the run's threads.
    fn record_worst(&self, p: &Plan) {
        let kept = self
            .0
            .worst
            .lock()
            .map(|mut k| std::mem::take(&mut *k))
            .unwrap_or_default();
        kept.par_iter().for_each(|(result, trace)| {
            let label = CaseLabel::Index(result.index);
            let every = self.0.every.of_decimated();
            let record = CaseRecord {
                label: &label,
                result,
                trace: Some(trace),
                every,
            };
            self.log_case(&self.0.rec, p, record);
        })
    }

    /// Records the nominal case, which the run simulated for the recording, to the file
    /// and the live stream.
    fn record_nominal(&self, p: &Plan, result: &CaseResult, trace: Option<&CaseTrace>) {
        for rec in self.all_streams() {
            let record = CaseRecord {
                label: &CaseLabel::Nominal,
                result,
                trace,
                every: self.0.every,
            };
            self.log_case(rec, p, record);
        }
    }

    /// After the run: records the `Worst(n)` cases, the per-case metrics, the run's
    /// figures (PNG files) and the default view, then completes the file.
    pub fn finish(
        self,
        p: &Plan,
        tally: &Tally,
        figures: &[PathBuf],
    ) -> Result<Finished, RecordingError> {
        if let RecordCases::Worst(_) = self.0.cases {
            self.record_worst(p);
        }
        let inner = &self.0;
        summary::log_metrics(&inner.rec, p, tally)?;
        for rec in self.all_streams() {
            summary::log_figures(rec, figures)?;
        }
        let recorded: Vec<CaseLabel> = inner
            .recorded
            .lock()
            .map(|r| r.iter().cloned().collect())
            .unwrap_or_default();
        let first = tally
            .worst_indices(1)
            .first()
            .copied()
            .map(CaseLabel::Index);
        let names: Vec<&str> = figures
            .iter()
            .filter_map(|f| f.file_stem().and_then(|s| s.to_str()))
            .collect();
        let view = &inner.view;
        blueprint::send(&inner.rec, (&recorded, first.as_ref()), &names, view, false)?;
        if let Some(live) = inner.live.as_ref().filter(|l| l.connected()) {
            let mut shown: Vec<CaseLabel> = tally
                .worst_indices(blueprint::MAX_OVERLAID)
                .into_iter()
                .map(CaseLabel::Index)
                .collect();
            shown.push(CaseLabel::Nominal);
            blueprint::send(live.rec(), (&shown, first.as_ref()), &names, view, true)?;
        }
        if let Some(w) = inner
            .live
            .as_ref()
            .and_then(|l| l.finish(Duration::from_secs(30)))
        {
            self.warn(w);
        }
        if let Some((partial, file)) = &inner.file {
            inner.rec.flush_with_timeout(Duration::from_secs(30))?;
            inner.rec.disconnect();
            std::fs::rename(partial, file).map_err(|e| WriteError::at(file, e))?;
        }
        Ok(Finished {
            file: inner.file.as_ref().map(|(_, file)| file.clone()),
            warnings: self.take_warnings(),
        })
    }
}

/// A completed recording.
#[derive(Debug)]
pub struct Finished {
    /// The `.rrd` file, if one was written (not with `RecordCases::None`).
    pub file: Option<PathBuf>,
    /// The warnings not yet taken.
    pub warnings: Vec<String>,
}

impl Recorder {
    /// The observer that records the cases this recording streams as they finish.
    pub fn observer<'a>(&'a self, plan: &'a Plan) -> CaseStream<'a> {
        CaseStream {
            recorder: self,
            plan,
        }
    }
}

/// Writes the recording of a design (`testbench design --plots DIR`): its Bode plots.
pub fn record_design(
    file: &Path,
    name: &str,
    loop_: &crate::robust::Sensitivities,
    w1: &crate::lti::Tf,
    w2: &crate::lti::Tf,
) -> Result<(), RecordingError> {
    let partial = file.with_extension("rrd.partial");
    let rec = rerun::RecordingStreamBuilder::new(rerun::ApplicationId::new_or_unknown(format!(
        "testbench_design_{name}"
    )))
    .recording_id(format!("design-{name}"))
    .save(&partial)?;
    let figures = crate::plot::design_figures(loop_, Some((w1, w2)), "H(jw)");
    summary::log_bode(&rec, &figures)?;
    blueprint::send_design(&rec)?;
    rec.flush_with_timeout(Duration::from_secs(30))?;
    rec.disconnect();
    std::fs::rename(&partial, file).map_err(|e| WriteError::at(file, e).into())
}
