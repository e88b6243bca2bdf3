//! An uncertainty weight `W_2` that covers a box of environments, in the spirit of
//! MATLAB's `ucover` (docs/theory.md, "Covering a box of environments").
//!
//! Every environment `E_k` of the box must lie in the multiplicative set
//! `(1 + Delta W_2) E`, `||Delta|| <= 1` (eq 12), that is
//! `|W_2(jw)| >= |E_k(jw)/E(jw) - 1|` at every frequency. The numerator of
//! `E_k/E - 1 = ((K_k - K) - (M_k - M) w^2 + j (C_k - C) w) / E(jw)` is affine in
//! `(K_k, C_k, M_k)`, so its modulus is convex on the box and the largest relative error
//! at each frequency is attained at one of the box's eight corners: the bound is exact,
//! not sampled.
//!
//! The weight is a gain times `order` first- and second-order sections, each stable and
//! minimum phase by construction. Its shape minimises the mean of `ln(|W_2|/bound)` over
//! a log grid (the cover hugs the bound), and its gain makes the tightest frequency touch
//! `margin` times the bound, checked on the continuum (not only the grid) with the
//! refined supremum of [`norm::sup`].
//!
//! The controller acts on samples and holds its torque for a period: below the Nyquist
//! frequency the loop sees that as a delay of about half a period, plus the scenario's
//! one-period delay when it has one. [`Uncertainty::delay`] covers every delay up to that
//! one; with it, the worst case over the delay is still attained at a corner of the box
//! (a maximum of convex functions is convex).

use super::envelope::{leading_ratio, limit_ratio};
use super::nelder_mead::nelder_mead;
use super::plant::Environment;
use crate::lti::{norm, Poly, Tf};
use num_complex::Complex64;
use serde::Serialize;

/// The box of environments a scenario's parameter ranges span.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EnvironmentBox {
    /// `[K_lo, K_hi]`, N/m.
    pub stiffness: (f64, f64),
    /// `[C_lo, C_hi]`, N s/m.
    pub damping: (f64, f64),
    /// `[M_lo, M_hi]`, kg.
    pub mass: (f64, f64),
}

impl EnvironmentBox {
    /// The eight corners (fewer distinct ones where a range is a point).
    pub fn corners(&self) -> Vec<Environment> {
        let mut out = Vec::with_capacity(8);
        for stiffness in [self.stiffness.0, self.stiffness.1] {
            for damping in [self.damping.0, self.damping.1] {
                for mass in [self.mass.0, self.mass.1] {
                    out.push(Environment {
                        mass,
                        damping,
                        stiffness,
                    });
                }
            }
        }
        out.dedup();
        out
    }

    /// Whether `env` lies in the box.
    pub fn contains(&self, env: &Environment) -> bool {
        let within = |(lo, hi): (f64, f64), x: f64| lo <= x && x <= hi;
        within(self.stiffness, env.stiffness)
            && within(self.damping, env.damping)
            && within(self.mass, env.mass)
    }
}

/// The largest relative error over the box at one frequency, and the corner with it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BoundPoint {
    /// rad/s.
    pub omega: f64,
    /// `max_k |E_k(jw)/E(jw) - 1|`.
    pub value: f64,
    /// The corner `E_k` that attains it.
    pub corner: Environment,
}

/// What a weight must cover: the environments of a box around a nominal, each seen
/// through an unknown delay of up to `delay` (the controller's hold and its delay).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Uncertainty {
    /// The box of environments.
    pub bx: EnvironmentBox,
    /// The nominal `E` the design assumes.
    pub nominal: Environment,
    /// The largest delay between the measured force and its torque, s (0: none).
    pub delay: f64,
}

impl Uncertainty {
    /// `|E_k(jw) e^(-jw d)/E(jw) - 1|` at its worst over `d` in `[0, delay]`; at
    /// `omega = inf` its limit (its limit superior with a delay).
    pub fn relative_error(&self, env: &Environment, omega: f64) -> f64 {
        let nominal = &self.nominal;
        if omega.is_infinite() {
            return if self.delay > 0.0 {
                leading_ratio(env, nominal) + 1.0
            } else {
                limit_ratio(env, nominal)
            };
        }
        let s = Complex64::new(0.0, omega);
        let a = env.poly().eval(s) / nominal.poly().eval(s);
        worst_over_delay(a, omega * self.delay)
    }

