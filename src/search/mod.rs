//! The search for the environment that breaks a controller: the least margin
//! ([`crate::run::margin`]) over the scenario's uncertain parameters, within a budget of
//! simulations. First the corners of the box and its centre, then, where the plan has a
//! linear loop, the points its theory finds least damped, then a Sobol design of about
//! ten points an axis, then the batches a Gaussian-process surrogate of the margin
//! proposes (while they keep finding lower margins), then CMA-ES from the best points so
//! far, restarted with a larger population when it converges. Candidates are simulated
//! in batches through shared worlds on every core, each with the first case's sensor noise, so that a margin depends on the parameters
//! alone and the search on its seed alone. Every candidate that fails at the scenario's
//! step is simulated again at the step check's finer step before the search goes on:
//! a failure that does not persist is a numerical artefact, listed apart and ranked by
//! its finer step's margin, so that neither CMA-ES nor the reported least margin follows
//! it; a candidate whose contact body and contact the scenario's step resolves neither is
//! simulated at the finer step from the start. The method and what a result means are in
//! `docs/search.md`.

mod cmaes;
mod counterexample;
mod output;
mod space;
mod surrogate;

pub use counterexample::{counterexample, CounterexampleError};
pub use output::{figure, SearchReport};
pub use space::{Axis, Scale, Space};

use crate::control::ControllerKind;
use crate::run::{run_cases, CaseFailure, CaseParams, CaseResult, CaseTheory, Plan};
use crate::run::{RunError, RunOptions};
use crate::sampling::Sobol;
use cmaes::Cma;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::Serialize;
use surrogate::Surrogate;

/// Why a search cannot run.
#[derive(Debug, thiserror::Error)]
pub enum SearchError {
    /// Every parameter is fixed.
    #[error("nothing to search: every parameter of the scenario is fixed")]
    NothingToSearch,
    /// No limit judges a case: every margin is infinite.
    #[error("nothing to falsify: the scenario's thresholds judge no metric, so every case passes")]
    NoLimits,
    /// `--inside-set` without a `W2` set.
    #[error("--inside-set keeps to the design's W2 set: the scenario's compensator must be synthesised from weights (Synthesize) for the paper's loop")]
    NoSet,
    /// The cases could not be run.
    #[error(transparent)]
    Run(#[from] RunError),
}

/// How a search runs.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Simulations at most.
    pub budget: usize,
    /// The seed of its design and of CMA-ES's draws.
    pub seed: u64,
    /// Go on after the first failure, to the least margin within the budget.
    pub go_on: bool,
    /// Keep to environments inside the design's `W2` set.
    pub inside_set: bool,
    /// Let the linear theory's least damping choose the first points, where the plan has
    /// a linear loop.
    pub guide: bool,
    /// Simulate a candidate whose contact body and contact the scenario's step resolves
    /// neither ([`Plan::step_resolves`]) at the step check's finer step from the start,
    /// where the scenario's step check is on.
    pub finer_where_unresolved: bool,
    /// Threads and interrupt.
    pub options: RunOptions,
}

/// How a candidate was chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// A corner of the box, or its centre.
    Corner,
    /// Among the points the linear theory finds least damped.
    Theory,
    /// A point of the Sobol design.
    Design,
    /// A point the Gaussian-process surrogate proposed.
    Surrogate,
    /// A point of CMA-ES.
    Local,
}

impl Phase {
    /// Its name in `search.json`.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Corner => "corner",
            Phase::Theory => "theory",
            Phase::Design => "design",
            Phase::Surrogate => "surrogate",
            Phase::Local => "local",
        }
    }
}

/// A simulated candidate.
#[derive(Clone, Debug)]
pub struct Candidate {
    /// Its point in the unit cube (CMA-ES's points may lie outside: the candidate is
    /// their projection).
    pub x: Vec<f64>,
    /// How it was chosen.
    pub phase: Phase,
    /// Its result at the scenario's step, or at the step check's finer step where it was
    /// simulated there from the start (`index`: the candidate's number).
    pub result: CaseResult,
    /// Whether it was simulated at the step check's finer step from the start: the
    /// scenario's step resolves neither its contact body nor its contact.
    pub finer_from_start: bool,
    /// Its result at the step check's finer step, for a candidate that failed at the
    /// scenario's step (`None`: it passed, the check is off, it was simulated at the
    /// finer step from the start, or an interrupt came first).
    pub fine: Option<CaseResult>,
}

