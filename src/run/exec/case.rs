//! One Monte-Carlo case: its own world and controller built from the plan and the case's
//! parameters, simulated step by step, and the linear prediction from its contact state.
//! No I/O, no global state: the same `(plan, index)` gives the same outcome on any thread.

use super::closed_loop::ClosedLoop;
use super::series::{Sample, Series};
use super::stepping::{divergence, ContactState, Stepping, Tap};
use super::trace::CaseTrace;
use crate::control::{
    CaseReport, CommandHold, ControllerFault, NominalEnvironment, Setup, TaskReference,
};
use crate::robust::sampled::{ContactStart, LinearLoop, ModelError, SensorModel};
use crate::run::judge::{failures, CaseFailure};
use crate::run::plan::{CaseParams, Metrics, Plan};
use crate::scenario::SurfaceShape;
use crate::sim::{
    ContactBodySpec, CylinderFace, Edge, Face, Measurement, Plant, Plants, RigSpec, SimError,
};
use nalgebra::{Unit, UnitQuaternion, Vector3};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// What may stop a case from outside: the run's interrupt flag and a wall-clock limit.
#[derive(Clone, Debug, Default)]
pub struct Watch {
    /// Set by Ctrl-C: stop as soon as possible.
    pub stop: Option<Arc<AtomicBool>>,
    /// Wall-clock limit of the case.
    pub timeout: Option<Duration>,
    /// Panic inside the case, to test that the runner isolates it.
    #[cfg(feature = "fault-injection")]
    pub fault_panic: bool,
}

/// Why a simulation did not produce an outcome.
#[derive(Clone, Debug, PartialEq)]
pub enum Stopped {
    /// The case cannot run (invalid physics for its parameters).
    Invalid(SimError),
    /// The run was interrupted.
    Interrupted,
}

/// The outcome of a case's simulation.
#[derive(Clone, Debug)]
pub struct CaseOutcome {
    /// Metrics over the evaluation window.
    pub metrics: Metrics,
    /// The same metrics of the linear prediction ([`LinearLoop`]) started from the
    /// simulated state at first contact; `None` without contact.
    pub predicted: Option<Metrics>,
    /// The settling requirement's robustness ([`Series::settling_margin`] for the plan's
    /// settling-time limit), which the case's margin reads.
    pub settling: f64,
    /// Set when the simulation was stopped early: [`CaseFailure::Diverged`] or
    /// [`CaseFailure::TimedOut`].
    pub ended: Option<CaseFailure>,
    /// The trace, when asked for.
    pub trace: Option<CaseTrace>,
    /// The linear prediction's force along the trace, when the trace was asked for and the
    /// tool made contact.
    pub predicted_force: Option<PredictedForce>,
}

/// The linear prediction's contact force, row by row of a case's trace.
#[derive(Clone, Debug, PartialEq)]
pub struct PredictedForce {
    /// The trace row the prediction starts at (its first value is that row's force).
    pub first_row: usize,
    /// The predicted force for that row and every later one, N.
    pub force: Vec<f64>,
}

/// One case of a plan: its parameters and the seed of its own randomness.
#[derive(Clone, Copy)]
pub struct Case<'a> {
    /// The plan the case belongs to.
    pub plan: &'a Plan,
    /// Its index in the plan.
    pub index: usize,
    /// Its parameters.
    pub params: CaseParams,
    /// The seed of its sensor noise.
    pub seed: u64,
}

impl<'a> Case<'a> {
    /// Case `index` of `plan`.
    pub fn new(plan: &'a Plan, index: usize) -> Self {
        Self::with_params(plan, index, plan.case_params(index))
    }

    /// A case of `plan` with given parameters and case `index`'s randomness.
    pub fn with_params(plan: &'a Plan, index: usize, params: CaseParams) -> Self {
        Self {
            plan,
            index,
            params,
            seed: plan.case_seed(index),
        }
    }

    /// The outward unit normal of the untilted surface.
    fn outward(&self) -> Vector3<f64> {
        self.plan.outward
    }

