//! Where in the scenario's text a resolved value came from, for an error that names it.

use crate::scenario::{locate, locate_offset, position, Loaded, ScenarioError};

/// An error at a field of the scenario.
pub fn at(loaded: &Loaded, field: &str, message: String) -> ScenarioError {
    ScenarioError {
        file: loaded.path.display().to_string(),
        position: locate(&loaded.text, field),
        path: field.to_string(),
        message,
    }
}

/// An error at entry `key` of the map at field `map` (`controller.parameters`), placed
/// at the key's quoted name where the text has it, else at the map.
pub fn at_entry(loaded: &Loaded, map: &str, key: &str, message: String) -> ScenarioError {
    let text = &loaded.text;
    let quoted = format!("{key:?}");
    let entry = locate_offset(text, map).and_then(|s| Some(s + text.get(s..)?.find(&quoted)?));
    ScenarioError {
        file: loaded.path.display().to_string(),
        position: entry
            .map(|at| position(text, at))
            .or_else(|| locate(text, map)),
        path: format!("{map}.{key}"),
        message,
    }
}