impl Candidate {
    /// Whether its physics could not run at all (a parameter outside what a body can
    /// be): not a controller's failure, not a point of the search.
    pub fn invalid(&self) -> bool {
        self.result
            .failures
            .iter()
            .any(|f| matches!(f, CaseFailure::Invalid(_)))
    }

    /// The result its verdict stands on: the finer step's where that refuted its failure
    /// (an artefact), else the scenario step's (a confirmed failure keeps the metrics its
    /// counterexample reproduces under `run`).
    pub fn settled(&self) -> &CaseResult {
        match &self.fine {
            Some(fine) if fine.passed() => fine,
            _ => &self.result,
        }
    }

    /// Whether it failed at the scenario's step and passed at the finer one: a numerical
    /// artefact of the step, not a failure of the controller.
    pub fn artefact(&self) -> bool {
        !self.result.passed() && self.fine.as_ref().is_some_and(CaseResult::passed)
    }

    /// Whether it fails at every step it was simulated at (with `step_checked`, at the
    /// finer one too): a failure of the controller.
    pub fn fails(&self, step_checked: bool) -> bool {
        !self.invalid()
            && !self.result.passed()
            && match &self.fine {
                Some(fine) => !fine.passed(),
                None => self.finer_from_start || !step_checked,
            }
    }

    /// Whether it failed at the scenario's step with its finer step still to run.
    fn unsettled(&self, step_checked: bool) -> bool {
        step_checked
            && !self.finer_from_start
            && !self.invalid()
            && !self.result.passed()
            && self.fine.is_none()
    }

    /// The margin it ranks by, its settled result's: an invalid candidate last.
    fn rank(&self) -> f64 {
        if self.invalid() {
            f64::INFINITY
        } else {
            self.settled().margin
        }
    }
}

/// A finished search.
#[derive(Clone, Debug)]
pub struct Searched {
    /// Every simulated candidate, in order.
    pub candidates: Vec<Candidate>,
    /// The failing candidate of least margin that the finer step confirmed (without a
    /// step check, of least margin at the scenario's step); with `--go-on`, over the
    /// whole search, otherwise in the batch that found the first.
    pub counterexample: Option<usize>,
    /// Whether every failure was simulated again at a finer step.
    pub step_checked: bool,
    /// The step check's refinement: how many times finer its step is.
    pub refine: usize,
    /// Simulations at the finer step that settled a failure at the scenario's (each costs
    /// about `refine` at the scenario's).
    pub fine_simulations: usize,
    /// Whether the theory chose the first points.
    pub guided: bool,
    /// Points drawn but not simulated because they lie outside the `W2` set.
    pub outside_set: usize,
    /// Points not simulated because a candidate had their parameters already (CMA-ES
    /// clamps its samples to the box, so a search at a face meets its points again):
    /// they take that candidate's margin.
    pub repeated: usize,
    /// Whether Ctrl-C stopped it.
    pub interrupted: bool,
}

impl Searched {
    /// The candidate of least settled margin (the first of equals); `None` before any.
    /// A failure still unsettled (an interrupt came before its finer step) is not one.
    pub fn least(&self) -> Option<usize> {
        self.ranked(0..self.candidates.len()).first().copied()
    }

    /// Failing candidates that pass at the finer step, in order.
    pub fn artefacts(&self) -> Vec<usize> {
        (0..self.candidates.len())
            .filter(|&i| self.candidates[i].artefact())
            .collect()
    }

    /// What the artefacts cost, in simulations at the scenario's step: each one's own,
    /// and `refine` for its finer step.
    pub fn artefact_cost(&self) -> usize {
        self.artefacts().len() * (1 + self.refine)
    }

    /// Candidates simulated at the finer step from the start, in order.
    pub fn finer_from_start(&self) -> Vec<usize> {
        (0..self.candidates.len())
            .filter(|&i| self.candidates[i].finer_from_start)
            .collect()
    }

    /// Of those, the ones whose contact body's own ringing the finer step of `plan` does
    /// not resolve either ([`Plan::body_resolved`]): their verdicts may still depend on
    /// the step.
    pub fn finer_unresolved(&self, plan: &Plan) -> Vec<usize> {
        let fine_dt = plan.loaded.scenario.dt() / self.refine as f64;
        (self.finer_from_start().into_iter())
            .filter(|&i| !plan.body_resolved(&self.candidates[i].result.params, fine_dt))
            .collect()
    }

