//! What a run leaves behind: the summary table on stdout, and in its output folder
//! `summary.json`, `cases.csv`, `junit.xml`, with `--traces` one `traces/case_NNNN.csv`
//! per case, and with `--shard` the partial result for `testbench merge`. The files are
//! written as the cases finish, each to a temporary name renamed at the end.

mod csv;
mod figures;
mod junit;
mod merge;
mod shard;
mod summary;
mod table;
mod trace;

pub use csv::CasesCsv;
pub use figures::run_figures;
pub use merge::{merge, MergeError, Shards};
pub use shard::{Line, Partial, PartialWriter, PARTIAL_FILE};
pub use summary::RunInfo;
pub use table::summary_table;
pub use trace::TraceWriter;

use super::judge::CaseResult;
use super::judge::Robustness;
use super::judge::StepCheck;
use super::judge::Tally;
use super::plan::Plan;
use crate::io::{create_dir, write_atomic_with, WriteError};
use std::path::{Path, PathBuf};

/// The files of a run, written as its cases finish: `cases.csv`, `junit.xml` and, for a
/// shard, `shard.ron` go to temporary files, renamed into place with `summary.json` by
/// [`ResultFiles::commit`]. Dropped before, they leave nothing behind. What the summary
/// needs of the cases is kept in a [`Tally`].
pub struct ResultFiles {
    cases: csv::CasesCsv,
    junit: junit::Junit,
    partial: Option<PartialWriter>,
    tally: Tally,
    /// Last: dropped after the temporary files in it.
    dir: Folder,
}

impl ResultFiles {
    /// Starts the files of `plan`'s run of `cases` cases in `dir` (created if needed);
    /// `partial` is the header of a shard's partial result.
    pub fn create(
        plan: &Plan,
        cases: usize,
        dir: &Path,
        partial: Option<&Partial>,
    ) -> Result<Self, WriteError> {
        let folder = Folder::create(dir)?;
        Ok(Self {
            dir: folder,
            cases: csv::CasesCsv::create(&dir.join("cases.csv"), plan)?,
            junit: junit::Junit::create(&dir.join("junit.xml"), &plan.loaded.scenario.name)?,
            partial: partial.map(|p| PartialWriter::create(dir, p)).transpose()?,
            tally: Tally::with_capacity(cases),
        })
    }

    /// Case `r`, the next in index order.
    pub fn add(&mut self, r: &CaseResult) -> Result<(), WriteError> {
        self.cases.add(r)?;
        self.junit.add(r)?;
        if let Some(p) = &mut self.partial {
            p.add(r)?;
        }
        self.tally.add(r);
        Ok(())
    }

    /// The cases so far.
    pub fn tally(&self) -> &Tally {
        &self.tally
    }

    /// Writes `summary.json` and puts every file in place; gives back the cases.
    pub fn commit(
        mut self,
        plan: &Plan,
        info: &RunInfo,
        robustness: Option<&Robustness>,
        check: &StepCheck,
    ) -> Result<Tally, WriteError> {
        self.cases.commit()?;
        if check.failed() {
            self.junit.add_step_check(&check.text())?;
        }
        self.junit.commit(&self.dir.path.join("junit.xml"))?;
        if let Some(p) = self.partial {
            p.commit(info.interrupted)?;
        }
        let summary = summary::Summary::new(plan, &self.tally, info, robustness, check);
        write_atomic_with(&self.dir.path.join("summary.json"), |w| {
            serde_json::to_writer_pretty(w, &summary).map_err(std::io::Error::from)
        })?;
        self.dir.keep = true;
        Ok(self.tally)
    }
}

/// The output folder of a run: created if needed, and removed again if the run leaves
/// nothing in it (it failed before its files were complete).
struct Folder {
    path: PathBuf,
    /// Whether this run created it.
    created: bool,
    /// Whether the run completed its files.
    keep: bool,
}

impl Folder {
    fn create(path: &Path) -> Result<Self, WriteError> {
        let created = !path.is_dir();
        create_dir(path)?;
        Ok(Self {
            path: path.to_path_buf(),
            created,
            keep: false,
        })
    }
}

impl Drop for Folder {
    fn drop(&mut self) {
        if self.created && !self.keep {
            // only an empty folder goes: remove_dir leaves one with anything in it
            let _ = std::fs::remove_dir(&self.path);
        }
    }
}
