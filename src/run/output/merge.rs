//! `testbench merge`: the shards' partial results read back a line at a time, checked to be
//! every shard of one run, and handed on in index order, one case per shard in memory.

use super::shard::{Line, Partial, PARTIAL_FILE};
use crate::io::WriteError;
use crate::run::judge::CaseResult;
use crate::run::plan::Plan;
use crate::run::plan::Shard;
use crate::scenario::{Input, Role, ScenarioError};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

/// Why shards cannot be merged.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// No folder was named.
    #[error("merge: name at least one shard folder")]
    NoShards,
    /// A folder or file could not be read.
    #[error("{}: {source}", path.display())]
    Read {
        /// The folder or file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// A folder holds no partial result.
    #[error("{}: no {PARTIAL_FILE} (was it run with --shard?)", .0.display())]
    NotAShard(PathBuf),
    /// A folder holds several partial results one level down.
    #[error("{}: several {PARTIAL_FILE} below; name the folders", .0.display())]
    Ambiguous(PathBuf),
    /// A line of a partial result does not parse.
    #[error("{}:{line}: {source}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// The line, from 1.
        line: usize,
        /// What is wrong.
        source: Box<ron::error::SpannedError>,
    },
    /// A partial result stops before its last line (a shard that was killed).
    #[error("{}: ends before its last line (was the shard killed?)", .0.display())]
    Truncated(PathBuf),
    /// Two partial results are not of the same run.
    #[error("{} and {}: not shards of the same run (scenario, seed, cases and shard count must agree)", .0.display(), .1.display())]
    Mismatch(PathBuf, PathBuf),
    /// Two shards ran different contents of a file (or one ran a file the other did not).
    #[error("{} and {}: the shards ran different contents of {name}; shards of one run must run the same files", .first.display(), .second.display())]
    Inputs {
        /// The file, as the scenario or the URDF names it.
        name: String,
        /// One shard's partial result.
        first: PathBuf,
        /// The other's.
        second: PathBuf,
    },
    /// A file the shards ran has other contents here than when they ran it.
    #[error("{}: the shards ran {name} with other contents than it has here", .shard.display())]
    Changed {
        /// The file.
        name: String,
        /// A shard's partial result.
        shard: PathBuf,
    },
    /// A shard was given twice.
    #[error("shard {shard} given twice: {} and {}", first.display(), second.display())]
    Duplicate {
        /// The shard.
        shard: Shard,
        /// One file.
        first: PathBuf,
        /// The other.
        second: PathBuf,
    },
    /// A shard is missing.
    #[error("shard {missing} is missing: the folders given hold {given}")]
    Missing {
        /// The first shard missing.
        missing: Shard,
        /// The shards given, each with its file: `0/3 (a/quick/shard.ron), ...`.
        given: String,
    },
    /// The shards hold another number of cases than the run.
    #[error("the shards {given} hold {found} cases, the run has {expected}")]
    Incomplete {
        /// Cases found.
        found: usize,
        /// Cases of the run.
        expected: usize,
        /// The shards, each with its file.
        given: String,
    },
    /// A shard holds a case that is not its own, or holds a case twice or out of order.
    #[error("shard {shard}: case {case} is not one of its cases in order")]
    Foreign {
        /// The shard.
        shard: Shard,
        /// The case.
        case: usize,
    },
    /// The scenario the shards ran no longer prepares.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A merged file could not be written.
    #[error(transparent)]
    Write(#[from] WriteError),
}

/// The partial result in `d`, or one level below it.
fn partial_file(d: &Path) -> Result<PathBuf, MergeError> {
    if d.join(PARTIAL_FILE).is_file() {
        return Ok(d.join(PARTIAL_FILE));
    }
    let found: Vec<PathBuf> = std::fs::read_dir(d)
        .map_err(|source| MergeError::Read {
            path: d.to_path_buf(),
            source,
        })?
        .filter_map(|e| e.ok().map(|e| e.path().join(PARTIAL_FILE)))
        .filter(|f| f.is_file())
        .collect();
    match found.as_slice() {
        [one] => Ok(one.clone()),
        [] => Err(MergeError::NotAShard(d.to_path_buf())),
        _ => Err(MergeError::Ambiguous(d.to_path_buf())),
    }
}

/// The first file of `a` or `b` that the other lacks or holds with another hash; not
/// the scenario, whose text the shards hold (its file name may differ between them).
fn differing(a: &[Input], b: &[Input]) -> Option<String> {
    let lacks = |x: &[Input], y: &[Input]| {
        (x.iter())
            .filter(|i| i.role != Role::Scenario)
            .find(|i| !y.contains(i))
            .map(|i| i.name.clone())
    };
    lacks(a, b).or_else(|| lacks(b, a))
}

