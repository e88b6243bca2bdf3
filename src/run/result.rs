//! What a case leaves behind: its parameters, metrics, the theory's verdicts on its
//! environment, and why it failed, as values code can match on.

use super::metrics::{short, verdict, Metric, Metrics};
use super::params::CaseParams;
use super::plan::Plan;
use crate::control::ControllerFault;
use crate::robust::envelope::{continuous_stability, set_ratio, LoopStability};
use crate::robust::sampled::sampled_stability;
use serde::{Deserialize, Serialize};
use std::fmt;

/// What left its physical bounds in a diverged case.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Divergence {
    /// A joint coordinate, a joint velocity or the contact force is NaN or infinite.
    NonFinite,
    /// A joint ran faster than any arm does, rad/s (or m/s).
    JointSpeed(f64),
    /// The tool ran faster than any arm does, m/s.
    ToolSpeed(f64),
    /// The contact force ran away, N.
    Force(f64),
    /// The environment deflected further than any contact does, m.
    Deflection(f64),
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite => write!(f, "non-finite state"),
            Self::JointSpeed(v) => write!(f, "runaway joint speed {v:.3e} rad/s"),
            Self::ToolSpeed(v) => write!(f, "runaway tool speed {v:.3e} m/s"),
            Self::Force(v) => write!(f, "runaway contact force {v:.3e} N"),
            Self::Deflection(v) => write!(f, "environment deflected {v:.3e} m"),
        }
    }
}

/// Why a case failed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum CaseFailure {
    /// A metric exceeded the scenario's limit (or could not be computed).
    Threshold {
        /// Which metric.
        metric: Metric,
        /// Its value (NaN when it does not apply).
        value: f64,
        /// The scenario's limit.
        limit: f64,
    },
    /// The simulation left its physical bounds and was stopped.
    Diverged {
        /// Simulated time, s.
        t: f64,
        /// What went wrong.
        what: Divergence,
    },
    /// The case ran past its wall-clock limit (`--case-timeout`).
    TimedOut {
        /// Simulated time reached, s.
        t: f64,
        /// The limit, s of wall-clock time.
        limit: f64,
    },
    /// The controller failed: its program crashed, hung, or broke the protocol.
    Controller {
        /// Simulated time, s.
        t: f64,
        /// What it did.
        fault: ControllerFault,
    },
    /// The testbench itself panicked inside the case (a bug, reported, not hidden).
    Panicked(String),
    /// The case's parameters give physics that cannot run.
    Invalid(String),
    /// The tool never touched the surface.
    NoContact,
    /// The force error never stayed within the settling band, so its steady state was
    /// never reached (judged when the scenario limits the steady state but not the
    /// settling time).
    NeverSettled,
}

impl fmt::Display for CaseFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Threshold {
                metric: Metric::ContactLosses,
                value,
                limit,
            } => write!(f, "contact_losses {value} > {limit}"),
            Self::Threshold {
                metric,
                value,
                limit,
            } => {
                let unit = metric.unit();
                let limit = round4(*limit);
                write!(
                    f,
                    "{} {} {unit} > {limit} {unit}",
                    metric.name(),
                    short(*value)
                )
            }
            Self::Diverged { t, what } => write!(f, "diverged at t = {} s: {what}", short(*t)),
            Self::TimedOut { t, limit } => write!(
                f,
                "timed out at t = {} s: {limit:.1} s of wall-clock time (--case-timeout)",
                short(*t)
            ),
            Self::Controller { t, fault } => {
                write!(f, "controller failed at t = {} s: {fault}", short(*t))
            }
            Self::Panicked(msg) => write!(f, "testbench error (panic): {msg}"),
            Self::Invalid(msg) => f.write_str(msg),
            Self::NoContact => f.write_str("no contact"),
            Self::NeverSettled => f.write_str("never settled into the settling band"),
        }
    }
}

/// `v` to four significant digits, written as short as it reads (a limit of `0.5` stays
/// `0.5`, a derived `1.940570548` becomes `1.941`).
fn round4(v: f64) -> f64 {
    format!("{v:.3e}").parse().unwrap_or(v)
}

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
        let (ratio, continuous, sampled) = match plan.theory.as_ref() {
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
                let lp = plan.admittance?.at(env, sensor, r, plan.physics.integrator);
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

/// One case's result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    /// Case index.
    pub index: usize,
    /// Sampled parameters.
    pub params: CaseParams,
    /// Metrics (NaN where they do not apply).
    pub metrics: Metrics,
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

/// One sample of a case's trace (written by `--traces`, recorded for the viewer).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceRow {
    /// Time, s.
    pub t: f64,
    /// Depth of the tool along the inward normal from its start, m.
    pub x: f64,
    /// Desired depth, m.
    pub x_d: f64,
    /// True normal force, N.
    pub f_s: f64,
    /// Sensed force as the controller reads it, N.
    pub f_sensed: f64,
    /// Desired force, N.
    pub f_d: f64,
    /// Environment deflection, m.
    pub deflection: f64,
    /// Where tool and contact body touch (world, m), while they do.
    pub contact_point: Option<[f64; 3]>,
    /// The whole contact force the tool applies to the environment, world axes, N: the
    /// normal part `f_s` and the tangential part friction makes.
    pub contact_force: [f64; 3],
}

