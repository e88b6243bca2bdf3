//! The report of `testbench arm`: what a user checking a robot file wants to see.

use crate::lti::tf::sig6;
use crate::model::Arm;
use nalgebra::DMatrix;
use serde_json::{json, Value};
use std::fmt::Write;

/// Everything the report shows, computed once.
struct State {
    q: Vec<f64>,
    qd: Vec<f64>,
    position: [f64; 3],
    rotation: [[f64; 3]; 3],
    jacobian: Vec<Vec<f64>>,
    mass_matrix: Vec<Vec<f64>>,
    bias: Vec<f64>,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

fn state(arm: &Arm, q: &[f64], qd: &[f64]) -> State {
    let pose = arm.frames(q).world_from_tool;
    let r = pose.rotation.to_rotation_matrix();
    let j = arm.jacobian(q);
    let jd = DMatrix::from_iterator(6, arm.dof(), j.iter().copied());
    State {
        q: q.to_vec(),
        qd: qd.to_vec(),
        position: pose.translation.vector.into(),
        rotation: std::array::from_fn(|i| std::array::from_fn(|k| r[(i, k)])),
        jacobian: rows(&jd),
        mass_matrix: rows(&arm.mass_matrix(q)),
        bias: arm.bias(q, qd).iter().copied().collect(),
    }
}

/// The JSON object of `testbench arm --format json`.
pub fn arm_json(arm: &Arm, q: &[f64], qd: &[f64]) -> Value {
    let s = state(arm, q, qd);
    json!({
        "name": arm.name,
        "base_link": arm.base_link,
        "joints": arm.joints.iter().map(|j| json!({
            "name": j.name, "kind": j.kind, "child_link": j.child_link,
            "axis": [j.axis.x, j.axis.y, j.axis.z],
            "limits": j.limits.map(|(a, b)| [a, b]), "damping": j.damping,
            "effort": j.effort, "velocity": j.velocity, "friction": j.friction,
            "body_mass": j.inertia.mass,
        })).collect::<Vec<_>>(),
        "locked": arm.locked,
        "links": arm.links.iter().map(|(n, m)| json!({"name": n, "mass": m})).collect::<Vec<_>>(),
        "total_mass": arm.total_mass(),
        "moving_mass": arm.moving_mass(),
        "q": s.q, "qd": s.qd,
        "tool_frame": arm.tool.link,
        "tool_pose": {"position": s.position, "rotation": s.rotation},
        "jacobian": s.jacobian,
        "mass_matrix": s.mass_matrix,
        "bias": s.bias,
    })
}

fn matrix_text(out: &mut String, name: &str, m: &[Vec<f64>]) {
    let _ = writeln!(out, "{name}:");
    for row in m {
        let cells: Vec<String> = row.iter().map(|v| format!("{:>12}", sig6(*v))).collect();
        let _ = writeln!(out, "  {}", cells.join(" "));
    }
}

/// The text report of `testbench arm`.
pub fn arm_text(arm: &Arm, q: &[f64], qd: &[f64]) -> String {
    let s = state(arm, q, qd);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "robot '{}', base link '{}', {} movable joints",
        arm.name,
        arm.base_link,
        arm.dof()
    );
    if !arm.locked.is_empty() {
        let _ = writeln!(
            out,
            "locked (off the chain to the tool, folded into their parent body): {}",
            arm.locked
                .iter()
                .map(|(j, v)| format!("{j} = {}", sig6(*v)))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let _ = writeln!(out, "joints (q order):");
    for j in &arm.joints {
        let limits = j.limits.map_or("continuous".to_string(), |(a, b)| {
            format!("[{}, {}]", sig6(a), sig6(b))
        });
        let _ = writeln!(
            out,
            "  {:<22} {:<9} axis ({}, {}, {}) limits {limits} effort {} velocity {} damping {} friction {}  moves '{}' ({} kg with fixed links)",
            j.name,
            format!("{:?}", j.kind).to_lowercase(),
            sig6(j.axis.x),
            sig6(j.axis.y),
            sig6(j.axis.z),
            j.effort.map_or("none".to_string(), sig6),
            j.velocity.map_or("none".to_string(), sig6),
            sig6(j.damping),
            sig6(j.friction),
            j.child_link,
            sig6(j.inertia.mass)
        );
    }
    let _ = writeln!(out, "links:");
    for (n, m) in &arm.links {
        let _ = writeln!(out, "  {n:<22} {} kg", sig6(*m));
    }
    let _ = writeln!(
        out,
        "total mass {} kg ({} kg moving)",
        sig6(arm.total_mass()),
        sig6(arm.moving_mass())
    );
    let fmt = |v: &[f64]| v.iter().map(|x| sig6(*x)).collect::<Vec<_>>().join(", ");
    let _ = writeln!(out, "\nq  = [{}]\nqd = [{}]", fmt(&s.q), fmt(&s.qd));
    let _ = writeln!(
        out,
        "tool frame '{}' at ({}) m",
        arm.tool.link,
        fmt(&s.position)
    );
    let rot: Vec<Vec<f64>> = s.rotation.iter().map(|r| r.to_vec()).collect();
    matrix_text(&mut out, "tool rotation (world from tool)", &rot);
    matrix_text(
        &mut out,
        "J (rows: linear x y z, angular x y z; world axes at the tool origin)",
        &s.jacobian,
    );
    matrix_text(&mut out, "M(q)", &s.mass_matrix);
    let _ = writeln!(
        out,
        "v(q, qd) (gravity, Coriolis, centrifugal, damping) = [{}]",
        fmt(&s.bias)
    );
    out
}
