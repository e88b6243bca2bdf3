//! What a search leaves: `search.json` ([`SearchReport`]) and the figure of the best
//! margin against the simulations spent ([`figure`]); `candidates.csv` is a
//! `cases.csv` of the candidates, written as they finish.

use super::{Axis, Phase, Searched, Settings, Space};
use crate::palette;
use crate::plot::{Curve, Figure, Style};
use crate::run::Plan;
use serde::Serialize;
use std::collections::BTreeMap;

/// `search.json`.
#[derive(Serialize)]
pub struct SearchReport<'a> {
    budget: usize,
    counterexample: Option<Point>,
    file: String,
    found: bool,
    go_on: bool,
    guided: bool,
    inside_set: bool,
    interrupted: bool,
    least_margin: Option<Point>,
    numerical_artefacts: Vec<Point>,
    outside_set: usize,
    phases: BTreeMap<&'static str, usize>,
    repeated: usize,
    scenario: &'a str,
    seed: u64,
    simulations: usize,
    space: &'a [Axis],
    step_check: Option<StepChecked>,
    step_checked: bool,
    unsettled: Vec<usize>,
}

/// What settling the failures at the finer step did.
#[derive(Serialize)]
struct StepChecked {
    /// How many times finer than the scenario's step.
    refine: usize,
    /// Candidates simulated at the finer step: every one that failed at the scenario's.
    fine_simulations: usize,
    /// Of those, how many passed there.
    artefacts: usize,
    /// What the artefacts cost, in simulations at the scenario's step: each one's own,
    /// and `refine` for its finer step.
    artefact_cost: usize,
    /// Candidates simulated at the finer step from the start: the scenario's step
    /// resolves neither their contact body nor their contact.
    finer_from_start: usize,
    /// Of those, the ones whose contact body's own ringing the finer step does not
    /// resolve either: their verdicts may still depend on the step.
    finer_unresolved: Vec<usize>,
}

/// A candidate, as `search.json` names it.
#[derive(Serialize)]
struct Point {
    candidate: usize,
    /// The margin its verdict stands on: the finer step's for an artefact, else the
    /// scenario step's.
    margin: f64,
    /// Its margin at the scenario's step, where it was simulated at the finer step too.
    margin_at_scenario_step: Option<f64>,
    /// Whether it was simulated at the finer step from the start (its margin is that
    /// step's).
    finer_from_start: bool,
    params: BTreeMap<&'static str, f64>,
    phase: Phase,
    /// Why it fails, at the step `margin` is from.
    reasons: Vec<String>,
    /// Simulations up to and including it.
    simulations: usize,
}

impl Point {
    fn of(s: &Searched, i: usize) -> Self {
        let c = &s.candidates[i];
        let settled = c.settled();
        Self {
            candidate: i,
            margin: settled.margin,
            margin_at_scenario_step: c.fine.as_ref().map(|_| c.result.margin),
            finer_from_start: c.finer_from_start,
            params: c.result.params.iter().map(|(p, v)| (p.name(), v)).collect(),
            phase: c.phase,
            reasons: settled.failures.iter().map(ToString::to_string).collect(),
            simulations: i + 1,
        }
    }
}

impl<'a> SearchReport<'a> {
    /// The report of search `s` of `plan`'s `space`.
    pub fn new(plan: &'a Plan, space: &'a Space, settings: &Settings, s: &Searched) -> Self {
        let mut phases = BTreeMap::new();
        for c in &s.candidates {
            *phases.entry(c.phase.name()).or_insert(0) += 1;
        }
        let artefacts = s.artefacts();
        Self {
            budget: settings.budget,
            counterexample: s.counterexample.map(|i| Point::of(s, i)),
            file: plan.loaded.path.display().to_string(),
            found: s.counterexample.is_some(),
            go_on: settings.go_on,
            guided: s.guided,
            inside_set: settings.inside_set,
            interrupted: s.interrupted,
            least_margin: s.least().map(|i| Point::of(s, i)),
            numerical_artefacts: artefacts.iter().map(|&i| Point::of(s, i)).collect(),
            outside_set: s.outside_set,
            phases,
            repeated: s.repeated,
            scenario: &plan.loaded.scenario.name,
            seed: settings.seed,
            simulations: s.candidates.len(),
            space: space.axes(),
            step_check: s.step_checked.then(|| StepChecked {
                refine: s.refine,
                fine_simulations: s.fine_simulations,
                artefacts: artefacts.len(),
                artefact_cost: s.artefact_cost(),
                finer_from_start: s.finer_from_start().len(),
                finer_unresolved: s.finer_unresolved(plan),
            }),
            step_checked: s.step_checked,
            unsettled: s.unsettled(),
        }
    }
}

/// The least settled margin after each simulation (`-inf` once a candidate failed
/// early; invalid and unsettled candidates do not count).
fn best_margins(s: &Searched) -> Vec<f64> {
    let mut best = f64::INFINITY;
    s.candidates
        .iter()
        .map(|c| {
            if !c.invalid() && !c.unsettled(s.step_checked) {
                best = best.min(c.settled().margin);
            }
            best
        })
        .collect()
}

/// The figure of the best margin against the simulations spent, each candidate's
/// settled margin, and the artefacts' margins at the scenario's step (margins of `-inf`
/// are drawn at the figure's floor).
pub fn figure(plan: &Plan, s: &Searched) -> Figure {
    let margins: Vec<f64> = s
        .candidates
        .iter()
        .filter(|c| !c.invalid())
        .map(|c| c.settled().margin)
        .filter(|m| m.is_finite())
        .collect();
    let floor = margins.iter().copied().fold(0.0, f64::min) - 0.1;
    let at = |m: f64| if m.is_finite() { m } else { floor };
    let best = best_margins(s);
    let each: Vec<(f64, f64)> = s
        .candidates
        .iter()
        .enumerate()
        .filter(|(_, c)| !c.invalid())
        .map(|(i, c)| ((i + 1) as f64, at(c.settled().margin)))
        .collect();
    // an artefact's margin at the scenario's step can be far below the rest: clamped to
    // the floor, it marks where the step misled
    let artefacts: Vec<(f64, f64)> = s
        .artefacts()
        .iter()
        .map(|&i| ((i + 1) as f64, s.candidates[i].result.margin.max(floor)))
        .collect();
    let n = s.candidates.len().max(1) as f64;
    Figure {
        name: "search".into(),
        title: format!("{}: least margin found", plan.loaded.scenario.name),
        x_label: "simulations".into(),
        y_label: "margin (< 0 fails)".into(),
        log_x: false,
        x_range: Some((0.0, n + 1.0)),
        log_y: false,
        curves: vec![
            Curve {
                label: "each candidate".into(),
                points: each,
                color: palette::GREY,
                style: Style::Points,
            },
            Curve {
                label: "artefact, at the scenario's step".into(),
                points: artefacts,
                color: palette::ORANGE,
                style: Style::Points,
            },
            Curve {
                label: "least so far".into(),
                points: best
                    .iter()
                    .enumerate()
                    .map(|(i, &m)| ((i + 1) as f64, at(m)))
                    .collect(),
                color: palette::BLUE,
                style: Style::Solid,
            },
            Curve {
                label: "fails below".into(),
                points: vec![(0.0, 0.0), (n + 1.0, 0.0)],
                color: palette::RED,
                style: Style::Dashed,
            },
        ],
    }
}
