//! Synthesis of the force compensator by the modified problem (section 5, eq 20-30;
//! docs/math.md section 5, steps 1-8). With `R_1 = W_1`, `R_2 = W_1 P`, `S_1 = 0`,
//! `S_2 = -W_2 P`:
//!
//! 1. `U_2`: spectral factor of `P~P (W_1~W_1 + W_2~W_2)` (eq 25a);
//! 2. `U_1 = R_2~ R_1 / U_2~` (eq 25b), `U_3 = W_1~W_1 W_2~W_2 / (W_1~W_1 + W_2~W_2)` (eq 24);
//! 3. `U_4`: spectral factor of `1/2 - U_3`, which must be positive on the axis;
//! 4. `V`: the all-pass over the right-half-plane poles `p_i` of `U_1`;
//! 5. `T_1 = V U_1 / U_4`, `T_2 = V U_2 / U_4` (eq 28);
//! 6. `X`: the least-norm stable interpolant of `T_1(p_i)` at the `p_i`, norm `lambda_opt`;
//! 7. `Q = (T_1 - X)/T_2` (eq 29), rolled off to `Q_1 = Q/(tau s + 1)^k` (eq 33-34);
//! 8. `H = Q_1/(1 - P Q_1)` (eq 30).
//!
//! The paper's own route (its eq 32) first cancels the pole of `U_1` near `s = 1.01`
//! against the zero of `W_1(-s)` at `s = 1`, leaving one interpolation point; that is
//! [`Route::Paper`]. The default [`Route::Exact`] solves the stated problem.

use super::analysis::Analysis;
use super::pick::{self, PickError};
use super::plant::{plant, Environment, TargetDynamics};
use crate::lti::tf::rel_dist;
use crate::lti::{all_pass, norm, Peak, Spectrum, Tf};
use num_complex::Complex64;
use serde::Serialize;

/// Which solution of the modified problem to compute.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Route {
    /// The exact optimum: every right-half-plane pole of `U_1` is an interpolation point.
    Exact,
    /// The paper's simplification: pole-zero pairs of `U_1` closer than `cancel_tol`
    /// (relative) are cancelled first, leaving fewer points.
    Paper {
        /// Relative distance under which a pole and a zero of `U_1` are cancelled.
        cancel_tol: f64,
    },
}

/// The design problem: weights, nominal environment, target dynamics, roll-off.
#[derive(Clone, Debug)]
pub struct Problem {
    /// Performance weight `W_1` (stable, minimum phase, proper).
    pub w1: Tf,
    /// Uncertainty weight `W_2` (stable, minimum phase, proper).
    pub w2: Tf,
    /// Nominal environment `E`.
    pub env: Environment,
    /// Target dynamics `G`.
    pub g: TargetDynamics,
    /// Roll-off time constant `tau` in seconds (eq 33).
    pub tau: f64,
}

/// Why a design cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum SynthesisError {
    /// A weight is not stable, minimum phase and proper.
    #[error("{name} = {tf} must be stable, minimum phase and proper")]
    BadWeight {
        /// `W1` or `W2`.
        name: &'static str,
        /// The weight.
        tf: Tf,
    },
    /// A parameter is out of range.
    #[error("{0}")]
    BadParameter(String),
    /// `1/2 - U_3` is not positive on the imaginary axis (step 3).
    #[error("not solvable: 1/2 - U3 is not positive on the imaginary axis (U3 = {:.6} at omega = {:.6} rad/s); reduce W1 or W2 where both are large", .peak.value, .peak.omega)]
    U3TooLarge {
        /// The peak of `U_3`.
        peak: Peak,
    },
    /// `lambda_opt >= 1` (step 6).
    #[error("not solvable: lambda_opt = {lambda:.6} >= 1 (the modified problem has no solution for these weights)")]
    LambdaTooLarge {
        /// The optimal norm.
        lambda: f64,
    },
    /// A numerical step failed.
    #[error("synthesis failed: {0}")]
    Numerical(String),
}

impl From<PickError> for SynthesisError {
    fn from(e: PickError) -> Self {
        Self::Numerical(e.to_string())
    }
}