    /// The largest relative error over the box at `omega`: the maximum over its corners.
    pub fn bound(&self, omega: f64) -> BoundPoint {
        self.bx
            .corners()
            .into_iter()
            .map(|corner| BoundPoint {
                omega,
                value: self.relative_error(&corner, omega),
                corner,
            })
            .max_by(|a, b| a.value.total_cmp(&b.value))
            .expect("a box has corners")
    }

    /// The corner frequencies of the nominal, the box's corners and the delay.
    fn corners(&self) -> Vec<f64> {
        let mut corners = self.nominal.tf().corner_frequencies();
        for c in self.bx.corners() {
            corners.extend(c.tf().corner_frequencies());
        }
        if self.delay > 0.0 {
            corners.push(1.0 / self.delay);
        }
        corners
    }

    /// The log grid the fit works on: three decades beyond the extreme corners, 40 points
    /// a decade.
    pub fn grid(&self) -> Vec<f64> {
        let (lo, hi) = norm::band(&self.corners());
        norm::log_grid(lo, hi, ((hi / lo).log10() * 40.0) as usize + 1)
    }
}

/// `max |a e^(-j theta) - 1|` over `theta` in `[0, max_phase]`:
/// `|a|^2 + 1 - 2 |a| cos(arg a - theta)` is largest where `arg a - theta` comes closest
/// to an odd multiple of `pi`.
fn worst_over_delay(a: Complex64, max_phase: f64) -> f64 {
    let at = |theta: f64| (a * Complex64::from_polar(1.0, -theta) - 1.0).norm();
    if max_phase <= 0.0 {
        return at(0.0);
    }
    // the first theta >= 0 with arg a - theta = -pi (mod 2 pi) gives |a| + 1
    let first = (a.arg() + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU);
    if first <= max_phase {
        return a.norm() + 1.0;
    }
    at(0.0).max(at(max_phase))
}

/// Why a box cannot be covered.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CoverError {
    /// The box holds bodies with mass but the nominal has none: `|E_k/E - 1|` grows as
    /// `M_k w^2 / K` without bound, and no proper weight covers it.
    #[error("the box's masses {lo}..{hi} kg cannot be covered around a massless nominal: |E/E0 - 1| grows as M w^2 / K without bound; give the nominal a mass")]
    MasslessNominal {
        /// Least mass of the box, kg.
        lo: f64,
        /// Largest mass of the box, kg.
        hi: f64,
    },
    /// Every corner equals the nominal: there is no uncertainty to cover.
    #[error("the box is the nominal environment itself: there is no uncertainty to cover")]
    Empty,
    /// The order is outside what the fit supports.
    #[error("cover order {0} is not supported (0 to {MAX_ORDER})")]
    Order(usize),
    /// The margin is not a number >= 1.
    #[error("cover margin {0} must be a number >= 1")]
    Margin(f64),
}

/// The largest order [`cover`] fits.
pub const MAX_ORDER: usize = 6;

/// A weight that covers a box, and how closely.
#[derive(Clone, Debug, Serialize)]
pub struct Cover {
    /// The weight: stable, minimum phase and biproper.
    pub w2: Tf,
    /// Its order.
    pub order: usize,
    /// `min_w |W_2| / bound`: exactly the requested margin.
    pub margin: f64,
    /// Where `|W_2|` comes closest to the bound, and the corner that sets it there.
    pub tightest: BoundPoint,
    /// The peak of the bound over frequency.
    pub bound_peak: BoundPoint,
    /// The mean of `20 log10(|W_2| / bound)` over the fit's grid, dB: how far above the
    /// bound the weight runs on average.
    pub mean_excess_db: f64,
}

