//! The batched protocol (`External(batch: true, ...)`): one program serves every case of
//! a worker's shared world. Each period the cases' observations go out in one frame, case
//! ids first, and one command frame answers them all; resets and ends still come one
//! case at a time, naming the case. A program that misbehaves fails every case of the
//! batch it was answering, and the world's next cases get a fresh program.

use super::process::Allowed;
use super::protocol::{self, Kind};
use super::{end_body, observation, reset_body, send_reset, ExternalSpec, Greeted};
use crate::control::{CaseReport, Controller, ControllerFault, Observation, Setup};
use crate::model::Arm;
use nalgebra::Vector3;
use std::cell::RefCell;
use std::sync::{Arc, Mutex, MutexGuard};

/// A batched program and the period's exchange in progress.
struct Shared {
    spec: ExternalSpec,
    greeted: Greeted,
    /// Whether it may serve more cases: false once an exchange failed.
    healthy: bool,
    /// The cases posted this period, in order, and their observations one after another.
    posted: Vec<usize>,
    observations: Vec<f64>,
    /// The period's answers: each posted case's command and signals, or the fault.
    answers: Vec<(usize, Result<Vec<f64>, ControllerFault>)>,
    frame: Vec<f64>,
    reply: Vec<f64>,
    out: Vec<u8>,
    body: Vec<u8>,
}

impl Shared {
    /// Sends the posted observations in one frame and splits the one command frame that
    /// answers them into each case's answer; a fault is every posted case's.
    fn exchange(&mut self, values_per_case: usize) {
        let limit = self.spec.step();
        let cases = std::mem::take(&mut self.posted);
        self.frame.clear();
        self.frame.push(cases.len() as f64);
        self.frame
            .extend(cases.iter().map(|&c| super::wire_id(c) as f64));
        self.frame.append(&mut self.observations);
        self.reply.resize(cases.len() * values_per_case, 0.0);
        let (frame, reply, out, body) =
            (&self.frame, &mut self.reply, &mut self.out, &mut self.body);
        let r = (|| {
            let p = &mut self.greeted.process;
            out.clear();
            protocol::frame_f64(out, Kind::Observation, frame);
            let deadline = limit.deadline();
            p.check_quiet()?;
            p.send(out, deadline, limit)?;
            p.receive_into(Kind::Command, deadline, limit, body)?;
            protocol::command(body, reply)
        })();
        self.answers.clear();
        match r {
            Ok(()) => {
                let each = reply.chunks_exact(values_per_case.max(1));
                self.answers
                    .extend(cases.iter().zip(each).map(|(&c, v)| (c, Ok(v.to_vec()))));
            }
            Err(fault) => {
                self.healthy = false;
                self.answers
                    .extend(cases.iter().map(|&c| (c, Err(fault.clone()))));
            }
        }
    }
}

thread_local! {
    /// This thread's batched programs, one per spec they serve.
    static BATCHES: RefCell<Vec<Arc<Mutex<Shared>>>> = const { RefCell::new(Vec::new()) };
}

/// Ends this thread's batched programs (with its other programs, at the end of a run).
pub(super) fn end_batches() {
    drop(BATCHES.take());
}

fn lock(shared: &Mutex<Shared>) -> MutexGuard<'_, Shared> {
    shared.lock().unwrap_or_else(|p| p.into_inner())
}

/// This thread's healthy program for `spec`, or a new one greeted.
fn program_for(spec: &ExternalSpec) -> Result<Arc<Mutex<Shared>>, ControllerFault> {
    let kept = BATCHES.with_borrow_mut(|b| {
        b.retain(|s| lock(s).healthy);
        b.iter().find(|s| lock(s).spec.serves_as(spec)).cloned()
    });
    if let Some(s) = kept {
        return Ok(s);
    }
    let shared = Arc::new(Mutex::new(Shared {
        spec: spec.clone(),
        greeted: Greeted::take(spec)?,
        healthy: true,
        posted: Vec::new(),
        observations: Vec::new(),
        answers: Vec::new(),
        frame: Vec::new(),
        reply: Vec::new(),
        out: Vec::new(),
        body: Vec::new(),
    }));
    BATCHES.with_borrow_mut(|b| b.push(Arc::clone(&shared)));
    Ok(shared)
}

