//! The step check's reruns: a few of a run's cases simulated again with a step `refine`
//! times finer, compared by the judge ([`crate::run::judge::compare`]); the cases that
//! disagree, once more at a step finer again, to name the step that converges.

use crate::run::judge::{compare, pick, position, CaseResult, Checked, Compared, Finer};
use crate::run::judge::{Picked, StepCheck, Tally};
use crate::run::plan::Plan;
use crate::run::runner::{stream_cases, RunError, RunOptions};

/// Runs the check of `plan`'s cases in `tally` with `options` (threads and interrupt; a
/// wall-clock limit grows with the refinement). `Ok(None)` when it was interrupted.
pub fn check_step(
    plan: &Plan,
    tally: &Tally,
    options: &RunOptions,
) -> Result<Option<StepCheck>, RunError> {
    let spec = plan.loaded.scenario.step_check;
    let refine = spec.refine.0;
    let tolerance = spec.tolerance.0;
    let picked = pick(plan, tally, spec.cases.0);
    if picked.is_empty() {
        return Ok(Some(StepCheck::skipped("no case to check")));
    }
    let options = slower(options, refine);
    let fine_plan = plan.refined(refine);
    let Some(fine) = simulate(&fine_plan, &picked, &options)? else {
        return Ok(None);
    };
    let digests = tally.cases();
    let cases: Vec<Compared> = picked
        .iter()
        .zip(&fine)
        .map(|(&(i, why), f)| {
            let c = &digests[position(digests, i)];
            compare(plan, why, (&c.metrics, c.passed), f)
        })
        .collect();
    let converged = cases.iter().all(|c| c.agrees(tolerance));
    let finer = if converged {
        None
    } else {
        let off: Vec<(usize, Picked)> = cases
            .iter()
            .filter(|c| !c.agrees(tolerance))
            .map(|c| (c.case, c.picked))
            .collect();
        let finer_plan = fine_plan.refined(refine);
        let options = slower(&options, refine);
        let Some(finest) = simulate(&finer_plan, &off, &options)? else {
            return Ok(None);
        };
        let cases: Vec<Compared> = off
            .iter()
            .zip(&finest)
            .map(|(&(i, why), f)| {
                let c = &fine[picked.iter().position(|p| p.0 == i).expect("checked")];
                compare(plan, why, (&c.metrics, c.passed()), f)
            })
            .collect();
        let converged = cases.iter().all(|c| c.agrees(tolerance));
        Some(Finer {
            dt: finer_plan.loaded.scenario.dt(),
            cases,
            converged,
        })
    };
    Ok(Some(StepCheck::Ran(Box::new(Checked {
        dt: plan.loaded.scenario.dt(),
        fine_dt: fine_plan.loaded.scenario.dt(),
        sensor_rate: 1.0 / plan.loaded.scenario.sensor_period(),
        control_rate: 1.0 / (plan.rates.dt * plan.rates.period_steps as f64),
        refine,
        tolerance,
        converged,
        cases,
        finer,
    }))))
}

/// `options` for cases `refine` times dearer: a wall-clock limit that many times longer.
fn slower(options: &RunOptions, refine: usize) -> RunOptions {
    RunOptions {
        case_timeout: options.case_timeout.map(|t| t * refine as u32),
        ..options.clone()
    }
}

/// The `picked` cases of `plan`, in that order; `None` when interrupted.
fn simulate(
    plan: &Plan,
    picked: &[(usize, Picked)],
    options: &RunOptions,
) -> Result<Option<Vec<CaseResult>>, RunError> {
    let indices: Vec<usize> = picked.iter().map(|p| p.0).collect();
    let mut results = Vec::with_capacity(indices.len());
    stream_cases(plan, &indices, options, &[], &mut |r| {
        results.push(r);
        Ok(())
    })?;
    Ok((results.len() == indices.len()).then_some(results))
}
