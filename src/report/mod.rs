//! What the commands print: the design and analysis reports (text and JSON), the arm
//! report, and what a scenario resolves to.

pub mod arm;
mod check;
pub mod cover;
pub mod design;

pub use check::describe;
pub use design::{
    analysis_json_report, analysis_text_report, design_json, design_text, envelope_text, Inputs,
};