/// One case of a batched program.
pub struct Batched {
    spec: ExternalSpec,
    shared: Option<Arc<Mutex<Shared>>>,
    case: usize,
    model: Option<Arm>,
    inward: Vector3<f64>,
    signal_names: Vec<String>,
    values: Vec<f64>,
}

impl Batched {
    /// A case of the batched program `spec` starts (or this thread's, when it has one).
    pub fn new(spec: ExternalSpec) -> Self {
        Self {
            spec,
            shared: None,
            case: 0,
            model: None,
            inward: Vector3::zeros(),
            signal_names: Vec::new(),
            values: Vec::new(),
        }
    }

    fn shared(&self) -> Result<&Arc<Mutex<Shared>>, ControllerFault> {
        self.shared.as_ref().ok_or_else(ControllerFault::not_reset)
    }
}

impl Controller for Batched {
    fn signal_names(&self) -> &[String] {
        &self.signal_names
    }

    fn reset(&mut self, setup: Setup) -> Result<(), ControllerFault> {
        let shared = program_for(&self.spec)?;
        let reset = reset_body(&setup);
        self.case = setup.case;
        self.inward = setup.inward.normalize();
        self.model = Some(setup.model);
        let mut s = lock(&shared);
        self.signal_names = s.greeted.signal_names.clone();
        let limit: Allowed = s.spec.start();
        let Shared { greeted, out, .. } = &mut *s;
        let r = send_reset(&mut greeted.process, out, &reset, limit);
        if r.is_err() {
            s.healthy = false;
        }
        drop(s);
        self.shared = Some(shared);
        r
    }

    /// Adds the case's observation to the period's frame; the first command asked for
    /// sends it.
    fn post(&mut self, obs: &Observation<'_>) -> Result<(), ControllerFault> {
        let model = self.model.as_ref().ok_or_else(ControllerFault::not_reset)?;
        self.values.clear();
        observation(
            model,
            obs,
            (&self.inward, self.spec.path()),
            &mut self.values,
        );
        let mut s = lock(self.shared()?);
        s.posted.push(self.case);
        s.observations.extend_from_slice(&self.values);
        Ok(())
    }

    fn update(
        &mut self,
        obs: &Observation<'_>,
        command: &mut [f64],
        signals: &mut [f64],
    ) -> Result<(), ControllerFault> {
        let shared = Arc::clone(self.shared()?);
        let in_frame = {
            let s = lock(&shared);
            s.posted.contains(&self.case) || s.answers.iter().any(|(c, _)| *c == self.case)
        };
        if !in_frame {
            self.post(obs)?;
        }
        let mut s = lock(&shared);
        if !s.answers.iter().any(|(c, _)| *c == self.case) {
            s.exchange(command.len() + signals.len());
        }
        let i = (s.answers.iter().position(|(c, _)| *c == self.case))
            .ok_or_else(|| ControllerFault::Protocol("no answer for the case".into()))?;
        let answer = s.answers.swap_remove(i).1?;
        let (n, m) = (command.len(), signals.len());
        command.copy_from_slice(&answer[..n]);
        signals.copy_from_slice(&answer[n..n + m]);
        Ok(())
    }

    fn end(&mut self, report: &CaseReport) {
        let Some(shared) = self.shared.take() else {
            return;
        };
        let mut s = lock(&shared);
        let limit = s.spec.step();
        if s.healthy {
            let end = end_body(report);
            let Shared { greeted, out, .. } = &mut *s;
            out.clear();
            protocol::frame(out, Kind::End, &serde_json::to_vec(&end).expect("JSON"));
            if greeted.process.send(out, limit.deadline(), limit).is_err() {
                s.healthy = false;
            }
        }
        let log = s.greeted.process.take_stderr();
        if let (false, Some(dir)) = (log.is_empty(), &s.spec.log_dir) {
            let path = dir.join(super::log_name(report.case));
            let _ = crate::io::create_dir(dir)
                .and_then(|()| crate::io::write_atomic(&path, log.as_bytes()));
        }
    }
}