/// The smallest weight of `order` (in the sense of the module's doc) with
/// `|W_2(jw)| >= margin * bound(w)` at every `w`.
pub fn cover(u: &Uncertainty, order: usize, margin: f64) -> Result<Cover, CoverError> {
    if order > MAX_ORDER {
        return Err(CoverError::Order(order));
    }
    if !(margin.is_finite() && margin >= 1.0) {
        return Err(CoverError::Margin(margin));
    }
    if u.nominal.mass == 0.0 && u.bx.mass.1 > 0.0 {
        return Err(CoverError::MasslessNominal {
            lo: u.bx.mass.0,
            hi: u.bx.mass.1,
        });
    }
    let omegas = u.grid();
    let bound: Vec<BoundPoint> = omegas.iter().map(|&w| u.bound(w)).collect();
    let peak = *bound
        .iter()
        .max_by(|a, b| a.value.total_cmp(&b.value))
        .expect("the grid is not empty");
    if peak.value == 0.0 {
        return Err(CoverError::Empty);
    }
    // a corner that equals the nominal has no error at all: keep the logarithm finite
    let floor = peak.value * 1e-9;
    let b: Vec<f64> = bound.iter().map(|p| p.value.max(floor)).collect();
    let shape = Shape::fit(order, &omegas, &b);
    let unit = shape.tf(1.0);

    // the gain from the continuum: the refined supremum of each corner's relative error
    // over |shape| (smooth where the maximum over corners is not)
    let mut corners = u.corners();
    corners.extend(unit.corner_frequencies());
    let (worst, corner) =
        u.bx.corners()
            .into_iter()
            .map(|c| {
                (
                    norm::sup(|w| u.relative_error(&c, w) / unit.mag(w), &corners),
                    c,
                )
            })
            .max_by(|a, b| a.0.value.total_cmp(&b.0.value))
            .expect("a box has corners");
    let tightest = BoundPoint {
        omega: worst.omega,
        value: u.relative_error(&corner, worst.omega),
        corner,
    };
    let w2 = shape.tf(margin * worst.value);
    let mean_excess_db = omegas
        .iter()
        .zip(&b)
        .map(|(&w, &bw)| 20.0 * (w2.mag(w) / bw).log10())
        .sum::<f64>()
        / omegas.len() as f64;
    Ok(Cover {
        w2,
        order,
        margin,
        tightest,
        bound_peak: peak,
        mean_excess_db,
    })
}

/// The shape of a weight without its gain: second-order sections
/// `(s^2/wz^2 + 2 zz s/wz + 1)/(s^2/wp^2 + 2 zp s/wp + 1)` and at most one first-order
/// section `(s/z + 1)/(s/p + 1)`, all parameters positive (stored as logarithms).
struct Shape {
    order: usize,
    x: Vec<f64>,
}

impl Shape {
    fn sections(order: usize) -> (usize, bool) {
        (order / 2, order % 2 == 1)
    }

    fn magnitude(order: usize, x: &[f64], w: f64) -> f64 {
        let (pairs, single) = Self::sections(order);
        let mut m = 1.0;
        for k in 0..pairs {
            let sos = |wn: f64, zeta: f64| {
                let r = w / wn.exp();
                Complex64::new(1.0 - r * r, 2.0 * zeta.exp() * r).norm()
            };
            let v = &x[4 * k..4 * k + 4];
            m *= sos(v[0], v[1]) / sos(v[2], v[3]);
        }
        if single {
            let v = &x[4 * pairs..];
            m *= (1.0 + (w / v[0].exp()).powi(2)).sqrt() / (1.0 + (w / v[1].exp()).powi(2)).sqrt();
        }
        m
    }

    /// `J(x)`: the mean log excess of the weight over the bound once its gain makes it
    /// touch the bound.
    fn objective(order: usize, x: &[f64], omegas: &[f64], b: &[f64]) -> f64 {
        let logs: Vec<f64> = omegas
            .iter()
            .zip(b)
            .map(|(&w, &bw)| (Self::magnitude(order, x, w) / bw).ln())
            .collect();
        let least = logs.iter().copied().fold(f64::INFINITY, f64::min);
        logs.iter().map(|l| l - least).sum::<f64>() / logs.len() as f64
    }

    /// Fits the shape by Nelder-Mead from starts that put the sections' corners (zeros on
    /// poles, so each start is a constant weight) at spread positions in the band, and
    /// from the fit of order `order - 2` with one cancelled section added, so that a higher
    /// order never fits worse than the order two below it.
    fn fit(order: usize, omegas: &[f64], b: &[f64]) -> Self {
        let (pairs, single) = Self::sections(order);
        let (lo, hi) = (omegas[0].ln(), omegas[omegas.len() - 1].ln());
        let f = |x: &[f64]| {
            let inside = x
                .iter()
                .enumerate()
                .all(|(i, &v)| Self::is_damping(order, i) || (lo..=hi).contains(&v));
            if inside {
                Self::objective(order, x, omegas, b)
            } else {
                f64::INFINITY
            }
        };
        let sections = pairs + usize::from(single);
        let lower = (order >= 2).then(|| Self::fit(order - 2, omegas, b));
        let mut best: Option<(f64, Vec<f64>)> = None;
        for start in 0..8 {
            let t = |k: usize| (k as f64 + 0.5 + (start as f64 - 3.5) / 8.0) / sections as f64;
            let place = |k: usize| lo + (hi - lo) * t(k).clamp(0.02, 0.98);
            let mut spread = Vec::with_capacity(order * 2);
            for k in 0..pairs {
                let w = place(k);
                spread.extend([w, 0.0, w, 0.0]);
            }
            if single {
                let w = place(pairs);
                spread.extend([w, w]);
            }
            let mut starts = vec![spread];
            if let Some(lower) = &lower {
                let w = lo + (hi - lo) * (start as f64 + 0.5) / 8.0;
                let split = 4 * (pairs - 1);
                let mut x = lower.x[..split].to_vec();
                x.extend([w, 0.0, w, 0.0]);
                x.extend(&lower.x[split..]);
                starts.push(x);
            }
            for x in starts {
                let fitted = nelder_mead(&f, x);
                if best.as_ref().is_none_or(|(v, _)| fitted.0 < *v) {
                    best = Some(fitted);
                }
            }
        }
        Self {
            order,
            x: best.map(|(_, x)| x).unwrap_or_default(),
        }
    }

