//! Analysis of a given compensator `H` in the nominal loop: the conditions of eq 13-19,
//! the closed-loop poles and internal stability, and the warnings a designer needs.

use super::conditions::Conditions;
use super::plant::{Environment, TargetDynamics};
use super::sensitivity::Sensitivities;
use crate::lti::{Poly, Tf};
use num_complex::Complex64;
use serde::Serialize;

/// Everything known about `H` in the loop with the nominal environment.
#[derive(Clone, Debug, Serialize)]
pub struct Analysis {
    /// The compensator analysed.
    pub h: Tf,
    /// Its stabilisation parameter `Q = H/(1 + P H)` (eq 10).
    pub q: Tf,
    /// The conditions of eq 13-19.
    pub conditions: Conditions,
    /// `S_ff(0)`: the static force error per unit force step (0 with integral action).
    pub s_ff_dc: f64,
    /// Roots of the characteristic polynomial `G den_H + E num_H` (no cancellation, so
    /// modes hidden by pole-zero cancellations are included).
    #[serde(serialize_with = "crate::robust::serialize_roots")]
    pub closed_loop_poles: Vec<Complex64>,
    /// Whether every closed-loop pole is in the open left half-plane.
    pub stable: bool,
    /// Plain-language warnings.
    pub warnings: Vec<String>,
}

/// The characteristic polynomial `G(s) den_H(s) + E(s) num_H(s)` of the contact loop.
pub fn characteristic_polynomial(env: &Poly, g: &Poly, h: &Tf) -> Poly {
    g.mul(&h.den_poly()).add(&env.mul(&h.num_poly()))
}

impl Analysis {
    /// Analyses `h` against weights `w1`, `w2` in the loop with `env` and `g`.
    pub fn new(h: &Tf, w1: &Tf, w2: &Tf, env: &Environment, g: &TargetDynamics) -> Self {
        let loop_ = Sensitivities::new(&env.tf(), &g.tf(), h);
        let conditions = Conditions::new(&loop_, w1, w2);
        let closed_loop_poles = characteristic_polynomial(&env.poly(), &g.poly(), h).roots();
        let stable = closed_loop_poles.iter().all(|p| p.re < 0.0);
        let mut warnings = Vec::new();
        if !stable {
            warnings.push(
                "the nominal closed loop is unstable: the norms below are not H-infinity norms"
                    .to_string(),
            );
        }
        let unstable_h: Vec<String> = h
            .poles
            .iter()
            .filter(|p| p.re >= 0.0)
            .map(|p| crate::lti::tf::complex6(*p))
            .collect();
        if !unstable_h.is_empty() {
            warnings.push(format!(
                "H has a right-half-plane pole at {}: free motion (E = 0) is unstable",
                unstable_h.join(", ")
            ));
        }
        if !h.is_proper() {
            warnings.push("H is improper: it cannot be realised".to_string());
        }
        // eq 13 and 16a concern position control; they are reported, not warned about
        for row in conditions.rows().into_iter().filter(|r| r.force) {
            if !row.pass {
                warnings.push(format!(
                    "{} = {} is not below {}",
                    row.name,
                    crate::lti::tf::sig6(row.peak.value),
                    row.bound
                ));
            }
        }
        Self {
            h: h.clone(),
            q: loop_.q_tf(),
            conditions,
            s_ff_dc: loop_.s_ff(0.0).re,
            closed_loop_poles,
            stable,
            warnings,
        }
    }
}
