//! `testbench search`: the least margin over a scenario's uncertain parameters within a
//! budget of simulations, and the failing environment as a scenario that reproduces it.

use super::run::{execute, interrupt_flag, RunArgs};
use super::{Failure, Planner};
use crate::control::ControllerKind;
use crate::io::{create_dir, write_atomic};
use crate::run::output::CasesCsv;
use crate::run::{short, Metric, Plan, RunOptions};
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
    let stop = interrupt_flag();
    if !(args.sigmas.is_finite() && args.sigmas > 0.0) {
        return Err(Failure::input(format!(
            "--sigmas {}: expected a positive number",
            args.sigmas
        )));
    }
    let mut plan = planner.plan(&args.scenario, None)?;
    let dir = args.out.join(&plan.loaded.scenario.name).join("search");
    if let ControllerKind::External(spec) = &mut plan.controller {
        spec.log_dir = Some(dir.join("controller_logs"));
    }
    let space = Space::of(&plan, args.sigmas).map_err(|e| at_scenario(&plan, e))?;
    let settings = Settings {
        budget: args.budget as usize,
        seed: args.seed.unwrap_or(plan.loaded.scenario.monte_carlo.seed),
        go_on: args.go_on,
        inside_set: args.inside_set,
        guide: !args.no_guide,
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
    create_dir(&dir)?;
    let mut csv = CasesCsv::create(&dir.join("candidates.csv"), &plan.controller_params)?;
    let searched = search(&plan, &space, &settings, &mut |c| csv.add(&c.result))
        .map_err(|e| at_scenario(&plan, e))??;
    csv.commit()?;
    let report = SearchReport::new(&plan, &space, &settings, &searched);
    write_atomic(
        &dir.join("search.json"),
        &serde_json::to_vec_pretty(&report)?,
    )?;
    crate::plot::write_figures(&[figure(&plan, &searched)], &dir.join("plots"))?;
    let reproduced = match searched.counterexample {
        Some(i) => Some(reproduce(args, planner, &plan, &searched, i, &dir, &stop)?),
        None => None,
    };
    if !args.quiet {
        print!(
            "{}",
            summary(&plan, &space, &settings, &searched, reproduced.as_deref())
        );
        println!("results in {}", dir.display());
    }
    Ok(if searched.interrupted {
        130
    } else if searched.counterexample.is_some() {
        1
    } else {
        0
    })
}

/// A search error is the scenario's: exit 2 naming its file.
fn at_scenario(plan: &Plan, e: crate::search::SearchError) -> Failure {
    match e {
        crate::search::SearchError::Run(e) => Failure::input(e),
        e => Failure::input(format!("{}: {e}", plan.loaded.path.display())),
    }
}

/// Writes candidate `i` as `counterexample.ron` and runs it with `testbench run`'s
/// pipeline (recording, step check) into `dir`; says whether its metrics are the
/// candidate's.
fn reproduce(
    args: &SearchArgs,
    planner: Planner,
    plan: &Plan,
    searched: &Searched,
    i: usize,
    dir: &Path,
    stop: &std::sync::Arc<std::sync::atomic::AtomicBool>,
) -> Result<String, Failure> {
    let path = dir.join("counterexample.ron");
    let found = &searched.candidates[i].result;
    let text = counterexample(plan, &found.params, &path).map_err(Failure::input)?;
    write_atomic(&path, text.as_bytes())?;
    let run_args = RunArgs::reproduce(path.clone(), dir.to_path_buf(), args.threads);
    let again = planner.plan(&path, None)?;
    let ran = execute(&run_args, again, stop)?;
    let Some(r) = ran.tally.worst().first() else {
        return Ok(format!("{} was not run (interrupted)", path.display()));
    };
    let same = Metric::ALL.iter().all(|&m| {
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
        path.display(),
        dir.join(format!("{}_counterexample", plan.loaded.scenario.name))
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
    if let Some(i) = s.least() {
        let c = &s.candidates[i].result;
        let _ = writeln!(out, "least margin {} at candidate {i}:", short(c.margin));
        for a in space.axes() {
            let _ = writeln!(
                out,
                "  {:<17} {}",
                a.parameter,
                short(a.value_in(&c.params))
            );
        }
    }
    if !s.artefacts.is_empty() {
        let _ = writeln!(
            out,
            "{} candidate(s) failed at the scenario's step but passed at a {} times finer one (numerical artefacts, passed over): {:?}",
            s.artefacts.len(),
            plan.loaded.scenario.step_check.refine.0,
            s.artefacts
        );
    }
    match s.counterexample {
        Some(i) => {
            let c = &s.candidates[i].result;
            let _ = writeln!(
                out,
                "FAILING ENVIRONMENT at candidate {i} (simulation {}): {}{}",
                i + 1,
                c.reasons(),
                if s.step_checked {
                    format!(
                        "; it fails at a {} times finer step too",
                        plan.loaded.scenario.step_check.refine.0
                    )
                } else {
                    "; not step-checked (step_check.enabled is false)".into()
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
            let _ = writeln!(out, "interrupted before a failing environment was found");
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
    if let Some(r) = reproduced {
        let _ = writeln!(out, "{r}");
    }
    out
}