/// The result of a synthesis.
#[derive(Clone, Debug, Serialize)]
pub struct Design {
    /// The route taken.
    pub route: Route,
    /// Interpolation points `p_i` (right-half-plane poles of `U_1`).
    #[serde(serialize_with = "crate::robust::serialize_roots")]
    pub interpolation_points: Vec<Complex64>,
    /// `lambda_opt` of the route taken.
    pub lambda_opt: f64,
    /// `lambda` of the exact route (always computed, for comparison).
    pub lambda_exact: f64,
    /// `lambda` of the paper's route, if it differs from the exact one (pairs cancelled).
    pub lambda_paper: Option<f64>,
    /// The formal (generally improper) solution `Q` (eq 29, 32).
    pub q: Tf,
    /// The roll-off order `k` (eq 33).
    pub k: usize,
    /// The roll-off time constant `tau`.
    pub tau: f64,
    /// The proper `Q_1 = Q/(tau s + 1)^k` (eq 34).
    pub q1: Tf,
    /// The compensator `H = Q_1/(1 - P Q_1)` (eq 30, 35).
    pub h: Tf,
    /// The conditions and poles of the loop with the `H` actually returned.
    pub analysis: Analysis,
}

fn check_weight(name: &'static str, w: &Tf) -> Result<(), SynthesisError> {
    if w.is_zero() || !w.is_stable() || !w.is_minimum_phase() || !w.is_proper() {
        return Err(SynthesisError::BadWeight {
            name,
            tf: w.clone(),
        });
    }
    Ok(())
}

/// The formal solution of one route: interpolation points, `lambda`, `Q`.
struct Formal {
    points: Vec<Complex64>,
    lambda: f64,
    q: Tf,
}

/// The factors of steps 1-3.
struct Factors {
    u1: Tf,
    u2: Tf,
    u4: Tf,
}

/// Steps 1-3: `U_2`, `U_1` and `U_3` of the nominal plant, and `U_4`, the spectral
/// factor of `1/2 - U_3`.
fn factors(problem: &Problem) -> Result<Factors, SynthesisError> {
    let (w1, w2) = (&problem.w1, &problem.w2);
    let p = plant(&problem.env, &problem.g);
    if p.zeros.iter().any(|z| z.re == 0.0) {
        return Err(SynthesisError::BadParameter(
            "the nominal environment has zeros on the imaginary axis (an undamped mass on a \
             spring): give it some damping"
                .into(),
        ));
    }
    // Step 1: U_2 = P_mp (W_1~W_1 + W_2~W_2)_- ; P is stable, reflect any RHP zero.
    let p_mp = Tf::new(
        p.gain.abs(),
        p.zeros
            .iter()
            .map(|z| if z.re > 0.0 { -z.conj() } else { *z })
            .collect(),
        p.poles.clone(),
    );
    let weights = Spectrum::abs_sq(w1).add(&Spectrum::abs_sq(w2));
    let weights_factor = weights
        .spectral_factor()
        .map_err(|e| SynthesisError::Numerical(format!("W1~W1 + W2~W2: {e}")))?;
    let u2 = p_mp.mul(&weights_factor);
    // Step 2: U_1 = R_2~ R_1 / U_2~, U_3.
    let u1 = w1.mul(&p).para().mul(w1).div(&u2.para());
    let u3 = Spectrum::abs_sq(w1)
        .mul(&Spectrum::abs_sq(w2))
        .div(&weights);
    // Step 3: U_4, spectral factor of 1/2 - U_3.
    let half_minus_u3 = Spectrum::constant(0.5).sub(&u3);
    let corners = half_minus_u3.corner_frequencies();
    let least = norm::inf(|w| half_minus_u3.eval(w), &corners);
    if least.value <= 0.0 {
        let peak = norm::sup(|w| u3.eval(w), &corners);
        return Err(SynthesisError::U3TooLarge { peak });
    }
    let u4 = half_minus_u3
        .spectral_factor()
        .map_err(|e| SynthesisError::Numerical(format!("1/2 - U3: {e}")))?;
    Ok(Factors { u1, u2, u4 })
}

