//! Theory against simulation: per-case verdicts of the linear analysis next to the
//! simulated ones, and the sampled-data instability a slow controller shows.

use std::path::Path;
use std::process::Command;
use testbench::lti::{Method, Tf};
use testbench::robust::requirement::Requirement;
use testbench::robust::sampled::{ContactStart, ControlLoop, LinearLoop, ModelError, SensorModel};
use testbench::robust::{Environment, TargetDynamics};
use testbench::run::{
    case_indices, run_cases, CaseResult, CaseTheory, Metric, Metrics, Plan, RunOptions, Sample,
    Series,
};
use testbench::scenario::{ForceProfile, NonNegative, Positive, TaskSpec};

fn plan(path: &str) -> Plan {
    Plan::new(testbench::scenario::load(Path::new(path)).unwrap()).unwrap()
}

/// What the theory says of a case of the paper's loop (which it always models).
fn theory(r: &CaseResult) -> CaseTheory {
    r.theory.expect("the paper's loop has a linear theory")
}

/// Every case of the plan, run.
fn all_cases(p: &Plan) -> Vec<CaseResult> {
    run_cases(p, &case_indices(p, None, None), &RunOptions::default(), &[]).unwrap()
}

/// The plan's first case, run.
fn first_case(p: &Plan) -> CaseResult {
    run_cases(
        p,
        &case_indices(p, Some(0), None),
        &RunOptions::default(),
        &[],
    )
    .unwrap()[0]
        .clone()
}

#[test]
fn slow_controller_is_predicted_unstable_and_simulated_unstable() {
    let r = &first_case(&plan("scenarios/slow_controller.ron"));
    assert!(theory(r).continuous.stable, "the continuous loop is stable");
    assert!(!theory(r).sampled.stable, "the 100 Hz sampled loop is not");
    assert!(theory(r).sampled.least_damping < 0.0);
    assert!(!r.passed());
    assert!(
        r.metrics.contact_losses > 10,
        "the contact bounces: {:?}",
        r.metrics
    );
    assert!(r.metrics.force_peak > 50.0, "{:?}", r.metrics);
    assert_eq!(theory(r).predicted_pass, Some(false));
    // the same design at 1 kHz: stable, passing, and the prediction agrees
    let r = &first_case(&plan("scenarios/paper_example.ron"));
    assert!(theory(r).sampled.stable && r.passed());
    assert_eq!(theory(r).predicted_pass, Some(true));
    assert_eq!(r.metrics.contact_losses, 0);
    let pred = theory(r).predicted.unwrap();
    println!(
        "paper_example: force_rms simulated {} N, predicted {} N",
        r.metrics.force_rms, pred.force_rms
    );
    assert!((pred.force_rms - r.metrics.force_rms).abs() < 0.05 * r.metrics.force_rms);
}