/// Checks that the partial results are every shard of one run, once each.
fn check_complete(partials: &[(PathBuf, Partial)]) -> Result<(), MergeError> {
    let Some((first_file, first)) = partials.first() else {
        return Err(MergeError::NoShards);
    };
    let n = first.shard.count;
    // by index: a forged count is not an allocation
    let mut seen = std::collections::BTreeMap::<usize, &Path>::new();
    for (file, p) in partials {
        let same = p.scenario_text == first.scenario_text
            && p.seed == first.seed
            && p.cases == first.cases
            && p.shard.count == n;
        if !same {
            return Err(MergeError::Mismatch(first_file.clone(), file.clone()));
        }
        if let Some(name) = differing(&first.inputs, &p.inputs) {
            return Err(MergeError::Inputs {
                name,
                first: first_file.clone(),
                second: file.clone(),
            });
        }
        if let Some(other) = seen.insert(p.shard.index, file) {
            return Err(MergeError::Duplicate {
                shard: p.shard,
                first: other.to_path_buf(),
                second: file.clone(),
            });
        }
    }
    // the shards are distinct and below n: the first gap, if any, is below their count
    match (0..n).zip(seen.keys()).find(|(k, i)| k != *i) {
        Some((k, _)) => Err(MergeError::Missing {
            missing: Shard { index: k, count: n },
            given: given(partials),
        }),
        None if seen.len() < n => Err(MergeError::Missing {
            missing: Shard {
                index: seen.len(),
                count: n,
            },
            given: given(partials),
        }),
        None => Ok(()),
    }
}

