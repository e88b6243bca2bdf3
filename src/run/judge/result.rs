//! What a case leaves behind: its parameters, metrics, the theory's verdicts on its
//! environment, and why it failed.

use super::failure::CaseFailure;
use super::theory::CaseTheory;
use crate::run::plan::{CaseParams, Metrics};
use serde::{Deserialize, Serialize};

/// One case's result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    /// Case index.
    pub index: usize,
    /// Sampled parameters.
    pub params: CaseParams,
    /// Metrics (NaN where they do not apply).
    pub metrics: Metrics,
    /// How far it is from failing ([`margin`](super::margin)): non-negative exactly when it
    /// passed.
    pub margin: f64,
    /// Why it failed, in the order the checks ran; empty when it passed.
    pub failures: Vec<CaseFailure>,
    /// The theory's verdicts for the case's environment; `None` for a controller the
    /// linear theory cannot model.
    pub theory: Option<CaseTheory>,
}

impl CaseResult {
    /// Whether the case met every threshold.
    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }

    /// Whether the simulation diverged.
    pub fn diverged(&self) -> bool {
        self.failures
            .iter()
            .any(|f| matches!(f, CaseFailure::Diverged { .. }))
    }

    /// The failures as one line, `; ` between them (the `reasons` column).
    pub fn reasons(&self) -> String {
        self.failures
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join("; ")
    }
}
