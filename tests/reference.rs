//! Every bundled scenario gives the committed `cases.csv` and `junit.xml` byte for byte:
//! a change that moves any case's parameters, metrics, theory or verdict shows here.
//!
//! After a change that is meant to move results, regenerate the references and commit
//! them with the reason: `TESTBENCH_BLESS=1 cargo test --release --test reference`.

use std::path::Path;
use std::process::Command;

const FILES: [&str; 2] = ["cases.csv", "junit.xml"];

#[test]
fn bundled_scenarios_reproduce_their_reference_results() {
    let bless = std::env::var_os("TESTBENCH_BLESS").is_some();
    let out = std::env::temp_dir().join(format!("testbench-reference-{}", std::process::id()));
    let mut scenarios: Vec<_> = std::fs::read_dir("scenarios")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    scenarios.sort();
    assert!(scenarios.len() >= 7, "{scenarios:?}");
    let mut differ = Vec::new();
    for path in &scenarios {
        let name = path.file_stem().unwrap().to_str().unwrap();
        let run = Command::new(env!("CARGO_BIN_EXE_testbench"))
            .args(["run", path.to_str().unwrap(), "--quiet", "--record", "None"])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let reference = Path::new("tests/reference").join(name);
        let junit = std::fs::read_to_string(out.join(name).join("junit.xml")).unwrap();
        let failures = !junit.contains("failures=\"0\"");
        assert_eq!(
            run.status.code(),
            Some(i32::from(failures)),
            "{name}: the exit code says what junit.xml says"
        );
        for file in FILES {
            let new = std::fs::read(out.join(name).join(file)).unwrap();
            if bless {
                std::fs::create_dir_all(&reference).unwrap();
                std::fs::write(reference.join(file), &new).unwrap();
            } else if std::fs::read(reference.join(file)).ok().as_ref() != Some(&new) {
                differ.push(format!("{name}/{file}"));
            }
        }
    }
    std::fs::remove_dir_all(&out).unwrap();
    assert!(
        differ.is_empty(),
        "differ from tests/reference: {differ:?} (diff them against a run of the scenario; \
         TESTBENCH_BLESS=1 rewrites the references)"
    );
}
