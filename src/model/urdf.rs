//! Reading a URDF into an [`Arm`]: the chain from the root link to the tool link, fixed
//! joints folded into the bodies they attach to, anything unsupported a clear error.

use super::{Arm, Inertia, Joint, JointKind, PlacedShape, Shape, ToolFrame};
use nalgebra::{Isometry3, Matrix3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::Path;
use urdf_rs::{JointType, Robot};

/// Why a URDF cannot be used.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ModelError {
    /// The file could not be read or parsed.
    #[error("{path}: {message}")]
    Read {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// The URDF is valid but describes something the testbench does not support, or is
    /// inconsistent.
    #[error("{path}: {message}")]
    Unsupported {
        /// The file.
        path: String,
        /// What, naming the link or joint.
        message: String,
    },
}

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, pi, ya),
    )
}

fn link_inertia(l: &urdf_rs::Link) -> Inertia {
    let i = &l.inertial.inertia;
    let local = Inertia {
        mass: l.inertial.mass.value,
        com: Point3::origin(),
        inertia: Matrix3::new(
            i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
        ),
    };
    local.transformed(&pose(&l.inertial.origin))
}

impl Arm {
    /// Reads a URDF file. `tool` names the tool link; by default the last link of the
    /// chain (the URDF must then be a single chain).
    pub fn from_urdf_file(path: &Path, tool: Option<&str>) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|e| ModelError::Read {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_urdf_str(&text, tool, &path.display().to_string())
    }

    /// Reads URDF text; `origin` names it in errors.
    pub fn from_urdf_str(text: &str, tool: Option<&str>, origin: &str) -> Result<Self, ModelError> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| ModelError::Read {
            path: origin.to_string(),
            message: format!("not a valid URDF: {e}"),
        })?;
        build(&robot, tool).map_err(|message| ModelError::Unsupported {
            path: origin.to_string(),
            message,
        })
    }
}

fn shapes_of(
    l: &urdf_rs::Link,
    body_from_link: &Isometry3<f64>,
) -> Result<Vec<PlacedShape>, String> {
    let mut out = Vec::new();
    for c in &l.collision {
        let shape = match &c.geometry {
            urdf_rs::Geometry::Box { size } => Shape::Box { size: size.0 },
            urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
                radius: *radius,
                length: *length,
            },
            urdf_rs::Geometry::Capsule { radius, length } => Shape::Capsule {
                radius: *radius,
                length: *length,
            },
            urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius: *radius },
            urdf_rs::Geometry::Mesh { filename, .. } => {
                return Err(format!(
                    "link '{}': mesh collision geometry ('{filename}') is not supported; use boxes, cylinders, capsules or spheres",
                    l.name
                ))
            }
        };
        out.push(PlacedShape {
            shape,
            body_from_shape: body_from_link * pose(&c.origin),
            link: l.name.clone(),
        });
    }
    Ok(out)
}

