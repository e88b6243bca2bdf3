//! Latin hypercubes: `n` points, each dimension's values one in each of `n` equal
//! strata, the strata paired at random across dimensions.

use super::{mix64, unit_from_bits};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A Latin hypercube of `n` points in `dims` dimensions, drawn from a seed.
#[derive(Clone, Debug)]
pub struct Latin {
    /// Each dimension's stratum of each point.
    strata: Vec<Vec<u32>>,
    seed: u64,
}

impl Latin {
    /// The design of `n` points in `dims` dimensions drawn from `seed`.
    pub fn new(n: usize, dims: usize, seed: u64) -> Self {
        let strata = (0..dims as u64)
            .map(|d| {
                let mut rng = ChaCha8Rng::seed_from_u64(mix64(seed) ^ mix64(d));
                let mut perm: Vec<u32> = (0..n as u32).collect();
                perm.shuffle(&mut rng);
                perm
            })
            .collect();
        Self { strata, seed }
    }

    /// Point `i` (`i < n`), each coordinate uniform within its stratum.
    pub fn point(&self, i: usize) -> Vec<f64> {
        self.strata
            .iter()
            .enumerate()
            .map(|(d, perm)| {
                let jitter = unit_from_bits(mix64(mix64(self.seed ^ (d as u64) << 48) ^ i as u64));
                (f64::from(perm[i]) + jitter) / perm.len() as f64
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_point_in_each_stratum_of_every_dimension() {
        let n = 97;
        let l = Latin::new(n, 5, 11);
        let points: Vec<Vec<f64>> = (0..n).map(|i| l.point(i)).collect();
        for d in 0..5 {
            let mut strata: Vec<usize> =
                points.iter().map(|p| (p[d] * n as f64) as usize).collect();
            strata.sort_unstable();
            assert_eq!(strata, (0..n).collect::<Vec<_>>(), "dimension {d}");
        }
        assert_ne!(
            points
                .iter()
                .map(|p| (p[0] * n as f64) as usize)
                .collect::<Vec<_>>(),
            points
                .iter()
                .map(|p| (p[1] * n as f64) as usize)
                .collect::<Vec<_>>(),
            "the dimensions are paired at random"
        );
        assert_eq!(
            Latin::new(n, 5, 11).point(40),
            points[40],
            "the same seed, the same design"
        );
    }
}
