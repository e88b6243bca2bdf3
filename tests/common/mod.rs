//! Helpers shared by the integration tests that run the binary.

use std::process::Command;

#[allow(dead_code)] // not every test binary that includes this module needs it
pub mod rrd;

/// Runs `testbench` with `args`: exit code, stdout, stderr.
#[allow(dead_code)] // not every test binary that includes this module needs it
pub fn testbench(args: &[&str]) -> (i32, String, String) {
    testbench_with(args, &[])
}

/// [`testbench`] with `env` added to its environment.
pub fn testbench_with(args: &[&str], env: &[(&str, &str)]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_testbench"))
        .args(args)
        .envs(env.iter().copied())
        .output()
        .expect("run testbench");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// An empty scratch folder `testbench-<name>-<pid>` under the temporary directory.
#[allow(dead_code)] // not every test binary that includes this module needs it
pub fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("testbench-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The rows of a CSV file, each a map from its header's names to its values.
#[allow(dead_code)] // not every test binary that includes this module needs it
pub fn csv_rows(path: &std::path::Path) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().clone();
    r.records()
        .map(|row| {
            let row = row.unwrap();
            header
                .iter()
                .zip(row.iter())
                .map(|(h, v)| (h.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}

/// The rows of `cases.csv`, each a map from its header's names to its values.
pub type Rows = Vec<std::collections::HashMap<String, String>>;

/// `testbench run` of the scenario called `name` at `scenario` into `out`, quiet and
/// without the step check, `extra` arguments after: exit code, cases (none when no
/// `cases.csv` was written), stderr.
#[allow(dead_code)] // not every test binary that includes this module needs it
pub fn run_scenario(
    scenario: &std::path::Path,
    name: &str,
    out: &std::path::Path,
    extra: &[&str],
) -> (i32, Rows, String) {
    run_scenario_with(scenario, name, out, extra, &[])
}

/// [`run_scenario`] with `env` added to the testbench's environment.
#[allow(dead_code)] // not every test binary that includes this module needs it
pub fn run_scenario_with(
    scenario: &std::path::Path,
    name: &str,
    out: &std::path::Path,
    extra: &[&str],
    env: &[(&str, &str)],
) -> (i32, Rows, String) {
    let mut args = vec![
        "run",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--no-verify-step",
    ];
    args.extend_from_slice(extra);
    let (code, _, err) = testbench_with(&args, env);
    let cases = out.join(name).join("cases.csv");
    let rows = if cases.exists() {
        csv_rows(&cases)
    } else {
        Vec::new()
    };
    (code, rows, err)
}

/// The bundled `scenarios/<name>.ron` with each `(from, to)` of `edits` applied to its
/// text (each must apply), its planar arm's URDF made absolute, written into `out`.
#[allow(dead_code)] // not every test binary that includes this module needs it
pub fn edited_scenario(
    name: &str,
    edits: &[(&str, &str)],
    out: &std::path::Path,
) -> std::path::PathBuf {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut text = std::fs::read_to_string(root.join(format!("scenarios/{name}.ron"))).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "'{from}' is in {name}.ron");
        text = text.replace(from, to);
    }
    let urdf = root.join("assets/planar3.urdf");
    let text = text.replace("\"../assets/planar3.urdf\"", &format!("{urdf:?}"));
    let scenario = out.join(format!("{name}.ron"));
    std::fs::write(&scenario, text).unwrap();
    scenario
}

/// Runs case `case` of the bundled `scenarios/<name>.ron` with `edits` applied
/// ([`edited_scenario`]) in a scratch folder of its own, and gives back the last row of
/// its trace, as numbers.
#[allow(dead_code)] // not every test binary that includes this module needs it
pub fn rest_of_case(
    name: &str,
    edits: &[(&str, &str)],
    case: usize,
) -> std::collections::HashMap<String, f64> {
    static RUNS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let run = RUNS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let out = scratch(&format!("{name}-rest-{run}"));
    let scenario = edited_scenario(name, edits, &out);
    let (code, _, err) = testbench(&[
        "run",
        scenario.to_str().unwrap(),
        "--case",
        &case.to_string(),
        "--traces",
        "--no-verify-step",
        "--quiet",
        "--record",
        "None",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let trace = out.join(format!("{name}/case_{case:04}/traces/case_{case:04}.csv"));
    let last = csv_rows(&trace).pop().expect("a trace row");
    std::fs::remove_dir_all(&out).unwrap();
    last.into_iter()
        .map(|(k, v)| {
            let value = v.parse().unwrap_or_else(|_| panic!("{k}: {v}"));
            (k, value)
        })
        .collect()
}

/// A contact body out of the arm's reach: a plant in free space.
#[allow(dead_code)] // not every test binary that includes this module needs it
pub fn far_body() -> testbench::sim::ContactBodySpec {
    testbench::sim::ContactBodySpec {
        mass: 1.0,
        damping: 0.0,
        stiffness: 1e4,
        surface_point: [10.0, 10.0, -10.0],
        normal: [0.0, 0.0, 1.0],
        half_extents: [0.05, 0.05, 0.02],
        friction: 0.0,
        face: Default::default(),
    }
}

/// Scenario `name` written into `out`: `cases` cases of the planar arm (`arm` added to its
/// section) with `controller` and `task` on a stiff, light body 3 cm below the tool,
/// judged on force_rms 1 N.
#[allow(dead_code)] // not every test binary that includes this module needs it
pub fn planar_scenario(
    out: &std::path::Path,
    name: &str,
    arm: &str,
    controller: &str,
    task: &str,
    cases: usize,
) -> std::path::PathBuf {
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/planar3.urdf");
    let scenario = out.join(format!("{name}.ron"));
    std::fs::write(
        &scenario,
        format!(
            r#"Scenario(
    name: "{name}",
    arm: (urdf: {urdf:?}, end_effector: "ee", q0: [-0.3, 1.2, 0.6707963267948966], {arm}),
    environment: (stiffness: 1e5, damping: 0.0, mass: 0.1, surface: (gap: 0.03)),
    controller: {controller},
    task: {task},
    monte_carlo: (cases: {cases}, seed: 1),
    thresholds: (force_rms: 1.0),
)"#
        ),
    )
    .unwrap();
    scenario
}

/// The columns of `cases.csv` that two runs of one law on the same environments share:
/// the environment, the metrics and the margin.
#[allow(dead_code)] // not every test binary that includes this module needs it
pub const CASE_METRICS: [&str; 9] = [
    "stiffness",
    "first_contact",
    "force_rms",
    "force_peak",
    "overshoot",
    "steady_state",
    "settle_time",
    "final_force",
    "margin",
];

/// `scenarios/python_force_pi.ron` named `name`, its `controller: External(...)` replaced
/// by `controller` (a whole `controller: ...,` entry), in `dir/<name>/` ([`edited_scenario`]).
#[allow(dead_code)] // not every test binary that includes this module needs it
pub fn python_force_pi_with(
    dir: &std::path::Path,
    name: &str,
    controller: &str,
) -> std::path::PathBuf {
    const EXTERNAL: &str = r#"controller: External(
        command: ["python3", "../examples/controllers/force_pi.py"],
        control_rate: 1000.0,
    ),"#;
    let sub = dir.join(name);
    std::fs::create_dir_all(&sub).unwrap();
    let named = format!("name: \"{name}\"");
    edited_scenario(
        "python_force_pi",
        &[
            (EXTERNAL, controller),
            ("name: \"python_force_pi\"", &named),
        ],
        &sub,
    )
}
