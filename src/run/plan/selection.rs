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

/// The cases a run covers: `only` alone, or every case of the plan in `shard`.
pub fn case_indices(plan: &Plan, only: Option<usize>, shard: Option<Shard>) -> Vec<usize> {
    match only {
        Some(i) => vec![i],
        None => (0..plan.cases)
            .filter(|&i| shard.is_none_or(|s| s.contains(i)))
            .collect(),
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
}
