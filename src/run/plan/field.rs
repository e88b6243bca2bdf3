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
