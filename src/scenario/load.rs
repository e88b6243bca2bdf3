//! Reading a scenario: RON parsing with the field path and position of any error, then
//! the checks that involve several fields or other files.

use super::bare;
use super::inputs::{self, inputs_hash, Input};
use super::Scenario;
use super::{expect_number, InvalidValue};
use crate::model::{Arm, ModelError};
use crate::sim::{check_surface, Sign, SimError};
use std::fmt;
use std::path::{Path, PathBuf};

/// An error in a scenario: where and what.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioError {
    /// The scenario file.
    pub file: String,
    /// 1-based line and column, when known.
    pub position: Option<(usize, usize)>,
    /// The field path, e.g. `environment.stiffness.LogUniform.0`.
    pub path: String,
    /// What is wrong and what was expected.
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some((l, c)) = self.position {
            write!(f, ":{l}:{c}")?;
        }
        if !self.path.is_empty() {
            write!(f, ": {}", self.path)?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for ScenarioError {}

/// A scenario with the files it names read.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The parsed scenario.
    pub scenario: Scenario,
    /// The file it came from.
    pub path: PathBuf,
    /// Its text.
    pub text: String,
    /// The arm, from the URDF.
    pub arm: Arm,
    /// The files the run's numbers depend on, the scenario first, with their hashes.
    pub inputs: Vec<Input>,
}

impl Loaded {
    /// The hash of [`Self::inputs`] together: what identifies a run's inputs.
    pub fn content_hash(&self) -> String {
        inputs_hash(&self.inputs)
    }

    /// The folder the scenario's relative paths resolve from: its `folder` field, from
    /// the file's own folder.
    pub fn folder(&self) -> PathBuf {
        folder(&self.scenario, &self.path)
    }
}

/// The folder `s`'s relative paths resolve from, for the file at `path`.
fn folder(s: &Scenario, path: &Path) -> PathBuf {
    let own = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    match &s.folder {
        Some(f) => own.join(f),
        None => own.to_path_buf(),
    }
}

/// `did you mean 'x'?` for the closest candidate, if it is close.
fn suggestion(found: &str, expected: &[&str]) -> String {
    expected
        .iter()
        .map(|e| (strsim::levenshtein(found, e), e))
        .filter(|(d, e)| *d <= 2.max(e.len() / 3))
        .min()
        .map_or(String::new(), |(_, e)| format!(" (did you mean '{e}'?)"))
}

fn ron_message(code: &ron::Error) -> String {
    match code {
        ron::Error::NoSuchStructField {
            expected, found, ..
        } => format!(
            "unknown field '{found}'{}; expected one of: {}",
            suggestion(found, expected),
            expected.join(", ")
        ),
        ron::Error::NoSuchEnumVariant {
            expected, found, ..
        } => format!(
            "unknown variant '{found}'{}; expected one of: {}",
            suggestion(found, expected),
            expected.join(", ")
        ),
        ron::Error::MissingStructField { field, .. } => format!("missing field '{field}'"),
        ron::Error::SuggestRawIdentifier(found) => format!("expected a name, found '{found}'"),
        other => other.to_string(),
    }
}

/// The 1-based line and column where the field at `path` (dot-separated keys) is written:
/// each key searched after the previous one. Best effort, for errors found after parsing.
pub fn locate(text: &str, path: &str) -> Option<(usize, usize)> {
    locate_offset(text, path).map(|at| bare::position(text, at))
}

/// The byte offset of [`locate`]'s key.
pub fn locate_offset(text: &str, path: &str) -> Option<usize> {
    let mut from = 0;
    for key in path
        .split('.')
        .filter(|k| !k.is_empty() && k.parse::<usize>().is_err())
    {
        let rest = &text[from..];
        let mut found = None;
        for (i, _) in rest.match_indices(key) {
            let before = rest[..i].chars().next_back();
            let after = rest[i + key.len()..].trim_start().chars().next();
            let boundary = before.is_none_or(|c| !c.is_alphanumeric() && c != '_');
            let line = &rest[rest[..i].rfind('\n').map_or(0, |n| n + 1)..i];
            if boundary && !in_comment(line) && matches!(after, Some(':') | Some('(')) {
                found = Some(i);
                break;
            }
        }
        from += found?;
    }
    Some(from)
}

/// Whether the end of `line` (the text before a key on its line) is inside a `//`
/// comment: a `//` outside a string (`"package://..."` is not one).
fn in_comment(line: &str) -> bool {
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if quoted => {
                chars.next();
            }
            '"' => quoted = !quoted,
            '/' if !quoted && chars.peek() == Some(&'/') => return true,
            _ => {}
        }
    }
    false
}

