//! Whether a run's verdicts have converged in the physics step: a few of its cases,
//! simulated again with a step `refine` times finer (by the pipeline), have every judged
//! metric compared with the run's. A verdict that flips, or a metric that moves by more than the
//! tolerance (a fraction of its limit), means the run's step is too coarse for the
//! scenario; the check then tries a step finer again on those cases, to name the step
//! that converges. No simulator checks this by itself: it is what makes a verdict on a
//! robot and a scenario nobody has tried before evidence (docs/reliability.md).

use super::result::CaseResult;
use super::tally::{CaseDigest, Tally};
use crate::run::plan::{short, Metric, Metrics, Plan};
use serde::Serialize;

/// Why a case was chosen for the check.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Picked {
    /// Of the cases failing for this reason (a judged metric's name, `no_contact`,
    /// `never_settled` or `diverged`), the one whose contact body the step resolves best
    /// (the lowest `sqrt(K_E / M_E) dt`): the likeliest to fail at any step, so that a
    /// worst case that is an artefact of the step cannot hide a real failure behind it.
    BestResolvedFailure(&'static str),
    /// The worst case (failed first, then the largest force error RMS).
    Worst,
    /// The case whose judged metrics come nearest a limit, on either side.
    NearestLimit,
    /// The contact with the highest natural frequency `sqrt(K_E / M_E)`: where the step
    /// matters most.
    StiffestContact,
    /// The next worst.
    NextWorst,
}

impl Picked {
    /// In words.
    pub fn describe(self) -> String {
        match self {
            Self::BestResolvedFailure(reason) => format!("best-resolved {reason} failure"),
            Self::Worst => "worst".into(),
            Self::NearestLimit => "nearest a limit".into(),
            Self::StiffestContact => "stiffest contact".into(),
            Self::NextWorst => "next worst".into(),
        }
    }
}

/// How far one judged metric moved between two steps.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Move {
    /// The metric.
    #[serde(serialize_with = "metric_name")]
    pub metric: Metric,
    /// Its limit for the case.
    pub limit: f64,
    /// At the coarser step.
    pub coarse: f64,
    /// At the finer step.
    pub fine: f64,
    /// `|fine - coarse| / limit` (0 when both are equal, infinite ones too; infinite
    /// when only one is finite).
    pub moved: f64,
}

impl Move {
    /// Whether the metric moved by more than `tolerance` of its limit while its verdict
    /// could depend on it: a metric over its limit by more than the tolerance at both
    /// steps fails at both, however far it moved (an unstable loop's error grows
    /// differently at each step; its verdict does not).
    pub fn too_far(&self, tolerance: f64) -> bool {
        let clear_fail = |v: f64| v.is_nan() || v > self.limit * (1.0 + tolerance);
        self.moved > tolerance && !(clear_fail(self.coarse) && clear_fail(self.fine))
    }
}

/// A case simulated at two steps.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Compared {
    /// Case index.
    pub case: usize,
    /// Why it was checked.
    pub picked: Picked,
    /// Its verdict at the coarser step.
    pub passed: bool,
    /// Its verdict at the finer step.
    pub fine_passed: bool,
    /// Every judged metric.
    pub moves: Vec<Move>,
}

impl Compared {
    /// The largest move of a metric that has a value at either step (one that applies
    /// at neither, a case without contact say, did not move).
    pub fn largest(&self) -> Option<&Move> {
        self.moves
            .iter()
            .filter(|m| !(m.coarse.is_nan() && m.fine.is_nan()))
            .max_by(|a, b| a.moved.total_cmp(&b.moved))
    }

    /// Whether the verdict holds at both steps, and, for a case that passes, no judged
    /// metric moved by more than `tolerance` while near its limit. A case that fails at
    /// both steps agrees however far its metrics moved: its verdict does not depend on
    /// the step ([`Self::moved_while_failing`] says whether they moved).
    pub fn agrees(&self, tolerance: f64) -> bool {
        self.passed == self.fine_passed
            && (!self.passed || self.moves.iter().all(|m| !m.too_far(tolerance)))
    }

    /// Whether the case fails at both steps with a metric that moved by more than
    /// `tolerance` near its limit: a warning, not a verdict that depends on the step.
    pub fn moved_while_failing(&self, tolerance: f64) -> bool {
        !self.passed && !self.fine_passed && self.moves.iter().any(|m| m.too_far(tolerance))
    }
}

/// The outcome of a run's step check.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum StepCheck {
    /// The check did not run.
    Skipped {
        /// Why.
        reason: String,
    },
    /// The check ran.
    Ran(Box<Checked>),
}

