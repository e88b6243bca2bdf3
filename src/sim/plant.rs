//! The Rapier world: the arm as a multibody with the URDF's mass properties, a contact
//! body on a prismatic joint held by the environment's spring-damper, and the force sensor;
//! one case to a world ([`Plant`]), or several sharing one ([`Plants`]).

use super::convert::{
    point_to_rapier, pose_from_rapier, pose_to_rapier, vec_from_rapier, vec_to_rapier,
};
use super::sensor::{ForceSensor, SensorSpec};
use crate::model::{Arm, JointKind, Shape, TriangleMesh};
use nalgebra::{Isometry3, Point3, Unit, UnitQuaternion, Vector3, Vector6};
use rapier3d_f64::prelude::*;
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
        match self {
            Self::Trapezoidal => c.mass + c.stiffness * h * h / 4.0 + c.damping * h / 2.0,
            Self::Explicit => c.mass,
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
    /// Natural frequency of Rapier's contact constraint softness, Hz (Rapier's default,
    /// 30 Hz, is softer than stiff environments).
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

impl Default for PhysicsSpec {
    fn default() -> Self {
        Self {
            integrator: Integrator::default(),
            actuators: Actuators::default(),
            dt: 1e-3,
            solver_iterations: 1,
            contact_frequency: 1000.0,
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

/// What the robot's sensors report after a step.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// Simulated time, s.
    pub time: f64,
    /// Joint positions, chain order.
    pub q: Vec<f64>,
    /// Joint velocities.
    pub qd: Vec<f64>,
    /// Pose of the tool frame.
    pub world_from_tool: Isometry3<f64>,
    /// Twist of the tool frame: linear velocity of its origin, then angular velocity, world.
    pub tool_twist: Vector6<f64>,
    /// The contact wrench the robot applies to the environment, world axes, moment about
    /// the tool origin: force then moment (true values), from the contacts' normal
    /// impulses (the wrench the controller cancels; see [`Self::friction_force`]).
    pub wrench_in_world: Vector6<f64>,
    /// The friction force the robot applies to the environment, world axes, N: tangential
    /// to the surface, and not part of [`Self::wrench_in_world`].
    pub friction_force: Vector3<f64>,
    /// The same wrench in tool axes.
    pub wrench_in_tool: Vector6<f64>,
    /// The force sensor's reading of the force along the inward normal (what the
    /// controller uses as `f_s`), N.
    pub sensed_force: f64,
    /// The true force along the inward normal, N (positive pushing into the environment).
    pub normal_force: f64,
    /// Whether the tool touches the contact body (a positive normal force).
    pub in_contact: bool,
    /// The contact point, world, when in contact.
    pub contact_point: Option<Point3<f64>>,
    /// Displacement of the contact body from rest along the inward normal, m.
    pub body_displacement: f64,
    /// Its velocity along the inward normal, m/s.
    pub body_velocity: f64,
    /// The joint torques (N m, or N) the motors applied over the last step: the command,
    /// cut to each joint's `<limit effort>` (empty before the first step).
    pub applied_torque: Vec<f64>,
    /// Whether a torque was cut over the last step.
    pub saturated: bool,
    /// Whether a joint ended the step faster than its `<limit velocity>`.
    pub too_fast: bool,
}

/// Why a world cannot be built.
#[derive(Clone, Debug, thiserror::Error, PartialEq)]
pub enum SimError {
    /// A parameter is out of range.
    #[error("{0}")]
    Invalid(String),
}

/// One case's arm, contact body and force sensor in a Rapier world, which it may share
/// with others: the bodies' handles, and the state the world does not hold.
struct Rig {
    arm: Arm,
    /// Every body of the rig, to take it out of the world.
    bodies: Vec<RigidBodyHandle>,
    links: Vec<RigidBodyHandle>,
    tool_colliders: Vec<ColliderHandle>,
    body: RigidBodyHandle,
    body_collider: ColliderHandle,
    rest: Vector3<f64>,
    inward: Vector3<f64>,
    spec: ContactBodySpec,
    sensor: ForceSensor,
    /// Physics steps per sensor sample ([`PhysicsSpec::sensor_every`]).
    sensor_every: usize,
    /// Physics steps taken.
    steps: usize,
    /// The sensor's latest reading, held between its samples.
    sensed: f64,
    time: f64,
    last: Option<Measurement>,
    /// Whether each joint's limit constraint is switched on in Rapier ([`Rig::switch_limits`]).
    limit_on: Vec<bool>,
    /// Whether the limits are switched at all (off: Rapier builds them every step).
    switching: bool,
    /// The actuator properties modelled.
    actuators: Actuators,
}

/// The plant: one case in a Rapier world of its own.
pub struct Plant {
    world: PhysicsWorld,
    rig: Rig,
}

/// Several cases' plants in one Rapier world (at most [`MAX_PLANTS_PER_WORLD`]), stepped
/// together: each in collision groups of its own, in the same place, so that each gives
/// the numbers it gives in a world of its own (tests/plant.rs), while the world's fixed
/// cost per step is shared.
pub struct Plants {
    world: PhysicsWorld,
    rigs: Vec<Option<Rig>>,
}

/// A world with the settings of `physics` and the gravity of `arm`.
fn world_for(arm: &Arm, physics: &PhysicsSpec) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    world.gravity = vec_to_rapier(&arm.gravity);
    world.integration_parameters = physics.integration_parameters();
    world
}

/// A collider for `shape` placed at `body_from_shape` (parry's cylinders run along y,
/// URDF's along z: they are turned).
fn collider_for(
    shape: &Shape,
    body_from_shape: &Isometry3<f64>,
    meshes: MeshContact,
) -> Result<ColliderBuilder, SimError> {
    let turn = |builder: ColliderBuilder, inner: Isometry3<f64>| {
        builder.position(pose_to_rapier(&(body_from_shape * inner)))
    };
    let none = Isometry3::identity();
    Ok(match *shape {
        Shape::Mesh(ref mesh) => turn(mesh_collider(mesh, meshes)?, none),
        Shape::Box { size } => turn(
            ColliderBuilder::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0),
            none,
        ),
        Shape::Sphere { radius } => turn(ColliderBuilder::ball(radius), none),
        Shape::Capsule { radius, length } => {
            turn(ColliderBuilder::capsule_z(length / 2.0, radius), none)
        }
        Shape::Cylinder { radius, length } => turn(
            ColliderBuilder::cylinder(length / 2.0, radius),
            Isometry3::from_parts(
                nalgebra::Translation3::identity(),
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
            ),
        ),
    })
}

/// A mesh's collider, as `meshes` says.
fn mesh_collider(mesh: &TriangleMesh, meshes: MeshContact) -> Result<ColliderBuilder, SimError> {
    let points: Vec<Vector> = mesh.vertices.iter().map(point_to_rapier).collect();
    let invalid = |what: &str| SimError::Invalid(format!("mesh '{}': {what}", mesh.uri));
    match meshes {
        MeshContact::ConvexHull => ColliderBuilder::convex_hull(&points)
            .ok_or_else(|| invalid("no convex hull (its vertices are flat or too few)")),
        MeshContact::ConvexDecomposition => Ok(ColliderBuilder::convex_decomposition(
            &points,
            &mesh.triangles,
        )),
        MeshContact::Triangles => ColliderBuilder::trimesh(points, mesh.triangles.clone())
            .map_err(|e| invalid(&e.to_string())),
    }
}

/// A rotation taking `from` onto `to` (both unit).
fn rotation_between(from: &Vector3<f64>, to: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(from, to).unwrap_or_else(|| {
        // opposite vectors: half a turn about any perpendicular axis
        let perp = if from.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        UnitQuaternion::from_axis_angle(
            &Unit::new_normalize(from.cross(&perp)),
            std::f64::consts::PI,
        )
    })
}

/// The Rapier joint axis a URDF joint moves along (the joint frames turn Rapier's x axis
/// onto the URDF axis).
fn free_axis(kind: JointKind) -> JointAxis {
    match kind {
        JointKind::Revolute => JointAxis::AngX,
        JointKind::Prismatic => JointAxis::LinX,
    }
}

/// The most plants one world holds: each takes two of Rapier's 32 collision groups.
pub const MAX_PLANTS_PER_WORLD: usize = 16;

/// The collision groups of the plant in slot `slot` of a world: its tool's and its
/// environment's, which touch each other and nothing else.
fn groups(slot: usize) -> (Group, Group) {
    assert!(
        slot < MAX_PLANTS_PER_WORLD,
        "at most {MAX_PLANTS_PER_WORLD} plants a world"
    );
    (
        Group::from_bits_truncate(1 << (2 * slot)),
        Group::from_bits_truncate(1 << (2 * slot + 1)),
    )
}

/// Rapier's mass properties of a link's inertia.
fn mass_properties(m: &crate::model::Inertia) -> MassProperties {
    MassProperties::with_inertia_matrix(
        point_to_rapier(&m.com),
        m.mass,
        rapier3d_f64::math::Matrix::from_cols_array(&{
            let t = m.inertia.transpose();
            let mut a = [0.0; 9];
            a.copy_from_slice(t.as_slice());
            a
        }),
    )
}

/// The multibody joint of URDF joint `j`: its frames turn Rapier's free x axis onto the
/// URDF axis.
fn multibody_joint(j: &crate::model::Joint) -> GenericJoint {
    let align = rotation_between(&Vector3::x(), &j.axis);
    let frame1 =
        j.parent_from_joint * Isometry3::from_parts(nalgebra::Translation3::identity(), align);
    let frame2 = Isometry3::from_parts(nalgebra::Translation3::identity(), align);
    let mask = match j.kind {
        JointKind::Revolute => JointAxesMask::LOCKED_REVOLUTE_AXES,
        JointKind::Prismatic => JointAxesMask::LOCKED_PRISMATIC_AXES,
    };
    let mut joint = GenericJointBuilder::new(mask)
        .local_frame1(pose_to_rapier(&frame1))
        .local_frame2(pose_to_rapier(&frame2))
        .contacts_enabled(false);
    if let Some((lo, hi)) = j.limits {
        joint = joint.limits(free_axis(j.kind), [lo, hi]);
    }
    joint.build()
}

/// The arm in `world`: a fixed base, then one dynamic body per movable joint on a
/// multibody joint, and the tool link's colliders in collision groups `(tool,
/// environment)`. Returns the bodies and the colliders; every body inserted, the base
/// too, is in `inserted`, also when it fails.
fn insert_arm(
    world: &mut PhysicsWorld,
    arm: &Arm,
    (friction, (tool, environment)): (f64, (Group, Group)),
    meshes: MeshContact,
    inserted: &mut Vec<RigidBodyHandle>,
) -> Result<(Vec<RigidBodyHandle>, Vec<ColliderHandle>), SimError> {
    let base = world.insert_body(RigidBodyBuilder::fixed());
    inserted.push(base);
    let mut links = Vec::with_capacity(arm.dof());
    let mut tool_colliders = Vec::new();
    let frames = arm.frames(&vec![0.0; arm.dof()]);
    let mut parent = base;
    for (i, j) in arm.joints.iter().enumerate() {
        let rb = RigidBodyBuilder::dynamic()
            .pose(pose_to_rapier(&frames.world_from_body[i]))
            .additional_mass_properties(mass_properties(&j.inertia))
            .can_sleep(false);
        let handle = world.insert_body(rb);
        inserted.push(handle);
        if arm.tool.body == Some(i) {
            for s in arm.contact_shapes() {
                let c = collider_for(&s.shape, &s.body_from_shape, meshes)?
                    .density(0.0)
                    .friction(friction)
                    .collision_groups(InteractionGroups::new(
                        tool,
                        environment,
                        InteractionTestMode::And,
                    ));
                tool_colliders.push(world.insert_collider(c.build(), Some(handle)));
            }
        }
        world
            .multibody_joints
            .insert(parent, handle, multibody_joint(j), true)
            .ok_or_else(|| SimError::Invalid(format!("joint '{}' could not be built", j.name)))?;
        links.push(handle);
        parent = handle;
    }
    if tool_colliders.is_empty() {
        return Err(SimError::Invalid(format!(
            "neither the tool link '{}' nor the body that carries it has a collision shape: the contact needs one",
            arm.tool.link
        )));
    }
    Ok((links, tool_colliders))
}

/// Puts the arm's multibody at rest at `q0`, with the URDF's joint damping and, when
/// `friction`, its Coulomb friction.
fn pose_arm(
    world: &mut PhysicsWorld,
    root: RigidBodyHandle,
    arm: &Arm,
    q0: &[f64],
    friction: bool,
) -> Result<(), SimError> {
    let (mb, _) = world
        .multibody_joints
        .get_mut(MultibodyJointHandle(root.0))
        .ok_or_else(|| SimError::Invalid("the arm has no multibody".into()))?;
    // the root is a free joint until the first forward kinematics (docs/plant.md)
    mb.forward_kinematics(&world.bodies, true);
    mb.apply_displacements(q0);
    mb.forward_kinematics(&world.bodies, true);
    mb.update_rigid_bodies(&mut world.bodies, true);
    // Rapier gives multibody dofs a default damping of 0.1; use the URDF's
    for (d, j) in mb.damping_mut().iter_mut().zip(&arm.joints) {
        *d = j.damping;
    }
    if friction {
        for (k, j) in arm
            .joints
            .iter()
            .enumerate()
            .filter(|(_, j)| j.friction > 0.0)
        {
            let link = mb.link_mut(k + 1).expect("one multibody link per joint");
            coulomb_friction(&mut link.joint.data, free_axis(j.kind), j.friction);
        }
    }
    Ok(())
}

/// Coulomb friction `f` on `axis`: a velocity motor towards rest whose force is bounded
/// by `f`. It holds the joint while the other torques stay within `f` (stiction), and
/// opposes the motion with `f` when they do not; the motor's constraint is solved with the
/// contacts, implicitly, so it is stable at any step.
fn coulomb_friction(joint: &mut GenericJoint, axis: JointAxis, f: f64) {
    joint.set_motor_model(axis, MotorModel::AccelerationBased);
    // no stiffness and a damping so large that the velocity constraint is rigid
    joint.set_motor_velocity(axis, 0.0, 1e12);
    joint.set_motor_max_force(axis, f);
}

/// The contact body in `world`: a box with local z along the outward normal, at rest with
/// its surface at the contact's surface point, free to slide along the normal only.
/// Its collider is in collision groups `(tool, environment)`, and its bodies (the ground
/// and the box) are added to `inserted`. Returns the body, its collider and its rest
/// position.
fn insert_contact_body(
    world: &mut PhysicsWorld,
    contact: &ContactBodySpec,
    (mass, (tool, environment)): (f64, (Group, Group)),
    inserted: &mut Vec<RigidBodyHandle>,
) -> (RigidBodyHandle, ColliderHandle, Vector3<f64>) {
    let normal = Vector3::from(contact.normal).normalize();
    let rotation = rotation_between(&Vector3::z(), &normal);
    let surface = Vector3::from(contact.surface_point);
    let [hx, hy, hz] = contact.half_extents;
    let rest = surface - normal * hz;
    let body_pose = Isometry3::from_parts(rest.into(), rotation);
    let ground = world.insert_body(RigidBodyBuilder::fixed().pose(pose_to_rapier(&body_pose)));
    inserted.push(ground);
    let box_inertia = Vector3::new(
        contact.mass * (hy * hy + hz * hz) / 3.0,
        contact.mass * (hx * hx + hz * hz) / 3.0,
        contact.mass * (hx * hx + hy * hy) / 3.0,
    );
    // a normal along a world axis slides the body by locking its other five axes (no
    // joint for the solver); any other normal puts it on a prismatic joint
    let world_axis = [Vector3::x(), Vector3::y(), Vector3::z()]
        .iter()
        .position(|e| (normal.dot(e).abs() - 1.0).abs() < 1e-12);
    let mut builder = RigidBodyBuilder::dynamic()
        .pose(pose_to_rapier(&body_pose))
        .additional_mass_properties(MassProperties::new(
            Vector::ZERO,
            mass,
            vec_to_rapier(&box_inertia),
        ))
        .gravity_scale(0.0)
        .can_sleep(false);
    if let Some(k) = world_axis {
        let free = [
            LockedAxes::TRANSLATION_LOCKED_X,
            LockedAxes::TRANSLATION_LOCKED_Y,
            LockedAxes::TRANSLATION_LOCKED_Z,
        ][k];
        builder = builder
            .locked_axes(LockedAxes::ROTATION_LOCKED | (LockedAxes::TRANSLATION_LOCKED - free));
    }
    let body = world.insert_body(builder);
    inserted.push(body);
    let collider = world.insert_collider(
        ColliderBuilder::cuboid(hx, hy, hz)
            .density(0.0)
            .friction(contact.friction)
            .collision_groups(InteractionGroups::new(
                environment,
                tool,
                InteractionTestMode::And,
            ))
            .build(),
        Some(body),
    );
    if world_axis.is_none() {
        let slide = PrismaticJointBuilder::new(Vector::Z).contacts_enabled(false);
        world.insert_impulse_joint(ground, body, slide);
    }
    (body, collider, rest)
}

impl Rig {
    /// Puts a case's arm at rest at `q0`, its contact body and its sensor into `world`, in
    /// the collision groups of `slot`; takes out what it put in when that fails.
    fn insert(
        world: &mut PhysicsWorld,
        slot: usize,
        (arm, q0): (&Arm, &[f64]),
        (contact, physics): (&ContactBodySpec, &PhysicsSpec),
        (sensor, seed): (SensorSpec, u64),
    ) -> Result<Self, SimError> {
        validate(arm, q0, contact, physics)?;
        let groups = groups(slot);
        let mut bodies = Vec::new();
        let arm_in = insert_arm(
            world,
            arm,
            (contact.friction, groups),
            physics.mesh_contact,
            &mut bodies,
        )
        .and_then(|(links, tools)| {
            pose_arm(world, links[0], arm, q0, physics.actuators.friction)?;
            Ok((links, tools))
        });
        let (links, tool_colliders) = match arm_in {
            Ok(inserted) => inserted,
            Err(e) => {
                for &b in &bodies {
                    world.remove_body(b);
                }
                return Err(e);
            }
        };
        let mass = physics.integrator.body_mass(contact, physics.dt);
        let (body, body_collider, rest) =
            insert_contact_body(world, contact, (mass, groups), &mut bodies);
        let mut rig = Self {
            arm: arm.clone(),
            bodies,
            links,
            tool_colliders,
            body,
            body_collider,
            rest,
            inward: -Vector3::from(contact.normal).normalize(),
            spec: *contact,
            sensor: ForceSensor::new(sensor, physics.dt * physics.sensor_every as f64, seed),
            sensor_every: physics.sensor_every,
            steps: 0,
            sensed: 0.0,
            time: 0.0,
            last: None,
            limit_on: arm.joints.iter().map(|j| j.limits.is_some()).collect(),
            switching: true,
            actuators: physics.actuators,
        };
        rig.switch_limits(world);
        Ok(rig)
    }

    /// Takes the rig's bodies, colliders and joints out of `world`.
    fn remove(self, world: &mut PhysicsWorld) {
        // the tool end first: a multibody link taken out splits the multibody below it
        for &b in self.bodies.iter().rev() {
            world.remove_body(b);
        }
    }

    /// Leaves every joint limit switched on in Rapier, as Rapier has them by default: for
    /// the test that switching them changes nothing.
    fn limits_always_on(&mut self, world: &mut PhysicsWorld) {
        for i in 0..self.arm.dof() {
            if self.arm.joints[i].limits.is_some() {
                self.set_limit(world, i, true);
            }
        }
        self.switching = false;
    }

    /// The world-axis bounding box of the tool's colliders, as parry computes it from the
    /// shapes the plant built: `(min, max)`.
    fn tool_extents(&self, world: &PhysicsWorld) -> (Point3<f64>, Point3<f64>) {
        let mut lo = Point3::from(Vector3::repeat(f64::INFINITY));
        let mut hi = Point3::from(Vector3::repeat(f64::NEG_INFINITY));
        for &c in &self.tool_colliders {
            // from the carrying body's pose: a collider's own is only updated by a step
            let col = &world.colliders[c];
            let pose = match (col.parent(), col.position_wrt_parent()) {
                (Some(body), Some(rel)) => *world.bodies[body].position() * *rel,
                _ => *col.position(),
            };
            let aabb = col.shape().compute_aabb(&pose);
            let (a, b) = (vec_from_rapier(aabb.mins), vec_from_rapier(aabb.maxs));
            lo = Point3::from(lo.coords.inf(&a));
            hi = Point3::from(hi.coords.sup(&b));
        }
        (lo, hi)
    }

    /// The measurement of the current state (before any step: contact-free, at rest).
    fn measure(&mut self, world: &PhysicsWorld) -> Measurement {
        if let Some(m) = &self.last {
            return m.clone();
        }
        let m = self.read(world);
        self.last = Some(m.clone());
        m
    }

    /// Readies the world's next step for joint torques `command` (N m, or N for prismatic
    /// joints): the torques cut to the effort limits, onto the links, and the environment's
    /// spring-damper onto the contact body. Returns the torques and whether a limit cut
    /// one.
    fn before_step(&mut self, world: &mut PhysicsWorld, command: &[f64]) -> (Vec<f64>, bool) {
        assert_eq!(command.len(), self.arm.dof(), "one torque per joint");
        let tau: Vec<f64> = command
            .iter()
            .zip(&self.arm.joints)
            .map(|(&t, j)| match j.effort {
                Some(e) if self.actuators.effort => t.clamp(-e, e),
                _ => t,
            })
            .collect();
        let saturated = tau.iter().zip(command).any(|(a, c)| a != c);
        for (i, j) in self.arm.joints.iter().enumerate() {
            // the joint frame's axis in world coordinates, from the parent body's pose (the
            // base is fixed at the world origin)
            let world_from_joint = if i == 0 {
                j.parent_from_joint
            } else {
                pose_from_rapier(world.bodies[self.links[i - 1]].position()) * j.parent_from_joint
            };
            let axis = world_from_joint.rotation * j.axis.into_inner();
            let origin = world_from_joint.translation.vector;
            let (child, parent) = (self.links[i], (i > 0).then(|| self.links[i - 1]));
            let apply = |rb: &mut RigidBody, sign: f64| match j.kind {
                JointKind::Revolute => rb.add_torque(vec_to_rapier(&(axis * tau[i] * sign)), true),
                JointKind::Prismatic => rb.add_force_at_point(
                    vec_to_rapier(&(axis * tau[i] * sign)),
                    vec_to_rapier(&origin),
                    true,
                ),
            };
            apply(&mut world.bodies[child], 1.0);
            if let Some(p) = parent {
                apply(&mut world.bodies[p], -1.0);
            }
        }
        // the environment's spring-damper, applied as a force (explicit in the state at the
        // start of the step: exact statics, and no numerical damping; see docs/plant.md)
        let (d, v) = self.body_state(world);
        let f = -self.spec.stiffness * d - self.spec.damping * v;
        {
            let rb = &mut world.bodies[self.body];
            rb.reset_forces(true);
            rb.add_force(vec_to_rapier(&(self.inward * f)), true);
        }
        self.switch_limits(world);
        (tau, saturated)
    }

    /// The measurement after the world's step, the rig's torques `tau` (`saturated`
    /// when the effort limits cut them) applied over it.
    fn after_step(
        &mut self,
        world: &mut PhysicsWorld,
        (tau, saturated): (Vec<f64>, bool),
    ) -> Measurement {
        for &h in &self.links {
            let rb = &mut world.bodies[h];
            rb.reset_torques(true);
            rb.reset_forces(true);
        }
        self.time += world.integration_parameters.dt;
        self.steps += 1;
        let mut m = self.read(world);
        m.too_fast = self.actuators.velocity
            && m.qd
                .iter()
                .zip(&self.arm.joints)
                .any(|(v, j)| j.velocity.is_some_and(|limit| v.abs() > limit));
        m.saturated = saturated;
        m.applied_torque = tau;
        self.last = Some(m.clone());
        m
    }

    /// Moves the contact body to displacement `d` (m, along the inward normal) and velocity
    /// `v` (m/s): an environment that starts deflected.
    fn set_body_state(&mut self, world: &mut PhysicsWorld, d: f64, v: f64) {
        let rb = &mut world.bodies[self.body];
        let mut pose = *rb.position();
        pose.translation = vec_to_rapier(&(self.rest + self.inward * d));
        rb.set_position(pose, true);
        rb.set_linvel(vec_to_rapier(&(self.inward * v)), true);
        self.last = None;
    }

    /// Displacement and velocity of the contact body along the inward normal.
    fn body_state(&self, world: &PhysicsWorld) -> (f64, f64) {
        let rb = &world.bodies[self.body];
        let p = vec_from_rapier(rb.translation());
        let v = vec_from_rapier(rb.linvel());
        ((p - self.rest).dot(&self.inward), v.dot(&self.inward))
    }

    fn joint_positions(&self, world: &PhysicsWorld) -> Vec<f64> {
        let (mb, _) = self.multibody(world);
        (1..mb.num_links())
            .zip(&self.arm.joints)
            .map(|(k, j)| {
                let c = mb.link(k).map(|l| l.joint().coords()).unwrap_or([0.0; 6]);
                c[free_axis(j.kind) as usize]
            })
            .collect()
    }

    /// Rapier builds every joint-limit constraint at every step, with zero impulse bounds
    /// while the joint is within its limits: it only acts once the joint's coordinate at
    /// the start of the step is past a limit (`unit_joint_limit_constraint`). Building them
    /// cost about 4 000 instructions per step for three joints (docs/performance.md). So
    /// each limit is switched on in Rapier exactly when its joint is past it, with the same
    /// coordinate and the same comparison: the same dynamics, without the idle constraints.
    fn switch_limits(&mut self, world: &mut PhysicsWorld) {
        if !self.switching {
            return;
        }
        for i in 0..self.arm.dof() {
            let j = &self.arm.joints[i];
            let Some((lo, hi)) = j.limits else { continue };
            let (mb, _) = self.multibody(world);
            let Some(link) = mb.link(i + 1) else { continue };
            let q = link.joint().coords()[free_axis(j.kind) as usize];
            let past = q < lo || hi < q;
            if past != self.limit_on[i] {
                self.set_limit(world, i, past);
            }
        }
    }

    /// Switches joint `i`'s limit constraint in Rapier on or off.
    fn set_limit(&mut self, world: &mut PhysicsWorld, i: usize, on: bool) {
        let axis = free_axis(self.arm.joints[i].kind);
        let (mb, _) = world
            .multibody_joints
            .get_mut(MultibodyJointHandle(self.links[0].0))
            .expect("the arm's multibody exists for the plant's lifetime");
        let link = mb.link_mut(i + 1).expect("one multibody link per joint");
        link.joint.data.limit_axes.set(axis.into(), on);
        self.limit_on[i] = on;
    }

    fn multibody<'w>(&self, world: &'w PhysicsWorld) -> (&'w Multibody, usize) {
        // every link of the arm is in the multibody whose root is the base
        world
            .multibody_joints
            .get(MultibodyJointHandle(self.links[0].0))
            .expect("the arm's multibody exists for the plant's lifetime")
    }

    fn read(&mut self, world: &PhysicsWorld) -> Measurement {
        let q = self.joint_positions(world);
        let (mb, _) = self.multibody(world);
        let qd: Vec<f64> = mb.generalized_velocity().iter().copied().collect();
        let carrier = self.arm.tool.body.map(|b| self.links[b]);
        let (world_from_tool, tool_twist) = match carrier {
            Some(h) => {
                let rb = &world.bodies[h];
                let world_from_body = pose_from_rapier(rb.position());
                let world_from_tool = world_from_body * self.arm.tool.body_from_tool;
                let com = vec_from_rapier(rb.center_of_mass());
                let w = vec_from_rapier(rb.angvel());
                let v = vec_from_rapier(rb.linvel())
                    + w.cross(&(world_from_tool.translation.vector - com));
                (world_from_tool, Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z))
            }
            None => (self.arm.tool.body_from_tool, Vector6::zeros()),
        };
        let dt = world.integration_parameters.dt;
        let tool_origin = world_from_tool.translation.vector;
        let mut wrench = ContactWrench::default();
        let mut in_contact_candidate = false;
        for &tc in &self.tool_colliders {
            if let Some(pair) = world.narrow_phase.contact_pair(tc, self.body_collider) {
                if !pair.has_any_active_contact() {
                    continue;
                }
                in_contact_candidate = true;
                // the impulse pushes the colliders apart along the manifold normal, which
                // points from collider1 to collider2; friction acts in the tangent plane
                let sign = if pair.collider1 == tc { 1.0 } else { -1.0 };
                let c1 = pose_from_rapier(world.colliders[pair.collider1].position());
                wrench.add_pair(pair, &c1, (sign, dt), &tool_origin);
            }
        }
        let force_on_body = wrench.force;
        let friction_on_body = wrench.friction;
        let moment = wrench.moment;
        let contact_point = wrench.centre_of_pressure();
        let wrench_in_world = Vector6::new(
            force_on_body.x,
            force_on_body.y,
            force_on_body.z,
            moment.x,
            moment.y,
            moment.z,
        );
        let r_inv = world_from_tool.rotation.inverse();
        let (f_t, m_t) = (r_inv * force_on_body, r_inv * moment);
        let normal_force = force_on_body.dot(&self.inward);
        // Rapier keeps speculative contacts active with no impulse: touching means pushing
        let in_contact = in_contact_candidate && normal_force > 0.0;
        let (d, v) = self.body_state(world);
        if self.steps.is_multiple_of(self.sensor_every) {
            self.sensed = self.sensor.read(normal_force);
        }
        Measurement {
            time: self.time,
            q,
            qd,
            world_from_tool,
            tool_twist,
            wrench_in_world,
            friction_force: friction_on_body,
            wrench_in_tool: Vector6::new(f_t.x, f_t.y, f_t.z, m_t.x, m_t.y, m_t.z),
            sensed_force: self.sensed,
            normal_force,
            in_contact,
            contact_point,
            body_displacement: d,
            body_velocity: v,
            applied_torque: Vec::new(),
            saturated: false,
            too_fast: false,
        }
    }
}

