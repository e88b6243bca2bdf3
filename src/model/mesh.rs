//! Mesh geometry from a URDF: resolving `package://`, `file://` and relative URIs to files,
//! and reading STL, OBJ and COLLADA triangle meshes (with `mesh-loader`), scaled.

use nalgebra::{Matrix4, Point3, Vector3};
use serde::{Serialize, Serializer};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A triangle mesh in its shape frame, m.
#[derive(Clone, Debug, PartialEq)]
pub struct TriangleMesh {
    /// The URI the URDF gave.
    pub uri: String,
    /// The file it was read from.
    pub file: PathBuf,
    /// Vertices, scaled.
    pub vertices: Vec<Point3<f64>>,
    /// Triangles, as indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

impl Serialize for TriangleMesh {
    /// The URI and the sizes, not every vertex.
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut m = s.serialize_struct("TriangleMesh", 3)?;
        m.serialize_field("uri", &self.uri)?;
        m.serialize_field("vertices", &self.vertices.len())?;
        m.serialize_field("triangles", &self.triangles.len())?;
        m.end()
    }
}

/// Why a mesh file cannot be found or used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// The file could not be read as a mesh.
    #[error("{}: {reason}", file.display())]
    Read {
        /// The file.
        file: PathBuf,
        /// The reader's reason.
        reason: String,
    },
    /// The file holds no triangle.
    #[error("{}: no triangles", .0.display())]
    NoTriangles(PathBuf),
    /// A vertex is NaN or infinite.
    #[error("{}: vertex {vertex} is not finite: ({}, {}, {})", file.display(), at[0], at[1], at[2])]
    NotFinite {
        /// The file.
        file: PathBuf,
        /// The vertex, 1-based.
        vertex: usize,
        /// Its coordinates as written.
        at: [f32; 3],
    },
    /// A `package://` URI with no package folder to look in.
    #[error(
        "package '{0}' cannot be found: no package folders (give arm.package_paths or \
         --package-path, or set ROS_PACKAGE_PATH or AMENT_PREFIX_PATH)"
    )]
    NoPackageFolders(String),
    /// A `package://` URI in none of the package folders.
    #[error("not found; tried {}", .0.join(", "))]
    NotInPackages(Vec<String>),
    /// A relative or `file://` path that is not a file.
    #[error("not found at {}", .0.display())]
    NotFound(PathBuf),
}

/// A mesh file's parts as one mesh, unscaled, in f64: each part's faces offset by the
/// vertices of the parts before it (mesh-loader's own `merge_meshes`, to 0.1.13 at least,
/// offsets by the last part's last face index instead, which points the faces of a third
/// part on at other parts' vertices), and each part moved by the COLLADA node transform
/// mesh-loader dropped ([`super::collada`]).
pub struct MeshFile {
    /// Vertices.
    pub vertices: Vec<Point3<f64>>,
    /// Unit normals per vertex, when every part has them.
    pub normals: Option<Vec<Vector3<f64>>>,
    /// Triangles, as indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

impl MeshFile {
    /// Reads the mesh file `path` (STL, OBJ or COLLADA, by extension), every part merged.
    pub fn read(path: &Path) -> Result<Self, MeshError> {
        let scene = mesh_loader::Loader::default()
            .load(path)
            .map_err(|e| MeshError::Read {
                file: path.to_path_buf(),
                reason: e.to_string(),
            })?;
        // a non-finite vertex would make every contact test with the mesh fail silently
        let bad = (scene.meshes.iter().flat_map(|m| m.vertices.iter()))
            .enumerate()
            .find(|(_, v)| v.iter().any(|c| !c.is_finite()));
        if let Some((i, v)) = bad {
            return Err(MeshError::NotFinite {
                file: path.to_path_buf(),
                vertex: i + 1,
                at: *v,
            });
        }
        let is_collada = (path.extension()).is_some_and(|e| e.eq_ignore_ascii_case("dae"));
        let dropped = match is_collada {
            true => std::fs::read_to_string(path)
                .map(|text| super::collada::dropped_transforms(&text))
                .unwrap_or_default(),
            false => HashMap::new(),
        };
        let merged = Self::merge(&scene.meshes, &dropped);
        if merged.triangles.is_empty() {
            return Err(MeshError::NoTriangles(path.to_path_buf()));
        }
        Ok(merged)
    }