    /// The contact body: the scenario's surface, placed `gap - surface_offset` beyond the
    /// tool along the inward normal and tilted by `surface_tilt`.
    pub fn contact_body(&self) -> ContactBodySpec {
        let p = &self.params;
        let surface = &self.plan.loaded.scenario.environment.surface;
        let outward = self.outward();
        let point = self.plan.tool_support.coords - outward * (surface.gap.0 - p.surface_offset);
        let tilt = UnitQuaternion::from_axis_angle(
            &Unit::new_normalize(Vector3::from(surface.tilt_axis.0)),
            p.surface_tilt,
        );
        // a step's line crosses the path `at` along it from the face's centre, below the
        // tool; a cylinder's axis lies across the path, its top through the centre
        let face = match (surface.shape, &self.plan.path) {
            (SurfaceShape::Edge { height, at }, Some(path)) => Face::Step(Edge {
                point: (point + path.direction * at.0).into(),
                across: path.direction.into(),
                height,
            }),
            (SurfaceShape::Cylinder { radius }, Some(path)) => Face::Cylinder(CylinderFace {
                axis: outward.cross(&path.direction).into(),
                radius: radius.0,
            }),
            _ => Face::Flat,
        };
        ContactBodySpec {
            stiffness: p.stiffness,
            damping: p.damping,
            mass: p.mass,
            friction: p.friction,
            surface_point: point.into(),
            normal: (tilt * outward).into(),
            half_extents: surface.half_extents.0,
            face,
        }
    }

    /// The simulated world.
    pub fn plant(&self) -> Result<Plant, SimError> {
        Plant::of(&self.rig(&self.contact_body()))
    }

    /// The case's plant as built: the arm at `q0` in its command interface, `contact`,
    /// the plan's physics, the case's sensor.
    fn rig<'c>(&'c self, contact: &'c ContactBodySpec) -> RigSpec<'c> {
        let s = &self.plan.loaded.scenario;
        RigSpec {
            arm: &self.plan.loaded.arm,
            q0: &s.arm.q0,
            contact,
            physics: &self.plan.physics,
            sensor: self.params.sensor(),
            seed: self.seed,
            interface: s.arm.interface,
        }
    }

    /// Adds the case's plant to `plants`, a world of its plan's cases.
    fn add_to(&self, plants: &mut Plants) -> Result<usize, SimError> {
        plants.add(&self.rig(&self.contact_body()))
    }

    /// What the case lets its controller know: the arm as the controller models it (its
    /// masses off by the case's mass error), the start, the rates, the nominal surface and
    /// environment, the approach.
    pub fn setup(&self) -> Setup {
        let plan = self.plan;
        let s = &plan.loaded.scenario;
        let arm = &plan.loaded.arm;
        let surface = &s.environment.surface;
        let nominal = &plan.nominal;
        Setup {
            case: self.index,
            model: arm.with_mass_errors(&vec![self.params.mass_error; arm.dof()]),
            q0: s.arm.q0.clone(),
            period: plan.rates.period(),
            inward: -self.outward(),
            surface_point: (plan.tool_support.coords - self.outward() * surface.gap.0).into(),
            nominal: NominalEnvironment {
                stiffness: nominal.stiffness,
                damping: nominal.damping,
                mass: nominal.mass,
            },
            approach: plan.approach,
            path: plan.path,
            contact_threshold: s.task.contact_threshold.0,
            interface: s.arm.interface,
            parameters: self.controller_parameters(),
        }
    }

    /// The controller's parameters in this case, by name: the fixed ones and those
    /// drawn for it.
    fn controller_parameters(&self) -> Vec<(String, f64)> {
        let plan = self.plan;
        let drawn = (plan.controller_params.iter()).zip(self.params.controller);
        let drawn = drawn.map(|(p, v)| (p.name.clone(), v));
        let mut all: Vec<(String, f64)> =
            plan.controller_fixed.iter().cloned().chain(drawn).collect();
        all.sort_by(|a, b| a.0.cmp(&b.0));
        all
    }

