//! A controller in any language: the user's program, spoken to over its stdin and stdout
//! in lock step (docs/controller.md). One program per case in flight, reused across a
//! worker thread's cases with a reset message; a program that misbehaves (crashes, hangs,
//! sends a wrong command, breaks the protocol, writes out of turn) fails its case with
//! the reason and is replaced by a fresh one for the next.

mod batch;
mod log;
mod process;
pub mod protocol;

pub use batch::Batched;
pub use process::end_all_groups;

use super::{CaseReport, Controller, ControllerFault, Observation, Setup};
use crate::model::{Arm, JointKind, ToolMotion};
use crate::sim::CommandInterface;
use nalgebra::Vector3;
use process::{Allowed, Process};
use protocol::Kind;
use serde_json::json;
use std::cell::RefCell;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// How a scenario's external controller is started and spoken to.
#[derive(Clone, Debug)]
pub struct ExternalSpec {
    /// The program and its arguments.
    pub command: Vec<String>,
    /// The folder it starts in (the scenario's).
    pub dir: PathBuf,
    /// The time allowed for each command, s.
    pub step_timeout: f64,
    /// The time allowed for the hello reply and for each reset, s.
    pub start_timeout: f64,
    /// The hello message's body (the arm, the rates, the interface).
    pub hello: Arc<Vec<u8>>,
    /// The protocol version of the hello, which the program's reply must give: 2 when the
    /// task has a path along the surface and the observation its `path` field.
    pub protocol: u64,
    /// Where each case's stderr goes (`case_NNNN.log`), when it is kept.
    pub log_dir: Option<PathBuf>,
    /// The unpacked FMU an FMU host program reads, kept while the spec lives.
    pub fmu: Option<Arc<super::fmu::Unpacked>>,
    /// Whether one program serves every case of a world ([`Batched`]).
    pub batch: bool,
}

impl ExternalSpec {
    /// Whether the observation carries the path (protocol version 2).
    pub fn path(&self) -> bool {
        self.protocol == protocol::VERSION_PATH
    }

    /// The time allowed for each command.
    fn step(&self) -> Allowed {
        Allowed {
            seconds: self.step_timeout,
            setting: "step_timeout",
        }
    }

    /// The time allowed for the hello reply and for each reset.
    fn start(&self) -> Allowed {
        Allowed {
            seconds: self.start_timeout,
            setting: "start_timeout",
        }
    }

    /// A spec for `command` in `dir` controlling `arm` (described by `urdf`, its tool at
    /// `end_effector`) every `period` seconds in `interface`, speaking protocol version 1.
    pub fn new(
        command: Vec<String>,
        dir: PathBuf,
        (step_timeout, start_timeout): (f64, f64),
        arm: &Arm,
        urdf: &std::path::Path,
        period: f64,
        interface: CommandInterface,
    ) -> Self {
        let joints: Vec<_> = arm
            .joints
            .iter()
            .map(|j| {
                json!({
                    "name": j.name,
                    "kind": match j.kind {
                        JointKind::Revolute => "revolute",
                        JointKind::Prismatic => "prismatic",
                    },
                    "lower": j.limits.map(|l| l.0),
                    "upper": j.limits.map(|l| l.1),
                    "velocity": j.velocity,
                    "effort": j.effort,
                })
            })
            .collect();
        let n = arm.dof();
        let hello = json!({
            "protocol": protocol::VERSION,
            "dof": n,
            "joints": joints,
            "period": period,
            "interface": interface.name(),
            "servo": match interface {
                CommandInterface::Effort => serde_json::Value::Null,
                CommandInterface::Position(p) => json!({
                    "bandwidth": p.bandwidth,
                    "damping_ratio": p.damping_ratio,
                }),
                CommandInterface::Velocity(v) => json!({ "bandwidth": v.bandwidth }),
            },
            "urdf": urdf,
            "end_effector": arm.tool.link,
            "observation": observation_layout(n, false),
        });
        Self {
            protocol: protocol::VERSION,
            command,
            dir,
            step_timeout,
            start_timeout,
            hello: Arc::new(serde_json::to_vec(&hello).expect("JSON")),
            log_dir: None,
            fmu: None,
            batch: false,
        }
    }

