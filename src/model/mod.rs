//! The arm as the controller knows it: a serial chain read from a URDF, with forward
//! kinematics, the tool Jacobian and `Jdot qdot`, the mass matrix (CRBA) and the bias
//! forces (RNEA).
//!
//! Frames follow rerun's naming: `world_from_body` maps body coordinates to world
//! coordinates. Spatial vectors are Featherstone's, expressed in world axes at the world
//! origin: motion `[angular; linear]`, force `[moment; force]`.

mod collada;
mod crba;
mod geometry;
mod jacobian;
mod kinematics;
mod mesh;
mod rnea;
mod spatial;
mod urdf;

pub use jacobian::ToolMotion;
pub use kinematics::Frames;
pub use mesh::{MeshError, MeshFile, MeshPaths, TriangleMesh};
pub use urdf::ModelError;

use nalgebra::{Isometry3, Matrix3, Point3, Unit, Vector3};
use serde::Serialize;

/// What a movable joint does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum JointKind {
    /// Rotation about the axis, in rad (URDF `revolute` and `continuous`).
    Revolute,
    /// Translation along the axis, in m.
    Prismatic,
}

/// A collision primitive of a body, from the URDF's `<collision>` elements.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Shape {
    /// Full side lengths, m.
    Box {
        /// Side lengths along x, y, z.
        size: [f64; 3],
    },
    /// A cylinder along the local z axis.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Length, m.
        length: f64,
    },
    /// A capsule along the local z axis (length of the cylindrical part).
    Capsule {
        /// Radius, m.
        radius: f64,
        /// Length of the cylindrical part, m.
        length: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius, m.
        radius: f64,
    },
    /// A triangle mesh (`<mesh>`), scaled: the plant collides with its convex hull when
    /// the hull keeps its volume within 1%, with the triangles themselves otherwise.
    Mesh(std::sync::Arc<TriangleMesh>),
}

/// A shape placed in a body frame, with the URDF link it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedShape {
    /// The primitive.
    pub shape: Shape,
    /// Its pose in the body frame.
    pub body_from_shape: Isometry3<f64>,
    /// The URDF link that declared it.
    pub link: String,
}

/// What a `<visual>` element draws: a primitive, or a mesh file read when the recording
/// draws it (visual meshes can be large, and the simulation never needs them).
#[derive(Clone, Debug, PartialEq)]
pub enum VisualGeometry {
    /// A box, cylinder, capsule or sphere.
    Primitive(Shape),
    /// A mesh file (STL, OBJ or COLLADA) and its scale.
    Mesh {
        /// The resolved file.
        file: std::path::PathBuf,
        /// The URDF's `scale`.
        scale: [f64; 3],
    },
}

/// A `<visual>` element of a body.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedVisual {
    /// What it draws.
    pub geometry: VisualGeometry,
    /// Its pose in the body frame.
    pub body_from_visual: Isometry3<f64>,
    /// The URDF material's colour, RGBA in 0..1, when it gives one.
    pub color: Option<[f64; 4]>,
    /// The URDF link it belongs to.
    pub link: String,
}

/// Mass properties of a rigid body in its own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the body frame, m.
    pub com: Point3<f64>,
    /// Rotational inertia about the centre of mass, body axes, kg m^2.
    pub inertia: Matrix3<f64>,
}

impl Inertia {
    /// No mass.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            com: Point3::origin(),
            inertia: Matrix3::zeros(),
        }
    }

    /// The sum of two mass distributions given in the same frame (parallel-axis theorem).
    pub fn combine(&self, other: &Self) -> Self {
        let mass = self.mass + other.mass;
        if mass == 0.0 {
            return Self::zero();
        }
        let com =
            Point3::from((self.com.coords * self.mass + other.com.coords * other.mass) / mass);
        let shift = |i: &Self| {
            let d = i.com - com;
            i.inertia + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * i.mass
        };
        Self {
            mass,
            com,
            inertia: shift(self) + shift(other),
        }
    }

    /// The same distribution expressed in another frame: `target_from_self`.
    pub fn transformed(&self, target_from_self: &Isometry3<f64>) -> Self {
        let r = target_from_self.rotation.to_rotation_matrix();
        Self {
            mass: self.mass,
            com: target_from_self * self.com,
            inertia: r.matrix() * self.inertia * r.matrix().transpose(),
        }
    }
}

