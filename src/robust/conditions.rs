//! The robustness conditions of eq 13-19 (docs/math.md section 4), each a supremum over
//! frequency with the frequency where it peaks.

use super::sensitivity::Sensitivities;
use crate::lti::{norm, Peak, Tf};
use serde::Serialize;

/// Values of the conditions for one loop and one pair of weights.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Conditions {
    /// Nominal performance, force (eq 14): `||W_1 S_ff||_inf < 1`.
    pub w1_s_ff: Peak,
    /// Nominal performance, position (eq 13): `||W_1 S_xx||_inf < 1`.
    pub w1_s_xx: Peak,
    /// Robust stability (eq 15, 16b): `||W_2 T_ff||_inf < 1`.
    pub w2_t_ff: Peak,
    /// Robust performance, position (eq 16a):
    /// `|| |W_1 S_xx| (1 + |W_2|) / (1 - |W_2 S_xx|) ||_inf < 1` (infinite where
    /// `|W_2 S_xx| >= 1`).
    pub rp_position: Peak,
    /// Robust performance, force (eq 17): `Psi = || |W_1 S_ff| + |W_2 T_ff| ||_inf < 1`.
    pub psi: Peak,
    /// The modified criterion (eq 19): `Gamma = || |W_1 S_ff|^2 + |W_2 T_ff|^2 ||_inf < 1/2`.
    pub gamma: Peak,
    /// The necessary condition for robust performance: `max_w min(|W_1|, |W_2|) < 1`.
    pub min_weight: Peak,
}

/// One row of the conditions table.
#[derive(Clone, Debug, Serialize)]
pub struct ConditionRow {
    /// Short key, as in the JSON output.
    pub key: &'static str,
    /// What the condition is, with its equation number.
    pub name: &'static str,
    /// The value and its peak frequency.
    pub peak: Peak,
    /// The bound the value must stay below.
    pub bound: f64,
    /// Whether `value < bound`.
    pub pass: bool,
    /// Whether it is a condition of force control (eq 14, 15, 17, 19 and the necessary
    /// condition) rather than of position control (eq 13, 16a).
    pub force: bool,
}

impl Conditions {
    /// Computes every condition for the loop and the weights.
    pub fn new(loop_: &Sensitivities, w1: &Tf, w2: &Tf) -> Self {
        let mut corners = loop_.corners();
        corners.extend(w1.corner_frequencies());
        corners.extend(w2.corner_frequencies());
        let a = |w: f64| w1.mag(w) * loop_.s_ff(w).norm();
        let b = |w: f64| w2.mag(w) * loop_.t_ff(w).norm();
        let sup = |f: &dyn Fn(f64) -> f64| norm::sup(f, &corners);
        Self {
            w1_s_ff: sup(&a),
            w1_s_xx: sup(&|w| w1.mag(w) * loop_.s_xx(w).norm()),
            w2_t_ff: sup(&b),
            rp_position: sup(&|w| {
                let sxx = loop_.s_xx(w).norm();
                let d = 1.0 - w2.mag(w) * sxx;
                if d <= 0.0 {
                    f64::INFINITY
                } else {
                    w1.mag(w) * sxx * (1.0 + w2.mag(w)) / d
                }
            }),
            psi: sup(&|w| a(w) + b(w)),
            gamma: sup(&|w| a(w).powi(2) + b(w).powi(2)),
            min_weight: sup(&|w| w1.mag(w).min(w2.mag(w))),
        }
    }

    /// The table of conditions with their bounds, in the paper's order.
    pub fn rows(&self) -> Vec<ConditionRow> {
        let row = |key, name, peak: Peak, bound: f64| ConditionRow {
            key,
            name,
            peak,
            bound,
            pass: peak.value < bound,
            force: !matches!(key, "w1_s_xx" | "rp_position"),
        };
        vec![
            row(
                "w1_s_xx",
                "nominal performance, position (eq 13) ||W1 Sxx||",
                self.w1_s_xx,
                1.0,
            ),
            row(
                "w1_s_ff",
                "nominal performance, force (eq 14) ||W1 Sff||",
                self.w1_s_ff,
                1.0,
            ),
            row(
                "w2_t_ff",
                "robust stability (eq 15) ||W2 Tff||",
                self.w2_t_ff,
                1.0,
            ),
            row(
                "rp_position",
                "robust performance, position (eq 16a)",
                self.rp_position,
                1.0,
            ),
            row(
                "psi",
                "robust performance, force (eq 17) Psi",
                self.psi,
                1.0,
            ),
            row("gamma", "modified criterion (eq 19) Gamma", self.gamma, 0.5),
            row(
                "min_weight",
                "necessary: max min(|W1|,|W2|)",
                self.min_weight,
                1.0,
            ),
        ]
    }
}
