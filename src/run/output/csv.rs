//! `cases.csv`: one row per case, its parameters, metrics, the theory's verdicts, and
//! its verdict with the reasons.

use crate::io::{AtomicFile, WriteError};
use crate::run::judge::CaseResult;
use crate::run::plan::Metric;
use crate::run::plan::{ControllerParam, Parameter, Plan};
use std::path::{Path, PathBuf};

/// The theory's columns.
const THEORY: [&str; 8] = [
    "inside_set",
    "set_ratio",
    "predicted_stable",
    "sampled_stable",
    "least_damping",
    "predicted_force_rms",
    "predicted_settle_time",
    "predicted_pass",
];

/// A theory column of a controller the linear theory cannot model.
const NOT_APPLICABLE: &str = "n/a";

/// The theory's columns of a task with a path along the surface, after [`THEORY`].
const THEORY_MOTION: [&str; 1] = ["predicted_moving_force_error"];

fn row(r: &CaseResult, controller: usize, metrics: &[Metric]) -> Vec<String> {
    let opt = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
    let flag = |v: Option<bool>| v.map_or(String::new(), |b| b.to_string());
    let mut row: Vec<String> = vec![r.index.to_string()];
    row.extend(r.params.iter().map(|(_, v)| v.to_string()));
    row.extend(r.params.controller[..controller].iter().map(f64::to_string));
    row.extend(metrics.iter().map(|&m| r.metrics.get(m).to_string()));
    match &r.theory {
        Some(t) => row.extend([
            flag(t.inside_set),
            opt(t.set_ratio),
            t.continuous.stable.to_string(),
            t.sampled.stable.to_string(),
            t.sampled.least_damping.to_string(),
            opt(t.predicted.map(|m| m.force_rms)),
            opt(t.predicted.map(|m| m.settle_time)),
            flag(t.predicted_pass),
        ]),
        None => row.extend(THEORY.map(|_| NOT_APPLICABLE.to_string())),
    }
    if metrics.contains(&Metric::MovingForceError) {
        let predicted =
            (r.theory.as_ref()).map(|t| t.predicted.map(|m| m.get(Metric::MovingForceError)));
        row.push(match predicted {
            Some(p) => opt(p),
            None => NOT_APPLICABLE.to_string(),
        });
    }
    row.extend([r.margin.to_string(), r.passed().to_string(), r.reasons()]);
    row
}

/// `cases.csv` being written, a row as each case finishes ([`AtomicFile`]).
pub struct CasesCsv {
    path: PathBuf,
    w: ::csv::Writer<AtomicFile>,
    /// The number of the controller's uncertain parameters.
    controller: usize,
    /// The metrics' columns.
    metrics: Vec<Metric>,
}

fn io_error(e: ::csv::Error) -> std::io::Error {
    match e.into_kind() {
        ::csv::ErrorKind::Io(e) => e,
        other => std::io::Error::other(format!("{other:?}")),
    }
}

impl CasesCsv {
    /// Starts the table of `plan`'s cases at `path`, with its header: after the
    /// parameters' columns, one for each of the controller's uncertain parameters; the
    /// motion's metrics and prediction when the task has a path.
    pub fn create(path: &Path, plan: &Plan) -> Result<Self, WriteError> {
        let mut w = ::csv::Writer::from_writer(AtomicFile::create(path)?);
        let controller = &plan.controller_params;
        let metrics = plan.metrics();
        let columns: Vec<String> = controller.iter().map(ControllerParam::column).collect();
        let mut header: Vec<&str> = vec!["case"];
        header.extend(Parameter::ALL.map(Parameter::name));
        header.extend(columns.iter().map(String::as_str));
        header.extend(metrics.iter().map(|m| m.name()));
        header.extend(THEORY);
        if plan.path.is_some() {
            header.extend(THEORY_MOTION);
        }
        header.extend(["margin", "pass", "reasons"]);
        w.write_record(&header)
            .map_err(|e| WriteError::at(path, io_error(e)))?;
        Ok(Self {
            path: path.to_path_buf(),
            w,
            controller: controller.len(),
            metrics,
        })
    }

    /// The row of case `r`, the next in index order.
    pub fn add(&mut self, r: &CaseResult) -> Result<(), WriteError> {
        self.w
            .write_record(row(r, self.controller, &self.metrics))
            .map_err(|e| WriteError::at(&self.path, io_error(e)))
    }

    /// Completes the table and renames it into place.
    pub fn commit(self) -> Result<(), WriteError> {
        match self.w.into_inner() {
            Ok(file) => file.commit(),
            Err(e) => Err(WriteError::at(
                &self.path,
                std::io::Error::new(e.error().kind(), e.error().to_string()),
            )),
        }
    }
}
