//! Public robot descriptions as shipped: example-robot-data's Panda (with its hand: mimic
//! fingers off the tool path, STL and COLLADA meshes behind `package://`) and UR5 load
//! with only the tool named, and their mass matrix, bias, tool Jacobian and tool pose
//! equal Pinocchio's (`tests/fixtures/pinocchio_robots.json`, written by
//! `scripts/pinocchio_reference.py`) to 1e-9.
//!
//! `EXAMPLE_ROBOT_DATA` names the package's folder (`.../share/example-robot-data`). The
//! tests are ignored by a plain `cargo test`; `.ci/run` installs the package and runs
//! them with `--ignored`, where a missing package fails them.

use nalgebra::DMatrix;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::PathBuf;
use testbench::model::{Arm, TriangleMesh};

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    DMatrix::from_fn(rows.len(), rows[0].len(), |r, c| rows[r][c])
}

fn vector(v: &Value) -> Vec<f64> {
    serde_json::from_value(v.clone()).unwrap()
}

fn worst(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    (a - b).abs().max()
}

/// example-robot-data's folder; the test fails where it is not installed.
fn example_robot_data() -> PathBuf {
    std::env::var_os("EXAMPLE_ROBOT_DATA")
        .map(PathBuf::from)
        .expect("EXAMPLE_ROBOT_DATA must name example-robot-data's share folder (pip install example-robot-data; see .ci/run)")
}

#[test]
#[ignore = "needs EXAMPLE_ROBOT_DATA (pip install example-robot-data; .ci/run runs it)"]
fn panda_and_ur5_as_shipped_match_pinocchio() {
    let root = example_robot_data();
    let fixture: Value = serde_json::from_str(
        &std::fs::read_to_string("tests/fixtures/pinocchio_robots.json").unwrap(),
    )
    .unwrap();
    let packages = [root.parent().unwrap().to_path_buf()];
    for robot in fixture["robots"].as_array().unwrap() {
        let urdf = root.join(robot["urdf"].as_str().unwrap());
        let tool = robot["tool"].as_str().unwrap();
        let arm = Arm::from_urdf_file_with(&urdf, Some(tool), &BTreeMap::new(), &packages)
            .unwrap_or_else(|e| panic!("{e}"));
        let names: Vec<&str> = arm.joints.iter().map(|j| j.name.as_str()).collect();
        let expected: Vec<String> = serde_json::from_value(robot["joints"].clone()).unwrap();
        assert_eq!(names, expected, "{tool}: the chain's joints");
        for state in robot["states"].as_array().unwrap() {
            let (q, qd) = (vector(&state["q"]), vector(&state["qd"]));
            let frames = arm.frames(&q);
            let pose = frames.world_from_tool;
            let bias = arm.bias(&q, &qd);
            let errors = [
                (
                    "mass matrix",
                    worst(&arm.mass_matrix(&q), &matrix(&state["mass_matrix"])),
                ),
                (
                    "bias",
                    worst(
                        &DMatrix::from_column_slice(bias.len(), 1, bias.as_slice()),
                        &DMatrix::from_column_slice(bias.len(), 1, &vector(&state["bias"])),
                    ),
                ),
                (
                    "jacobian",
                    worst(
                        &DMatrix::from_column_slice(6, q.len(), arm.jacobian(&q).as_slice()),
                        &matrix(&state["jacobian"]),
                    ),
                ),
                (
                    "tool translation",
                    worst(
                        &DMatrix::from_column_slice(3, 1, pose.translation.vector.as_slice()),
                        &DMatrix::from_column_slice(3, 1, &vector(&state["tool_translation"])),
                    ),
                ),
                (
                    "tool rotation",
                    worst(
                        &DMatrix::from_column_slice(
                            3,
                            3,
                            pose.rotation.to_rotation_matrix().matrix().as_slice(),
                        ),
                        &matrix(&state["tool_rotation"]),
                    ),
                ),
            ];
            for (what, e) in errors {
                println!("{tool}: {what} differs from Pinocchio by {e:.2e}");
                assert!(e < 1e-9, "{tool}: {what} differs by {e:e}");
            }
        }
    }
}

