//! A controller as an FMI 2.0 co-simulation FMU: examples/fmu/force_pi.c, built here
//! with the system's C compiler, against examples/controllers/force_pi.py (the same law
//! over the protocol), with its faults isolated, its bad files refused at load, and
//! (ignored, needs fmpy) its steps against an independent importer's.

mod common;

use common::{
    csv_rows, edited_scenario, python_force_pi_with, run_scenario, run_scenario_with, scratch,
    testbench, testbench_with, CASE_METRICS as METRICS,
};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// force_pi.fmu built into `dir` by examples/fmu/build.py.
fn build_fmu(dir: &Path) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = std::process::Command::new("python3")
        .arg(root.join("examples/fmu/build.py"))
        .arg(dir)
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    dir.join("force_pi.fmu")
}

/// python_force_pi's scenario with the FMU at `fmu` as its controller, `extra` written
/// into its `Fmu(...)`, in `dir/<name>/`.
fn fmu_scenario(dir: &Path, name: &str, fmu: &Path, extra: &str) -> PathBuf {
    let controller = format!(
        r#"controller: Fmu(
        path: {fmu:?},
        inputs: {{"wrench": "wrench", "depth": "reference[0]", "f_d": "reference[3]",
                 "contact_time": "reference[4]", "p": "tool_position", "R": "tool_rotation",
                 "v": "tool_twist", "J": "jacobian", "bias": "bias"}},
        outputs: ["tau"],
        control_rate: 1000.0,
        {extra}
    ),"#
    );
    python_force_pi_with(dir, name, &controller)
}

#[test]
fn the_fmu_gives_the_python_programs_metrics_isolated_and_in_process() {
    let d = scratch("fmu-same");
    let fmu = build_fmu(&d.join("build"));
    let program = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/controllers/force_pi.py");
    let python = edited_scenario(
        "python_force_pi",
        &[(
            "\"../examples/controllers/force_pi.py\"",
            &format!("{program:?}"),
        )],
        &d,
    );
    let (code, want, err) = run_scenario(
        &python,
        "python_force_pi",
        &d.join("out"),
        &["--cases", "4"],
    );
    assert_eq!(code, 0, "{err}");
    for (name, extra, threads) in [
        ("isolated", "", "2"),
        ("in_process", "isolated: false,", "2"),
        // one host for the four cases one after another (a case a world, as a case
        // timeout makes them), its fmi2Reset refused: instantiated anew each time
        (
            "reset_refused",
            r#"parameters: {"refuse_reset": 1.0},"#,
            "1",
        ),
    ] {
        let s = fmu_scenario(&d, name, &fmu, extra);
        let args = [
            "--cases",
            "4",
            "--threads",
            threads,
            "--case-timeout",
            "600",
        ];
        let (code, got, err) = run_scenario(&s, name, &d.join("out"), &args);
        assert_eq!(code, 0, "{name}: {err}");
        assert_eq!(got.len(), 4);
        for (g, w) in got.iter().zip(&want) {
            for m in METRICS {
                assert_eq!(
                    g[m], w[m],
                    "{name} case {}: {m} against the program's",
                    g["case"]
                );
            }
        }
    }
}

#[test]
fn a_crashing_fmu_and_an_erroring_fmu_fail_only_their_cases() {
    let d = scratch("fmu-faults");
    let fmu = build_fmu(&d.join("build"));
    let sound = fmu_scenario(&d, "sound", &fmu, "");
    let (_, want, _) = run_scenario(&sound, "sound", &d.join("out"), &[]);
    // a fault once the sensed force passes 30 N: at the impact on the stiffest surfaces
    for (name, extra, reason) in [
        (
            "crash",
            r#"parameters: {"fault": 1.0, "fault_force": 30.0},"#,
            "killed by signal 6",
        ),
        (
            "error",
            r#"parameters: {"fault": 2.0, "fault_force": 30.0},"#,
            "its stderr ends: the FMU's fmi2DoStep returned fmi2Error at t = ",
        ),
        (
            "error_in_process",
            r#"parameters: {"fault": 2.0, "fault_force": 30.0}, isolated: false,"#,
            "controller failed at t = ",
        ),
    ] {
        let s = fmu_scenario(&d, name, &fmu, extra);
        let (code, got, err) = run_scenario(&s, name, &d.join("out"), &[]);
        assert_eq!(code, 1, "{name}: {err}");
        let failed: Vec<_> = got.iter().filter(|r| r["pass"] == "false").collect();
        assert!(
            !failed.is_empty() && failed.len() < got.len(),
            "{name}: some cases and not all fail: {} of {}",
            failed.len(),
            got.len()
        );
        for (g, w) in got.iter().zip(&want) {
            if g["pass"] == "false" {
                assert!(g["reasons"].contains(reason), "{name}: {}", g["reasons"]);
                assert!(g["reasons"].contains("fmi2Error") || name == "crash");
            } else {
                for m in METRICS {
                    assert_eq!(
                        g[m], w[m],
                        "{name} case {}: {m} as the sound FMU's",
                        g["case"]
                    );
                }
            }
        }
    }
}

