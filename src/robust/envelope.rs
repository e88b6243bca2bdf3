//! Where the guarantee holds: membership of an environment in the uncertainty set of
//! eq 12, the exact stability of the continuous loop and of the sampled-data loop the
//! controller really runs, and the stiffness and damping intervals of each around the
//! nominal.

use super::analysis::characteristic_polynomial;
use super::plant::{Environment, TargetDynamics};
use super::sampled::{sampled_stability, Sampling};
use crate::lti::{norm, Peak, Tf};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// `max_w |E_k(jw)/E(jw) - 1| / |W2(jw)|`: at most 1 exactly when `E_k` is in the
/// multiplicative uncertainty set `(1 + Delta W2) E`, `||Delta|| <= 1` (eq 12).
pub fn set_ratio(env: &Environment, nominal: &Environment, w2: &Tf) -> Peak {
    let (ek, e) = (env.tf(), nominal.tf());
    let mut corners = w2.corner_frequencies();
    corners.extend(e.corner_frequencies());
    corners.extend(ek.corner_frequencies());
    norm::sup(
        |w| {
            if w.is_infinite() {
                // E_k/E - 1 tends to the ratio of leading coefficients
                let r = limit_ratio(env, nominal);
                return r / w2.mag(f64::INFINITY);
            }
            let s = Complex64::new(0.0, w);
            let ratio = env.poly().eval(s) / nominal.poly().eval(s) - 1.0;
            ratio.norm() / w2.mag(w)
        },
        &corners,
    )
}

/// The limit of `|E_k(jw)/E(jw) - 1|` as `w -> inf`.
pub(crate) fn limit_ratio(env: &Environment, nominal: &Environment) -> f64 {
    (leading_ratio(env, nominal) - 1.0).abs()
}

/// `|E_k(jw)/E(jw)|` as `w -> inf`: the ratio of the leading coefficients when the degrees
/// agree, infinite or 0 when they do not.
pub(crate) fn leading_ratio(env: &Environment, nominal: &Environment) -> f64 {
    let leading = |e: &Environment| {
        if e.mass > 0.0 {
            (2, e.mass)
        } else if e.damping > 0.0 {
            (1, e.damping)
        } else {
            (0, e.stiffness)
        }
    };
    let ((dk, ck), (dn, cn)) = (leading(env), leading(nominal));
    match dk.cmp(&dn) {
        std::cmp::Ordering::Greater => f64::INFINITY,
        std::cmp::Ordering::Less => 0.0,
        std::cmp::Ordering::Equal => ck / cn,
    }
}

/// Stability of a loop, with its least damping ratio (negative when unstable).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoopStability {
    /// All poles in the open left half-plane (continuous) or unit disc (sampled).
    pub stable: bool,
    /// Least damping ratio of the poles (`-Re s / |s|`, sampled poles mapped by
    /// `s = ln(z)/T`); 1 for real stable poles, negative for unstable ones.
    pub least_damping: f64,
}

pub(crate) fn least_damping(poles: impl Iterator<Item = Complex64>) -> f64 {
    poles
        .map(|s| {
            if s.norm() == 0.0 {
                0.0
            } else {
                -s.re / s.norm()
            }
        })
        .fold(1.0, f64::min)
}

/// The continuous loop `1 + P_k H = 0`: roots of `G den_H + E_k num_H`.
pub fn continuous_stability(env: &Environment, g: &TargetDynamics, h: &Tf) -> LoopStability {
    let poles = characteristic_polynomial(&env.poly(), &g.poly(), h).roots();
    LoopStability {
        stable: poles.iter().all(|p| p.re < 0.0),
        least_damping: least_damping(poles.into_iter()),
    }
}

/// An interval `[lo, hi]`; `None` for an end that is unbounded within the search range.
/// Serialised as `[lo, hi]` with `null` for an unbounded end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// Lower end.
    pub lo: Option<f64>,
    /// Upper end.
    pub hi: Option<f64>,
}

impl Interval {
    /// The interval as a physical range searched over `range`, its numbers written by
    /// `number`: an end beyond the search reads `0` where the search starts at 0 (the
    /// physical end), `below X` under the search's start `X`, and `unbounded` above its end.
    pub fn text(&self, range: (f64, f64), number: impl Fn(f64) -> String) -> String {
        let lo = match (self.lo, range.0) {
            (Some(lo), _) => number(lo),
            (None, start) if start <= 0.0 => "0".to_string(),
            (None, start) => format!("below {}", number(start)),
        };
        let hi = self.hi.map_or_else(|| "unbounded".to_string(), &number);
        format!("[{lo}, {hi}]")
    }
}

impl Serialize for Interval {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        [self.lo, self.hi].serialize(s)
    }
}

