//! Uncertain parameters: a fixed value, a distribution, or a deterministic grid.
//!
//! Case `i` draws from a generator keyed by `(seed, i)` alone, so any case can be rerun by
//! itself and results never depend on the thread count or the order cases finish in.

use super::InvalidValue;
use crate::sampling::{normal_cdf, normal_quantile};
use crate::sim::Sign;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

/// One uncertain scalar parameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Param {
    /// Always this value.
    Fixed(f64),
    /// Uniform on `[lo, hi]`.
    Uniform(f64, f64),
    /// Log-uniform on `[lo, hi]` (both positive).
    LogUniform(f64, f64),
    /// Normal.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (>= 0).
        std: f64,
    },
    /// Normal, redrawn until it falls in `[lo, hi]`.
    TruncatedNormal {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        std: f64,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// One of the values, equally likely.
    Choice(Vec<f64>),
    /// Deterministic: the listed values, combined with the other grids as a full factorial.
    Grid(Vec<f64>),
    /// Deterministic: `n` values from `lo` to `hi` (log-spaced when `log`), a grid axis.
    Sweep {
        /// First value.
        lo: f64,
        /// Last value.
        hi: f64,
        /// Number of values (>= 1).
        n: usize,
        /// Log spacing (both ends positive).
        #[serde(default)]
        log: bool,
    },
}

impl Param {
    /// The grid values of a `Grid` or `Sweep`, none for random or fixed parameters. A
    /// sweep's ends are its `lo` and `hi` exactly (`exp(ln lo)` is not always `lo`).
    pub fn grid(&self) -> Option<Vec<f64>> {
        match self {
            Param::Grid(v) => Some(v.clone()),
            Param::Sweep { lo, hi, n, log } => Some(
                (0..*n)
                    .map(|k| {
                        let t = k as f64 / (*n - 1).max(1) as f64;
                        match (k, *log) {
                            (0, _) => *lo,
                            _ if k + 1 == *n => *hi,
                            (_, true) => (lo.ln() + t * (hi.ln() - lo.ln())).exp(),
                            (_, false) => lo + t * (hi - lo),
                        }
                    })
                    .collect(),
            ),
            _ => None,
        }
    }

    /// The value at probability `u` in `(0, 1)`: the quantile function of a distribution
    /// (a normal's through [`normal_quantile`], a truncated one's within its bounds), the
    /// `u`-th of a choice's values; a fixed value is itself. Grids have none: `None`.
    pub fn quantile(&self, u: f64) -> Option<f64> {
        let pick = |v: &[f64]| v[((u * v.len() as f64) as usize).min(v.len() - 1)];
        Some(match self {
            Param::Fixed(v) => *v,
            Param::Uniform(lo, hi) => lo + (hi - lo) * u,
            Param::LogUniform(lo, hi) => (lo.ln() + (hi.ln() - lo.ln()) * u).exp(),
            Param::Normal { mean, std } => mean + std * normal_quantile(u),
            Param::TruncatedNormal { mean, std, lo, hi } => {
                let (a, b) = (normal_cdf((lo - mean) / std), normal_cdf((hi - mean) / std));
                (mean + std * normal_quantile(a + u * (b - a))).clamp(*lo, *hi)
            }
            Param::Choice(v) => pick(v),
            Param::Grid(_) | Param::Sweep { .. } => return None,
        })
    }

    /// Whether cases draw it at random (not fixed, not a grid axis).
    pub fn is_random(&self) -> bool {
        !matches!(self, Param::Fixed(_) | Param::Grid(_) | Param::Sweep { .. })
    }