impl Plant {
    /// Builds the world with the arm at rest at `q0`.
    pub fn new(
        arm: &Arm,
        q0: &[f64],
        contact: &ContactBodySpec,
        physics: &PhysicsSpec,
        sensor: SensorSpec,
        seed: u64,
    ) -> Result<Self, SimError> {
        let mut world = world_for(arm, physics);
        let rig = Rig::insert(&mut world, 0, (arm, q0), (contact, physics), (sensor, seed))?;
        Ok(Self { world, rig })
    }

    /// Leaves every joint limit switched on in Rapier, as Rapier has them by default: for
    /// the test that switching them changes nothing.
    #[doc(hidden)]
    pub fn with_limits_always_on(mut self) -> Self {
        self.rig.limits_always_on(&mut self.world);
        self
    }

    /// The world-axis bounding box of the tool's colliders, as parry computes it from the
    /// shapes the plant built: `(min, max)`.
    pub fn tool_extents(&self) -> (Point3<f64>, Point3<f64>) {
        self.rig.tool_extents(&self.world)
    }

    /// The physics time step.
    pub fn dt(&self) -> f64 {
        self.world.integration_parameters.dt
    }

    /// The measurement of the current state (before any step: contact-free, at rest).
    pub fn measure(&mut self) -> Measurement {
        self.rig.measure(&self.world)
    }

