//! The search against uniform random sampling, in the falsification benchmark's terms:
//! over ten seeds, how often each finds a failing environment within the same budget,
//! and the median number of simulations it takes (ARCH-COMP's falsification category).
//!
//! ```text
//! cargo run --release --example falsification -- scenarios/narrow_failure.ron [BUDGET] [SEEDS]
//! ```
//!
//! Random sampling is `testbench run`'s Monte Carlo with seeds 0 to 9, its cases in
//! index order: its count is the simulations to its first failure confirmed at the step
//! check's finer step, those at the finer step included. The search
//! is `testbench search --seed S`, guided by the theory and not: its count is, in the
//! same order, the first failing candidate's number plus one (the batch it came in may
//! have run a few more) and the simulations at the finer step up to it, its own
//! included; a candidate simulated at the finer step from the start counts once.

use std::path::Path;
use testbench::run::{run_cases, Plan, RunOptions};
use testbench::scenario::load;
use testbench::search::{search, Settings, Space};

fn plan(path: &Path, seed: u64) -> Plan {
    let mut loaded = load(path).unwrap_or_else(|e| panic!("{e}"));
    loaded.scenario.monte_carlo.seed = seed;
    Plan::new(loaded).unwrap_or_else(|e| panic!("{e}"))
}

/// Simulations random sampling spends to its first failure, `None` within `budget`. As
/// the search does, a failure at the scenario's step counts once the step check's finer
/// step confirms it (where the scenario's step check is on); each finer simulation counts
/// as one.
fn random(path: &Path, seed: u64, budget: usize) -> Option<usize> {
    let mut p = plan(path, seed);
    p.set_cases(budget);
    let check = &p.loaded.scenario.step_check;
    let fine = check.enabled.then(|| p.refined(check.refine.0));
    let mut spent = 0;
    for start in (0..budget).step_by(16) {
        let indices: Vec<usize> = (start..(start + 16).min(budget)).collect();
        let results = run_cases(&p, &indices, &RunOptions::default(), &[]).expect("cases run");
        for r in results.iter() {
            spent += 1;
            if r.passed() {
                continue;
            }
            let Some(fine) = &fine else {
                return (spent <= budget).then_some(spent);
            };
            spent += 1;
            let again = run_cases(fine, &[r.index], &RunOptions::default(), &[]).expect("runs");
            if again.iter().any(|f| !f.passed()) {
                return (spent <= budget).then_some(spent);
            }
        }
        if spent >= budget {
            break;
        }
    }
    None
}

/// Simulations the search spends to its confirmed failure, `None` within `budget`.
fn searched(path: &Path, seed: u64, budget: usize, guide: bool) -> Option<usize> {
    let p = plan(path, 7);
    let space = Space::of(&p, 3.0).expect("a space");
    let settings = Settings {
        budget,
        seed,
        go_on: false,
        inside_set: false,
        guide,
        finer_where_unresolved: true,
        options: RunOptions::default(),
    };
    let s = search(&p, &space, &settings, &mut |_| Ok(()))
        .expect("the search runs")
        .expect("nothing written");
    // in candidate order, as random sampling's cases: the first confirmed failure, and
    // the finer-step simulations up to it
    let first = s.candidates.iter().position(|c| c.fails(s.step_checked))?;
    let fine = s.candidates[..=first]
        .iter()
        .filter(|c| c.fine.is_some())
        .count();
    Some(first + 1 + fine)
}

/// `found/n, median` with runs that found nothing counted above the budget.
fn row(name: &str, counts: &[Option<usize>], budget: usize) -> String {
    let found = counts.iter().flatten().count();
    let mut v: Vec<usize> = counts.iter().map(|c| c.unwrap_or(usize::MAX)).collect();
    v.sort_unstable();
    let median = match v[(v.len() - 1) / 2] {
        usize::MAX => format!("> {budget}"),
        m => {
            let hi = v[v.len() / 2];
            if hi == usize::MAX || hi == m {
                m.to_string()
            } else {
                format!("{}", (m + hi) as f64 / 2.0)
            }
        }
    };
    let each: Vec<String> = counts
        .iter()
        .map(|c| c.map_or("-".into(), |n| n.to_string()))
        .collect();
    format!(
        "| {name} | {found}/{} | {median} | {} |",
        counts.len(),
        each.join(" ")
    )
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = Path::new(
        args.get(1)
            .map_or("scenarios/narrow_failure.ron", String::as_str),
    );
    let budget: usize = args.get(2).map_or(200, |b| b.parse().expect("a budget"));
    let seeds: u64 = args
        .get(3)
        .map_or(10, |s| s.parse().expect("a number of seeds"));
    let runs = |f: &dyn Fn(u64) -> Option<usize>| (0..seeds).map(f).collect::<Vec<_>>();
    println!(
        "{} (budget {budget}, seeds 0 to {})\n",
        path.display(),
        seeds - 1
    );
    println!("| method | falsified | median simulations | each seed |\n|---|---|---|---|");
    let r = runs(&|s| searched(path, s, budget, true));
    println!("{}", row("search, guided by the theory", &r, budget));
    let r = runs(&|s| searched(path, s, budget, false));
    println!("{}", row("search, unguided", &r, budget));
    let r = runs(&|s| random(path, s, budget));
    println!("{}", row("uniform random sampling", &r, budget));
}