    fn merge(parts: &[mesh_loader::Mesh], dropped: &HashMap<String, Matrix4<f64>>) -> Self {
        let (mut vertices, mut triangles) = (Vec::new(), Vec::new());
        let with_normals = parts.iter().all(|p| p.normals.len() == p.vertices.len());
        let mut normals = Vec::new();
        let f64s = |v: &[f32; 3]| Vector3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]));
        for part in parts {
            let offset = vertices.len() as u32;
            triangles.extend(part.faces.iter().map(|f| f.map(|i| i + offset)));
            let moved = dropped.get(&part.name);
            vertices.extend(part.vertices.iter().map(|v| {
                let p = Point3::from(f64s(v));
                moved.map_or(p, |t| t.transform_point(&p))
            }));
            if with_normals {
                normals.extend(part.normals.iter().map(|n| {
                    let n = f64s(n);
                    moved.map_or(n, |t| t.transform_vector(&n).normalize())
                }));
            }
        }
        Self {
            vertices,
            normals: with_normals.then_some(normals),
            triangles,
        }
    }
}

impl TriangleMesh {
    /// Reads the mesh file `path` (STL, OBJ or COLLADA, by extension), every part merged,
    /// with each vertex scaled by `scale`.
    pub fn read(path: &Path, uri: &str, scale: Vector3<f64>) -> Result<Self, MeshError> {
        let file = MeshFile::read(path)?;
        Ok(Self {
            uri: uri.to_string(),
            file: path.to_path_buf(),
            vertices: (file.vertices.iter())
                .map(|p| Point3::from(p.coords.component_mul(&scale)))
                .collect(),
            triangles: file.triangles,
        })
    }

    /// The vertex farthest along `d`.
    pub fn support(&self, d: &Vector3<f64>) -> Point3<f64> {
        self.vertices
            .iter()
            .copied()
            .max_by(|a, b| a.coords.dot(d).total_cmp(&b.coords.dot(d)))
            .unwrap_or_else(Point3::origin)
    }

    /// The enclosed volume by the divergence theorem (for a closed, consistently oriented
    /// surface; its magnitude otherwise means little), m^3.
    pub fn volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize].coords);
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum::<f64>()
            .abs()
    }
}

/// Where a URDF's mesh URIs are looked for.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshPaths {
    /// The URDF's folder, for relative paths.
    pub dir: PathBuf,
    /// Folders for `package://NAME/...`: each holds package folders (`ROOT/NAME`), or is
    /// the package itself (its name is `NAME`); an install prefix's `share/` holds them too.
    pub packages: Vec<PathBuf>,
}

impl MeshPaths {
    /// Relative paths from `dir`; packages from `extra`, then `ROS_PACKAGE_PATH`, then the
    /// `share` folders of `AMENT_PREFIX_PATH`.
    pub fn new(dir: &Path, extra: &[PathBuf]) -> Self {
        let mut packages = extra.to_vec();
        let split = |var: &str| -> Vec<PathBuf> {
            std::env::var_os(var)
                .map(|v| std::env::split_paths(&v).collect())
                .unwrap_or_default()
        };
        packages.extend(split("ROS_PACKAGE_PATH"));
        packages.extend(
            split("AMENT_PREFIX_PATH")
                .into_iter()
                .map(|p| p.join("share")),
        );
        Self {
            dir: dir.to_path_buf(),
            packages,
        }
    }

    /// The file a URI names, or what was searched.
    pub fn resolve(&self, uri: &str) -> Result<PathBuf, MeshError> {
        if let Some(rest) = uri.strip_prefix("package://") {
            let (name, path) = rest.split_once('/').unwrap_or((rest, ""));
            let mut tried = Vec::new();
            for root in &self.packages {
                let mut candidates = vec![root.join(name).join(path)];
                if root.file_name().is_some_and(|n| n == name) {
                    candidates.push(root.join(path));
                }
                for c in candidates {
                    if c.is_file() {
                        return Ok(c);
                    }
                    tried.push(c.display().to_string());
                }
            }
            return Err(if self.packages.is_empty() {
                MeshError::NoPackageFolders(name.to_string())
            } else {
                MeshError::NotInPackages(tried)
            });
        }
        let path = uri.strip_prefix("file://").unwrap_or(uri);
        let file = self.dir.join(path);
        if file.is_file() {
            Ok(file)
        } else {
            Err(MeshError::NotFound(file))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each part's triangle stays on its own vertices (mesh-loader's `merge_meshes` put
    /// the third part's on the second's).
    #[test]
    fn parts_merge_on_their_own_vertices() {
        let file =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/meshes/three_parts.obj");
        let mesh = TriangleMesh::read(&file, "three_parts.obj", Vector3::repeat(1.0)).unwrap();
        assert_eq!(mesh.triangles.len(), 3);
        for (part, t) in mesh.triangles.iter().enumerate() {
            let x0 = 10.0 * part as f64;
            let xs: Vec<f64> = t.iter().map(|&i| mesh.vertices[i as usize].x).collect();
            assert_eq!(xs, [x0, x0 + 1.0, x0], "part {part}: {t:?}");
        }
    }
}
