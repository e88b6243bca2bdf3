//! A URDF link's collision and visual elements, placed in the body that carries it:
//! primitives as they are, meshes resolved to their files.

use super::mesh::{MeshPaths, TriangleMesh};
use super::urdf::{pose, Fault};
use super::{PlacedShape, PlacedVisual, Shape, VisualGeometry};
use nalgebra::{Isometry3, Vector3};
use std::sync::Arc;

pub(super) fn shapes_of(
    l: &urdf_rs::Link,
    body_from_link: &Isometry3<f64>,
    meshes: &MeshPaths,
) -> Result<Vec<PlacedShape>, Fault> {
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
            urdf_rs::Geometry::Mesh { filename, scale } => {
                let file = meshes
                    .resolve(filename)
                    .map_err(|e| format!("link '{}': mesh '{filename}': {e}", l.name))?;
                let scale = scale.as_ref().map_or(Vector3::repeat(1.0), |s| s.0.into());
                let mesh = TriangleMesh::read(&file, filename, scale)
                    .map_err(|e| format!("link '{}': mesh '{filename}': {e}", l.name))?;
                Shape::Mesh(Arc::new(mesh))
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

/// The visual elements of link `l`, placed in its body: primitives as they are, meshes
/// resolved to their files (read only when a recording draws them), colours from the
/// material, or from the robot's material of that name.
pub(super) fn visuals_of(
    l: &urdf_rs::Link,
    body_from_link: &Isometry3<f64>,
    meshes: &MeshPaths,
    materials: &[urdf_rs::Material],
) -> Result<Vec<PlacedVisual>, Fault> {
    let mut out = Vec::new();
    for v in &l.visual {
        let geometry = match &v.geometry {
            urdf_rs::Geometry::Box { size } => {
                VisualGeometry::Primitive(Shape::Box { size: size.0 })
            }
            urdf_rs::Geometry::Cylinder { radius, length } => {
                VisualGeometry::Primitive(Shape::Cylinder {
                    radius: *radius,
                    length: *length,
                })
            }
            urdf_rs::Geometry::Capsule { radius, length } => {
                VisualGeometry::Primitive(Shape::Capsule {
                    radius: *radius,
                    length: *length,
                })
            }
            urdf_rs::Geometry::Sphere { radius } => {
                VisualGeometry::Primitive(Shape::Sphere { radius: *radius })
            }
            urdf_rs::Geometry::Mesh { filename, scale } => VisualGeometry::Mesh {
                file: meshes
                    .resolve(filename)
                    .map_err(|e| format!("link '{}': visual mesh '{filename}': {e}", l.name))?,
                scale: scale.as_ref().map_or([1.0; 3], |s| s.0),
            },
        };
        let color = v.material.as_ref().and_then(|m| {
            m.color
                .as_ref()
                .or_else(|| {
                    materials
                        .iter()
                        .find(|r| r.name == m.name)
                        .and_then(|r| r.color.as_ref())
                })
                .map(|c| c.rgba.0)
        });
        out.push(PlacedVisual {
            geometry,
            body_from_visual: body_from_link * pose(&v.origin),
            color,
            link: l.name.clone(),
        });
    }
    Ok(out)
}
