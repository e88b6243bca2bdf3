//! Which of a plan's cases a run covers: all, one (`--case I`), or a shard of them
//! (`--shard K/N`, the cases `i` with `i mod N = K`, merged by `testbench merge`).

use super::Plan;
use serde::{Deserialize, Serialize};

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

/// The most cases one run, or one shard, simulates: each case's result is kept for the
/// summary (a billion cases once aborted on allocation). Larger sweeps are sharded.
pub const MAX_CASES: usize = 1_000_000;

/// How many of `cases` cases a run covers: `only` alone, or those of `shard`.
pub fn case_count(cases: usize, only: Option<usize>, shard: Option<Shard>) -> usize {
    match (only, shard) {
        (Some(_), _) => 1,
        (None, None) => cases,
        (None, Some(s)) => cases.saturating_sub(s.index).div_ceil(s.count),
    }
}

/// The cases a run covers: `only` alone, or every case of the plan in `shard` (counted
/// by [`case_count`], which the caller checks against [`MAX_CASES`]).
pub fn case_indices(plan: &Plan, only: Option<usize>, shard: Option<Shard>) -> Vec<usize> {
    match (only, shard) {
        (Some(i), _) => vec![i],
        (None, None) => (0..plan.cases).collect(),
        (None, Some(s)) => (s.index..plan.cases).step_by(s.count).collect(),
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
        for (cases, shard) in [(10, "0/3"), (10, "2/3"), (2, "2/3"), (7, "0/1"), (0, "0/2")] {
            let s: Shard = shard.parse().unwrap();
            let expect = (0..cases).filter(|&i| s.contains(i)).count();
            assert_eq!(case_count(cases, None, Some(s)), expect, "{cases} {shard}");
        }
        let huge = Shard {
            index: usize::MAX - 1,
            count: usize::MAX,
        };
        assert_eq!(case_count(usize::MAX, None, Some(huge)), 1);
        for bad in ["3/3", "1", "a/2", "0/0", "-1/2"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}