    /// Advances the world by one time step with joint torques `command` (N m, or N for
    /// prismatic joints) and returns the measurement after it.
    pub fn step(&mut self, command: &[f64]) -> Measurement {
        let applied = self.rig.before_step(&mut self.world, command);
        self.world.step();
        self.rig.after_step(&mut self.world, applied)
    }

    /// Moves the contact body to displacement `d` (m, along the inward normal) and velocity
    /// `v` (m/s): an environment that starts deflected.
    pub fn set_body_state(&mut self, d: f64, v: f64) {
        self.rig.set_body_state(&mut self.world, d, v);
    }
}

impl Plants {
    /// An empty world with the settings of `physics` and the gravity of `arm`, for cases of
    /// one scenario.
    pub fn new(arm: &Arm, physics: &PhysicsSpec) -> Self {
        Self {
            world: world_for(arm, physics),
            rigs: Vec::new(),
        }
    }

    /// Adds a case's plant, as [`Plant::new`] builds it (the world's settings must be those
    /// of `physics`), and returns its slot.
    pub fn add(
        &mut self,
        (arm, q0): (&Arm, &[f64]),
        contact: &ContactBodySpec,
        physics: &PhysicsSpec,
        (sensor, seed): (SensorSpec, u64),
    ) -> Result<usize, SimError> {
        let slot = self.rigs.len();
        if slot == MAX_PLANTS_PER_WORLD {
            return Err(SimError::Invalid(format!(
                "a world holds at most {MAX_PLANTS_PER_WORLD} plants"
            )));
        }
        let rig = Rig::insert(
            &mut self.world,
            slot,
            (arm, q0),
            (contact, physics),
            (sensor, seed),
        )?;
        self.rigs.push(Some(rig));
        Ok(slot)
    }