/// The interval around `centre` (within `[lo, hi]`, log-spaced search when `log`) on
/// which `ok` holds, each end refined by bisection; `None` when `ok(centre)` fails.
pub fn interval_around(
    centre: f64,
    range: (f64, f64),
    log: bool,
    ok: impl Fn(f64) -> bool,
) -> Option<Interval> {
    if !ok(centre) {
        return None;
    }
    let n = 200;
    let point = |a: f64, b: f64, t: f64| {
        if log {
            (a.ln() + t * (b.ln() - a.ln())).exp()
        } else {
            a + t * (b - a)
        }
    };
    let search = |end: f64| -> Option<f64> {
        let mut last_ok = centre;
        for i in 1..=n {
            let x = point(centre, end, i as f64 / n as f64);
            if !ok(x) {
                // bisect between last_ok and x
                let (mut good, mut bad) = (last_ok, x);
                for _ in 0..60 {
                    let mid = point(good, bad, 0.5);
                    if ok(mid) {
                        good = mid;
                    } else {
                        bad = mid;
                    }
                }
                return Some(good);
            }
            last_ok = x;
        }
        None
    };
    Some(Interval {
        lo: if range.0 < centre {
            search(range.0)
        } else {
            Some(centre)
        },
        hi: if range.1 > centre {
            search(range.1)
        } else {
            Some(centre)
        },
    })
}

/// The stiffness and damping envelopes of a design (other parameters at nominal).
#[derive(Clone, Debug, Serialize)]
pub struct Envelope {
    /// The interval the `W2` set covers.
    pub guaranteed: Option<Interval>,
    /// The exact continuous-time stability interval.
    pub linear_stable: Option<Interval>,
    /// The same for the sampled-data loop.
    pub sampled_stable: Option<Interval>,
}

/// The stiffness and damping ranges an envelope is searched over.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SearchRanges {
    /// N/m.
    pub stiffness: (f64, f64),
    /// N s/m.
    pub damping: (f64, f64),
}

impl SearchRanges {
    /// Around `nominal`: stiffness from three decades below to three above it, damping from
    /// 0 to 1000 N s/m, each widened to the sampled range (its finite ends) so that every
    /// case lies inside. `testbench run` and `testbench analyze` search the same ranges.
    pub fn around(nominal: &Environment, stiffness: (f64, f64), damping: (f64, f64)) -> Self {
        let finite = |v: f64, default: f64| if v.is_finite() { v } else { default };
        let k = nominal.stiffness;
        Self {
            stiffness: (
                finite(stiffness.0, k).min(k * 1e-3),
                finite(stiffness.1, k).max(k * 1e3),
            ),
            damping: (0.0, finite(damping.1, 0.0).max(1e3)),
        }
    }
}

/// Everything needed to judge an environment against the design.
#[derive(Clone, Debug)]
pub struct Theory {
    /// The design's nominal environment.
    pub nominal: Environment,
    /// `G`.
    pub g: TargetDynamics,
    /// `H`.
    pub h: Tf,
    /// `W2`, when the design has one (a synthesised compensator).
    pub w2: Option<Tf>,
    /// The controller's sampling.
    pub sampling: Sampling,
}

impl Theory {
    /// Stiffness envelope over `range` (N/m).
    pub fn stiffness_envelope(&self, range: (f64, f64)) -> Envelope {
        let with = |k: f64| Environment {
            stiffness: k,
            ..self.nominal
        };
        self.envelope(self.nominal.stiffness, range, true, &with)
    }

    /// Damping envelope over `range` (N s/m).
    pub fn damping_envelope(&self, range: (f64, f64)) -> Envelope {
        let with = |c: f64| Environment {
            damping: c,
            ..self.nominal
        };
        self.envelope(self.nominal.damping, range, false, &with)
    }

