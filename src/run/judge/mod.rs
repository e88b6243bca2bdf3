//! Judging what happened: pure functions of a case's metrics and ending against the
//! plan's limits ([`failures`], the one verdict), the theory's view of its environment,
//! the run's tally and robustness section, and the step check's comparison. Nothing here
//! simulates.

mod failure;
mod margin;
mod result;
mod robustness;
mod step_check;
mod tally;
mod theory;
mod verdict;

pub use failure::{CaseFailure, Divergence};
pub use margin::margin;
pub use result::CaseResult;
pub use robustness::Robustness;
pub use step_check::{compare, pick, position, Checked, Compared, Finer, Move, Picked, StepCheck};
pub use tally::{keep_worst, worse_first, CaseDigest, LeastMargin, Tally, WORST_KEPT};
pub use theory::CaseTheory;
pub use verdict::{failures, verdict};
