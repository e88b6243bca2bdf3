//! Why a plant cannot be built.

use super::spec::Sign;
use super::MAX_PLANTS_PER_WORLD;

/// Why a plant cannot be built: a setting out of range, or a shape Rapier cannot collide.
#[derive(Clone, Debug, thiserror::Error, PartialEq)]
pub enum SimError {
    /// The start position does not have one value per joint.
    #[error("q0 has {q0} values, the arm has {joints} joints")]
    JointCount {
        /// Values given.
        q0: usize,
        /// Movable joints.
        joints: usize,
    },
    /// The physics step is not a positive number.
    #[error("dt must be positive, found {0}")]
    Step(f64),
    /// A count that must be at least one is zero.
    #[error("{0} must be at least 1")]
    ZeroCount(&'static str),
    /// A number of the contact body breaks its sign rule.
    #[error("contact body {name} must be {rule}, found {value}")]
    ContactBody {
        /// The setting.
        name: &'static str,
        /// What it must be.
        rule: Sign,
        /// What it is.
        value: f64,
    },
    /// The robot's joint servo cannot run as set.
    #[error("arm.interface: {0}")]
    Servo(super::servo::ServoError),
    /// The contact normal has no direction.
    #[error("the contact normal must be a nonzero vector")]
    ZeroNormal,
    /// The contact body's box has a side that is not positive.
    #[error("the contact body's half extents must be positive, found {0:?}")]
    HalfExtents([f64; 3]),
    /// The explicit spring-damper would be unstable at this step.
    #[error(
        "the physics time step {dt} s is too large for the contact body (K = {stiffness} N/m, C = {damping} N s/m, M = {mass} kg): \
         its explicit spring-damper would be unstable; use dt below {:.3e} s (omega_n dt <= 0.15 keeps it within 1%), \
         or the trapezoidal integrator",
        0.15 / (.stiffness / .mass).sqrt()
    )]
    UnstableSpring {
        /// The physics step, s.
        dt: f64,
        /// `K_E`, N/m.
        stiffness: f64,
        /// `C_E`, N s/m.
        damping: f64,
        /// `M_E`, kg.
        mass: f64,
    },
    /// A mesh whose vertices span no volume, as its convex hull.
    #[error("mesh '{0}': no convex hull (its vertices are flat or too few)")]
    NoConvexHull(String),
    /// A mesh parry cannot build as triangles.
    #[error("mesh '{uri}': {reason}")]
    Triangles {
        /// The mesh.
        uri: String,
        /// parry's reason.
        reason: String,
    },
    /// Rapier could not join a link to its parent.
    #[error("joint '{0}' could not be built")]
    Joint(String),
    /// The tool has nothing to touch with.
    #[error(
        "neither the tool link '{0}' nor the body that carries it has a collision shape: the contact needs one"
    )]
    NoToolShape(String),
    /// Rapier built no multibody for the arm.
    #[error("the arm has no multibody")]
    NoMultibody,
    /// A shared world has no free slot.
    #[error("a world holds at most {MAX_PLANTS_PER_WORLD} plants")]
    WorldFull,
}
