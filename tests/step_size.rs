//! The physics at the control period, with the contact body integrated by the trapezoidal
//! rule, gives the force-error metrics and verdicts of explicit integration at a ten
//! times smaller step (docs/performance.md has the table for every case).

use std::path::Path;
use testbench::run::{run_case, CaseResult, Plan, Resolution, Watch};

/// The scenario `name`'s text with the task's `dt` and `integrator` lines replaced by
/// `physics` (empty: the defaults).
fn with_physics(name: &str, physics: &str) -> Plan {
    let path = format!("scenarios/{name}.ron");
    let text = std::fs::read_to_string(&path).unwrap();
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| {
            let l = l.trim_start();
            !(l.starts_with("dt:") || l.starts_with("integrator:"))
        })
        .collect();
    let text = kept
        .join("\n")
        .replacen("task: (", &format!("task: ({physics}"), 1);
    let loaded = testbench::scenario::from_text(text, Path::new(&path)).unwrap();
    Plan::new(loaded).unwrap()
}

fn results(p: &Plan, cases: usize) -> Vec<CaseResult> {
    (0..cases)
        .map(|i| {
            let (r, _) = run_case(p, i, p.case_params(i), false, &Watch::default(), None).unwrap();
            r
        })
        .collect()
}

#[test]
fn the_control_period_step_matches_a_ten_times_finer_explicit_step() {
    for (name, cases) in [
        ("stiffness_sweep", 6),
        ("damping_sweep", 4),
        ("paper_example", 1),
        ("bench_mujoco_task", 4),
    ] {
        let coarse = with_physics(name, "");
        let fine = with_physics(name, "dt: 0.0001, integrator: Explicit, ");
        let period = coarse.loaded.scenario.dt();
        assert_eq!(
            period, 1e-3,
            "{name} runs its physics at the control period"
        );
        let step = coarse.loaded.scenario.task.force.last_step_size().abs();
        for (c, f) in results(&coarse, cases).iter().zip(&results(&fine, cases)) {
            let (mc, mf) = (&c.metrics, &f.metrics);
            let d_rms = (mc.force_rms - mf.force_rms).abs() / step;
            let d_ss = (mc.steady_state - mf.steady_state).abs() / step;
            let d_contact = (mc.first_contact - mf.first_contact).abs();
            println!(
                "{name} case {}: force_rms {:.5} vs {:.5} ({:.3}% of the step), steady_state {:.5} vs {:.5} ({:.3}%), first contact {:.4} vs {:.4} s",
                c.index, mc.force_rms, mf.force_rms, 100.0 * d_rms, mc.steady_state, mf.steady_state, 100.0 * d_ss, mc.first_contact, mf.first_contact
            );
            assert!(d_rms <= 0.01 && d_ss <= 0.01, "{name} case {}", c.index);
            assert!(d_contact <= period, "{name} case {}", c.index);
            assert_eq!(
                c.passed(),
                f.passed(),
                "{name} case {}: {}",
                c.index,
                c.reasons()
            );
        }
    }
}

/// A judged metric of the impact's transient at a step that does not resolve it is
/// warned about; at a step that resolves the body and the contact it is not.
#[test]
fn judging_an_impact_transient_at_a_coarse_step_warns() {
    let path = Path::new("scenarios/stiffness_sweep.ron");
    let text = std::fs::read_to_string(path).unwrap().replace(
        "thresholds: (requirement: FromDesign)",
        "thresholds: (requirement: FromDesign, force_peak: 5.0)",
    );
    let warning = |text: String| {
        let loaded = testbench::scenario::from_text(text, path).unwrap();
        Resolution::of(&loaded).warning(&loaded)
    };
    let coarse = warning(text.clone()).expect("a warning at the control period");
    println!("{coarse}");
    assert!(coarse.contains("force_peak") && coarse.contains("omega_n dt = 3.162"));
    let fine = text.replacen("task: (", "task: (dt: 0.0001, ", 1);
    assert_eq!(warning(fine), None);
    let unjudged = std::fs::read_to_string(path).unwrap();
    assert_eq!(
        warning(unjudged),
        None,
        "nothing judged depends on the transient"
    );
}
