//! The files a run's numbers depend on, each with a hash of its content: the scenario,
//! the URDF, its collision meshes, an FMU, and the files an External program's command
//! names. `summary.json` lists them, and `merge` refuses shards that ran different ones.
//! Visual meshes are not among them: they change the recording, never a number.

use super::{ControllerSpec, Scenario};
use crate::model::{Arm, Shape};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What a file is to the run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// The scenario file.
    Scenario,
    /// The arm's URDF.
    Urdf,
    /// A collision mesh of the URDF.
    Mesh,
    /// The FMU that is the controller.
    Fmu,
    /// A file an External program's command names (its script, its binary).
    Program,
}

/// A file and the hash of its content.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Input {
    /// What the file is to the run.
    pub role: Role,
    /// The file as the scenario or the URDF names it, the same on every machine (the
    /// scenario by its file name).
    pub name: String,
    /// [`content_hash`] of its bytes.
    pub hash: String,
}

/// FNV-1a, 64 bits, as 16 hex digits: a stable hash of `bytes`.
pub fn content_hash(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The hash of a run's inputs together: of their roles and hashes, a line each. Not of
/// their names: each is in the content of the file before it (the URDF's in the scenario,
/// a mesh's in the URDF), but for the scenario's own, so a copy of a scenario under
/// another name hashes the same.
pub fn inputs_hash(inputs: &[Input]) -> String {
    let listing: String = (inputs.iter())
        .map(|i| format!("{:?} {}\n", i.role, i.hash))
        .collect();
    content_hash(listing.as_bytes())
}

/// The inputs of scenario `s` read from `path` (its text `text`, its relative paths from
/// `dir`, its arm `arm`): each file once, in the order above; a file that cannot be read
/// now is the error naming the field that names it.
pub fn of(
    s: &Scenario,
    text: &str,
    path: &Path,
    dir: &Path,
    arm: &Arm,
) -> Result<Vec<Input>, (&'static str, String)> {
    let file_name = path.file_name().unwrap_or(path.as_os_str());
    let mut inputs = vec![Input {
        role: Role::Scenario,
        name: file_name.to_string_lossy().into_owned(),
        hash: content_hash(text.as_bytes()),
    }];
    let mut add = |role, name: String, file: &Path, field| {
        if inputs.iter().any(|i| i.role == role && i.name == name) {
            return Ok(());
        }
        let bytes = std::fs::read(file).map_err(|e| (field, format!("{}: {e}", file.display())))?;
        let hash = content_hash(&bytes);
        inputs.push(Input { role, name, hash });
        Ok(())
    };
    add(
        Role::Urdf,
        s.arm.urdf.display().to_string(),
        &dir.join(&s.arm.urdf),
        "arm.urdf",
    )?;
    let shapes = (arm.joints.iter().flat_map(|j| &j.shapes)).chain(&arm.base_shapes);
    for placed in shapes {
        if let Shape::Mesh(mesh) = &placed.shape {
            add(Role::Mesh, mesh.uri.clone(), &mesh.file, "arm.urdf")?;
        }
    }
    match &s.controller {
        ControllerSpec::Fmu(f) => {
            let file = dir.join(&f.path);
            // a missing FMU is the plan's error, with what it expected
            if file.is_file() {
                add(
                    Role::Fmu,
                    f.path.display().to_string(),
                    &file,
                    "controller.path",
                )?;
            }
        }
        ControllerSpec::External(e) => {
            // relative words that are files: the program's own, not the system's
            for word in e.command.iter().filter(|w| Path::new(w).is_relative()) {
                let file = dir.join(word);
                if file.is_file() {
                    add(Role::Program, word.clone(), &file, "controller.command")?;
                }
            }
        }
        _ => {}
    }
    Ok(inputs)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// FNV-1a's published test vectors (the empty string and "a").
    #[test]
    fn content_hash_is_fnv_1a() {
        assert_eq!(content_hash(b""), "cbf29ce484222325");
        assert_eq!(content_hash(b"a"), "af63dc4c8601ec8c");
        assert_eq!(content_hash(b"foobar"), "85944171f73967e8");
    }

    fn listed(scenario: &str) -> Vec<(Role, String)> {
        let loaded = crate::scenario::load(Path::new(scenario)).unwrap();
        (loaded.inputs.into_iter())
            .map(|i| (i.role, i.name))
            .collect()
    }

    /// A URDF's collision mesh is an input, once though two links' shapes could name it;
    /// a program's script is, its interpreter (found on PATH) is not.
    #[test]
    fn inputs_are_the_files_the_numbers_depend_on() {
        let owned = |v: &[(Role, &str)]| -> Vec<(Role, String)> {
            v.iter().map(|(r, n)| (*r, n.to_string())).collect()
        };
        assert_eq!(
            listed("scenarios/panda_press.ron"),
            owned(&[
                (Role::Scenario, "panda_press.ron"),
                (Role::Urdf, "../assets/panda_like.urdf"),
                (Role::Mesh, "meshes/press_tool.stl"),
            ])
        );
        assert_eq!(
            listed("scenarios/python_force_pi.ron"),
            owned(&[
                (Role::Scenario, "python_force_pi.ron"),
                (Role::Urdf, "../assets/planar3.urdf"),
                (Role::Program, "../examples/controllers/force_pi.py"),
            ])
        );
        let loaded = crate::scenario::load(Path::new("scenarios/panda_press.ron")).unwrap();
        let stl = std::fs::read("assets/meshes/press_tool.stl").unwrap();
        assert_eq!(loaded.inputs[2].hash, content_hash(&stl));
    }

    #[test]
    fn the_inputs_hash_changes_with_any_files_content() {
        let input = |name: &str, hash: &str| Input {
            role: Role::Mesh,
            name: name.into(),
            hash: hash.into(),
        };
        let a = [input("m.stl", "0000000000000001")];
        let b = [input("m.stl", "0000000000000002")];
        let renamed = [input("n.stl", "0000000000000001")];
        let more = [a[0].clone(), input("n.stl", "0000000000000001")];
        assert_ne!(inputs_hash(&a), inputs_hash(&b));
        assert_ne!(inputs_hash(&a), inputs_hash(&more));
        assert_eq!(
            inputs_hash(&a),
            inputs_hash(&renamed),
            "names are in the contents"
        );
    }
}