    /// The value for grid index `k` (grids) or a draw from `rng` (the rest).
    pub fn sample(&self, rng: &mut ChaCha8Rng, grid_index: usize) -> f64 {
        match self {
            Param::Fixed(v) => *v,
            Param::Uniform(lo, hi) => lo + (hi - lo) * rng.random::<f64>(),
            Param::LogUniform(lo, hi) => {
                (lo.ln() + (hi.ln() - lo.ln()) * rng.random::<f64>()).exp()
            }
            Param::Normal { mean, std } => {
                Normal::new(*mean, *std).map_or(*mean, |d| d.sample(rng))
            }
            Param::TruncatedNormal { mean, std, lo, hi } => {
                let d = Normal::new(*mean, *std).ok();
                for _ in 0..10_000 {
                    let x = d.map_or(*mean, |d| d.sample(rng));
                    if (*lo..=*hi).contains(&x) {
                        return x;
                    }
                }
                mean.clamp(*lo, *hi)
            }
            Param::Choice(v) => v[rng.random_range(0..v.len())],
            Param::Grid(_) | Param::Sweep { .. } => {
                let g = self.grid().unwrap_or_default();
                g[grid_index % g.len()]
            }
        }
    }

    /// The value the parameter is centred on: the fixed value, the mean, the geometric
    /// mean of a log-uniform range, the middle of a grid.
    pub fn centre(&self) -> f64 {
        match self {
            Param::Fixed(v) => *v,
            Param::Uniform(lo, hi) => 0.5 * (lo + hi),
            Param::LogUniform(lo, hi) => (lo * hi).sqrt(),
            Param::Normal { mean, .. } | Param::TruncatedNormal { mean, .. } => *mean,
            Param::Choice(v) | Param::Grid(v) => v[v.len() / 2],
            Param::Sweep { .. } => {
                let g = self.grid().unwrap_or_default();
                g[g.len() / 2]
            }
        }
    }

    /// The smallest and largest values the parameter can take (infinite for normals).
    pub fn range(&self) -> (f64, f64) {
        match self {
            Param::Fixed(v) => (*v, *v),
            Param::Uniform(lo, hi) | Param::LogUniform(lo, hi) => (*lo, *hi),
            Param::Normal { std, mean } if *std == 0.0 => (*mean, *mean),
            Param::Normal { .. } => (f64::NEG_INFINITY, f64::INFINITY),
            Param::TruncatedNormal { lo, hi, .. } => (*lo, *hi),
            Param::Choice(v) | Param::Grid(v) => v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                    (a.min(*x), b.max(*x))
                }),
            Param::Sweep { lo, hi, .. } => (lo.min(*hi), lo.max(*hi)),
        }
    }

    /// Checks the parameter's own consistency, and that every value it can take keeps
    /// `sign`.
    pub fn validate(&self, sign: Sign) -> Result<(), InvalidValue> {
        let numbers: Vec<f64> = match self {
            Param::Fixed(v) => vec![*v],
            Param::Uniform(a, b) | Param::LogUniform(a, b) => vec![*a, *b],
            Param::Normal { mean, std } => vec![*mean, *std],
            Param::TruncatedNormal { mean, std, lo, hi } => vec![*mean, *std, *lo, *hi],
            Param::Choice(v) | Param::Grid(v) => v.clone(),
            Param::Sweep { lo, hi, .. } => vec![*lo, *hi],
        };
        if let Some(x) = numbers.iter().find(|x| !x.is_finite()) {
            return Err(InvalidValue(format!("expected finite numbers, found {x}")));
        }
        match self {
            Param::Uniform(a, b) | Param::LogUniform(a, b) if a > b => {
                return Err(InvalidValue(format!(
                    "lower bound {a} is above upper bound {b}"
                )))
            }
            Param::LogUniform(a, _) if *a <= 0.0 => {
                return Err(InvalidValue(format!(
                    "LogUniform needs positive bounds, found {a}"
                )))
            }
            Param::Normal { std, .. } if *std < 0.0 => {
                return Err(InvalidValue(format!("std must be >= 0, found {std}")))
            }
            Param::TruncatedNormal { std, lo, hi, .. } => {
                if *std <= 0.0 {
                    return Err(InvalidValue(format!("std must be > 0, found {std}")));
                }
                if lo > hi {
                    return Err(InvalidValue(format!(
                        "lower bound {lo} is above upper bound {hi}"
                    )));
                }
            }
            Param::Choice(v) | Param::Grid(v) if v.is_empty() => {
                return Err(InvalidValue("expected at least one value".into()))
            }
            Param::Sweep { n, .. } if *n == 0 => {
                return Err(InvalidValue("n must be at least 1".into()))
            }
            Param::Sweep { lo, log: true, .. } if *lo <= 0.0 => {
                return Err(InvalidValue(format!(
                    "a log sweep needs positive bounds, found {lo}"
                )))
            }
            _ => {}
        }
        let (lo, _) = self.range();
        match sign {
            Sign::Any => Ok(()),
            _ if sign.admits(lo) => Ok(()),
            Sign::Positive => Err(InvalidValue(format!(
                "expected positive values, but the parameter can be {lo}"
            ))),
            _ => Err(InvalidValue(format!(
                "expected values >= 0, but the parameter can be {lo}"
            ))),
        }
    }
}

