//! The paper's sections 3-5: the contact loop, its sensitivity functions, the robustness
//! conditions, and the synthesis of the force compensator by the modified problem.

pub mod admittance;
pub mod analysis;
pub mod conditions;
pub mod cover;
pub mod envelope;
mod nelder_mead;
pub mod pick;
pub mod plant;
pub mod requirement;
pub mod sampled;
pub mod sensitivity;
pub mod synthesis;

pub use analysis::Analysis;
pub use conditions::Conditions;
pub use plant::{plant, Environment, TargetDynamics};
pub use sensitivity::Sensitivities;
pub use synthesis::{synthesize, Design, Problem, Route, SynthesisError};

use num_complex::Complex64;

/// Serialises complex numbers as `[re, im]` pairs.
pub(crate) fn serialize_roots<S: serde::Serializer>(
    v: &[Complex64],
    s: S,
) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(v.len()))?;
    for z in v {
        seq.serialize_element(&[z.re, z.im])?;
    }
    seq.end()
}
