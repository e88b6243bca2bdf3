//! Four force controllers across the same sixteen environments: the paper's target
//! dynamics with its synthesised `H` (`stiffness_sweep`, its first 16 cases), the
//! Cartesian impedance controller (`impedance_sweep`), the admittance controller on a
//! position servo (`admittance_sweep`) and the Python integral force controller over the
//! protocol (`python_force_pi`). The four scenarios draw the same stiffnesses (K_E
//! log-uniform 3e4..1e6 N/m, seed 7) and state the same requirement.
//!
//! `cargo run --release --example compare_controllers -- OUT` prints a Markdown table of
//! each controller's metrics over the cases and writes `OUT/controllers.svg` and `.png`:
//! each case's RMS force error against its stiffness, with the requirement's limit.

use std::path::{Path, PathBuf};
use testbench::palette::{BLUE, GREEN, GREY, ORANGE, RED};
use testbench::plot::{write_figures, Curve, Figure, Style};
use testbench::run::{case_indices, run_cases, CaseResult, Metric, Plan, RunOptions};

const CASES: usize = 16;

fn run(scenario: &str) -> (Plan, Vec<CaseResult>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(scenario);
    let mut plan =
        Plan::new(testbench::scenario::load(&path).expect("a bundled scenario")).expect("it plans");
    plan.cases = plan.cases.min(CASES);
    let indices = case_indices(&plan, None, None);
    let results = run_cases(&plan, &indices, &RunOptions::default(), &[]).expect("it runs");
    (plan, results)
}

/// `min - max` of a metric over the cases, in the testbench's short notation.
fn range(results: &[CaseResult], metric: Metric) -> String {
    let values: Vec<f64> = results.iter().map(|r| r.metrics.get(metric)).collect();
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    format!(
        "{} - {}",
        testbench::run::short(lo),
        testbench::run::short(hi)
    )
}

fn main() {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "out".into()));
    let controllers = [
        ("paper's, synthesised H", "stiffness_sweep.ron", BLUE),
        ("impedance, K = 1000 N/m", "impedance_sweep.ron", ORANGE),
        ("admittance on a 20 Hz servo", "admittance_sweep.ron", RED),
        ("Python force PI", "python_force_pi.ron", GREEN),
    ];
    println!("| controller | passed | force_rms, N | steady_state, N | settle_time, s |");
    println!("|---|---|---|---|---|");
    let mut curves = Vec::new();
    let mut limit = None;
    let mut stiffness = (f64::INFINITY, 0.0_f64);
    for (label, scenario, color) in controllers {
        let (plan, results) = run(scenario);
        let passed = results.iter().filter(|r| r.passed()).count();
        println!(
            "| {label} | {passed} of {} | {} | {} | {} |",
            results.len(),
            range(&results, Metric::ForceRms),
            range(&results, Metric::SteadyState),
            range(&results, Metric::SettleTime)
        );
        limit = limit.or(plan.limits.limit(Metric::ForceRms, 0.0));
        for r in &results {
            stiffness = (
                stiffness.0.min(r.params.stiffness),
                stiffness.1.max(r.params.stiffness),
            );
        }
        curves.push(Curve {
            label: label.to_string(),
            points: results
                .iter()
                .map(|r| (r.params.stiffness, r.metrics.get(Metric::ForceRms)))
                .collect(),
            color,
            style: Style::Points,
        });
    }
    if let Some(l) = limit {
        curves.push(Curve {
            label: format!("limit from W1, {} N", testbench::run::short(l)),
            points: vec![(stiffness.0, l), (stiffness.1, l)],
            color: GREY,
            style: Style::Dashed,
        });
    }
    let figure = Figure {
        name: "controllers".into(),
        title: "RMS force error of four controllers, 16 environments".into(),
        x_label: "environment stiffness K_E, N/m".into(),
        y_label: "force_rms: RMS of f_d - f_s from 1 s after contact, N".into(),
        log_x: true,
        x_range: None,
        log_y: true,
        curves,
    };
    for path in write_figures(&[figure], &out).expect("the figure is written") {
        eprintln!("wrote {}", path.display());
    }
}