/// Reads, parses and checks a scenario file, and loads the URDF it names. Nothing is
/// written anywhere.
pub fn load(path: &Path) -> Result<Loaded, ScenarioError> {
    let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
        file: path.display().to_string(),
        position: None,
        path: String::new(),
        message: e.to_string(),
    })?;
    from_text(text, path)
}

/// An error at a position of scenario file `file`.
fn error_at(
    file: &Path,
    position: Option<(usize, usize)>,
    path: &str,
    message: String,
) -> ScenarioError {
    ScenarioError {
        file: file.display().to_string(),
        position,
        path: path.to_string(),
        message,
    }
}

/// A RON error with the field path (`""` for the top) and 1-based position it names.
struct Failure {
    code: ron::Error,
    position: (usize, usize),
    field: String,
}

/// Parses RON text once.
fn parse_once(text: &str) -> Result<Scenario, Failure> {
    let failure = |s: ron::error::SpannedError, field: String| Failure {
        code: s.code,
        position: (s.span.start.line, s.span.start.col),
        field,
    };
    let options = ron::Options::default().with_default_extension(
        ron::extensions::Extensions::IMPLICIT_SOME
            | ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES,
    );
    let mut de = ron::Deserializer::from_str_with_options(text, &options)
        .map_err(|e| failure(e, String::new()))?;
    let scenario: Scenario = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let field = without_variants(&e.path().to_string());
        let code = e.into_inner();
        failure(de.span_error(code), field)
    })?;
    de.end()
        .map_err(|e| failure(de.span_error(e), String::new()))?;
    Ok(scenario)
}

/// Where `controller: (` opens the paper's controller written without its variant name,
/// as a 1-based `(line, col)`.
fn unnamed_controller(text: &str) -> Option<(usize, usize)> {
    const KEY: &str = "controller";
    let rest = text
        .get(locate_offset(text, KEY)? + KEY.len()..)?
        .trim_start();
    let rest = rest.strip_prefix(':')?.trim_start();
    rest.starts_with('(')
        .then(|| bare::position(text, text.len() - rest.len()))
}

/// A serde path as the user wrote the fields: the controller's variant names, which a
/// user may leave out, dropped (`controller.TargetDynamics.kp` is `controller.kp`).
fn without_variants(path: &str) -> String {
    if path == "." {
        return String::new();
    }
    path.split('.')
        .filter(|k| {
            !matches!(
                *k,
                "TargetDynamics"
                    | "CartesianImpedance"
                    | "Admittance"
                    | "External"
                    | "Fmu"
                    | "Position"
                    | "Velocity"
            )
        })
        .collect::<Vec<_>>()
        .join(".")
}

/// The number RON rejected where a variant name belongs (`stiffness: 1e5`), if any.
fn rejected_number(code: &ron::Error) -> Option<&str> {
    match code {
        ron::Error::SuggestRawIdentifier(found) => bare::number_token(found),
        ron::Error::NoSuchEnumVariant { found, .. } => bare::number_token(found),
        _ => None,
    }
}

/// Parses the RON text, naming the field and position of the first error. A bare number
/// in a parameter field is read as `Fixed(x)` ([`bare`]); a bare number in any other enum
/// field is an error naming the variants expected.
fn parse(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
    let mut source = bare::Rewritten::new(text);
    if let Some(named) =
        unnamed_controller(text).and_then(|at| source.name_variant(at, bare::DEFAULT_CONTROLLER))
    {
        source = named;
    }
    let mut wrapped: Option<((usize, usize), String)> = None;
    loop {
        let failure = match parse_once(&source.text) {
            Ok(scenario) => return Ok(scenario),
            Err(f) => f,
        };
        let here = source.original_position(text, failure.position);
        let message = match (&failure.code, &wrapped) {
            // `Fixed` rejected where the number was wrapped: the field is not a parameter.
            (
                ron::Error::NoSuchEnumVariant {
                    expected, found, ..
                },
                Some((at, number)),
            ) if *found == "Fixed" && *at == here => {
                format!(
                    "expected one of: {}; found the number {number}",
                    expected.join(", ")
                )
            }
            (code, _) => match rejected_number(code).map(str::to_string) {
                Some(number) => {
                    if let Some(next) = source.wrap(failure.position, &number) {
                        source = next;
                        wrapped = Some((here, number));
                        continue;
                    }
                    ron_message(code)
                }
                None => ron_message(code),
            },
        };
        return Err(error_at(path, Some(here), &failure.field, message));
    }
}