    /// The number of slots given out (plants taken out keep theirs).
    pub fn len(&self) -> usize {
        self.rigs.len()
    }

    /// Whether no plant was added.
    pub fn is_empty(&self) -> bool {
        self.rigs.is_empty()
    }

    /// The measurement of plant `slot`'s current state.
    pub fn measure(&mut self, slot: usize) -> Option<Measurement> {
        let world = &self.world;
        self.rigs[slot].as_mut().map(|r| r.measure(world))
    }

    /// Advances every plant still in the world by one step, plant `slot` with joint torques
    /// `commands[slot]`, and returns the measurements after it (`None` for a plant taken
    /// out).
    pub fn step(&mut self, commands: &[Option<Vec<f64>>]) -> Vec<Option<Measurement>> {
        let world = &mut self.world;
        let applied: Vec<_> = self
            .rigs
            .iter_mut()
            .zip(commands)
            .map(|(rig, c)| Some(rig.as_mut()?.before_step(world, c.as_deref()?)))
            .collect();
        world.step();
        self.rigs
            .iter_mut()
            .zip(applied)
            .map(|(rig, a)| Some(rig.as_mut()?.after_step(world, a?)))
            .collect()
    }

    /// Takes plant `slot` out of the world (a case that ended): the others step on as
    /// before.
    pub fn remove(&mut self, slot: usize) {
        if let Some(rig) = self.rigs[slot].take() {
            rig.remove(&mut self.world);
        }
    }
}

