//! The controller a plan's cases run, and the loop the linear theory models of it: the
//! paper's (its force loop, the theory and the design), the admittance controller's along
//! the surface normal, or none.

use super::admittance::AdmittanceModel;
use super::design::{paper_loop, PaperLoop};
use super::field::{at, at_entry};
use super::params::CaseParams;
use super::rates::Rates;
use crate::control::external::{observation_layout, ExternalSpec};
use crate::control::fmu::{Binding, FmuConfig, InProcess, Unloadable, Unpacked};
use crate::control::{
    AdmittanceConfig, ControllerKind, Custom, ImpedanceConfig, TargetDynamicsConfig,
};
use crate::robust::Environment;
use crate::scenario::{ControllerSpec, FmuControllerSpec, Loaded, ScenarioError};
use nalgebra::{Point3, Vector3};
use std::sync::Arc;

/// The loop the linear theory models, which predicts each case and judges its
/// environment.
#[derive(Clone)]
pub enum Loop {
    /// The paper's loop: the theory of the force loop the controller runs, and the design
    /// when `H` was synthesised.
    Paper(Box<PaperLoop>),
    /// An admittance controller's loop along the normal, on the position interface.
    Admittance(AdmittanceModel),
    /// A loop the theory does not model: the impedance controller, an admittance
    /// controller on another interface, a program, a library controller.
    Opaque,
}

/// The controller of the scenario's spec, and its loop. `nominal` is the design's
/// environment, `centre` the parameters at the centre of their ranges, `outward` the
/// surface's outward normal and `touch` the tool's point that touches first at `q0`.
pub(super) fn controller(
    loaded: &Loaded,
    (rates, nominal): (Rates, Environment),
    centre: &CaseParams,
    (outward, touch): (&Vector3<f64>, &Point3<f64>),
) -> Result<(ControllerKind, Loop), ScenarioError> {
    let s = &loaded.scenario;
    Ok(match &s.controller {
        ControllerSpec::TargetDynamics(td) => {
            // the arm's apparent mass along the normal at the start pose
            let arm_mass = loaded.arm.apparent_mass(&s.arm.q0, touch, &-outward);
            let (control, paper) = paper_loop(loaded, td, (nominal, arm_mass), rates, centre)?;
            let config = TargetDynamicsConfig {
                control,
                posture: td.posture,
            };
            (
                ControllerKind::TargetDynamics(config),
                Loop::Paper(Box::new(paper)),
            )
        }
        ControllerSpec::CartesianImpedance(c) => {
            let damping =
                |d: Option<crate::scenario::Positive>, k: f64| d.map_or(2.0 * k.sqrt(), |d| d.0);
            let k_ns = c.nullspace_stiffness.0;
            let cfg = ImpedanceConfig {
                translational_stiffness: c.translational_stiffness.0,
                rotational_stiffness: c.rotational_stiffness.0,
                translational_damping: damping(
                    c.translational_damping,
                    c.translational_stiffness.0,
                ),
                rotational_damping: damping(c.rotational_damping, c.rotational_stiffness.0),
                force_feedforward: c.force_feedforward,
                nullspace: (k_ns, 2.0 * k_ns.sqrt()),
            };
            (ControllerKind::Impedance(cfg), Loop::Opaque)
        }
        ControllerSpec::Admittance(a) => {
            // six values each: checked at load
            let six = |v: &[f64]| std::array::from_fn(|i| v[i]);
            let cfg = AdmittanceConfig {
                mass: six(&a.mass),
                damping_ratio: six(&a.damping_ratio),
                stiffness: six(&a.stiffness),
                selected_axes: std::array::from_fn(|i| a.selected_axes[i]),
                joint_damping: a.joint_damping,
                filter_coefficient: a.filter_coefficient,
                alpha: a.alpha,
            };
            let model = AdmittanceModel::new(
                &cfg,
                s.arm.interface,
                &loaded.arm,
                &s.arm.q0,
                outward,
                s.environment.surface.gap.0,
            );
            let law = model.map_or(Loop::Opaque, Loop::Admittance);
            (ControllerKind::Admittance(cfg), law)
        }
        ControllerSpec::External(ext) => {
            if let Some(why) = ext
                .command
                .first()
                .and_then(|p| unrunnable(p, &loaded.folder()))
            {
                return Err(at(loaded, "controller.command", why));
            }
            let timeouts = (ext.step_timeout.0, ext.start_timeout.0);
            let spec = program(loaded, ext.command.clone(), timeouts, rates);
            let spec = if ext.batch { spec.batched() } else { spec };
            (ControllerKind::External(spec), Loop::Opaque)
        }
        ControllerSpec::Fmu(f) => (fmu(loaded, f, rates)?, Loop::Opaque),
    })
}