    /// The spec of a batched program: one per world, its hello saying `"batch": true`.
    pub fn batched(mut self) -> Self {
        self.edit_hello(|hello| hello["batch"] = json!(true));
        self.batch = true;
        self
    }

    /// The spec on a task with a path along the surface: its hello speaks protocol
    /// version 2, whose observation ends with the `path` field.
    pub fn with_path(mut self) -> Self {
        self.edit_hello(|hello| {
            let n = hello["dof"].as_u64().expect("the hello's dof") as usize;
            hello["protocol"] = json!(protocol::VERSION_PATH);
            hello["observation"] = json!(observation_layout(n, true));
        });
        self.protocol = protocol::VERSION_PATH;
        self
    }

    /// Changes the hello's JSON by `edit`.
    fn edit_hello(&mut self, edit: impl FnOnce(&mut serde_json::Value)) {
        let mut hello: serde_json::Value = serde_json::from_slice(&self.hello).expect("JSON");
        edit(&mut hello);
        self.hello = Arc::new(serde_json::to_vec(&hello).expect("JSON"));
    }

    /// Whether a program started for `self` serves `other`: the same command, folder
    /// and hello.
    fn serves_as(&self, other: &ExternalSpec) -> bool {
        self.command == other.command
            && self.dir == other.dir
            && (Arc::ptr_eq(&self.hello, &other.hello) || *self.hello == *other.hello)
    }
}

/// The case id a program sees for case `index`: the index, or -1 for the nominal case
/// ([`super::NOMINAL_CASE`]).
pub fn wire_id(index: usize) -> i64 {
    match index {
        super::NOMINAL_CASE => -1,
        // a run has at most `run::MAX_CASES` cases
        i => i as i64,
    }
}

/// The file name of the log of case `index`'s program: `case_NNNN.log`, `nominal.log`.
pub fn log_name(index: usize) -> String {
    match wire_id(index) {
        -1 => "nominal.log".into(),
        i => format!("case_{i:04}.log"),
    }
}

/// The observation's fields, in order, with their lengths for `n` joints; with `path`
/// (protocol version 2), the path's point last: its offset from where the tool touched,
/// its velocity and its acceleration, world axes.
pub fn observation_layout(n: usize, path: bool) -> Vec<(&'static str, usize)> {
    let mut layout = vec![
        ("t", 1),
        ("q", n),
        ("qd", n),
        ("wrench", 6),
        ("reference", 5),
        ("tool_position", 3),
        ("tool_rotation", 9),
        ("tool_twist", 6),
        ("jacobian", 6 * n),
        ("bias", n),
    ];
    if path {
        layout.push(("path", 9));
    }
    layout
}

/// A program between cases, with the spec it was started and greeted by.
struct Idle {
    spec: ExternalSpec,
    greeted: Greeted,
}

thread_local! {
    /// This thread's programs between cases.
    static IDLE: RefCell<Vec<Idle>> = const { RefCell::new(Vec::new()) };
}

/// Ends this thread's programs between cases, each with its process group: what a run
/// does on every worker when its cases are done, so that nothing it started outlives it.
pub fn end_idle_programs() {
    drop(IDLE.take());
    batch::end_batches();
}

/// A program greeted and ready for cases.
struct Greeted {
    process: Process,
    signal_names: Vec<String>,
}

