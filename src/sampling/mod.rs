//! Designs of experiments over the unit cube, and the normal distribution's quantiles
//! that map them onto a parameter's distribution: Sobol's low-discrepancy sequence
//! ([`Sobol`]), Latin hypercubes ([`Latin`]), [`normal_cdf`] and [`normal_quantile`].
//! The Monte-Carlo sampler and the search both read them.

mod latin;
mod normal;
mod sobol;

pub use latin::Latin;
pub use normal::{normal_cdf, normal_quantile};
pub use sobol::Sobol;

/// A 64-bit mix of `x` (SplitMix64's finaliser): the seed of one stream from a seed and
/// an index, and the bits of one uniform draw.
pub fn mix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// A uniform number in `[0, 1)` from 53 bits of `x`.
pub fn unit_from_bits(x: u64) -> f64 {
    (x >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}