    /// The case's controller in the loop: a fresh instance of the plan's controller, the
    /// task's references, the arm's command hold, the force sensor's gain error.
    pub fn closed_loop(&self) -> ClosedLoop {
        let plan = self.plan;
        let s = &plan.loaded.scenario;
        let profile = s.task.force.clone();
        let reference = TaskReference::new(
            plan.approach,
            s.task.contact_threshold.0,
            Box::new(move |t| profile.at(t)),
        )
        .with_path(plan.path);
        let r = &plan.rates;
        ClosedLoop::new(
            plan.controller.instance(),
            self.setup(),
            reference,
            CommandHold::new(plan.loaded.arm.dof(), r.period_steps, r.delay),
            (-self.outward()).normalize(),
            self.sensor_model(0.0).gain,
        )
    }

    /// The linear loop of the case's environment, controlled as the plan says; `None`
    /// for a controller the linear theory cannot model.
    pub fn linear_loop(&self) -> Option<LinearLoop> {
        Some(LinearLoop {
            env: self.params.environment(),
            control: self.plan.control()?.clone(),
            sensor: self.sensor_model(0.0),
            arm_mass: self.plan.theory()?.sampling.arm_mass,
            model: self.model_error(),
        })
    }

    /// What the case's error of the model's masses does to the commanded acceleration
    /// along the normal at `q0` ([`ModelError`]).
    fn model_error(&self) -> ModelError {
        let e = self.params.mass_error;
        if e == 0.0 {
            return ModelError::EXACT;
        }
        let (arm, q0) = (&self.plan.loaded.arm, &self.plan.loaded.scenario.arm.q0);
        let inward = -self.plan.outward;
        let g = arm.gravity_torques(q0);
        ModelError {
            gain: 1.0 + e,
            bias: e * arm.acceleration_along(q0, &self.plan.tool_support, &inward, &g),
        }
    }

    /// What the controller reads of the force: the case's sensor and force-gain error,
    /// and the controller's tare `tare`.
    pub fn sensor_model(&self, tare: f64) -> SensorModel {
        self.params.sensor_model(self.plan.rates.dt, tare)
    }

    /// Applies each running case's watch: an interrupted case stops, one past its
    /// wall-clock limit ends as timed out; either leaves the world.
    fn watch_all(
        runs: &mut [Result<Together<'a, '_>, Stopped>],
        plants: &mut Plants,
        started: Instant,
    ) {
        for r in runs.iter_mut() {
            let Ok(t) = r.as_mut().map_err(|_| ()) else {
                continue;
            };
            if t.ended.is_some() {
                continue;
            }
            match Self::watched(&t.watch, started, t.m.time) {
                Err(stopped) => {
                    plants.remove(t.slot);
                    *r = Err(stopped);
                }
                Ok(Some(timed_out)) => t.end(timed_out, plants),
                Ok(None) => {}
            }
        }
    }

