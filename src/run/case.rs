//! One Monte-Carlo case: its own world and controller built from the plan and the case's
//! parameters, simulated step by step, and the linear prediction from its contact state.
//! No I/O, no global state: the same `(plan, index)` gives the same outcome on any thread.

use super::metrics::{Metrics, Series};
use super::params::CaseParams;
use super::plan::Plan;
use super::result::{CaseFailure, CaseTrace, TracePiece, TraceRow};
use crate::control::{Approach, Controller, ControllerConfig, Phase};
use crate::robust::sampled::{ContactStart, LinearLoop, SensorModel};
use crate::sim::{
    low_pass_alpha, ContactBodySpec, Measurement, PhysicsSpec, Plant, Plants, SimError,
};
use nalgebra::{Isometry3, Point3, Unit, UnitQuaternion, Vector3};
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

/// Hands a case's trace to a live observer a piece at a time while the case simulates.
#[derive(Clone, Copy)]
pub struct Tap<'a> {
    /// Physics steps per piece at least (the last piece may be shorter).
    pub piece: usize,
    /// Wall-clock time between pieces at least: each piece costs the observer one message
    /// per series, whatever its length.
    pub interval: Duration,
    /// Receives each piece as soon as it is simulated.
    pub sink: &'a (dyn Fn(TracePiece<'_>) + Sync),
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

/// Limits beyond which a case is declared diverged.
const MAX_JOINT_SPEED: f64 = 100.0;
const MAX_TOOL_SPEED: f64 = 20.0;
const MAX_FORCE: f64 = 1e5;
const MAX_DEFLECTION: f64 = 0.1;

/// Why a measured state counts as diverged, if it does.
fn divergence(m: &Measurement) -> Option<String> {
    if m.q.iter().chain(&m.qd).any(|v| !v.is_finite()) || !m.normal_force.is_finite() {
        return Some("non-finite state".into());
    }
    if let Some(v) = m.qd.iter().find(|v| v.abs() > MAX_JOINT_SPEED) {
        return Some(format!("runaway joint speed {v:.3e} rad/s"));
    }
    let tool_speed = m.tool_twist.fixed_rows::<3>(0).norm();
    if tool_speed > MAX_TOOL_SPEED {
        return Some(format!("runaway tool speed {tool_speed:.3e} m/s"));
    }
    if m.normal_force.abs() > MAX_FORCE {
        return Some(format!("runaway contact force {:.3e} N", m.normal_force));
    }
    if m.body_displacement.abs() > MAX_DEFLECTION {
        return Some(format!(
            "environment deflected {:.3e} m",
            m.body_displacement
        ));
    }
    None
}

/// The state when force control starts, for the linear prediction.
#[derive(Clone, Copy)]
struct ContactState {
    /// The physics step at which the controller switched.
    step: usize,
    /// Depth and depth rate of the tool then (from the previous step's measurement).
    depth: f64,
    speed: f64,
    /// The frozen position target.
    x_d: f64,
    /// The sensor's reading the controller switched on.
    sensed: f64,
    /// The controller's tare then.
    tare: f64,
}

