//! `testbench search`: the least margin over a scenario's uncertain parameters within a
//! budget of simulations, and the failing environment as a scenario that reproduces it.

use super::run::{execute, RunArgs};
use super::{Failure, Planner};
use crate::control::ControllerKind;
use crate::io::write_atomic;
use crate::run::output::CasesCsv;
use crate::run::{short, Plan, RunOptions};
use crate::search::{counterexample, figure, search, SearchReport, Searched, Settings, Space};
use clap::Args;
use std::path::{Path, PathBuf};

/// Arguments of `testbench search`.
#[derive(Args)]
pub struct SearchArgs {
    /// The scenario file (RON).
    scenario: PathBuf,
    /// Simulations at most.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u64).range(1..))]
    budget: u64,
    /// The search's seed (default: the scenario's); the cases' sensor noise is the
    /// scenario's first case's whatever the seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Go on after the first failing environment, to the least margin within the budget.
    #[arg(long)]
    go_on: bool,
    /// Keep to environments inside the design's W2 uncertainty set, where the paper's
    /// theory guarantees robust performance: a failure there contradicts the guarantee.
    #[arg(long)]
    inside_set: bool,
    /// Do not let the linear theory's least damping choose the first points.
    #[arg(long)]
    no_guide: bool,
    /// Simulate every candidate at the scenario's step first, also those whose contact
    /// body and contact it resolves neither (by default these are simulated at the step
    /// check's finer step from the start); a failure is settled at the finer step alike.
    #[arg(long)]
    scenario_step: bool,
    /// Standard deviations either side of the mean a normal parameter is searched over
    /// (a truncated normal is searched within its bounds).
    #[arg(long, default_value_t = 3.0)]
    sigmas: f64,
    /// Worker threads (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    threads: Option<u64>,
    /// Output folder; results go to DIR/<scenario name>/search/.
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    /// No summary.
    #[arg(long)]
    quiet: bool,
}

/// Runs the command.
pub fn search_command(args: &SearchArgs, planner: Planner) -> Result<u8, Failure> {
    let stop = super::interrupt::flag();
    if !(args.sigmas.is_finite() && args.sigmas > 0.0) {
        return Err(Failure::input(format!(
            "--sigmas {}: expected a positive number",
            args.sigmas
        )));
    }
    let mut plan = planner.plan(&args.scenario, None)?;
    let dir = args.out.join(&plan.loaded.scenario.name).join("search");
    let space = Space::of(&plan, args.sigmas).map_err(|e| at_scenario(&plan, e))?;
    let settings = Settings {
        budget: args.budget as usize,
        seed: args.seed.unwrap_or(plan.loaded.scenario.monte_carlo.seed),
        go_on: args.go_on,
        inside_set: args.inside_set,
        guide: !args.no_guide,
        finer_where_unresolved: !args.scenario_step,
        options: RunOptions {
            threads: args.threads.map(|t| t as usize),
            stop: Some(stop.clone()),
            ..RunOptions::default()
        },
    };
    if !args.quiet {
        eprintln!(
            "{}: searching {} for the least margin, at most {} simulations, results in {} (Ctrl-C stops and keeps the candidates finished)",
            plan.loaded.scenario.name,
            space
                .axes()
                .iter()
                .map(|a| a.parameter.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            settings.budget,
            dir.display()
        );
    }
    // the entries a search owns in its folder: replaced, or removed when not written again
    let reproduction = format!("{}_counterexample", plan.loaded.scenario.name);
    let owned = [
        "candidates.csv",
        "search.json",
        "plots",
        "counterexample.ron",
        reproduction.as_str(),
        "controller_logs",
    ];
    let (searched, reproduced) = super::into_folder(&dir, &owned, |staging| {
        if let ControllerKind::External(spec) = &mut plan.controller {
            spec.log_dir = Some(staging.join("controller_logs"));
        }
        let mut csv = CasesCsv::create(&staging.join("candidates.csv"), &plan)?;
        let searched = search(&plan, &space, &settings, &mut |c| csv.add(c.settled()))
            .map_err(|e| at_scenario(&plan, e))??;
        csv.commit()?;
        let report = SearchReport::new(&plan, &space, &settings, &searched);
        write_atomic(
            &staging.join("search.json"),
            &serde_json::to_vec_pretty(&report)?,
        )?;
        crate::plot::write_figures(&[figure(&plan, &searched)], &staging.join("plots"))?;
        let folders = Folders { staging, dir: &dir };
        let reproduced = match searched.counterexample {
            Some(i) => Some(reproduce(
                args, planner, &plan, &searched, i, folders, &stop,
            )?),
            None => None,
        };
        Ok((searched, reproduced))
    })?;
    if !args.quiet {
        print!(
            "{}",
            summary(&plan, &space, &settings, &searched, reproduced.as_deref())
        );
        println!("results in {}", dir.display());
    }
    // a Ctrl-C during the counterexample's own run interrupts the search too
    Ok(
        if searched.interrupted || stop.load(std::sync::atomic::Ordering::SeqCst) {
            130
        } else if searched.counterexample.is_some() {
            1
        } else {
            0
        },
    )
}

/// The search's folder, and the staging folder its files are written to until complete.
#[derive(Clone, Copy)]
struct Folders<'a> {
    staging: &'a Path,
    dir: &'a Path,
}