/// The longest scenario name, in bytes.
const MAX_NAME: usize = 200;

/// The checks that involve several fields: a usable name, the time step against the
/// duration and the control rate, the case count, the surface's normal and size.
fn check(s: &Scenario, at: &dyn Fn(&str, String) -> ScenarioError) -> Result<(), ScenarioError> {
    if s.name.is_empty() || s.name.contains(['/', '\\']) || s.name.starts_with('.') {
        return Err(at(
            "name",
            format!(
                "'{}' cannot name an output folder: use letters, digits, '_' or '-'",
                s.name
            ),
        ));
    }
    if s.name.len() > MAX_NAME {
        return Err(at(
            "name",
            format!(
                "{} bytes long: at most {MAX_NAME}, for the folders named after it (`<name>_counterexample`, a run's staging folder) to stay within a file system's 255",
                s.name.len()
            ),
        ));
    }
    if let Some(n) = &s.environment.nominal {
        let nominal = crate::robust::Environment {
            stiffness: n.stiffness.0,
            damping: n.damping.0,
            mass: n.mass.0,
        };
        nominal
            .validate()
            .map_err(|e| at("environment.nominal", e.0))?;
    }
    if s.task.dt.is_none() && s.controller.timing().control_rate.is_none() {
        return Err(at(
            "task",
            "no dt: give the physics step, or controller.control_rate (the step is then its period)"
                .into(),
        ));
    }
    let (dt, duration) = (s.dt(), s.task.duration.0);
    if duration < dt {
        return Err(at(
            "task.duration",
            format!("{duration} s is shorter than one time step dt = {dt} s"),
        ));
    }
    let rates = [
        (
            "controller.control_rate",
            s.controller.timing().control_rate,
        ),
        ("sensor.rate", s.sensor.rate),
    ];
    for (field, rate) in rates {
        let Some(rate) = rate else { continue };
        let ratio = 1.0 / (rate.0 * dt);
        if (ratio - ratio.round()).abs() > 1e-9 * ratio || ratio.round() < 1.0 {
            return Err(at(
                field,
                format!(
                    "{} Hz does not divide the physics rate {} Hz (1/dt)",
                    rate.0,
                    1.0 / dt
                ),
            ));
        }
    }
    if let crate::scenario::ControllerSpec::External(e) = &s.controller {
        if e.command.first().is_none_or(|p| p.is_empty()) {
            return Err(at(
                "controller.command",
                "expected the program to run, then its arguments: [\"python3\", \"my_controller.py\"]"
                    .into(),
            ));
        }
    }
    check_interface(s, at)?;
    if s.monte_carlo.cases == Some(0) {
        return Err(at("monte_carlo.cases", "expected at least one case".into()));
    }
    let surface = &s.environment.surface;
    match check_surface(surface.normal.0, surface.half_extents.0) {
        Err(SimError::ZeroNormal) => Err(at(
            "environment.surface.normal",
            "expected a nonzero vector".into(),
        )),
        Err(_) => Err(at(
            "environment.surface.half_extents",
            "expected three positive numbers".into(),
        )),
        Ok(()) => Ok(()),
    }
}

/// The arm's command interface: a servo that runs at the physics step, and the one the
/// controller commands in.
fn check_interface(
    s: &Scenario,
    at: &dyn Fn(&str, String) -> ScenarioError,
) -> Result<(), ScenarioError> {
    use crate::scenario::ControllerSpec;
    use crate::sim::CommandInterface;
    let interface = s.arm.interface;
    interface
        .check(s.dt())
        .map_err(|e| at("arm.interface", e.to_string()))?;
    if let ControllerSpec::Admittance(a) = &s.controller {
        a.check()
            .map_err(|(field, e)| at(&format!("controller.{field}"), e))?;
    }
    // a built-in controller's name, the interface it commands, and whether the arm's is it
    let torques = interface == CommandInterface::Effort;
    let (controller, wanted, fits) = match &s.controller {
        ControllerSpec::TargetDynamics(_) => ("the paper's target dynamics", "Effort", torques),
        ControllerSpec::CartesianImpedance(_) => ("CartesianImpedance", "Effort", torques),
        ControllerSpec::Admittance(_) => (
            "Admittance",
            "Position(bandwidth: ...)",
            matches!(interface, CommandInterface::Position(_)),
        ),
        ControllerSpec::External(_) | ControllerSpec::Fmu(_) => return Ok(()),
    };
    if fits {
        return Ok(());
    }
    // the default interface is not written: the arm section is where it goes
    let field = if torques { "arm" } else { "arm.interface" };
    Err(at(
        field,
        format!(
            "{controller} commands the {wanted} interface, not {}: set arm.interface: {wanted}",
            interface.name()
        ),
    ))
}