#[test]
fn run_reports_the_robustness_section_and_columns() {
    let dir = std::env::temp_dir().join(format!("testbench-theory-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_testbench"))
        .args([
            "run",
            "tests/scenarios/quick.ron",
            "--out",
            dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("robustness (theory against simulation):"),
        "{stdout}"
    );
    assert!(
        stdout.contains("inside the W2 uncertainty set: 0 cases"),
        "{stdout}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("quick/summary.json")).unwrap())
            .unwrap();
    let rob = &summary["robustness"];
    for key in [
        "inside_set",
        "inside_passed",
        "outside_passed",
        "predicted_unstable",
        "diverged",
        "disagreements",
    ] {
        assert!(!rob[key].is_null(), "{key} missing");
    }
    let g = &rob["stiffness"]["guaranteed"];
    assert!(
        (g[0].as_f64().unwrap() - 9e4).abs() < 1.0 && (g[1].as_f64().unwrap() - 1.1e5).abs() < 1.0,
        "{g}"
    );
    let csv = std::fs::read_to_string(dir.join("quick/cases.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for col in [
        "inside_set",
        "predicted_stable",
        "sampled_stable",
        "predicted_force_rms",
    ] {
        assert!(header.contains(&col), "{col}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

fn task(duration: f64) -> TaskSpec {
    TaskSpec {
        duration: Positive(duration),
        dt: Some(Positive(1e-4)),
        integrator: Default::default(),
        force: ForceProfile::Step {
            value: 10.0,
            at: 0.0,
            from: 0.0,
        },
        approach: Default::default(),
        contact_threshold: NonNegative(0.1),
        evaluate_from: NonNegative(0.0),
        settle_band: Positive(0.02),
        motion: None,
    }
}

/// The metrics of the linear loop on a pure stiffness of 1e5 N/m, 1 kHz control, for a
/// 10 N step at contact.
fn linear_metrics(compensator: Tf, duration: f64) -> Metrics {
    let lp = LinearLoop {
        env: Environment::stiffness(1e5),
        control: ControlLoop {
            target: TargetDynamics {
                kp: 1600.0,
                kv: 80.0,
            },
            compensator,
            method: Method::Tustin { prewarp: None },
            dt: 1e-4,
            period_steps: 10,
            delay: false,
        },
        sensor: SensorModel::IDEAL,
        arm_mass: f64::INFINITY,
        model: ModelError::EXACT,
    };
    let steps = (duration / 1e-4) as usize;
    let f = lp.force_response(ContactStart::AT_REST, |_| 10.0, steps);
    let mut s = Series::with_capacity(steps);
    for (k, f) in f.iter().enumerate() {
        s.push(Sample {
            t: (k + 1) as f64 * 1e-4,
            force: *f,
            desired: 10.0,
            in_contact: true,
            deflection: 0.0,
            force_control_since: Some(0.0),
            saturated: false,
            too_fast: false,
            path_error: 0.0,
            friction: 0.0,
        });
    }
    s.metrics(&task(duration), None)
}

/// An integral compensator `ki/s` on a pure stiffness gives `S_ff ~ s/(s + ki K/K_p)`
/// at low frequency: tuned to `ki K/K_p = w_c` its loop is the first-order reference
/// (up to `G`'s poles), so its settling time and RMS sit at the derived limits, to 5%.
#[test]
fn a_loop_at_the_crossover_sits_at_the_settle_and_rms_limits() {
    let r = Requirement::from_weight(&Tf::from_real(0.5, &[-1.0], &[-0.01]), 10.0, 0.02).unwrap();
    let ki = r.crossover * 1600.0 / 1e5;
    let m = linear_metrics(Tf::from_real(ki, &[], &[0.0]), 12.0);
    let settle = m.get(Metric::SettleTime);
    println!("settle {settle} s vs {} s", r.settle_time);
    assert!((settle / r.settle_time - 1.0).abs() < 0.05);
    let rms = r.force_rms(0.0, 12.0);
    println!("force_rms {} N vs {rms} N", m.force_rms);
    assert!((m.force_rms / rms - 1.0).abs() < 0.05);
    // half the bandwidth misses both
    let slow = linear_metrics(Tf::from_real(ki / 2.0, &[], &[0.0]), 12.0);
    assert!(slow.settle_time > r.settle_time && slow.force_rms > rms);
}

/// A proportional compensator with `|S_ff(0)| = 1/|W1(0)|` exactly leaves the derived
/// steady-state error, and a weaker one more.
#[test]
fn the_steady_state_limit_is_the_dc_sensitivity_bound() {
    let r = Requirement::from_weight(&Tf::from_real(0.5, &[-1.0], &[-0.01]), 10.0, 0.02).unwrap();
    // S_ff(0) = 1/(1 + K h / K_p) = 1/|W1(0)|
    let h = (r.dc_gain - 1.0) * 1600.0 / 1e5;
    let at_bound = linear_metrics(Tf::constant(h), 3.0);
    assert!((at_bound.steady_state - r.steady_state).abs() < 1e-6);
    let weaker = linear_metrics(Tf::constant(0.5 * h), 3.0);
    assert!(weaker.steady_state > 1.9 * r.steady_state);
}

/// The paper's promise: with robust performance (`Psi < 1`), every environment inside the
/// `W2` set meets the requirement `W1` states. `robust_guarantee.ron` draws its cases from
/// a box around a nominal with mass and damping; at least half must lie inside the set,
/// and every one inside must pass in simulation.
#[test]
fn every_case_inside_the_uncertainty_set_meets_the_requirement() {
    let p = plan("scenarios/robust_guarantee.ron");
    let psi = p.design().unwrap().analysis.conditions.psi.value;
    assert!(psi < 1.0, "robust performance: Psi = {psi}");
    assert!(p.limits.requirement.is_some(), "judged against W1");
    let results = all_cases(&p);
    let inside: Vec<&CaseResult> = results
        .iter()
        .filter(|r| theory(r).inside_set == Some(true))
        .collect();
    assert!(
        2 * inside.len() >= results.len(),
        "{} of {}",
        inside.len(),
        results.len()
    );
    for r in inside {
        assert!(
            r.passed(),
            "case {} inside the set fails: {}",
            r.index,
            r.reasons()
        );
    }
}

/// `paper_example.ron` with one change, planned as if read from its file.
fn paper_example_with(from: &str, to: &str) -> Plan {
    let path = Path::new("scenarios/paper_example.ron");
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains(from), "{from}");
    let loaded = testbench::scenario::from_text(text.replacen(from, to, 1), path).unwrap();
    Plan::new(loaded).unwrap()
}

/// The linear prediction models what the simulated loop has: a sensor filter and bias, a
/// control delay, a body with more mass, a force-gain error (in the reading `H` sees and
/// in the force the torques cancel, which then leaves part of the contact reaction on
/// the arm's inertia). Over the evaluation window its force error RMS agrees with the
/// simulation's to 2% of the step.
#[test]
fn the_prediction_follows_the_sensor_the_delay_and_the_body() {
    let variants = [
        (
            "filter 100 Hz, bias 0.2 N, noise 0.05 N",
            "    thresholds:",
            "    sensor: (cutoff_hz: Fixed(100.0), bias: Fixed(0.2), noise_std: Fixed(0.05)),\n    thresholds:",
        ),
        (
            "one period of delay",
            "        control_rate: 1000.0,",
            "        control_rate: 1000.0,\n        delay: true,",
        ),
        ("body of 0.2 kg", "mass: Fixed(0.05)", "mass: Fixed(0.2)"),
        (
            "force-gain error -5%",
            "        control_rate: 1000.0,",
            "        control_rate: 1000.0,\n        force_gain_error: Fixed(-0.05),",
        ),
    ];
    for (what, from, to) in variants {
        let p = paper_example_with(from, to);
        let step = p.loaded.scenario.task.force.last_step_size();
        let r = first_case(&p);
        let predicted = theory(&r).predicted.unwrap().force_rms;
        let simulated = r.metrics.force_rms;
        println!("{what}: force_rms simulated {simulated:.4} N, predicted {predicted:.4} N");
        assert!(
            (predicted - simulated).abs() <= 0.02 * step,
            "{what}: {predicted} vs {simulated}"
        );
    }
}

/// The prediction starts where the tool really touched. A cube tool (6 cm) on a surface
/// tilted by 0.04 rad touches with an edge 1.2 mm before the nominal gap closes; started
/// from the nominal gap, the prediction had each of these cases never settle (force_rms
/// 2.5 to 8.6 N against 0.009 to 0.72 N simulated). Started from the contact the
/// simulation found, it gives every verdict the simulation gives, and the force error's
/// RMS within 1% of the 10 N step.
#[test]
fn the_prediction_starts_from_the_edge_that_touched() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("testbench-edge-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = std::fs::read_to_string(root.join("assets/planar3.urdf"))
        .unwrap()
        .replace(
            r#"<geometry><sphere radius="0.02"/></geometry>"#,
            r#"<geometry><box size="0.06 0.06 0.06"/></geometry>"#,
        );
    assert!(urdf.contains("<box size=\"0.06 0.06 0.06\"/>"));
    std::fs::write(dir.join("cube.urdf"), urdf).unwrap();
    let scenario = std::fs::read_to_string(root.join("scenarios/stiffness_sweep.ron"))
        .unwrap()
        .replace(
            "\"../assets/planar3.urdf\"",
            &format!("{:?}", dir.join("cube.urdf")),
        )
        .replace(
            "gap: 0.03,",
            "gap: 0.03, tilt: Fixed(0.04), tilt_axis: [0.0, 1.0, 0.0],",
        )
        .replace("cases: 64", "cases: 6");
    std::fs::write(dir.join("edge.ron"), scenario).unwrap();
    let p = plan(dir.join("edge.ron").to_str().unwrap());
    let results = all_cases(&p);
    assert_eq!(results.len(), 6);
    for r in &results {
        let t = theory(r);
        let predicted = t.predicted.expect("the case touched");
        let (sim, lin) = (
            r.metrics.get(Metric::ForceRms),
            predicted.get(Metric::ForceRms),
        );
        assert_eq!(
            t.predicted_pass,
            Some(r.passed()),
            "case {}: {r:?}",
            r.index
        );
        assert!(
            (sim - lin).abs() <= 0.1,
            "case {}: force_rms {sim} simulated, {lin} predicted",
            r.index
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
