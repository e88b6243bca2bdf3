//! Force control in motion: the tool travels a line along the surface while it holds the
//! force. Checked against what is known without the simulator: the linear prediction of
//! the depth ramp a tilt makes, Coulomb's law for the friction the six-axis sensor reads,
//! and the lag a spring must stretch to drag the tool against that friction.

mod common;

use common::{csv_rows, edited_scenario, run_scenario, scratch};
use testbench::run::{Case, Plan, Watch};

fn number(row: &std::collections::HashMap<String, String>, column: &str) -> f64 {
    row[column]
        .parse()
        .unwrap_or_else(|_| panic!("{column}: {}", row[column]))
}

/// The bundled polishing scenario: a line at 50 mm/s over 0.1 m, tilts within +-2
/// degrees, friction 0.2 to 0.5. The steady-state force error while moving is the depth
/// ramp's, `v tan(theta)` through the force loop: simulated and predicted agree within
/// 10% on every case the theory calls stable.
#[test]
fn a_line_over_a_tilted_surface_moves_the_force_as_the_ramp_predicts() {
    let out = scratch("motion-polishing");
    let scenario = std::path::Path::new("scenarios/polishing_line.ron");
    let (code, rows, err) = run_scenario(scenario, "polishing_line", &out, &[]);
    assert_eq!(code, 0, "the polishing requirement is met: {err}");
    assert_eq!(rows.len(), 16);
    let steep = rows
        .iter()
        .filter(|r| number(r, "surface_tilt").abs() > 0.02)
        .count();
    assert!(steep >= 4, "{steep} cases steeper than 0.02 rad");
    for r in rows.iter().filter(|r| r["sampled_stable"] == "true") {
        let simulated = number(r, "moving_force_error");
        let predicted = number(r, "predicted_moving_force_error");
        assert!(
            (simulated - predicted).abs() <= 0.1 * predicted,
            "case {}: tilt {}: simulated {simulated} N, predicted {predicted} N",
            r["case"],
            r["surface_tilt"]
        );
        // sliding friction is Coulomb's, mu times the normal force the tool holds
        let coulomb = number(r, "friction") * 10.0;
        let friction = number(r, "friction_force");
        assert!(
            (friction - coulomb).abs() < 0.1 * coulomb,
            "case {}: friction {friction} N against mu f = {coulomb} N",
            r["case"]
        );
    }
    std::fs::remove_dir_all(&out).unwrap();
}