impl Greeted {
    /// One of this thread's idle programs for `spec`, or a new one greeted.
    fn take(spec: &ExternalSpec) -> Result<Self, ControllerFault> {
        let idle = IDLE.with_borrow_mut(|idle| {
            let i = idle.iter().position(|i| i.spec.serves_as(spec))?;
            Some(idle.swap_remove(i))
        });
        if let Some(Idle { greeted, .. }) = idle {
            return Ok(greeted);
        }
        let mut process = Process::spawn(&spec.command, &spec.dir)?;
        let mut out = Vec::new();
        protocol::frame(&mut out, Kind::Hello, &spec.hello);
        let limit = spec.start();
        let deadline = limit.deadline();
        process.send(&out, deadline, limit)?;
        let reply = process.receive(Kind::HelloReply, deadline, limit)?;
        let reply: serde_json::Value = serde_json::from_slice(&reply)
            .map_err(|e| ControllerFault::Protocol(format!("the hello reply is not JSON: {e}")))?;
        let version = reply.get("protocol").and_then(serde_json::Value::as_u64);
        if version != Some(spec.protocol) {
            let why = match spec.protocol {
                protocol::VERSION_PATH => {
                    " on this task: it has a path along the surface (task.motion), which \
                     the observation carries from version 2 on"
                }
                _ => "",
            };
            return Err(ControllerFault::Protocol(format!(
                "the hello reply's protocol is {}, the testbench speaks {}{why}",
                reply.get("protocol").unwrap_or(&serde_json::Value::Null),
                spec.protocol
            )));
        }
        let signal_names = match reply.get("signals") {
            None => Vec::new(),
            Some(v) => signal_names(v)?,
        };
        Ok(Self {
            process,
            signal_names,
        })
    }
}

/// The hello reply's `signals`: a list of distinct, non-empty names.
fn signal_names(v: &serde_json::Value) -> Result<Vec<String>, ControllerFault> {
    let names: Vec<String> = serde_json::from_value(v.clone()).map_err(|_| {
        ControllerFault::Protocol("the hello reply's signals are not a list of names".into())
    })?;
    let bad = |what: String| ControllerFault::Protocol(format!("the hello reply's signals {what}"));
    if let Some(i) = names.iter().position(|n| n.trim().is_empty()) {
        return Err(bad(format!("have an empty name (signal {i})")));
    }
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            return Err(bad(format!("name \"{n}\" twice")));
        }
    }
    Ok(names)
}

/// The user's program as a case's controller.
pub struct External {
    spec: ExternalSpec,
    greeted: Option<Greeted>,
    /// Whether the program may serve another case.
    healthy: bool,
    case: usize,
    model: Option<Arm>,
    inward: Vector3<f64>,
    signal_names: Vec<String>,
    values: Vec<f64>,
    out: Vec<u8>,
    body: Vec<u8>,
    /// When the posted observation's answer is due, until it is read.
    posted: Option<Instant>,
}

impl External {
    /// A controller for `spec`; its program is started (or taken from this thread's idle
    /// ones) when the case resets it.
    pub fn new(spec: ExternalSpec) -> Self {
        Self {
            spec,
            greeted: None,
            healthy: false,
            case: 0,
            model: None,
            inward: Vector3::zeros(),
            signal_names: Vec::new(),
            values: Vec::new(),
            out: Vec::new(),
            body: Vec::new(),
            posted: None,
        }
    }

    /// Runs `exchange` on the program; a fault makes it unfit for another case.
    fn with_process<T>(
        &mut self,
        exchange: impl FnOnce(&mut Process, &mut Vec<u8>, &mut Vec<u8>) -> Result<T, ControllerFault>,
    ) -> Result<T, ControllerFault> {
        let g = self
            .greeted
            .as_mut()
            .ok_or_else(ControllerFault::not_reset)?;
        let r = exchange(&mut g.process, &mut self.out, &mut self.body);
        if r.is_err() {
            self.healthy = false;
        }
        r
    }
}

impl Controller for External {
    fn signal_names(&self) -> &[String] {
        &self.signal_names
    }

