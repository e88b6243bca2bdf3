//! Frequency grids and suprema over frequency: the H-infinity norm of a rational function
//! and of the pointwise expressions of the robustness conditions (eq 13-19).
//!
//! A dense log grid that also contains every corner frequency brackets each local
//! maximum; golden-section search on `log omega` then refines each bracket to 1e-12 in
//! `log omega`, which puts the peak value within about 1e-12 relative. `omega = 0` and
//! `omega = inf` are candidates of their own, so monotone functions report their limit.

use super::tf::Tf;
use serde::Serialize;

/// The supremum of a function over `omega in [0, inf]` and where it is attained.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Peak {
    /// The supremum.
    pub value: f64,
    /// The frequency in rad/s where it is attained (`0`, finite, or infinite; infinite is
    /// written as `null` in JSON).
    #[serde(serialize_with = "serialize_omega")]
    pub omega: f64,
}

fn serialize_omega<S: serde::Serializer>(w: &f64, s: S) -> Result<S::Ok, S::Error> {
    if w.is_finite() {
        s.serialize_f64(*w)
    } else {
        s.serialize_none()
    }
}

/// `n` log-spaced frequencies from `lo` to `hi` inclusive.
pub fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let (a, b) = (lo.log10(), hi.log10());
    (0..n)
        .map(|i| 10f64.powf(a + (b - a) * i as f64 / (n - 1).max(1) as f64))
        .collect()
}

/// The frequency band that contains all the behaviour of functions with these corner
/// frequencies: three decades beyond the extreme corners (at least 1e-4 to 1e5 rad/s).
pub fn band(corners: &[f64]) -> (f64, f64) {
    let lo = corners.iter().copied().fold(1e-1, f64::min) * 1e-3;
    let hi = corners.iter().copied().fold(1e2, f64::max) * 1e3;
    (lo, hi)
}

/// Supremum of `f(omega)` over `[0, inf]`, where `f` is continuous and `f(inf)` is its
/// limit. `corners` are frequencies where the function may change fast (poles and zeros
/// of the rational functions it is made of).
pub fn sup(f: impl Fn(f64) -> f64, corners: &[f64]) -> Peak {
    let (lo, hi) = band(corners);
    let decades = (hi / lo).log10();
    let mut grid = log_grid(lo, hi, (decades * 100.0) as usize + 1);
    for &w in corners {
        // lightly damped poles peak near their magnitude: make sure they are sampled
        grid.extend([w * 0.999, w, w * 1.001]);
    }
    grid.retain(|w| w.is_finite() && *w > 0.0);
    grid.sort_by(f64::total_cmp);
    // corners that agree to rounding would make a bracket of zero width next to a peak
    grid.dedup_by(|b, a| *b <= *a * (1.0 + 1e-9));
    let values: Vec<f64> = grid.iter().map(|&w| f(w)).collect();

    let mut best = Peak {
        value: f(0.0),
        omega: 0.0,
    };
    let at_inf = f(f64::INFINITY);
    if at_inf > best.value {
        best = Peak {
            value: at_inf,
            omega: f64::INFINITY,
        };
    }
    for i in 0..grid.len() {
        let left = if i == 0 { f(0.0) } else { values[i - 1] };
        let right = values.get(i + 1).copied().unwrap_or(at_inf);
        if values[i] >= left && values[i] >= right {
            let a = if i == 0 { grid[0] * 0.5 } else { grid[i - 1] };
            let b = grid.get(i + 1).copied().unwrap_or(grid[i] * 2.0);
            let refined = golden_max(&f, a, b);
            let candidate = if refined.value >= values[i] {
                refined
            } else {
                Peak {
                    value: values[i],
                    omega: grid[i],
                }
            };
            if candidate.value > best.value {
                best = candidate;
            }
        }
    }
    best
}

/// Infimum of `f` over `[0, inf]` (see [`sup`]).
pub fn inf(f: impl Fn(f64) -> f64, corners: &[f64]) -> Peak {
    let p = sup(|w| -f(w), corners);
    Peak {
        value: -p.value,
        omega: p.omega,
    }
}

