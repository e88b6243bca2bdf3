//! The 3D scene of a case: the arm's collision shapes under their link frames, the contact
//! body with its spring axis, and the style of the contact point and force arrow.

use super::color;
use crate::model::{Arm, PlacedShape, PlacedVisual, Shape, VisualGeometry};
use crate::palette::{Rgb, BODY, GREEN, LINK, RED};
use crate::sim::{ContactBodySpec, Solid};
use nalgebra::{Isometry3, Vector3};
use rerun::{RecordingStream, RecordingStreamResult, TimeColumn};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, PoisonError};

fn quaternion(iso: &Isometry3<f64>) -> rerun::Quaternion {
    let q = iso.rotation.quaternion();
    rerun::Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32])
}

fn translation(iso: &Isometry3<f64>) -> [f32; 3] {
    let t = iso.translation.vector;
    [t.x as f32, t.y as f32, t.z as f32]
}

/// A static rigid transform of an entity.
fn log_pose(rec: &RecordingStream, path: &str, iso: &Isometry3<f64>) -> RecordingStreamResult<()> {
    rec.log_static(
        path,
        &rerun::Transform3D::from_translation_rotation(translation(iso), quaternion(iso)),
    )
}

/// Sends an entity's rigid transform over time as columns.
pub fn send_poses(
    rec: &RecordingStream,
    path: &str,
    times: &TimeColumn,
    poses: impl Iterator<Item = Isometry3<f64>> + Clone,
) -> RecordingStreamResult<()> {
    rec.send_columns(
        path,
        [times.clone()],
        rerun::Transform3D::update_fields()
            .with_many_translation(poses.clone().map(|p| translation(&p)))
            .with_many_quaternion(poses.map(|p| quaternion(&p)))
            .columns_of_unit_batches()?,
    )
}

/// Logs one collision shape at `path` (its pose in the link frame, then the primitive).
fn log_shape(rec: &RecordingStream, path: &str, s: &PlacedShape) -> RecordingStreamResult<()> {
    log_shape_colored(rec, path, s, color(LINK))
}

/// [`log_shape`] in colour `rgba`.
fn log_shape_colored(
    rec: &RecordingStream,
    path: &str,
    s: &PlacedShape,
    rgba: rerun::Color,
) -> RecordingStreamResult<()> {
    log_pose(rec, path, &s.body_from_shape)?;
    let fill = rerun::components::FillMode::Solid;
    match &s.shape {
        &Shape::Box { size } => rec.log_static(
            path,
            &rerun::Boxes3D::from_sizes([[size[0] as f32, size[1] as f32, size[2] as f32]])
                .with_colors([rgba])
                .with_fill_mode(fill),
        ),
        &Shape::Cylinder { radius, length } => rec.log_static(
            path,
            &rerun::Cylinders3D::from_lengths_and_radii([length as f32], [radius as f32])
                .with_colors([rgba])
                .with_fill_mode(fill),
        ),
        // rerun's capsule starts at the origin; the URDF's is centred
        &Shape::Capsule { radius, length } => rec.log_static(
            path,
            &rerun::Capsules3D::from_lengths_and_radii([length as f32], [radius as f32])
                .with_translations([[0.0, 0.0, -0.5 * length as f32]])
                .with_colors([rgba])
                .with_fill_mode(fill),
        ),
        &Shape::Sphere { radius } => rec.log_static(
            path,
            &rerun::Ellipsoids3D::from_radii([radius as f32])
                .with_colors([rgba])
                .with_fill_mode(fill),
        ),
        Shape::Mesh(mesh) => rec.log_static(
            path,
            &rerun::Mesh3D::new(
                mesh.vertices
                    .iter()
                    .map(|v| [v.x as f32, v.y as f32, v.z as f32]),
            )
            .with_triangle_indices(mesh.triangles.iter().copied())
            .with_albedo_factor(rgba.0),
        ),
    }
}

/// A mesh file at a scale (its components' bits).
type MeshKey = (PathBuf, [u64; 3]);

/// The arm's visual meshes, each read once per recording and drawn for every case.
#[derive(Default)]
pub struct Meshes(Mutex<HashMap<MeshKey, Result<rerun::Mesh3D, VisualMeshError>>>);