/// The bundled 7-DoF scenario: the Panda-like arm with its generated mesh tool presses on
/// its uncertain surface and meets the design's requirement, its posture held in the
/// null space.
/// Every visual and collision mesh of the Panda, UR5 and UR10 as the testbench reads it
/// has trimesh's triangles, surface area and bounding box
/// (`tests/fixtures/mesh_reference.json`, written by `scripts/mesh_reference.py`), and
/// every vertex is on a triangle: a file of several parts is one mesh, each part on its
/// own vertices.
#[test]
#[ignore = "needs EXAMPLE_ROBOT_DATA (pip install example-robot-data; .ci/run runs it)"]
fn every_mesh_of_three_robots_matches_trimesh() {
    let root = example_robot_data();
    let fixture: Value = serde_json::from_str(
        &std::fs::read_to_string("tests/fixtures/mesh_reference.json").unwrap(),
    )
    .unwrap();
    let meshes = fixture["meshes"].as_array().unwrap();
    assert!(meshes.len() >= 40, "{} meshes", meshes.len());
    for m in meshes {
        let file = m["file"].as_str().unwrap();
        let mesh = TriangleMesh::read(&root.join(file), file, nalgebra::Vector3::repeat(1.0))
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            mesh.triangles.len() as u64,
            m["triangles"].as_u64().unwrap(),
            "{file}: triangles"
        );
        let v = |i: u32| mesh.vertices[i as usize].coords;
        let area: f64 = (mesh.triangles.iter())
            .map(|t| 0.5 * (v(t[1]) - v(t[0])).cross(&(v(t[2]) - v(t[0]))).norm())
            .sum();
        let expected = m["area"].as_f64().unwrap();
        // COLLADA parts placed by a node transform are moved by mesh-loader in f32 (the
        // transforms it drops, by the testbench in f64): a vertex there is the f32 nearest
        // trimesh's to within an ulp or two, not exactly. Everything else to 1e-9.
        let collada = file.ends_with(".dae");
        let tolerance = if collada {
            4.0 * f64::from(f32::EPSILON)
        } else {
            1e-9
        };
        assert!(
            (area - expected).abs() <= tolerance * expected,
            "{file}: area {area} against trimesh's {expected}"
        );
        let mut used = vec![false; mesh.vertices.len()];
        for t in &mesh.triangles {
            for &i in t {
                used[i as usize] = true;
            }
        }
        let unused = used.iter().filter(|u| !**u).count();
        assert_eq!(
            unused,
            0,
            "{file}: {unused} of {} vertices on no triangle",
            used.len()
        );
        for (bound, pick) in [("min", f64::min as fn(f64, f64) -> f64), ("max", f64::max)] {
            let expected = vector(&m[bound]);
            for (axis, e) in expected.iter().enumerate() {
                let got = (mesh.vertices.iter())
                    .map(|p| p[axis])
                    .reduce(pick)
                    .unwrap();
                assert!(
                    (got - e).abs() <= tolerance * e.abs().max(0.1),
                    "{file}: bounding box {bound}[{axis}] {got} against trimesh's {e}"
                );
            }
        }
    }
}