/// Steps 1-7 up to the formal `Q`.
fn formal_solution(problem: &Problem, route: Route) -> Result<Formal, SynthesisError> {
    let Factors { u1, u2, u4 } = factors(problem)?;
    // Step 4: V over the RHP poles of U_1 (after the paper's cancellation, if asked).
    let u1 = match route {
        Route::Exact => u1,
        Route::Paper { cancel_tol } => u1.cancel(cancel_tol),
    };
    let points: Vec<Complex64> = u1.poles.iter().copied().filter(|p| p.re > 0.0).collect();
    let v = all_pass(&points);
    // Step 5
    let t1 = v.mul(&u1).div(&u4);
    let t2 = v.mul(&u2).div(&u4);
    if !t1.is_stable() {
        return Err(SynthesisError::Numerical(format!(
            "T1 = {t1} is not stable"
        )));
    }
    if points.is_empty() {
        // T_2 has no RHP zero: X = 0 and Q = T_1/T_2 reaches lambda = 0.
        return Ok(Formal {
            points,
            lambda: 0.0,
            q: t1.div(&t2),
        });
    }
    // Step 6
    let values: Vec<Complex64> = points.iter().map(|&a| t1.eval(a)).collect();
    let solution = pick::solve(&points, &values)?;
    // Step 7: Q = (T_1 - X)/T_2; T_1 - X vanishes at every p_i, where T_2 has its zeros.
    let mut residual = t1.sub(&solution.interpolant);
    let mut t2_reduced = t2.clone();
    for a in &points {
        remove_nearest(&mut residual.zeros, *a, 1e-5, "T1 - X")?;
        remove_nearest(&mut t2_reduced.zeros, *a, 1e-12, "T2")?;
    }
    let q = residual.div(&t2_reduced);
    // The paper's route simplifies its Q the same way it simplified U_1 (eq 32 has two
    // poles): the zero that the cancelled pair leaves behind goes with its pole.
    let q = match route {
        Route::Exact => q,
        Route::Paper { cancel_tol } => q.cancel(cancel_tol),
    };
    Ok(Formal {
        points,
        lambda: solution.lambda,
        q,
    })
}

fn remove_nearest(
    list: &mut Vec<Complex64>,
    target: Complex64,
    tol: f64,
    what: &str,
) -> Result<(), SynthesisError> {
    let found = list
        .iter()
        .enumerate()
        .map(|(i, z)| (i, rel_dist(*z, target)))
        .min_by(|a, b| a.1.total_cmp(&b.1));
    match found {
        Some((i, d)) if d <= tol => {
            list.swap_remove(i);
            Ok(())
        }
        _ => Err(SynthesisError::Numerical(format!(
            "{what} has no zero at the interpolation point {target}"
        ))),
    }
}

/// Runs the synthesis along `route`, with the roll-off of eq 33 and the analysis of the
/// resulting `H`.
pub fn synthesize(problem: &Problem, route: Route) -> Result<Design, SynthesisError> {
    check_weight("W1", &problem.w1)?;
    check_weight("W2", &problem.w2)?;
    problem
        .env
        .validate()
        .map_err(|e| SynthesisError::BadParameter(e.0))?;
    problem
        .g
        .validate()
        .map_err(|e| SynthesisError::BadParameter(e.0))?;
    if !(problem.tau.is_finite() && problem.tau > 0.0) {
        return Err(SynthesisError::BadParameter(format!(
            "tau must be a positive number of seconds, found {}",
            problem.tau
        )));
    }
    let exact = formal_solution(problem, Route::Exact)?;
    let chosen = match route {
        Route::Exact => None,
        Route::Paper { .. } => Some(formal_solution(problem, route)?),
    };
    let lambda_exact = exact.lambda;
    let lambda_paper = match &chosen {
        Some(f) if f.points.len() != exact.points.len() => Some(f.lambda),
        _ => None,
    };
    let formal = chosen.unwrap_or(exact);
    if formal.lambda >= 1.0 {
        return Err(SynthesisError::LambdaTooLarge {
            lambda: formal.lambda,
        });
    }
    // Step 7, roll-off (eq 33-34)
    let q = formal.q;
    let k = (-q.relative_degree()).max(0) as usize;
    let lag = Tf::from_real(1.0 / problem.tau, &[], &[-1.0 / problem.tau]);
    let q1 = q.mul(&lag.powi(k as i32));
    // Step 8 (eq 30)
    let p = plant(&problem.env, &problem.g);
    let h = q1.div(&Tf::constant(1.0).sub(&p.mul(&q1)));
    let analysis = Analysis::new(&h, &problem.w1, &problem.w2, &problem.env, &problem.g);
    Ok(Design {
        route,
        interpolation_points: formal.points,
        lambda_opt: formal.lambda,
        lambda_exact,
        lambda_paper,
        q,
        k,
        tau: problem.tau,
        q1,
        h,
        analysis,
    })
}