/// One case of a plan: its parameters and the seed of its own randomness.
#[derive(Clone, Copy)]
pub struct Case<'a> {
    /// The plan the case belongs to.
    pub plan: &'a Plan,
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
            params,
            seed: plan.case_seed(index),
        }
    }

    /// The outward unit normal of the untilted surface.
    fn outward(&self) -> Vector3<f64> {
        Vector3::from(self.plan.loaded.scenario.environment.surface.normal.0).normalize()
    }

    /// The tool's farthest point along the inward normal at `q0`.
    fn tool_support(&self) -> Point3<f64> {
        let arm = &self.plan.loaded.arm;
        let inward = -self.outward();
        let frames = arm.frames(&self.plan.loaded.scenario.arm.q0);
        let carrier = arm
            .tool
            .body
            .map_or(Isometry3::identity(), |b| frames.world_from_body[b]);
        arm.contact_shapes()
            .into_iter()
            .map(|sh| carrier * sh.support(&(carrier.rotation.inverse() * inward)))
            .max_by(|a, b| a.coords.dot(&inward).total_cmp(&b.coords.dot(&inward)))
            .unwrap_or_else(|| frames.world_from_tool.translation.vector.into())
    }

    /// The contact body: the scenario's surface, placed `gap - surface_offset` beyond the
    /// tool along the inward normal and tilted by `surface_tilt`.
    pub fn contact_body(&self) -> ContactBodySpec {
        let p = &self.params;
        let surface = &self.plan.loaded.scenario.environment.surface;
        let outward = self.outward();
        let point = self.tool_support().coords - outward * (surface.gap.0 - p.surface_offset);
        let tilt = UnitQuaternion::from_axis_angle(
            &Unit::new_normalize(Vector3::from(surface.tilt_axis.0)),
            p.surface_tilt,
        );
        ContactBodySpec {
            stiffness: p.stiffness,
            damping: p.damping,
            mass: p.mass,
            friction: p.friction,
            surface_point: point.into(),
            normal: (tilt * outward).into(),
            half_extents: surface.half_extents.0,
        }
    }

    /// The physics settings of every case of the plan.
    fn physics(&self) -> PhysicsSpec {
        let s = &self.plan.loaded.scenario;
        PhysicsSpec {
            dt: s.dt(),
            integrator: s.task.integrator,
            actuators: s.arm.actuators,
            mesh_contact: s.arm.mesh_contact,
            sensor_every: self.plan.refinement,
            ..PhysicsSpec::default()
        }
    }

    /// The simulated world.
    pub fn plant(&self) -> Result<Plant, SimError> {
        let s = &self.plan.loaded.scenario;
        Plant::new(
            &self.plan.loaded.arm,
            &s.arm.q0,
            &self.contact_body(),
            &self.physics(),
            self.params.sensor(),
            self.seed,
        )
    }

    /// Adds the case's plant to `plants`, a world of its plan's cases.
    fn add_to(&self, plants: &mut Plants) -> Result<usize, SimError> {
        let s = &self.plan.loaded.scenario;
        plants.add(
            (&self.plan.loaded.arm, &s.arm.q0),
            &self.contact_body(),
            &self.physics(),
            (self.params.sensor(), self.seed),
        )
    }

    /// The controller: target dynamics with the plan's compensator, its model masses off
    /// by the case's mass error, its force reading off by the force-gain error.
    pub fn controller(&self) -> Controller {
        let plan = self.plan;
        let s = &plan.loaded.scenario;
        let arm = &plan.loaded.arm;
        let approach = Approach {
            distance: (s.environment.surface.gap.0 - s.task.approach.margin).max(0.0),
            duration: s.task.approach.duration,
            speed: s.task.approach.speed,
        };
        let cfg = ControllerConfig {
            kp: plan.target.kp,
            kv: plan.target.kv,
            compensator: plan.compensator.clone(),
            method: plan.method,
            period_steps: plan.period_steps,
            dt: s.dt(),
            delay: s.controller.delay,
            posture: s.controller.posture,
            force_gain: 1.0 + self.params.force_gain_error,
            approach,
            contact_threshold: s.task.contact_threshold.0,
        };
        let model = arm.with_mass_errors(&vec![self.params.mass_error; arm.dof()]);
        let profile = s.task.force.clone();
        Controller::new(
            model,
            &s.arm.q0,
            -self.outward(),
            cfg,
            Box::new(move |t| profile.at(t)),
        )
    }

    /// The linear loop of the case's environment, controlled as the plan says.
    pub fn linear_loop(&self) -> LinearLoop {
        let plan = self.plan;
        LinearLoop {
            env: self.params.environment(),
            kp: plan.target.kp,
            kv: plan.target.kv,
            compensator: plan.compensator.clone(),
            method: plan.method,
            dt: plan.loaded.scenario.dt(),
            period_steps: plan.period_steps,
            delay: plan.loaded.scenario.controller.delay,
            sensor: self.sensor_model(0.0),
        }
    }

    /// What the controller reads of the force: the case's sensor and force-gain error,
    /// and the controller's tare `tare`.
    pub fn sensor_model(&self, tare: f64) -> SensorModel {
        let sensor = self.params.sensor();
        let dt = self.plan.loaded.scenario.dt();
        SensorModel {
            gain: 1.0 + self.params.force_gain_error,
            bias: sensor.bias,
            alpha: sensor.cutoff_hz.map(|fc| low_pass_alpha(fc, dt)),
            tare,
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
        let mut plants = Plants::new(&plan.loaded.arm, &first.case.physics());
        let mut runs: Vec<Result<Together<'a, '_>, Stopped>> = members
            .into_iter()
            .map(|m| {
                let slot = m.case.add_to(&mut plants).map_err(Stopped::Invalid)?;
                Ok(Together {
                    slot,
                    controller: m.case.controller(),
                    run: Stepping::new(&m.case, steps, m.trace, m.tap),
                    m: plants.measure(slot).expect("a plant just added"),
                    ended: None,
                    done: false,
                    case: m.case,
                    watch: m.watch,
                })
            })
            .collect();
        let slots = plants.len();
        let started = Instant::now();
        for step in 0..steps {
            if step % 256 == 0 {
                for r in runs.iter_mut() {
                    let Ok(t) = r else { continue };
                    if t.done {
                        continue;
                    }
                    match Self::watched(&t.watch, started, t.m.time) {
                        Err(stopped) => {
                            plants.remove(t.slot);
                            *r = Err(stopped);
                        }
                        Ok(Some(timed_out)) => {
                            t.ended = Some(timed_out);
                            t.done = true;
                            plants.remove(t.slot);
                        }
                        Ok(None) => {}
                    }
                }
            }
            let mut commands = vec![None; slots];
            for t in runs.iter_mut().flatten().filter(|t| !t.done) {
                commands[t.slot] = Some(t.controller.torque(&t.m).to_vec());
            }
            if commands.iter().all(Option::is_none) {
                break;
            }
            let mut measured = plants.step(&commands);
            for t in runs.iter_mut().flatten().filter(|t| !t.done) {
                t.m = measured[t.slot]
                    .take()
                    .expect("a plant in the world is measured");
                t.run.record(step, &t.m, &t.controller);
                if let Some(what) = divergence(&t.m) {
                    t.ended = Some(CaseFailure::Diverged { t: t.m.time, what });
                    t.done = true;
                    plants.remove(t.slot);
                }
            }
        }
        runs.into_iter()
            .map(|r| r.map(|t| t.case.outcome(t.run, t.ended, steps)))
            .collect()
    }

    /// The outcome of a simulation that ran `steps` steps (or `ended` early) into `run`.
    fn outcome(
        &self,
        mut run: Stepping<'_>,
        ended: Option<CaseFailure>,
        steps: usize,
    ) -> CaseOutcome {
        let s = &self.plan.loaded.scenario;
        run.send_piece();
        let (trace, piece) = match run.trace {
            Some(t) if !run.keep => (None, Some(t)),
            t => (t, None),
        };
        piece.into_iter().for_each(CaseTrace::recycle);
        let prediction = run.contact.map(|c| (c.step, self.predict(c, steps)));
        CaseOutcome {
            metrics: run.series.metrics(&s.task),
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

    /// The metrics and the force of the linear prediction from the contact state `c` on:
    /// force `k` is the force after physics step `c.step + k`, the trace's row of that
    /// index.
    fn predict(&self, c: ContactState, steps: usize) -> (Metrics, Vec<f64>) {
        let s = &self.plan.loaded.scenario;
        let dt = s.dt();
        let start = ContactStart {
            x: c.depth,
            v: c.speed,
            x_d: c.x_d,
            x0: s.environment.surface.gap.0 - self.params.surface_offset,
            sensed: c.sensed,
        };
        // force control starts at t0 = step dt; output k is the force after k + 1 steps
        let linear = LinearLoop {
            sensor: self.sensor_model(c.tare),
            ..self.linear_loop()
        };
        let forces = linear.force_response(start, |t| s.task.force.at(t), steps - c.step + 1);
        let t0 = c.step as f64 * dt;
        let mut pred = Series::with_capacity(forces.len());
        for (k, f) in forces.iter().enumerate() {
            let t = t0 + (k + 1) as f64 * dt;
            pred.push(t, *f, s.task.force.at(t - t0), true, 0.0, Some(t0));
        }
        (pred.metrics(&s.task), forces)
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
    controller: Controller,
    run: Stepping<'t>,
    /// The last measurement.
    m: Measurement,
    ended: Option<CaseFailure>,
    /// Whether it ended and left the world.
    done: bool,
}

/// What a simulation collects step by step: the metric series, the trace when kept or
/// tapped, and the state at first contact.
struct Stepping<'a> {
    series: Series,
    trace: Option<CaseTrace>,
    /// Whether the whole trace is kept (otherwise only the tap's current piece).
    keep: bool,
    tap: Option<Tap<'a>>,
    /// Rows of `trace` already given to the tap.
    sent: usize,
    /// Rows dropped from the front of `trace` after the tap had them.
    dropped: usize,
    /// When the tap last had a piece (or the case started).
    sent_at: Instant,
    contact: Option<ContactState>,
    /// Depth at the last two steps.
    last_depth: (f64, f64),
    /// The sensor's reading at the last step.
    last_sensed: f64,
    start_position: Vector3<f64>,
    inward: Vector3<f64>,
    dt: f64,
}

impl<'a> Stepping<'a> {
    fn new(case: &Case, steps: usize, keep: bool, tap: Option<Tap<'a>>) -> Self {
        let s = &case.plan.loaded.scenario;
        let arm = &case.plan.loaded.arm;
        let rows = match tap {
            Some(t) if !keep => t.piece.min(steps),
            _ => steps,
        };
        Self {
            series: Series::with_capacity(steps),
            trace: (keep || tap.is_some()).then(|| CaseTrace::with_capacity(rows, arm.dof())),
            keep,
            tap,
            sent: 0,
            dropped: 0,
            sent_at: Instant::now(),
            contact: None,
            last_depth: (0.0, 0.0),
            last_sensed: 0.0,
            start_position: arm.frames(&s.arm.q0).world_from_tool.translation.vector,
            inward: -case.outward(),
            dt: s.dt(),
        }
    }

    /// Takes the measurement after physics step `step`.
    fn record(&mut self, step: usize, m: &Measurement, controller: &Controller) {
        let sig = controller.signals();
        let since = match controller.phase() {
            Phase::Force { since } => Some(since),
            Phase::Approach => None,
        };
        if since.is_some() && self.contact.is_none() {
            // the controller switched on the measurement of the previous step
            let (x, x_prev) = self.last_depth;
            self.contact = Some(ContactState {
                step,
                depth: x,
                speed: (x - x_prev) / self.dt,
                x_d: sig.x_d,
                sensed: self.last_sensed,
                tare: controller.tare(),
            });
        }
        self.last_sensed = m.sensed_force;
        let depth = (m.world_from_tool.translation.vector - self.start_position).dot(&self.inward);
        self.last_depth = (depth, self.last_depth.0);
        self.series.push(
            m.time,
            m.normal_force,
            sig.f_d,
            m.in_contact,
            m.body_displacement,
            since,
        );
        self.series.actuators(m.saturated, m.too_fast);
        if let Some(trace) = self.trace.as_mut() {
            trace.rows.push(TraceRow {
                t: m.time,
                x: sig.x,
                x_d: sig.x_d,
                f_s: m.normal_force,
                f_sensed: sig.f_s,
                f_d: sig.f_d,
                deflection: m.body_displacement,
                contact_point: m
                    .in_contact
                    .then_some(m.contact_point)
                    .flatten()
                    .map(|p| p.coords.into()),
                contact_force: (m.wrench_in_world.fixed_rows::<3>(0) + m.friction_force).into(),
            });
            trace.joints.extend_from_slice(&m.q);
            let (sent, sent_at) = (self.sent, self.sent_at);
            let due =
                |t: Tap| trace.rows.len() - sent >= t.piece && sent_at.elapsed() >= t.interval;
            if self.tap.is_some_and(due) {
                self.send_piece();
            }
        }
    }

    /// Gives the tap the rows it has not had yet; drops them when the trace is not kept.
    fn send_piece(&mut self) {
        let (Some(tap), Some(trace)) = (self.tap, self.trace.as_mut()) else {
            return;
        };
        if trace.rows.len() == self.sent {
            return;
        }
        let dof = trace.dof();
        (tap.sink)(TracePiece {
            first_row: self.dropped + self.sent,
            rows: &trace.rows[self.sent..],
            joints: &trace.joints[self.sent * dof..],
        });
        self.sent_at = Instant::now();
        if self.keep {
            self.sent = trace.rows.len();
        } else {
            self.dropped += trace.rows.len();
            trace.rows.clear();
            trace.joints.clear();
        }
    }
}