    fn envelope(
        &self,
        centre: f64,
        range: (f64, f64),
        log: bool,
        with: &dyn Fn(f64) -> Environment,
    ) -> Envelope {
        Envelope {
            guaranteed: self.w2.as_ref().and_then(|w2| {
                interval_around(centre, range, log, |x| {
                    set_ratio(&with(x), &self.nominal, w2).value <= 1.0
                })
            }),
            linear_stable: interval_around(centre, range, log, |x| {
                continuous_stability(&with(x), &self.g, &self.h).stable
            }),
            sampled_stable: interval_around(centre, range, log, |x| {
                sampled_stability(&with(x), &self.g, &self.h, &self.sampling).stable
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::Method;
    use crate::robust::sampled::SensorLag;

    fn paper_w2() -> Tf {
        Tf::from_real(1.2, &[-1.0 / 1.2], &[-10.0])
    }
    fn g() -> TargetDynamics {
        TargetDynamics {
            kp: 1600.0,
            kv: 80.0,
        }
    }

    #[test]
    fn pure_stiffness_set_covers_ten_percent() {
        let nominal = Environment::stiffness(1e5);
        let r = |k: f64| set_ratio(&Environment::stiffness(k), &nominal, &paper_w2()).value;
        assert!((r(1.1e5) - 1.0).abs() < 1e-9, "{}", r(1.1e5));
        assert!((r(0.95e5) - 0.5).abs() < 1e-9);
        // any mass leaves the set at high frequency
        let heavy = Environment {
            mass: 0.1,
            ..nominal
        };
        assert!(set_ratio(&heavy, &nominal, &paper_w2()).value.is_infinite());
    }

    /// `H = ki/s` on a pure stiffness: `s^3 + K_v s^2 + K_p s + ki K`; Routh-Hurwitz:
    /// stable iff `0 < ki K < K_v K_p`.
    #[test]
    fn integral_stability_limit_matches_routh_hurwitz() {
        let ki = 0.2;
        let h = Tf::new(ki, vec![], vec![Complex64::new(0.0, 0.0)]);
        let theory = Theory {
            nominal: Environment::stiffness(1e5),
            g: g(),
            h,
            w2: Some(paper_w2()),
            sampling: Sampling {
                period: 1e-5,
                method: Method::Tustin { prewarp: None },
                delay: false,
                sensor: SensorLag::IDEAL,
                arm_mass: f64::INFINITY,
            },
        };
        let e = theory.stiffness_envelope((1e2, 1e8));
        let limit = 80.0 * 1600.0 / ki;
        let hi = e.linear_stable.unwrap().hi.unwrap();
        assert!((hi - limit).abs() < 1e-6 * limit, "{hi} vs {limit}");
        // a fast enough sampling approaches the continuous limit
        let hs = e.sampled_stable.unwrap().hi.unwrap();
        assert!((hs - limit).abs() < 2e-3 * limit, "{hs} vs {limit}");
        assert_eq!(
            e.linear_stable.unwrap().lo,
            None,
            "stable down to the search range"
        );
        let g = e.guaranteed.unwrap();
        assert!(
            (g.lo.unwrap() - 0.9e5).abs() < 1.0 && (g.hi.unwrap() - 1.1e5).abs() < 1.0,
            "{g:?}"
        );
    }

    /// The paper's H: Routh-Hurwitz on the characteristic polynomial, computed here with
    /// an independent Routh table, gives the lower stiffness limit (about 0.005 K_E).
    #[test]
    fn paper_design_lower_limit_matches_a_routh_table() {
        let h = Tf::from_real(
            2.7914,
            &[-40.0, -40.0, -10.0, -1.3849],
            &[-1527.0, -475.3, -2.284, 0.0113],
        );
        let routh_stable = |k: f64| {
            let c = characteristic_polynomial(&Environment::stiffness(k).poly(), &g().poly(), &h);
            let mut rows: Vec<Vec<f64>> = vec![
                c.coeffs().iter().rev().step_by(2).copied().collect(),
                c.coeffs()
                    .iter()
                    .rev()
                    .skip(1)
                    .step_by(2)
                    .copied()
                    .collect(),
            ];
            while rows[rows.len() - 1].iter().any(|x| *x != 0.0) && rows.len() < c.coeffs().len() {
                let (a, b) = (&rows[rows.len() - 2], &rows[rows.len() - 1]);
                let next: Vec<f64> = (0..a.len().saturating_sub(1))
                    .map(|i| {
                        (b[0] * a.get(i + 1).copied().unwrap_or(0.0)
                            - a[0] * b.get(i + 1).copied().unwrap_or(0.0))
                            / b[0]
                    })
                    .collect();
                rows.push(next);
            }
            rows.iter()
                .filter(|r| !r.is_empty())
                .map(|r| r[0])
                .all(|x| x > 0.0)
        };
        let theory = Theory {
            nominal: Environment::stiffness(1e5),
            g: g(),
            h: h.clone(),
            w2: Some(paper_w2()),
            sampling: Sampling {
                period: 1e-3,
                method: Method::Tustin { prewarp: None },
                delay: false,
                sensor: SensorLag::IDEAL,
                arm_mass: f64::INFINITY,
            },
        };
        let e = theory.stiffness_envelope((1e1, 1e9));
        let lo = e.linear_stable.unwrap().lo.unwrap();
        println!(
            "paper H: continuous stability from {lo:.2} N/m ({:.4} K_E)",
            lo / 1e5
        );
        assert!(
            routh_stable(lo * 1.001) && !routh_stable(lo * 0.999),
            "Routh disagrees at {lo}"
        );
        assert!((lo / 1e5 - 0.005).abs() < 0.002, "{lo}");
    }

    #[test]
    fn intervals_read_as_physical_ranges() {
        let f = |v: f64| format!("{v}");
        let open = Interval { lo: None, hi: None };
        assert_eq!(open.text((0.0, 1e3), f), "[0, unbounded]");
        assert_eq!(open.text((100.0, 1e8), f), "[below 100, unbounded]");
        let closed = Interval {
            lo: Some(9e4),
            hi: Some(1.1e5),
        };
        assert_eq!(closed.text((100.0, 1e8), f), "[90000, 110000]");
    }

    #[test]
    fn search_ranges_cover_three_decades_and_the_sampled_range() {
        let nominal = Environment::stiffness(1e5);
        let r = SearchRanges::around(&nominal, (1e4, 1e9), (0.0, 0.0));
        assert_eq!(r.stiffness, (1e2, 1e9));
        assert_eq!(r.damping, (0.0, 1e3));
        let normal = SearchRanges::around(&nominal, (f64::NEG_INFINITY, f64::INFINITY), (0.0, 5e3));
        assert_eq!(normal.stiffness, (1e2, 1e8));
        assert_eq!(normal.damping, (0.0, 5e3));
    }
}