fn build(robot: &Robot, tool: Option<&str>) -> Result<Arm, String> {
    let links: HashMap<&str, &urdf_rs::Link> =
        robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    if links.len() != robot.links.len() {
        return Err("two links have the same name".into());
    }
    // every joint: supported type, no mimic, known links, one parent per link
    let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
    let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    for j in &robot.joints {
        match j.joint_type {
            JointType::Floating | JointType::Planar | JointType::Spherical => {
                return Err(format!(
                    "joint '{}' is {:?}: only revolute, continuous, prismatic and fixed joints are supported",
                    j.name, j.joint_type
                ))
            }
            _ => {}
        }
        if j.mimic.is_some() {
            return Err(format!(
                "joint '{}' is a mimic joint: not supported",
                j.name
            ));
        }
        for l in [&j.parent.link, &j.child.link] {
            if !links.contains_key(l.as_str()) {
                return Err(format!(
                    "joint '{}' names link '{l}', which does not exist",
                    j.name
                ));
            }
        }
        if parent_joint.insert(j.child.link.as_str(), j).is_some() {
            return Err(format!(
                "link '{}' is the child of two joints: closed kinematic loops are not supported",
                j.child.link
            ));
        }
        children.entry(j.parent.link.as_str()).or_default().push(j);
    }
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|l| !parent_joint.contains_key(l))
        .collect();
    let base = match roots.as_slice() {
        [one] => *one,
        [] => return Err("no root link: the joints form a closed loop".into()),
        many => {
            return Err(format!(
                "several root links ({}): the URDF must be one tree",
                many.join(", ")
            ))
        }
    };
    // the tool link
    let tool_link: String = match tool {
        Some(t) => {
            if !links.contains_key(t) {
                let names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
                return Err(format!(
                    "no link named '{t}' for the tool (links: {})",
                    names.join(", ")
                ));
            }
            t.to_string()
        }
        None => {
            let mut at = base;
            loop {
                match children.get(at).map(Vec::as_slice) {
                    None | Some([]) => break at.to_string(),
                    Some([one]) => at = one.child.link.as_str(),
                    Some(_) => {
                        return Err(format!(
                            "link '{at}' has several children: name the tool link (--tool or end_effector)"
                        ))
                    }
                }
            }
        }
    };
    // path from the base to the tool
    let mut path: Vec<&urdf_rs::Joint> = Vec::new();
    let mut at = tool_link.as_str();
    while let Some(j) = parent_joint.get(at) {
        path.push(j);
        at = j.parent.link.as_str();
    }
    path.reverse();
    let on_path: std::collections::HashSet<&str> = path.iter().map(|j| j.name.as_str()).collect();
    for j in &robot.joints {
        if j.joint_type != JointType::Fixed && !on_path.contains(j.name.as_str()) {
            return Err(format!(
                "joint '{}' moves link '{}', which is not on the chain from '{base}' to the tool '{tool_link}'",
                j.name, j.child.link
            ));
        }
    }
    // which body every link belongs to and where: walk the tree from the base
    // body index: None = base, Some(i) = i-th movable joint of the path
    let movable: Vec<&urdf_rs::Joint> = path
        .iter()
        .copied()
        .filter(|j| j.joint_type != JointType::Fixed)
        .collect();
    let body_of_joint: HashMap<&str, usize> = movable
        .iter()
        .enumerate()
        .map(|(i, j)| (j.name.as_str(), i))
        .collect();
    let mut placement: HashMap<&str, (Option<usize>, Isometry3<f64>)> = HashMap::new();
    let mut stack = vec![(base, None::<usize>, Isometry3::identity())];
    // joints from a body frame to the next movable joint's frame
    let mut joint_frames: HashMap<usize, Isometry3<f64>> = HashMap::new();
    while let Some((link, body, body_from_link)) = stack.pop() {
        placement.insert(link, (body, body_from_link));
        for j in children.get(link).into_iter().flatten() {
            let body_from_joint = body_from_link * pose(&j.origin);
            if let Some(&i) = body_of_joint.get(j.name.as_str()) {
                joint_frames.insert(i, body_from_joint);
                stack.push((j.child.link.as_str(), Some(i), Isometry3::identity()));
            } else {
                stack.push((j.child.link.as_str(), body, body_from_joint));
            }
        }
    }
    let mut inertias = vec![Inertia::zero(); movable.len()];
    let mut shapes: Vec<Vec<PlacedShape>> = vec![Vec::new(); movable.len()];
    let mut base_shapes = Vec::new();
    for l in &robot.links {
        let (body, body_from_link) = placement[l.name.as_str()];
        let placed = shapes_of(l, &body_from_link)?;
        match body {
            Some(i) => {
                inertias[i] = inertias[i].combine(&link_inertia(l).transformed(&body_from_link));
                shapes[i].extend(placed);
            }
            None => base_shapes.extend(placed),
        }
        if l.inertial.mass.value < 0.0 || !l.inertial.mass.value.is_finite() {
            return Err(format!(
                "link '{}' has mass {}: must be >= 0",
                l.name, l.inertial.mass.value
            ));
        }
    }
    let mut joints = Vec::with_capacity(movable.len());
    for (i, j) in movable.iter().enumerate() {
        // mass anywhere below this joint?
        let below: f64 = inertias[i..].iter().map(|m| m.mass).sum();
        if below <= 0.0 {
            return Err(format!(
                "joint '{}' moves link '{}', but nothing below it has mass: the mass matrix would be singular",
                j.name, j.child.link
            ));
        }
        let axis = Vector3::from(j.axis.xyz.0);
        let axis = Unit::try_new(axis, 1e-12)
            .ok_or_else(|| format!("joint '{}' has a zero axis", j.name))?;
        let limits = match j.joint_type {
            JointType::Continuous => None,
            _ if j.limit.lower.is_finite() && j.limit.upper.is_finite() => {
                if j.limit.lower > j.limit.upper {
                    return Err(format!(
                        "joint '{}': lower limit {} is above the upper limit {}",
                        j.name, j.limit.lower, j.limit.upper
                    ));
                }
                Some((j.limit.lower, j.limit.upper))
            }
            _ => None,
        };
        joints.push(Joint {
            name: j.name.clone(),
            kind: if j.joint_type == JointType::Prismatic {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            },
            parent_from_joint: joint_frames[&i],
            axis,
            limits,
            damping: j.dynamics.as_ref().map_or(0.0, |d| d.damping),
            child_link: j.child.link.clone(),
            inertia: inertias[i],
            shapes: std::mem::take(&mut shapes[i]),
        });
    }
    let (tool_body, body_from_tool) = placement[tool_link.as_str()];
    Ok(Arm {
        name: robot.name.clone(),
        base_link: base.to_string(),
        base_shapes,
        joints,
        tool: ToolFrame {
            link: tool_link,
            body: tool_body,
            body_from_tool,
        },
        gravity: Vector3::new(0.0, 0.0, -9.81),
        links: robot
            .links
            .iter()
            .map(|l| (l.name.clone(), l.inertial.mass.value))
            .collect(),
    })
}