    /// Whether parameter `i` is a section's damping ratio (unbounded in log).
    fn is_damping(order: usize, i: usize) -> bool {
        let (pairs, _) = Self::sections(order);
        i < 4 * pairs && i % 2 == 1
    }

    /// The weight `gain * shape` as a transfer function.
    fn tf(&self, gain: f64) -> Tf {
        let (pairs, single) = Self::sections(self.order);
        let (mut num, mut den) = (Poly::constant(gain), Poly::constant(1.0));
        let sos = |wn: f64, zeta: f64| {
            let (wn, zeta) = (wn.exp(), zeta.exp());
            Poly::new(vec![1.0, 2.0 * zeta / wn, 1.0 / (wn * wn)])
        };
        for k in 0..pairs {
            let v = &self.x[4 * k..4 * k + 4];
            num = num.mul(&sos(v[0], v[1]));
            den = den.mul(&sos(v[2], v[3]));
        }
        if single {
            let v = &self.x[4 * pairs..];
            num = num.mul(&Poly::new(vec![1.0, (-v[0]).exp()]));
            den = den.mul(&Poly::new(vec![1.0, (-v[1]).exp()]));
        }
        Tf::from_polys(&num, &den)
    }
}

/// Where a box makes robust performance impossible for every compensator: a frequency at
/// which `|W_1|` and the box's relative error both reach 1. There
/// `|W_1 S| + |W_2 T| >= min(|W_1|, |W_2|) |S + T| >= 1` for any `H`, since `S + T = 1`
/// and any cover has `|W_2| >= bound`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PerformanceLimit {
    /// The frequency where `min(|W_1|, bound)` is largest, and the bound there.
    pub at: BoundPoint,
    /// `|W_1(jw)|` there.
    pub w1: f64,
}

impl PerformanceLimit {
    /// `min(|W_1|, bound)` at that frequency: at least 1 when no `H` can succeed.
    pub fn value(&self) -> f64 {
        self.w1.min(self.at.value)
    }

    /// Whether no compensator can meet robust performance for the box.
    pub fn impossible(&self) -> bool {
        self.value() >= 1.0
    }
}

