//! Runs split over machines: `--shard K/N` runs the cases `i` with `i mod N = K` and
//! leaves a partial result (`shard.ron`) beside its own outputs; `testbench merge`
//! combines the partial results into what one run of every case writes. Each case
//! depends on `(seed, i)` alone, so the merge is exact.

use super::scan::{self, Results};
use crate::io::{AtomicFile, WriteError};
use crate::run::plan::Plan;
use crate::run::result::CaseResult;
use crate::scenario::ScenarioError;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The file a shard leaves for `testbench merge`.
pub const PARTIAL_FILE: &str = "shard.ron";

/// One of `count` interleaved parts of a run: the cases `i` with `i mod count = index`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// `K`, from 0.
    pub index: usize,
    /// `N`.
    pub count: usize,
}

/// A `--shard` argument that is not `K/N` with `0 <= K < N`.
#[derive(Debug, thiserror::Error)]
#[error("'{0}': expected K/N with 0 <= K < N, e.g. 0/4")]
pub struct ShardParseError(String);

impl std::str::FromStr for Shard {
    type Err = ShardParseError;
    fn from_str(s: &str) -> Result<Self, ShardParseError> {
        let bad = || ShardParseError(s.to_string());
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if index < count {
            Ok(Self { index, count })
        } else {
            Err(bad())
        }
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// Whether case `i` belongs to the shard.
    pub fn contains(&self, i: usize) -> bool {
        i % self.count == self.index
    }
}

/// A shard's partial result: enough to rebuild the run and its results exactly.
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
    /// The shard's results, in index order.
    pub results: Vec<CaseResult>,
    /// Whether the shard was interrupted (last, so that the file can be written as the
    /// cases finish).
    pub interrupted: bool,
}

/// `shard.ron` being written, a result as each case finishes: the text
/// `ron::ser::to_string` gives the whole [`Partial`], without holding it.
pub struct PartialWriter {
    file: AtomicFile,
    first: bool,
}

fn ron_error(path: &Path, e: ron::Error) -> WriteError {
    WriteError::at(path, std::io::Error::other(e))
}

impl PartialWriter {
    /// The end of a [`Partial`] with no results, after its header fields.
    const EMPTY_END: &'static str = ",results:[],interrupted:false)";

    /// Starts `shard.ron` in `dir`: `partial`'s fields up to its results (which must be
    /// empty).
    pub fn create(dir: &Path, partial: &Partial) -> Result<Self, WriteError> {
        let mut file = AtomicFile::create(&dir.join(PARTIAL_FILE))?;
        let empty = Partial {
            results: Vec::new(),
            interrupted: false,
            ..partial.clone()
        };
        let text = ron::ser::to_string(&empty).map_err(|e| ron_error(file.path(), e))?;
        let header = text.strip_suffix(Self::EMPTY_END).ok_or_else(|| {
            ron_error(file.path(), ron::Error::Message("unexpected layout".into()))
        })?;
        write!(file, "{header},results:[").map_err(|e| WriteError::at(file.path(), e))?;
        Ok(Self { file, first: true })
    }

    /// The result `r`, the next in index order.
    pub fn add(&mut self, r: &CaseResult) -> Result<(), WriteError> {
        let text = ron::ser::to_string(r).map_err(|e| ron_error(self.file.path(), e))?;
        let comma = if self.first { "" } else { "," };
        self.first = false;
        write!(self.file, "{comma}{text}").map_err(|e| WriteError::at(self.file.path(), e))
    }