    /// Failures at the scenario's step whose finer step an interrupt stopped: neither
    /// confirmed nor refuted.
    pub fn unsettled(&self) -> Vec<usize> {
        (0..self.candidates.len())
            .filter(|&i| self.candidates[i].unsettled(self.step_checked))
            .collect()
    }

    /// Candidates `among` that could run and are settled, least margin first, the first
    /// of equals first.
    fn ranked(&self, among: std::ops::Range<usize>) -> Vec<usize> {
        let c = &self.candidates;
        let mut order: Vec<usize> = among
            .filter(|&i| !c[i].invalid() && !c[i].unsettled(self.step_checked))
            .collect();
        order.sort_by(|&a, &b| c[a].rank().total_cmp(&c[b].rank()).then(a.cmp(&b)));
        order
    }
}

/// Candidates simulated together at most.
const BATCH: usize = 8;
/// Points the theory ranks when it guides the search.
const THEORY_POINTS: u64 = 1024;
/// CMA-ES's first step, in the unit cube.
const SIGMA0: f64 = 0.2;
/// CMA-ES converged: its widest spread in the unit cube.
const CONVERGED: f64 = 1e-3;
/// The design's points an axis (Jones, Schonlau and Welch's rule for a surrogate's first
/// design), capped at 30% of the budget.
const DESIGN_PER_AXIS: usize = 10;
/// The surrogate's batches in a row that find no lower margin before CMA-ES takes over.
const SURROGATE_STALL: usize = 3;
/// Random points of the surrogate's pool around each of its best points.
const POOL_LOCAL: usize = 64;
/// Sobol points of the surrogate's pool each round.
const POOL_GLOBAL: u64 = 1024;

/// Searches `space` of `plan` as `settings` say; `each` sees every candidate once its
/// batch is simulated and its failure settled (for `candidates.csv`).
pub fn search(
    plan: &Plan,
    space: &Space,
    settings: &Settings,
    each: &mut dyn FnMut(&Candidate) -> Result<(), crate::io::WriteError>,
) -> Result<Result<Searched, crate::io::WriteError>, SearchError> {
    if crate::run::Metric::JUDGED
        .iter()
        .all(|&m| plan.limits.limit(m, 0.0).is_none())
    {
        return Err(SearchError::NoLimits);
    }
    if settings.inside_set && plan.weights().is_none() {
        return Err(SearchError::NoSet);
    }
    let mut s = Search {
        plan,
        space,
        settings,
        points: Vec::new(),
        done: Searched {
            candidates: Vec::new(),
            counterexample: None,
            step_checked: plan.loaded.scenario.step_check.enabled,
            refine: plan.loaded.scenario.step_check.refine.0,
            fine_simulations: 0,
            guided: false,
            outside_set: 0,
            repeated: 0,
            interrupted: false,
        },
        each,
        written: None,
    };
    s.run()?;
    if let Some(e) = s.written.take() {
        return Ok(Err(e));
    }
    if settings.go_on {
        s.done.counterexample = s.least_failure(0);
    }
    Ok(Ok(s.done))
}

struct Search<'a, 'e> {
    plan: &'a Plan,
    space: &'a Space,
    settings: &'a Settings,
    points: Vec<CaseParams>,
    done: Searched,
    each: &'e mut dyn FnMut(&Candidate) -> Result<(), crate::io::WriteError>,
    written: Option<crate::io::WriteError>,
}

impl Search<'_, '_> {
    fn left(&self) -> usize {
        self.settings
            .budget
            .saturating_sub(self.done.candidates.len())
    }

    fn over(&self) -> bool {
        self.left() == 0
            || self.done.interrupted
            || self.written.is_some()
            || (self.done.counterexample.is_some() && !self.settings.go_on)
    }

    fn run(&mut self) -> Result<(), RunError> {
        let d = self.space.dims();
        let mut first: Vec<Vec<f64>> = Vec::new();
        if (1usize << d.min(20)) <= self.settings.budget / 4 {
            first.extend(self.space.corners());
        }
        first.push(vec![0.5; d]);
        self.batches(first, Phase::Corner)?;
        if self.settings.guide && !self.over() {
            let guided = self.least_damped();
            self.done.guided = !guided.is_empty();
            self.batches(guided, Phase::Theory)?;
        }
        let sobol = Sobol::new(d, Some(self.settings.seed));
        let mut next = 0u64;
        let design_until = (self.settings.budget * 3 / 10)
            .min(DESIGN_PER_AXIS * d)
            .max(BATCH);
        self.design(&sobol, &mut next, design_until)?;
        self.surrogate()?;
        self.local()?;
        // CMA-ES found no more new points near the best ones: the rest of the budget goes
        // on the design
        self.design(&sobol, &mut next, usize::MAX)
    }

