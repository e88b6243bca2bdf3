//! A controller exported as an FMI 2.0 co-simulation FMU (Simulink Coder, Dymola,
//! OpenModelica, or C of the user's own): the zip unpacked, its model description
//! checked against the scenario's wiring, one instance per case stepped once per
//! control period (docs/controller.md, "An FMU").
//!
//! An FMU is foreign native code: by default it runs in a host process of its own, the
//! testbench binary in its hidden `fmu-host` mode speaking the lock-step protocol, so that
//! a crash, a hang or an `fmi2Error` fails its case only, as a program's would.
//! `isolated: false` steps it in the testbench's own process instead.

mod binding;
mod description;
mod folder;
pub mod host;
mod library;

pub use binding::{BindError, Binding};
pub use description::{Causality, DescriptionError, ModelDescription, Variable};
pub use library::{Binary, CallError, Instance, LoadError};

use super::{Controller, ControllerFault, Observation, Setup};
use crate::model::Arm;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The platform folder of `binaries/` whose libraries this build can load.
pub const PLATFORM: &str = "linux64";

/// Why an FMU file cannot be used.
#[derive(Clone, Debug, PartialEq)]
pub struct FmuError(pub String);

impl fmt::Display for FmuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// An FMU unpacked into a folder of its own (removed when the last plan holding it
/// goes, or by a later unpack when the process was killed), its model description read
/// and its co-simulation binary found.
#[derive(Debug)]
pub struct Unpacked {
    folder: folder::Folder,
    /// The `.fmu` file.
    pub file: PathBuf,
    /// Its model description.
    pub description: ModelDescription,
    /// Its co-simulation model identifier.
    pub model_identifier: String,
}

impl Unpacked {
    /// Unpacks the FMU at `file` and checks that it can be co-simulated here.
    pub fn open(file: &Path) -> Result<Self, FmuError> {
        let bad = |m: String| FmuError(m);
        let zip = std::fs::File::open(file).map_err(|e| bad(e.to_string()))?;
        let mut archive = zip::ZipArchive::new(zip)
            .map_err(|e| bad(format!("not an FMU: the zip archive cannot be read ({e})")))?;
        let mut xml = String::new();
        archive
            .by_name("modelDescription.xml")
            .map_err(|_| bad("the archive has no modelDescription.xml".into()))?
            .read_to_string(&mut xml)
            .map_err(|e| bad(format!("modelDescription.xml cannot be read: {e}")))?;
        let description = ModelDescription::parse(&xml).map_err(|e| bad(e.to_string()))?;
        let Some(model_identifier) = description.co_simulation.clone() else {
            return Err(bad(
                "it is a model-exchange FMU only: the testbench steps co-simulation FMUs \
                 (export it for co-simulation, with its own solver)"
                    .into(),
            ));
        };
        if description.only_once_per_process {
            return Err(bad(
                "it sets canBeInstantiatedOnlyOncePerProcess: the testbench instantiates \
                 an FMU once per case in flight"
                    .into(),
            ));
        }
        let binary = format!("binaries/{PLATFORM}/{model_identifier}.so");
        if archive.by_name(&binary).is_err() {
            let platforms: std::collections::BTreeSet<String> = (archive.file_names())
                .filter_map(Result::ok)
                .filter_map(|n| {
                    n.strip_prefix("binaries/")?
                        .split('/')
                        .next()
                        .map(String::from)
                })
                .filter(|p| !p.is_empty())
                .collect();
            return Err(bad(format!(
                "it has no binary for this platform ({binary}); it has {}",
                if platforms.is_empty() {
                    "none (a source-only FMU: compile it first)".to_string()
                } else {
                    platforms.into_iter().collect::<Vec<_>>().join(", ")
                }
            )));
        }
        let folder = folder::Folder::new().map_err(|e| bad(format!("cannot unpack: {e}")))?;
        archive
            .extract(folder.path())
            .map_err(|e| bad(format!("cannot unpack: {e}")))?;
        Ok(Self {
            folder,
            file: file.to_path_buf(),
            description,
            model_identifier,
        })
    }

    /// The folder it is unpacked in.
    pub fn folder(&self) -> &Path {
        self.folder.path()
    }

    /// Its shared library for this platform.
    pub fn binary(&self) -> PathBuf {
        (self.folder.path().join("binaries").join(PLATFORM))
            .join(format!("{}.so", self.model_identifier))
    }
}

/// What a case's FMU is made from: where its library is and how it is wired. Written
/// as JSON for a host process.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FmuConfig {
    /// The shared library.
    pub binary: PathBuf,
    /// The unpacked FMU's `resources` folder.
    pub resources: PathBuf,
    /// The model description's guid.
    pub guid: String,
    /// The instance's name (the model's).
    pub name: String,
    /// The wiring.
    pub binding: Binding,
    /// The unpacked FMU, kept while the config lives (in the testbench's process).
    #[serde(skip)]
    pub unpacked: Option<Arc<Unpacked>>,
}

impl FmuConfig {
    /// The config of `fmu` wired by `binding`.
    pub fn new(fmu: Arc<Unpacked>, binding: Binding) -> Self {
        Self {
            binary: fmu.binary(),
            resources: fmu.folder().join("resources"),
            guid: fmu.description.guid.clone(),
            name: fmu.description.model_name.clone(),
            binding,
            unpacked: Some(fmu),
        }
    }

