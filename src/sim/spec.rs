//! The plant's settings: the contact body, the world's integration, the actuators, and
//! the rules they must keep.

use super::error::SimError;
use super::sensor::SensorSpec;
use super::servo::CommandInterface;
use crate::model::Arm;
use nalgebra::Vector3;
use rapier3d_f64::prelude::IntegrationParameters;
use serde::{Deserialize, Serialize};

/// The contact body: a box of mass `mass` on a prismatic joint along `normal`, held at its
/// rest position by the spring-damper `stiffness`, `damping` (the environment
/// `E(s) = M_E s^2 + C_E s + K_E` of eq 6).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactBodySpec {
    /// `M_E`, kg (must be positive: the paper's massless stiffness is the limit of a light
    /// body).
    pub mass: f64,
    /// `C_E`, N s/m.
    pub damping: f64,
    /// `K_E`, N/m.
    pub stiffness: f64,
    /// A point of the undeformed contact surface `x_0`, world, m.
    pub surface_point: [f64; 3],
    /// Outward unit normal of the surface (from the environment towards the robot).
    pub normal: [f64; 3],
    /// Half extents of the box (along the surface's two tangents, then the normal), m.
    pub half_extents: [f64; 3],
    /// Coulomb friction coefficient between tool and surface.
    pub friction: f64,
    /// The shape of its face.
    #[serde(default)]
    pub face: Face,
}

/// The shape of the contact body's face.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum Face {
    /// Flat: the box's face.
    #[default]
    Flat,
    /// With a straight step.
    Step(Edge),
    /// Curved down from a line through `surface_point`: a convex cylinder.
    Cylinder(CylinderFace),
}

/// A convex cylindrical face: its top along a line through the body's surface point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderFace {
    /// The unit direction of its axis, in the face, world.
    pub axis: [f64; 3],
    /// Its radius, m.
    pub radius: f64,
}

/// A straight step in the contact body's face.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Edge {
    /// A point of the step's line in the undeformed face, world, m.
    pub point: [f64; 3],
    /// The unit direction across the line, in the face, world: beyond the line along it
    /// the face is `height` higher.
    pub across: [f64; 3],
    /// Height of the step, m (negative: a step down).
    pub height: f64,
}

/// How the contact body's spring-damper `M_E xdd + C_E xd + K_E x = f` advances over a
/// physics step `h`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Integrator {
    /// The trapezoidal rule (Newmark's average acceleration, `beta = 1/4`): stable at any
    /// step, no numerical damping, and the body's inertia `M_E` unchanged at high
    /// frequency. The plant applies `-K_E x - C_E xd` from the start of the step to a body
    /// of mass `M_E + K_E h^2/4 + C_E h/2`, which gives exactly the trapezoidal position
    /// sequence `M_E d2x + C_E (x+ - x-)/(2h) + K_E (x+ + 2x + x-)/4 = f` (docs/plant.md).
    #[default]
    Trapezoidal,
    /// Symplectic Euler: the force from the start of the step on the body's own mass.
    /// Stable only while `K_E h^2/M_E < 4 - 2 C_E h/M_E`.
    Explicit,
}

impl Integrator {
    /// The mass the plant gives the contact body so that its step is this integrator's.
    pub fn body_mass(self, c: &ContactBodySpec, h: f64) -> f64 {
        self.step_mass(c.mass, c.damping, c.stiffness, h)
    }

    /// [`Self::body_mass`] of a body of mass `mass` on the spring-damper `stiffness`,
    /// `damping`.
    pub fn step_mass(self, mass: f64, damping: f64, stiffness: f64, h: f64) -> f64 {
        match self {
            Self::Trapezoidal => mass + stiffness * h * h / 4.0 + damping * h / 2.0,
            Self::Explicit => mass,
        }
    }

