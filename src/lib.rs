//! testbench: robust force control of a manipulator against an uncertain contact
//! environment. The design core follows the paper `robust-contact-control` (see
//! `docs/math.md`): sensitivity functions, the robustness conditions of eq 13-19, and the
//! synthesis of the force compensator `H(s)` by the modified problem of section 5.
#![warn(missing_docs)]

pub mod arm_report;
pub mod bench;
pub mod control;
pub mod io;
pub mod lti;
pub mod model;
pub mod plots;
pub mod predict;
pub mod recording;
pub mod report;
pub mod robust;
pub mod run;
pub mod scenario;
pub mod sim;