    /// The design's points from `next` on, a batch at a time, until `until` candidates
    /// or the end of the search.
    fn design(&mut self, sobol: &Sobol, next: &mut u64, until: usize) -> Result<(), RunError> {
        // with --inside-set, points outside the set are drawn and passed over: a box the
        // set hardly meets ends the design after this many
        while !self.over() && self.done.candidates.len() < until && *next < 1 << 20 {
            let batch: Vec<Vec<f64>> = (0..BATCH as u64).map(|k| sobol.point(*next + k)).collect();
            *next += BATCH as u64;
            let repeated = self.done.repeated;
            self.evaluate(batch, Phase::Design)?;
            // a box of a few values (grids, choices) is covered: the design has no more
            if self.done.repeated == repeated + BATCH {
                break;
            }
        }
        Ok(())
    }

    /// Simulates `points` a batch at a time, as the budget allows.
    fn batches(&mut self, points: Vec<Vec<f64>>, phase: Phase) -> Result<(), RunError> {
        for batch in points.chunks(BATCH) {
            if self.over() {
                break;
            }
            self.evaluate(batch.to_vec(), phase)?;
        }
        Ok(())
    }

    /// The batches the surrogate fitted to every settled candidate proposes, until
    /// [`SURROGATE_STALL`] in a row find no lower margin, a batch finds nothing new, or
    /// the search ends.
    fn surrogate(&mut self) -> Result<(), RunError> {
        let d = self.space.dims();
        let sobol = Sobol::new(d, Some(crate::sampling::mix64(self.settings.seed) ^ 2));
        let mut rng = ChaCha8Rng::seed_from_u64(crate::sampling::mix64(self.settings.seed ^ 3));
        let (mut stalled, mut round) = (0, 0u64);
        while !self.over() && stalled < SURROGATE_STALL {
            let (x, y) = self.observed();
            let Some(gp) = Surrogate::fit(&x, &y) else {
                return Ok(());
            };
            let mut pool: Vec<Vec<f64>> = (0..POOL_GLOBAL)
                .map(|k| sobol.point(round * POOL_GLOBAL + k))
                .collect();
            // `observed` ranks the least margin first
            for best in x.iter().take(4) {
                pool.extend((0..POOL_LOCAL).map(|_| near(best, gp.lengths(), &mut rng)));
            }
            if self.settings.inside_set {
                pool.retain(|p| self.inside(p));
            }
            let least = y.iter().copied().fold(f64::INFINITY, f64::min);
            let batch = gp.propose(&y, least.min(0.0), &pool, BATCH);
            let repeated = self.done.repeated;
            let values = self.evaluate(batch.clone(), Phase::Surrogate)?;
            if values.is_empty() || self.done.repeated == repeated + batch.len() {
                return Ok(());
            }
            if values.iter().any(|v| v.clamp(-1.0, 1.0) < least) {
                stalled = 0;
            } else {
                stalled += 1;
            }
            round += 1;
        }
        Ok(())
    }

    /// The settled candidates that could run, least margin first, as the surrogate's
    /// data: their points in the cube and their margins, clamped to [-1, 1] (a failure by more than its limit,
    /// or a case that ended early, is as bad as the surrogate needs to know).
    fn observed(&self) -> (Vec<Vec<f64>>, Vec<f64>) {
        let c = &self.done.candidates;
        self.done
            .ranked(0..c.len())
            .into_iter()
            .map(|i| {
                let x = c[i].x.iter().map(|v| v.clamp(0.0, 1.0)).collect();
                (x, c[i].rank().clamp(-1.0, 1.0))
            })
            .unzip()
    }

