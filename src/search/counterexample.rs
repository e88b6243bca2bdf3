//! `counterexample.ron`: the scenario as written, with every uncertain parameter fixed
//! at the failing point, one case of the same seed, and the scenario's own folder for its
//! relative paths, so that `testbench run` reproduces the failure from the results
//! folder; for a candidate simulated at the step check's finer step, that step, with the
//! controller and the sensor at their own rates. The text is edited in place (comments
//! stay), then read back and checked.

use crate::run::{CaseParams, Parameter, Plan};
use crate::scenario::{from_text, locate_offset, ControllerSpec, Param};
use std::path::Path;

/// Why the counterexample could not be written.
#[derive(Debug, thiserror::Error)]
#[error("the counterexample of {file}: {message}")]
pub struct CounterexampleError {
    file: String,
    message: String,
}

/// The text of `loaded` with each uncertain parameter fixed at `params`, named
/// `<name>_counterexample`, to be written at `path`; with `finer`, at the physics step
/// that many times finer, the control and sensor rates kept ([`Plan::refined`]'s). Checked
/// by reading it back as from `path`.
pub fn counterexample(
    plan: &Plan,
    params: &CaseParams,
    finer: Option<usize>,
    path: &Path,
) -> Result<String, CounterexampleError> {
    let loaded = &plan.loaded;
    let fail = |message: String| CounterexampleError {
        file: loaded.path.display().to_string(),
        message,
    };
    let text = &loaded.text;
    let s = &loaded.scenario;
    let folder = std::fs::canonicalize(loaded.folder())
        .map_err(|e| fail(format!("its folder {}: {e}", loaded.folder().display())))?;
    let mut edits: Vec<Edit> = Vec::new();
    for (p, param) in plan.params.iter() {
        if matches!(param, Param::Fixed(_)) {
            continue;
        }
        let span = value_span(text, p.field())
            .ok_or_else(|| fail(format!("{} not found in the text", p.field())))?;
        edits.push((span.0, span.1, format!("Fixed({})", params.get(p))));
    }
    for (c, value) in plan.controller_params.iter().zip(params.controller) {
        let span = entry_span(text, "controller.parameters", &c.name).ok_or_else(|| {
            fail(format!(
                "controller.parameters.{} not found in the text",
                c.name
            ))
        })?;
        edits.push((span.0, span.1, format!("Fixed({value})")));
    }
    let mc = value_span(text, "monte_carlo").ok_or_else(|| fail("monte_carlo not found".into()))?;
    edits.push((
        mc.0,
        mc.1,
        format!("(cases: 1, seed: {})", s.monte_carlo.seed),
    ));
    let name = value_span(text, "name").ok_or_else(|| fail("name not found".into()))?;
    edits.push((
        name.0,
        name.1,
        format!("{:?}", format!("{}_counterexample", s.name)),
    ));
    let folder_text = format!("{:?}", folder.display().to_string());
    match value_span(text, "folder").filter(|_| s.folder.is_some()) {
        Some(f) => edits.push((f.0, f.1, folder_text)),
        None => edits.push(
            insert_before(text, "name", &format!("folder: {folder_text}"))
                .ok_or_else(|| fail("name not found".into()))?,
        ),
    }
    if let Some(factor) = finer {
        edits.extend(finer_step(plan, factor, &fail)?);
    }
    edits.sort_by_key(|e| std::cmp::Reverse(e.0));
    let mut out = text.clone();
    for (start, end, with) in edits {
        out.replace_range(start..end, &with);
    }
    let controller: Vec<(String, f64)> = (plan.controller_params.iter())
        .zip(params.controller)
        .map(|(c, v)| (c.name.clone(), v))
        .collect();
    let expected = finer.map_or_else(|| plan.clone(), |f| plan.refined(f));
    check(&out, path, &expected, (params, &controller), &fail)?;
    Ok(out)
}