/// With `thresholds.requirement`, the steady state `W1` states bounds the force error
/// while moving as it does at rest: polishing_line's design weight `(0.5s+25)/(s+0.5)`
/// asks 10 N / |W1(0)| = 0.2 N, and a case fails by `moving_force_error` exactly when its
/// own is above that. An explicit `moving_force_error` beside the requirement is refused.
#[test]
fn the_requirement_from_w1_bounds_the_force_error_while_moving() {
    let out = scratch("motion-requirement");
    let edit = (
        "moving_force_error: 1.0,        // N",
        "requirement: FromDesign,",
    );
    let scenario = edited_scenario("polishing_line", &[edit], &out);
    let (code, check, err) = common::testbench(&["check", scenario.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(
        check.contains("and while moving: moving_force_error <= 0.2000 N"),
        "{check}"
    );
    let (_, rows, err) = run_scenario(&scenario, "polishing_line", &out, &[]);
    assert_eq!(rows.len(), 16, "{err}");
    let (mut over, mut under) = (0, 0);
    for r in &rows {
        let error = number(r, "moving_force_error");
        let judged = r["reasons"].contains("moving_force_error");
        assert_eq!(
            judged,
            error > 0.2,
            "case {}: {error} N: {}",
            r["case"],
            r["reasons"]
        );
        if judged {
            over += 1;
        } else {
            under += 1;
        }
    }
    assert!(
        over > 0 && under > 0,
        "{over} cases over 0.2 N, {under} under"
    );

    let both = [(
        "moving_force_error: 1.0,        // N",
        "requirement: FromDesign,\n        moving_force_error: 1.0,",
    )];
    let scenario = edited_scenario("polishing_line", &both, &out);
    let (code, _, err) = common::testbench(&["check", scenario.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("thresholds.moving_force_error: set by thresholds.requirement"),
        "{err}"
    );
    std::fs::remove_dir_all(&out).unwrap();
}

/// The 6-DoF arm polishing with its model's masses 5% off (`scenarios/ur5e_polishing.ron`):
/// the inexact computed torque gives the tool `(1 + e) a + d` along the normal, with `d`
/// the gravity model's error, and the prediction that models it agrees with the
/// simulation on every case to 3% and 2 mN (without `d`, the offset it leaves moved the
/// predictions by up to 0.035 N, 5% to 100% of the error); the polishing requirement is
/// met.
#[test]
fn an_inexact_model_of_the_arm_moves_the_force_as_the_prediction_says() {
    let out = scratch("motion-ur5e");
    let scenario = std::path::Path::new("scenarios/ur5e_polishing.ron");
    let (code, rows, err) = run_scenario(scenario, "ur5e_polishing", &out, &[]);
    assert_eq!(code, 0, "the polishing requirement is met: {err}");
    assert_eq!(rows.len(), 16);
    for r in &rows {
        assert_eq!(r["mass_error"], "0.05");
        let simulated = number(r, "moving_force_error");
        let predicted = number(r, "predicted_moving_force_error");
        assert!(
            (simulated - predicted).abs() <= 0.03 * predicted + 0.002,
            "case {}: tilt {}: simulated {simulated} N, predicted {predicted} N",
            r["case"],
            r["surface_tilt"]
        );
    }
    std::fs::remove_dir_all(&out).unwrap();
}

/// The admittance controller polishing on its 20 Hz servo
/// (`scenarios/polishing_admittance.ron`) meets the polishing requirement, and its force
/// error while moving follows the linear prediction of its loop (the admittance on the
/// servo on the pad, under the depth ramp): over the cases tilted by more than 0.01 rad,
/// the error signed by the tilt against the prediction signed alike has a slope within the
/// 10% the ramp's prediction is held to (measured 1.085, with an offset of -0.019 N the
/// model does not have; docs/motion.md).
#[test]
fn an_admittance_polishes_with_the_force_error_its_loop_predicts() {
    let out = scratch("motion-admittance");
    let scenario = std::path::Path::new("scenarios/polishing_admittance.ron");
    let (code, rows, err) = run_scenario(scenario, "polishing_admittance", &out, &[]);
    assert_eq!(code, 0, "the polishing requirement is met: {err}");
    assert_eq!(rows.len(), 16);
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for r in rows
        .iter()
        .filter(|r| number(r, "surface_tilt").abs() > 0.01)
    {
        let sign = number(r, "surface_tilt").signum();
        xs.push(sign * number(r, "predicted_moving_force_error"));
        ys.push(sign * number(r, "moving_force_error"));
    }
    assert!(
        xs.len() >= 8,
        "{} cases tilted by more than 0.01 rad",
        xs.len()
    );
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (mx, my) = (mean(&xs), mean(&ys));
    let slope = xs
        .iter()
        .zip(&ys)
        .map(|(x, y)| (x - mx) * (y - my))
        .sum::<f64>()
        / xs.iter().map(|x| (x - mx).powi(2)).sum::<f64>();
    assert!((slope - 1.0).abs() <= 0.1, "slope {slope}");
    std::fs::remove_dir_all(&out).unwrap();
}

/// The paper's controller in `scenarios/polishing_line.ron`.
const PAPER_CONTROLLER: &str = r#"    controller: (
        kp: 1600.0,
        kv: 80.0,
        compensator: Synthesize(
            w1: "(0.5s+25)/(s+0.5)",
            w2: "(0.5s+1)/(s+20)",
            tau: 0.001,
            paper_route: true,
        ),
        control_rate: 1000.0,
    ),"#;

/// Franka's Cartesian impedance with the force fed forward, in its place.
const IMPEDANCE: &str = r#"    controller: CartesianImpedance(
        translational_stiffness: 1000.0,
        rotational_stiffness: 50.0,
        force_feedforward: true,
        control_rate: 1000.0,
    ),"#;

/// A Cartesian impedance on a flat surface drags the tool through its spring: in the
/// cruise at constant speed the spring stretches until it pulls the sliding friction,
/// `K lag = mu f_n`. The trace's path error and friction read that balance.
#[test]
fn an_impedance_drags_the_tool_behind_its_path_by_the_friction_over_its_stiffness() {
    let out = scratch("motion-impedance");
    let scenario = edited_scenario(
        "polishing_line",
        &[
            (PAPER_CONTROLLER, IMPEDANCE),
            ("tilt: Uniform(-0.0349, 0.0349)", "tilt: Fixed(0.0)"),
            ("friction: Uniform(0.2, 0.5)", "friction: Fixed(0.3)"),
            ("cases: 16", "cases: 2"),
            ("path_rms: 0.0005", "path_rms: 0.01"),
            ("path_peak: 0.001", "path_peak: 0.01"),
        ],
        &out,
    );
    let (code, rows, err) = run_scenario(&scenario, "polishing_line", &out, &["--traces"]);
    assert!(code == 0 || code == 1, "{err}");
    let trace = csv_rows(&out.join("polishing_line/traces/case_0000.csv"));
    let first_contact = number(&rows[0], "first_contact");
    // the cruise is 0.7 to 2.5 s after contact; its middle third is at constant speed
    let cruise: Vec<_> = trace
        .iter()
        .filter(|r| {
            let t = number(r, "t") - first_contact;
            (1.3..1.9).contains(&t)
        })
        .collect();
    assert!(cruise.len() > 100);
    for r in cruise {
        let pull = 1000.0 * number(r, "path_error");
        let friction = number(r, "friction");
        assert!(
            (pull - friction).abs() < 0.02 * friction,
            "t {}: K lag {pull} N against friction {friction} N",
            r["t"]
        );
        let coulomb = 0.3 * number(r, "f_s");
        assert!(
            (friction - coulomb).abs() < 0.02 * coulomb,
            "{friction} vs {coulomb}"
        );
    }
    std::fs::remove_dir_all(&out).unwrap();
}

/// `scenarios/python_force_pi.ron` with `command` for its program (a path from the
/// repository's root), `cases` cases and `edits`, written into `out`.
fn python_force_pi(
    command: &str,
    cases: usize,
    edits: &[(&str, &str)],
    out: &std::path::Path,
) -> std::path::PathBuf {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let program = format!("{:?}", root.join(command));
    let cases = format!("cases: {cases}");
    let mut all = vec![
        ("\"../examples/controllers/force_pi.py\"", program.as_str()),
        ("cases: 16", cases.as_str()),
    ];
    all.extend_from_slice(edits);
    edited_scenario("python_force_pi", &all, out)
}

/// A line of 20 mm at 20 mm/s, half a second after contact.
const LINE: (&str, &str) = (
    "evaluate_from: 1.0,",
    "evaluate_from: 1.0,\n        motion: (path: Line(direction: [-1.0, 0.0, 0.0], distance: 0.02), speed: 0.02, start: 0.5),",
);

/// A program of protocol version 1 runs a press as before, bit for bit, and on a task
/// with a path every case fails with the reason: the path is in version 2.
#[test]
fn a_version_1_program_presses_as_before_and_is_refused_a_path_with_the_reason() {
    let out = scratch("motion-v1");
    let (v1, v2) = (out.join("v1"), out.join("v2"));
    std::fs::create_dir_all(&v1).unwrap();
    std::fs::create_dir_all(&v2).unwrap();
    let old = python_force_pi("tests/controllers/force_pi_v1.py", 2, &[], &v1);
    let new = python_force_pi("examples/controllers/force_pi.py", 2, &[], &v2);
    let (code_old, rows_old, err) = run_scenario(&old, "python_force_pi", &v1, &[]);
    assert_eq!(code_old, 0, "{err}");
    let (code_new, rows_new, err) = run_scenario(&new, "python_force_pi", &v2, &[]);
    assert_eq!(code_new, 0, "{err}");
    for (a, b) in rows_old.iter().zip(&rows_new) {
        assert_eq!(a["force_rms"], b["force_rms"]);
        assert_eq!(a["final_force"], b["final_force"]);
    }
    let moving = python_force_pi("tests/controllers/force_pi_v1.py", 2, &[LINE], &v1);
    let (code, rows, err) = run_scenario(&moving, "python_force_pi", &v1, &[]);
    assert_eq!(code, 1, "{err}");
    for r in &rows {
        assert!(
            r["reasons"].contains(
                "the hello reply's protocol is 1, the testbench speaks 2 on this task: it has \
                 a path along the surface (task.motion)"
            ),
            "{}",
            r["reasons"]
        );
    }
    std::fs::remove_dir_all(&out).unwrap();
}

/// The Python example speaks version 2 and follows the path with its Cartesian spring,
/// damped relative to the path's velocity. It has no acceleration feed-forward, so in the
/// blends (at most 1.875 v / T_b = 0.19 m/s^2) the spring must accelerate the arm's few
/// kilograms of apparent mass: a few tenths of a millimetre behind, against the 20 mm a
/// program that ignored the path would lag. At rest again, without friction, it is on the
/// path's end.
#[test]
fn a_version_2_python_program_follows_a_path() {
    let out = scratch("motion-v2");
    let moving = python_force_pi("examples/controllers/force_pi.py", 2, &[LINE], &out);
    let (code, rows, err) = run_scenario(&moving, "python_force_pi", &out, &["--traces"]);
    assert!(code == 0 || code == 1, "{err}");
    for r in &rows {
        let peak = number(r, "path_peak");
        assert!(peak < 1e-3, "case {}: path_peak {peak} m", r["case"]);
        let case = r["case"].parse::<usize>().unwrap();
        let trace = csv_rows(&out.join(format!("python_force_pi/traces/case_{case:04}.csv")));
        let last = trace.last().unwrap();
        let (s, s_d) = (number(last, "s"), number(last, "s_d"));
        assert!((s_d - 0.02).abs() < 1e-12, "{s_d}");
        assert!((s - s_d).abs() < 1e-5, "case {case}: at {s} m of {s_d} m");
    }
    std::fs::remove_dir_all(&out).unwrap();
}

/// The edits that put `polishing_line` on one pad (3e4 N/m, 10 N s/m, mu 0.3), its tilt
/// replaced by `shape` (the `tilt` and `shape` fields of the surface).
fn pad(shape: &str) -> Vec<(&'static str, &str)> {
    vec![
        ("tilt: Uniform(-0.0349, 0.0349),", shape),
        ("friction: Uniform(0.2, 0.5),", "friction: Fixed(0.3),"),
        ("damping: Uniform(0.0, 20.0),", "damping: Fixed(10.0),"),
        (
            "stiffness: LogUniform(2e4, 4.5e4),",
            "stiffness: Fixed(3e4),",
        ),
    ]
}

/// `polishing_line` on a flat pad (3e4 N/m, 10 N s/m, mu 0.3) with a step of `height`
/// across the path 0.05 m from where the tool touches, at a physics step of `dt`: over
/// the crossing (0.04 to 0.07 m along the path) the largest departure from 10 N of the
/// simulated and of the predicted normal force, each averaged over a control period of
/// 1 ms (the corner's kink gives the light pad an impulse, a spike of one physics step
/// whose height grows as the step shrinks, while its effect over a period does not).
fn crossing(height: f64, dt: f64, dir: &std::path::Path) -> (f64, f64) {
    let shape = format!("tilt: Fixed(0.0), shape: Edge(height: {height}, at: 0.05),");
    let step = format!("duration: 4.0, dt: {dt},");
    let mut edits = pad(&shape);
    edits.push(("duration: 4.0,", step.as_str()));
    let file = edited_scenario("polishing_line", &edits, dir);
    let plan = Plan::new(testbench::scenario::load(&file).unwrap()).unwrap();
    let outcome = Case::new(&plan, 0)
        .simulate(true, &Watch::default(), None)
        .unwrap();
    assert!(outcome.ended.is_none());
    let rows = outcome.trace.unwrap().rows;
    let predicted = outcome.predicted_force.unwrap();
    let per_period = (1e-3 / dt).round() as usize;
    let paired: Vec<(f64, f64, f64)> = rows[predicted.first_row..]
        .iter()
        .zip(&predicted.force)
        .map(|(r, f)| (r.s, r.f_s, *f))
        .collect();
    let (mut simulated, mut prediction) = (0.0f64, 0.0f64);
    for period in paired.chunks(per_period) {
        if !(0.04..0.07).contains(&period[0].0) {
            continue;
        }
        let n = period.len() as f64;
        let sim = period.iter().map(|r| r.1).sum::<f64>() / n - 10.0;
        let pred = period.iter().map(|r| r.2).sum::<f64>() / n - 10.0;
        if sim.abs() > simulated.abs() {
            simulated = sim;
        }
        if pred.abs() > prediction.abs() {
            prediction = pred;
        }
    }
    (simulated, prediction)
}

/// A step in the pad across the path: the tool's sphere rolls over its corner, and the
/// surface under it rises (or falls) along the arc the linear prediction is given. The
/// largest departure of the force over the crossing matches the prediction's within 2%:
/// climbing at the scenario's step of 1 ms; falling at 1/8 ms, where the simulation has
/// converged on the landing (the sphere leaving the corner for the lower face, a kink of
/// its path that the 1 ms step crosses a step late: 20% more departure there, 10% at
/// 0.5 ms, 6% at 0.25 ms, 1.6% at 1/8 ms).
#[test]
fn a_step_across_the_path_moves_the_force_as_the_sphere_rolling_over_it_predicts() {
    let dir = scratch("motion-edge");
    for (height, dt) in [(2e-4, 1e-3), (-2e-4, 1.25e-4)] {
        let (simulated, predicted) = crossing(height, dt, &dir);
        println!("step {height} m at dt {dt} s: largest departure simulated {simulated:.4} N, predicted {predicted:.4} N");
        assert!(
            simulated.signum() == height.signum() && predicted.signum() == height.signum(),
            "{height}: {simulated} {predicted}"
        );
        // a step of 0.2 mm on 3e4 N/m is 6 N: the loop takes most of it
        assert!(
            predicted.abs() > 0.5 && predicted.abs() < 3.0,
            "{predicted}"
        );
        assert!(
            (simulated - predicted).abs() <= 0.02 * predicted.abs(),
            "{height}: simulated {simulated} N, predicted {predicted} N"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A convex cylinder under the path, its axis across it, the tool starting on its top:
/// the sphere's centre keeps `R + r` from the axis, so the surface falls away under it
/// as `s^2 / 2(R + r)`, faster the farther it goes, and the force falls behind. Over
/// 0.04 m at 50 mm/s on `polishing_line`'s pad, the simulated mean force error of the
/// cruise matches the prediction within 2% at radii of 0.3 m and 0.1 m (the error grows
/// as the curvature does), and the run's step check holds every verdict.
#[test]
fn a_cylinder_under_the_path_moves_the_force_as_its_curvature_predicts() {
    let dir = scratch("motion-cylinder");
    let mut errors = Vec::new();
    for radius in [0.3, 0.1] {
        let shape = format!("tilt: Fixed(0.0), shape: Cylinder(radius: {radius}),");
        let mut edits = pad(&shape);
        edits.extend([
            ("distance: 0.1)", "distance: 0.04)"),
            (
                "cases: 16, seed: 7, sampler: LatinHypercube",
                "cases: 1, seed: 7",
            ),
            // the mean error of the cruise, about 1.3 N and 3.5 N, is what is compared
            ("moving_force_error: 1.0,", "moving_force_error: 10.0,"),
            ("moving_force_rms: 1.0,", "moving_force_rms: 10.0,"),
        ]);
        let out = dir.join(format!("r{radius}"));
        std::fs::create_dir_all(&out).unwrap();
        let file = edited_scenario("polishing_line", &edits, &out);
        let (code, rows, err) = run_scenario(&file, "polishing_line", &out, &[]);
        assert_eq!(code, 0, "{err}");
        let simulated = number(&rows[0], "moving_force_error");
        let predicted = number(&rows[0], "predicted_moving_force_error");
        println!("cylinder of {radius} m: moving_force_error simulated {simulated} N, predicted {predicted} N");
        assert!(
            (simulated - predicted).abs() <= 0.02 * predicted,
            "{radius}: simulated {simulated} N, predicted {predicted} N"
        );
        errors.push(simulated);
    }
    assert!(errors[1] > 2.0 * errors[0], "{errors:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