/// Golden-section maximisation of `f` on `[a, b]` in `log omega`.
fn golden_max(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> Peak {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut lo, mut hi) = (a.ln(), b.ln());
    let mut x1 = hi - g * (hi - lo);
    let mut x2 = lo + g * (hi - lo);
    let (mut f1, mut f2) = (f(x1.exp()), f(x2.exp()));
    while hi - lo > 1e-12 {
        if f1 < f2 {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = f(x2.exp());
        } else {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = f(x1.exp());
        }
    }
    if f1 > f2 {
        Peak {
            value: f1,
            omega: x1.exp(),
        }
    } else {
        Peak {
            value: f2,
            omega: x2.exp(),
        }
    }
}

/// The H-infinity norm `sup |F(j omega)|` of a proper rational function and its peak
/// frequency. The caller checks stability; for an unstable `F` this is the `L_inf` norm.
pub fn hinf_norm(f: &Tf) -> Peak {
    sup(|w| f.mag(w), &f.corner_frequencies())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::poly::Poly;
    use num_complex::Complex64;

    /// Independent method: the extrema of `|F(j w)|^2 = A(x)/B(x)`, `x = w^2`, are at the
    /// positive real roots of `A' B - A B'`, at `x = 0` and at infinity.
    fn critical_point_norm(f: &Tf) -> f64 {
        let sq = |p: &Poly| {
            // |p(j w)|^2 as a polynomial in x = w^2
            let n = p.coeffs().len();
            let mut re = vec![0.0; n];
            let mut im = vec![0.0; n];
            for (k, &c) in p.coeffs().iter().enumerate() {
                let sign = if (k / 2) % 2 == 0 { 1.0 } else { -1.0 };
                if k % 2 == 0 {
                    re[k / 2] += sign * c;
                } else {
                    im[k / 2] += sign * c;
                }
            }
            let re = Poly::new(re);
            let im = Poly::new(im);
            re.mul(&re)
                .add(&im.mul(&im).mul(&Poly::new(vec![0.0, 1.0])))
        };
        let a = sq(&f.num_poly());
        let b = sq(&f.den_poly());
        let crit = a
            .derivative()
            .mul(&b)
            .add(&a.mul(&b.derivative()).scale(-1.0));
        let mut best = f.mag(0.0).max(f.mag(f64::INFINITY));
        for x in crit.roots() {
            if x.im.abs() < 1e-9 * x.norm() && x.re > 0.0 {
                best = best.max(f.mag(x.re.sqrt()));
            }
        }
        best
    }

    #[test]
    fn resonant_peak_matches_closed_form() {
        for (zeta, wn) in [(0.05, 3.0), (0.2, 150.0), (0.6, 0.02), (0.01, 1.0)] {
            let p = Complex64::new(-zeta * wn, wn * (1.0 - zeta * zeta).sqrt());
            let f = Tf::new(wn * wn, vec![], vec![p, p.conj()]);
            let peak = hinf_norm(&f);
            let want = 1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt());
            let w_want = wn * (1.0 - 2.0 * zeta * zeta).sqrt();
            assert!(
                (peak.value - want).abs() <= 1e-9 * want,
                "{zeta}: {peak:?} vs {want}"
            );
            assert!((peak.omega - w_want).abs() <= 1e-4 * w_want);
        }
    }

    #[test]
    fn peaks_at_zero_and_infinity_are_found() {
        let low = Tf::from_real(2.0, &[], &[-1.0]);
        assert_eq!(
            hinf_norm(&low),
            Peak {
                value: 2.0,
                omega: 0.0
            }
        );
        let high = Tf::from_real(1.2, &[-1.0 / 1.2], &[-10.0]);
        let p = hinf_norm(&high);
        assert_eq!(p.value, 1.2);
        assert!(p.omega.is_infinite());
    }

    #[test]
    fn norm_matches_critical_point_method() {
        let cases = [
            Tf::from_real(3.0, &[-1.0, -50.0], &[-2.0, -7.0, -400.0]),
            Tf::new(
                10.0,
                vec![Complex64::new(-0.3, 4.0), Complex64::new(-0.3, -4.0)],
                vec![
                    Complex64::new(-0.5, 6.0),
                    Complex64::new(-0.5, -6.0),
                    Complex64::new(-1.0, 0.0),
                ],
            ),
            Tf::from_real(0.278, &[-10.0, -1.38], &[-3.81, -1.01]),
        ];
        for f in &cases {
            let a = hinf_norm(f).value;
            let b = critical_point_norm(f);
            assert!((a - b).abs() <= 1e-9 * b, "{f}: {a} vs {b}");
        }
    }
}