/// An FMU parameter given a distribution is a Monte-Carlo parameter: drawn per case,
/// written in cases.csv, and set in each case as if it had been written fixed at the
/// drawn value (the same metrics, bit for bit, isolated and in process: the host reads
/// the drawn values exactly); a grid is crossed with the scenario's.
#[test]
fn an_fmu_parameter_drawn_per_case_is_set_in_each_case() {
    let d = scratch("fmu-random-parameter");
    let fmu = build_fmu(&d.join("build"));
    let drawn = r#"parameters: {"KI": Uniform(1.0, 8.0)},"#;
    let s = fmu_scenario(&d, "drawn", &fmu, drawn);
    let (code, got, err) = run_scenario(&s, "drawn", &d.join("out"), &["--cases", "3"]);
    assert_eq!(code, 0, "{err}");
    let ki: Vec<f64> = got
        .iter()
        .map(|r| r["controller.KI"].parse().unwrap())
        .collect();
    assert!(ki.iter().all(|k| (1.0..=8.0).contains(k)), "{ki:?}");
    assert!(ki[0] != ki[1] && ki[1] != ki[2], "drawn per case: {ki:?}");
    let in_process = format!("{drawn} isolated: false,");
    let s = fmu_scenario(&d, "drawn_in_process", &fmu, &in_process);
    let (code, here, err) = run_scenario(&s, "drawn_in_process", &d.join("out"), &["--cases", "3"]);
    assert_eq!(code, 0, "{err}");
    for (case, row) in got.iter().enumerate() {
        assert_eq!(here[case]["controller.KI"], row["controller.KI"]);
        // the case alone: its stiffness and KI written fixed
        let name = format!("fixed_{case}");
        let ki = format!(r#"parameters: {{"KI": {}}},"#, row["controller.KI"]);
        let fixed = fmu_scenario(&d, &name, &fmu, &ki);
        let text = std::fs::read_to_string(&fixed).unwrap();
        let stiffness = format!("stiffness: {},", row["stiffness"]);
        let text = text.replace("stiffness: LogUniform(3e4, 1e6),", &stiffness);
        std::fs::write(&fixed, text).unwrap();
        let (code, alone, err) = run_scenario(&fixed, &name, &d.join("out"), &["--cases", "1"]);
        assert_eq!(code, 0, "{err}");
        assert_eq!(alone[0]["stiffness"], row["stiffness"]);
        for m in METRICS {
            assert_eq!(
                here[case][m], row[m],
                "case {case}: {m} in process and isolated"
            );
            assert_eq!(
                alone[0][m], row[m],
                "case {case}: {m}, KI = {}",
                row["controller.KI"]
            );
        }
    }
    assert_ne!(
        got[0]["force_rms"], got[1]["force_rms"],
        "KI changes the loop"
    );
    // a Latin hypercube of 4 cases puts one KI in each quarter of its range
    let s = fmu_scenario(&d, "latin", &fmu, drawn);
    let text = std::fs::read_to_string(&s).unwrap();
    let latin = "monte_carlo: (cases: 4, seed: 7, sampler: LatinHypercube),";
    std::fs::write(
        &s,
        text.replace("monte_carlo: (cases: 16, seed: 7),", latin),
    )
    .unwrap();
    let (code, rows, err) = run_scenario(&s, "latin", &d.join("out"), &[]);
    assert_eq!(code, 0, "{err}");
    let mut quarters: Vec<usize> = (rows.iter())
        .map(|r| ((r["controller.KI"].parse::<f64>().unwrap() - 1.0) / 7.0 * 4.0) as usize)
        .collect();
    quarters.sort();
    assert_eq!(quarters, [0, 1, 2, 3], "{rows:?}");
    // a grid of KI crossed with a grid of stiffness: the full factorial, KI slowest, each
    // case as the fixed scenario of its pair; under Sobol, each grid cell takes the
    // design's points in turn
    let grid = r#"parameters: {"KI": Grid([2.0, 6.0])},"#;
    let s = fmu_scenario(&d, "grid", &fmu, grid);
    let text = std::fs::read_to_string(&s).unwrap();
    let text = (text.replace(
        "stiffness: LogUniform(3e4, 1e6),",
        "stiffness: Grid([3e4, 3e5]),",
    ))
    .replace(
        "monte_carlo: (cases: 16, seed: 7),",
        "monte_carlo: (seed: 7),",
    );
    std::fs::write(&s, &text).unwrap();
    let (code, listed, err) = testbench(&["check", s.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let line = listed
        .lines()
        .find(|l| l.trim_start().starts_with("controller.KI"));
    assert_eq!(
        line.map(|l| l.split_whitespace().collect::<Vec<_>>()),
        Some(vec!["controller.KI", "Grid([2.0,", "6.0])"]),
        "check lists the controller's parameters: {listed}"
    );
    assert!(listed.contains("4 cases"), "{listed}");
    let (code, rows, err) = run_scenario(&s, "grid", &d.join("out"), &[]);
    assert_eq!(code, 0, "{err}");
    let pairs: Vec<(&str, &str)> = (rows.iter())
        .map(|r| (r["stiffness"].as_str(), r["controller.KI"].as_str()))
        .collect();
    assert_eq!(
        pairs,
        [
            ("30000", "2"),
            ("300000", "2"),
            ("30000", "6"),
            ("300000", "6")
        ]
    );
    assert_ne!(
        rows[0]["force_rms"], rows[2]["force_rms"],
        "KI changes the loop"
    );
    let fixed = s.with_file_name("grid_fixed.ron");
    let one = text
        .replace("stiffness: Grid([3e4, 3e5]),", "stiffness: 3e5,")
        .replace(grid, r#"parameters: {"KI": 6.0},"#);
    std::fs::write(&fixed, one).unwrap();
    let (code, alone, err) = run_scenario(&fixed, "grid", &d.join("fixed"), &[]);
    assert_eq!(code, 0, "{err}");
    for m in METRICS {
        assert_eq!(
            alone[0][m], rows[3][m],
            "{m} of (3e5, 6) against the fixed scenario"
        );
    }
    let sobol = (text.replace(
        "stiffness: Grid([3e4, 3e5]),",
        "stiffness: LogUniform(3e4, 1e6),",
    ))
    .replace(
        "monte_carlo: (seed: 7),",
        "monte_carlo: (cases: 4, seed: 7, sampler: Sobol),",
    );
    std::fs::write(&s, sobol).unwrap();
    let (code, rows, err) = run_scenario(&s, "grid", &d.join("sobol"), &[]);
    assert_eq!(code, 0, "{err}");
    let ki: Vec<&str> = rows.iter().map(|r| r["controller.KI"].as_str()).collect();
    assert_eq!(ki, ["2", "6", "2", "6"]);
    assert_eq!(
        rows[0]["stiffness"], rows[1]["stiffness"],
        "point 0 in both cells"
    );
    assert_ne!(rows[0]["stiffness"], rows[2]["stiffness"], "point 1 next");
}

/// The search searches an FMU's drawn parameters as it does the environment's: a
/// negative integral gain fails, and the counterexample fixes KI where it failed.
#[test]
fn the_search_searches_an_fmu_parameter() {
    let d = scratch("fmu-search-parameter");
    let fmu = build_fmu(&d.join("build"));
    let s = fmu_scenario(
        &d,
        "gain",
        &fmu,
        r#"parameters: {"KI": Uniform(-2.0, 8.0)},"#,
    );
    let out = d.join("out");
    let (code, stdout, err) = testbench(&[
        "search",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{stdout}{err}");
    assert!(stdout.contains("controller.KI"), "{stdout}");
    assert!(
        stdout.contains("reproduces the failure with the same metrics"),
        "{stdout}"
    );
    let search = out.join("gain/search");
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(search.join("search.json")).unwrap()).unwrap();
    let i = report["counterexample"]["candidate"].as_u64().unwrap() as usize;
    let found = &csv_rows(&search.join("candidates.csv"))[i];
    let ki: f64 = found["controller.KI"].parse().unwrap();
    assert!(ki < 0.0, "a negative gain fails: {found:?}");
    let counterexample = std::fs::read_to_string(search.join("counterexample.ron")).unwrap();
    assert!(
        counterexample.contains(&format!("\"KI\": Fixed({ki})")),
        "{counterexample}"
    );
}

/// A copy of the zip at `from` at `to`, each entry passed through `edit` (name and
/// bytes in, `None` to leave it out).
fn rezip(from: &Path, to: &Path, edit: impl Fn(&str, Vec<u8>) -> Option<(String, Vec<u8>)>) {
    let mut a = zip::ZipArchive::new(std::fs::File::open(from).unwrap()).unwrap();
    let mut w = zip::ZipWriter::new(std::fs::File::create(to).unwrap());
    for i in 0..a.len() {
        let mut f = a.by_index(i).unwrap();
        let name = f.name().unwrap().to_string();
        let mut bytes = Vec::new();
        f.read_to_end(&mut bytes).unwrap();
        if let Some((name, bytes)) = edit(&name, bytes) {
            let o = zip::write::SimpleFileOptions::default()
                .compression_method(zip::CompressionMethod::Stored);
            w.start_file(name, o).unwrap();
            w.write_all(&bytes).unwrap();
        }
    }
    w.finish().unwrap();
}

fn with_description(from: &Path, to: &Path, (old, new): (&str, &str)) {
    rezip(from, to, |name, bytes| {
        if name != "modelDescription.xml" {
            return Some((name.to_string(), bytes));
        }
        let xml = String::from_utf8(bytes).unwrap();
        assert!(xml.contains(old), "{old}");
        Some((name.to_string(), xml.replace(old, new).into_bytes()))
    });
}

#[test]
fn bad_fmus_and_bad_wirings_are_refused_at_load_naming_the_file_and_the_variable() {
    let d = scratch("fmu-bad");
    let fmu = build_fmu(&d.join("build"));
    let bad = |name: &str| d.join(format!("{name}.fmu"));
    with_description(
        &fmu,
        &bad("model_exchange"),
        (
            r#"<CoSimulation modelIdentifier="force_pi""#,
            r#"<ModelExchange modelIdentifier="force_pi""#,
        ),
    );
    with_description(
        &fmu,
        &bad("once"),
        (
            r#"canBeInstantiatedOnlyOncePerProcess="false""#,
            r#"canBeInstantiatedOnlyOncePerProcess="true""#,
        ),
    );
    rezip(&fmu, &bad("windows"), |name, bytes| {
        Some((
            name.replace("linux64/force_pi.so", "win64/force_pi.dll"),
            bytes,
        ))
    });
    let bytes = std::fs::read(&fmu).unwrap();
    std::fs::write(bad("corrupt"), &bytes[..bytes.len() / 2]).unwrap();
    let good_wiring = "";
    for (name, file, extra, field, expected) in [
        (
            "model_exchange",
            bad("model_exchange"),
            good_wiring,
            "controller.path",
            "model-exchange FMU only",
        ),
        (
            "once",
            bad("once"),
            good_wiring,
            "controller.path",
            "canBeInstantiatedOnlyOncePerProcess",
        ),
        (
            "windows",
            bad("windows"),
            good_wiring,
            "controller.path",
            "no binary for this platform (binaries/linux64/force_pi.so); it has win64",
        ),
        (
            "corrupt",
            bad("corrupt"),
            good_wiring,
            "controller.path",
            "the zip archive cannot be read",
        ),
        (
            "missing",
            d.join("nowhere.fmu"),
            good_wiring,
            "controller.path",
            "nowhere.fmu",
        ),
        (
            "no_variable",
            fmu.clone(),
            r#"parameters: {"Ki": 4.0},"#,
            "controller.parameters.Ki",
            "no variable \"Ki\" (did you mean \"KI\"?)",
        ),
        (
            "causality",
            fmu.clone(),
            r#"parameters: {"integral": 1.0},"#,
            "controller.parameters.integral",
            "\"integral\" is an output, not a parameter",
        ),
    ] {
        let s = fmu_scenario(&d, name, &file, extra);
        let (code, _, err) = testbench(&["check", s.to_str().unwrap()]);
        assert_eq!(code, 2, "{name}: {err}");
        let fmu_name = file.file_name().unwrap().to_str().unwrap();
        for part in [s.to_str().unwrap(), field, expected, fmu_name] {
            assert!(err.contains(part), "{name}: '{part}' in {err}");
        }
        assert!(
            err.contains(&format!("{}:", s.display())) && err.lines().count() <= 3,
            "{name}: one message with its line: {err}"
        );
        // a parameter's error is at its entry's line
        if let Some(key) = field.strip_prefix("controller.parameters.") {
            let text = std::fs::read_to_string(&s).unwrap();
            let quoted = format!("{key:?}");
            let line = text.lines().position(|l| l.contains(&quoted)).unwrap() + 1;
            let at = format!("{}:{line}:", s.display());
            assert!(err.contains(&at), "{name}: at {at}: {err}");
        }
    }
    // outputs that are not the command's size, and an input wired to no field
    let s = fmu_scenario(&d, "outputs", &fmu, "");
    let text = std::fs::read_to_string(&s).unwrap();
    std::fs::write(
        &s,
        text.replace(r#"outputs: ["tau"]"#, r#"outputs: ["tau[1]", "tau[2]"]"#),
    )
    .unwrap();
    let (code, _, err) = testbench(&["check", s.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("controller.outputs")
            && err.contains("2 values (tau[1], tau[2]) for the arm's 3 joints"),
        "{err}"
    );
    let s = fmu_scenario(&d, "inputs", &fmu, "");
    let text = std::fs::read_to_string(&s).unwrap();
    std::fs::write(
        &s,
        text.replace(r#""f_d": "reference[3]""#, r#""f_d": "force[3]""#),
    )
    .unwrap();
    let (code, _, err) = testbench(&["check", s.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("controller.inputs.f_d")
            && err.contains("\"f_d\": \"force[3]\": the observation has no field \"force\""),
        "{err}"
    );
}

/// The python with fmpy (`FMPY_PYTHON`, or `python3`).
fn fmpy_python() -> String {
    std::env::var("FMPY_PYTHON").unwrap_or_else(|_| "python3".into())
}

#[test]
#[ignore = "needs fmpy: FMPY_PYTHON=<a python with fmpy> (.ci/run installs it)"]
fn the_testbench_steps_the_fmu_as_fmpy_does() {
    use std::collections::BTreeMap;
    use std::sync::Arc;
    use testbench::control::external::observation_layout;
    use testbench::control::fmu::{Binding, FmuConfig, Stepper, Unpacked};
    let d = scratch("fmu-fmpy");
    let fmu = build_fmu(&d.join("build"));
    let unpacked = Unpacked::open(&fmu).unwrap();
    let inputs: BTreeMap<String, String> = [
        ("wrench", "wrench"),
        ("depth", "reference[0]"),
        ("f_d", "reference[3]"),
        ("contact_time", "reference[4]"),
        ("p", "tool_position"),
        ("R", "tool_rotation"),
        ("v", "tool_twist"),
        ("J", "jacobian"),
        ("bias", "bias"),
    ]
    .iter()
    .map(|(a, b)| (a.to_string(), b.to_string()))
    .collect();
    // KI fixed at 7.5, DN as if drawn per case, this case's 35
    let parameters = ["KI".to_string(), "DN".to_string()];
    let layout = observation_layout(3, false);
    let wiring = (&inputs, &["tau".to_string()][..], &parameters[..]);
    let binding = Binding::new(&unpacked.description, wiring, &layout, 3).unwrap();
    let name = |vr: &u32| {
        let v = unpacked.description.variables.iter();
        v.clone()
            .find(|v| v.value_reference == *vr)
            .unwrap()
            .name
            .clone()
    };
    let in_names: Vec<String> = binding.inputs.iter().map(name).collect();
    let out_names: Vec<String> = binding.outputs.iter().map(name).collect();
    let refs = binding.sources.clone();
    let mut stepper = Stepper::new(Arc::new(FmuConfig::new(Arc::new(unpacked), binding))).unwrap();
    let period = 1e-3;
    stepper
        .reset(period, &[("DN".into(), 35.0), ("KI".into(), 7.5)])
        .unwrap();
    let width: usize = layout.iter().map(|(_, n)| n).sum();
    let before = layout.iter().take_while(|(f, _)| *f != "reference");
    let contact = before.map(|(_, n)| n).sum::<usize>() + 4;
    let (mut u, mut y) = (in_names.join(","), out_names.join(","));
    for k in 0..3000 {
        let t = k as f64 * period;
        // smooth, distinct signals; contact from 1 s on (the contact clock NaN before)
        let mut obs: Vec<f64> = (0..width)
            .map(|i| (0.5 + 0.1 * i as f64) * (t * (1.0 + 0.37 * i as f64)).sin() + 0.01 * i as f64)
            .collect();
        obs[contact] = if t < 1.0 { f64::NAN } else { t - 1.0 };
        let out = stepper.step(&obs).unwrap().to_vec();
        let set: Vec<String> = refs.iter().map(|&i| format!("{:e}", obs[i])).collect();
        u += &format!("\n{}", set.join(","));
        y += &format!(
            "\n{}",
            out.iter()
                .map(|v| format!("{v:e}"))
                .collect::<Vec<_>>()
                .join(",")
        );
    }
    std::fs::write(d.join("inputs.csv"), u).unwrap();
    std::fs::write(d.join("outputs.csv"), y).unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = std::process::Command::new(fmpy_python())
        .arg(root.join("tests/fmu/replay.py"))
        .args([
            fmu.as_os_str(),
            d.join("inputs.csv").as_os_str(),
            d.join("outputs.csv").as_os_str(),
        ])
        .args(["0.001", "KI=7.5", "DN=35.0"])
        .output()
        .expect("python runs");
    let said =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{said}");
    assert!(
        said.contains("3000 steps, 4 outputs: 0 values differ"),
        "{said}"
    );
}

/// The python with PythonFMU (`PYTHONFMU_PYTHON`, or `python3`).
fn pythonfmu_python() -> String {
    std::env::var("PYTHONFMU_PYTHON").unwrap_or_else(|_| "python3".into())
}

/// An FMU another tool exported: tests/fmu/force_pi_slave.py, force_pi.c's law built by
/// PythonFMU (its own binary and model description). Without a Python interpreter in the
/// process it cannot load, and each case says how to give it one; with Python's library
/// preloaded, its metrics are the C FMU's bit for bit.
#[test]
#[ignore = "needs PythonFMU: PYTHONFMU_PYTHON=<a python with pythonfmu> (.ci/run installs it)"]
fn an_fmu_exported_by_pythonfmu_gives_the_c_fmus_metrics() {
    let d = scratch("fmu-pythonfmu");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let python = pythonfmu_python();
    let out = std::process::Command::new(&python)
        .args(["-m", "pythonfmu", "build", "-f"])
        .arg(root.join("tests/fmu/force_pi_slave.py"))
        .arg("-d")
        .arg(&d)
        .output()
        .expect("python runs");
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "pythonfmu build: {said}");
    let exported = d.join("ForcePI.fmu"); // named after the class
    assert!(exported.is_file(), "{said}");
    let library = std::process::Command::new(&python)
        .args(["-c", "import sysconfig as s; print(s.get_config_var('LIBDIR') + '/' + s.get_config_var('LDLIBRARY'))"])
        .output()
        .expect("python runs");
    let library = String::from_utf8(library.stdout)
        .unwrap()
        .trim()
        .to_string();
    assert!(
        library.ends_with(".so") || library.contains(".so."),
        "a shared libpython: {library}"
    );
    let out = d.join("out");
    let c = fmu_scenario(&d, "c", &build_fmu(&d.join("build")), "");
    let (code, want, err) = run_scenario(&c, "c", &out, &["--cases", "4"]);
    assert_eq!(code, 0, "{err}");
    let s = fmu_scenario(&d, "pythonfmu", &exported, "");
    let (code, got, err) = run_scenario(&s, "pythonfmu", &out, &["--cases", "2"]);
    assert_eq!(code, 1, "{err}");
    for g in &got {
        let reasons = &g["reasons"];
        assert!(reasons.contains("undefined symbol: _Py"), "{reasons}");
        assert!(reasons.contains("LD_PRELOAD"), "{reasons}");
    }
    let preload = [("LD_PRELOAD", library.as_str())];
    let (code, got, err) = run_scenario_with(&s, "pythonfmu", &out, &["--cases", "4"], &preload);
    assert_eq!(code, 0, "{err}");
    assert_eq!(got.len(), 4);
    for (g, w) in got.iter().zip(&want) {
        for m in METRICS {
            assert_eq!(g[m], w[m], "case {}: {m} against the C FMU's", g["case"]);
        }
    }
}

/// A run killed outright leaves its unpacked FMU behind; the next load of an FMU removes
/// it, and never the folder of a run still going (each holds a lock while its run lives).
#[test]
fn a_killed_runs_unpacked_fmu_is_removed_and_a_live_runs_is_kept() {
    use std::process::{Command, Stdio};
    let d = scratch("fmu-killed");
    let fmu = build_fmu(&d.join("build"));
    let s = fmu_scenario(&d, "killed", &fmu, "");
    let temp = d.join("tmp");
    std::fs::create_dir_all(&temp).unwrap();
    let folders = || -> Vec<PathBuf> {
        let mut f: Vec<PathBuf> = (std::fs::read_dir(&temp).unwrap())
            .map(|e| e.unwrap().path())
            .filter(|p| {
                p.file_name()
                    .unwrap()
                    .to_string_lossy()
                    .starts_with("testbench-fmu-")
            })
            .collect();
        f.sort();
        f
    };
    // a long run, one case at a time: it has unpacked the FMU when it says its cases
    // start (its stderr is kept open, unread after that line, while it runs)
    #[allow(clippy::zombie_processes)] // the child is the caller's to kill and wait for
    let start = || {
        use std::io::BufRead;
        let before = folders();
        let out = d.join("out");
        let mut child = Command::new(env!("CARGO_BIN_EXE_testbench"))
            .args(["run", s.to_str().unwrap(), "--record", "None"])
            .args([
                "--cases",
                "400",
                "--threads",
                "1",
                "--out",
                out.to_str().unwrap(),
            ])
            .env("TMPDIR", &temp)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut said = std::io::BufReader::new(child.stderr.take().unwrap());
        let mut line = String::new();
        while !line.contains("(Ctrl-C stops") {
            line.clear();
            if said.read_line(&mut line).unwrap() == 0 {
                child.wait().unwrap();
                panic!("the run ended before its cases started");
            }
        }
        let new: Vec<PathBuf> = (folders().into_iter())
            .filter(|f| !before.contains(f))
            .collect();
        assert_eq!(new.len(), 1, "one folder unpacked: {new:?}");
        assert!(new[0].join(".testbench-lock").exists());
        (child, new[0].clone(), said)
    };
    let check = || {
        let temp = temp.to_str().unwrap();
        let (code, _, err) = testbench_with(&["check", s.to_str().unwrap()], &[("TMPDIR", temp)]);
        assert_eq!(code, 0, "{err}");
    };
    let (mut killed, left, _) = start();
    killed.kill().unwrap();
    killed.wait().unwrap();
    assert_eq!(folders(), [left], "a killed run leaves its folder");
    let (mut live, kept, _said) = start();
    assert_eq!(
        folders().len(),
        1,
        "the second run removed the first's: {:?}",
        folders()
    );
    check();
    assert_eq!(folders(), [kept], "a live run's folder stays");
    live.kill().unwrap();
    live.wait().unwrap();
    check();
    assert_eq!(
        folders(),
        Vec::<PathBuf>::new(),
        "and goes once its run has ended"
    );
}
