//! The recorder as a run's observer: each streamed case logged as it finishes, the worst
//! kept, and the live stream fed piece by piece.

use super::live::Live;
use super::{CaseLabel, CaseRecord, Recorder};
use crate::run::{CaseObserver, CaseResult, CaseTrace, ObserverError, Plan, TracePiece};
use crate::scenario::RecordCases;

/// Records the streamed cases of a run as they finish ([`Recorder::observer`]).
pub struct CaseStream<'a> {
    pub(super) recorder: &'a Recorder,
    pub(super) plan: &'a Plan,
}

impl CaseObserver for CaseStream<'_> {
    /// With `Worst(n)`, the recording shows the nominal case beside the worst.
    fn wants_nominal(&self) -> bool {
        matches!(self.recorder.0.cases, RecordCases::Worst(_))
    }

    fn nominal_finished(&self, result: &CaseResult, trace: Option<&CaseTrace>) {
        self.recorder.record_nominal(self.plan, result, trace);
    }

    fn wants_trace(&self, index: usize) -> bool {
        self.recorder.streams(index) || matches!(self.recorder.0.cases, RecordCases::Worst(_))
    }

    fn follows(&self, _index: usize) -> bool {
        self.live().is_some()
    }

    fn case_started(&self, index: usize) {
        if let Some(live) = self.live() {
            let meshes = &self.recorder.0.meshes;
            if let Err(e) = live.case_started(self.plan, meshes, index) {
                self.recorder
                    .warn(format!("streaming case {index:04}: {e}"));
            }
        }
    }

    fn case_progress(&self, index: usize, piece: TracePiece<'_>) {
        if let Some(live) = self.live() {
            if let Err(e) = live.case_progress(self.plan, index, piece) {
                self.recorder
                    .warn(format!("streaming case {index:04}: {e}"));
            }
        }
    }

    fn case_finished(
        &self,
        result: &CaseResult,
        trace: Option<&CaseTrace>,
    ) -> Result<(), ObserverError> {
        let recorder = self.recorder;
        if recorder.streams(result.index) {
            let label = CaseLabel::Index(result.index);
            let every = recorder.0.every;
            let record = CaseRecord {
                label: &label,
                result,
                trace,
                every,
            };
            recorder.log_case(&recorder.0.rec, self.plan, record);
        } else if let Some(trace) = trace {
            recorder.offer_worst(result, trace);
        }
        if let Some(live) = self.live() {
            match live.case_finished(self.plan, result) {
                Ok(gone) => gone.into_iter().for_each(|w| recorder.warn(w)),
                Err(e) => recorder.warn(format!("streaming case {:04}: {e}", result.index)),
            }
        }
        Ok(())
    }
}

impl CaseStream<'_> {
    /// The live stream, while its viewer is there.
    fn live(&self) -> Option<&Live> {
        self.recorder.0.live.as_ref().filter(|l| l.connected())
    }
}