/// A movable joint of the chain and the body it moves.
#[derive(Clone, Debug)]
pub struct Joint {
    /// URDF joint name.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// The joint frame at `q = 0` in the frame of the previous body of the chain (or the
    /// base), with every fixed joint in between folded in.
    pub parent_from_joint: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Position limits `(lower, upper)`, none for continuous joints.
    pub limits: Option<(f64, f64)>,
    /// Viscous damping from the URDF `<dynamics damping>`, N m s/rad or N s/m.
    pub damping: f64,
    /// The actuator's torque (or force) bound, `<limit effort>`: the plant's motor saturates
    /// there; the controller does not know it.
    pub effort: Option<f64>,
    /// The joint's speed bound, `<limit velocity>`, rad/s or m/s: reported when exceeded.
    pub velocity: Option<f64>,
    /// Coulomb friction, `<dynamics friction>`, N m or N: in the plant only.
    pub friction: f64,
    /// The URDF link this joint moves (its frame is the body frame).
    pub child_link: String,
    /// Mass properties of the body, every link fixed to it included.
    pub inertia: Inertia,
    /// Collision shapes of the body.
    pub shapes: Vec<PlacedShape>,
    /// Visual elements of the body.
    pub visuals: Vec<PlacedVisual>,
}

/// The tool frame: a link fixed to one body of the chain.
#[derive(Clone, Debug)]
pub struct ToolFrame {
    /// URDF link name.
    pub link: String,
    /// Index of the joint whose body carries the tool (`None`: the base).
    pub body: Option<usize>,
    /// The tool frame in that body's frame.
    pub body_from_tool: Isometry3<f64>,
}

/// A serial arm: a fixed base and movable joints in chain order.
#[derive(Clone, Debug)]
pub struct Arm {
    /// URDF robot name.
    pub name: String,
    /// The root link.
    pub base_link: String,
    /// Collision shapes fixed to the base.
    pub base_shapes: Vec<PlacedShape>,
    /// Visual elements fixed to the base.
    pub base_visuals: Vec<PlacedVisual>,
    /// Movable joints from base to tool.
    pub joints: Vec<Joint>,
    /// The tool frame.
    pub tool: ToolFrame,
    /// Gravity in world coordinates, m/s^2 (default `(0, 0, -9.81)`).
    pub gravity: Vector3<f64>,
    /// The movable joints off the base-to-tool chain (grippers, fingers) and the positions
    /// they are locked at: their links are folded into the body they hang from, as fixed
    /// joints are.
    pub locked: std::collections::BTreeMap<String, f64>,
    /// Every link of the URDF in file order with its mass, for reports.
    pub links: Vec<(String, f64)>,
}

impl Arm {
    /// Number of movable joints (the length of `q`).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Total mass of the moving bodies, kg.
    pub fn moving_mass(&self) -> f64 {
        self.joints.iter().map(|j| j.inertia.mass).sum()
    }

    /// Total mass of every link, base included, kg.
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|(_, m)| m).sum()
    }

    /// The shapes that touch the contact body: the tool link's own, or, when the tool is a
    /// frame without geometry (a TCP link), every shape of the body that carries it.
    pub fn contact_shapes(&self) -> Vec<&PlacedShape> {
        let Some(body) = self.tool.body else {
            return Vec::new();
        };
        let shapes = &self.joints[body].shapes;
        let own: Vec<&PlacedShape> = shapes.iter().filter(|s| s.link == self.tool.link).collect();
        if own.is_empty() {
            shapes.iter().collect()
        } else {
            own
        }
    }

    /// A copy whose link masses and inertias are scaled by `1 + error[i]` (a model error
    /// under test: the controller's `M_hat`, `v_hat` against the true plant).
    pub fn with_mass_errors(&self, errors: &[f64]) -> Self {
        let mut arm = self.clone();
        for (j, e) in arm.joints.iter_mut().zip(errors) {
            j.inertia.mass *= 1.0 + e;
            j.inertia.inertia *= 1.0 + e;
        }
        arm
    }
}

impl PlacedShape {
    /// The point of the shape farthest along direction `d` (unit, body coordinates): the
    /// support point, for placing surfaces at a given gap from the tool.
    pub fn support(&self, d: &Vector3<f64>) -> Point3<f64> {
        let local_d = self.body_from_shape.rotation.inverse() * d;
        let local = match self.shape {
            Shape::Sphere { radius } => local_d * radius,
            Shape::Box { size } => Vector3::new(
                size[0] / 2.0 * local_d.x.signum(),
                size[1] / 2.0 * local_d.y.signum(),
                size[2] / 2.0 * local_d.z.signum(),
            ),
            Shape::Capsule { radius, length } => {
                Vector3::z() * (length / 2.0 * local_d.z.signum()) + local_d * radius
            }
            Shape::Cylinder { radius, length } => {
                let radial = Vector3::new(local_d.x, local_d.y, 0.0);
                let radial = if radial.norm() > 1e-12 {
                    radial.normalize() * radius
                } else {
                    Vector3::zeros()
                };
                radial + Vector3::z() * (length / 2.0 * local_d.z.signum())
            }
            Shape::Mesh(ref mesh) => mesh.support(&local_d).coords,
        };
        self.body_from_shape * Point3::from(local)
    }
}