/// A visual mesh that cannot be read: drawn as a warning in its place.
#[derive(Clone, Debug, thiserror::Error)]
#[error("visual mesh {}: {reason}", file.display())]
pub struct VisualMeshError {
    /// The file.
    file: PathBuf,
    /// The reader's reason.
    reason: String,
}

impl Meshes {
    /// The mesh of `file` at `scale` (uncoloured), read the first time it is asked for;
    /// the error names the file.
    fn get(&self, file: &Path, scale: &[f64; 3]) -> Result<rerun::Mesh3D, VisualMeshError> {
        let key = (file.to_path_buf(), scale.map(f64::to_bits));
        let mut cache = self.0.lock().unwrap_or_else(PoisonError::into_inner);
        cache
            .entry(key)
            .or_insert_with(|| read_mesh(file, scale))
            .clone()
    }
}

/// Reads a visual mesh (STL, OBJ, COLLADA) as the collision meshes are read
/// ([`crate::model::MeshFile`]), scaled.
fn read_mesh(file: &Path, scale: &[f64; 3]) -> Result<rerun::Mesh3D, VisualMeshError> {
    let mesh = crate::model::MeshFile::read(file).map_err(|e| VisualMeshError {
        file: file.to_path_buf(),
        reason: e.to_string(),
    })?;
    let scaled = |p: &nalgebra::Point3<f64>| {
        [
            (p.x * scale[0]) as f32,
            (p.y * scale[1]) as f32,
            (p.z * scale[2]) as f32,
        ]
    };
    let drawn = rerun::Mesh3D::new(mesh.vertices.iter().map(scaled))
        .with_triangle_indices(mesh.triangles.iter().copied());
    Ok(match &mesh.normals {
        Some(normals) => {
            drawn.with_vertex_normals(normals.iter().map(|n| [n.x as f32, n.y as f32, n.z as f32]))
        }
        None => drawn,
    })
}

/// Logs one visual element at `path`: its pose in the link frame, then the primitive or
/// the mesh in the URDF's colour (a mesh that cannot be read leaves a warning there).
fn log_visual(
    rec: &RecordingStream,
    path: &str,
    v: &PlacedVisual,
    meshes: &Meshes,
) -> RecordingStreamResult<()> {
    let rgba = v.color.map_or(color(LINK), |c| {
        let byte = |x: f64| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
        rerun::Color::from_unmultiplied_rgba(byte(c[0]), byte(c[1]), byte(c[2]), byte(c[3]))
    });
    let (file, scale) = match &v.geometry {
        VisualGeometry::Primitive(shape) => {
            let placed = PlacedShape {
                shape: shape.clone(),
                body_from_shape: v.body_from_visual,
                link: v.link.clone(),
            };
            return log_shape_colored(rec, path, &placed, rgba);
        }
        VisualGeometry::Mesh { file, scale } => (file, scale),
    };
    log_pose(rec, path, &v.body_from_visual)?;
    match meshes.get(file, scale) {
        Ok(mesh) => rec.log_static(path, &mesh.with_albedo_factor(rgba.0)),
        Err(e) => rec.log_static(
            path,
            &rerun::TextLog::new(e.to_string()).with_level(rerun::TextLogLevel::WARN),
        ),
    }
}

/// Logs the arm under its link frames: the URDF's visual elements when it has any, its
/// collision shapes otherwise.
fn log_arm(
    rec: &RecordingStream,
    base: &str,
    arm: &Arm,
    meshes: &Meshes,
) -> RecordingStreamResult<()> {
    rec.log_static(
        format!("{base}/world"),
        &rerun::ViewCoordinates::RIGHT_HAND_Z_UP(),
    )?;
    let bodies = std::iter::once((&arm.base_link, &arm.base_shapes, &arm.base_visuals)).chain(
        arm.joints
            .iter()
            .map(|j| (&j.child_link, &j.shapes, &j.visuals)),
    );
    let visual = !arm.base_visuals.is_empty() || arm.joints.iter().any(|j| !j.visuals.is_empty());
    for (link, shapes, visuals) in bodies {
        let at = |kind: &str, k: usize| format!("{base}/world/arm/{link}/{kind}_{k}");
        if visual {
            for (k, v) in visuals.iter().enumerate() {
                log_visual(rec, &at("visual", k), v, meshes)?;
            }
        } else {
            for (k, s) in shapes.iter().enumerate() {
                log_shape(rec, &at("shape", k), s)?;
            }
        }
    }
    Ok(())
}

