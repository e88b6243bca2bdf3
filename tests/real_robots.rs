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