/// The numbers that serde reads as plain floats (the pass/fail limits, the approach and
/// the force profile), and the sensor filter's cut-off below the Nyquist frequency of
/// the sensor's sampling.
fn check_numbers(
    s: &Scenario,
    at: &dyn Fn(&str, String) -> ScenarioError,
) -> Result<(), ScenarioError> {
    let nyquist = 0.5 / s.sensor_period();
    let cutoff = |c: f64| {
        if c < nyquist {
            Ok(())
        } else {
            Err(InvalidValue(format!(
                "{c} Hz is at or above the Nyquist frequency {nyquist} Hz of the sensor's sampling"
            )))
        }
    };
    let th = &s.thresholds;
    let limits = [
        ("force_rms", th.force_rms),
        ("force_peak", th.force_peak),
        ("overshoot", th.overshoot),
        ("steady_state", th.steady_state),
        ("settle_time", th.settle_time),
        ("penetration", th.penetration),
        ("saturated", th.saturated),
        ("velocity_exceeded", th.velocity_exceeded),
        ("path_rms", th.path_rms),
        ("path_peak", th.path_peak),
        ("moving_force_error", th.moving_force_error),
        ("moving_force_rms", th.moving_force_rms),
    ];
    let a = &s.task.approach;
    let mut checks: Vec<(String, Result<(), InvalidValue>)> = [
        ("task.approach.speed", a.speed, Sign::Positive),
        ("task.approach.duration", a.duration, Sign::NonNegative),
        ("task.approach.margin", a.margin, Sign::NonNegative),
    ]
    .into_iter()
    .map(|(field, v, sign)| (field.to_string(), expect_number(v, sign).map(drop)))
    .collect();
    if let Some(c) = &s.sensor.cutoff_hz {
        checks.push(("sensor.cutoff_hz".into(), cutoff(c.0.range().1)));
    }
    for (name, limit) in limits {
        if let Some(l) = limit {
            let checked = expect_number(l, Sign::NonNegative).map(drop);
            checks.push((format!("thresholds.{name}"), checked));
        }
    }
    checks.push(("task.force".into(), s.task.force.check()));
    match checks.into_iter().find(|(_, r)| r.is_err()) {
        Some((field, Err(e))) => Err(at(&field, e.0)),
        _ => Ok(()),
    }
}

/// A surface that is not flat: crossed by the motion's path; a step no deeper than the
/// contact body's half thickness; a cylinder whose top the path keeps to (the face
/// within 30 degrees of the nominal normal).
fn check_shape(
    s: &Scenario,
    at: &dyn Fn(&str, String) -> ScenarioError,
) -> Result<(), ScenarioError> {
    let surface = &s.environment.surface;
    let field = "environment.surface.shape";
    let motion = match (surface.shape, &s.task.motion) {
        (super::SurfaceShape::Plane, _) => return Ok(()),
        (_, Some(motion)) => motion,
        (shape, None) => {
            let name = match shape {
                super::SurfaceShape::Cylinder { .. } => "a cylinder",
                _ => "an edge",
            };
            return Err(at(
                field,
                format!(
                    "{name} is met along a path over the surface, but the task has no \
                     task.motion"
                ),
            ));
        }
    };
    let super::PathSpec::Line { distance, .. } = &motion.path;
    let hz = surface.half_extents.0[2];
    match surface.shape {
        super::SurfaceShape::Edge { height, at: edge } => {
            if !(height.is_finite() && height != 0.0 && height.abs() < hz) {
                return Err(at(
                    field,
                    format!(
                        "an edge's height must be a number other than 0 and smaller in size \
                         than the contact body's half thickness {hz} m (half_extents' third), \
                         not {height}"
                    ),
                ));
            }
            if edge.0 >= distance.0 {
                return Err(at(
                    field,
                    format!(
                        "the edge is {} m along the path, which is {} m long: the tool would \
                         never cross it",
                        edge.0, distance.0
                    ),
                ));
            }
        }
        super::SurfaceShape::Cylinder { radius } => {
            if distance.0 > radius.0 / 2.0 {
                return Err(at(
                    field,
                    format!(
                        "a path of {} m from the top of a cylinder of radius {} m ends where \
                         its face has turned {} degrees from the nominal normal; at most half \
                         the radius ({} m) keeps it within 30 degrees, where a tool pressing \
                         along the normal still holds the face",
                        distance.0,
                        radius.0,
                        round((distance.0 / radius.0).min(1.0).asin().to_degrees()),
                        radius.0 / 2.0
                    ),
                ));
            }
        }
        super::SurfaceShape::Plane => {}
    }
    Ok(())
}