    /// CMA-ES from the best candidates, each run until it converges or stalls, the
    /// population doubled at each restart.
    fn local(&mut self) -> Result<(), RunError> {
        let mut restart = 0u64;
        let mut lambda = BATCH;
        while !self.over() && restart < 20 {
            let Some(start) = self.start(restart as usize) else {
                return Ok(());
            };
            let seed = crate::sampling::mix64(self.settings.seed ^ (restart << 32));
            let mut cma = Cma::new(&start, SIGMA0, lambda, seed);
            let mut best = f64::INFINITY;
            let mut stalled = 0;
            let simulated = self.done.candidates.len();
            while !self.over() && cma.spread() > CONVERGED && stalled < 10 {
                let points = cma.ask();
                let repeated = self.done.repeated;
                let values = self.evaluate(points.clone(), Phase::Local)?;
                // a generation of points met before: it has collapsed onto them
                if values.len() < points.len() || self.done.repeated == repeated + points.len() {
                    break;
                }
                let gen_best = values.iter().copied().fold(f64::INFINITY, f64::min);
                if gen_best < best {
                    best = gen_best;
                    stalled = 0;
                } else {
                    stalled += 1;
                }
                cma.tell(&points, &values);
            }
            // a run that found nothing new: the box has no more near its best points
            if self.done.candidates.len() == simulated {
                return Ok(());
            }
            restart += 1;
            lambda *= 2;
        }
        Ok(())
    }

    /// Where CMA-ES run `k` starts: the `k`-th best candidate so far.
    fn start(&self, k: usize) -> Option<Vec<f64>> {
        let order = self.done.ranked(0..self.done.candidates.len());
        let i = *order.get(k % order.len().max(1))?;
        Some(
            self.done.candidates[i]
                .x
                .iter()
                .map(|v| v.clamp(0.0, 1.0))
                .collect(),
        )
    }

    /// A batch of the Sobol points the linear theory finds least damped (the sampled
    /// loop's least damping ratio, negative when unstable); none without a linear loop.
    fn least_damped(&self) -> Vec<Vec<f64>> {
        let d = self.space.dims();
        let sobol = Sobol::new(d, Some(crate::sampling::mix64(self.settings.seed) ^ 1));
        let mut scored: Vec<(f64, Vec<f64>)> = (0..THEORY_POINTS)
            .filter_map(|k| {
                let x = sobol.point(k);
                let t = CaseTheory::of(self.plan, &self.space.params(&x), None)?;
                if self.settings.inside_set && t.inside_set != Some(true) {
                    return None;
                }
                Some((t.sampled.least_damping, x))
            })
            .collect();
        scored.sort_by(|a, b| a.0.total_cmp(&b.0));
        scored.into_iter().take(BATCH).map(|(_, x)| x).collect()
    }

    /// Whether the environment at `x` lies in the design's `W2` set.
    fn inside(&self, x: &[f64]) -> bool {
        CaseTheory::of(self.plan, &self.space.params(x), None)
            .and_then(|t| t.inside_set)
            .unwrap_or(false)
    }

    /// Simulates the points of `xs` the budget allows (those outside the `W2` set, with
    /// `--inside-set`, are not simulated and rank last; those whose parameters a
    /// candidate had take its rank: the same parameters and the candidates' shared
    /// sensor noise give the same result), settles every failure, and gives each
    /// point's rank in order; fewer when the budget or an interrupt cut the batch short.
    fn evaluate(&mut self, xs: Vec<Vec<f64>>, phase: Phase) -> Result<Vec<f64>, RunError> {
        let mut values = vec![f64::INFINITY; xs.len()];
        let params: Vec<CaseParams> = xs.iter().map(|x| self.space.params(x)).collect();
        let (mut run, mut twins): (Vec<usize>, Vec<(usize, usize)>) = (Vec::new(), Vec::new());
        let mut cut = false;
        for (k, x) in xs.iter().enumerate() {
            if self.settings.inside_set && !self.inside(x) {
                self.done.outside_set += 1;
                values[k] = f64::MAX;
                continue;
            }
            if let Some(j) = self.points.iter().position(|p| *p == params[k]) {
                self.done.repeated += 1;
                values[k] = self.done.candidates[j].rank();
            } else if let Some(&m) = run.iter().find(|&&m| params[m] == params[k]) {
                self.done.repeated += 1;
                twins.push((k, m));
            } else if run.len() < self.left() {
                run.push(k);
            } else {
                cut = true;
            }
        }
        if !run.is_empty() && self.simulate(&xs, &params, &run, phase, &mut values)? {
            self.done.interrupted = true;
            return Ok(Vec::new());
        }
        for (k, m) in twins {
            values[k] = values[m];
        }
        Ok(if !cut || self.settings.inside_set {
            values
        } else {
            Vec::new()
        })
    }

