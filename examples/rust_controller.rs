//! A controller written in Rust against the library: the integral force controller of
//! `examples/controllers/force_pi.py`, ported line for line, in a binary with testbench's
//! own command line (`testbench::cli::main_with`): every scenario it runs, checks or
//! benches has this controller in place of the scenario's, judged the same way.
//!
//! `cargo run --release --example rust_controller -- run scenarios/python_force_pi.ron`
//! runs the Python example's scenario with it, writing the same output files as
//! `testbench run`. `tests/controller.rs` checks that it and the Python program over the
//! protocol give the same metrics: the protocol's observation carries what the library's
//! model computes.

use nalgebra::{Matrix3, Vector3, Vector6};
use std::path::Path;
use std::process::ExitCode;
use std::sync::Arc;
use testbench::control::{Controller, ControllerFault, ControllerKind, Custom, Observation, Setup};
use testbench::model::{Arm, ToolMotion};
use testbench::run::Plan;

/// testbench's allocator (Rapier allocates and frees its solver buffers every step).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The pose's spring and damper: N/m, N s/m, N m/rad, N m s/rad.
const K: f64 = 2000.0;
const D: f64 = 60.0;
const KR: f64 = 50.0;
const DR: f64 = 5.0;
/// Along the normal in contact: integral gain, 1/s, and damping, N s/m.
const KI: f64 = 4.0;
const DN: f64 = 60.0;

/// An integral force controller on the torque interface: the tool's pose held by a
/// Cartesian spring and damper (Jacobian transpose), the approach followed until the
/// testbench declares contact, then the force along the normal driven to `f_d` by
/// feed-forward plus integral action.
pub struct ForcePi {
    signal_names: Vec<String>,
    case: Option<Running>,
}

struct Running {
    model: Arm,
    n: Vector3<f64>,
    dt: f64,
    integral: f64,
    start: Option<(Vector3<f64>, Matrix3<f64>)>,
}

impl ForcePi {
    /// A controller to be reset before its first case.
    pub fn new() -> Self {
        Self {
            signal_names: vec!["integral".to_string()],
            case: None,
        }
    }
}

impl Default for ForcePi {
    fn default() -> Self {
        Self::new()
    }
}

impl Controller for ForcePi {
    fn signal_names(&self) -> &[String] {
        &self.signal_names
    }

    fn reset(&mut self, setup: Setup) -> Result<(), ControllerFault> {
        self.case = Some(Running {
            model: setup.model,
            n: setup.inward,
            dt: setup.period,
            integral: 0.0,
            start: None,
        });
        Ok(())
    }

    fn update(
        &mut self,
        obs: &Observation<'_>,
        command: &mut [f64],
        signals: &mut [f64],
    ) -> Result<(), ControllerFault> {
        let run = self.case.as_mut().ok_or_else(ControllerFault::not_reset)?;
        let ToolMotion {
            frames,
            jacobian: j,
            twist,
        } = run.model.tool_motion(obs.q, obs.qd);
        let pose = frames.world_from_tool;
        let (p, r) = (
            pose.translation.vector,
            *pose.rotation.to_rotation_matrix().matrix(),
        );
        let (v, w) = (twist.fixed_rows::<3>(0), twist.fixed_rows::<3>(3));
        let n = run.n;
        let (p0, r0) = *run.start.get_or_insert((p, r));
        let reference = obs.reference;
        let target = p0 + n * reference.depth;
        let mut f = (target - p) * K - v * D;
        if reference.contact.is_some() {
            let f_s = obs.wrench.in_world(&n).fixed_rows::<3>(0).dot(&n);
            run.integral += KI * (reference.force - f_s) * run.dt;
            let push = reference.force + run.integral - DN * v.dot(&n);
            f += n * (push - f.dot(&n)); // force, not spring, along n
        }
        // the small rotation that turns the tool to its start: 0.5 sum_k r_k x r0_k
        let e = (0..3).fold(Vector3::zeros(), |e, k| {
            e + r.column(k).cross(&r0.column(k)) * 0.5
        });
        let m = e * KR - w * DR;
        let wrench = Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
        let tau = run.model.bias_at(&frames, obs.qd) + j.transpose() * wrench;
        command.copy_from_slice(tau.as_slice());
        signals[0] = run.integral;
        Ok(())
    }
}

/// This controller, for every case.
pub fn controller() -> Custom {
    Custom {
        name: "ForcePi, Rust".to_string(),
        make: Arc::new(|| Box::new(ForcePi::new())),
    }
}

/// The Python example's scenario with this controller in every case.
pub fn plan() -> Plan {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/python_force_pi.ron");
    let plan =
        Plan::new(testbench::scenario::load(&path).expect("a bundled scenario")).expect("it plans");
    plan.with_controller(ControllerKind::Custom(controller()))
}

fn main() -> ExitCode {
    testbench::cli::main_with(controller())
}