/// The path along the surface: blends that fit in it, a direction across the surface's
/// normal, and an end over the contact body's face (the box is centred where the tool
/// first touches).
fn check_motion(
    s: &Scenario,
    at: &dyn Fn(&str, String) -> ScenarioError,
) -> Result<(), ScenarioError> {
    use nalgebra::Vector3;
    let th = &s.thresholds;
    let Some(motion) = &s.task.motion else {
        let motion_limits = [
            ("path_rms", th.path_rms),
            ("path_peak", th.path_peak),
            ("moving_force_error", th.moving_force_error),
            ("moving_force_rms", th.moving_force_rms),
        ];
        return match motion_limits.iter().find(|(_, l)| l.is_some()) {
            Some((name, _)) => Err(at(
                &format!("thresholds.{name}"),
                "a limit on the motion, but the task has no task.motion".into(),
            )),
            None => Ok(()),
        };
    };
    if let super::ControllerSpec::Fmu(_) = &s.controller {
        return Err(at(
            "task.motion",
            "an FMU's inputs carry no path along the surface: a path is for the built-in \
             controllers and External programs (protocol version 2)"
                .into(),
        ));
    }
    motion.check().map_err(|e| at("task.motion", e.0))?;
    let period = s
        .controller
        .timing()
        .control_rate
        .map_or(s.dt(), |r| 1.0 / r.0);
    if motion.blend.0 < period {
        return Err(at(
            "task.motion.blend",
            format!(
                "a blend of {} s is shorter than the control period {} s: the speed would \
                 step from one command to the next",
                motion.blend.0,
                round(period)
            ),
        ));
    }
    // contact comes at the approach's end on the nominal surface: the quintic covers
    // all but the margin, the rest goes at the approach's speed
    let a = &s.task.approach;
    let gap = s.environment.surface.gap.0;
    let contact = a.duration + a.margin.min(gap) / a.speed;
    let ends = motion.start.0 + motion.duration();
    if contact + ends >= s.task.duration.0 {
        return Err(at(
            "task.motion",
            format!(
                "the motion ends {} s after contact, and contact comes about {} s into the \
                 task (the approach, to the nominal surface): task.duration must exceed {} s",
                round(ends),
                round(contact),
                round(contact + ends)
            ),
        ));
    }
    let surface = &s.environment.surface;
    let super::PathSpec::Line {
        direction,
        distance,
    } = &motion.path;
    let normal = Vector3::from(surface.normal.0).normalize();
    let d = Vector3::from(direction.0);
    let along = d - normal * d.dot(&normal);
    if along.norm() <= 1e-6 * d.norm() {
        return Err(at(
            "task.motion.path",
            format!(
                "the direction {:?} has no part across the surface's normal {:?}",
                direction.0, surface.normal.0
            ),
        ));
    }
    let end = along.normalize() * distance.0;
    let (t1, t2) = crate::sim::surface_tangents(&normal);
    let [hx, hy, _] = surface.half_extents.0;
    if end.dot(&t1).abs() >= hx || end.dot(&t2).abs() >= hy {
        return Err(at(
            "task.motion.path",
            format!(
                "the path ends at {:?} m from where the tool touches, off the contact body's \
                 face ({hx} m and {hy} m either side along its tangents {:?} and {:?}): \
                 lengthen environment.surface.half_extents or shorten the path",
                end.as_slice(),
                t1.as_slice(),
                t2.as_slice()
            ),
        ));
    }
    Ok(())
}

/// `v` to twelve significant digits, for messages.
fn round(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let scale = 10f64.powi(11 - v.abs().log10().floor() as i32);
    (v * scale).round() / scale
}

