//! `--traces`: one CSV per case, written as each case finishes.

use crate::io::{create_dir, write_atomic_with, WriteError};
use crate::model::Arm;
use crate::run::exec::CaseTrace;
use crate::run::judge::CaseResult;
use crate::run::runner::{CaseObserver, ObserverError};
use std::path::PathBuf;

/// Writes each case's trace as `case_NNNN.csv` in its folder: time, depth, forces and
/// deflection, one column per joint angle (`q_<joint name>`, rad or m), then one per
/// extra signal of the controller (`c_<name>`); with a path along the surface, then the
/// tool's and the reference's distance along it, the path error and the friction force
/// (`s`, `s_d`, `path_error`, `friction`).
pub struct TraceWriter<'a> {
    /// The folder.
    pub dir: PathBuf,
    /// The arm (its joint names head the joint columns).
    pub arm: &'a Arm,
    /// Whether the task has a path (and the trace its columns).
    pub motion: bool,
}

impl TraceWriter<'_> {
    /// Writes case `index`'s trace.
    pub fn write(&self, index: usize, trace: &CaseTrace) -> Result<(), WriteError> {
        create_dir(&self.dir)?;
        let path = self.dir.join(format!("case_{index:04}.csv"));
        write_atomic_with(&path, |out| {
            let mut w = csv::Writer::from_writer(out);
            let mut header: Vec<String> = ["t", "x", "x_d", "f_s", "f_sensed", "f_d", "deflection"]
                .map(String::from)
                .to_vec();
            header.extend(self.arm.joints.iter().map(|j| format!("q_{}", j.name)));
            header.extend(trace.signal_names.iter().map(|n| format!("c_{n}")));
            if self.motion {
                header.extend(["s", "s_d", "path_error", "friction"].map(String::from));
            }
            w.write_record(&header)?;
            let dof = self.arm.dof().max(1);
            let m = trace.signal_names.len();
            for (i, (r, q)) in trace
                .rows
                .iter()
                .zip(trace.joints.chunks_exact(dof))
                .enumerate()
            {
                let values = [r.t, r.x, r.x_d, r.f_s, r.f_sensed, r.f_d, r.deflection];
                let signals = trace.signals.get(i * m..(i + 1) * m).unwrap_or(&[]);
                let path = [r.s, r.s_d, r.path_error, r.friction];
                let path = if self.motion { &path[..] } else { &[] };
                let all = values.iter().chain(q).chain(signals).chain(path);
                w.write_record(all.map(f64::to_string))?;
            }
            w.flush()
        })
    }
}

impl CaseObserver for TraceWriter<'_> {
    fn wants_trace(&self, _index: usize) -> bool {
        true
    }

    fn case_finished(
        &self,
        result: &CaseResult,
        trace: Option<&CaseTrace>,
    ) -> Result<(), ObserverError> {
        match trace {
            Some(t) => Ok(self.write(result.index, t)?),
            None => Ok(()),
        }
    }
}
