//! Why a case failed, as values code can match on, and as the `reasons` column reads.

use crate::control::ControllerFault;
use crate::run::plan::{short, Metric};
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
            Self::JointSpeed(v) => write!(f, "runaway speed {v:.3e} rad/s"),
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
        /// The joint it concerns, by its URDF name, where it concerns one.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        joint: Option<String>,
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
        /// The joint its command value concerns, by its URDF name, where it concerns one.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        joint: Option<String>,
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
            } if value.is_nan() && Metric::MOTION.contains(metric) => {
                let unit = metric.unit();
                write!(
                    f,
                    "{} not measured (the run ended before the motion did), limit {} {unit}",
                    metric.name(),
                    round4(*limit)
                )
            }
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
            Self::Diverged { t, what, joint } => {
                write!(f, "diverged at t = {} s: {what}", short(*t))?;
                joint.iter().try_for_each(|j| write!(f, " of joint '{j}'"))
            }
            Self::TimedOut { t, limit } => write!(
                f,
                "timed out at t = {} s: {limit:.1} s of wall-clock time (--case-timeout)",
                short(*t)
            ),
            Self::Controller { t, fault, joint } => {
                write!(f, "controller failed at t = {} s: {fault}", short(*t))?;
                joint.iter().try_for_each(|j| write!(f, " (joint '{j}')"))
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
                    joint: None,
                },
                "diverged at t = 0.5125 s: non-finite state",
            ),
            (
                CaseFailure::Diverged {
                    t: 0.5,
                    what: Divergence::JointSpeed(123.0),
                    joint: Some("elbow_joint".into()),
                },
                "diverged at t = 0.5000 s: runaway speed 1.230e2 rad/s of joint 'elbow_joint'",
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
