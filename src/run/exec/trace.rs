//! A case's trace: one row per physics step, kept for the trace CSV and the recording,
//! and handed to live observers piece by piece while the case simulates.

/// One sample of a case's trace (written by `--traces`, recorded for the viewer).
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
    /// The whole contact force the tool applies to the environment, world axes, N: the
    /// normal part `f_s` and the tangential part friction makes.
    pub contact_force: [f64; 3],
    /// How far the tool has moved along the task's path from its start, m (0 without a
    /// path).
    pub s: f64,
    /// How far along the path its point is at this instant, m.
    pub s_d: f64,
    /// The tool's distance from the path's point in the tangent plane, m.
    pub path_error: f64,
    /// The friction force on the tool, N.
    pub friction: f64,
}

/// A case's trace, kept for the trace CSV or the recording.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CaseTrace {
    /// One row per physics step.
    pub rows: Vec<TraceRow>,
    /// The joint angles of every row, row after row (`dof` values each).
    pub joints: Vec<f64>,
    /// The names of the controller's extra signals.
    pub signal_names: Vec<String>,
    /// Their values at every row, row after row (one per name each).
    pub signals: Vec<f64>,
}

/// A run of consecutive rows of a case's trace, as it reaches a live observer.
#[derive(Clone, Copy, Debug)]
pub struct TracePiece<'a> {
    /// The index in the whole trace of the piece's first row.
    pub first_row: usize,
    /// The rows.
    pub rows: &'a [TraceRow],
    /// Their joint angles, row after row (`dof` values each).
    pub joints: &'a [f64],
    /// The names of the controller's extra signals.
    pub signal_names: &'a [String],
    /// Their values, row after row (one per name each).
    pub signals: &'a [f64],
}

impl TracePiece<'_> {
    /// The number of joint angles per row.
    pub fn dof(&self) -> usize {
        self.joints.len() / self.rows.len().max(1)
    }
}

thread_local! {
    /// The buffers of the last trace given back on this thread, for the next case: on a
    /// long run, fresh pages for every case's trace cost more than the copying they hold.
    static SPARE: std::cell::RefCell<CaseTrace> = std::cell::RefCell::default();
}

impl CaseTrace {
    /// An empty trace with room for `rows` rows of `dof` joint angles, in the buffers this
    /// thread was last given back ([`CaseTrace::recycle`]) when there are any.
    pub fn with_capacity(rows: usize, dof: usize) -> Self {
        let mut t = SPARE.take();
        t.rows.clear();
        t.joints.clear();
        t.signals.clear();
        t.signal_names.clear();
        t.rows.reserve(rows);
        t.joints.reserve(rows * dof);
        t
    }

    /// Gives the trace's buffers back for the next case on this thread.
    pub fn recycle(self) {
        SPARE.set(self);
    }

    /// The number of joint angles per row.
    pub fn dof(&self) -> usize {
        self.joints.len() / self.rows.len().max(1)
    }

    /// The whole trace as one piece.
    pub fn piece(&self) -> TracePiece<'_> {
        TracePiece {
            first_row: 0,
            rows: &self.rows,
            joints: &self.joints,
            signal_names: &self.signal_names,
            signals: &self.signals,
        }
    }

    /// Every `every`-th row (the first included) and its joint angles.
    pub fn decimated(&self, every: usize) -> Self {
        let every = every.max(1);
        let dof = self.dof();
        Self {
            rows: self.rows.iter().step_by(every).copied().collect(),
            joints: self
                .joints
                .chunks(dof.max(1))
                .step_by(every)
                .flatten()
                .copied()
                .collect(),
            signal_names: self.signal_names.clone(),
            signals: self
                .signals
                .chunks(self.signal_names.len().max(1))
                .step_by(every)
                .flatten()
                .copied()
                .collect(),
        }
    }
}
