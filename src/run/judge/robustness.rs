//! The run's answer to the testbench's question: did the cases the theory covers meet
//! the thresholds, how far beyond the guarantee did the real loop still work, and where
//! do linear prediction and simulation disagree.

use super::tally::{CaseDigest, Tally};
use crate::robust::envelope::{Envelope, Interval, SearchRanges};
use crate::run::plan::{short, Parameter, Plan};
use serde::Serialize;
use std::fmt::Write;

/// The robustness section of a run (`summary.json` key `robustness`).
#[derive(Clone, Debug, Serialize)]
pub struct Robustness {
    /// Cases inside the design's `W2` set (`None`: the compensator has no `W2`).
    pub inside_set: Option<usize>,
    /// Of those, the ones that met every threshold.
    pub inside_passed: Option<usize>,
    /// Cases outside the set that still met every threshold.
    pub outside_passed: Option<usize>,
    /// Cases whose sampled-data loop is unstable by the linear analysis.
    pub predicted_unstable: usize,
    /// Cases whose continuous loop is unstable.
    pub continuous_unstable: usize,
    /// Cases whose simulation diverged.
    pub diverged: usize,
    /// Cases where the linear prediction's verdict and the simulation's differ.
    pub disagreements: Vec<usize>,
    /// The stiffness interval around the nominal on which every simulated case passed
    /// (the extreme passing stiffnesses before the nearest failure on each side).
    pub passed_stiffness: Option<Interval>,
    /// The same for damping.
    pub passed_damping: Option<Interval>,
    /// The theory's stiffness envelope (other parameters nominal), N/m.
    pub stiffness: Envelope,
    /// The theory's damping envelope, N s/m.
    pub damping: Envelope,
    /// The ranges the envelopes were searched over.
    pub search: SearchRanges,
}

/// The interval of parameter `param` around `centre` on which every case passed.
fn passed_interval(p: &Plan, tally: &Tally, param: Parameter, centre: f64) -> Option<Interval> {
    let mut v: Vec<(f64, bool)> = tally
        .cases()
        .iter()
        .map(|c| (p.case_params(c.index).get(param), c.passed))
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    if v.first()?.0 == v.last()?.0 {
        return None; // the parameter does not vary
    }
    let below = v.iter().rev().filter(|(x, _)| *x <= centre);
    let lo = below.take_while(|(_, p)| *p).last().map(|(x, _)| *x);
    let above = v.iter().filter(|(x, _)| *x >= centre);
    let hi = above.take_while(|(_, p)| *p).last().map(|(x, _)| *x);
    Some(Interval { lo, hi })
}

impl Robustness {
    /// Computes the section for a run's results; `None` when the plan's controller is
    /// one the linear theory cannot model.
    pub fn new(p: &Plan, tally: &Tally) -> Option<Self> {
        let theory = p.theory()?;
        let has_set = theory.w2.is_some();
        let cases = tally.cases();
        let inside: Vec<&CaseDigest> = cases
            .iter()
            .filter(|c| c.inside_set == Some(true))
            .collect();
        let outside_passed = cases
            .iter()
            .filter(|c| c.inside_set == Some(false) && c.passed)
            .count();
        let nominal = p.nominal;
        let search = p.search_ranges();
        Some(Self {
            inside_set: has_set.then_some(inside.len()),
            inside_passed: has_set.then(|| inside.iter().filter(|c| c.passed).count()),
            outside_passed: has_set.then_some(outside_passed),
            predicted_unstable: cases
                .iter()
                .filter(|c| c.sampled_stable == Some(false))
                .count(),
            continuous_unstable: cases
                .iter()
                .filter(|c| c.continuous_stable == Some(false))
                .count(),
            diverged: cases.iter().filter(|c| c.diverged).count(),
            disagreements: cases
                .iter()
                .filter(|c| c.disagrees())
                .map(|c| c.index)
                .collect(),
            passed_stiffness: passed_interval(p, tally, Parameter::Stiffness, nominal.stiffness),
            passed_damping: passed_interval(p, tally, Parameter::Damping, nominal.damping),
            stiffness: theory.stiffness_envelope(search.stiffness),
            damping: theory.damping_envelope(search.damping),
            search,
        })
    }

    /// The robustness lines of the summary table for `robustness`, or what stands in
    /// for them when the theory does not apply.
    pub fn text_of(robustness: Option<&Self>, p: &Plan, tally: &Tally) -> String {
        match robustness {
            Some(r) => r.text(p, tally),
            None if p.admittance().is_some() => admittance_lines(tally, p),
            None => {
                "\nrobustness: not applicable: the linear theory does not model this controller\n"
                    .to_string()
            }
        }
    }

