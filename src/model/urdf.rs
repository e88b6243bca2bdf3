//! Reading a URDF into an [`Arm`]: the chain from the root link to the tool link, fixed
//! joints folded into the bodies they attach to, anything unsupported a clear error.

use super::geometry::{shapes_of, visuals_of};
use super::mesh::MeshPaths;
use super::{Arm, Inertia, Joint, JointKind, PlacedShape, PlacedVisual, ToolFrame};
use nalgebra::{Isometry3, Matrix3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};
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
    /// A joint to lock is not off the tool chain, or its position is outside its limits.
    #[error("{path}: {message}")]
    Locked {
        /// The file.
        path: String,
        /// Which joint and why.
        message: String,
    },
    /// The tool link named is not in the URDF.
    #[error("{path}: no link named '{link}' for the tool (links: {})", links.join(", "))]
    UnknownTool {
        /// The file.
        path: String,
        /// The link named.
        link: String,
        /// The URDF's links.
        links: Vec<String>,
    },
}

/// What is wrong with a URDF, before the file's name is attached.
pub(super) enum Fault {
    Unsupported(String),
    Locked(String),
    UnknownTool { link: String, links: Vec<String> },
}

impl From<String> for Fault {
    fn from(message: String) -> Self {
        Self::Unsupported(message)
    }
}

impl Fault {
    fn at(self, path: &str) -> ModelError {
        let path = path.to_string();
        match self {
            Self::Unsupported(message) => ModelError::Unsupported { path, message },
            Self::Locked(message) => ModelError::Locked { path, message },
            Self::UnknownTool { link, links } => ModelError::UnknownTool { path, link, links },
        }
    }
}

pub(super) fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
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
        Self::from_urdf_file_locked(path, tool, &BTreeMap::new())
    }

    /// Reads URDF text; `origin` names it in errors.
    pub fn from_urdf_str(text: &str, tool: Option<&str>, origin: &str) -> Result<Self, ModelError> {
        Self::from_urdf_str_locked(text, tool, &BTreeMap::new(), origin)
    }

    /// Reads a URDF file, locking the joints off the tool chain at the positions `locked`
    /// gives (rad or m; 0 for the others; a mimic joint follows its locked master).
    pub fn from_urdf_file_locked(
        path: &Path,
        tool: Option<&str>,
        locked: &BTreeMap<String, f64>,
    ) -> Result<Self, ModelError> {
        Self::from_urdf_file_with(path, tool, locked, &[])
    }

    /// [`Self::from_urdf_file_locked`], with `package_paths` searched first for
    /// `package://` meshes (before `ROS_PACKAGE_PATH` and `AMENT_PREFIX_PATH`); relative
    /// mesh paths are from the URDF's folder.
    pub fn from_urdf_file_with(
        path: &Path,
        tool: Option<&str>,
        locked: &BTreeMap<String, f64>,
        package_paths: &[PathBuf],
    ) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|e| ModelError::Read {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let meshes = MeshPaths::new(dir, package_paths);
        Self::from_urdf_str_in(&text, tool, locked, &path.display().to_string(), &meshes)
    }

    /// [`Self::from_urdf_file_locked`] for URDF text; `origin` names it in errors, and
    /// relative mesh paths are from the working folder.
    pub fn from_urdf_str_locked(
        text: &str,
        tool: Option<&str>,
        locked: &BTreeMap<String, f64>,
        origin: &str,
    ) -> Result<Self, ModelError> {
        let meshes = MeshPaths::new(Path::new("."), &[]);
        Self::from_urdf_str_in(text, tool, locked, origin, &meshes)
    }

    /// URDF text whose meshes are found through `meshes`.
    pub fn from_urdf_str_in(
        text: &str,
        tool: Option<&str>,
        locked: &BTreeMap<String, f64>,
        origin: &str,
        meshes: &MeshPaths,
    ) -> Result<Self, ModelError> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| ModelError::Read {
            path: origin.to_string(),
            message: format!("not a valid URDF: {e}"),
        })?;
        build(&robot, tool, locked, meshes).map_err(|f| f.at(origin))
    }
}

/// A URDF's links and joints as a tree, checked: supported joint types, known links, one
/// parent per link, one root.
struct Tree<'a> {
    robot: &'a Robot,
    links: HashMap<&'a str, &'a urdf_rs::Link>,
    parent_joint: HashMap<&'a str, &'a urdf_rs::Joint>,
    children: HashMap<&'a str, Vec<&'a urdf_rs::Joint>>,
    base: &'a str,
}

