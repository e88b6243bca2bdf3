//! What the robot does: the simulated time and step, the force profile, the guarded
//! approach, and the path along the surface once in contact.

use super::{Integrator, InvalidValue, NonNegative, Positive, Vec3};
use serde::{Deserialize, Serialize};

/// What the robot does.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSpec {
    /// Simulated time, s.
    pub duration: Positive,
    /// Physics time step, s. Default: the control period (`controller.control_rate`).
    #[serde(default)]
    pub dt: Option<Positive>,
    /// How the contact body's spring-damper is integrated (docs/plant.md).
    #[serde(default)]
    pub integrator: Integrator,
    /// Desired force after first contact.
    pub force: ForceProfile,
    /// The guarded approach from free space.
    #[serde(default)]
    pub approach: ApproachSpec,
    /// Sensed force above which contact is detected, N.
    #[serde(default = "default_threshold")]
    pub contact_threshold: NonNegative,
    /// Start of the evaluation window, s after first contact.
    #[serde(default)]
    pub evaluate_from: NonNegative,
    /// Settling band, as a fraction of the last desired-force change.
    #[serde(default = "default_band")]
    pub settle_band: Positive,
    /// A path the tool follows along the surface once in contact, while the force
    /// profile runs (none: the tool holds its position).
    #[serde(default)]
    pub motion: Option<MotionSpec>,
}

#[cfg(test)]
impl TaskSpec {
    /// A 10 s task at a 10 ms step with `force` and its evaluation window from
    /// `evaluate_from` after contact, for the metrics' and the verdict's unit tests.
    pub(crate) fn for_tests(force: ForceProfile, evaluate_from: f64) -> Self {
        Self {
            duration: Positive(10.0),
            dt: Some(Positive(0.01)),
            integrator: Default::default(),
            force,
            approach: Default::default(),
            contact_threshold: NonNegative(0.1),
            evaluate_from: NonNegative(evaluate_from),
            settle_band: Positive(0.02),
            motion: None,
        }
    }
}

fn default_threshold() -> NonNegative {
    NonNegative(0.1)
}
fn default_band() -> Positive {
    Positive(0.02)
}

/// The desired force `f_d`, as a function of the time since first contact.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum ForceProfile {
    /// `from` until `at`, then `value`, N.
    Step {
        /// Final value, N.
        value: f64,
        /// Time of the step after contact, s.
        #[serde(default)]
        at: f64,
        /// Value before the step, N.
        #[serde(default)]
        from: f64,
    },
    /// `from` until `at`, then linearly to `to` over `duration`.
    Ramp {
        /// Start value, N.
        #[serde(default)]
        from: f64,
        /// Final value, N.
        to: f64,
        /// Start of the ramp after contact, s.
        #[serde(default)]
        at: f64,
        /// Ramp duration, s.
        duration: Positive,
    },
    /// `mean + amplitude sin(2 pi frequency t)`.
    Sine {
        /// Mean, N.
        mean: f64,
        /// Amplitude, N.
        amplitude: f64,
        /// Frequency, Hz.
        frequency: Positive,
    },
    /// Linear interpolation through `(time, force)` points, constant beyond.
    Piecewise(Vec<(f64, f64)>),
}

impl ForceProfile {
    /// `Err` with what is wrong when a number is not finite, a time is negative, or the
    /// points of a piecewise profile are missing or out of order.
    pub fn check(&self) -> Result<(), InvalidValue> {
        let (numbers, times): (Vec<f64>, Vec<f64>) = match self {
            Self::Step { value, at, from } => (vec![*value, *from], vec![*at]),
            Self::Ramp { from, to, at, .. } => (vec![*from, *to], vec![*at]),
            Self::Sine {
                mean, amplitude, ..
            } => (vec![*mean, *amplitude], vec![]),
            Self::Piecewise(points) => {
                if points.is_empty() {
                    return Err(InvalidValue(
                        "expected at least one (time, force) point".into(),
                    ));
                }
                if points.windows(2).any(|w| w[1].0 < w[0].0) {
                    return Err(InvalidValue("the points' times must not decrease".into()));
                }
                points.iter().map(|&(t, f)| (f, t)).unzip()
            }
        };
        if let Some(x) = numbers.iter().chain(&times).find(|x| !x.is_finite()) {
            return Err(InvalidValue(format!("expected finite numbers, found {x}")));
        }
        match times.iter().find(|t| **t < 0.0) {
            Some(t) => Err(InvalidValue(format!(
                "a time after contact must be >= 0, found {t}"
            ))),
            None => Ok(()),
        }
    }