    /// Why the watch ends the case now, if it does: `Err` when the run was interrupted,
    /// `Ok(Some)` when the case ran out of wall-clock time.
    fn watched(watch: &Watch, started: Instant, time: f64) -> Result<Option<CaseFailure>, Stopped> {
        if watch
            .stop
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed))
        {
            return Err(Stopped::Interrupted);
        }
        #[cfg(feature = "fault-injection")]
        if watch.fault_panic {
            panic!("fault injected into case");
        }
        Ok(watch
            .timeout
            .filter(|limit| started.elapsed() > *limit)
            .map(|limit| CaseFailure::TimedOut {
                t: time,
                limit: limit.as_secs_f64(),
            }))
    }

    /// Simulates the case (keeping every sample when `trace` is set) under `watch`: stops
    /// when the run is interrupted, and ends the case as failed when it diverges or runs
    /// past its wall-clock deadline. With a `tap`, the trace goes to it piece by piece as
    /// it is simulated; a trace that is not kept is then dropped piece by piece, so the
    /// case holds one piece of it at a time.
    pub fn simulate(
        &self,
        trace: bool,
        watch: &Watch,
        tap: Option<Tap<'_>>,
    ) -> Result<CaseOutcome, Stopped> {
        let member = Member {
            case: *self,
            trace,
            watch: watch.clone(),
            tap,
        };
        let mut outcomes = Self::simulate_together(vec![member]);
        outcomes.pop().unwrap_or(Err(Stopped::Interrupted))
    }

    /// Simulates several cases of one plan in one Rapier world ([`Plants`], at most
    /// [`crate::sim::MAX_PLANTS_PER_WORLD`]), each as [`Case::simulate`] does and with the numbers it
    /// gives alone: a case that ends early (diverged, timed out) leaves the world and the
    /// others step on. The wall-clock limit of each case counts from the start of all.
    pub fn simulate_together(members: Vec<Member<'a, '_>>) -> Vec<Result<CaseOutcome, Stopped>> {
        let Some(first) = members.first() else {
            return Vec::new();
        };
        let plan = first.case.plan;
        let s = &plan.loaded.scenario;
        let steps = (s.task.duration.0 / s.dt()).round() as usize;
        let mut plants = Plants::new(&plan.loaded.arm, &plan.physics);
        let mut runs: Vec<Result<Together<'a, '_>, Stopped>> = members
            .into_iter()
            .map(|m| {
                let slot = m.case.add_to(&mut plants).map_err(Stopped::Invalid)?;
                Ok(Together {
                    slot,
                    closed_loop: m.case.closed_loop(),
                    run: Stepping::new(plan, steps, m.trace, m.tap),
                    m: plants.measure(slot).expect("a plant just added"),
                    ended: None,
                    case: m.case,
                    watch: m.watch,
                })
            })
            .collect();
        let slots = plants.len();
        let started = Instant::now();
        for step in 0..steps {
            if step % 256 == 0 {
                Self::watch_all(&mut runs, &mut plants, started);
            }
            // every case's observation out before any answer is awaited
            for t in running(&mut runs) {
                if let Err(fault) = t.closed_loop.post(&t.m) {
                    let failure = controller_failure(t.case.plan, t.m.time, fault);
                    t.end(failure, &mut plants);
                }
            }
            for t in running(&mut runs) {
                if let Err(fault) = t.closed_loop.step(&t.m) {
                    let failure = controller_failure(t.case.plan, t.m.time, fault);
                    t.end(failure, &mut plants);
                }
            }
            let mut commands = vec![None; slots];
            for t in running(&mut runs) {
                commands[t.slot] = Some(t.closed_loop.held());
            }
            if commands.iter().all(Option::is_none) {
                break;
            }
            let mut measured = plants.step(&commands);
            for t in running(&mut runs) {
                t.m = measured[t.slot]
                    .take()
                    .expect("a plant in the world is measured");
                t.run.record(step, &t.m, &t.closed_loop);
                if let Some((what, joint)) = divergence(&t.m) {
                    let joint = joint.map(|i| joint_name(t.case.plan, i));
                    let failure = CaseFailure::Diverged {
                        t: t.m.time,
                        what,
                        joint,
                    };
                    t.end(failure, &mut plants);
                }
            }
        }
        runs.into_iter()
            .map(|r| {
                r.map(|mut t| {
                    let outcome = t.case.outcome(t.run, t.ended, steps);
                    t.closed_loop.end(&t.case.report(&outcome));
                    outcome
                })
            })
            .collect()
    }

    /// The outcome of a simulation that ran `steps` steps (or `ended` early) into `run`.
    fn outcome(&self, run: Stepping<'_>, ended: Option<CaseFailure>, steps: usize) -> CaseOutcome {
        let s = &self.plan.loaded.scenario;
        let run = run.finish();
        let trace = run.trace;
        let prediction = run
            .contact
            .and_then(|c| Some((c.step, self.predict(c, steps)?)));
        CaseOutcome {
            metrics: run.series.metrics(&s.task, self.plan.path.as_ref()),
            settling: (run.series).settling_margin(&s.task, self.plan.limits.settle_limit()),
            predicted: prediction.as_ref().map(|(_, (m, _))| *m),
            ended,
            predicted_force: trace.as_ref().and(prediction).map(|(step, (_, force))| {
                PredictedForce {
                    first_row: step,
                    force,
                }
            }),
            trace,
        }
    }

    /// How the case went, for its controller: its metrics and its failures, as its
    /// result will read them.
    fn report(&self, outcome: &CaseOutcome) -> CaseReport {
        let failures = failures(outcome.ended.as_ref(), &outcome.metrics, &self.plan.limits)
            .iter()
            .map(ToString::to_string)
            .collect();
        CaseReport {
            case: self.index,
            metrics: (self.plan.metrics().into_iter())
                .map(|m| (m.name(), outcome.metrics.get(m)))
                .collect(),
            failures,
        }
    }

    /// The metrics and the force of the linear prediction from the contact state `c` on:
    /// force `k` is the force after physics step `c.step + k`, the trace's row of that
    /// index.
    fn predict(&self, c: ContactState, steps: usize) -> Option<(Metrics, Vec<f64>)> {
        let s = &self.plan.loaded.scenario;
        let dt = s.dt();
        let start = ContactStart {
            x: c.depth,
            v: c.speed,
            x_d: c.x_d,
            // the undeformed surface where the tool touched it: the depth then, less the
            // body's deflection (the nominal gap would miss a rim that touches first)
            x0: c.depth - c.deflection,
            sensed: c.sensed,
        };
        // force control starts at t0 = step dt; output k is the force after k + 1 steps
        let f_d = |t| s.task.force.at(t);
        let n = steps - c.step + 1;
        let sensor = self.sensor_model(c.tare);
        let surface = self.plan.surface_depth(self.params.surface_tilt);
        let forces = match (self.linear_loop(), self.plan.admittance()) {
            (Some(paper), _) => {
                LinearLoop { sensor, ..paper }.force_response_on(start, f_d, &surface, n)
            }
            (None, Some(a)) => a
                .at(
                    self.params.environment(),
                    sensor,
                    &self.plan.rates,
                    self.plan.physics.integrator,
                )
                .force_response_on(start, f_d, &surface, n),
            (None, None) => return None,
        };
        let t0 = c.step as f64 * dt;
        let mut pred = Series::with_capacity(forces.len());
        for (k, f) in forces.iter().enumerate() {
            let t = t0 + (k + 1) as f64 * dt;
            pred.push(Sample {
                t,
                force: *f,
                desired: s.task.force.at(t - t0),
                in_contact: true,
                deflection: 0.0,
                force_control_since: Some(t0),
                saturated: false,
                too_fast: false,
                path_error: 0.0,
                friction: 0.0,
            });
        }
        Some((pred.metrics(&s.task, self.plan.path.as_ref()), forces))
    }
}