    /// The relative error of the natural frequency of an undamped body on a spring that
    /// this integrator gives at `omega_n h = omega_dt`: the step's eigenvalues are
    /// `exp(+-i w h)` with `tan(w h/2) = omega_n h/2` (trapezoidal) or `sin(w h/2) = omega_n
    /// h/2` (explicit; `None` from `omega_n h >= 2` on, where it is unstable).
    pub fn frequency_error(self, omega_dt: f64) -> Option<f64> {
        let half = omega_dt / 2.0;
        match self {
            Self::Trapezoidal => Some(half.atan() / half - 1.0),
            Self::Explicit => (half < 1.0).then(|| half.asin() / half - 1.0),
        }
    }
}

/// What a collision mesh of the tool collides as.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum MeshContact {
    /// Its convex hull, as MuJoCo does: one convex shape whatever the triangle count, so a
    /// contact costs what a primitive's does, and a flat face gives one manifold. A
    /// concave part (between two fingers, say) is filled in.
    #[default]
    ConvexHull,
    /// The convex parts of parry's approximate convex decomposition (VHACD): concave
    /// shapes kept, at the cost of a few convex shapes and a slower load.
    ConvexDecomposition,
    /// The triangles themselves (parry's `TriMesh`, which collides as a surface with no
    /// inside): exact, but each contact costs a search of the triangles near it, and a
    /// face pressed on a box gives many manifolds (docs/plant.md).
    Triangles,
}

/// Settings of the physics.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PhysicsSpec {
    /// Physics time step, s.
    pub dt: f64,
    /// Rapier solver iterations (each one a substep). One keeps the environment's
    /// spring-damper, applied once per step, exactly symplectic Euler; more substeps
    /// integrate that held force differently and lose damping (docs/plant.md).
    pub solver_iterations: usize,
    /// Natural frequency of Rapier's contact constraint softness, Hz ([`CONTACT_FREQUENCY`]).
    pub contact_frequency: f64,
    /// The contact body's integration.
    pub integrator: Integrator,
    /// The URDF's actuator limits and joint friction, each on or off.
    pub actuators: Actuators,
    /// What the tool's collision meshes collide as.
    pub mesh_contact: MeshContact,
    /// Physics steps per sample of the force sensor: it reads the force every
    /// `sensor_every` steps (and before the first) and holds its reading in between, so
    /// that a finer physics step keeps the sensor of the coarser one (its noise draws and
    /// its filter; the step check, docs/plant.md).
    pub sensor_every: usize,
}

/// Which of the URDF's actuator properties the plant models (the controller knows none).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Actuators {
    /// Joint torques cut to `<limit effort>`.
    pub effort: bool,
    /// Joint speeds over `<limit velocity>` reported (they are not stopped).
    pub velocity: bool,
    /// Coulomb friction `<dynamics friction>` at each joint.
    pub friction: bool,
}

impl Default for Actuators {
    fn default() -> Self {
        Self {
            effort: true,
            velocity: true,
            friction: true,
        }
    }
}

/// Rapier's contact softness, Hz. Its soft contact is a spring `m_p (2 pi f)^2` with
/// damping ratio 1 on the constraint's projected mass `m_p` (the body's mass in series
/// with the arm's, less than either), in series with the body's own spring: at Rapier's
/// 30 Hz, or at 1 kHz, a light body pressed like a far softer one (0.01 kg of 1e6 N/m
/// like 2.8e5 N/m at 1 kHz). At 100 kHz the contact is `3.9e11 m_p` N/m, above 1e8 N/m
/// for a gram, and the simulation agrees with the linear prediction, which takes the
/// contact as rigid (docs/theory.md).
pub const CONTACT_FREQUENCY: f64 = 1e5;

impl Default for PhysicsSpec {
    fn default() -> Self {
        Self {
            integrator: Integrator::default(),
            actuators: Actuators::default(),
            dt: 1e-3,
            solver_iterations: 1,
            contact_frequency: CONTACT_FREQUENCY,
            sensor_every: 1,
            mesh_contact: MeshContact::default(),
        }
    }
}