/// A search error is the scenario's: exit 2 naming its file.
fn at_scenario(plan: &Plan, e: crate::search::SearchError) -> Failure {
    match e {
        crate::search::SearchError::Run(e) => Failure::input(e),
        e => Failure::input(format!("{}: {e}", plan.loaded.path.display())),
    }
}

/// Writes candidate `i` as `counterexample.ron` and runs it with `testbench run`'s
/// pipeline (recording, step check) into the search's folder; says whether its metrics
/// are the candidate's.
fn reproduce(
    args: &SearchArgs,
    planner: Planner,
    plan: &Plan,
    searched: &Searched,
    i: usize,
    folders: Folders,
    stop: &std::sync::Arc<std::sync::atomic::AtomicBool>,
) -> Result<String, Failure> {
    let file = "counterexample.ron";
    let (path, shown) = (folders.staging.join(file), folders.dir.join(file));
    let candidate = &searched.candidates[i];
    let found = &candidate.result;
    let finer = candidate.finer_from_start.then_some(searched.refine);
    let text = counterexample(plan, &found.params, finer, &shown).map_err(Failure::input)?;
    write_atomic(&path, text.as_bytes())?;
    let run_args = RunArgs::reproduce(path.clone(), folders.staging.into(), args.threads);
    let mut again = planner.plan(&path, None)?;
    // its results name the file where it will be (its paths resolve from its `folder`)
    again.loaded.path = shown.clone();
    let ran = execute(&run_args, again, stop)?;
    let Some(r) = ran.tally.worst().first() else {
        return Ok(format!("{} was not run (interrupted)", shown.display()));
    };
    let same = plan.metrics().into_iter().all(|m| {
        let (a, b) = (r.metrics.get(m), found.metrics.get(m));
        a == b || (a.is_nan() && b.is_nan())
    });
    let verdict = match (same, r.passed()) {
        (true, false) => "reproduces the failure with the same metrics".to_string(),
        (false, false) => format!(
            "fails again, but with other metrics (force_rms {} against {}): the controller is not a function of its inputs alone",
            short(r.metrics.force_rms),
            short(found.metrics.force_rms)
        ),
        (_, true) => "PASSES when run again: the controller's behaviour differs from one run to the next".into(),
    };
    let check = if ran.check.failed() {
        "; its step check says the verdict depends on the physics step"
    } else {
        ""
    };
    Ok(format!(
        "testbench run {} {verdict}{check}\n  (its results and recording in {})",
        shown.display(),
        folders
            .dir
            .join(format!("{}_counterexample", plan.loaded.scenario.name))
            .display()
    ))
}

