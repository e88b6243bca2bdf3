//! `testbench design` and `testbench analyze` as a user runs them: output, JSON keys,
//! figures, exit codes and error messages.

mod common;
use common::testbench;

const PAPER: [&str; 12] = [
    "--w1",
    "(0.5s+0.5)/(s+0.01)",
    "--w2",
    "(1.2s+1)/(s+10)",
    "--env",
    "1e5",
    "--kp",
    "1600",
    "--kv",
    "80",
    "--tau",
    "0.001",
];

#[test]
fn design_json_has_the_documented_keys_and_the_paper_numbers() {
    let mut args = vec!["design"];
    args.extend(PAPER);
    args.extend(["--paper-route", "--format", "json"]);
    let (code, out, err) = testbench(&args);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in ["q", "q1", "h"] {
        for part in ["gain", "zeros", "poles"] {
            assert!(
                v[key][part].is_number() || v[key][part].is_array(),
                "{key}.{part}"
            );
        }
    }
    let gain = v["h"]["gain"].as_f64().unwrap();
    assert!((gain - 2.7914).abs() < 2e-4 * 2.7914, "{gain}");
    let unstable: Vec<f64> = v["h"]["poles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p[0].as_f64().unwrap())
        .filter(|re| *re > 0.0)
        .collect();
    assert_eq!(unstable.len(), 1);
    for key in ["w1_s_ff", "w2_t_ff", "psi", "gamma"] {
        assert!(v["norms"][key]["value"].as_f64().unwrap() < 1.0, "{key}");
        assert!(v["norms"][key]["omega"].is_number(), "{key}");
    }
    assert!(v["lambda_opt"].as_f64().unwrap() > v["lambda_exact"].as_f64().unwrap());
    assert!(v["s_ff_dc"].is_number());
    assert_eq!(v["closed_loop_poles"].as_array().unwrap().len(), 6);
    assert_eq!(v["stable"], serde_json::Value::Bool(true));
}

#[test]
fn design_text_names_the_unstable_compensator_pole() {
    let mut args = vec!["design"];
    args.extend(PAPER);
    args.push("--paper-route");
    let (code, out, _) = testbench(&args);
    assert_eq!(code, 0);
    assert!(out.contains("H has a right-half-plane pole"), "{out}");
    assert!(out.contains("lambda_opt = 0.3184"), "{out}");
    assert!(out.contains("exact optimum: lambda = 0.3138"), "{out}");
}

#[test]
fn analyze_reports_the_printed_compensator() {
    let (code, out, err) = testbench(&[
        "analyze",
        "--h",
        "2.7914(s+40)^2(s+10)(s+1.3849)/((s+1527)(s+475.3)(s+2.284)(s-0.0113))",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["stable"], serde_json::Value::Bool(true));
    assert!(v["norms"]["psi"]["value"].as_f64().unwrap() < 1.0);
    assert!(v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains("free motion")));
}

#[test]
fn analyze_exits_1_when_the_loop_is_unstable() {
    // a large negative gain destabilises the contact loop
    let (code, out, _) = testbench(&["analyze", "--h", "-0.2"]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("UNSTABLE"), "{out}");
}

#[test]
fn plots_are_written_as_svg_and_png() {
    let dir = std::env::temp_dir().join(format!("testbench-plots-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (code, _, err) = testbench(&["design", "--plots", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    for name in [
        "sensitivity",
        "complementary_sensitivity",
        "compensator_magnitude",
        "compensator_phase",
    ] {
        let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("<text"),
            "{name}.svg"
        );
        let png = std::fs::read(dir.join(format!("{name}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}.png");
        assert!(png.len() > 10_000, "{name}.png has content");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_is_one_line_naming_the_argument_with_exit_2() {
    let cases: [(&[&str], &str); 7] = [
        (&["design", "--w1", "(s+1"], "--w1"),
        (&["design", "--w2", "1/(s-1)"], "--w2"),
        (&["design", "--env", "-1e5"], "--env"),
        (&["design", "--env", "1/(s+1)"], "--env"),
        (&["design", "--kp", "-3"], "--kp"),
        (&["design", "--tau", "0"], "tau"),
        (&["analyze", "--h", "s^2/(s+1)"], "--h"),
    ];
    for (args, name) in cases {
        let (code, out, err) = testbench(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?} printed a report");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.starts_with("error: ") && err.contains(name),
            "{args:?}: {err}"
        );
        assert!(!err.contains("panicked"));
    }
}

#[test]
fn unsolvable_design_says_not_solvable() {
    let (code, _, err) = testbench(&[
        "design",
        "--w1",
        "50(s+1)/(s+0.01)",
        "--w2",
        "0.05(s+200)/(s+10)",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("not solvable"), "{err}");
}

#[test]
fn arm_json_has_the_documented_keys() {
    let (code, out, err) = testbench(&[
        "arm",
        "assets/ur5e_like.urdf",
        "--q",
        "0,-1.2,1.5,-1.9,-1.57,0",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["tool_frame"], "tcp");
    assert_eq!(v["tool_pose"]["position"].as_array().unwrap().len(), 3);
    assert_eq!(v["tool_pose"]["rotation"].as_array().unwrap().len(), 3);
    let j = v["jacobian"].as_array().unwrap();
    assert_eq!((j.len(), j[0].as_array().unwrap().len()), (6, 6));
    assert_eq!(v["mass_matrix"].as_array().unwrap().len(), 6);
    assert_eq!(v["bias"].as_array().unwrap().len(), 6);
    let (code, _, err) = testbench(&["arm", "assets/planar3.urdf", "--tool", "hand"]);
    assert_eq!(code, 2);
    assert!(err.contains("no link named 'hand'"), "{err}");
}
