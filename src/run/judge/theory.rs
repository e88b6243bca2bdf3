//! What the linear theory says of a case's environment: whether it lies in the design's
//! `W2` set, whether the continuous and sampled-data loops are stable, and the linear
//! prediction's verdict.

use super::verdict::verdict;
use crate::robust::envelope::{continuous_stability, set_ratio, LoopStability};
use crate::robust::sampled::sampled_stability;
use crate::run::plan::{CaseParams, Metrics, Plan};
use serde::{Deserialize, Serialize};

/// What the theory says of a case's environment.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseTheory {
    /// Whether the environment is in the design's `W2` uncertainty set (eq 12); `None`
    /// when the compensator was not synthesised (no `W2`).
    pub inside_set: Option<bool>,
    /// `max_w |E_k/E - 1| / |W2|`.
    pub set_ratio: Option<f64>,
    /// The continuous loop `1 + P_k H`.
    pub continuous: LoopStability,
    /// The sampled-data loop at the controller's rate and delay.
    pub sampled: LoopStability,
    /// The linear prediction's metrics from the simulated contact state.
    pub predicted: Option<Metrics>,
    /// Whether the prediction meets the thresholds (and the sampled loop is stable).
    pub predicted_pass: Option<bool>,
}

impl CaseTheory {
    /// The theory's verdicts on the environment of `params` under `plan`'s design, with
    /// the linear prediction's metrics when the case made contact; `None` when the plan's
    /// controller is one the theory cannot model.
    pub fn of(plan: &Plan, params: &CaseParams, predicted: Option<Metrics>) -> Option<Self> {
        let env = params.environment();
        let (ratio, continuous, sampled) = match plan.theory() {
            Some(t) => (
                t.w2.as_ref()
                    .map(|w2| set_ratio(&env, &t.nominal, w2).value),
                continuous_stability(&env, &t.g, &t.h),
                sampled_stability(&env, &t.g, &t.h, &plan.sampling(params)?),
            ),
            // the admittance controller's loop: no W2 set, its own stability
            None => {
                let r = &plan.rates;
                let sensor = params.sensor_model(r.dt, 0.0);
                let lp = plan
                    .admittance()?
                    .at(env, sensor, r, plan.physics.integrator);
                (None, lp.continuous_stability(), lp.sampled_stability())
            }
        };
        Some(Self {
            inside_set: ratio.map(|r| r <= 1.0),
            set_ratio: ratio,
            continuous,
            sampled,
            predicted_pass: predicted
                .map(|m| sampled.stable && verdict(&m, &plan.limits).is_empty()),
            predicted,
        })
    }
}