/// The generator of case `index` of a run with `seed`.
pub fn case_rng(seed: u64, index: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index as u64);
    rng
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn case_streams_depend_on_seed_and_index_only() {
        let p = Param::LogUniform(1e4, 1e6);
        let a: Vec<f64> = (0..5).map(|i| p.sample(&mut case_rng(7, i), 0)).collect();
        let b: Vec<f64> = (0..5)
            .rev()
            .map(|i| p.sample(&mut case_rng(7, i), 0))
            .collect();
        assert_eq!(a, b.into_iter().rev().collect::<Vec<_>>());
        assert_ne!(a[0], p.sample(&mut case_rng(8, 0), 0));
        assert!(a.iter().all(|k| (1e4..=1e6).contains(k)));
    }

    #[test]
    fn log_uniform_is_uniform_in_the_log() {
        let p = Param::LogUniform(1e4, 1e6);
        let n = 20_000;
        let below = (0..n)
            .filter(|&i| p.sample(&mut case_rng(1, i), 0) < 1e5)
            .count();
        assert!((below as f64 / n as f64 - 0.5).abs() < 0.02);
    }

    #[test]
    fn sweep_spacing() {
        let s = Param::Sweep {
            lo: 1e3,
            hi: 1e5,
            n: 3,
            log: true,
        };
        let g = s.grid().unwrap();
        assert!((g[1] - 1e4).abs() < 1e-8);
        // the ends as written, where exp(ln(3e4)) is 30000.000000000007
        let ends = Param::Sweep {
            lo: 3e4,
            hi: 1e6,
            n: 3,
            log: true,
        };
        assert_ne!(3e4f64.ln().exp(), 3e4);
        let g = ends.grid().unwrap();
        assert_eq!((g[0], g[2]), (3e4, 1e6));
        let linear = Param::Sweep {
            lo: 0.2,
            hi: 0.9,
            n: 4,
            log: false,
        };
        assert_ne!(0.2 + 1.0 * (0.9 - 0.2), 0.9);
        assert_eq!(linear.grid().unwrap()[3], 0.9);
        assert_eq!(
            Param::Sweep {
                lo: 0.0,
                hi: 1.0,
                n: 5,
                log: false
            }
            .grid()
            .unwrap()[2],
            0.5
        );
    }

    #[test]
    fn invalid_parameters_are_named() {
        assert!(Param::Uniform(2.0, 1.0)
            .validate(Sign::Any)
            .unwrap_err()
            .0
            .contains("above"));
        assert!(Param::Fixed(-1.0)
            .validate(Sign::Positive)
            .unwrap_err()
            .0
            .contains("positive"));
        assert!(Param::Fixed(f64::NAN)
            .validate(Sign::Any)
            .unwrap_err()
            .0
            .contains("finite"));
        assert!(Param::Normal {
            mean: 1.0,
            std: 1.0
        }
        .validate(Sign::Positive)
        .is_err());
        // an unbounded range keeps a rule on its sign only when there is one
        let normal = Param::Normal {
            mean: 0.0,
            std: 0.03,
        };
        assert_eq!(normal.validate(Sign::Any), Ok(()));
        assert!(normal.validate(Sign::NonNegative).is_err());
        assert_eq!(Param::Uniform(0.0, 1.0).validate(Sign::NonNegative), Ok(()));
        assert!(Param::Uniform(0.0, 1.0).validate(Sign::Positive).is_err());
    }
}