impl PhysicsSpec {
    /// Rapier's integration parameters for these settings, as the plant's world uses them.
    pub fn integration_parameters(&self) -> IntegrationParameters {
        let mut p = IntegrationParameters {
            dt: self.dt,
            num_solver_iterations: self.solver_iterations,
            // recycled contacts keep stale lever arms and bias the force (docs/plant.md)
            contact_recycling: false,
            // the tool moves at centimetres per second: no continuous collision detection
            max_ccd_substeps: 0,
            ..IntegrationParameters::default()
        };
        p.contact_softness.natural_frequency = self.contact_frequency;
        p.contact_softness.damping_ratio = 1.0;
        p
    }
}

/// A number's sign rule: what a setting must be.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sign {
    /// Any finite number.
    Any,
    /// A finite number `>= 0`.
    NonNegative,
    /// A finite number `> 0`.
    Positive,
}

impl Sign {
    /// Whether `v` keeps the rule.
    pub fn admits(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Sign::Any => true,
                Sign::NonNegative => v >= 0.0,
                Sign::Positive => v > 0.0,
            }
    }
}

impl std::fmt::Display for Sign {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Sign::Any => "finite",
            Sign::NonNegative => ">= 0",
            Sign::Positive => "positive",
        })
    }
}

/// A contact surface's rules: a normal with a direction, a box with positive sides.
pub fn check_surface(normal: [f64; 3], half_extents: [f64; 3]) -> Result<(), SimError> {
    let length = Vector3::from(normal).norm();
    if length.is_nan() || length < 1e-9 {
        return Err(SimError::ZeroNormal);
    }
    if !half_extents.iter().all(|h| Sign::Positive.admits(*h)) {
        return Err(SimError::HalfExtents(half_extents));
    }
    Ok(())
}

/// One case's plant: the arm at rest at `q0`, its contact body, the world's settings, and
/// the force sensor with its noise seed.
#[derive(Clone, Copy, Debug)]
pub struct RigSpec<'a> {
    /// The arm, from the URDF.
    pub arm: &'a Arm,
    /// Its start position, one value per movable joint.
    pub q0: &'a [f64],
    /// The contact body.
    pub contact: &'a ContactBodySpec,
    /// The world's settings.
    pub physics: &'a PhysicsSpec,
    /// The force sensor.
    pub sensor: SensorSpec,
    /// The sensor noise's seed.
    pub seed: u64,
    /// What the controller's command means: torques, or targets for the robot's servo.
    pub interface: CommandInterface,
}

impl RigSpec<'_> {
    /// Every setting in range, and a step the contact body's spring-damper is stable at.
    pub fn validate(&self) -> Result<(), SimError> {
        let (arm, c, p) = (self.arm, self.contact, self.physics);
        if self.q0.len() != arm.dof() {
            return Err(SimError::JointCount {
                q0: self.q0.len(),
                joints: arm.dof(),
            });
        }
        if !Sign::Positive.admits(p.dt) {
            return Err(SimError::Step(p.dt));
        }
        if p.solver_iterations == 0 {
            return Err(SimError::ZeroCount("solver_iterations"));
        }
        if p.sensor_every == 0 {
            return Err(SimError::ZeroCount("sensor_every"));
        }
        for (name, value, rule) in [
            ("mass", c.mass, Sign::Positive),
            ("stiffness", c.stiffness, Sign::Positive),
            ("damping", c.damping, Sign::NonNegative),
            ("friction", c.friction, Sign::NonNegative),
        ] {
            if !rule.admits(value) {
                return Err(SimError::ContactBody { name, rule, value });
            }
        }
        check_surface(c.normal, c.half_extents)?;
        self.interface.check(p.dt).map_err(SimError::Servo)?;
        // the explicit spring-damper (symplectic Euler): its update x+ = x + h v+,
        // v+ = v - h (K x + C v)/M is stable only when K h^2/M < 4 - 2 C h/M
        let (kh, ch) = (
            c.stiffness * p.dt * p.dt / c.mass,
            c.damping * p.dt / c.mass,
        );
        if p.integrator == Integrator::Explicit && (ch >= 2.0 || kh >= 4.0 - 2.0 * ch) {
            return Err(SimError::UnstableSpring {
                dt: p.dt,
                stiffness: c.stiffness,
                damping: c.damping,
                mass: c.mass,
            });
        }
        Ok(())
    }
}