/// A step check that ran.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Checked {
    /// The run's physics step, s.
    pub dt: f64,
    /// The check's, s.
    pub fine_dt: f64,
    /// The force sensor's rate at both, Hz.
    pub sensor_rate: f64,
    /// The controller's rate at both, Hz.
    pub control_rate: f64,
    /// How many times finer.
    pub refine: usize,
    /// The tolerance on a judged metric's move, as a fraction of its limit.
    pub tolerance: f64,
    /// Whether every checked case agrees.
    pub converged: bool,
    /// The checked cases.
    pub cases: Vec<Compared>,
    /// When a case disagrees: the same cases at a step finer again, compared with the
    /// check's step.
    pub finer: Option<Finer>,
}

/// The disagreeing cases at `refine^2` times the run's step.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Finer {
    /// The step, s.
    pub dt: f64,
    /// The cases, compared with the check's step.
    pub cases: Vec<Compared>,
    /// Whether they agree with the check's step: then `fine_dt` is a step that converges.
    pub converged: bool,
}

impl StepCheck {
    /// A check that did not run, and why.
    pub fn skipped(reason: impl Into<String>) -> Self {
        Self::Skipped {
            reason: reason.into(),
        }
    }

    /// Whether the check found that the verdicts depend on the step.
    pub fn failed(&self) -> bool {
        matches!(self, Self::Ran(c) if !c.converged)
    }
}

fn metric_name<S: serde::Serializer>(m: &Metric, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(m.name())
}

impl StepCheck {
    /// The check in the summary's words: a line when it converged or was skipped, the
    /// cases that moved and the step that converges when not.
    pub fn text(&self) -> String {
        let c = match self {
            Self::Skipped { reason } => return format!("\nstep check: not run ({reason})\n"),
            Self::Ran(c) => c,
        };
        let step = |dt: f64| format!("{dt:e} s");
        let cases: Vec<String> = c
            .cases
            .iter()
            .map(|k| format!("{} ({})", k.case, k.picked.describe()))
            .collect();
        let mut out = format!(
            "\nstep check: case{} {} again at {} ({} / {}): ",
            if cases.len() == 1 { "" } else { "s" },
            cases.join(", "),
            step(c.fine_dt),
            step(c.dt),
            c.refine
        );
        if c.converged {
            let largest = c
                .cases
                .iter()
                .filter_map(|k| Some((k.case, k.largest()?)))
                .max_by(|a, b| a.1.moved.total_cmp(&b.1.moved));
            out += "every verdict holds";
            if let Some((case, m)) = largest {
                out += &format!(
                    ", the largest move {} of a limit (case {case} {}), tolerance {}",
                    percent(m.moved),
                    describe_move(m),
                    percent(c.tolerance)
                );
            }
            out.push('\n');
            for k in c
                .cases
                .iter()
                .filter(|k| k.moved_while_failing(c.tolerance))
            {
                out += &format!(
                    "  warning: case {} ({}) fails at both steps, but its {}: its metrics, not its verdict, depend on the step\n",
                    k.case,
                    k.picked.describe(),
                    moved_parts(k, c.tolerance).join("; ")
                );
            }
            return out;
        }
        out += &format!(
            "NOT CONVERGED: the verdicts depend on the physics step (tolerance {} of a limit)\n",
            percent(c.tolerance)
        );
        for k in c.cases.iter().filter(|k| !k.agrees(c.tolerance)) {
            out += &format!("  case {} ({}): ", k.case, k.picked.describe());
            let mut parts = Vec::new();
            if k.passed != k.fine_passed {
                let v = |p: bool| if p { "pass" } else { "FAIL" };
                parts.push(format!(
                    "{} at {}, {} at {}",
                    v(k.passed),
                    step(c.dt),
                    v(k.fine_passed),
                    step(c.fine_dt)
                ));
            }
            parts.extend(moved_parts(k, c.tolerance));
            out += &parts.join("; ");
            out.push('\n');
        }
        // the failures the step does not explain
        for k in c.cases.iter().filter(|k| !k.passed && !k.fine_passed) {
            out += &format!(
                "  case {} ({}): FAIL at both steps: not an artefact of the step\n",
                k.case,
                k.picked.describe()
            );
        }
        if let Some(f) = &c.finer {
            if f.converged {
                out += &format!(
                    "  at {} these cases agree with {}: set task.dt = {:e}, with controller.control_rate: {:?} and sensor.rate: {:?} (the rates at both) (or run with --no-verify-step to accept these verdicts)\n",
                    step(f.dt),
                    step(c.fine_dt),
                    c.fine_dt,
                    c.control_rate,
                    c.sensor_rate
                );
            } else {
                out += &format!(
                    "  at {} they still move against {}: the step that converges is below {}\n",
                    step(f.dt),
                    step(c.fine_dt),
                    step(c.fine_dt)
                );
            }
        }
        out
    }
}