/// The shards given, each with its file, in index order: `0/3 (a/quick/shard.ron), ...`.
fn given(partials: &[(PathBuf, Partial)]) -> String {
    let mut all: Vec<(Shard, &Path)> = (partials.iter())
        .map(|(file, p)| (p.shard, file.as_path()))
        .collect();
    all.sort_by_key(|(s, _)| s.index);
    (all.iter())
        .map(|(s, f)| format!("{s} ({})", f.display()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The lines of a partial result, read one at a time.
struct Lines {
    path: PathBuf,
    reader: BufReader<std::fs::File>,
    /// Lines read so far.
    read: usize,
    /// The text of the current line.
    buffer: String,
}

impl Lines {
    fn open(path: &Path) -> Result<Self, MergeError> {
        let file = std::fs::File::open(path).map_err(|source| MergeError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(Self {
            path: path.to_path_buf(),
            reader: BufReader::new(file),
            read: 0,
            buffer: String::new(),
        })
    }

    /// The next line as a `T`, `None` at the end of the file.
    fn next<T: serde::de::DeserializeOwned>(&mut self) -> Result<Option<T>, MergeError> {
        self.buffer.clear();
        let n = (self.reader.read_line(&mut self.buffer)).map_err(|source| MergeError::Read {
            path: self.path.clone(),
            source,
        })?;
        if n == 0 {
            return Ok(None);
        }
        self.read += 1;
        ron::from_str(&self.buffer)
            .map(Some)
            .map_err(|source| MergeError::Parse {
                path: self.path.clone(),
                line: self.read,
                source: Box::new(source),
            })
    }
}

/// A shard's results, one at a time, after its header.
struct Results {
    lines: Lines,
    /// Set at the last line: whether the shard was interrupted.
    interrupted: Option<bool>,
}

impl Results {
    /// The next result, `None` after the last.
    fn next(&mut self) -> Result<Option<CaseResult>, MergeError> {
        if self.interrupted.is_some() {
            return Ok(None);
        }
        match self.lines.next::<Line>()? {
            Some(Line::Case(r)) => Ok(Some(*r)),
            Some(Line::End { interrupted }) => {
                self.interrupted = Some(interrupted);
                Ok(None)
            }
            None => Err(MergeError::Truncated(self.lines.path.clone())),
        }
    }
}

/// Whether the shard whose partial result is `path` was interrupted: its last line.
fn interrupted(path: &Path) -> Result<bool, MergeError> {
    use std::io::{Read, Seek, SeekFrom};
    let io = |source| MergeError::Read {
        path: path.to_path_buf(),
        source,
    };
    let mut file = std::fs::File::open(path).map_err(io)?;
    let len = file.seek(SeekFrom::End(0)).map_err(io)?;
    file.seek(SeekFrom::Start(len.saturating_sub(256)))
        .map_err(io)?;
    let mut tail = String::new();
    file.read_to_string(&mut tail).map_err(io)?;
    let last = tail.trim_end().rsplit('\n').next().unwrap_or_default();
    match ron::from_str::<Line>(last) {
        Ok(Line::End { interrupted }) => Ok(interrupted),
        _ => Err(MergeError::Truncated(path.to_path_buf())),
    }
}

/// The shards of one run, opened for `testbench merge`: the run's plan rebuilt from them,
/// whether any was interrupted, and their results, still in their files.
pub struct Shards {
    /// The scenario as the shards ran it, with their seed and number of cases.
    pub plan: Plan,
    /// Whether a shard was interrupted.
    pub interrupted: bool,
    /// The shards that were interrupted, each with its folder: `shard 1/3 (dir)`.
    pub interrupted_shards: Vec<String>,
    results: Vec<(Shard, Results)>,
    /// The shards, each with its file, for messages.
    given: String,
}

/// Opens the partial results in `dirs` (each a shard's output folder, or a folder that
/// holds `shard.ron` one level down): reads their fields, checks that they are every shard
/// of one run, and rebuilds the run's plan.
pub fn merge(dirs: &[PathBuf]) -> Result<Shards, MergeError> {
    let mut opened = Vec::with_capacity(dirs.len());
    let mut partials = Vec::with_capacity(dirs.len());
    let mut interrupted_shards = Vec::new();
    for d in dirs {
        let file = partial_file(d)?;
        let stopped = interrupted(&file)?;
        let mut lines = Lines::open(&file)?;
        let header: Partial = lines
            .next()?
            .ok_or_else(|| MergeError::Truncated(file.clone()))?;
        if stopped {
            interrupted_shards.push(format!("shard {} ({})", header.shard, d.display()));
        }
        opened.push((header.shard, lines));
        partials.push((file, header));
    }
    check_complete(&partials)?;
    let first = &partials[0].1;
    let mut loaded = crate::scenario::from_text(first.scenario_text.clone(), &first.scenario_path)?;
    loaded.scenario.monte_carlo.seed = first.seed;
    if let Some(name) = differing(&first.inputs, &loaded.inputs) {
        let shard = partials[0].0.clone();
        return Err(MergeError::Changed { name, shard });
    }
    let mut plan = Plan::new(loaded)?;
    plan.set_cases(first.cases);
    let results = opened
        .into_iter()
        .map(|(shard, lines)| {
            let results = Results {
                lines,
                interrupted: None,
            };
            (shard, results)
        })
        .collect();
    Ok(Shards {
        plan,
        interrupted: !interrupted_shards.is_empty(),
        interrupted_shards,
        given: given(&partials),
        results,
    })
}

/// The next result of `shard`, which must be one of its cases.
fn next_of(shard: Shard, results: &mut Results) -> Result<Option<CaseResult>, MergeError> {
    let Some(r) = results.next()? else {
        return Ok(None);
    };
    if !shard.contains(r.index) {
        return Err(MergeError::Foreign {
            shard,
            case: r.index,
        });
    }
    Ok(Some(r))
}

impl Shards {
    /// Hands every case of the shards to `each` in index order, reading one result of each
    /// shard at a time; fails when a shard holds a case that is not its own or out of
    /// order, or when the shards of a run that was not interrupted miss cases.
    pub fn cases(
        &mut self,
        each: &mut dyn FnMut(CaseResult) -> Result<(), WriteError>,
    ) -> Result<(), MergeError> {
        use std::cmp::Reverse;
        let mut streams = std::mem::take(&mut self.results);
        // the next result of each shard, and a heap of their indices
        let mut pending: Vec<Option<CaseResult>> = Vec::with_capacity(streams.len());
        let mut heads = std::collections::BinaryHeap::new();
        for (k, (shard, results)) in streams.iter_mut().enumerate() {
            pending.push(next_of(*shard, results)?);
            heads.extend(pending[k].as_ref().map(|r| (Reverse(r.index), k)));
        }
        let mut found = 0;
        let mut last = None;
        while let Some((Reverse(index), k)) = heads.pop() {
            let (shard, results) = &mut streams[k];
            if last.is_some_and(|l| l >= index) {
                return Err(MergeError::Foreign {
                    shard: *shard,
                    case: index,
                });
            }
            last = Some(index);
            found += 1;
            let r = pending[k].take().expect("a shard's next result is pending");
            each(r)?;
            pending[k] = next_of(*shard, results)?;
            heads.extend(pending[k].as_ref().map(|r| (Reverse(r.index), k)));
        }
        if !self.interrupted && found != self.plan.cases {
            return Err(MergeError::Incomplete {
                found,
                expected: self.plan.cases,
                given: self.given.clone(),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::shard::PartialWriter;
    use super::*;

    /// A case result whose every number is awkward to write and read back: NaN, infinity,
    /// signed zero, subnormals, the last bit of a decimal.
    fn awkward_result() -> CaseResult {
        use crate::robust::envelope::LoopStability;
        let m = crate::run::Metrics {
            first_contact: 0.1 + 0.2,
            force_rms: f64::NAN,
            force_peak: 1e-300,
            overshoot: -0.0,
            steady_state: 5e-324,
            settle_time: f64::INFINITY,
            contact_losses: 3,
            penetration: 1.0 / 3.0,
            final_force: 9.999_999_999_999_998,
            saturated: 0.125,
            velocity_exceeded: 0.0,
            motion: None,
        };
        let stab = LoopStability {
            stable: true,
            least_damping: std::f64::consts::FRAC_1_SQRT_2,
        };
        CaseResult {
            index: 7,
            margin: f64::NEG_INFINITY,
            params: {
                let awkward = [
                    12345.678901234567,
                    f64::MIN_POSITIVE,
                    -2.5e-17,
                    0.0,
                    -0.0,
                    1e300,
                    0.1 + 0.2,
                    -1.0 / 3.0,
                    0.05,
                    1e-7,
                    f64::INFINITY,
                ];
                let mut next = awkward.into_iter();
                crate::run::CaseParams::from_fn(|_| next.next().unwrap_or(0.0))
            },
            metrics: m,
            failures: vec![
                crate::run::CaseFailure::Invalid("force_rms \"quoted\" 1.2 > 1".into()),
                crate::run::CaseFailure::Threshold {
                    metric: crate::run::Metric::SettleTime,
                    value: f64::INFINITY,
                    limit: 3.0,
                },
            ],
            theory: Some(crate::run::CaseTheory {
                inside_set: Some(false),
                set_ratio: Some(1.0000000000000002),
                continuous: stab,
                sampled: stab,
                predicted: Some(m),
                predicted_pass: None,
            }),
        }
    }

    #[test]
    fn partial_results_round_trip_exactly() {
        let r = awkward_result();
        let header = Partial {
            shard: Shard { index: 0, count: 1 },
            scenario_path: "s.ron".into(),
            scenario_text: "Scenario(\n name: \"x\" // comment\n)".into(),
            seed: u64::MAX,
            cases: 1,
            inputs: vec![crate::scenario::Input {
                role: Role::Mesh,
                name: "package://a b/m.stl".into(),
                hash: "00ff00ff00ff00ff".into(),
            }],
        };
        let bits = |m: &crate::run::Metrics| {
            [
                m.first_contact,
                m.force_rms,
                m.force_peak,
                m.overshoot,
                m.steady_state,
                m.settle_time,
                m.penetration,
                m.final_force,
            ]
            .map(f64::to_bits)
        };
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join(PARTIAL_FILE);
        for (results, interrupted) in [
            (vec![], false),
            (vec![r.clone()], false),
            (vec![r.clone(), r.clone()], true),
        ] {
            let mut w = PartialWriter::create(dir.path(), &header).unwrap();
            results.iter().for_each(|r| w.add(r).unwrap());
            w.commit(interrupted).unwrap();
            // one line for the header, one per case, one for the end
            let text = std::fs::read_to_string(&file).unwrap();
            assert_eq!(text.lines().count(), results.len() + 2, "{text}");
            assert_eq!(self::interrupted(&file).unwrap(), interrupted);
            let mut lines = Lines::open(&file).unwrap();
            let head: Partial = lines.next().unwrap().unwrap();
            assert_eq!(head.scenario_text, header.scenario_text);
            assert_eq!(head.seed, u64::MAX);
            assert_eq!(head.inputs, header.inputs);
            let mut back = Results {
                lines,
                interrupted: None,
            };
            let mut read = Vec::new();
            while let Some(b) = back.next().unwrap() {
                read.push(b);
            }
            assert_eq!(back.interrupted, Some(interrupted));
            assert_eq!(read.len(), results.len());
            for b in &read {
                assert_eq!(bits(&b.metrics), bits(&r.metrics));
                assert_eq!(
                    b.params
                        .iter()
                        .map(|(_, v)| v.to_bits())
                        .collect::<Vec<_>>(),
                    r.params
                        .iter()
                        .map(|(_, v)| v.to_bits())
                        .collect::<Vec<_>>()
                );
                assert_eq!(b.failures, r.failures);
                // bit for bit, NaN included
                assert_eq!(format!("{:?}", b.theory), format!("{:?}", r.theory));
            }
        }
        // a file cut short is an error, not a shorter run
        let text = std::fs::read_to_string(&file).unwrap();
        std::fs::write(&file, &text[..text.len() - 30]).unwrap();
        assert!(matches!(
            self::interrupted(&file),
            Err(MergeError::Truncated(_))
        ));
        let mut lines = Lines::open(&file).unwrap();
        let _: Partial = lines.next().unwrap().unwrap();
        let mut cut = Results {
            lines,
            interrupted: None,
        };
        let read = (|| {
            while cut.next()?.is_some() {}
            Ok::<_, MergeError>(())
        })();
        assert!(read.is_err(), "a cut file reads as an error");
    }
}
