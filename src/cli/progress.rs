//! The progress bar of a run, on stderr, as a [`CaseObserver`].

use crate::run::{CaseObserver, CaseResult, CaseTrace, ObserverError};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Counts finished cases; hidden when quiet.
pub struct Progress(ProgressBar);

impl Progress {
    /// A bar for `cases` cases.
    pub fn new(cases: usize, quiet: bool) -> Self {
        if quiet {
            return Self(ProgressBar::hidden());
        }
        let bar = ProgressBar::with_draw_target(Some(cases as u64), ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template(
            "{bar:40} {pos}/{len} cases  {elapsed} elapsed, ~{eta} left",
        ) {
            bar.set_style(style);
        }
        Self(bar)
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.0.finish_and_clear();
    }
}

impl CaseObserver for Progress {
    fn case_finished(&self, _: &CaseResult, _: Option<&CaseTrace>) -> Result<(), ObserverError> {
        self.0.inc(1);
        Ok(())
    }
}