#[test]
fn the_redundant_arm_with_a_mesh_tool_meets_its_requirement() {
    use testbench::run::{run_case, Plan, Watch};
    let loaded =
        testbench::scenario::load(std::path::Path::new("scenarios/panda_press.ron")).unwrap();
    let p = Plan::new(loaded).unwrap();
    let arm = &p.loaded.arm;
    assert_eq!(arm.dof(), 7);
    let shapes = arm.contact_shapes();
    assert!(shapes
        .iter()
        .any(|s| matches!(s.shape, testbench::model::Shape::Mesh(_))));
    for i in 0..4 {
        let (r, trace) = run_case(&p, i, p.case_params(i), true, &Watch::default(), None).unwrap();
        println!(
            "case {i}: {}",
            if r.passed() {
                "pass".into()
            } else {
                r.reasons()
            }
        );
        assert!(r.passed(), "case {i}: {}", r.reasons());
        // the joints' motion from q0 lies in the task's row space: its null-space part,
        // (I - J+ J) (q - q0) with J+ = J^T (J J^T)^-1, is what the posture holds
        let joints = trace.unwrap().joints;
        let q_end = &joints[joints.len() - 7..];
        let q0 = &p.loaded.scenario.arm.q0;
        let dq = nalgebra::DVector::from_iterator(7, q_end.iter().zip(q0).map(|(a, b)| a - b));
        let j = DMatrix::from_column_slice(6, 7, arm.jacobian(q_end).as_slice());
        let jjt_inv = (&j * j.transpose()).try_inverse().unwrap();
        let null = DMatrix::identity(7, 7) - j.transpose() * jjt_inv * &j;
        let (moved, drift) = (dq.amax(), (&null * &dq).amax());
        println!(
            "case {i}: joints moved up to {moved:.4} rad, {drift:.2e} rad of it in the null space"
        );
        // without the posture's stiffness (posture: (0, 20)) 81% of the motion is in the
        // null space; with it, 2%
        assert!(
            moved > 0.01 && drift < 0.05 * moved,
            "the posture drifted by {drift} rad"
        );
    }
}

/// A press of `robot`'s `urdf` (example-robot-data, as shipped), tool `tool` at `q0`, with
/// the paper's design on `cases` bodies of 3e4 to 3e5 N/m, everything else at its default:
/// the scenario text.
fn press(root: &std::path::Path, urdf: &str, tool: &str, q0: &[f64], cases: usize) -> String {
    format!(
        r#"Scenario(
    name: "press",
    arm: (urdf: "{}", end_effector: "{tool}", package_paths: ["{}"], q0: {q0:?}),
    environment: (
        stiffness: LogUniform(3e4, 3e5), damping: Fixed(0.0), mass: Fixed(0.1),
        surface: (normal: [0.0, 0.0, 1.0], gap: 0.03),
        nominal: (stiffness: 1e5, damping: 0.0, mass: 0.0),
    ),
    controller: (
        kp: 1600.0, kv: 80.0, control_rate: 1000.0,
        compensator: Synthesize(w1: "(0.5s+0.5)/(s+0.01)", w2: "(1.2s+1)/(s+10)", tau: 0.001, paper_route: true),
    ),
    task: (duration: 9.0, force: Step(value: 10.0, at: 0.0), evaluate_from: 1.0),
    monte_carlo: (cases: {cases}, seed: 17),
    thresholds: (requirement: FromDesign),
)"#,
        root.join(urdf).display(),
        root.parent().unwrap().display()
    )
}

/// Franka's ready pose.
fn panda_ready() -> Vec<f64> {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
    vec![
        0.0,
        -FRAC_PI_4,
        0.0,
        -3.0 * FRAC_PI_4,
        0.0,
        FRAC_PI_2,
        FRAC_PI_4,
    ]
}

/// Runs the scenario `text` as `dir/name.ron` into `dir/name`: it must exit 0. Gives back
/// its summary and its results folder.
fn run_press(dir: &std::path::Path, name: &str, text: &str) -> (Value, std::path::PathBuf) {
    let file = dir.join(format!("{name}.ron"));
    std::fs::write(&file, text).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_testbench"))
        .args(["run", file.to_str().unwrap(), "--quiet", "--record", "None"])
        .arg("--out")
        .arg(dir.join(name))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{name}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let results = dir.join(name).join("press");
    let summary =
        serde_json::from_str(&std::fs::read_to_string(results.join("summary.json")).unwrap())
            .unwrap();
    (summary, results)
}

