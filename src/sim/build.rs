//! Building a plant in a Rapier world: the arm as a multibody with the URDF's mass
//! properties and the tool's colliders, and the contact body on its slide.

use super::convert::{point_to_rapier, pose_to_rapier, vec_to_rapier};
use super::error::SimError;
use super::spec::{ContactBodySpec, Face, MeshContact, PhysicsSpec};
use crate::model::{Arm, JointKind, Shape, TriangleMesh};
use nalgebra::{Isometry3, Unit, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::*;

/// A world with the settings of `physics` and the gravity of `arm`.
pub fn world_for(arm: &Arm, physics: &PhysicsSpec) -> PhysicsWorld {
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
pub fn mesh_collider(
    mesh: &TriangleMesh,
    meshes: MeshContact,
) -> Result<ColliderBuilder, SimError> {
    let points: Vec<Vector> = mesh.vertices.iter().map(point_to_rapier).collect();
    match meshes {
        MeshContact::ConvexHull => ColliderBuilder::convex_hull(&points)
            .ok_or_else(|| SimError::NoConvexHull(mesh.uri.clone())),
        MeshContact::ConvexDecomposition => Ok(ColliderBuilder::convex_decomposition(
            &points,
            &mesh.triangles,
        )),
        MeshContact::Triangles => {
            ColliderBuilder::trimesh(points, mesh.triangles.clone()).map_err(|e| {
                SimError::Triangles {
                    uri: mesh.uri.clone(),
                    reason: e.to_string(),
                }
            })
        }
    }
}

/// The contact body's two tangent axes for the outward unit `normal`: the box's own x and
/// y axes, along which its half extents are measured.
pub fn surface_tangents(normal: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let r = body_rotation(normal);
    (r * Vector3::x(), r * Vector3::y())
}

/// The contact body's orientation: the world's z axis turned onto the outward `normal`.
pub fn body_rotation(normal: &Vector3<f64>) -> UnitQuaternion<f64> {
    rotation_between(&Vector3::z(), normal)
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
pub fn free_axis(kind: JointKind) -> JointAxis {
    match kind {
        JointKind::Revolute => JointAxis::AngX,
        JointKind::Prismatic => JointAxis::LinX,
    }
}

/// The most plants one world holds: each takes two of Rapier's 32 collision groups.
pub const MAX_PLANTS_PER_WORLD: usize = 16;

/// The collision groups of one plant: its tool's and its environment's, which touch
/// each other and nothing else.
#[derive(Clone, Copy, Debug)]
pub struct Groups {
    /// The tool's colliders.
    pub tool: Group,
    /// The contact body's collider.
    pub environment: Group,
}

/// The collision groups of the plant in slot `slot` of a world: its tool's and its
/// environment's, which touch each other and nothing else.
pub fn groups(slot: usize) -> Groups {
    assert!(
        slot < MAX_PLANTS_PER_WORLD,
        "at most {MAX_PLANTS_PER_WORLD} plants a world"
    );
    Groups {
        tool: Group::from_bits_truncate(1 << (2 * slot)),
        environment: Group::from_bits_truncate(1 << (2 * slot + 1)),
    }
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
pub fn insert_arm(
    world: &mut PhysicsWorld,
    arm: &Arm,
    friction: f64,
    groups: Groups,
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
                        groups.tool,
                        groups.environment,
                        InteractionTestMode::And,
                    ));
                tool_colliders.push(world.insert_collider(c.build(), Some(handle)));
            }
        }
        world
            .multibody_joints
            .insert(parent, handle, multibody_joint(j), true)
            .ok_or_else(|| SimError::Joint(j.name.clone()))?;
        links.push(handle);
        parent = handle;
    }
    if tool_colliders.is_empty() {
        return Err(SimError::NoToolShape(arm.tool.link.clone()));
    }
    Ok((links, tool_colliders))
}

