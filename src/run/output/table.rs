//! The summary a run prints: pass and fail counts, the distribution of every metric, the
//! worst cases and the robustness section.

use super::summary::distribution;
use crate::run::judge::CaseResult;
use crate::run::judge::Robustness;
use crate::run::judge::Tally;
use crate::run::plan::Parameter;
use crate::run::plan::Plan;
use crate::run::plan::{short, Metric};
use std::fmt::Write;

fn metrics_table(out: &mut String, tally: &Tally, metrics: Vec<Metric>) {
    let _ = writeln!(
        out,
        "\n  {:<17} {:>11} {:>11} {:>11} {:>11}",
        "metric", "min", "median", "p95", "max"
    );
    for m in metrics {
        let [a, b, c, d] = distribution(tally, m).map(short);
        let _ = writeln!(out, "  {:<17} {a:>11} {b:>11} {c:>11} {d:>11}", m.name());
    }
}

fn worst_table(out: &mut String, worst: &[CaseResult]) {
    let _ = writeln!(out, "\nworst cases:");
    let _ = write!(out, "  {:>5}", "case");
    const SHOWN: [Parameter; 3] = [Parameter::Stiffness, Parameter::Damping, Parameter::Mass];
    for n in SHOWN {
        let _ = write!(out, " {:>10}", n.name());
    }
    let _ = writeln!(
        out,
        " {:>10} {:>10} {:>8}  verdict",
        "force_rms", "steady", "margin"
    );
    for r in worst {
        let _ = write!(out, "  {:>5}", r.index);
        for n in SHOWN {
            let _ = write!(out, " {:>10}", short(r.params.get(n)));
        }
        let verdict = if r.passed() {
            "pass".to_string()
        } else {
            format!("FAIL: {}", r.reasons())
        };
        let _ = writeln!(
            out,
            " {:>10} {:>10} {:>8}  {verdict}",
            short(r.metrics.force_rms),
            short(r.metrics.steady_state),
            short(r.margin)
        );
    }
}

/// The summary printed after a run.
pub fn summary_table(plan: &Plan, tally: &Tally, robustness: Option<&Robustness>) -> String {
    let failed = tally.failed().count();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{}: {} cases, {} passed, {} failed",
        plan.loaded.scenario.name,
        tally.len(),
        tally.len() - failed,
        failed
    );
    match plan.control() {
        Some(c) => {
            let _ = writeln!(out, "compensator H = {}", c.compensator);
        }
        None => {
            let _ = writeln!(out, "controller: {}", plan.controller.describe());
        }
    }
    if let Some(least) = tally.least_margin() {
        let _ = writeln!(
            out,
            "least margin {} (case {}): {}",
            short(least.margin),
            least.case,
            if least.margin >= 0.0 {
                "the closest a case came to failing"
            } else {
                "the case that failed by most"
            }
        );
    }
    metrics_table(&mut out, tally, plan.metrics());
    worst_table(&mut out, tally.worst());
    out.push_str(&Robustness::text_of(robustness, plan, tally));
    if failed > 0 {
        let listed: Vec<String> = tally.failed().take(LISTED).map(|i| i.to_string()).collect();
        let more = match failed - listed.len() {
            0 => String::new(),
            n => format!(" and {n} more (summary.json and cases.csv list them all)"),
        };
        let cases = if failed == 1 { "case" } else { "cases" };
        let _ = writeln!(out, "\nfailed: {cases} {}{more}", listed.join(", "));
    }
    out
}

/// The failed cases the table names at most.
const LISTED: usize = 100;
