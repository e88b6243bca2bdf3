//! Runs split over machines: `--shard K/N` runs the cases `i` with `i mod N = K` and
//! leaves a partial result (`shard.ron`) beside its own outputs; `testbench merge`
//! combines the partial results into what one run of every case writes. Each case
//! depends on `(seed, i)` alone, so the merge is exact.

use crate::io::{AtomicFile, WriteError};
use crate::run::judge::CaseResult;
use crate::run::plan::Shard;
use crate::scenario::Input;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The file a shard leaves for `testbench merge`.
pub const PARTIAL_FILE: &str = "shard.ron";

/// The first line of a shard's partial result (`shard.ron`): enough, with the results
/// on the lines after it, to rebuild the run and its results exactly.
///
/// The file is one RON value per line: this header, then one [`Line::Case`] per finished
/// case in index order, then [`Line::End`]. Each line is written as its case finishes and
/// read back one at a time, so neither a shard nor a merge holds its results.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Partial {
    /// Which part of the run.
    pub shard: Shard,
    /// The scenario file as the shard read it (URDF paths resolve against it).
    pub scenario_path: PathBuf,
    /// The scenario's text.
    pub scenario_text: String,
    /// The seed of the run (after `--seed`).
    pub seed: u64,
    /// The number of cases of the whole run (after `--cases`).
    pub cases: usize,
    /// The files its numbers depend on, with their hashes.
    pub inputs: Vec<Input>,
}

/// A line of `shard.ron` after its header.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum Line {
    /// A finished case.
    Case(Box<CaseResult>),
    /// The last line: whether the shard was interrupted.
    End {
        /// Whether the shard was interrupted.
        interrupted: bool,
    },
}

/// `shard.ron` being written, a line as each case finishes.
pub struct PartialWriter {
    file: AtomicFile,
}

/// Writes `value` as one line of RON to `file`.
fn write_line<T: Serialize>(file: &mut AtomicFile, value: &T) -> Result<(), WriteError> {
    let text = ron::ser::to_string(value)
        .map_err(|e| WriteError::at(file.path(), std::io::Error::other(e)))?;
    writeln!(file, "{text}").map_err(|e| WriteError::at(file.path(), e))
}

impl PartialWriter {
    /// Starts `shard.ron` in `dir` with its header line.
    pub fn create(dir: &Path, header: &Partial) -> Result<Self, WriteError> {
        let mut file = AtomicFile::create(&dir.join(PARTIAL_FILE))?;
        write_line(&mut file, header)?;
        Ok(Self { file })
    }

    /// The result `r`, the next in index order.
    pub fn add(&mut self, r: &CaseResult) -> Result<(), WriteError> {
        // serialised as `Line::Case(r)` without a copy of `r`
        #[derive(Serialize)]
        #[serde(rename = "Line")]
        enum Ref<'a> {
            Case(&'a CaseResult),
        }
        write_line(&mut self.file, &Ref::Case(r))
    }

    /// Writes the last line, completes the file and renames it into place.
    pub fn commit(mut self, interrupted: bool) -> Result<(), WriteError> {
        write_line(&mut self.file, &Line::End { interrupted })?;
        self.file.commit()
    }
}