/// Puts the arm's multibody at rest at `q0`, with the URDF's joint damping and, when
/// `friction`, its Coulomb friction.
pub fn pose_arm(
    world: &mut PhysicsWorld,
    root: RigidBodyHandle,
    arm: &Arm,
    q0: &[f64],
    friction: bool,
) -> Result<(), SimError> {
    let (mb, _) = world
        .multibody_joints
        .get_mut(MultibodyJointHandle(root.0))
        .ok_or(SimError::NoMultibody)?;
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
/// Its colliders ([`solids`]) are in collision groups `(tool,
/// environment)`, and its bodies (the ground and the box) are added to `inserted`.
/// Returns the body, its colliders and its rest position.
pub fn insert_contact_body(
    world: &mut PhysicsWorld,
    contact: &ContactBodySpec,
    mass: f64,
    groups: Groups,
    inserted: &mut Vec<RigidBodyHandle>,
) -> (RigidBodyHandle, Vec<ColliderHandle>, Vector3<f64>) {
    let normal = Vector3::from(contact.normal).normalize();
    let rotation = body_rotation(&normal);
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
    let mut colliders = Vec::new();
    for (solid, pose) in solids(contact) {
        let (shape, pose) = collider_shape(solid, pose);
        let collider = ColliderBuilder::new(shape)
            .position(pose_to_rapier(&pose))
            .density(0.0)
            .friction(contact.friction)
            .collision_groups(InteractionGroups::new(
                groups.environment,
                groups.tool,
                InteractionTestMode::And,
            ))
            .build();
        colliders.push(world.insert_collider(collider, Some(body)));
    }
    if world_axis.is_none() {
        let slide = PrismaticJointBuilder::new(Vector::Z).contacts_enabled(false);
        world.insert_impulse_joint(ground, body, slide);
    }
    (body, colliders, rest)
}

/// One solid of the contact body, in the body's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Solid {
    /// A box of these half extents.
    Cuboid(Vector3<f64>),
    /// A cylinder along the local z axis.
    Cylinder {
        /// Half its length, m.
        half_length: f64,
        /// Its radius, m.
        radius: f64,
    },
}

/// The contact body's solids, each with its pose in the body's frame (whose z is the
/// outward normal, [`body_rotation`], its face at `z = hz` above its centre at rest):
/// the box; with a step, the box lowered by the step's depth where it falls and a slab of
/// the step's height on the side of the line that stands higher, as wide as the face's
/// diagonal either way; a cylindrical face, the cylinder alone, its top at the face.
pub fn solids(contact: &ContactBodySpec) -> Vec<(Solid, Isometry3<f64>)> {
    let [hx, hy, hz] = contact.half_extents;
    let normal = Vector3::from(contact.normal).normalize();
    let rest = Vector3::from(contact.surface_point) - normal * hz;
    let inverse = body_rotation(&normal).inverse();
    let in_face = |v: [f64; 3]| {
        let v = inverse * Vector3::from(v);
        Vector3::new(v.x, v.y, 0.0).normalize()
    };
    match contact.face {
        Face::Flat => vec![(
            Solid::Cuboid(Vector3::new(hx, hy, hz)),
            Isometry3::identity(),
        )],
        Face::Cylinder(c) => {
            let axis = in_face(c.axis);
            let pose = Isometry3::from_parts(
                Vector3::new(0.0, 0.0, hz - c.radius).into(),
                rotation_between(&Vector3::z(), &axis),
            );
            let half_length = hx.max(hy);
            vec![(
                Solid::Cylinder {
                    half_length,
                    radius: c.radius,
                },
                pose,
            )]
        }
        Face::Step(edge) => {
            let h = edge.height;
            let drop = (-h).max(0.0);
            let base = (
                Solid::Cuboid(Vector3::new(hx, hy, hz - drop / 2.0)),
                Isometry3::translation(0.0, 0.0, -drop / 2.0),
            );
            let line = inverse * (Vector3::from(edge.point) - rest);
            let across = in_face(edge.across);
            let reach = 2.0 * (hx * hx + hy * hy).sqrt();
            // the higher side: beyond the line for a step up, before it for a step down
            let side = if h > 0.0 { 1.0 } else { -1.0 };
            let centre = Vector3::new(line.x, line.y, 0.0)
                + across * (side * reach / 2.0)
                + Vector3::z() * (hz - drop + h.abs() / 2.0);
            let turn =
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), across.y.atan2(across.x));
            let slab = (
                Solid::Cuboid(Vector3::new(reach / 2.0, reach, h.abs() / 2.0)),
                Isometry3::from_parts(centre.into(), turn),
            );
            vec![base, slab]
        }
    }
}

/// The collider shape of `solid` and its pose from the solid's `pose` (Parry's cylinder
/// lies along its y axis: a quarter turn about x puts it on z).
fn collider_shape(solid: Solid, pose: Isometry3<f64>) -> (SharedShape, Isometry3<f64>) {
    match solid {
        Solid::Cuboid(h) => (SharedShape::cuboid(h.x, h.y, h.z), pose),
        Solid::Cylinder {
            half_length,
            radius,
        } => {
            let y_to_z =
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
            (
                SharedShape::cylinder(half_length, radius),
                pose * Isometry3::from_parts(Vector3::zeros().into(), y_to_z),
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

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
            file: "cubes".into(),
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