    /// Simulates points `run` of `xs` (their parameters among `params`) as candidates,
    /// settles each failure at the finer step, puts their ranks into `values`, and takes
    /// the batch's least confirmed failure as the counterexample when none is yet;
    /// whether an interrupt stopped it.
    fn simulate(
        &mut self,
        xs: &[Vec<f64>],
        params: &[CaseParams],
        run: &[usize],
        phase: Phase,
        values: &mut [f64],
    ) -> Result<bool, RunError> {
        // those the scenario's step resolves first, then those simulated at the finer
        // step from the start, each kind in one call
        let finer_start = self.done.step_checked && self.settings.finer_where_unresolved;
        let resolves = self.plan.step_resolves(self.plan.loaded.scenario.dt());
        let mut run: Vec<(usize, bool)> = (run.iter())
            .map(|&k| (k, finer_start && !resolves(&params[k])))
            .collect();
        run.sort_by_key(|&(_, finer)| finer);
        let first = self.points.len();
        self.points.extend(run.iter().map(|&(k, _)| params[k]));
        let plan = self.plan.clone().with_points(self.points.clone());
        let (coarse, finer): (Vec<usize>, Vec<usize>) =
            (first..self.points.len()).partition(|&i| !run[i - first].1);
        let mut results = Vec::new();
        let mut stopped = false;
        let mut fine = plan.refined(self.done.refine);
        // the candidates simulated only there keep their programs' logs
        if let (ControllerKind::External(f), ControllerKind::External(c)) =
            (&mut fine.controller, &plan.controller)
        {
            f.log_dir.clone_from(&c.log_dir);
        }
        for (indices, plan) in [(coarse, plan), (finer, fine)] {
            if stopped || indices.is_empty() {
                continue;
            }
            let done = run_cases(&plan, &indices, &self.settings.options, &[])?;
            stopped = done.len() < indices.len();
            results.extend(done);
        }
        self.points.truncate(first + results.len());
        for (&(k, finer_from_start), result) in run.iter().zip(results) {
            self.done.candidates.push(Candidate {
                x: xs[k].clone(),
                phase,
                result,
                finer_from_start,
                fine: None,
            });
        }
        let stopped = stopped || self.settle(first)?;
        for candidate in &self.done.candidates[first..] {
            if let Err(e) = (self.each)(candidate) {
                self.written.get_or_insert(e);
            }
        }
        if stopped {
            return Ok(true);
        }
        for (j, &(k, _)) in run.iter().enumerate() {
            values[k] = self.done.candidates[first + j].rank();
        }
        if self.done.counterexample.is_none() {
            self.done.counterexample = self.least_failure(first);
        }
        Ok(false)
    }

    /// Simulates every candidate from `first` on that failed at the scenario's step again
    /// at the step check's finer step, together; whether an interrupt stopped it (the
    /// candidates it did not reach stay unsettled). Without a step check, a failure is
    /// taken as it is.
    fn settle(&mut self, first: usize) -> Result<bool, RunError> {
        if !self.done.step_checked {
            return Ok(false);
        }
        let failed: Vec<usize> = (first..self.done.candidates.len())
            .filter(|&i| self.done.candidates[i].unsettled(true))
            .collect();
        if failed.is_empty() {
            return Ok(false);
        }
        let fine = self
            .plan
            .clone()
            .with_points(self.points.clone())
            .refined(self.done.refine);
        let results = run_cases(&fine, &failed, &self.settings.options, &[])?;
        self.done.fine_simulations += results.len();
        let stopped = results.len() < failed.len();
        for (&i, r) in failed.iter().zip(results) {
            self.done.candidates[i].fine = Some(r);
        }
        Ok(stopped)
    }

    /// The confirmed failure of least margin among the candidates from `first` on.
    fn least_failure(&self, first: usize) -> Option<usize> {
        let checked = self.done.step_checked;
        self.done
            .ranked(first..self.done.candidates.len())
            .into_iter()
            .find(|&i| self.done.candidates[i].fails(checked))
    }
}

/// A random point of the cube near `x`: a normal step of half the surrogate's length
/// scale on each axis (at most a quarter of the cube), clamped to the cube.
fn near(x: &[f64], lengths: &[f64], rng: &mut ChaCha8Rng) -> Vec<f64> {
    (x.iter().zip(lengths))
        .map(|(v, l)| {
            let z: f64 = StandardNormal.sample(rng);
            (v + 0.5 * l.min(0.5) * z).clamp(0.0, 1.0)
        })
        .collect()
}
