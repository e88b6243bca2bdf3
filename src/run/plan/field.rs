//! Where in the scenario's text a resolved value came from, for an error that names it.

use crate::scenario::{locate, Loaded, ScenarioError};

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
    let start = locate(text, map).map(|(line, col)| {
        let before: usize = text
            .split_inclusive('\n')
            .take(line - 1)
            .map(str::len)
            .sum();
        before + col - 1
    });
    let entry = start.and_then(|s| Some(s + text.get(s..)?.find(&format!("{key:?}"))?));
    let position = entry.map(|at| {
        let line = text[..at].matches('\n').count() + 1;
        (line, at - text[..at].rfind('\n').map_or(0, |n| n + 1) + 1)
    });
    ScenarioError {
        file: loaded.path.display().to_string(),
        position: position.or_else(|| locate(text, map)),
        path: format!("{map}.{key}"),
        message,
    }
}
