//! The loop the compensator sees (eq 2, 5-6): the environment `E(s)`, the target
//! dynamics `G(s)` and the plant `P = E / G` (docs/math.md section 3; eq 21a's `H/C` is an OCR
//! error).

use crate::lti::{Poly, Tf};
use serde::Serialize;

/// A loop that is not physical or not stable by construction, with why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct InvalidLoop(pub String);

/// Stiffnesses the analysis handles, N/m: beyond them the loop's polynomials span more
/// decades than the root finder and the H-infinity norms resolve in f64 (a stiffness of
/// 1e-300 once never returned, 1e300 gave NaN poles).
pub const STIFFNESS_RANGE: (f64, f64) = (1e-3, 1e12);
/// Dampings the analysis handles (besides 0), N s/m.
pub const DAMPING_RANGE: (f64, f64) = (1e-9, 1e9);
/// Masses the analysis handles (besides 0), kg.
pub const MASS_RANGE: (f64, f64) = (1e-9, 1e6);

/// The contact environment `E(s) = M_E s^2 + C_E s + K_E` (eq 6), in SI units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Environment {
    /// `M_E`, kg.
    pub mass: f64,
    /// `C_E`, N s/m.
    pub damping: f64,
    /// `K_E`, N/m.
    pub stiffness: f64,
}

impl Environment {
    /// A pure stiffness, the paper's example (eq 31c).
    pub fn stiffness(k: f64) -> Self {
        Self {
            mass: 0.0,
            damping: 0.0,
            stiffness: k,
        }
    }

    /// Checks that the coefficients describe a passive body in contact (finite,
    /// non-negative, with a positive stiffness) within the ranges the analysis handles
    /// ([`STIFFNESS_RANGE`], [`DAMPING_RANGE`], [`MASS_RANGE`]; damping and mass may be 0).
    pub fn validate(&self) -> Result<(), InvalidLoop> {
        for (name, v) in [
            ("mass", self.mass),
            ("damping", self.damping),
            ("stiffness", self.stiffness),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err(InvalidLoop(format!(
                    "environment {name} must be a finite number >= 0, found {v}"
                )));
            }
        }
        if self.stiffness <= 0.0 {
            return Err(InvalidLoop(format!(
                "environment stiffness must be positive, found {}",
                self.stiffness
            )));
        }
        for (name, v, (low, high)) in [
            ("stiffness", self.stiffness, STIFFNESS_RANGE),
            ("damping", self.damping, DAMPING_RANGE),
            ("mass", self.mass, MASS_RANGE),
        ] {
            if v != 0.0 && !(low..=high).contains(&v) {
                return Err(InvalidLoop(format!(
                    "environment {name} {v:e} is outside the range the analysis handles, {low:e} to {high:e}"
                )));
            }
        }
        Ok(())
    }

    /// Reads `E(s)` from a polynomial transfer function of degree at most two.
    pub fn from_tf(e: &Tf) -> Result<Self, InvalidLoop> {
        if !e.poles.is_empty() {
            return Err(InvalidLoop(
                "the environment must be a polynomial M s^2 + C s + K".into(),
            ));
        }
        let c = e.num_poly();
        if c.degree() > 2 {
            return Err(InvalidLoop(format!(
                "the environment must have degree at most 2 (M s^2 + C s + K), found degree {}",
                c.degree()
            )));
        }
        let k = |i: usize| c.coeffs().get(i).copied().unwrap_or(0.0);
        let env = Self {
            mass: k(2),
            damping: k(1),
            stiffness: k(0),
        };
        env.validate()?;
        Ok(env)
    }

    /// `E(s)` as a transfer function.
    pub fn tf(&self) -> Tf {
        Tf::environment(self.mass, self.damping, self.stiffness)
    }

    /// `E(s)` as a polynomial.
    pub fn poly(&self) -> Poly {
        Poly::new(vec![self.stiffness, self.damping, self.mass])
    }
}

/// The free-motion target dynamics `G(s) = s^2 + K_v s + K_p` (eq 2, unit target inertia).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TargetDynamics {
    /// `K_p`, 1/s^2.
    pub kp: f64,
    /// `K_v`, 1/s.
    pub kv: f64,
}

impl TargetDynamics {
    /// Checks that `G` is Hurwitz (both gains positive and finite).
    pub fn validate(&self) -> Result<(), InvalidLoop> {
        if !(self.kp.is_finite() && self.kv.is_finite() && self.kp > 0.0 && self.kv > 0.0) {
            return Err(InvalidLoop(format!(
                "G(s) = s^2 + {} s + {} is not Hurwitz: kp and kv must be positive",
                self.kv, self.kp
            )));
        }
        Ok(())
    }

    /// `G(s)` as a transfer function.
    pub fn tf(&self) -> Tf {
        Tf::from_polys(&self.poly(), &Poly::constant(1.0))
    }

    /// `G(s)` as a polynomial.
    pub fn poly(&self) -> Poly {
        Poly::new(vec![self.kp, self.kv, 1.0])
    }
}

/// The plant `P = E / G` seen by the force compensator.
pub fn plant(env: &Environment, g: &TargetDynamics) -> Tf {
    env.tf().div(&g.tf())
}