/// An FMU unpacked and wired by the scenario, in a host process of its own (an
/// external program: the testbench binary in `fmu-host` mode) or in process.
fn fmu(
    loaded: &Loaded,
    f: &FmuControllerSpec,
    rates: Rates,
) -> Result<ControllerKind, ScenarioError> {
    let dir = loaded.folder();
    let file = dir.join(&f.path);
    let named = |e: &dyn std::fmt::Display| format!("{}: {e}", file.display());
    let unpacked = Unpacked::open(&file).map_err(|e| at(loaded, "controller.path", named(&e)))?;
    let dof = loaded.arm.dof();
    // their values come with each case (Setup::parameters), the fixed ones among them
    let parameters: Vec<String> = f.parameters.keys().cloned().collect();
    let wiring = (&f.inputs, f.outputs.as_slice(), parameters.as_slice());
    let binding = Binding::new(
        &unpacked.description,
        wiring,
        &observation_layout(dof, false),
        dof,
    )
    .map_err(|e| {
        let (field, message) = (format!("controller.{}", e.field), named(&e.message));
        match &e.key {
            Some(key) => at_entry(loaded, &field, key, message),
            None => at(loaded, &field, message),
        }
    })?;
    let unpacked = Arc::new(unpacked);
    let config = FmuConfig::new(Arc::clone(&unpacked), binding);
    if !f.isolated {
        let config = Arc::new(config);
        return Ok(ControllerKind::Custom(Custom {
            name: format!("FMU: {}", file.display()),
            make: Arc::new(move || match InProcess::new(Arc::clone(&config)) {
                Ok(c) => Box::new(c),
                Err(e) => Box::new(Unloadable(e.to_string())),
            }),
        }));
    }
    let host = config
        .write_for_host()
        .map_err(|e| at(loaded, "controller.path", named(&e)))?;
    let exe = std::env::current_exe().map_err(|e| {
        at(
            loaded,
            "controller.isolated",
            format!("the FMU host (this program): {e}"),
        )
    })?;
    let command = vec![
        exe.display().to_string(),
        "fmu-host".to_string(),
        host.display().to_string(),
    ];
    let mut spec = program(
        loaded,
        command,
        (f.step_timeout.0, f.start_timeout.0),
        rates,
    );
    spec.fmu = Some(unpacked);
    Ok(ControllerKind::External(spec))
}

/// Why `program`, started from folder `dir` (a path with a `/` from there, a bare name
/// from `PATH`), cannot run: not found, or not an executable file.
fn unrunnable(program: &str, dir: &std::path::Path) -> Option<String> {
    use std::os::unix::fs::PermissionsExt;
    let runs = |p: &std::path::Path| {
        std::fs::metadata(p).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    };
    if program.contains('/') {
        let path = dir.join(program);
        return match std::fs::metadata(&path) {
            Err(_) => Some(format!("'{program}': no such file at {}", path.display())),
            Ok(_) if !runs(&path) => Some(format!(
                "'{program}': {} is not an executable file (chmod +x, or name its interpreter first)",
                path.display()
            )),
            Ok(_) => None,
        };
    }
    let path = std::env::var_os("PATH").unwrap_or_default();
    match std::env::split_paths(&path).any(|d| runs(&d.join(program))) {
        true => None,
        false => Some(format!("'{program}': not found on PATH")),
    }
}

/// The spec of a controller program `command`, started in the scenario's folder, with
/// its step and start timeouts.
fn program(
    loaded: &Loaded,
    command: Vec<String>,
    timeouts: (f64, f64),
    rates: Rates,
) -> ExternalSpec {
    let s = &loaded.scenario;
    let dir = loaded.folder();
    let urdf = dir.join(&s.arm.urdf);
    let spec = ExternalSpec::new(
        command,
        dir,
        timeouts,
        &loaded.arm,
        &urdf,
        rates.period(),
        s.arm.interface,
    );
    match &s.task.motion {
        Some(_) => spec.with_path(),
        None => spec,
    }
}