/// The arm the scenario names, its URDF resolved from the scenario's folder `dir`, with
/// one start position per movable joint.
fn load_arm(
    s: &Scenario,
    dir: &Path,
    at: &dyn Fn(&str, String) -> ScenarioError,
) -> Result<Arm, ScenarioError> {
    let urdf = dir.join(&s.arm.urdf);
    if !urdf.exists() {
        return Err(at(
            "arm.urdf",
            format!(
                "no such file: {} (paths are relative to the scenario's folder)",
                urdf.display()
            ),
        ));
    }
    let tool = s.arm.end_effector.as_deref();
    let packages: Vec<PathBuf> = s.arm.package_paths.iter().map(|p| dir.join(p)).collect();
    let arm = Arm::from_urdf_file_with(&urdf, tool, &s.arm.locked, &packages).map_err(|e| {
        let field = match &e {
            ModelError::UnknownTool { .. } => "arm.end_effector",
            ModelError::Locked { .. } => "arm.locked",
            _ => "arm.urdf",
        };
        at(field, e.to_string())
    })?;
    if s.arm.q0.len() != arm.dof() {
        let names: Vec<&str> = arm.joints.iter().map(|j| j.name.as_str()).collect();
        return Err(at(
            "arm.q0",
            format!(
                "expected {} values (one per movable joint: {}), found {}",
                arm.dof(),
                names.join(", "),
                s.arm.q0.len()
            ),
        ));
    }
    Ok(arm)
}

/// Parses and checks scenario text as if read from `path` (relative paths in it are
/// resolved from `path`'s folder).
pub fn from_text(text: String, path: &Path) -> Result<Loaded, ScenarioError> {
    let scenario = parse(&text, path)?;
    let at = |field: &str, message: String| error_at(path, locate(&text, field), field, message);
    check(&scenario, &at)?;
    check_numbers(&scenario, &at)?;
    check_motion(&scenario, &at)?;
    check_shape(&scenario, &at)?;
    let dir = folder(&scenario, path);
    let arm = load_arm(&scenario, &dir, &at)?;
    let inputs = inputs::of(&scenario, &text, path, &dir, &arm).map_err(|(f, m)| at(f, m))?;
    Ok(Loaded {
        scenario,
        path: path.to_path_buf(),
        text,
        arm,
        inputs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Param;

    #[test]
    fn locate_finds_nested_keys_in_order() {
        let text = "S(\n  arm: (urdf: \"a\"),\n  task: (dt: 1,\n    duration: 2),\n)";
        assert_eq!(locate(text, "task.duration"), Some((4, 5)));
        assert_eq!(locate(text, "arm.urdf"), Some((2, 9)));
        assert_eq!(locate(text, "nope"), None);
        let commented = "S(\n  // task: (dt: 1)\n  task: (dt: 2),\n)";
        assert_eq!(locate(commented, "task.dt"), Some((3, 10)));
        let url = "S(\n  arm: (urdf: \"file://a.urdf\", tool: \"t\"),\n)";
        assert_eq!(locate(url, "arm.tool"), Some((2, 32)));
    }

    /// `stiffness: 1e5` and `bias: 0.1` read as `Fixed`, integers and signs included.
    #[test]
    fn bare_numbers_in_parameter_fields_read_as_fixed() {
        let path = Path::new("tests/scenarios/quick.ron");
        let quick = std::fs::read_to_string(path).unwrap();
        let with = |stiffness: &str, mass: &str, sensor: &str| {
            let text = quick
                .replace("stiffness: LogUniform(3e4, 1e5)", stiffness)
                .replace("mass: Fixed(0.1)", mass)
                .replace(
                    "    monte_carlo:",
                    &format!("    sensor: ({sensor}),\n    monte_carlo:"),
                );
            from_text(text, path).map(|l| l.scenario).unwrap()
        };
        let bare = with("stiffness: 1e5", "mass: 1", "bias: -0.1, noise_std: 0.05");
        let fixed = with(
            "stiffness: Fixed(1e5)",
            "mass: Fixed(1.0)",
            "bias: Fixed(-0.1), noise_std: Fixed(0.05)",
        );
        let debug = |s: &Scenario| format!("{:?} {:?}", s.environment, s.sensor);
        assert_eq!(debug(&bare), debug(&fixed));
        assert_eq!(bare.environment.stiffness.0, Param::Fixed(1e5));
    }

    #[test]
    fn suggestions_for_near_misses() {
        assert_eq!(
            suggestion("stifness", &["stiffness", "damping"]),
            " (did you mean 'stiffness'?)"
        );
        assert_eq!(suggestion("zzz", &["stiffness", "damping"]), "");
    }
}