/// The edits that set the physics step `factor` times finer than `plan`'s, and the
/// control and sensor rates (where the scenario does not give them) to the ones they
/// had: the controller every period, the sensor every scenario step.
fn finer_step(
    plan: &Plan,
    factor: usize,
    fail: &dyn Fn(String) -> CounterexampleError,
) -> Result<Vec<Edit>, CounterexampleError> {
    let (text, s) = (&plan.loaded.text, &plan.loaded.scenario);
    let dt = s.dt();
    let into = |section: &str, field: String| {
        insert_field(text, section, &field).ok_or_else(|| fail(format!("{section} not found")))
    };
    let fine = dt / factor as f64;
    let why = format!(
        ", // {factor} times finer than the scenario's {dt:e} s: the search simulated this candidate there"
    );
    let dt_edit = match value_span(text, "task.dt").filter(|_| s.task.dt.is_some()) {
        Some((a, b)) => (a, b, format!("{fine:e}")),
        None => {
            let (a, b, mut with) = into("task", format!("dt: {fine:e}"))?;
            // on a line of its own, it says why
            if let Some(end) = with.find(",\n") {
                with.replace_range(end..end + 1, &why);
            }
            (a, b, with)
        }
    };
    let mut edits = vec![dt_edit];
    if s.controller.timing().control_rate.is_none() {
        let rate = 1.0 / (dt * plan.rates.period_steps as f64);
        edits.push(into("controller", format!("control_rate: {rate:?}"))?);
    }
    if s.sensor.rate.is_none() {
        let rate = format!("rate: {:?}", 1.0 / s.sensor_period());
        edits.push(match value_span(text, "sensor") {
            Some(_) => into("sensor", rate)?,
            None => insert_before(text, "name", &format!("sensor: ({rate})"))
                .ok_or_else(|| fail("name not found".into()))?,
        });
    }
    Ok(edits)
}

/// An edit of the text: the byte range it replaces and what with.
type Edit = (usize, usize, String);

/// The edit that puts `field` (`key: value`) first in the section at `section`: on a line
/// of its own, indented as the section's first entry, where that is on a line of its own.
fn insert_field(text: &str, section: &str, field: &str) -> Option<Edit> {
    let (start, end) = value_span(text, section)?;
    let open = start + text[start..end].find('(')?;
    let first = open + 1 + (text[open + 1..].len() - text[open + 1..].trim_start().len());
    Some(before_at(text, first, field))
}

/// The edit that puts `field` on the line before the top-level key `key`.
fn insert_before(text: &str, key: &str, field: &str) -> Option<Edit> {
    Some(before_at(text, locate_offset(text, key)?, field))
}

/// The edit that puts `field` before offset `at`: on a line of its own with the same
/// indent where only spaces precede `at` on its line, else on the same line.
fn before_at(text: &str, at: usize, field: &str) -> Edit {
    let line_start = text[..at].rfind('\n').map_or(0, |n| n + 1);
    let indent = &text[line_start..at];
    if indent.trim().is_empty() {
        (at, at, format!("{field},\n{indent}"))
    } else {
        (at, at, format!("{field}, "))
    }
}

/// Reads `text` back as the file at `path` and checks that it fixes every parameter at
/// `params` in one case, the controller's uncertain parameters at `controller`, and runs
/// at `expected`'s physics step and rates.
fn check(
    text: &str,
    path: &Path,
    expected: &Plan,
    (params, controller): (&CaseParams, &[(String, f64)]),
    fail: &dyn Fn(String) -> CounterexampleError,
) -> Result<(), CounterexampleError> {
    let loaded = &expected.loaded;
    let read = from_text(text.to_string(), path)
        .map_err(|e| fail(format!("it does not read back: {e}")))?;
    let plan = Plan::new(read).map_err(|e| fail(format!("it does not plan: {e}")))?;
    if plan.cases != 1 {
        return Err(fail(format!("it has {} cases, not 1", plan.cases)));
    }
    let got = plan.case_params(0);
    for p in Parameter::ALL {
        let (a, b) = (got.get(p), params.get(p));
        if a != b && !(a.is_nan() && b.is_nan()) {
            return Err(fail(format!("{} reads back as {a}, not {b}", p.field())));
        }
    }
    let written = match &plan.loaded.scenario.controller {
        ControllerSpec::Fmu(f) => Some(&f.parameters),
        ControllerSpec::External(e) => Some(&e.parameters),
        _ => None,
    };
    for (name, value) in controller {
        let got = written.and_then(|w| w.get(name)).map(|p| &p.0);
        if got != Some(&Param::Fixed(*value)) {
            return Err(fail(format!(
                "controller.parameters.{name} reads back as {got:?}, not {value}"
            )));
        }
    }
    let rates = |p: &Plan| (p.physics.dt, p.rates.period_steps, p.physics.sensor_every);
    let (got, wanted) = (rates(&plan), rates(expected));
    if (got.0 / wanted.0 - 1.0).abs() > 1e-12 || (got.1, got.2) != (wanted.1, wanted.2) {
        return Err(fail(format!(
            "it reads back with the physics step, steps per control period and per sensor sample {got:?}, not {wanted:?}"
        )));
    }
    if plan.loaded.arm.dof() != loaded.arm.dof() {
        return Err(fail(
            "its arm reads back with another number of joints".into(),
        ));
    }
    Ok(())
}