fn validate(arm: &Arm, q0: &[f64], c: &ContactBodySpec, p: &PhysicsSpec) -> Result<(), SimError> {
    let bad = |m: String| Err(SimError::Invalid(m));
    if q0.len() != arm.dof() {
        return bad(format!(
            "q0 has {} values, the arm has {} joints",
            q0.len(),
            arm.dof()
        ));
    }
    if !(p.dt.is_finite() && p.dt > 0.0) {
        return bad(format!("dt must be positive, found {}", p.dt));
    }
    if p.solver_iterations == 0 {
        return bad("solver_iterations must be at least 1".into());
    }
    if p.sensor_every == 0 {
        return bad("sensor_every must be at least 1".into());
    }
    for (name, v, positive) in [
        ("mass", c.mass, true),
        ("stiffness", c.stiffness, true),
        ("damping", c.damping, false),
        ("friction", c.friction, false),
    ] {
        if !v.is_finite() || v < 0.0 || (positive && v == 0.0) {
            return bad(format!(
                "contact body {name} must be {}, found {v}",
                if positive { "positive" } else { ">= 0" }
            ));
        }
    }
    if Vector3::from(c.normal).norm() < 1e-9 {
        return bad("the contact normal must be a nonzero vector".into());
    }
    // the explicit spring-damper (symplectic Euler): its update x+ = x + h v+,
    // v+ = v - h (K x + C v)/M is stable only when K h^2/M < 4 - 2 C h/M
    let (kh, ch) = (
        c.stiffness * p.dt * p.dt / c.mass,
        c.damping * p.dt / c.mass,
    );
    if p.integrator == Integrator::Explicit && (ch >= 2.0 || kh >= 4.0 - 2.0 * ch) {
        return bad(format!(
            "the physics time step {} s is too large for the contact body (K = {} N/m, C = {} N s/m, M = {} kg): \
             its explicit spring-damper would be unstable; use dt below {:.3e} s (omega_n dt <= 0.15 keeps it within 1%), \
             or the trapezoidal integrator",
            p.dt,
            c.stiffness,
            c.damping,
            c.mass,
            0.15 / (c.stiffness / c.mass).sqrt()
        ));
    }
    if c.half_extents.iter().any(|h| !(h.is_finite() && *h > 0.0)) {
        return bad(format!(
            "the contact body's half extents must be positive, found {:?}",
            c.half_extents
        ));
    }
    Ok(())
}

