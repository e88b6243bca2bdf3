//! The margin and the search, through the binary and the library: the margin's sign is
//! the verdict's on every bundled scenario's every case, it crosses zero where a sweep
//! crosses a pass/fail boundary, the search finds the narrow scenario's failure and its
//! counterexample reproduces it, and it finds none inside the W2 set where the theory
//! guarantees there is none.

mod common;

use common::{csv_rows, edited_scenario, run_scenario, scratch, testbench};
use std::path::Path;
use testbench::run::{Parameter, Plan};

fn number(row: &std::collections::HashMap<String, String>, key: &str) -> f64 {
    row[key]
        .parse()
        .unwrap_or_else(|_| panic!("{key} = {}", row[key]))
}

/// Every case of every bundled scenario's reference run: margin >= 0 exactly when it
/// passed.
#[test]
fn the_margins_sign_is_the_verdict_on_every_bundled_case() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference");
    let mut cases = 0;
    for dir in std::fs::read_dir(&root).unwrap() {
        let file = dir.unwrap().path().join("cases.csv");
        if !file.exists() {
            continue;
        }
        for row in csv_rows(&file) {
            let (margin, pass) = (number(&row, "margin"), row["pass"] == "true");
            assert_eq!(
                margin >= 0.0,
                pass,
                "{}: case {}: margin {margin}",
                file.display(),
                row["case"]
            );
            cases += 1;
        }
    }
    assert!(cases > 100, "{cases} cases read");
}

/// stiffness_sweep_wide's soft end fails its settling time: a sweep across it crosses
/// zero between the same two stiffnesses as the verdict, and by little on either side.
#[test]
fn the_margin_crosses_zero_where_a_sweep_crosses_the_boundary() {
    let dir = scratch("margin-sweep");
    let scenario = edited_scenario(
        "stiffness_sweep_wide",
        &[
            (
                "LogUniform(1e4, 1e6)",
                "Sweep(lo: 1.8e4, hi: 3e4, n: 7, log: true)",
            ),
            (
                "monte_carlo: (cases: 64, seed: 7)",
                "monte_carlo: (seed: 7)",
            ),
        ],
        &dir,
    );
    let out = dir.join("out");
    let (code, rows, err) = run_scenario(&scenario, "stiffness_sweep_wide", &out, &[]);
    assert_eq!(code, 1, "{err}");
    let margins: Vec<f64> = rows.iter().map(|r| number(r, "margin")).collect();
    let flips: Vec<usize> = (1..rows.len())
        .filter(|&i| rows[i - 1]["pass"] != rows[i]["pass"])
        .collect();
    assert_eq!(flips.len(), 1, "one boundary in the sweep: {margins:?}");
    assert!(
        margins.windows(2).all(|w| w[0] < w[1]),
        "stiffer settles faster: {margins:?}"
    );
    let i = flips[0];
    assert!(margins[i - 1] < 0.0 && margins[i] >= 0.0, "{margins:?}");
    // 9% apart in stiffness, the margins either side are a small part of the range
    assert!(margins[i - 1] > -0.2 && margins[i] < 0.2, "{margins:?}");
}

