//! `run --shard K/N` and `merge`: three shards run as separate processes merge into the
//! byte-identical `cases.csv` and `junit.xml` of one unsharded run, with its exit code
//! (0 when every case passes, 1 when a case in any one shard fails); incomplete or
//! mismatched sets of shards are refused.

use std::path::{Path, PathBuf};

mod common;
use common::{scratch, testbench};

const QUICK: &str = "tests/scenarios/quick.ron";

fn read(p: PathBuf) -> String {
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// `testbench run` of ten quick cases into `out`, with `extra` flags: exit code, stderr.
fn run_quick(extra: &[&str], out: &Path) -> (i32, String) {
    run_ten(QUICK, extra, out)
}

/// `testbench run` of ten cases of `scenario` into `out`, with `extra` flags.
fn run_ten(scenario: &str, extra: &[&str], out: &Path) -> (i32, String) {
    let mut args = vec![
        "run", scenario, "--quiet", "--record", "None", "--cases", "10",
    ];
    args.extend(extra);
    args.extend(["--out", out.to_str().unwrap()]);
    let (c, _, e) = testbench(&args);
    (c, e)
}

#[test]
fn three_shards_merge_into_the_unsharded_run() {
    let d = scratch("shard-merge");
    let s = |p: &PathBuf| p.to_str().unwrap().to_string();
    let (whole, whole_err) = run_quick(&[], &d.join("whole"));
    assert!(whole == 0 || whole == 1, "{whole_err}");
    let mut dirs = Vec::new();
    for k in 0..3 {
        let dir = d.join(format!("shard{k}"));
        let (c, e) = run_quick(&["--shard", &format!("{k}/3")], &dir);
        assert!(c == 0 || c == 1, "{e}");
        let part = read(dir.join("quick/cases.csv"));
        let expected = (0..10).filter(|i| i % 3 == k).count();
        assert_eq!(
            part.lines().count(),
            expected + 1,
            "shard {k} runs its cases only"
        );
        dirs.push(s(&dir));
    }
    // the shards in another order, named by their --out folders (shard.ron is one level down)
    let merged = d.join("merged");
    let mut args = vec![
        "merge",
        dirs[2].as_str(),
        dirs[0].as_str(),
        dirs[1].as_str(),
    ];
    let out = s(&merged);
    args.extend(["--quiet", "--out", out.as_str()]);
    let (c, _, e) = testbench(&args);
    assert_eq!(c, whole, "merge exits like the whole run: {e}");
    for f in ["cases.csv", "junit.xml"] {
        assert_eq!(
            read(merged.join("quick").join(f)),
            read(d.join("whole/quick").join(f)),
            "{f} byte-identical"
        );
    }
    let summary: serde_json::Value =
        serde_json::from_str(&read(merged.join("quick/summary.json"))).unwrap();
    assert_eq!(summary["cases"], 10);

    // incomplete, duplicated, mismatched
    let (c, _, e) = testbench(&[
        "merge",
        dirs[0].as_str(),
        dirs[1].as_str(),
        "--out",
        out.as_str(),
    ]);
    assert_eq!(c, 2);
    assert!(e.contains("shard 2/3 is missing"), "{e}");
    // naming the folders it was given
    assert!(
        e.contains(&format!("0/3 ({}", dirs[0])) && e.contains(&format!("1/3 ({}", dirs[1])),
        "{e}"
    );
    let (c, _, e) = testbench(&[
        "merge",
        dirs[0].as_str(),
        dirs[0].as_str(),
        dirs[1].as_str(),
        "--out",
        out.as_str(),
    ]);
    assert_eq!(c, 2);
    assert!(e.contains("given twice"), "{e}");
    let other = d.join("other");
    let (c, e) = run_quick(&["--seed", "9", "--shard", "2/3"], &other);
    assert!(c <= 1, "{e}");
    let (c, _, e) = testbench(&[
        "merge",
        dirs[0].as_str(),
        dirs[1].as_str(),
        other.to_str().unwrap(),
        "--out",
        out.as_str(),
    ]);
    assert_eq!(c, 2);
    assert!(e.contains("not shards of the same run"), "{e}");
    // a shard that holds another shard's case: refused, and no merged folder left
    let forged = d.join("forged");
    std::fs::create_dir_all(forged.join("quick")).unwrap();
    let text = read(PathBuf::from(&dirs[0]).join("quick/shard.ron"));
    // the header line, then a case per line
    let second = text.lines().nth(1).unwrap();
    assert!(second.starts_with("Case((index:0,"), "{second}");
    let text = text.replacen("\nCase((index:0,", "\nCase((index:1,", 1);
    std::fs::write(forged.join("quick/shard.ron"), text).unwrap();
    let fresh = d.join("fresh-out");
    let (c, _, e) = testbench(&[
        "merge",
        forged.to_str().unwrap(),
        dirs[1].as_str(),
        dirs[2].as_str(),
        "--out",
        fresh.to_str().unwrap(),
    ]);
    assert_eq!(c, 2, "{e}");
    assert!(
        e.contains("shard 0/3: case 1 is not one of its cases"),
        "{e}"
    );
    assert!(!fresh.join("quick").exists(), "nothing written");
    let (c, _, e) = testbench(&["run", QUICK, "--shard", "3/3"]);
    assert_eq!(c, 2);
    assert!(e.contains("K/N"), "{e}");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_failed_case_in_one_shard_makes_the_merge_exit_1() {
    let d = scratch("shard-fail");
    std::fs::create_dir_all(&d).unwrap();
    // quick.ron's ten cases have force_rms 3.75..6.00 N; at 5.75 N only case 7 (6.00 N,
    // in shard 1/3) fails, the next largest (case 2, 5.53 N) passes
    let urdf = format!("{}/assets/planar3.urdf", env!("CARGO_MANIFEST_DIR"));
    let text = read(PathBuf::from(QUICK))
        .replace("../../assets/planar3.urdf", &urdf)
        .replace("force_rms: 20.0", "force_rms: 5.75");
    let scenario = d.join("quick.ron");
    std::fs::write(&scenario, text).unwrap();
    let scenario = scenario.to_str().unwrap();
    let (whole, e) = run_ten(scenario, &[], &d.join("whole"));
    assert_eq!(whole, 1, "case 7 fails the whole run: {e}");
    let cases = read(d.join("whole/quick/cases.csv"));
    let mut lines = cases.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let pass = header.iter().position(|h| *h == "pass").unwrap();
    let failed: Vec<&str> = lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|row| row[pass] == "false")
        .map(|row| row[0])
        .collect();
    assert_eq!(failed, ["7"], "{cases}");
    let mut dirs = Vec::new();
    for k in 0..3 {
        let dir = d.join(format!("shard{k}"));
        let (c, e) = run_ten(scenario, &["--shard", &format!("{k}/3")], &dir);
        assert_eq!(c, i32::from(k == 1), "shard {k}/3: {e}");
        dirs.push(dir.to_str().unwrap().to_string());
    }
    let merged = d.join("merged");
    let (c, _, e) = testbench(&[
        "merge",
        &dirs[0],
        &dirs[1],
        &dirs[2],
        "--quiet",
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert_eq!(c, 1, "merge exits 1 like the whole run: {e}");
    for f in ["cases.csv", "junit.xml"] {
        assert_eq!(
            read(merged.join("quick").join(f)),
            read(d.join("whole/quick").join(f)),
            "{f} byte-identical"
        );
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// Shards are of one run only when they ran the same files: a URDF edited between two
/// shards (a comment is enough: the content differs) refuses the merge naming it, and so
/// does one edited after the shards ran; `summary.json` lists the files and their hashes.
#[test]
fn shards_that_ran_different_files_do_not_merge() {
    let d = scratch("shard-inputs");
    let urdf = d.join("planar3.urdf");
    std::fs::copy("assets/planar3.urdf", &urdf).unwrap();
    let text = read(PathBuf::from(QUICK)).replace("../../assets/planar3.urdf", "planar3.urdf");
    let scenario = d.join("quick.ron");
    std::fs::write(&scenario, text).unwrap();
    let scenario = scenario.to_str().unwrap();
    let edit = |mark: &str| {
        let mut t = read(urdf.clone());
        t.push_str(&format!("<!-- {mark} -->\n"));
        std::fs::write(&urdf, t).unwrap();
    };
    let shard = |k: usize| {
        let dir = d.join(format!("shard{k}"));
        let (c, e) = run_ten(scenario, &["--shard", &format!("{k}/2")], &dir);
        assert!(c <= 1, "{e}");
        dir.to_str().unwrap().to_string()
    };
    let merge = |dirs: &[String]| {
        let out = d.join("merged");
        let mut args = vec!["merge"];
        args.extend(dirs.iter().map(String::as_str));
        args.extend(["--quiet", "--out", out.to_str().unwrap()]);
        testbench(&args)
    };
    let first = shard(0);
    edit("between the shards");
    let second = shard(1);
    let (c, _, e) = merge(&[first, second.clone()]);
    assert_eq!(c, 2, "{e}");
    assert!(
        e.contains("the shards ran different contents of planar3.urdf"),
        "{e}"
    );
    let first = shard(0);
    let (c, _, e) = merge(&[first.clone(), second.clone()]);
    assert!(c <= 1, "the same files merge: {e}");
    let summary: serde_json::Value =
        serde_json::from_str(&read(d.join("merged/quick/summary.json"))).unwrap();
    let inputs: Vec<(&str, &str)> = (summary["inputs"].as_array().unwrap().iter())
        .map(|i| (i["role"].as_str().unwrap(), i["name"].as_str().unwrap()))
        .collect();
    assert_eq!(
        inputs,
        [("scenario", "quick.ron"), ("urdf", "planar3.urdf")]
    );
    edit("after the shards");
    let (c, _, e) = merge(&[first, second]);
    assert_eq!(c, 2, "{e}");
    assert!(
        e.contains("the shards ran planar3.urdf with other contents than it has here"),
        "{e}"
    );
    std::fs::remove_dir_all(&d).unwrap();
}