    fn reset(&mut self, setup: Setup) -> Result<(), ControllerFault> {
        if self.greeted.is_none() {
            self.greeted = Some(Greeted::take(&self.spec)?);
        }
        self.healthy = true;
        self.signal_names = self
            .greeted
            .as_ref()
            .map(|g| g.signal_names.clone())
            .unwrap_or_default();
        let reset = reset_body(&setup);
        self.case = setup.case;
        self.inward = setup.inward.normalize();
        self.model = Some(setup.model);
        let limit = self.spec.start();
        // what the program wrote before this reset (in its hello, or after the last
        // case's end) goes to this case's log
        self.with_process(|p, out, _| send_reset(p, out, &reset, limit))
    }

    /// Sends the observation: the program computes while the other cases' are sent.
    fn post(&mut self, obs: &Observation<'_>) -> Result<(), ControllerFault> {
        let model = self.model.as_ref().ok_or_else(ControllerFault::not_reset)?;
        let v = &mut self.values;
        v.clear();
        observation(model, obs, (&self.inward, self.spec.path()), v);
        let limit = self.spec.step();
        let values = std::mem::take(&mut self.values);
        let r = self.with_process(|p, out, _| {
            out.clear();
            protocol::frame_f64(out, Kind::Observation, &values);
            let deadline = limit.deadline();
            p.check_quiet()?;
            p.send(out, deadline, limit)?;
            Ok(deadline)
        });
        self.values = values;
        self.posted = Some(r?);
        Ok(())
    }

    /// Reads the command for the posted observation (posting it first, if it was not).
    fn update(
        &mut self,
        obs: &Observation<'_>,
        command: &mut [f64],
        signals: &mut [f64],
    ) -> Result<(), ControllerFault> {
        if self.posted.is_none() {
            self.post(obs)?;
        }
        let deadline = self.posted.take().ok_or_else(ControllerFault::not_reset)?;
        let limit = self.spec.step();
        let (n, m) = (command.len(), signals.len());
        let mut reply = std::mem::take(&mut self.values);
        let r = self.with_process(|p, _, body| {
            p.receive_into(Kind::Command, deadline, limit, body)?;
            reply.resize(n + m, 0.0);
            protocol::command(body, &mut reply)?;
            command.copy_from_slice(&reply[..n]);
            signals.copy_from_slice(&reply[n..]);
            Ok(())
        });
        self.values = reply;
        r
    }

    fn end(&mut self, report: &CaseReport) {
        let end = end_body(report);
        let healthy = self.healthy;
        let limit = self.spec.step();
        let sent = self.with_process(|p, out, _| {
            if healthy {
                out.clear();
                protocol::frame(out, Kind::End, &serde_json::to_vec(&end).expect("JSON"));
                let deadline = limit.deadline();
                p.send(out, deadline, limit)?;
            }
            Ok(p.take_stderr())
        });
        if let (Ok(log), Some(dir)) = (sent, &self.spec.log_dir) {
            if !log.is_empty() {
                let path = dir.join(log_name(report.case));
                let _ = crate::io::create_dir(dir)
                    .and_then(|()| crate::io::write_atomic(&path, log.as_bytes()));
            }
        }
    }
}

/// The reset message's body for `setup`.
fn reset_body(setup: &Setup) -> serde_json::Value {
    let a = setup.approach;
    let nominal = setup.nominal;
    let parameters: serde_json::Map<_, _> = (setup.parameters.iter())
        .map(|(name, v)| (name.clone(), json!(v)))
        .collect();
    json!({
        "case": wire_id(setup.case),
        "q0": setup.q0,
        "period": setup.period,
        "inward": setup.inward.normalize().as_slice(),
        "surface_point": setup.surface_point.coords.as_slice(),
        "nominal": {
            "stiffness": nominal.stiffness,
            "damping": nominal.damping,
            "mass": nominal.mass,
        },
        "approach": {"distance": a.distance, "duration": a.duration, "speed": a.speed},
        "contact_threshold": setup.contact_threshold,
        "link_masses": setup.model.joints.iter().map(|j| j.inertia.mass).collect::<Vec<_>>(),
        "parameters": parameters,
    })
}