/// Each of case `k`'s metrics that moved by more than `tolerance` near its limit:
/// `steady_state 0.1 -> 0.15 N (31.2% of its limit 0.16 N)`.
fn moved_parts(k: &Compared, tolerance: f64) -> Vec<String> {
    k.moves
        .iter()
        .filter(|m| m.too_far(tolerance))
        .map(|m| {
            format!(
                "{} ({} of its limit {})",
                describe_move(m),
                percent(m.moved),
                format!("{} {}", short(m.limit), m.metric.unit()).trim_end()
            )
        })
        .collect()
}

/// `force_rms 1.366 -> 1.371 N`.
fn describe_move(m: &Move) -> String {
    format!(
        "{} {} -> {} {}",
        m.metric.name(),
        short(m.coarse),
        short(m.fine),
        m.metric.unit()
    )
    .trim_end()
    .to_string()
}

/// `0.4%`.
fn percent(x: f64) -> String {
    if x.is_finite() {
        format!("{:.1}%", 100.0 * x)
    } else {
        "all".into()
    }
}

/// Where case `index` is among the digests (they hold the run's cases in index order,
/// which for a shard or a single case are not `0..n`).
pub fn position(digests: &[CaseDigest], index: usize) -> usize {
    digests
        .binary_search_by_key(&index, |d| d.index)
        .expect("a checked case is one of the run's")
}

/// How far a judged metric moved from `coarse` to `fine` against `limit`.
fn moved(coarse: f64, fine: f64, limit: f64) -> f64 {
    if coarse == fine || (coarse.is_nan() && fine.is_nan()) {
        0.0
    } else if !(coarse.is_finite() && fine.is_finite()) {
        f64::INFINITY
    } else {
        (fine - coarse).abs() / limit
    }
}

/// Case `fine.index` at two steps: `coarse` its metrics and verdict at the coarser.
pub fn compare(
    plan: &Plan,
    picked: Picked,
    coarse: (&Metrics, bool),
    fine: &CaseResult,
) -> Compared {
    let (m, passed) = coarse;
    let moves = Metric::JUDGED
        .iter()
        .filter_map(|&metric| {
            // a case judged against a window its first contact sets: the coarser's
            let limit = plan.limits.limit(metric, m.first_contact)?;
            let (c, f) = (m.get(metric), fine.metrics.get(metric));
            Some(Move {
                metric,
                limit,
                coarse: c,
                fine: f,
                moved: moved(c, f, limit),
            })
        })
        .collect();
    Compared {
        case: fine.index,
        picked,
        passed,
        fine_passed: fine.passed(),
        moves,
    }
}