    /// `f_d` at `t` seconds after first contact.
    pub fn at(&self, t: f64) -> f64 {
        match self {
            ForceProfile::Step { value, at, from } => {
                if t >= *at {
                    *value
                } else {
                    *from
                }
            }
            ForceProfile::Ramp {
                from,
                to,
                at,
                duration,
            } => {
                let s = ((t - at) / duration.0).clamp(0.0, 1.0);
                from + s * (to - from)
            }
            ForceProfile::Sine {
                mean,
                amplitude,
                frequency,
            } => mean + amplitude * (2.0 * std::f64::consts::PI * frequency.0 * t).sin(),
            ForceProfile::Piecewise(points) => {
                let Some(first) = points.first() else {
                    return 0.0;
                };
                if t <= first.0 {
                    return first.1;
                }
                for w in points.windows(2) {
                    let ((t0, f0), (t1, f1)) = (w[0], w[1]);
                    if t <= t1 {
                        return if t1 > t0 {
                            f0 + (f1 - f0) * (t - t0) / (t1 - t0)
                        } else {
                            f1
                        };
                    }
                }
                points[points.len() - 1].1
            }
        }
    }

    /// The largest `|f_d|` the profile reaches, N.
    pub fn peak(&self) -> f64 {
        match self {
            ForceProfile::Step { value, from, .. } => value.abs().max(from.abs()),
            ForceProfile::Ramp { from, to, .. } => from.abs().max(to.abs()),
            ForceProfile::Sine {
                mean, amplitude, ..
            } => mean.abs() + amplitude.abs(),
            ForceProfile::Piecewise(p) => p.iter().map(|x| x.1.abs()).fold(0.0, f64::max),
        }
    }

    /// The time of the last change of a step or ramp (for settling), s after contact.
    pub fn last_change(&self) -> f64 {
        match self {
            ForceProfile::Step { at, .. } => *at,
            ForceProfile::Ramp { at, duration, .. } => at + duration.0,
            ForceProfile::Sine { .. } => 0.0,
            ForceProfile::Piecewise(p) => p.last().map_or(0.0, |x| x.0),
        }
    }

    /// The size of the last change (the reference for overshoot and the settling band).
    pub fn last_step_size(&self) -> f64 {
        match self {
            ForceProfile::Step { value, from, .. } => (value - from).abs(),
            ForceProfile::Ramp { from, to, .. } => (to - from).abs(),
            ForceProfile::Sine {
                amplitude, mean, ..
            } => amplitude.abs().max(mean.abs()),
            ForceProfile::Piecewise(p) => match p.as_slice() {
                [.., a, b] => (b.1 - a.1).abs(),
                [a] => a.1.abs(),
                [] => 0.0,
            },
        }
    }
}

/// A path along the surface's nominal tangent plane, travelled once in contact: from
/// rest, up to `speed` and back to rest, each change of speed a quintic blend of `blend`
/// seconds (continuous acceleration, bounded jerk), starting `start` seconds after
/// contact.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionSpec {
    /// The path's shape.
    pub path: PathSpec,
    /// Speed along the path between the blends, m/s.
    pub speed: Positive,
    /// Start of the motion, s after first contact.
    #[serde(default)]
    pub start: NonNegative,
    /// Duration of the blend up to `speed`, and of the blend back to rest, s.
    #[serde(default = "default_blend")]
    pub blend: Positive,
}

fn default_blend() -> Positive {
    Positive(0.2)
}

/// The shape of a path, in the surface's nominal tangent plane.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum PathSpec {
    /// A straight line from the point of contact.
    Line {
        /// Its direction, world (projected into the tangent plane).
        direction: Vec3,
        /// Its length, m.
        distance: Positive,
    },
}

impl MotionSpec {
    /// `Err` with what is wrong when the blends need more path than there is.
    pub fn check(&self) -> Result<(), InvalidValue> {
        let PathSpec::Line { distance, .. } = &self.path;
        let needed = self.speed.0 * self.blend.0;
        if needed >= distance.0 * (1.0 - 1e-12) {
            return Err(InvalidValue(format!(
                "the two blends (blend: {} s) at {} m/s cover {} m, which leaves none of the \
                 path's {} m to cruise at constant speed",
                self.blend.0,
                self.speed.0,
                (needed * 1e12).round() / 1e12,
                distance.0
            )));
        }
        Ok(())
    }

    /// Duration of the motion from its start to rest, s.
    pub fn duration(&self) -> f64 {
        let PathSpec::Line { distance, .. } = &self.path;
        distance.0 / self.speed.0 + self.blend.0
    }
}

/// The guarded approach: the tool moves along the inward normal, a quintic over
/// `duration` covering `gap - margin` and ending at `speed`, then on at `speed` until
/// contact is detected; there the position target freezes and force control starts.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ApproachSpec {
    /// Final approach speed, m/s.
    pub speed: f64,
    /// Duration of the quintic, s.
    pub duration: f64,
    /// Distance before the nominal surface where the quintic ends, m.
    pub margin: f64,
}

impl Default for ApproachSpec {
    fn default() -> Self {
        Self {
            speed: 0.02,
            duration: 0.4,
            margin: 0.007,
        }
    }
}