    /// Completes the file and renames it into place.
    pub fn commit(mut self, interrupted: bool) -> Result<(), WriteError> {
        write!(self.file, "],interrupted:{interrupted})")
            .map_err(|e| WriteError::at(self.file.path(), e))?;
        self.file.commit()
    }
}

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
    /// A partial result does not parse.
    #[error("{}: {source}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        source: Box<ron::error::SpannedError>,
    },
    /// Two partial results are not of the same run.
    #[error("{} and {}: not shards of the same run (scenario, seed, cases and shard count must agree)", .0.display(), .1.display())]
    Mismatch(PathBuf, PathBuf),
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
    #[error("shard {0}/{1} is missing")]
    Missing(usize, usize),
    /// The shards hold another number of cases than the run.
    #[error("the shards hold {found} cases, the run has {expected}")]
    Incomplete {
        /// Cases found.
        found: usize,
        /// Cases of the run.
        expected: usize,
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

/// Checks that the partial results are every shard of one run, once each.
fn check_complete(partials: &[(PathBuf, Partial)]) -> Result<(), MergeError> {
    let Some((first_file, first)) = partials.first() else {
        return Err(MergeError::NoShards);
    };
    let n = first.shard.count;
    let mut seen = vec![None::<&Path>; n];
    for (file, p) in partials {
        let same = p.scenario_text == first.scenario_text
            && p.seed == first.seed
            && p.cases == first.cases
            && p.shard.count == n;
        if !same {
            return Err(MergeError::Mismatch(first_file.clone(), file.clone()));
        }
        if let Some(other) = seen[p.shard.index] {
            return Err(MergeError::Duplicate {
                shard: p.shard,
                first: other.to_path_buf(),
                second: file.clone(),
            });
        }
        seen[p.shard.index] = Some(file);
    }
    match seen.iter().position(Option::is_none) {
        Some(k) => Err(MergeError::Missing(k, n)),
        None => Ok(()),
    }
}

/// The shards of one run, opened for `testbench merge`: the run's plan rebuilt from them,
/// whether any was interrupted, and their results, still in their files.
pub struct Shards {
    /// The scenario as the shards ran it, with their seed and number of cases.
    pub plan: Plan,
    /// Whether a shard was interrupted.
    pub interrupted: bool,
    results: Vec<(Shard, Results)>,
}

/// Opens the partial results in `dirs` (each a shard's output folder, or a folder that
/// holds `shard.ron` one level down): reads their fields, checks that they are every shard
/// of one run, and rebuilds the run's plan.
pub fn merge(dirs: &[PathBuf]) -> Result<Shards, MergeError> {
    let headers = dirs
        .iter()
        .map(|d| {
            let file = partial_file(d)?;
            let (partial, at) = scan::header(&file)?;
            Ok((file, (partial, at)))
        })
        .collect::<Result<Vec<_>, MergeError>>()?;
    let partials: Vec<(PathBuf, Partial)> = headers
        .iter()
        .map(|(f, (p, _))| (f.clone(), p.clone()))
        .collect();
    check_complete(&partials)?;
    let first = &partials[0].1;
    let mut loaded = crate::scenario::from_text(first.scenario_text.clone(), &first.scenario_path)?;
    loaded.scenario.monte_carlo.seed = first.seed;
    let mut plan = Plan::new(loaded)?;
    plan.cases = first.cases;
    let interrupted = partials.iter().any(|(_, p)| p.interrupted);
    let results = headers
        .into_iter()
        .map(|(file, (p, at))| Ok((p.shard, Results::open(&file, at)?)))
        .collect::<Result<Vec<_>, MergeError>>()?;
    Ok(Shards {
        plan,
        interrupted,
        results,
    })
}

/// The next result of `shard`, which must be one of its cases.
fn next_of(shard: Shard, results: &mut Results) -> Result<Option<CaseResult>, MergeError> {
    let Some(r) = results.next().transpose()? else {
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
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_partition() {
        let s: Shard = "2/3".parse().unwrap();
        assert_eq!(s, Shard { index: 2, count: 3 });
        assert!(s.contains(5) && !s.contains(6));
        for bad in ["3/3", "1", "a/2", "0/0", "-1/2"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }

    #[test]
    fn partial_results_round_trip_exactly() {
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
        };
        let stab = LoopStability {
            stable: true,
            least_damping: std::f64::consts::FRAC_1_SQRT_2,
        };
        let r = CaseResult {
            index: 7,
            params: crate::run::CaseParams::from_values([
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
            ]),
            metrics: m,
            failures: vec![
                crate::run::CaseFailure::Invalid("force_rms \"quoted\" 1.2 > 1".into()),
                crate::run::CaseFailure::Threshold {
                    metric: crate::run::Metric::SettleTime,
                    value: f64::INFINITY,
                    limit: 3.0,
                },
            ],
            theory: crate::run::CaseTheory {
                inside_set: Some(false),
                set_ratio: Some(1.0000000000000002),
                continuous: stab,
                sampled: stab,
                predicted: Some(m),
                predicted_pass: None,
            },
        };
        let p = Partial {
            shard: Shard { index: 0, count: 1 },
            scenario_path: "s.ron".into(),
            scenario_text: "Scenario(\n name: \"x\" // comment\n)".into(),
            seed: u64::MAX,
            cases: 1,
            interrupted: false,
            results: vec![r.clone()],
        };
        let text = ron::ser::to_string(&p).unwrap();
        let back: Partial = ron::from_str(&text).unwrap();
        let b = &back.results[0];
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
        assert_eq!(bits(&b.metrics), bits(&r.metrics));
        assert_eq!(
            b.params.values().map(f64::to_bits),
            r.params.values().map(f64::to_bits)
        );
        assert_eq!(b.failures, r.failures);
        assert_eq!(b.theory.set_ratio, r.theory.set_ratio);
        assert_eq!(back.scenario_text, p.scenario_text);
        assert_eq!(back.seed, u64::MAX);
        // written as the cases finish, the file is the same text
        let dir = tempfile::tempdir().unwrap();
        let header = Partial {
            results: Vec::new(),
            ..p.clone()
        };
        for (results, interrupted) in [
            (vec![], false),
            (vec![r.clone()], false),
            (vec![r.clone(), r], true),
        ] {
            let mut w = PartialWriter::create(dir.path(), &header).unwrap();
            results.iter().for_each(|r| w.add(r).unwrap());
            w.commit(interrupted).unwrap();
            let whole = Partial {
                results,
                interrupted,
                ..p.clone()
            };
            let file = dir.path().join(PARTIAL_FILE);
            let written = std::fs::read_to_string(&file).unwrap();
            assert_eq!(written, ron::ser::to_string(&whole).unwrap());
            // and read back a result at a time, the fields first
            let (head, at) = scan::header(&file).unwrap();
            assert_eq!(
                ron::ser::to_string(&head).unwrap(),
                ron::ser::to_string(&Partial {
                    results: vec![],
                    ..whole.clone()
                })
                .unwrap()
            );
            let back: Vec<CaseResult> = Results::open(&file, at)
                .unwrap()
                .map(Result::unwrap)
                .collect();
            assert_eq!(
                ron::ser::to_string(&back).unwrap(),
                ron::ser::to_string(&whole.results).unwrap()
            );
        }
        // the layout of earlier versions, `interrupted` ahead of the results, reads too
        let file = dir.path().join(PARTIAL_FILE);
        let text = std::fs::read_to_string(&file).unwrap();
        let old = text
            .replacen(",results:[", ",interrupted:true,results:[", 1)
            .replacen("],interrupted:true)", "])", 1);
        assert_ne!(old, text);
        std::fs::write(&file, &old).unwrap();
        let (head, at) = scan::header(&file).unwrap();
        assert!(head.interrupted);
        assert_eq!(Results::open(&file, at).unwrap().count(), 2);
        // a file cut short is an error, not a shorter run
        let file = dir.path().join(PARTIAL_FILE);
        let text = std::fs::read_to_string(&file).unwrap();
        std::fs::write(&file, &text[..text.len() - 30]).unwrap();
        let read = scan::header(&file)
            .and_then(|(_, at)| Results::open(&file, at)?.collect::<Result<Vec<_>, _>>());
        assert!(read.is_err(), "a cut file reads as an error");
    }
}
