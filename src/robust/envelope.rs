//! Where the guarantee holds: membership of an environment in the uncertainty set of
//! eq 12, the exact stability of the continuous loop and of the sampled-data loop the
//! controller really runs, and the stiffness and damping intervals of each around the
//! nominal.

use super::analysis::characteristic_polynomial;
use super::plant::{Environment, TargetDynamics};
use crate::lti::{norm, DiscreteTf, Method, Peak, Sos, Tf};
use nalgebra::DMatrix;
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

fn limit_ratio(env: &Environment, nominal: &Environment) -> f64 {
    let k = |e: &Environment| {
        if e.mass > 0.0 {
            (2, e.mass)
        } else if e.damping > 0.0 {
            (1, e.damping)
        } else {
            (0, e.stiffness)
        }
    };
    let ((dk, ck), (dn, cn)) = (k(env), k(nominal));
    match dk.cmp(&dn) {
        std::cmp::Ordering::Greater => f64::INFINITY,
        std::cmp::Ordering::Less => 1.0,
        std::cmp::Ordering::Equal => (ck / cn - 1.0).abs(),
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

fn least_damping(poles: impl Iterator<Item = Complex64>) -> f64 {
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

/// How the controller samples the loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampling {
    /// Control period, s.
    pub period: f64,
    /// Discretisation of `H`.
    pub method: Method,
    /// One period of delay between measurement and acceleration.
    pub delay: bool,
}

/// State-space `(A, B, C, D)` of a cascade of second-order sections (transposed direct
/// form II, two states per section).
fn sos_state_space(sos: &Sos) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, f64) {
    let n = 2 * sos.sections.len();
    let (mut a, mut b, mut c) = (
        DMatrix::zeros(n, n),
        DMatrix::zeros(n, 1),
        DMatrix::zeros(1, n),
    );
    // the input of section j is u_j = C_prev x + D_prev u; build section by section
    let mut c_in = DMatrix::<f64>::zeros(1, n); // u_j as a function of the states
    let mut d_in = 1.0; // and of the input
    for (j, s) in sos.sections.iter().enumerate() {
        let (w1, w2) = (2 * j, 2 * j + 1);
        let [b0, b1, b2] = s.b;
        let [a1, a2] = s.a;
        // y = b0 u + w1; w1+ = (b1 - a1 b0) u - a1 w1 + w2; w2+ = (b2 - a2 b0) u - a2 w1
        for k in 0..n {
            a[(w1, k)] += (b1 - a1 * b0) * c_in[(0, k)];
            a[(w2, k)] += (b2 - a2 * b0) * c_in[(0, k)];
        }
        a[(w1, w1)] -= a1;
        a[(w1, w2)] += 1.0;
        a[(w2, w1)] -= a2;
        b[(w1, 0)] += (b1 - a1 * b0) * d_in;
        b[(w2, 0)] += (b2 - a2 * b0) * d_in;
        let mut c_out = c_in.clone() * b0;
        c_out[(0, w1)] += 1.0;
        c_in = c_out;
        d_in *= b0;
    }
    c.copy_from(&c_in);
    (a, b, c, d_in)
}

/// The sampled-data loop the controller runs: the tool as a double integrator under a
/// held acceleration, the environment `f = M xdd + C xd + K x`, the discretised `H`, the
/// position feedback `K_p`, `K_v`, and the optional delay. Stable when every eigenvalue
/// of its one-period map is inside the unit circle.
pub fn sampled_stability(
    env: &Environment,
    g: &TargetDynamics,
    h: &Tf,
    sampling: &Sampling,
) -> LoopStability {
    let t = sampling.period;
    let sos = DiscreteTf::from_continuous(h, t, sampling.method).to_sos();
    let (ah, bh, ch, dh) = sos_state_space(&sos);
    let nh = ah.nrows();
    // states: x, v, a_applied (the acceleration held over the last period), H's states,
    // and with a delay the queued command
    let extra = usize::from(sampling.delay);
    let n = 3 + nh + extra;
    let (ix, iv, ia, ih) = (0, 1, 2, 3);
    // sampled force f = M a_applied + C v + K x, as a row over the states
    let mut f = DMatrix::<f64>::zeros(1, n);
    f[(0, ix)] = env.stiffness;
    f[(0, iv)] = env.damping;
    f[(0, ia)] = env.mass;
    // H's output y = C_H w + D_H f; the command a_cmd = -K_v v - K_p x - y
    let mut a_cmd = DMatrix::<f64>::zeros(1, n);
    a_cmd[(0, ix)] = -g.kp;
    a_cmd[(0, iv)] = -g.kv;
    for k in 0..nh {
        a_cmd[(0, ih + k)] -= ch[(0, k)];
    }
    a_cmd -= &f * dh;
    // the acceleration applied over the coming period
    let a_now = if sampling.delay {
        let mut r = DMatrix::<f64>::zeros(1, n);
        r[(0, 3 + nh)] = 1.0;
        r
    } else {
        a_cmd.clone()
    };
    let mut m = DMatrix::<f64>::zeros(n, n);
    for k in 0..n {
        m[(ix, k)] = t * t / 2.0 * a_now[(0, k)];
        m[(iv, k)] = t * a_now[(0, k)];
        m[(ia, k)] = a_now[(0, k)];
    }
    m[(ix, ix)] += 1.0;
    m[(ix, iv)] += t;
    m[(iv, iv)] += 1.0;
    for r in 0..nh {
        for k in 0..nh {
            m[(ih + r, ih + k)] += ah[(r, k)];
        }
        for k in 0..n {
            m[(ih + r, k)] += bh[(r, 0)] * f[(0, k)];
        }
    }
    if sampling.delay {
        for k in 0..n {
            m[(3 + nh, k)] = a_cmd[(0, k)];
        }
    }
    let eig = m.complex_eigenvalues();
    let stable = eig.iter().all(|z| z.norm() < 1.0);
    let poles = eig.iter().filter(|z| z.norm() > 0.0).map(|z| z.ln() / t);
    LoopStability {
        stable,
        least_damping: least_damping(poles),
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
    fn sampled_loop_of_the_paper_design_loses_stability_when_the_rate_drops() {
        let h = Tf::from_real(
            2.79141,
            &[-40.0, -40.0, -10.0, -1.38506],
            &[-1527.2, -475.35, -2.28354, 0.01212],
        );
        let env = Environment::stiffness(1e5);
        let at = |period: f64| {
            sampled_stability(
                &env,
                &g(),
                &h,
                &Sampling {
                    period,
                    method: Method::Tustin { prewarp: None },
                    delay: false,
                },
            )
        };
        assert!(at(1e-3).stable && at(8e-3).stable);
        assert!(!at(1e-2).stable, "{:?}", at(1e-2));
        assert!(continuous_stability(&env, &g(), &h).stable);
        // independent check: the time-domain sampled loop of crate::predict converges at
        // 8 ms and grows at 10 ms
        let response = |period: f64| {
            let lp = crate::predict::LinearLoop {
                env,
                kp: 1600.0,
                kv: 80.0,
                compensator: h.clone(),
                method: Method::Tustin { prewarp: None },
                dt: period / 10.0,
                period_steps: 10,
                delay: false,
            };
            let start = crate::predict::ContactStart {
                x: 0.0,
                v: 0.0,
                x_d: 0.0,
                x0: 0.0,
            };
            lp.force_response(start, |_| 10.0, 20_000)
        };
        let tail_swing = |f: &[f64]| {
            let tail = &f[f.len() - 2000..];
            tail.iter().fold(f64::MIN, |a, b| a.max(*b))
                - tail.iter().fold(f64::MAX, |a, b| a.min(*b))
        };
        assert!(
            tail_swing(&response(8e-3)) < 0.1,
            "{}",
            tail_swing(&response(8e-3))
        );
        assert!(
            tail_swing(&response(1e-2)) > 100.0,
            "{}",
            tail_swing(&response(1e-2))
        );
    }

    #[test]
    fn sos_state_space_reproduces_the_filter() {
        let h = Tf::from_real(3.0, &[-2.0, -30.0], &[-1.0, -50.0, -400.0]);
        let sos = DiscreteTf::from_continuous(&h, 1e-3, Method::Matched).to_sos();
        let (a, b, c, d) = sos_state_space(&sos);
        let mut f = sos.filter();
        let mut x = DMatrix::<f64>::zeros(a.nrows(), 1);
        for k in 0..50 {
            let u = if k % 7 == 0 { 1.0 } else { -0.3 };
            let y = (&c * &x)[(0, 0)] + d * u;
            x = &a * &x + &b * u;
            assert!((y - f.step(u)).abs() < 1e-12);
        }
    }
}
