//! The node transforms of a COLLADA file that mesh-loader drops. To 0.1.13 at least, it
//! takes any transform within 0.01 of the identity, entry by entry, for the identity
//! (`Matrix4x4::is_identity`, an epsilon of `10e-3`): example-robot-data's Panda
//! `link4.dae` places its four parts 3 mm along y, and mesh-loader left them at the
//! origin. This module reads the visual scene's nodes in f64 and gives, for each geometry
//! whose transform mesh-loader would drop, that transform, to apply after loading.

use nalgebra::{Matrix4, Rotation3, Unit, Vector3};
use std::collections::HashMap;

/// mesh-loader's tolerance for the identity.
const LOADER_EPSILON: f64 = 10e-3;

/// The transforms (of each geometry id) that mesh-loader takes for the identity although
/// they are not: node chain from the scene's root, the file's unit included. Empty when
/// the file cannot be read here (mesh-loader then reports it) or uses a transform this
/// does not read (`lookat`, `skew`).
pub(super) fn dropped_transforms(text: &str) -> HashMap<String, Matrix4<f64>> {
    let Ok(doc) = roxmltree::Document::parse(text) else {
        return HashMap::new();
    };
    let root = doc.root_element();
    let unit = child(root, "asset")
        .and_then(|a| child(a, "unit"))
        .and_then(|u| u.attribute("meter"))
        .and_then(|m| m.trim().parse::<f64>().ok())
        .unwrap_or(1.0);
    let Some(url) = child(root, "scene")
        .and_then(|s| child(s, "instance_visual_scene"))
        .and_then(|i| i.attribute("url"))
        .and_then(|u| u.strip_prefix('#'))
    else {
        return HashMap::new();
    };
    let Some(scene) = doc
        .descendants()
        .find(|n| n.has_tag_name("visual_scene") && n.attribute("id") == Some(url))
    else {
        return HashMap::new();
    };
    let mut out = HashMap::new();
    let start = Matrix4::new_scaling(unit);
    if walk(scene, &start, &mut out).is_none() {
        return HashMap::new();
    }
    out.retain(|_, t: &mut Matrix4<f64>| {
        *t != Matrix4::identity() && (*t - Matrix4::identity()).abs().max() <= LOADER_EPSILON
    });
    out
}

fn child<'a, 'i>(n: roxmltree::Node<'a, 'i>, name: &str) -> Option<roxmltree::Node<'a, 'i>> {
    n.children().find(|c| c.has_tag_name(name))
}

/// Collects the transform of every `instance_geometry` under `node`, whose parent's
/// transform is `parent`; `None` on a transform this does not read.
fn walk(
    node: roxmltree::Node,
    parent: &Matrix4<f64>,
    out: &mut HashMap<String, Matrix4<f64>>,
) -> Option<()> {
    let mut at = *parent;
    for c in node.children().filter(roxmltree::Node::is_element) {
        let values = || -> Vec<f64> {
            (c.text().unwrap_or(""))
                .split_whitespace()
                .filter_map(|v| v.replace(',', ".").parse().ok())
                .collect()
        };
        match c.tag_name().name() {
            "matrix" => {
                let v = values();
                (v.len() == 16).then_some(())?;
                at *= Matrix4::from_row_slice(&v);
            }
            "translate" => {
                let v = values();
                (v.len() == 3).then_some(())?;
                at *= Matrix4::new_translation(&Vector3::new(v[0], v[1], v[2]));
            }
            "rotate" => {
                let v = values();
                (v.len() == 4).then_some(())?;
                let axis = Unit::try_new(Vector3::new(v[0], v[1], v[2]), 0.0)?;
                at *= Rotation3::from_axis_angle(&axis, v[3].to_radians()).to_homogeneous();
            }
            "scale" => {
                let v = values();
                (v.len() == 3).then_some(())?;
                at *= Matrix4::new_nonuniform_scaling(&Vector3::new(v[0], v[1], v[2]));
            }
            "lookat" | "skew" => return None,
            _ => {}
        }
    }
    for c in node.children().filter(roxmltree::Node::is_element) {
        match c.tag_name().name() {
            "instance_geometry" => {
                if let Some(id) = c.attribute("url").and_then(|u| u.strip_prefix('#')) {
                    out.insert(id.to_string(), at);
                }
            }
            "node" => walk(c, &at, out)?,
            _ => {}
        }
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = r##"<COLLADA><asset><unit meter="1"/></asset>
      <library_visual_scenes><visual_scene id="Scene">
        <node id="a"><matrix>1 0 0 0 0 1 0 0.003 0 0 1 0 0 0 0 1</matrix>
          <instance_geometry url="#near"/></node>
        <node id="b"><translate>0 0.5 0</translate><instance_geometry url="#far"/>
          <node id="c"><translate>0 -0.5 0.002</translate><instance_geometry url="#nested"/></node>
        </node>
        <node id="d"><instance_geometry url="#plain"/></node>
      </visual_scene></library_visual_scenes>
      <scene><instance_visual_scene url="#Scene"/></scene></COLLADA>"##;

    #[test]
    fn the_transforms_within_the_loaders_epsilon_are_the_ones_given() {
        let t = dropped_transforms(SCENE);
        let mut ids: Vec<&str> = t.keys().map(String::as_str).collect();
        ids.sort();
        // far: 0.5 m, which the loader applies; plain: the identity
        assert_eq!(ids, ["near", "nested"]);
        assert_eq!(t["near"][(1, 3)], 0.003);
        let nested = t["nested"];
        assert_eq!((nested[(1, 3)], nested[(2, 3)]), (0.0, 0.002));
    }

    #[test]
    fn a_unit_other_than_the_metre_is_the_loaders_to_apply() {
        let mm = SCENE.replace(r#"meter="1""#, r#"meter="0.001""#);
        assert!(dropped_transforms(&mm).is_empty());
    }
}