/// The byte range of the value of the field at `path`: after its key and colon, a name
/// with an optional bracketed body, a bracketed value, a string or a bare number.
fn value_span(text: &str, path: &str) -> Option<(usize, usize)> {
    let key = path.rsplit('.').next()?;
    span_after_key(text, locate_offset(text, path)? + key.len())
}

/// The byte range of the value of entry `key` (a string) of the map at dot-separated
/// `map`: the controller's parameters.
fn entry_span(text: &str, map: &str, key: &str) -> Option<(usize, usize)> {
    let open = locate_offset(text, map)?;
    let (start, end) = value_span(text, map)?;
    let quoted = format!("{key:?}");
    let at = start + text[start..end].find(&quoted)?;
    (open < at).then_some(())?;
    span_after_key(text, at + quoted.len())
}

/// The byte range of the value after the key that ends at `i`: after its colon, a name
/// with an optional bracketed body, a bracketed value, a string or a bare number.
fn span_after_key(text: &str, mut i: usize) -> Option<(usize, usize)> {
    let bytes = text.as_bytes();
    let skip_space = |mut i: usize| {
        while i < bytes.len() && bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        i
    };
    i = skip_space(i);
    if bytes.get(i) != Some(&b':') {
        return None;
    }
    let start = skip_space(i + 1);
    let mut end = start;
    while end < bytes.len() && (bytes[end].is_ascii_alphanumeric() || b"_.+-".contains(&bytes[end]))
    {
        end += 1;
    }
    let after = skip_space(end);
    if matches!(bytes.get(after), Some(b'(' | b'[' | b'{' | b'"'))
        && (end == start || bytes[after] == b'(')
    {
        end = closing(text, after)?;
    }
    (end > start).then_some((start, end))
}

/// The offset just after the bracket or string opened at `open`, skipping strings and
/// `//` comments.
fn closing(text: &str, open: usize) -> Option<usize> {
    let bytes = text.as_bytes();
    if bytes[open] == b'"' {
        let mut i = open + 1;
        while i < bytes.len() {
            match bytes[i] {
                b'\\' => i += 2,
                b'"' => return Some(i + 1),
                _ => i += 1,
            }
        }
        return None;
    }
    let mut depth = 0usize;
    let mut i = open;
    while i < bytes.len() {
        match bytes[i] {
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => {
                depth -= 1;
                if depth == 0 {
                    return Some(i + 1);
                }
            }
            b'"' => {
                i = closing(text, i)? - 1;
            }
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                i += text[i..].find('\n')?;
            }
            _ => {}
        }
        i += 1;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_found_whole() {
        let text = "S(\n  name: \"a\", // the name\n  environment: (\n    stiffness: LogUniform(3e4, 1e6), // K\n    mass: 0.1,\n    surface: (offset: Uniform(-1e-3, [1][0]), tilt: Fixed(0.0)),\n  ),\n  monte_carlo: (cases: 64, seed: 7),\n)";
        let at = |path| value_span(text, path).map(|(a, b)| &text[a..b]);
        assert_eq!(at("name"), Some("\"a\""));
        assert_eq!(at("environment.stiffness"), Some("LogUniform(3e4, 1e6)"));
        assert_eq!(at("environment.mass"), Some("0.1"));
        assert_eq!(
            at("environment.surface.offset"),
            Some("Uniform(-1e-3, [1][0])")
        );
        assert_eq!(at("monte_carlo"), Some("(cases: 64, seed: 7)"));
        assert_eq!(at("environment.damping"), None);
        let fmu = "S(\n  controller: Fmu(\n    parameters: {\"ki\": 4.0, \"pid.k\": Uniform(1.0, 2.0), // gain\n    },\n  ),\n)";
        let entry = |key| entry_span(fmu, "controller.parameters", key).map(|(a, b)| &fmu[a..b]);
        assert_eq!(entry("pid.k"), Some("Uniform(1.0, 2.0)"));
        assert_eq!(entry("ki"), Some("4.0"));
        assert_eq!(entry("k"), None);
    }
}