/// The manifold points the solver solved over the last step: those of its first
/// `MAX_MANIFOLD_POINTS` solver contacts. Rapier solves no more per manifold (a mesh's
/// face on the box can give five), and the others keep a stale impulse that
/// `ContactPair::total_impulse` still adds (25% too much force on a cube tool).
fn solved_points(m: &ContactManifold) -> impl Iterator<Item = &TrackedContact<ContactData>> {
    m.data
        .solver_contacts
        .iter()
        .take(rapier3d_f64::math::MAX_MANIFOLD_POINTS)
        .filter_map(|c| m.points.get(c.contact_indices()[0] as usize))
}

/// The contact wrench the tool applies to the contact body, summed point by point over
/// the contacts the solver solved in the last step: the normal force, its moment about the
/// tool origin (each point's force about its own lever arm, so that contact through
/// several points off the tool frame, two fingertips say, gives the moment a six-axis
/// sensor would read), and the friction force.
#[derive(Clone, Copy, Debug, Default)]
struct ContactWrench {
    /// Normal force on the contact body, world, N.
    force: Vector3<f64>,
    /// Its moment about the tool origin, world, N m.
    moment: Vector3<f64>,
    /// Friction force on the contact body, world, N.
    friction: Vector3<f64>,
    /// The normal force's points weighted by its inward part: the centre of pressure's
    /// numerator, and its weight.
    weighted_points: Vector3<f64>,
    weight: f64,
}