fn check_joint(j: &urdf_rs::Joint, links: &HashMap<&str, &urdf_rs::Link>) -> Result<(), Fault> {
    if let JointType::Floating | JointType::Planar | JointType::Spherical = j.joint_type {
        return Err(format!(
            "joint '{}' is {:?}: only revolute, continuous, prismatic and fixed joints are supported",
            j.name, j.joint_type
        )
        .into());
    }
    if j.parent.link == j.child.link {
        return Err(format!(
            "joint '{}' has link '{}' as both its parent and its child",
            j.name, j.parent.link
        )
        .into());
    }
    for l in [&j.parent.link, &j.child.link] {
        if !links.contains_key(l.as_str()) {
            return Err(
                format!("joint '{}' names link '{l}', which does not exist", j.name).into(),
            );
        }
    }
    Ok(())
}

impl<'a> Tree<'a> {
    fn new(robot: &'a Robot) -> Result<Self, Fault> {
        let links: HashMap<&str, &urdf_rs::Link> =
            robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
        if links.len() != robot.links.len() {
            return Err(String::from("two links have the same name").into());
        }
        let mut parent_joint = HashMap::new();
        let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        for j in &robot.joints {
            check_joint(j, &links)?;
            if parent_joint.insert(j.child.link.as_str(), j).is_some() {
                return Err(format!(
                    "link '{}' is the child of two joints: closed kinematic loops are not supported",
                    j.child.link
                )
                .into());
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
            [] => return Err(String::from("no root link: the joints form a closed loop").into()),
            many => {
                return Err(format!(
                    "several root links ({}): the URDF must be one tree",
                    many.join(", ")
                )
                .into())
            }
        };
        let tree = Self {
            robot,
            links,
            parent_joint,
            children,
            base,
        };
        tree.check_connected()?;
        Ok(tree)
    }

    /// Every link hangs from the base: one that does not is on a cycle of joints (each
    /// link has one parent at most), which is named. Checked before any traversal.
    fn check_connected(&self) -> Result<(), Fault> {
        let mut reached = std::collections::HashSet::from([self.base]);
        let mut stack = vec![self.base];
        while let Some(at) = stack.pop() {
            for j in self.children.get(at).into_iter().flatten() {
                if reached.insert(j.child.link.as_str()) {
                    stack.push(j.child.link.as_str());
                }
            }
        }
        let Some(off) = self
            .robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .find(|l| !reached.contains(l))
        else {
            return Ok(());
        };
        // up the parents from a link off the tree: every link there has a parent, so
        // the walk comes back to a joint it has seen
        let mut seen: Vec<&str> = Vec::new();
        let mut at = off;
        while let Some(j) = self.parent_joint.get(at) {
            if let Some(first) = seen.iter().position(|&n| n == j.name) {
                let cycle = seen[first..].iter().rev().copied().collect::<Vec<_>>();
                return Err(format!(
                    "joints {} form a cycle: the URDF must be one tree",
                    cycle.join(" -> ")
                )
                .into());
            }
            seen.push(j.name.as_str());
            at = j.parent.link.as_str();
        }
        Err(format!("link '{off}' is not connected to the base '{}'", self.base).into())
    }

    /// The tool link: the one named, or the end of the chain when the tree is one.
    fn tool_link(&self, tool: Option<&str>) -> Result<String, Fault> {
        if let Some(t) = tool {
            if !self.links.contains_key(t) {
                return Err(Fault::UnknownTool {
                    link: t.to_string(),
                    links: self.robot.links.iter().map(|l| l.name.clone()).collect(),
                });
            }
            return Ok(t.to_string());
        }
        let mut at = self.base;
        loop {
            match self.children.get(at).map(Vec::as_slice) {
                None | Some([]) => return Ok(at.to_string()),
                Some([one]) => at = one.child.link.as_str(),
                Some(_) => {
                    return Err(format!(
                    "link '{at}' has several children: name the tool link (--tool or end_effector)"
                )
                    .into())
                }
            }
        }
    }

    /// The movable joints from the base to `tool_link`, and the movable joints off that
    /// path (grippers, fingers, sensor mounts) with the positions they are locked at: the
    /// one `positions` gives, a mimic joint's from its master, 0 for the rest. Locked
    /// joints fold into their parent body like fixed joints. A mimic joint may be off the
    /// path only.
    fn chain(
        &self,
        tool_link: &str,
        positions: &BTreeMap<String, f64>,
    ) -> Result<(Vec<&'a urdf_rs::Joint>, Locked), Fault> {
        let mut path: Vec<&urdf_rs::Joint> = Vec::new();
        let mut at = tool_link;
        while let Some(j) = self.parent_joint.get(at) {
            path.push(j);
            at = j.parent.link.as_str();
        }
        path.reverse();
        let movable: Vec<&urdf_rs::Joint> = path
            .into_iter()
            .filter(|j| j.joint_type != JointType::Fixed)
            .collect();
        if let Some(j) = movable.iter().find(|j| j.mimic.is_some()) {
            return Err(format!(
                "joint '{}' is a mimic joint on the chain from '{}' to the tool '{tool_link}': not supported",
                j.name, self.base
            )
            .into());
        }
        let on_path: HashSet<&str> = movable.iter().map(|j| j.name.as_str()).collect();
        let off: Vec<&urdf_rs::Joint> = self
            .robot
            .joints
            .iter()
            .filter(|j| j.joint_type != JointType::Fixed && !on_path.contains(j.name.as_str()))
            .collect();
        if let Some(name) = positions
            .keys()
            .find(|n| !off.iter().any(|j| &j.name == *n))
        {
            let names: Vec<&str> = off.iter().map(|j| j.name.as_str()).collect();
            let those = if names.is_empty() {
                "there are none".to_string()
            } else {
                format!("those are: {}", names.join(", "))
            };
            return Err(Fault::Locked(format!(
                "locked names joint '{name}', which is not a movable joint off the chain to the tool '{tool_link}' ({those})"
            )));
        }
        let mut locked = Locked::new();
        for j in &off {
            let value = match (&j.mimic, positions.get(&j.name)) {
                (_, Some(&v)) => v,
                (Some(m), None) => {
                    let master = positions.get(&m.joint).copied().unwrap_or(0.0);
                    master * m.multiplier.unwrap_or(1.0) + m.offset.unwrap_or(0.0)
                }
                (None, None) => 0.0,
            };
            if let Some((lo, hi)) = limits(j)? {
                if !(lo..=hi).contains(&value) {
                    return Err(Fault::Locked(format!(
                        "joint '{}' locked at {value}, outside its limits [{lo}, {hi}]",
                        j.name
                    )));
                }
            }
            locked.insert(j.name.clone(), value);
        }
        Ok((movable, locked))
    }

    /// Which body every link belongs to (`None`: the base, `Some(i)`: the body moved by
    /// the `i`-th movable joint) and where in its frame; and each movable joint's frame in
    /// its parent body.
    fn placement(
        &self,
        movable: &[&urdf_rs::Joint],
        locked: &Locked,
    ) -> (Placement<'a>, Vec<Isometry3<f64>>) {
        let body_of_joint: HashMap<&str, usize> = movable
            .iter()
            .enumerate()
            .map(|(i, j)| (j.name.as_str(), i))
            .collect();
        let mut placement = HashMap::new();
        let mut joint_frames = vec![Isometry3::identity(); movable.len()];
        let mut stack = vec![(self.base, None::<usize>, Isometry3::identity())];
        while let Some((link, body, body_from_link)) = stack.pop() {
            placement.insert(link, (body, body_from_link));
            for j in self.children.get(link).into_iter().flatten() {
                let body_from_joint = body_from_link * pose(&j.origin);
                if let Some(&i) = body_of_joint.get(j.name.as_str()) {
                    joint_frames[i] = body_from_joint;
                    stack.push((j.child.link.as_str(), Some(i), Isometry3::identity()));
                } else {
                    let at = locked
                        .get(&j.name)
                        .map_or_else(Isometry3::identity, |&v| joint_motion(j, v));
                    stack.push((j.child.link.as_str(), body, body_from_joint * at));
                }
            }
        }
        (placement, joint_frames)
    }
}

/// The locked joints and their positions.
type Locked = BTreeMap<String, f64>;

/// The motion of a revolute or prismatic joint at position `v` about or along its axis.
fn joint_motion(j: &urdf_rs::Joint, v: f64) -> Isometry3<f64> {
    let axis = Vector3::from(j.axis.xyz.0);
    let axis = axis.try_normalize(1e-12).unwrap_or(Vector3::z());
    if j.joint_type == JointType::Prismatic {
        Isometry3::translation(axis.x * v, axis.y * v, axis.z * v)
    } else {
        Isometry3::rotation(axis * v)
    }
}

/// Each link's body and pose in the body frame.
type Placement<'a> = HashMap<&'a str, (Option<usize>, Isometry3<f64>)>;

/// The bodies' inertias and collision shapes, and the base's shapes.
struct Bodies {
    inertias: Vec<Inertia>,
    shapes: Vec<Vec<PlacedShape>>,
    base_shapes: Vec<PlacedShape>,
    visuals: Vec<Vec<PlacedVisual>>,
    base_visuals: Vec<PlacedVisual>,
}

/// Every link folded into the body it is fixed to.
fn bodies(
    robot: &Robot,
    placement: &Placement,
    n: usize,
    meshes: &MeshPaths,
) -> Result<Bodies, Fault> {
    let mut inertias = vec![Inertia::zero(); n];
    let mut shapes: Vec<Vec<PlacedShape>> = vec![Vec::new(); n];
    let mut base_shapes = Vec::new();
    let mut visuals: Vec<Vec<PlacedVisual>> = vec![Vec::new(); n];
    let mut base_visuals = Vec::new();
    for l in &robot.links {
        let (body, body_from_link) = placement[l.name.as_str()];
        let placed = shapes_of(l, &body_from_link, meshes)?;
        let drawn = visuals_of(l, &body_from_link, meshes, &robot.materials)?;
        match body {
            Some(i) => {
                inertias[i] = inertias[i].combine(&link_inertia(l).transformed(&body_from_link));
                shapes[i].extend(placed);
                visuals[i].extend(drawn);
            }
            None => {
                base_shapes.extend(placed);
                base_visuals.extend(drawn);
            }
        }
        if l.inertial.mass.value < 0.0 || !l.inertial.mass.value.is_finite() {
            return Err(format!(
                "link '{}' has mass {}: must be >= 0",
                l.name, l.inertial.mass.value
            )
            .into());
        }
    }
    Ok(Bodies {
        inertias,
        shapes,
        base_shapes,
        visuals,
        base_visuals,
    })
}

/// A URDF bound that means something: positive and finite (0, the default, is none).
fn positive(v: f64) -> Option<f64> {
    (v.is_finite() && v > 0.0).then_some(v)
}

/// A joint's limits: none for continuous joints or infinite bounds.
fn limits(j: &urdf_rs::Joint) -> Result<Option<(f64, f64)>, Fault> {
    match j.joint_type {
        JointType::Continuous => Ok(None),
        _ if j.limit.lower.is_finite() && j.limit.upper.is_finite() => {
            if j.limit.lower > j.limit.upper {
                return Err(format!(
                    "joint '{}': lower limit {} is above the upper limit {}",
                    j.name, j.limit.lower, j.limit.upper
                )
                .into());
            }
            Ok(Some((j.limit.lower, j.limit.upper)))
        }
        _ => Ok(None),
    }
}

fn build(
    robot: &Robot,
    tool: Option<&str>,
    positions: &Locked,
    meshes: &MeshPaths,
) -> Result<Arm, Fault> {
    let tree = Tree::new(robot)?;
    let tool_link = tree.tool_link(tool)?;
    let (movable, locked) = tree.chain(&tool_link, positions)?;
    let (placement, joint_frames) = tree.placement(&movable, &locked);
    let Bodies {
        inertias,
        mut shapes,
        base_shapes,
        mut visuals,
        base_visuals,
    } = bodies(robot, &placement, movable.len(), meshes)?;
    let mut joints = Vec::with_capacity(movable.len());
    for (i, j) in movable.iter().enumerate() {
        // mass anywhere below this joint?
        let below: f64 = inertias[i..].iter().map(|m| m.mass).sum();
        if below <= 0.0 {
            return Err(format!(
                "joint '{}' moves link '{}', but nothing below it has mass: the mass matrix would be singular",
                j.name, j.child.link
            )
            .into());
        }
        let axis = Unit::try_new(Vector3::from(j.axis.xyz.0), 1e-12)
            .ok_or_else(|| format!("joint '{}' has a zero axis", j.name))?;
        joints.push(Joint {
            name: j.name.clone(),
            kind: if j.joint_type == JointType::Prismatic {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            },
            parent_from_joint: joint_frames[i],
            axis,
            limits: limits(j)?,
            damping: j.dynamics.as_ref().map_or(0.0, |d| d.damping),
            effort: positive(j.limit.effort),
            velocity: positive(j.limit.velocity),
            friction: j.dynamics.as_ref().map_or(0.0, |d| d.friction.max(0.0)),
            child_link: j.child.link.clone(),
            inertia: inertias[i],
            shapes: std::mem::take(&mut shapes[i]),
            visuals: std::mem::take(&mut visuals[i]),
        });
    }
    let (tool_body, body_from_tool) = placement[tool_link.as_str()];
    Ok(Arm {
        name: robot.name.clone(),
        base_link: tree.base.to_string(),
        base_shapes,
        base_visuals,
        joints,
        tool: ToolFrame {
            link: tool_link,
            body: tool_body,
            body_from_tool,
        },
        gravity: Vector3::new(0.0, 0.0, -9.81),
        locked,
        links: robot
            .links
            .iter()
            .map(|l| (l.name.clone(), l.inertial.mass.value))
            .collect(),
    })
}
