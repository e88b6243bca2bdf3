//! SISO linear time-invariant systems in f64: polynomials, rational transfer functions in
//! zpk form, frequency response and the H-infinity norm, spectral factorisation, all-pass
//! factors, discretisation to second-order sections, and a transfer-function parser.

pub mod discrete;
pub mod norm;
pub mod parse;
pub mod poly;
pub mod spectral;
pub mod state_space;
pub mod tf;

pub use discrete::{DiscreteTf, Method, Sos, SosFilter};
pub use norm::{hinf_norm, Peak};
pub use parse::{parse_tf, ParseError};
pub use poly::Poly;
pub use spectral::{all_pass, Spectrum};
pub use state_space::StateSpace;
pub use tf::Tf;