/// Where the 3D view's eye starts, in the world frame: looking at the centre of the box
/// around the arm at `q0` and the contact body, from the side and above, far enough back to
/// see all of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Eye {
    /// The eye's position, m.
    pub position: Vector3<f64>,
    /// The point it looks at (and orbits), m.
    pub look_target: Vector3<f64>,
}

impl Eye {
    /// The view's vertical field of view (the viewer's default), rad.
    const FOV_Y: f64 = 55.0 * std::f64::consts::PI / 180.0;

    /// The eye that frames the arm at `q0` (its collision shapes and link frames) and the
    /// contact body `body`.
    pub fn framing(arm: &Arm, q0: &[f64], body: &ContactBodySpec) -> Self {
        let frames = arm.frames(q0);
        let bodies = std::iter::once((Isometry3::identity(), &arm.base_shapes)).chain(
            (frames.world_from_body.iter().copied()).zip(arm.joints.iter().map(|j| &j.shapes)),
        );
        let axes = [Vector3::x(), Vector3::y(), Vector3::z()];
        let directions: Vec<Vector3<f64>> = axes.iter().flat_map(|a| [*a, -a]).collect();
        let mut points = vec![frames.world_from_tool.translation.vector];
        for (pose, shapes) in bodies {
            points.push(pose.translation.vector);
            for sh in shapes {
                let support = |d: &Vector3<f64>| pose * sh.support(&(pose.rotation.inverse() * d));
                points.extend(directions.iter().map(|d| support(d).coords));
            }
        }
        let surface = Vector3::from(body.surface_point);
        let outward = Vector3::from(body.normal).normalize();
        let reach = Vector3::from(body.half_extents).norm();
        points.extend(directions.iter().map(|d| surface + d * reach));
        points.push(surface - outward * (6.0 * body.half_extents[2]).max(0.05 + reach));
        let lo = points.iter().fold(points[0], |m, p| m.inf(p));
        let hi = points.iter().fold(points[0], |m, p| m.sup(p));
        let look_target = (lo + hi) / 2.0;
        let radius = ((hi - lo) / 2.0).norm().max(0.05);
        let direction = Vector3::new(0.45, -1.0, 0.35).normalize();
        Self {
            position: look_target + direction * (1.1 * radius / (Self::FOV_Y / 2.0).sin()),
            look_target,
        }
    }
}

