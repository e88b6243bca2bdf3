//! Public robot descriptions as shipped: example-robot-data's Panda (with its hand: mimic
//! fingers off the tool path, STL and COLLADA meshes behind `package://`) and UR5 load
//! with only the tool named, and their mass matrix, bias, tool Jacobian and tool pose
//! equal Pinocchio's (`tests/fixtures/pinocchio_robots.json`, written by
//! `scripts/pinocchio_reference.py`) to 1e-9.
//!
//! `EXAMPLE_ROBOT_DATA` names the package's folder (`.../share/example-robot-data`);
//! `.ci/run` installs it. Without it the test says it was skipped, and fails under CI.

use nalgebra::DMatrix;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::PathBuf;
use testbench::model::Arm;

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

#[test]
fn panda_and_ur5_as_shipped_match_pinocchio() {
    let Some(root) = std::env::var_os("EXAMPLE_ROBOT_DATA").map(PathBuf::from) else {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must set EXAMPLE_ROBOT_DATA (.ci/run installs example-robot-data)"
        );
        println!(
            "skipped: EXAMPLE_ROBOT_DATA is not set (pip install example-robot-data; see .ci/run)"
        );
        return;
    };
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
