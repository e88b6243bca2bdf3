//! A case's controller in the loop: at each control instant the testbench's references
//! ([`TaskReference`]) and the sensed wrench make the [`Observation`], the controller is
//! handed it ([`ClosedLoop::post`]) and answers with a command ([`ClosedLoop::step`]), and
//! the [`CommandHold`] applies it over the physics steps to the next instant.

use crate::control::{
    CaseReport, CommandHold, Controller, ControllerFault, Observation, Reference, SensedWrench,
    Setup, TaskReference,
};
use crate::sim::Measurement;
use nalgebra::Vector3;

/// A controller, its references and its command hold.
pub struct ClosedLoop {
    controller: Box<dyn Controller>,
    /// The case's setup, until the controller is reset with it.
    setup: Option<Setup>,
    reference: TaskReference,
    hold: CommandHold,
    /// The nominal inward normal the sensor's normal force is read along.
    inward: Vector3<f64>,
    /// Factor on the sensor's reading (`1 + gain error`).
    force_gain: f64,
    /// The references at the last control instant.
    now: Reference,
    /// The sensor's reading at the last control instant, N.
    reading: f64,
    /// The controller's extra signals at the last control instant.
    signals: Vec<f64>,
    /// Whether this control instant's observation was posted.
    posted: bool,
}

impl ClosedLoop {
    /// `controller` in the loop with `reference`, reset with `setup` at the first step,
    /// its commands held by `hold`; the sensor's reading along `inward` is scaled by
    /// `force_gain`.
    pub fn new(
        controller: Box<dyn Controller>,
        setup: Setup,
        reference: TaskReference,
        hold: CommandHold,
        inward: Vector3<f64>,
        force_gain: f64,
    ) -> Self {
        Self {
            controller,
            setup: Some(setup),
            reference,
            hold,
            inward,
            force_gain,
            now: Reference::default(),
            reading: 0.0,
            signals: Vec::new(),
            posted: false,
        }
    }

    /// Readies the physics step after measurement `m`: at a control instant the
    /// references move on and the controller is handed its observation (reset first, at
    /// the case's first instant), ahead of [`Self::step`]. The cases of a shared world all
    /// post before any steps, so that controllers in other processes compute at once.
    pub fn post(&mut self, m: &Measurement) -> Result<(), ControllerFault> {
        if let Some(setup) = self.setup.take() {
            self.controller.reset(setup)?;
            self.signals = vec![0.0; self.controller.signal_names().len()];
        }
        if self.hold.due() && !self.posted {
            self.reading = self.force_gain * m.sensed_force;
            self.now = self.reference.update(m.time, self.reading);
            self.posted = true;
            let obs = self.observation(m);
            self.controller.post(&obs)?;
        }
        Ok(())
    }

    /// Moves the loop on by one physics step after measurement `m`: at a control instant
    /// the controller answers its observation ([`Self::post`] first, if it was not).
    /// [`Self::held`] is then the command for the step.
    pub fn step(&mut self, m: &Measurement) -> Result<(), ControllerFault> {
        self.post(m)?;
        if self.hold.due() {
            self.posted = false;
            let obs = self.observation(m);
            self.controller
                .update(&obs, self.hold.fresh(), &mut self.signals)?;
            self.hold.take();
        }
        self.hold.advance();
        Ok(())
    }

    /// What the controller sees of measurement `m` at this control instant.
    fn observation<'m>(&self, m: &'m Measurement) -> Observation<'m> {
        let w = &m.wrench_in_world;
        let f = Vector3::new(w[0], w[1], w[2]);
        Observation {
            time: m.time,
            q: &m.q,
            qd: &m.qd,
            wrench: SensedWrench {
                normal: self.reading,
                tangential: f - self.inward * f.dot(&self.inward),
                moment: Vector3::new(w[3], w[4], w[5]),
            },
            reference: self.now,
        }
    }

    /// The command for the current physics step.
    pub fn held(&self) -> &[f64] {
        self.hold.held()
    }

    /// The references at the last control instant.
    pub fn reference(&self) -> &Reference {
        &self.now
    }

    /// The sensor's reading at the last control instant less its free-space tare, N.
    pub fn tared_reading(&self) -> f64 {
        self.reading - self.reference.tare()
    }

    /// The sensor's free-space tare, N.
    pub fn tare(&self) -> f64 {
        self.reference.tare()
    }

    /// The controller's extra signals at the last control instant.
    pub fn signals(&self) -> &[f64] {
        &self.signals
    }

    /// The names of the controller's extra signals.
    pub fn signal_names(&self) -> &[String] {
        self.controller.signal_names()
    }

    /// Tells the controller how its case ended (a controller that was never reset is
    /// told nothing).
    pub fn end(&mut self, report: &CaseReport) {
        if self.setup.is_none() {
            self.controller.end(report);
        }
    }
}
