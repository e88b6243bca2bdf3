//! testbench: robust force control of a manipulator against an uncertain contact
//! environment. The design core follows the paper *Robust Control of a Manipulator
//! Contacting the Uncertain Environment* (`docs/math.md`): sensitivity functions, the
//! robustness conditions of eq 13-19, and the synthesis of the force compensator `H(s)` by
//! the modified problem of section 5. The rest tests a design in simulation: see
//! `docs/architecture.md` for how a scenario flows from its file to Rapier and back.
#![warn(missing_docs)]

pub mod bench;
pub mod cli;
pub mod control;
pub mod io;
pub mod lti;
pub mod model;
pub mod palette;
pub mod plot;
pub mod recording;
pub mod report;
pub mod robust;
pub mod run;
pub mod sampling;
pub mod scenario;
pub mod search;
pub mod sim;
