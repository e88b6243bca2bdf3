//! Simulation only: one case, or up to sixteen of one plan in a shared world, stepped
//! with their controllers in the loop ([`Case`]), the series its metrics come from, its
//! trace, and the linear prediction from its contact state. It returns what happened
//! ([`CaseOutcome`]); the judge says what that means.

mod case;
mod closed_loop;
mod series;
mod stepping;
mod trace;

pub use case::{Case, CaseOutcome, Member, PredictedForce, Stopped, Watch};
pub use closed_loop::ClosedLoop;
pub use series::{Sample, Series};
pub use stepping::Tap;
pub use trace::{CaseTrace, TracePiece, TraceRow};