    /// The robustness lines of the summary table.
    fn text(&self, p: &Plan, tally: &Tally) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "\nrobustness (theory against simulation):");
        self.set_lines(&mut out, p, tally);
        let Some(theory) = p.theory() else {
            return out;
        };
        let rate = 1.0 / theory.sampling.period;
        let _ = writeln!(
            out,
            "  linearly unstable: {} sampled-data at {} Hz{}, {} continuous; diverged in simulation: {}",
            self.predicted_unstable,
            short(rate),
            if theory.sampling.delay { " with a one-period delay" } else { "" },
            self.continuous_unstable,
            self.diverged
        );
        disagreement_lines(&mut out, &self.disagreements, p, tally);
        self.envelope_lines(&mut out);
        out
    }

    /// How many cases were inside the `W2` set, and how many of each kind passed.
    fn set_lines(&self, out: &mut String, p: &Plan, tally: &Tally) {
        let (Some(i), Some(ip), Some(op)) =
            (self.inside_set, self.inside_passed, self.outside_passed)
        else {
            let _ = writeln!(
                out,
                "  the compensator was not synthesised: no W2 set to check against"
            );
            return;
        };
        let _ = writeln!(
            out,
            "  inside the W2 uncertainty set: {i} cases, {ip} met the thresholds; outside: {}, {op} still met them",
            tally.len() - i
        );
        let mass = p.loaded.scenario.environment.mass.0.range();
        if i == 0 && mass.0 > 0.0 && p.nominal.mass == 0.0 {
            let w2 = p.theory().and_then(|t| t.w2.as_ref());
            let w =
                (w2.map_or(1.0, |w| w.mag(f64::INFINITY)) * p.nominal.stiffness / mass.1).sqrt();
            let _ = writeln!(
                out,
                "  (the simulated body's mass leaves the set of a massless nominal: M_E w^2 / K_E > |W2| above about {} rad/s)",
                short(w)
            );
        }
    }

    /// Where the simulated cases passed, next to where the theory guarantees it.
    fn envelope_lines(&self, out: &mut String) {
        let iv = |i: &Option<Interval>, range: (f64, f64)| match i {
            None => "none".to_string(),
            Some(i) => i.text(range, short),
        };
        // a missing end of a passed interval: no case was sampled on that side
        let passed = |i: &Option<Interval>| match i {
            None => "(not varied)".to_string(),
            Some(Interval { lo: None, hi: None }) => {
                "(no case passed next to the nominal)".to_string()
            }
            Some(Interval { lo, hi }) => format!(
                "[{}, {}]",
                lo.map_or("no case below the nominal".to_string(), short),
                hi.map_or("no case above the nominal".to_string(), short)
            ),
        };
        for (name, passed_on, envelope, range) in [
            (
                "stiffness, N/m",
                &self.passed_stiffness,
                &self.stiffness,
                self.search.stiffness,
            ),
            (
                "damping, N s/m",
                &self.passed_damping,
                &self.damping,
                self.search.damping,
            ),
        ] {
            let _ = writeln!(
                out,
                "  {name}: every simulated case passed on {}; the W2 set guarantees {}; linear stability {}, sampled {}",
                passed(passed_on),
                iv(&envelope.guaranteed, range),
                iv(&envelope.linear_stable, range),
                iv(&envelope.sampled_stable, range)
            );
        }
        let _ = writeln!(
            out,
            "  (envelopes searched over stiffness {} to {} N/m, damping {} to {} N s/m, other parameters nominal)",
            short(self.search.stiffness.0),
            short(self.search.stiffness.1),
            short(self.search.damping.0),
            short(self.search.damping.1)
        );
    }
}

/// The cases where the linear prediction's verdict differs from the simulation's.
fn disagreement_lines(out: &mut String, disagreements: &[usize], p: &Plan, tally: &Tally) {
    if disagreements.is_empty() {
        let _ = writeln!(
            out,
            "  linear prediction and simulation agree on every case's verdict"
        );
        return;
    }
    let _ = writeln!(
        out,
        "  linear prediction and simulation disagree on {} cases:",
        disagreements.len()
    );
    for c in tally
        .cases()
        .iter()
        .filter(|c| disagreements.binary_search(&c.index).is_ok())
        .take(10)
    {
        let params = p.case_params(c.index);
        let _ = writeln!(
            out,
            "    case {}: K_E {} N/m, C_E {} N s/m: simulated {} (force_rms {} N), predicted {} (force_rms {} N)",
            c.index,
            short(params.stiffness),
            short(params.damping),
            if c.passed { "pass" } else { "fail" },
            short(c.metrics.force_rms),
            if c.predicted_pass == Some(true) { "pass" } else { "fail" },
            short(c.predicted_force_rms)
        );
    }
}

/// The robustness lines for an admittance controller: no `W2` set or envelopes (they are
/// the paper's design's), its own loop's stability and prediction case by case.
fn admittance_lines(tally: &Tally, p: &Plan) -> String {
    let cases = tally.cases();
    let count = |f: &dyn Fn(&CaseDigest) -> bool| cases.iter().filter(|c| f(c)).count();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "\nrobustness (the admittance loop along the normal against simulation; the paper's W2 set and envelopes do not apply):"
    );
    let _ = writeln!(
        out,
        "  linear loop unstable for {} of {} cases (sampled), {} (continuous)",
        count(&|c| c.sampled_stable == Some(false)),
        cases.len(),
        count(&|c| c.continuous_stable == Some(false)),
    );
    let disagreements: Vec<usize> = cases
        .iter()
        .filter(|c| c.disagrees())
        .map(|c| c.index)
        .collect();
    disagreement_lines(&mut out, &disagreements, p, tally);
    out
}