/// The frequency of the fit's grid where the box comes closest to ruling robust
/// performance out for `w1`.
pub fn performance_limit(u: &Uncertainty, w1: &Tf) -> PerformanceLimit {
    u.grid()
        .into_iter()
        .map(|w| PerformanceLimit {
            at: u.bound(w),
            w1: w1.mag(w),
        })
        .max_by(|a, b| a.value().total_cmp(&b.value()))
        .expect("the grid is not empty")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robust::envelope::set_ratio;

    fn ten_percent(delay: f64) -> Uncertainty {
        Uncertainty {
            bx: EnvironmentBox {
                stiffness: (9e4, 1.1e5),
                damping: (18.0, 22.0),
                mass: (0.045, 0.055),
            },
            nominal: Environment {
                mass: 0.05,
                damping: 20.0,
                stiffness: 1e5,
            },
            delay,
        }
    }

    #[test]
    fn a_stiffness_only_box_is_covered_by_a_constant() {
        // E_k/E - 1 = dK/K at every frequency when only K varies and E = K
        let u = Uncertainty {
            bx: EnvironmentBox {
                stiffness: (9e4, 1.1e5),
                damping: (0.0, 0.0),
                mass: (0.0, 0.0),
            },
            nominal: Environment::stiffness(1e5),
            delay: 0.0,
        };
        for order in 0..=2 {
            let c = cover(&u, order, 1.05).unwrap();
            for w in u.grid() {
                let m = c.w2.mag(w);
                assert!(
                    (m / 0.105 - 1.0).abs() < 0.01,
                    "order {order}: |W2({w})| = {m}"
                );
            }
        }
    }

    #[test]
    fn the_worst_delay_matches_a_dense_search_over_delays() {
        let u = ten_percent(5e-4);
        for w in [1.0, 300.0, 1414.0, 4000.0, 7000.0] {
            for corner in u.bx.corners() {
                let exact = u.relative_error(&corner, w);
                let s = Complex64::new(0.0, w);
                let dense = (0..=20_000)
                    .map(|i| {
                        let d = u.delay * i as f64 / 20_000.0;
                        let a = corner.poly().eval(s) / u.nominal.poly().eval(s);
                        (a * Complex64::from_polar(1.0, -w * d) - 1.0).norm()
                    })
                    .fold(0.0, f64::max);
                assert!(
                    exact >= dense - 1e-12 && exact <= dense * (1.0 + 1e-6),
                    "{w}: {exact} {dense}"
                );
            }
        }
    }

    #[test]
    fn the_weight_is_stable_minimum_phase_biproper_and_covers_every_corner() {
        let u = ten_percent(0.0);
        for order in 0..=4 {
            let c = cover(&u, order, 1.1).unwrap();
            assert!(c.w2.is_stable() && c.w2.is_minimum_phase(), "{}", c.w2);
            assert_eq!(c.w2.relative_degree(), 0, "{}", c.w2);
            // an independent supremum: eq 12's set ratio of each corner
            for corner in u.bx.corners() {
                let r = set_ratio(&corner, &u.nominal, &c.w2).value;
                assert!(r <= 1.0 / 1.1 + 1e-9, "order {order}: ratio {r}");
            }
            let at = c.tightest;
            let touch = c.w2.mag(at.omega) / at.value;
            assert!((touch - 1.1).abs() < 1e-6, "order {order}: {touch}");
        }
    }

    #[test]
    fn a_higher_order_hugs_the_bound_at_least_as_closely() {
        let u = ten_percent(0.0);
        let excess: Vec<f64> = (0..=4)
            .map(|n| cover(&u, n, 1.0).unwrap().mean_excess_db)
            .collect();
        for k in 2..excess.len() {
            assert!(excess[k] <= excess[k - 1 - k % 2] + 1e-9, "{excess:?}");
        }
        assert!(excess[2] < excess[1] && excess[1] < excess[0], "{excess:?}");
        // one corner's relative error is itself a biproper second-order magnitude, and one
        // corner sets the bound almost everywhere: a second-order weight follows it to
        // within 0.1 dB on average, where a constant sits above by the bound's peak
        assert!(excess[2] < 0.1, "{excess:?}");
    }

    #[test]
    fn a_delay_makes_the_weight_reach_one_plus_the_mass_ratio() {
        let u = ten_percent(5e-4);
        let c = cover(&u, 2, 1.0).unwrap();
        // above the delay's corner the worst phase turns E_k/E into -|E_k/E|
        assert!(
            c.w2.mag(f64::INFINITY) >= 1.0 + 0.055 / 0.05 - 1e-9,
            "{}",
            c.w2
        );
        for w in u.grid() {
            assert!(c.w2.mag(w) >= u.bound(w).value * (1.0 - 1e-9), "{w}");
        }
    }

    #[test]
    fn bad_requests_are_refused() {
        let u = ten_percent(0.0);
        let massless = Uncertainty {
            nominal: Environment {
                mass: 0.0,
                ..u.nominal
            },
            ..u
        };
        assert_eq!(
            cover(&massless, 1, 1.0).unwrap_err(),
            CoverError::MasslessNominal {
                lo: 0.045,
                hi: 0.055
            }
        );
        assert_eq!(cover(&u, 1, 0.9).unwrap_err(), CoverError::Margin(0.9));
        assert_eq!(cover(&u, 9, 1.0).unwrap_err(), CoverError::Order(9));
        let point = Uncertainty {
            bx: EnvironmentBox {
                stiffness: (1e5, 1e5),
                damping: (20.0, 20.0),
                mass: (0.05, 0.05),
            },
            ..u
        };
        assert_eq!(cover(&point, 1, 1.0).unwrap_err(), CoverError::Empty);
    }
}
