//! The progress bar of a run, on stderr, as a [`CaseObserver`].

use crate::run::{CaseObserver, CaseResult, CaseTrace, ObserverError};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Counts finished cases, and says when the step check starts; silent when quiet.
pub struct Progress {
    bar: ProgressBar,
    quiet: bool,
}

impl Progress {
    /// A bar for `cases` cases.
    pub fn new(cases: usize, quiet: bool) -> Self {
        if quiet {
            return Self {
                bar: ProgressBar::hidden(),
                quiet,
            };
        }
        let bar = ProgressBar::with_draw_target(Some(cases as u64), ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template(
            "{bar:40} {pos}/{len} cases  {elapsed} elapsed, ~{eta} left",
        ) {
            bar.set_style(style);
        }
        Self { bar, quiet }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}

impl CaseObserver for Progress {
    fn case_finished(&self, _: &CaseResult, _: Option<&CaseTrace>) -> Result<(), ObserverError> {
        self.bar.inc(1);
        Ok(())
    }

    /// The cases are done: the bar goes, and a line says what the wait is for.
    fn checking_step(&self) {
        if !self.quiet {
            self.bar.finish_and_clear();
            eprintln!("checking the physics step on a few cases ...");
        }
    }
}