impl ContactWrench {
    /// Adds the pair's contacts: their impulses times `sign` (which makes them act on the
    /// contact body) over the step `dt`, each at its point on collider1 (`world_from_c1`).
    /// Each contact's `tangent_impulse` is along the basis the solver builds from the force
    /// direction on the first collider, `-normal` (`t1 = d.orthonormal_vector()`,
    /// `t2 = d x t1`).
    fn add_pair(
        &mut self,
        pair: &ContactPair,
        world_from_c1: &Isometry3<f64>,
        (sign, dt): (f64, f64),
        tool_origin: &Vector3<f64>,
    ) {
        use rapier3d_f64::utils::OrthonormalBasis;
        let (mut normal, mut friction) = (Vector3::zeros(), Vector3::zeros());
        for m in pair.solver_manifolds() {
            let n = vec_from_rapier(m.data.normal);
            let d = -m.data.normal;
            let t1 = d.orthonormal_vector();
            let t2 = d.cross(t1);
            let mut on_manifold = Vector3::zeros();
            for p in solved_points(m) {
                let impulse = n * p.data.impulse;
                on_manifold += impulse;
                let f = impulse * sign / dt;
                let point = world_from_c1 * Point3::from(vec_from_rapier(p.local_p1));
                self.moment += (point.coords - tool_origin).cross(&f);
                let w = f.norm();
                self.weighted_points += point.coords * w;
                self.weight += w;
                let t = p.data.tangent_impulse;
                friction += vec_from_rapier(t1 * t[0] + t2 * t[1]);
            }
            normal += on_manifold;
        }
        self.force += normal * sign / dt;
        self.friction -= friction * sign / dt;
    }

