//! One Monte-Carlo case: its own world, its own controller, its metrics.

use super::metrics::{Metrics, Series};
use super::prepare::Prepared;
use crate::control::{Approach, Controller, ControllerConfig};
use crate::sim::{ContactBodySpec, PhysicsSpec, Plant};
use nalgebra::{Unit, UnitQuaternion, Vector3};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// One sample of a case's trace (written by `--traces`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceRow {
    /// Time, s.
    pub t: f64,
    /// Depth of the tool along the inward normal from its start, m.
    pub x: f64,
    /// Desired depth, m.
    pub x_d: f64,
    /// True normal force, N.
    pub f_s: f64,
    /// Sensed force as the controller reads it, N.
    pub f_sensed: f64,
    /// Desired force, N.
    pub f_d: f64,
    /// Environment deflection, m.
    pub deflection: f64,
    /// Where tool and contact body touch (world, m), while they do.
    pub contact_point: Option<[f64; 3]>,
}

/// Why a case stopped early.
#[derive(Clone, Debug, PartialEq)]
pub struct Divergence {
    /// Simulated time, s.
    pub time: f64,
    /// What went wrong.
    pub reason: String,
}

/// The outcome of a case's simulation.
#[derive(Clone, Debug)]
pub struct CaseOutcome {
    /// Metrics over the evaluation window.
    pub metrics: Metrics,
    /// The same metrics of the linear prediction ([`crate::predict`]) started from the
    /// simulated state at first contact; `None` without contact.
    pub predicted: Option<Metrics>,
    /// Set when the simulation diverged and was stopped.
    pub divergence: Option<Divergence>,
    /// The trace, when asked for.
    pub trace: Option<Vec<TraceRow>>,
    /// The joint angles of every trace row, row after row (`dof` values each).
    pub joints: Option<Vec<f64>>,
}

/// What may stop a case from outside: the run's interrupt flag, a wall-clock limit, and
/// a fault injected for testing the runner's isolation of panics.
#[derive(Clone, Debug, Default)]
pub struct Watch {
    /// Set by Ctrl-C: stop as soon as possible.
    pub stop: Option<Arc<AtomicBool>>,
    /// Wall-clock limit of the case.
    pub timeout: Option<Duration>,
    /// Panic inside the case (the `TESTBENCH_FAULT_PANIC_CASE` hook of the runner's tests).
    pub fault_panic: bool,
}

/// Why a simulation did not produce an outcome.
#[derive(Clone, Debug, PartialEq)]
pub enum Stopped {
    /// The case cannot run (invalid physics for its parameters).
    Invalid(String),
    /// The run was interrupted.
    Interrupted,
}

/// Limits beyond which a case is declared diverged.
const MAX_JOINT_SPEED: f64 = 100.0;
const MAX_TOOL_SPEED: f64 = 20.0;
const MAX_FORCE: f64 = 1e5;
const MAX_DEFLECTION: f64 = 0.1;

