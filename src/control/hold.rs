//! The command interface's timing: a controller's command is taken once per control
//! period and held over the physics steps between (a zero-order hold, as a robot's servo
//! interface holds its last target), optionally applied one control period late.

/// Holds the latest command between control instants.
#[derive(Clone, Debug)]
pub struct CommandHold {
    period_steps: usize,
    delay: bool,
    step: usize,
    held: Vec<f64>,
    queued: Vec<f64>,
    primed: bool,
    fresh: Vec<f64>,
}

impl CommandHold {
    /// A hold of `n` values, zero until the first command, taking a command every
    /// `period_steps` physics steps; with `delay`, each command is applied from the next
    /// control instant on.
    pub fn new(n: usize, period_steps: usize, delay: bool) -> Self {
        Self {
            period_steps: period_steps.max(1),
            delay,
            step: 0,
            held: vec![0.0; n],
            queued: vec![0.0; n],
            primed: false,
            fresh: vec![0.0; n],
        }
    }

    /// Whether the coming physics step starts a control period.
    pub fn due(&self) -> bool {
        self.step.is_multiple_of(self.period_steps)
    }

    /// The buffer the controller writes this instant's command into.
    pub fn fresh(&mut self) -> &mut [f64] {
        &mut self.fresh
    }

    /// Takes the command written into [`Self::fresh`].
    pub fn take(&mut self) {
        if !self.delay {
            std::mem::swap(&mut self.held, &mut self.fresh);
        } else if self.primed {
            std::mem::swap(&mut self.held, &mut self.queued);
            std::mem::swap(&mut self.queued, &mut self.fresh);
        } else {
            self.queued.copy_from_slice(&self.fresh);
            self.primed = true;
        }
    }

    /// Moves on to the next physics step.
    pub fn advance(&mut self) {
        self.step += 1;
    }

    /// The command applied over the current physics step.
    pub fn held(&self) -> &[f64] {
        &self.held
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The commands applied over `steps` physics steps when instant `k` commands `k + 1`.
    fn applied(period: usize, delay: bool, steps: usize) -> Vec<f64> {
        let mut h = CommandHold::new(1, period, delay);
        let mut k = 0.0;
        (0..steps)
            .map(|_| {
                if h.due() {
                    k += 1.0;
                    h.fresh()[0] = k;
                    h.take();
                }
                let applied = h.held()[0];
                h.advance();
                applied
            })
            .collect()
    }

    #[test]
    fn holds_each_command_for_a_control_period() {
        assert_eq!(applied(3, false, 7), [1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 3.0]);
    }

    #[test]
    fn a_delayed_command_applies_one_period_late() {
        assert_eq!(applied(2, true, 7), [0.0, 0.0, 1.0, 1.0, 2.0, 2.0, 3.0]);
    }
}