    /// Where the normal force acts on average (its points weighted by their force), if
    /// any contact pushed.
    fn centre_of_pressure(&self) -> Option<Point3<f64>> {
        (self.weight > 0.0).then(|| Point3::from(self.weighted_points / self.weight))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two unit cubes, the second moved by `dx` along x: one closed mesh of 24 triangles.
    fn cubes(dx: &[f64]) -> TriangleMesh {
        let mut vertices = Vec::new();
        let mut triangles = Vec::new();
        let faces: [[u32; 3]; 12] = [
            [0, 2, 1],
            [1, 2, 3],
            [4, 5, 6],
            [5, 7, 6],
            [0, 1, 4],
            [1, 5, 4],
            [2, 6, 3],
            [3, 6, 7],
            [0, 4, 2],
            [2, 4, 6],
            [1, 3, 5],
            [3, 7, 5],
        ];
        for &x in dx {
            let base = vertices.len() as u32;
            for i in 0..8u32 {
                let c = |bit: u32| if i & bit != 0 { 0.5 } else { -0.5 };
                vertices.push(Point3::new(c(1) + x, c(2), c(4)));
            }
            triangles.extend(faces.iter().map(|f| f.map(|k| k + base)));
        }
        TriangleMesh {
            uri: "cubes".into(),
            vertices,
            triangles,
        }
    }

    #[test]
    fn a_mesh_collides_as_its_hull_its_convex_parts_or_its_triangles() {
        // two cubes 3 apart: the hull fills the gap between them
        let two = cubes(&[0.0, 3.0]);
        assert!((two.volume() - 2.0).abs() < 1e-12);
        let hull = mesh_collider(&two, MeshContact::ConvexHull)
            .unwrap()
            .build();
        let poly = hull.shape().as_convex_polyhedron().unwrap();
        assert!((hull.shape().mass_properties(1.0).mass() - 4.0).abs() < 1e-9);
        assert_eq!(poly.points().len(), 8);
        let parts = mesh_collider(&two, MeshContact::ConvexDecomposition)
            .unwrap()
            .build();
        let compound = parts.shape().as_compound().unwrap();
        assert_eq!(compound.shapes().len(), 2);
        assert!((parts.shape().mass_properties(1.0).mass() - 2.0).abs() < 1e-6);
        let tri = mesh_collider(&two, MeshContact::Triangles).unwrap().build();
        assert_eq!(tri.shape().as_trimesh().unwrap().triangles().count(), 24);
    }
}
