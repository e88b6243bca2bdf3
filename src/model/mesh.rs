//! Mesh geometry from a URDF: resolving `package://`, `file://` and relative URIs to files,
//! and reading STL, OBJ and COLLADA triangle meshes (with `mesh-loader`), scaled.

use nalgebra::{Point3, Vector3};
use serde::{Serialize, Serializer};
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

impl TriangleMesh {
    /// Reads the mesh file `path` (STL, OBJ or COLLADA, by extension), every part merged,
    /// with each vertex scaled by `scale`.
    pub fn read(path: &Path, uri: &str, scale: Vector3<f64>) -> Result<Self, MeshError> {
        let scene = mesh_loader::Loader::default()
            .merge_meshes(true)
            .load(path)
            .map_err(|e| MeshError::Read {
                file: path.to_path_buf(),
                reason: e.to_string(),
            })?;
        let mesh = scene.meshes.into_iter().next().unwrap_or_default();
        if mesh.faces.is_empty() {
            return Err(MeshError::NoTriangles(path.to_path_buf()));
        }
        let vertices: Vec<Point3<f64>> = mesh
            .vertices
            .iter()
            .map(|v| {
                let p = Vector3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]));
                Point3::from(p.component_mul(&scale))
            })
            .collect();
        // a non-finite vertex would make every contact test with the mesh fail silently
        if let Some((i, v)) = mesh
            .vertices
            .iter()
            .enumerate()
            .find(|(_, v)| v.iter().any(|c| !c.is_finite()))
        {
            return Err(MeshError::NotFinite {
                file: path.to_path_buf(),
                vertex: i + 1,
                at: *v,
            });
        }
        Ok(Self {
            uri: uri.to_string(),
            file: path.to_path_buf(),
            vertices,
            triangles: mesh.faces,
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
