//! What a case's simulation collects step by step: the metric series, the trace, the
//! state at first contact, and whether the state left its physical bounds.

use super::closed_loop::ClosedLoop;
use super::series::{Sample, Series};
use super::trace::{CaseTrace, TracePiece, TraceRow};
use crate::control::Path;
use crate::run::judge::Divergence;
use crate::run::plan::Plan;
use crate::sim::Measurement;
use nalgebra::Vector3;
use std::time::{Duration, Instant};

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

/// Limits beyond which a case is declared diverged.
const MAX_JOINT_SPEED: f64 = 100.0;
const MAX_TOOL_SPEED: f64 = 20.0;
const MAX_FORCE: f64 = 1e5;
const MAX_DEFLECTION: f64 = 0.1;

/// Why a measured state counts as diverged, if it does, and the index of the joint it
/// concerns, where it concerns one.
pub(super) fn divergence(m: &Measurement) -> Option<(Divergence, Option<usize>)> {
    let non_finite = (m.q.iter().zip(&m.qd)).position(|(q, qd)| !(q.is_finite() && qd.is_finite()));
    if let Some(i) = non_finite {
        return Some((Divergence::NonFinite, Some(i)));
    }
    if !m.normal_force.is_finite() {
        return Some((Divergence::NonFinite, None));
    }
    if let Some(i) = m.qd.iter().position(|v| v.abs() > MAX_JOINT_SPEED) {
        return Some((Divergence::JointSpeed(m.qd[i]), Some(i)));
    }
    let tool_speed = m.tool_twist.fixed_rows::<3>(0).norm();
    if tool_speed > MAX_TOOL_SPEED {
        return Some((Divergence::ToolSpeed(tool_speed), None));
    }
    if m.normal_force.abs() > MAX_FORCE {
        return Some((Divergence::Force(m.normal_force), None));
    }
    if m.body_displacement.abs() > MAX_DEFLECTION {
        return Some((Divergence::Deflection(m.body_displacement), None));
    }
    None
}

/// The state when force control starts, for the linear prediction.
#[derive(Clone, Copy)]
pub(super) struct ContactState {
    /// The physics step at which the controller switched.
    pub(super) step: usize,
    /// Depth and depth rate of the tool then (from the previous step's measurement).
    pub(super) depth: f64,
    pub(super) speed: f64,
    /// The frozen position target.
    pub(super) x_d: f64,
    /// The sensor's reading the controller switched on.
    pub(super) sensed: f64,
    /// The contact body's deflection then, m: with `depth`, where the tool really touched
    /// the undeformed surface (a rim, a finger, an offset surface alike).
    pub(super) deflection: f64,
    /// The controller's tare then.
    pub(super) tare: f64,
}

/// What a finished simulation collected ([`Stepping::finish`]).
pub(super) struct Collected {
    /// The metric series.
    pub(super) series: Series,
    /// The trace, when it was kept.
    pub(super) trace: Option<CaseTrace>,
    /// The state at first contact, when there was contact.
    pub(super) contact: Option<ContactState>,
}

/// What a simulation collects step by step: the metric series, the trace when kept or
/// tapped, and the state at first contact.
pub(super) struct Stepping<'a> {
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
    /// The contact body's deflection at the last step.
    last_deflection: f64,
    start_position: Vector3<f64>,
    inward: Vector3<f64>,
    /// The path along the surface, if the task has one.
    path: Option<Path>,
    dt: f64,
}

impl<'a> Stepping<'a> {
    /// Collects `steps` steps of a case of `plan`, keeping its trace when `keep`, handing
    /// it to `tap` piece by piece when there is one.
    pub(super) fn new(plan: &Plan, steps: usize, keep: bool, tap: Option<Tap<'a>>) -> Self {
        let s = &plan.loaded.scenario;
        let arm = &plan.loaded.arm;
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
            last_deflection: 0.0,
            start_position: arm.frames(&s.arm.q0).world_from_tool.translation.vector,
            inward: -plan.outward,
            path: plan.path,
            dt: s.dt(),
        }
    }

    /// Takes the measurement after physics step `step`.
    pub(super) fn record(&mut self, step: usize, m: &Measurement, closed_loop: &ClosedLoop) {
        let r = closed_loop.reference();
        let since = r.contact;
        if since.is_some() && self.contact.is_none() {
            // the controller switched on the measurement of the previous step
            let (x, x_prev) = self.last_depth;
            self.contact = Some(ContactState {
                step,
                depth: x,
                speed: (x - x_prev) / self.dt,
                x_d: r.depth,
                sensed: self.last_sensed,
                deflection: self.last_deflection,
                tare: closed_loop.tare(),
            });
        }
        self.last_sensed = m.sensed_force;
        self.last_deflection = m.body_displacement;
        let moved = m.world_from_tool.translation.vector - self.start_position;
        let depth = moved.dot(&self.inward);
        // the path's point at the measurement's time (the reference is the last control
        // instant's, a physics step or more before)
        let on_path = match (self.path, since) {
            (Some(p), Some(tc)) => p.at(m.time - tc).offset,
            _ => Vector3::zeros(),
        };
        let along = self.path.map_or_else(Vector3::zeros, |p| p.direction);
        let off_path = moved - self.inward * depth - on_path;
        let friction = m.friction_force.norm();
        self.last_depth = (depth, self.last_depth.0);
        self.series.push(Sample {
            t: m.time,
            force: m.normal_force,
            desired: r.force,
            in_contact: m.in_contact,
            deflection: m.body_displacement,
            force_control_since: since,
            saturated: m.saturated,
            too_fast: m.too_fast,
            path_error: off_path.norm(),
            friction,
        });
        if let Some(trace) = self.trace.as_mut() {
            trace.rows.push(TraceRow {
                t: m.time,
                x: depth,
                x_d: r.depth,
                f_s: m.normal_force,
                f_sensed: closed_loop.tared_reading(),
                f_d: r.force,
                deflection: m.body_displacement,
                contact_point: m
                    .in_contact
                    .then_some(m.contact_point)
                    .flatten()
                    .map(|p| p.coords.into()),
                contact_force: m.wrench_in_world.fixed_rows::<3>(0).into(),
                s: moved.dot(&along),
                s_d: on_path.dot(&along),
                path_error: off_path.norm(),
                friction,
            });
            trace.joints.extend_from_slice(&m.q);
            if trace.signal_names != closed_loop.signal_names() {
                trace.signal_names = closed_loop.signal_names().to_vec();
            }
            trace.signals.extend_from_slice(closed_loop.signals());
            let (sent, sent_at) = (self.sent, self.sent_at);
            let due =
                |t: Tap| trace.rows.len() - sent >= t.piece && sent_at.elapsed() >= t.interval;
            if self.tap.is_some_and(due) {
                self.send_piece();
            }
        }
    }

    /// What the simulation collected, the tap given its last rows: the series, the trace
    /// when it is kept, and the state at first contact.
    pub(super) fn finish(mut self) -> Collected {
        self.send_piece();
        let trace = match self.trace {
            Some(t) if !self.keep => {
                t.recycle();
                None
            }
            t => t,
        };
        Collected {
            series: self.series,
            trace,
            contact: self.contact,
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
            signal_names: &trace.signal_names,
            signals: &trace.signals[self.sent * trace.signal_names.len()..],
        });
        self.sent_at = Instant::now();
        if self.keep {
            self.sent = trace.rows.len();
        } else {
            self.dropped += trace.rows.len();
            trace.rows.clear();
            trace.joints.clear();
            trace.signals.clear();
        }
    }
}