/// One case of [`Case::simulate_together`], with what [`Case::simulate`] takes.
pub struct Member<'a, 't> {
    /// The case.
    pub case: Case<'a>,
    /// Whether to keep its trace.
    pub trace: bool,
    /// What may stop it.
    pub watch: Watch,
    /// Who follows it while it simulates.
    pub tap: Option<Tap<'t>>,
}

/// A case simulating in a shared world.
struct Together<'a, 't> {
    case: Case<'a>,
    watch: Watch,
    slot: usize,
    closed_loop: ClosedLoop,
    run: Stepping<'t>,
    /// The last measurement.
    m: Measurement,
    /// Why it ended early, once it has (it has then left the world).
    ended: Option<CaseFailure>,
}

impl Together<'_, '_> {
    /// Ends the case early for `why`, taking its plant out of the world.
    fn end(&mut self, why: CaseFailure, plants: &mut Plants) {
        self.ended = Some(why);
        plants.remove(self.slot);
    }
}

/// The cases of a shared world still running: neither stopped nor ended.
fn running<'r, 'a, 't>(
    runs: &'r mut [Result<Together<'a, 't>, Stopped>],
) -> impl Iterator<Item = &'r mut Together<'a, 't>> {
    runs.iter_mut().flatten().filter(|t| t.ended.is_none())
}

/// The URDF name of `plan`'s movable joint `i`.
fn joint_name(plan: &Plan, i: usize) -> String {
    (plan.loaded.arm.joints.get(i)).map_or_else(|| format!("#{i}"), |j| j.name.clone())
}

/// The controller's `fault` at time `t`, naming the joint of a command value where it
/// concerns one (values past the joints are signals).
fn controller_failure(plan: &Plan, t: f64, fault: ControllerFault) -> CaseFailure {
    let joint = match &fault {
        ControllerFault::NonFinite { index, .. } if *index < plan.loaded.arm.dof() => {
            Some(joint_name(plan, *index))
        }
        _ => None,
    };
    CaseFailure::Controller { t, fault, joint }
}
