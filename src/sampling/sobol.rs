//! Sobol's sequence (Bratley and Fox's construction, Joe and Kuo's direction numbers),
//! randomised by a digital shift: every point of the unshifted sequence XOR-ed with one
//! random word per dimension, which keeps its stratification.

use super::mix64;

/// Bits of each coordinate.
const BITS: usize = 32;

/// Joe and Kuo's primitive polynomials and initial direction numbers for dimensions 2 to
/// 11 (`new-joe-kuo-6.21201`): degree `s`, coefficients `a`, the `m_k`. Dimension 1 is
/// van der Corput's sequence.
const JOE_KUO: [(usize, u32, &[u32]); 10] = [
    (1, 0, &[1]),
    (2, 1, &[1, 3]),
    (3, 1, &[1, 3, 1]),
    (3, 2, &[1, 1, 1]),
    (4, 1, &[1, 1, 3, 3]),
    (4, 4, &[1, 3, 5, 13]),
    (5, 2, &[1, 1, 5, 5, 17]),
    (5, 4, &[1, 1, 5, 5, 5]),
    (5, 7, &[1, 1, 7, 11, 19]),
    (5, 11, &[1, 1, 5, 1, 1]),
];

/// Sobol's sequence in up to [`Sobol::MAX_DIMS`] dimensions, its point `i` computed
/// directly (the Gray-code order, without the points before it).
#[derive(Clone, Debug)]
pub struct Sobol {
    /// Direction numbers, `BITS` a dimension.
    directions: Vec<[u32; BITS]>,
    /// The digital shift of each dimension (0: the unshifted sequence).
    shift: Vec<u32>,
}

impl Sobol {
    /// The most dimensions it has direction numbers for (one per uncertain parameter).
    pub const MAX_DIMS: usize = JOE_KUO.len() + 1;

    /// The sequence in `dims` dimensions, shifted by words drawn from `seed` (`None`: the
    /// unshifted sequence, whose first point is the origin). Panics beyond
    /// [`Sobol::MAX_DIMS`].
    pub fn new(dims: usize, seed: Option<u64>) -> Self {
        assert!(
            dims <= Self::MAX_DIMS,
            "Sobol's sequence here has at most {} dimensions",
            Self::MAX_DIMS
        );
        let mut directions = Vec::with_capacity(dims);
        if dims > 0 {
            directions.push(std::array::from_fn(|k| 1u32 << (BITS - 1 - k)));
        }
        for &(s, a, m) in JOE_KUO.iter().take(dims.saturating_sub(1)) {
            let mut v = [0u32; BITS];
            for k in 0..s {
                v[k] = m[k] << (BITS - 1 - k);
            }
            for k in s..BITS {
                let mut x = v[k - s] ^ (v[k - s] >> s);
                for l in 1..s {
                    if (a >> (s - 1 - l)) & 1 == 1 {
                        x ^= v[k - l];
                    }
                }
                v[k] = x;
            }
            directions.push(v);
        }
        let shift = (0..dims as u64)
            .map(|d| seed.map_or(0, |s| (mix64(mix64(s) ^ d) >> 32) as u32))
            .collect();
        Self { directions, shift }
    }

    /// The number of dimensions.
    pub fn dims(&self) -> usize {
        self.directions.len()
    }

    /// Point `i` (the `i`-th in Gray-code order), each coordinate in `(0, 1)`: the centre
    /// of its cell of width `2^-32`.
    pub fn point(&self, i: u64) -> Vec<f64> {
        let gray = i ^ (i >> 1);
        self.directions
            .iter()
            .zip(&self.shift)
            .map(|(v, shift)| {
                let x = (0..BITS)
                    .filter(|&k| (gray >> k) & 1 == 1)
                    .fold(*shift, |x, k| x ^ v[k]);
                (f64::from(x) + 0.5) / (1u64 << BITS) as f64
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cell of width `2^-m` a coordinate lies in.
    fn cell(u: f64, m: u32) -> usize {
        (u * f64::from(1u32 << m)) as usize
    }

    #[test]
    fn the_first_points_are_the_published_ones() {
        // Joe and Kuo's sequence in Gray-code order (as scipy.stats.qmc.Sobol(scramble=False)
        // and Bratley and Fox list it): the first coordinates in three dimensions
        let expected = [
            [0.0, 0.0, 0.0],
            [0.5, 0.5, 0.5],
            [0.75, 0.25, 0.25],
            [0.25, 0.75, 0.75],
            [0.375, 0.375, 0.625],
            [0.875, 0.875, 0.125],
            [0.625, 0.125, 0.875],
            [0.125, 0.625, 0.375],
        ];
        let s = Sobol::new(3, None);
        let half_cell = 0.5 / 2f64.powi(32);
        for (i, e) in expected.iter().enumerate() {
            let p = s.point(i as u64);
            for d in 0..3 {
                assert!(
                    (p[d] - half_cell - e[d]).abs() < 1e-15,
                    "point {i} dim {d}: {p:?}"
                );
            }
        }
    }

    /// Every dimension's first `2^m` points fall one in each interval of width `2^-m`,
    /// and the first two dimensions form a (0, m, 2)-net: one point in each elementary
    /// box of area `2^-m`, shifted or not.
    #[test]
    fn stratifies_every_dimension_and_the_first_two_as_a_net() {
        for seed in [None, Some(7), Some(123_456)] {
            let s = Sobol::new(Sobol::MAX_DIMS, seed);
            for m in 1..=10u32 {
                let n = 1usize << m;
                let points: Vec<Vec<f64>> = (0..n as u64).map(|i| s.point(i)).collect();
                for d in 0..s.dims() {
                    let mut seen = vec![false; n];
                    for p in &points {
                        assert!(
                            !std::mem::replace(&mut seen[cell(p[d], m)], true),
                            "dim {d}, m {m}"
                        );
                    }
                }
                for j in 0..=m {
                    let mut seen = vec![false; n];
                    for p in &points {
                        let k = cell(p[0], j) << (m - j) | cell(p[1], m - j);
                        assert!(
                            !std::mem::replace(&mut seen[k], true),
                            "box 2^-{j} x 2^-{}",
                            m - j
                        );
                    }
                }
            }
        }
    }
}