    /// Writes the config beside the unpacked FMU for a host process; its path.
    pub fn write_for_host(&self) -> Result<PathBuf, FmuError> {
        let folder = (self.unpacked.as_ref())
            .ok_or_else(|| FmuError("the FMU is not unpacked here".into()))?
            .folder();
        let path = folder.join("testbench-host.json");
        let json = serde_json::to_vec(self).expect("JSON");
        std::fs::write(&path, json).map_err(|e| FmuError(format!("{}: {e}", path.display())))?;
        Ok(path)
    }
}

/// One FMU instance stepped once per control period: what both the in-process
/// controller and the host process do.
pub struct Stepper {
    config: Arc<FmuConfig>,
    binary: Arc<Binary>,
    instance: Option<Instance>,
    inputs: Vec<f64>,
    outputs: Vec<f64>,
    parameters: Vec<f64>,
    period: f64,
    steps: u64,
}

impl Stepper {
    /// Loads `config`'s library.
    pub fn new(config: Arc<FmuConfig>) -> Result<Self, LoadError> {
        let binary = Binary::load(&config.binary, &config.guid, &config.resources)?;
        Ok(Self {
            binary,
            inputs: vec![0.0; config.binding.inputs.len()],
            outputs: vec![0.0; config.binding.outputs.len()],
            parameters: Vec::new(),
            config,
            instance: None,
            period: 0.0,
            steps: 0,
        })
    }

    /// The names of the outputs beyond the command.
    pub fn signal_names(&self) -> &[String] {
        &self.config.binding.signals
    }

    /// Starts a case stepped every `period` s whose parameters are `case`: the
    /// instance reset (`fmi2Reset`; an FMU that refuses it is freed and instantiated
    /// again, as it is the first time), its parameters set, initialised at time 0.
    pub fn reset(&mut self, period: f64, case: &[(String, f64)]) -> Result<(), CallError> {
        let b = &self.config.binding;
        b.case_values(case, &mut self.parameters)
            .map_err(|_| CallError {
                function: "fmi2SetReal",
                status: "a parameter has no value (the case did not send it)",
            })?;
        if self.instance.as_mut().is_some_and(|i| i.reset().is_err()) {
            self.instance = None;
        }
        if self.instance.is_none() {
            self.instance = Some(Instance::new(&self.binary, &self.config.name)?);
        }
        let i = self.instance.as_mut().expect("instantiated above");
        i.initialise((&b.parameters, &self.parameters))?;
        self.period = period;
        self.steps = 0;
        Ok(())
    }

    /// One control period: the inputs from `observation` (the protocol's vector), one
    /// `fmi2DoStep`, then the outputs: the command, then the signals.
    pub fn step(&mut self, observation: &[f64]) -> Result<&[f64], CallError> {
        let t = self.time();
        let b = &self.config.binding;
        for (u, &k) in self.inputs.iter_mut().zip(&b.sources) {
            *u = observation[k];
        }
        let i = self.instance.as_mut().ok_or(CallError {
            function: "fmi2DoStep",
            status: "no instance (the case was not reset)",
        })?;
        i.set_real(&b.inputs, &self.inputs)?;
        i.do_step(t, self.period)?;
        self.steps += 1;
        i.get_real(&b.outputs, &mut self.outputs)?;
        Ok(&self.outputs)
    }

    /// The FMU's time at the next step, s.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.period
    }
}

/// An FMU stepped in the testbench's own process (`isolated: false`): no process
/// boundary, and no protection from the FMU's crashes.
pub struct InProcess {
    stepper: Stepper,
    model: Option<Arm>,
    inward: Vector3<f64>,
    observation: Vec<f64>,
}

impl InProcess {
    /// A controller for `config`.
    pub fn new(config: Arc<FmuConfig>) -> Result<Self, LoadError> {
        Ok(Self {
            stepper: Stepper::new(config)?,
            model: None,
            inward: Vector3::zeros(),
            observation: Vec::new(),
        })
    }
}

fn fault(e: CallError, t: f64) -> ControllerFault {
    ControllerFault::Fmu(format!("{e} at t = {t} s"))
}

impl Controller for InProcess {
    fn signal_names(&self) -> &[String] {
        self.stepper.signal_names()
    }

    fn reset(&mut self, setup: Setup) -> Result<(), ControllerFault> {
        self.inward = setup.inward.normalize();
        self.stepper
            .reset(setup.period, &setup.parameters)
            .map_err(|e| fault(e, 0.0))?;
        self.model = Some(setup.model);
        Ok(())
    }

    fn update(
        &mut self,
        obs: &Observation<'_>,
        command: &mut [f64],
        signals: &mut [f64],
    ) -> Result<(), ControllerFault> {
        let model = self.model.as_ref().ok_or_else(ControllerFault::not_reset)?;
        self.observation.clear();
        super::external::observation(model, obs, (&self.inward, false), &mut self.observation);
        let t = self.stepper.time();
        let out = self
            .stepper
            .step(&self.observation)
            .map_err(|e| fault(e, t))?;
        let (n, m) = (command.len(), signals.len());
        if let Some((index, &value)) = out.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ControllerFault::NonFinite { index, value });
        }
        command.copy_from_slice(&out[..n]);
        signals.copy_from_slice(&out[n..n + m]);
        Ok(())
    }
}

/// An in-process FMU whose library did not load: every case it is given fails with the
/// reason.
pub struct Unloadable(pub String);

impl Controller for Unloadable {
    fn reset(&mut self, _setup: Setup) -> Result<(), ControllerFault> {
        Err(ControllerFault::Fmu(self.0.clone()))
    }

    fn update(
        &mut self,
        _obs: &Observation<'_>,
        _command: &mut [f64],
        _signals: &mut [f64],
    ) -> Result<(), ControllerFault> {
        Err(ControllerFault::Fmu(self.0.clone()))
    }
}