/// Sends `reset` and waits for the ready frame, within `limit`.
fn send_reset(
    p: &mut Process,
    out: &mut Vec<u8>,
    reset: &serde_json::Value,
    limit: Allowed,
) -> Result<(), ControllerFault> {
    out.clear();
    protocol::frame(out, Kind::Reset, &serde_json::to_vec(reset).expect("JSON"));
    let deadline = limit.deadline();
    p.check_quiet()?;
    p.send(out, deadline, limit)?;
    let ready = p.receive(Kind::Ready, deadline, limit)?;
    if ready.is_empty() {
        Ok(())
    } else {
        Err(ControllerFault::Protocol(
            "the ready frame must be empty".into(),
        ))
    }
}

/// The end message's body for `report`.
fn end_body(report: &CaseReport) -> serde_json::Value {
    let metrics: serde_json::Map<String, serde_json::Value> = report
        .metrics
        .iter()
        .map(|(name, v)| (name.to_string(), json!(v.is_finite().then_some(*v))))
        .collect();
    json!({
        "case": wire_id(report.case),
        "passed": report.failures.is_empty(),
        "failures": report.failures,
        "metrics": metrics,
    })
}

impl Drop for External {
    /// A program that served its case well waits on this thread for the next one.
    fn drop(&mut self) {
        if let (true, Some(g)) = (self.healthy, self.greeted.take()) {
            IDLE.with_borrow_mut(|idle| {
                idle.push(Idle {
                    spec: self.spec.clone(),
                    greeted: g,
                })
            });
        }
    }
}

/// The observation's values ([`observation_layout`]) for `obs`, computed with the
/// controller's `model`: the wrench in tool axes, the tool's pose and twist, the
/// Jacobian and the bias torques `v(q, qd)` a robot's model interface gives; the path's
/// point last when `path`. The sensor's normal force is read along `inward`.
pub(super) fn observation(
    model: &Arm,
    obs: &Observation<'_>,
    (inward, path): (&Vector3<f64>, bool),
    v: &mut Vec<f64>,
) {
    let ToolMotion {
        frames,
        jacobian: j,
        twist,
    } = model.tool_motion(obs.q, obs.qd);
    let pose = frames.world_from_tool;
    let r = pose.rotation.to_rotation_matrix();
    let w = obs.wrench.in_world(inward);
    let f_tool = r.transpose() * Vector3::new(w[0], w[1], w[2]);
    let m_tool = r.transpose() * Vector3::new(w[3], w[4], w[5]);
    let bias = model.bias_at(&frames, obs.qd);
    let reference = obs.reference;
    v.push(obs.time);
    v.extend_from_slice(obs.q);
    v.extend_from_slice(obs.qd);
    v.extend(f_tool.iter().chain(m_tool.iter()));
    v.extend([
        reference.depth,
        reference.speed,
        reference.acceleration,
        reference.force,
        reference.contact.unwrap_or(f64::NAN),
    ]);
    v.extend(pose.translation.vector.iter());
    for row in 0..3 {
        v.extend((0..3).map(|c| r[(row, c)]));
    }
    v.extend(twist.iter());
    for row in 0..6 {
        v.extend((0..j.ncols()).map(|c| j[(row, c)]));
    }
    v.extend(bias.iter());
    if path {
        let p = &reference.path;
        v.extend(p.offset.iter().chain(&p.velocity).chain(&p.acceleration));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signal_names_are_a_list_of_distinct_nonempty_names() {
        let names = |v: serde_json::Value| signal_names(&v).map_err(|e| e.to_string());
        assert_eq!(names(json!(["i", "e"])), Ok(vec!["i".into(), "e".into()]));
        assert_eq!(names(json!([])), Ok(vec![]));
        let twice = names(json!(["i", "e", "i"])).unwrap_err();
        assert!(twice.contains("signals name \"i\" twice"), "{twice}");
        let empty = names(json!(["i", " "])).unwrap_err();
        assert!(empty.contains("an empty name (signal 1)"), "{empty}");
        let not_names = names(json!({"i": 1})).unwrap_err();
        assert!(not_names.contains("not a list of names"), "{not_names}");
    }
}