/// How near case `c`'s judged metrics come to their limits: the smallest
/// `|value - limit| / limit` (infinite without contact or without limits).
fn margin(plan: &Plan, c: &CaseDigest) -> f64 {
    let m = &c.metrics;
    if m.first_contact.is_nan() {
        return f64::INFINITY;
    }
    Metric::JUDGED
        .iter()
        .filter_map(|&metric| {
            let limit = plan.limits.limit(metric, m.first_contact)?;
            let v = m.get(metric);
            v.is_finite().then(|| (v - limit).abs() / limit)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The `n` cases of the check, each once: the worst, the stiffest contact, the one
/// nearest a limit, then the next worst ones; and beyond those, for each reason a case
/// fails for, the failing case the step resolves best ([`Picked::BestResolvedFailure`]),
/// so that every kind of failure the run reports has been simulated at the finer step.
pub fn pick(plan: &Plan, tally: &Tally, n: usize) -> Vec<(usize, Picked)> {
    let mut picked = pick_n(plan, tally, n);
    for (reason, i) in best_resolved_failures(plan, tally) {
        if !picked.iter().any(|p| p.0 == i) {
            picked.push((i, Picked::BestResolvedFailure(reason)));
        }
    }
    picked
}

/// Why case `c` fails, each reason by name: its judged metrics over their limits,
/// `no_contact`, `never_settled`, `diverged`.
fn reasons(plan: &Plan, c: &CaseDigest) -> Vec<&'static str> {
    let mut reasons: Vec<&'static str> = super::verdict(&c.metrics, &plan.limits)
        .iter()
        .map(|f| match f {
            super::CaseFailure::Threshold { metric, .. } => metric.name(),
            super::CaseFailure::NoContact => "no_contact",
            super::CaseFailure::NeverSettled => "never_settled",
            // the verdict on metrics gives none of these: the run's own reasons
            super::CaseFailure::Diverged { .. } => "diverged",
            super::CaseFailure::TimedOut { .. } => "timed_out",
            super::CaseFailure::Controller { .. } => "controller",
            super::CaseFailure::Panicked(_) => "panicked",
            super::CaseFailure::Invalid(_) => "invalid",
        })
        .collect();
    if c.diverged {
        reasons.push("diverged");
    }
    reasons
}

/// For each reason a case of `tally` fails for, in the order first met, the failing case
/// with the lowest `sqrt(K_E / M_E)`, the lower index of equals.
fn best_resolved_failures(plan: &Plan, tally: &Tally) -> Vec<(&'static str, usize)> {
    let mut best: Vec<(&'static str, f64, usize)> = Vec::new();
    for c in tally.cases().iter().filter(|c| !c.passed) {
        let p = plan.case_params(c.index);
        let omega = (p.stiffness / p.mass).sqrt();
        for reason in reasons(plan, c) {
            match best.iter_mut().find(|b| b.0 == reason) {
                Some(b) if omega.total_cmp(&b.1).is_lt() => (b.1, b.2) = (omega, c.index),
                Some(_) => {}
                None => best.push((reason, omega, c.index)),
            }
        }
    }
    best.into_iter().map(|(r, _, i)| (r, i)).collect()
}

/// The `n` cases of the check, each once: the worst, the stiffest contact, the one
/// nearest a limit, then the next worst ones.
fn pick_n(plan: &Plan, tally: &Tally, n: usize) -> Vec<(usize, Picked)> {
    let mut picked: Vec<(usize, Picked)> = Vec::with_capacity(n);
    let fresh = |picked: &[(usize, Picked)], i: usize| !picked.iter().any(|p| p.0 == i);
    let worst = tally.worst_indices(n);
    if let Some(&i) = worst.first() {
        picked.push((i, Picked::Worst));
    }
    // the extremes among the cases not yet picked; ties to the lower index
    let stiffest = tally
        .cases()
        .iter()
        .filter(|c| fresh(&picked, c.index))
        .map(|c| {
            let p = plan.case_params(c.index);
            ((p.stiffness / p.mass).sqrt(), c.index)
        })
        .max_by(|a, b| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1)));
    if let Some((_, i)) = stiffest.filter(|_| picked.len() < n) {
        picked.push((i, Picked::StiffestContact));
    }
    let nearest = tally
        .cases()
        .iter()
        .filter(|c| fresh(&picked, c.index))
        .map(|c| (margin(plan, c), c.index))
        .filter(|(m, _)| m.is_finite())
        .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    if let Some((_, i)) = nearest.filter(|_| picked.len() < n) {
        picked.push((i, Picked::NearestLimit));
    }
    for &i in &worst {
        if picked.len() < n && fresh(&picked, i) {
            picked.push((i, Picked::NextWorst));
        }
    }
    picked
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_move_is_a_fraction_of_the_limit_and_infinite_only_one_sided() {
        assert_eq!(moved(1.0, 1.5, 2.0), 0.25);
        assert_eq!(moved(f64::INFINITY, f64::INFINITY, 6.0), 0.0);
        assert_eq!(moved(f64::NAN, f64::NAN, 6.0), 0.0);
        assert_eq!(moved(8.2, f64::INFINITY, 6.0), f64::INFINITY);
        assert_eq!(moved(f64::NAN, 1.0, 6.0), f64::INFINITY);
    }

    #[test]
    fn a_metric_that_fails_clearly_at_both_steps_holds_its_verdict() {
        let m = |coarse: f64, fine: f64| Move {
            metric: Metric::SteadyState,
            limit: 0.16,
            coarse,
            fine,
            moved: moved(coarse, fine, 0.16),
        };
        // an unstable loop: far over the limit at both steps
        assert!(!m(4.347, 0.2451).too_far(0.1));
        // within the limit at one step: the verdict could depend on the step
        assert!(m(4.347, 0.15).too_far(0.1));
        // a small move near the limit
        assert!(!m(0.15, 0.155).too_far(0.1));
        assert!(m(0.10, 0.15).too_far(0.1));
    }

    #[test]
    fn only_a_passing_case_that_moves_or_a_flipped_verdict_disagrees() {
        let steady = |coarse: f64, fine: f64| Move {
            metric: Metric::SteadyState,
            limit: 0.16,
            coarse,
            fine,
            moved: moved(coarse, fine, 0.16),
        };
        let case = |passed: bool, fine_passed: bool| Compared {
            case: 3,
            picked: Picked::Worst,
            passed,
            fine_passed,
            moves: vec![steady(0.10, 0.15)],
        };
        // fails at both steps (on another metric), steady_state moved: agrees, warned
        assert!(case(false, false).agrees(0.1));
        assert!(case(false, false).moved_while_failing(0.1));
        // passes at both with the same move: the verdict could depend on the step
        assert!(!case(true, true).agrees(0.1));
        assert!(!case(true, true).moved_while_failing(0.1));
        // a flipped verdict, either way
        assert!(!case(true, false).agrees(0.1));
        assert!(!case(false, true).agrees(0.1));
        // a failing case whose metrics hold: no warning
        let mut still = case(false, false);
        still.moves = vec![steady(0.10, 0.101)];
        assert!(still.agrees(0.1) && !still.moved_while_failing(0.1));
    }
}