/// What the search found, for a reader.
fn summary(
    plan: &Plan,
    space: &Space,
    settings: &Settings,
    s: &Searched,
    reproduced: Option<&str>,
) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{}: {} simulations of a budget of {}{}{}{}",
        plan.loaded.scenario.name,
        s.candidates.len(),
        settings.budget,
        match s.repeated {
            0 => String::new(),
            n => format!(" ({n} points met again took their first simulation's margin)"),
        },
        if settings.inside_set {
            ", inside the design's W2 set"
        } else {
            ""
        },
        if s.guided {
            ", guided by the linear theory"
        } else {
            ""
        }
    );
    for a in space.axes() {
        let _ = writeln!(out, "  {:<17} {:?}", a.parameter, a.scale);
    }
    let (_, fine_dt) = finer_step(plan, s);
    if let Some(i) = s.least() {
        let c = &s.candidates[i];
        let at = match c.artefact() || c.finer_from_start {
            true => format!(" (at the finer step {fine_dt:e} s)"),
            false => String::new(),
        };
        let _ = writeln!(
            out,
            "least margin {} at candidate {i}{at}:",
            short(c.settled().margin)
        );
        for a in space.axes() {
            let _ = writeln!(
                out,
                "  {:<17} {}",
                a.parameter,
                short(a.value_in(&c.result.params))
            );
        }
    }
    step_check_lines(&mut out, plan, s);
    verdict_lines(&mut out, settings, s);
    if let Some(r) = reproduced {
        let _ = writeln!(out, "{r}");
    }
    out
}

/// How the search's failures at the scenario's step were settled at the finer one.
fn step_check_lines(out: &mut String, plan: &Plan, s: &Searched) {
    use std::fmt::Write;
    let (refine, fine_dt) = finer_step(plan, s);
    let finer = s.finer_from_start();
    if !finer.is_empty() {
        let _ = writeln!(
            out,
            "{} candidate(s) whose contact body and contact the scenario's step resolves neither were simulated at {fine_dt:e} s ({refine} times finer) from the start (--scenario-step: at the scenario's step first)",
            finer.len()
        );
        let still = s.finer_unresolved(plan);
        if !still.is_empty() {
            let _ = writeln!(
                out,
                "warning: {fine_dt:e} s does not resolve the contact body's own ringing (omega_n dt within 1%) for {} of them: their verdicts may still depend on the step, and the counterexample's own step check can move its metrics (a larger step_check.refine resolves more): {still:?}",
                still.len()
            );
        }
    }
    if s.step_checked && s.fine_simulations > 0 {
        let _ = writeln!(
            out,
            "every failure at the scenario's step was simulated again at {fine_dt:e} s ({refine} times finer): {} simulation(s) there",
            s.fine_simulations
        );
    }
    let artefacts = s.artefacts();
    if !artefacts.is_empty() {
        let _ = writeln!(
            out,
            "{} of them passed there: numerical artefacts of the step, ranked by their finer step's margin, never the least margin or the counterexample (they cost about {} simulations' time): {artefacts:?}",
            artefacts.len(),
            s.artefact_cost(),
        );
    }
    let unsettled = s.unsettled();
    if !unsettled.is_empty() {
        let _ = writeln!(
            out,
            "{} failure(s) at the scenario's step were interrupted before their finer step: neither confirmed nor refuted: {unsettled:?}",
            unsettled.len()
        );
    }
}

/// The search's verdict: the failing environment, or none found, or interrupted.
fn verdict_lines(out: &mut String, settings: &Settings, s: &Searched) {
    use std::fmt::Write;
    let refine = s.refine;
    match s.counterexample {
        Some(i) => {
            let c = &s.candidates[i];
            let _ = writeln!(
                out,
                "FAILING ENVIRONMENT at candidate {i} (simulation {}): {}{}",
                i + 1,
                c.result.reasons(),
                match (s.step_checked, c.finer_from_start) {
                    (true, true) => format!(
                        "; at a {refine} times finer step, where it was simulated from the start"
                    ),
                    (true, false) => format!("; it fails at a {refine} times finer step too"),
                    (false, _) => "; not step-checked (step_check.enabled is false)".into(),
                }
            );
            if settings.inside_set {
                let _ = writeln!(
                    out,
                    "it lies inside the W2 set: it contradicts the theory's robust-performance guarantee"
                );
            }
        }
        None if s.interrupted => {
            let _ = writeln!(
                out,
                "interrupted before a failing environment was {}",
                if s.unsettled().is_empty() {
                    "found"
                } else {
                    "confirmed"
                }
            );
        }
        None => {
            let _ = writeln!(
                out,
                "no failing environment found in {} simulations{}: evidence, not proof, that none exists",
                s.candidates.len(),
                if settings.inside_set {
                    " inside the W2 set, as the theory guarantees"
                } else {
                    ""
                }
            );
        }
    }
}

/// How many times finer the search's finer step is, and that step, s.
fn finer_step(plan: &Plan, s: &Searched) -> (usize, f64) {
    (s.refine, plan.loaded.scenario.dt() / s.refine as f64)
}