/// A case's trace, kept for the trace CSV or the recording.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CaseTrace {
    /// One row per physics step.
    pub rows: Vec<TraceRow>,
    /// The joint angles of every row, row after row (`dof` values each).
    pub joints: Vec<f64>,
    /// The names of the controller's extra signals.
    pub signal_names: Vec<String>,
    /// Their values at every row, row after row (one per name each).
    pub signals: Vec<f64>,
}

/// A run of consecutive rows of a case's trace, as it reaches a live observer.
#[derive(Clone, Copy, Debug)]
pub struct TracePiece<'a> {
    /// The index in the whole trace of the piece's first row.
    pub first_row: usize,
    /// The rows.
    pub rows: &'a [TraceRow],
    /// Their joint angles, row after row (`dof` values each).
    pub joints: &'a [f64],
    /// The names of the controller's extra signals.
    pub signal_names: &'a [String],
    /// Their values, row after row (one per name each).
    pub signals: &'a [f64],
}

impl TracePiece<'_> {
    /// The number of joint angles per row.
    pub fn dof(&self) -> usize {
        self.joints.len() / self.rows.len().max(1)
    }
}

thread_local! {
    /// The buffers of the last trace given back on this thread, for the next case: on a
    /// long run, fresh pages for every case's trace cost more than the copying they hold.
    static SPARE: std::cell::RefCell<CaseTrace> = std::cell::RefCell::default();
}

impl CaseTrace {
    /// An empty trace with room for `rows` rows of `dof` joint angles, in the buffers this
    /// thread was last given back ([`CaseTrace::recycle`]) when there are any.
    pub fn with_capacity(rows: usize, dof: usize) -> Self {
        let mut t = SPARE.take();
        t.rows.clear();
        t.joints.clear();
        t.signals.clear();
        t.signal_names.clear();
        t.rows.reserve(rows);
        t.joints.reserve(rows * dof);
        t
    }

    /// Gives the trace's buffers back for the next case on this thread.
    pub fn recycle(self) {
        SPARE.set(self);
    }

    /// The number of joint angles per row.
    pub fn dof(&self) -> usize {
        self.joints.len() / self.rows.len().max(1)
    }

    /// The whole trace as one piece.
    pub fn piece(&self) -> TracePiece<'_> {
        TracePiece {
            first_row: 0,
            rows: &self.rows,
            joints: &self.joints,
            signal_names: &self.signal_names,
            signals: &self.signals,
        }
    }

    /// Every `every`-th row (the first included) and its joint angles.
    pub fn decimated(&self, every: usize) -> Self {
        let every = every.max(1);
        let dof = self.dof();
        Self {
            rows: self.rows.iter().step_by(every).copied().collect(),
            joints: self
                .joints
                .chunks(dof.max(1))
                .step_by(every)
                .flatten()
                .copied()
                .collect(),
            signal_names: self.signal_names.clone(),
            signals: self
                .signals
                .chunks(self.signal_names.len().max(1))
                .step_by(every)
                .flatten()
                .copied()
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failures_read_as_the_reasons_column() {
        let cases = [
            (
                CaseFailure::Threshold {
                    metric: Metric::ForceRms,
                    value: 1.6321,
                    limit: 0.5,
                },
                "force_rms 1.632 N > 0.5 N",
            ),
            (
                CaseFailure::Threshold {
                    metric: Metric::ContactLosses,
                    value: 2.0,
                    limit: 1.0,
                },
                "contact_losses 2 > 1",
            ),
            (
                CaseFailure::Threshold {
                    metric: Metric::Overshoot,
                    value: 0.25,
                    limit: 0.2,
                },
                "overshoot 0.2500  > 0.2 ",
            ),
            (
                CaseFailure::Diverged {
                    t: 0.5125,
                    what: Divergence::NonFinite,
                },
                "diverged at t = 0.5125 s: non-finite state",
            ),
            (CaseFailure::NoContact, "no contact"),
            (
                CaseFailure::Threshold {
                    metric: Metric::ForceRms,
                    value: 3.736,
                    limit: 1.940570548469722,
                },
                "force_rms 3.736 N > 1.941 N",
            ),
            (
                CaseFailure::Panicked("boom".into()),
                "testbench error (panic): boom",
            ),
        ];
        for (failure, text) in cases {
            assert_eq!(failure.to_string(), text);
        }
    }
}