/// Logs the static part of case `base`'s scene: the arm (its visual meshes from
/// `meshes`), the contact body `body` with its spring axis, and the style of the contact
/// point and force arrow.
pub fn log_static(
    rec: &RecordingStream,
    base: &str,
    (arm, meshes): (&Arm, &Meshes),
    body: &ContactBodySpec,
) -> RecordingStreamResult<()> {
    log_arm(rec, base, arm, meshes)?;
    let outward = Vector3::from(body.normal).normalize();
    let hz = body.half_extents[2];
    log_pose(
        rec,
        &format!("{base}/world/body/box"),
        &Isometry3::from_parts(Vector3::zeros().into(), crate::sim::body_rotation(&outward)),
    )?;
    // the body's solids, as the plant builds them
    let solids = crate::sim::solids(body);
    let f32x3 = |v: &Vector3<f64>| [v.x as f32, v.y as f32, v.z as f32];
    let quaternion = |pose: &Isometry3<f64>| {
        let q = pose.rotation.coords;
        rerun::Quaternion::from_xyzw([q.x as f32, q.y as f32, q.z as f32, q.w as f32])
    };
    let colour = rerun::Color::from_unmultiplied_rgba(BODY.0, BODY.1, BODY.2, 110);
    let (mut boxes, mut cylinders) = (Vec::new(), Vec::new());
    for (solid, pose) in &solids {
        match solid {
            Solid::Cuboid(half) => boxes.push((*half, *pose)),
            Solid::Cylinder {
                half_length,
                radius,
            } => cylinders.push((*half_length, *radius, *pose)),
        }
    }
    rec.log_static(
        format!("{base}/world/body/box"),
        &rerun::Boxes3D::from_centers_and_half_sizes(
            boxes
                .iter()
                .map(|(_, pose)| f32x3(&pose.translation.vector)),
            boxes.iter().map(|(half, _)| f32x3(half)),
        )
        .with_quaternions(boxes.iter().map(|(_, pose)| quaternion(pose)))
        .with_colors([colour])
        .with_fill_mode(rerun::components::FillMode::Solid),
    )?;
    if !cylinders.is_empty() {
        rec.log_static(
            format!("{base}/world/body/box/cylinder"),
            &rerun::Cylinders3D::from_lengths_and_radii(
                cylinders.iter().map(|(h, _, _)| 2.0 * *h as f32),
                cylinders.iter().map(|(_, r, _)| *r as f32),
            )
            .with_centers(
                cylinders
                    .iter()
                    .map(|(_, _, pose)| f32x3(&pose.translation.vector)),
            )
            .with_quaternions(cylinders.iter().map(|(_, _, pose)| quaternion(pose)))
            .with_colors([colour])
            .with_fill_mode(rerun::components::FillMode::Solid),
        )?;
    }
    // the spring-damper axis: from the body's underside at rest to its anchor
    let surface = Vector3::from(body.surface_point);
    let under = surface - outward * (2.0 * hz);
    let anchor = under - outward * (4.0 * hz).max(0.05);
    let f = |v: Vector3<f64>| [v.x as f32, v.y as f32, v.z as f32];
    rec.log_static(
        format!("{base}/world/spring"),
        &rerun::LineStrips3D::new([[f(under), f(anchor)]])
            .with_colors([color(Rgb(90, 90, 90))])
            .with_radii([0.002_f32]),
    )?;
    rec.log_static(
        format!("{base}/world/contact"),
        &rerun::Points3D::update_fields()
            .with_colors([color(GREEN)])
            .with_radii([0.006_f32]),
    )?;
    rec.log_static(
        format!("{base}/world/contact_force"),
        &rerun::Arrows3D::update_fields()
            .with_colors([color(RED)])
            .with_radii([0.008_f32]),
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every link frame, the tool and the contact body's corners lie inside the eye's
    /// vertical field of view (the narrower one), whichever arm and body.
    #[test]
    fn the_eye_sees_the_whole_arm_and_the_body() {
        for (urdf, tool, q0) in [
            ("assets/planar3.urdf", "ee", vec![-0.3, 1.2, 0.67]),
            (
                "assets/panda_like.urdf",
                "tcp",
                vec![0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.8],
            ),
        ] {
            let arm = Arm::from_urdf_file(std::path::Path::new(urdf), Some(tool)).unwrap();
            let frames = arm.frames(&q0);
            let tool_at = frames.world_from_tool.translation.vector;
            let body = ContactBodySpec {
                stiffness: 1e5,
                damping: 0.0,
                mass: 0.1,
                friction: 0.0,
                face: Default::default(),
                surface_point: (tool_at - Vector3::z() * 0.01).into(),
                normal: [0.0, 0.0, 1.0],
                half_extents: [0.05, 0.05, 0.02],
            };
            let eye = Eye::framing(&arm, &q0, &body);
            let look = (eye.look_target - eye.position).normalize();
            let corners = [-1.0, 1.0].iter().flat_map(|&sx| {
                [-1.0, 1.0].map(|sy| {
                    Vector3::from(body.surface_point) + Vector3::new(0.05 * sx, 0.05 * sy, -0.04)
                })
            });
            let points = (frames.world_from_body.iter().map(|f| f.translation.vector))
                .chain([tool_at, Vector3::zeros()])
                .chain(corners);
            for p in points {
                let angle = (p - eye.position).normalize().dot(&look).acos();
                assert!(
                    angle < Eye::FOV_Y / 2.0,
                    "{urdf}: {p:?} at {angle} rad off axis"
                );
            }
        }
    }
}