/// The narrow scenario: found within the default budget; its counterexample, run by
/// `testbench run`, fails with the candidate's metrics.
#[test]
fn the_search_finds_the_narrow_failure_and_its_counterexample_reproduces_it() {
    let dir = scratch("search-narrow");
    let out = dir.join("out");
    let (code, stdout, err) = testbench(&[
        "search",
        "scenarios/narrow_failure.ron",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{stdout}{err}");
    assert!(stdout.contains("FAILING ENVIRONMENT"), "{stdout}");
    assert!(
        stdout.contains("reproduces the failure with the same metrics"),
        "{stdout}"
    );
    let search = out.join("narrow_failure/search");
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(search.join("search.json")).unwrap()).unwrap();
    assert_eq!(report["found"], true);
    let i = report["counterexample"]["candidate"].as_u64().unwrap() as usize;
    let candidates = csv_rows(&search.join("candidates.csv"));
    assert_eq!(
        candidates.len(),
        report["simulations"].as_u64().unwrap() as usize
    );
    let found = &candidates[i];
    assert_eq!(found["pass"], "false");
    assert!(
        number(found, "stiffness") < 2.4e4,
        "the soft end fails: {found:?}"
    );
    // run by hand, from another folder: the file names its own folder
    let again = dir.join("again");
    let (code, _, err) = testbench(&[
        "run",
        search.join("counterexample.ron").to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 1, "{err}");
    let rows = csv_rows(&again.join("narrow_failure_counterexample/cases.csv"));
    assert_eq!(rows.len(), 1);
    for key in [
        "stiffness",
        "damping",
        "force_rms",
        "settle_time",
        "steady_state",
        "margin",
        "reasons",
    ] {
        assert_eq!(rows[0][key], found[key], "{key}");
    }
    assert!(search.join("plots/search.png").exists());
    assert!(search
        .join("narrow_failure_counterexample/recording.rrd")
        .exists());
}

/// An External controller is searched like any: python_sensor_bias's failing sensors
/// (|bias| > 0.2 N, 0.43% of them) are found, and its counterexample reproduces the
/// failure through the same program.
#[test]
fn the_search_finds_an_external_programs_failure() {
    let dir = scratch("search-external");
    let out = dir.join("out");
    let (code, stdout, err) = testbench(&[
        "search",
        "scenarios/python_sensor_bias.ron",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{stdout}{err}");
    assert!(
        stdout.contains("reproduces the failure with the same metrics"),
        "{stdout}"
    );
    let search = out.join("python_sensor_bias/search");
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(search.join("search.json")).unwrap()).unwrap();
    let i = report["counterexample"]["candidate"].as_u64().unwrap() as usize;
    let found = &csv_rows(&search.join("candidates.csv"))[i];
    assert!(number(found, "sensor_bias").abs() > 0.2, "{found:?}");
    assert!(number(found, "steady_state") > 0.2, "{found:?}");
}

/// Inside the W2 set the paper's theory guarantees robust performance: the search, kept
/// there with its default budget, finds no failure, and says so.
#[test]
fn inside_the_w2_set_the_search_finds_no_failure() {
    let dir = scratch("search-inside");
    let out = dir.join("out");
    let (code, stdout, err) = testbench(&[
        "search",
        "scenarios/robust_guarantee.ron",
        "--inside-set",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stdout}{err}");
    assert!(
        stdout.contains("no failing environment found in 200 simulations inside the W2 set"),
        "{stdout}"
    );
    let rows = csv_rows(&out.join("robust_guarantee/search/candidates.csv"));
    assert_eq!(rows.len(), 200);
    assert!(rows
        .iter()
        .all(|r| r["inside_set"] == "true" && r["pass"] == "true"));
}

/// Bad input is exit 2 naming the file: a scenario with nothing uncertain, one judged by
/// nothing, `--inside-set` without a W2 set.
#[test]
fn a_search_of_nothing_is_bad_input() {
    let dir = scratch("search-bad");
    let fixed = edited_scenario(
        "stiffness_sweep",
        &[("LogUniform(3e4, 1e6)", "Fixed(1e5)")],
        &dir,
    );
    let (code, _, err) = testbench(&[
        "search",
        fixed.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("stiffness_sweep.ron") && err.contains("every parameter"),
        "{err}"
    );
    let (code, _, err) = testbench(&[
        "search",
        "scenarios/python_force_pi.ron",
        "--inside-set",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("python_force_pi.ron") && err.contains("W2"),
        "{err}"
    );
}

/// Sobol and Latin hypercube designs: case `i` is the same whatever else runs, and a
/// Latin hypercube puts one case in each of its strata.
#[test]
fn quasi_random_samplers_stratify_and_reproduce_each_case() {
    let dir = scratch("samplers");
    for sampler in ["Sobol", "LatinHypercube"] {
        let scenario = edited_scenario(
            "robust_guarantee",
            &[(
                "monte_carlo: (cases: 16, seed: 21)",
                &format!("monte_carlo: (cases: 16, seed: 21, sampler: {sampler})"),
            )],
            &dir,
        );
        let plan = Plan::new(testbench::scenario::load(&scenario).unwrap()).unwrap();
        for (p, lo, hi) in [
            (Parameter::Stiffness, 9e4, 1.1e5),
            (Parameter::Mass, 0.045, 0.055),
        ] {
            let mut strata: Vec<usize> = (0..16)
                .map(|i| ((plan.case_params(i).get(p) - lo) / (hi - lo) * 16.0) as usize)
                .collect();
            strata.sort_unstable();
            assert_eq!(
                strata,
                (0..16).collect::<Vec<_>>(),
                "{sampler}: {}",
                p.name()
            );
        }
        let mut more = plan.clone();
        more.set_cases(if sampler == "Sobol" { 64 } else { 16 });
        assert_eq!(more.case_params(5), plan.case_params(5), "{sampler}");
        let out = dir.join(sampler);
        let case = "robust_guarantee/case_0005";
        let (code, rows, err) = run_scenario(&scenario, case, &out, &["--case", "5"]);
        assert!(code <= 1, "{err}");
        let row = &rows[0];
        assert_eq!(
            number(row, "stiffness"),
            plan.case_params(5).stiffness,
            "{sampler}"
        );
    }
}

/// A search never simulates the same parameters twice: CMA-ES, clamped to the box, meets
/// the failing face of stiffness_sweep_wide again and again with `--go-on`, and those
/// points take their first simulation's margin; over a box of four values the design
/// ends once it has them all.
#[test]
fn a_search_simulates_each_environment_once() {
    let dir = scratch("search-once");
    let distinct = |search: &Path| {
        let rows = csv_rows(&search.join("candidates.csv"));
        let report: serde_json::Value =
            serde_json::from_slice(&std::fs::read(search.join("search.json")).unwrap()).unwrap();
        let mut seen: Vec<&str> = rows.iter().map(|r| r["stiffness"].as_str()).collect();
        let n = seen.len();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), n, "each stiffness once");
        (n, report["repeated"].as_u64().unwrap())
    };
    let out = dir.join("face");
    let (code, stdout, err) = testbench(&[
        "search",
        "scenarios/stiffness_sweep_wide.ron",
        "--go-on",
        "--budget",
        "60",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{stdout}{err}");
    let (n, repeated) = distinct(&out.join("stiffness_sweep_wide/search"));
    assert_eq!(n, 60, "the whole budget on distinct environments");
    assert!(repeated > 0, "CMA-ES met the face again");
    assert!(stdout.contains("points met again"), "{stdout}");
    let grid = edited_scenario(
        "stiffness_sweep_wide",
        &[("LogUniform(1e4, 1e6)", "Grid([1e4, 3e4, 1e5, 3e5])")],
        &dir,
    );
    let out = dir.join("grid");
    let (code, stdout, err) = testbench(&[
        "search",
        grid.to_str().unwrap(),
        "--go-on",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{stdout}{err}");
    let (n, _) = distinct(&out.join("stiffness_sweep_wide/search"));
    assert_eq!(n, 4, "the four values, each once, of a budget of 200");
}

/// `tests/scenarios/search_trap.ron` with `edits`, written to `dir` (its arm's path made
/// absolute).
fn trap(dir: &Path, edits: &[(&str, &str)]) -> std::path::PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut text = std::fs::read_to_string(root.join("tests/scenarios/search_trap.ron")).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "'{from}' is in search_trap.ron");
        text = text.replace(from, to);
    }
    let urdf = root.join("assets/planar3.urdf");
    let text = text.replace("\"../../assets/planar3.urdf\"", &format!("{urdf:?}"));
    let file = dir.join("search_trap.ron");
    std::fs::write(&file, text).unwrap();
    file
}

fn report(search: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(search.join("search.json")).unwrap()).unwrap()
}

/// A box with a real failure on its soft face and a step artefact at its stiff, light
/// corner (the artefact's margin far below the real failure's): at every seed the search
/// finds the soft failure, confirmed at the finer step, its counterexample reproduces it
/// under `run`, and no artefact is the counterexample or the least margin.
#[test]
fn the_search_finds_the_real_failure_behind_a_step_artefact() {
    let dir = scratch("search-trap");
    let scenario = trap(&dir, &[]);
    for seed in 1..=10 {
        let out = dir.join(format!("out-{seed}"));
        let (code, stdout, err) = testbench(&[
            "search",
            scenario.to_str().unwrap(),
            "--seed",
            &seed.to_string(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 1, "seed {seed}: {stdout}{err}");
        assert!(
            stdout.contains("reproduces the failure with the same metrics"),
            "seed {seed}: {stdout}"
        );
        let search = out.join("search_trap/search");
        let r = report(&search);
        let found = &r["counterexample"];
        let artefacts: Vec<u64> = (r["numerical_artefacts"].as_array().unwrap().iter())
            .map(|a| a["candidate"].as_u64().unwrap())
            .collect();
        for point in [found, &r["least_margin"]] {
            let i = point["candidate"].as_u64().unwrap();
            assert!(
                !artefacts.contains(&i),
                "seed {seed}: candidate {i} is an artefact"
            );
            assert!(
                point["margin"].as_f64().unwrap() < 0.0,
                "seed {seed}: {point}"
            );
            assert!(
                point["params"]["stiffness"].as_f64().unwrap() < 2.4e4,
                "seed {seed}: the soft face fails: {point}"
            );
        }
        // every artefact ranks by its finer step's margin, which passes
        for a in r["numerical_artefacts"].as_array().unwrap() {
            assert!(a["margin"].as_f64().unwrap() >= 0.0, "seed {seed}: {a}");
            assert!(a["margin_at_scenario_step"].as_f64().unwrap() < 0.0);
        }
        assert!(r["unsettled"].as_array().unwrap().is_empty());
        // the run of counterexample.ron fails as the candidate did
        let again = dir.join(format!("again-{seed}"));
        let (code, _, err) = testbench(&[
            "run",
            search.join("counterexample.ron").to_str().unwrap(),
            "--out",
            again.to_str().unwrap(),
            "--quiet",
        ]);
        assert_eq!(code, 1, "seed {seed}: {err}");
    }
}

/// The same box without its soft face: its only failures at the scenario's step are
/// artefacts, at its stiff, light corner. By default the search simulates the candidates
/// there, whose body and contact the step resolves neither, at the finer step from the
/// start: none fails and none is an artefact. With `--scenario-step` it meets the
/// artefacts, refutes each at the finer step, ends with exit 0 and says so; with the step
/// check off the same failures are taken as they are, and it fails.
#[test]
fn a_search_whose_only_failures_are_artefacts_passes_and_says_so() {
    let dir = scratch("search-artefacts");
    let stiff = [("LogUniform(2.3e4, 1.3e6)", "LogUniform(6e4, 1.3e6)")];
    let scenario = trap(&dir, &stiff);
    let finer = dir.join("finer");
    let (code, stdout, err) = testbench(&[
        "search",
        scenario.to_str().unwrap(),
        "--out",
        finer.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stdout}{err}");
    assert!(stdout.contains("no failing environment found"), "{stdout}");
    let r = report(&finer.join("search_trap/search"));
    let checked = &r["step_check"];
    assert!(checked["finer_from_start"].as_u64().unwrap() > 0, "{r}");
    assert_eq!(checked["artefacts"].as_u64(), Some(0), "{r}");
    let candidates = csv_rows(&finer.join("search_trap/search/candidates.csv"));
    assert!(candidates.iter().all(|c| c["pass"] == "true"));

    let out = dir.join("out");
    let (code, stdout, err) = testbench(&[
        "search",
        scenario.to_str().unwrap(),
        "--scenario-step",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stdout}{err}");
    assert!(stdout.contains("no failing environment found"), "{stdout}");
    assert!(
        stdout.contains("numerical artefacts of the step"),
        "{stdout}"
    );
    let r = report(&out.join("search_trap/search"));
    let artefacts = r["numerical_artefacts"].as_array().unwrap();
    assert!(!artefacts.is_empty(), "{r}");
    assert_eq!(
        r["step_check"]["artefacts"].as_u64().unwrap() as usize,
        artefacts.len()
    );
    assert!(r["least_margin"]["margin"].as_f64().unwrap() >= 0.0);
    assert!(r["counterexample"].is_null());
    let candidates = csv_rows(&out.join("search_trap/search/candidates.csv"));
    assert!(candidates.iter().all(|c| c["pass"] == "true"));

    let mut unchecked = stiff.to_vec();
    unchecked.push((
        "thresholds: (requirement: FromDesign)",
        "thresholds: (requirement: FromDesign),\n    step_check: (enabled: false)",
    ));
    let scenario = trap(&dir, &unchecked);
    let (code, stdout, err) = testbench(&[
        "search",
        scenario.to_str().unwrap(),
        "--out",
        dir.join("unchecked").to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{stdout}{err}");
    assert!(stdout.contains("not step-checked"), "{stdout}");
}

/// A box whose every environment fails, at a step that resolves neither the contact
/// body nor the contact (`search_trap.ron`'s stiff, light corner, with a noisy, filtered
/// sensor and a limit far below the force error): the candidates are simulated at the
/// finer step from the start, and the counterexample sets that step, with the control
/// and sensor rates kept (without the sensor's, this one's force error is 9.7 N, not
/// 0.14), so that `run` reproduces the failure with the same metrics.
#[test]
fn a_counterexample_found_at_the_finer_step_reproduces_there() {
    let dir = scratch("search-finer-start");
    let scenario = trap(
        &dir,
        &[
            ("LogUniform(2.3e4, 1.3e6)", "LogUniform(6e5, 1.3e6)"),
            ("Uniform(0.05, 0.45)", "Uniform(0.05, 0.1)"),
            (
                "thresholds: (requirement: FromDesign)",
                "sensor: (noise_std: 0.05, cutoff_hz: 100.0),\n    thresholds: (force_rms: 0.001)",
            ),
        ],
    );
    let out = dir.join("out");
    let (code, stdout, err) = testbench(&[
        "search",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{stdout}{err}");
    assert!(
        stdout.contains("reproduces the failure with the same metrics"),
        "{stdout}"
    );
    let search = out.join("search_trap/search");
    let r = report(&search);
    assert_eq!(r["counterexample"]["finer_from_start"], true, "{r}");
    assert_eq!(r["step_check"]["fine_simulations"].as_u64(), Some(0), "{r}");
    // those whose body's own ringing even the finer step does not resolve within 1%
    // (the trapezoidal rule's frequency error atan(h)/h - 1, h = omega_n dt / 2) are
    // named, and only those
    let unresolved: Vec<u64> = (r["step_check"]["finer_unresolved"].as_array().unwrap())
        .iter()
        .map(|c| c.as_u64().unwrap())
        .collect();
    assert!(!unresolved.is_empty(), "{r}");
    assert!(stdout.contains("does not resolve the contact body's own ringing"));
    for row in csv_rows(&search.join("candidates.csv")) {
        let h = (number(&row, "stiffness") / number(&row, "mass")).sqrt() * 2.5e-4 / 2.0;
        let listed = unresolved.contains(&row["case"].parse().unwrap());
        let error = h.atan() / h - 1.0;
        assert_eq!(
            listed,
            error.abs() > 0.01,
            "candidate {}: {error}",
            row["case"]
        );
    }
    let file = search.join("counterexample.ron");
    let (code, check, err) = testbench(&["check", file.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(
        check.contains("physics dt = 0.00025 s, control every 4 step(s) (1000 Hz)"),
        "{check}"
    );
    assert!(
        check.contains("a sample every 4 step(s) (1000 Hz)"),
        "{check}"
    );
}

/// A box whose only failure is interior: `tests/scenarios/resonance_band.ron`'s band of
/// stiffness (44.7 to 46.9 kN/m, 1.5% of its log range) where a 20 Hz force ripple
/// resonates with the contact. The corners and the first design miss it at every seed;
/// the surrogate's batches find it within 40 simulations (random sampling's median over
/// ten seeds is 61.5, docs/search.md), and the failure is in the band.
#[test]
fn the_surrogate_finds_an_interior_resonance_band() {
    use testbench::run::RunOptions;
    use testbench::search::{search, Phase, Settings, Space};
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let loaded = testbench::scenario::load(&root.join("tests/scenarios/resonance_band.ron"))
        .unwrap_or_else(|e| panic!("{e}"));
    let plan = Plan::new(loaded).unwrap_or_else(|e| panic!("{e}"));
    let space = Space::of(&plan, 3.0).unwrap();
    for seed in 0..5 {
        let settings = Settings {
            budget: 200,
            seed,
            go_on: false,
            inside_set: false,
            guide: true,
            finer_where_unresolved: true,
            options: RunOptions::default(),
        };
        let s = search(&plan, &space, &settings, &mut |_| Ok(()))
            .unwrap()
            .unwrap();
        let i = s.counterexample.expect("a failure found");
        let k = s.candidates[i].result.params.stiffness;
        assert!((44.0e3..47.5e3).contains(&k), "seed {seed}: {k}");
        let first = (s.candidates.iter().position(|c| !c.result.passed())).unwrap();
        assert_eq!(s.candidates[first].phase, Phase::Surrogate, "seed {seed}");
        assert!(first + 1 + s.fine_simulations <= 40, "seed {seed}: {first}");
    }
}