/// The Panda pressing with its two fingertips (hand and fingers as shipped, locked) and
/// the Kinova with its non-convex two-finger hand, at the default step: every case meets
/// the design's requirement, as at a ten times finer step (docs/plant.md gives both), and
/// the run's own step check finds its verdicts converged.
#[test]
#[ignore = "needs EXAMPLE_ROBOT_DATA (pip install example-robot-data; .ci/run runs it)"]
fn real_hands_press_at_the_default_step_with_converged_verdicts() {
    let root = example_robot_data();
    let robots = [
        (
            "panda",
            "robots/panda_description/urdf/panda.urdf",
            "panda_hand_tcp",
            panda_ready(),
        ),
        (
            "kinova",
            "robots/kinova_description/robots/kinova.urdf",
            "j2s6s200_end_effector",
            vec![-0.164377, 4.025129, 0.476311, -0.34836, 1.185619, 3.005979],
        ),
    ];
    let dir = std::env::temp_dir().join(format!("testbench-hands-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, urdf, tool, q0) in robots {
        let (summary, _) = run_press(&dir, name, &press(&root, urdf, tool, &q0, 4));
        println!("{name}: {}", summary["step_check"]);
        assert_eq!(summary["passed"], 4, "{name}");
        assert_eq!(summary["step_check"]["status"], "ran", "{name}");
        assert_eq!(summary["step_check"]["converged"], true, "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The admittance controller on the position interface, with the robot's 20 Hz servo in
/// the plant, on the Panda (fingers locked, as shipped) and the UR5 as shipped: every case
/// meets the requirement, its linear loop along the normal agrees with every verdict, and
/// the step check finds the verdicts converged.
#[test]
#[ignore = "needs EXAMPLE_ROBOT_DATA (pip install example-robot-data; .ci/run runs it)"]
fn the_admittance_controller_presses_with_real_arms_on_their_servos() {
    let root = example_robot_data();
    let robots = [
        (
            "panda",
            "robots/panda_description/urdf/panda.urdf",
            "panda_hand_tcp",
            panda_ready(),
        ),
        (
            "ur5",
            "robots/ur_description/urdf/ur5_robot.urdf",
            "tool0",
            vec![0.0, -1.2, 1.6, -1.97, -std::f64::consts::FRAC_PI_2, 0.0],
        ),
    ];
    let dir = std::env::temp_dir().join(format!("testbench-admittance-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, urdf, tool, q0) in robots {
        let text = press(&root, urdf, tool, &q0, 4)
            .replace(
                "package_paths:",
                "interface: Position(bandwidth: 20.0), package_paths:",
            )
            .replace(
                r#"controller: (
        kp: 1600.0, kv: 80.0, control_rate: 1000.0,
        compensator: Synthesize(w1: "(0.5s+0.5)/(s+0.01)", w2: "(1.2s+1)/(s+10)", tau: 0.001, paper_route: true),
    ),"#,
                "controller: Admittance(
        mass: [50.0, 50.0, 50.0, 5.0, 5.0, 5.0],
        damping_ratio: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
        stiffness: [5000.0, 5000.0, 0.0, 500.0, 500.0, 500.0],
        joint_damping: 50.0, filter_coefficient: 1.0, control_rate: 1000.0,
    ),",
            )
            .replace(
                "requirement: FromDesign",
                r#"requirement: W1("(0.5s+0.5)/(s+0.01)")"#,
            );
        assert!(
            text.contains("Admittance(") && text.contains("W1(\""),
            "{text}"
        );
        let (summary, results) = run_press(&dir, name, &text);
        assert_eq!(summary["passed"], 4, "{name}");
        assert_eq!(summary["step_check"]["converged"], true, "{name}");
        let cases = std::fs::read_to_string(results.join("cases.csv")).unwrap();
        let mut rows = cases.lines();
        let header: Vec<&str> = rows.next().unwrap().split(',').collect();
        let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
        for row in rows {
            let v: Vec<&str> = row.split(',').collect();
            assert_eq!(v[col("sampled_stable")], "true", "{name}: {row}");
            assert_eq!(v[col("predicted_pass")], "true", "{name}: {row}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