fn check(m: &crate::sim::Measurement) -> Option<String> {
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

impl Prepared {
    /// The contact body of a case with parameters `p` (in `PARAM_NAMES` order).
    pub fn contact_body(&self, p: &[f64]) -> ContactBodySpec {
        let s = &self.loaded.scenario;
        let arm = &self.loaded.arm;
        let surface = &s.environment.surface;
        let outward = Vector3::from(surface.normal.0).normalize();
        let inward = -outward;
        // the tool's farthest point along the inward normal at q0
        let frames = arm.frames(&s.arm.q0);
        let carrier = arm.tool.body.map_or(nalgebra::Isometry3::identity(), |b| {
            frames.world_from_body[b]
        });
        let support = arm
            .tool
            .body
            .map(|b| &arm.joints[b].shapes)
            .into_iter()
            .flatten()
            .filter(|sh| sh.link == arm.tool.link)
            .map(|sh| carrier * sh.support(&(carrier.rotation.inverse() * inward)))
            .max_by(|a, b| a.coords.dot(&inward).total_cmp(&b.coords.dot(&inward)))
            .unwrap_or_else(|| frames.world_from_tool.translation.vector.into());
        let point = support.coords + inward * (surface.gap.0 - p[4]);
        let tilt = UnitQuaternion::from_axis_angle(
            &Unit::new_normalize(Vector3::from(surface.tilt_axis.0)),
            p[5],
        );
        let normal = tilt * outward;
        ContactBodySpec {
            stiffness: p[0],
            damping: p[1],
            mass: p[2],
            friction: p[3],
            surface_point: point.into(),
            normal: normal.into(),
            half_extents: surface.half_extents.0,
        }
    }

    /// The simulated world of a case with parameters `p`.
    pub fn plant(&self, p: &[f64], seed: u64) -> Result<Plant, String> {
        let s = &self.loaded.scenario;
        let physics = PhysicsSpec {
            dt: s.task.dt.0,
            ..PhysicsSpec::default()
        };
        let body = self.contact_body(p);
        Plant::new(&self.loaded.arm, &s.arm.q0, &body, &physics, s.sensor, seed)
            .map_err(|e| e.to_string())
    }

    /// The controller of a case with parameters `p`: target dynamics with the scenario's
    /// compensator, its model masses off by the case's mass error.
    pub fn controller(&self, p: &[f64]) -> Controller {
        let s = &self.loaded.scenario;
        let arm = &self.loaded.arm;
        let inward = -Vector3::from(s.environment.surface.normal.0).normalize();
        let approach = Approach {
            distance: (s.environment.surface.gap.0 - s.task.approach.margin).max(0.0),
            duration: s.task.approach.duration,
            speed: s.task.approach.speed,
        };
        let cfg = ControllerConfig {
            kp: self.target.kp,
            kv: self.target.kv,
            compensator: self.compensator.clone(),
            method: self.method,
            period_steps: self.period_steps,
            dt: s.task.dt.0,
            delay: s.controller.delay,
            posture: s.controller.posture,
            force_gain: 1.0 + p[7],
            approach,
            contact_threshold: s.task.contact_threshold.0,
        };
        let model = arm.with_mass_errors(&vec![p[6]; arm.dof()]);
        let profile = s.task.force.clone();
        Controller::new(
            model,
            &s.arm.q0,
            inward,
            cfg,
            Box::new(move |t| profile.at(t)),
        )
    }

    /// Simulates case `index`; `trace` keeps every sample.
    pub fn simulate(&self, p: &[f64], seed: u64, trace: bool) -> Result<CaseOutcome, String> {
        self.simulate_with(p, seed, trace, &Watch::default())
            .map_err(|e| match e {
                Stopped::Invalid(m) => m,
                Stopped::Interrupted => "interrupted".into(),
            })
    }

    /// [`Prepared::simulate`] under a [`Watch`]: stops when the run is interrupted, and
    /// ends the case as failed when it runs past its wall-clock deadline.
    pub fn simulate_with(
        &self,
        p: &[f64],
        seed: u64,
        trace: bool,
        watch: &Watch,
    ) -> Result<CaseOutcome, Stopped> {
        let s = &self.loaded.scenario;
        let arm = &self.loaded.arm;
        let dt = s.task.dt.0;
        let mut plant = self.plant(p, seed).map_err(Stopped::Invalid)?;
        let started = std::time::Instant::now();
        let inward = -Vector3::from(s.environment.surface.normal.0).normalize();
        let mut controller = self.controller(p);
        let steps = (s.task.duration.0 / dt).round() as usize;
        let mut series = Series::with_capacity(steps);
        let mut rows = trace.then(|| Vec::with_capacity(steps));
        let mut joints = trace.then(|| Vec::with_capacity(steps * arm.dof()));
        let mut m = plant.measure();
        let mut divergence = None;
        // the state when force control starts: (step, depth, depth speed, frozen target)
        let mut contact_start: Option<(usize, f64, f64, f64)> = None;
        let mut last_depth = (0.0, 0.0);
        let start_position = arm.frames(&s.arm.q0).world_from_tool.translation.vector;
        for step in 0..steps {
            if step % 256 == 0 {
                if watch
                    .stop
                    .as_ref()
                    .is_some_and(|f| f.load(Ordering::Relaxed))
                {
                    return Err(Stopped::Interrupted);
                }
                if let Some(limit) = watch.timeout {
                    if started.elapsed() > limit {
                        divergence = Some(Divergence {
                            time: m.time,
                            reason: format!(
                                "timed out: {:.1} s of wall-clock time (--case-timeout)",
                                limit.as_secs_f64()
                            ),
                        });
                        break;
                    }
                }
                if watch.fault_panic {
                    panic!("fault injected into case (TESTBENCH_FAULT_PANIC_CASE)");
                }
            }
            let tau = controller.torque(&m).to_vec();
            m = plant.step(&tau);
            let sig = controller.signals();
            let since = match controller.phase() {
                crate::control::Phase::Force { since } => Some(since),
                crate::control::Phase::Approach => None,
            };
            if since.is_some() && contact_start.is_none() {
                // the controller switched on the measurement of the previous step
                let (x, x_prev) = last_depth;
                contact_start = Some((step, x, (x - x_prev) / dt, sig.x_d));
            }
            let depth = (m.world_from_tool.translation.vector - start_position).dot(&inward);
            last_depth = (depth, last_depth.0);
            series.push(
                m.time,
                m.normal_force,
                sig.f_d,
                m.in_contact,
                m.body_displacement,
                since,
            );
            if let Some(r) = rows.as_mut() {
                r.push(TraceRow {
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
                });
            }
            if let Some(j) = joints.as_mut() {
                j.extend_from_slice(&m.q);
            }
            if let Some(reason) = check(&m) {
                divergence = Some(Divergence {
                    time: m.time,
                    reason,
                });
                break;
            }
        }
        let predicted = contact_start.map(|(step, x, v, x_d)| {
            let start = crate::predict::ContactStart {
                x,
                v,
                x_d,
                x0: s.environment.surface.gap.0 - p[4],
            };
            // force control starts at t0 = step dt; output k is the force after k + 1 steps
            let forces =
                self.linear_loop(p)
                    .force_response(start, |t| s.task.force.at(t), steps - step + 1);
            let t0 = step as f64 * dt;
            let mut pred = Series::with_capacity(forces.len());
            for (k, f) in forces.iter().enumerate() {
                let t = t0 + (k + 1) as f64 * dt;
                pred.push(t, *f, s.task.force.at(t - t0), true, 0.0, Some(t0));
            }
            pred.metrics(&s.task)
        });
        Ok(CaseOutcome {
            metrics: series.metrics(&s.task),
            predicted,
            divergence,
            trace: rows,
            joints,
        })
    }

    /// The environment `E_k` of a case with parameters `p` (in `PARAM_NAMES` order).
    pub fn environment(p: &[f64]) -> crate::robust::Environment {
        crate::robust::Environment {
            mass: p[2],
            damping: p[1],
            stiffness: p[0],
        }
    }

    /// The linear loop of a case's environment, controlled as the scenario says.
    fn linear_loop(&self, p: &[f64]) -> crate::predict::LinearLoop {
        crate::predict::LinearLoop {
            env: Self::environment(p),
            kp: self.target.kp,
            kv: self.target.kv,
            compensator: self.compensator.clone(),
            method: self.method,
            dt: self.loaded.scenario.task.dt.0,
            period_steps: self.period_steps,
            delay: self.loaded.scenario.controller.delay,
        }
    }
}

impl Prepared {
    /// The linear prediction ([`crate::predict`]) of a simulated case's force from the
    /// state at first contact on: the index of the trace row it starts at, and the
    /// predicted force for every row from there. `None` without contact.
    pub fn predicted_force(
        &self,
        p: &[f64],
        trace: &[TraceRow],
        first_contact: f64,
    ) -> Option<(usize, Vec<f64>)> {
        let s = &self.loaded.scenario;
        let dt = s.task.dt.0;
        let k = trace.iter().position(|r| r.t >= first_contact - 1e-12)?;
        if k < 2 {
            return None;
        }
        // the controller switched on the measurement after row k - 1
        let start = crate::predict::ContactStart {
            x: trace[k - 1].x,
            v: (trace[k - 1].x - trace[k - 2].x) / dt,
            x_d: trace[k].x_d,
            x0: s.environment.surface.gap.0 - p[4],
        };
        let lp = self.linear_loop(p);
        let force = s.task.force.clone();
        Some((
            k - 1,
            lp.force_response(start, |t| force.at(t), trace.len() - (k - 1)),
        ))
    }
}
