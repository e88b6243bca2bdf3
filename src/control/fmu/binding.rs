//! How a scenario wires an FMU: the observation's fields to its inputs, its outputs to
//! the command, values to its parameters, by variable name, checked against its model
//! description.

use super::description::{Causality, ModelDescription, Variable};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The value references of a wired FMU, and where each input's value comes from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Binding {
    /// The inputs set before every step.
    pub inputs: Vec<u32>,
    /// For each input, its index in the protocol's observation vector.
    pub sources: Vec<usize>,
    /// The outputs read after every step, then the extra signals: the command first,
    /// one per joint.
    pub outputs: Vec<u32>,
    /// The names of the FMU's other real outputs, traced as signals.
    pub signals: Vec<String>,
    /// The parameters set at every case's start, from the case's values by name.
    pub parameters: Vec<u32>,
    /// Their names.
    pub parameter_names: Vec<String>,
}

/// A scenario's wiring of an FMU: each input variable's source, the outputs that are the
/// command, and the parameters it sets.
pub type Wiring<'a> = (&'a BTreeMap<String, String>, &'a [String], &'a [String]);

/// A wiring the model description does not allow: the scenario field it is in
/// (`inputs`, `outputs` or `parameters`), the entry of that map, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct BindError {
    /// The controller's field.
    pub field: &'static str,
    /// The entry of `inputs` or `parameters` it is about.
    pub key: Option<String>,
    /// What is wrong, naming the variable.
    pub message: String,
}

impl BindError {
    fn new(field: &'static str, message: String) -> Self {
        Self {
            field,
            key: None,
            message,
        }
    }

    /// The error, about entry `key` of its field.
    fn at(self, key: &str) -> Self {
        Self {
            key: Some(key.to_string()),
            ..self
        }
    }
}

/// A real variable of `causality` called `name`.
fn real<'d>(
    d: &'d ModelDescription,
    name: &str,
    causality: Causality,
    field: &'static str,
) -> Result<&'d Variable, BindError> {
    let err = |message: String| BindError::new(field, message);
    let v = d.variable(name).ok_or_else(|| {
        let near = (d.variables.iter())
            .map(|v| {
                (
                    strsim::levenshtein(&name.to_lowercase(), &v.name.to_lowercase()),
                    &v.name,
                )
            })
            .filter(|(dist, v)| *dist <= 2.max(v.len() / 3))
            .min()
            .map(|(_, v)| v);
        err(format!(
            "the FMU has no variable \"{name}\"{}",
            near.map_or(String::new(), |n| format!(" (did you mean \"{n}\"?)"))
        ))
    })?;
    if v.causality != causality {
        return Err(err(format!(
            "\"{name}\" is {} {}, not {} {}",
            article(v.causality.name()),
            v.causality.name(),
            article(causality.name()),
            causality.name()
        )));
    }
    if v.kind != "Real" {
        return Err(err(format!("\"{name}\" is {}, not Real", v.kind)));
    }
    Ok(v)
}

fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

/// The variables an entry names: `name` itself, or else the array `name[1]`,
/// `name[2]`, ... by the structured naming convention (FMI 2.0, 2.2.9).
fn elements(d: &ModelDescription, name: &str) -> Vec<String> {
    if d.variable(name).is_some() {
        return vec![name.to_string()];
    }
    (1..)
        .map(|i| format!("{name}[{i}]"))
        .take_while(|n| d.variable(n).is_some())
        .collect()
}

/// Where `source` (`wrench[2]`, `reference`), wired to input `input`, is in an
/// observation of `layout`: its first index and length.
fn source(
    layout: &[(&str, usize)],
    input: &str,
    source: &str,
) -> Result<(usize, usize), BindError> {
    let err =
        |m: String| BindError::new("inputs", format!("\"{input}\": \"{source}\": {m}")).at(input);
    let (field, index) = match source.split_once('[') {
        Some((f, rest)) => {
            let i = rest
                .strip_suffix(']')
                .and_then(|i| i.parse::<usize>().ok())
                .ok_or_else(|| err("expected a field, or field[index]".into()))?;
            (f, Some(i))
        }
        None => (source, None),
    };
    let mut at = 0;
    for (name, n) in layout {
        if *name == field {
            return match index {
                None => Ok((at, *n)),
                Some(i) if i < *n => Ok((at + i, 1)),
                Some(i) => Err(err(format!(
                    "{field} has {n} values, indexed from 0; {i} is beyond them"
                ))),
            };
        }
        at += n;
    }
    let names: Vec<&str> = layout.iter().map(|(n, _)| *n).collect();
    Err(err(format!(
        "the observation has no field \"{field}\"; it has {}",
        names.join(", ")
    )))
}

impl Binding {
    /// Wires `d` for an arm of `dof` joints whose observations have `layout`; a
    /// parameter without a value is drawn per case.
    pub fn new(
        d: &ModelDescription,
        (inputs, outputs, parameters): Wiring<'_>,
        layout: &[(&str, usize)],
        dof: usize,
    ) -> Result<Self, BindError> {
        let mut b = Self {
            inputs: Vec::new(),
            sources: Vec::new(),
            outputs: Vec::new(),
            signals: Vec::new(),
            parameters: Vec::new(),
            parameter_names: Vec::new(),
        };
        for (name, from) in inputs {
            let (at, n) = source(layout, name, from)?;
            let vars = if n == 1 {
                vec![name.clone()]
            } else {
                (1..=n).map(|i| format!("{name}[{i}]")).collect()
            };
            for (k, v) in vars.iter().enumerate() {
                let input = real(d, v, Causality::Input, "inputs").map_err(|e| e.at(name))?;
                b.inputs.push(input.value_reference);
                b.sources.push(at + k);
            }
        }
        let mut command = Vec::new();
        for name in outputs {
            let vars = elements(d, name);
            if vars.is_empty() {
                real(d, name, Causality::Output, "outputs")?;
            }
            for v in vars {
                b.outputs
                    .push(real(d, &v, Causality::Output, "outputs")?.value_reference);
                command.push(v);
            }
        }
        if command.len() != dof {
            return Err(BindError::new(
                "outputs",
                format!(
                    "{} {} values ({}) for the arm's {dof} joints",
                    if outputs.len() == 1 {
                        "the output gives"
                    } else {
                        "the outputs give"
                    },
                    command.len(),
                    command.join(", ")
                ),
            ));
        }
        for v in &d.variables {
            if v.causality == Causality::Output && v.kind == "Real" && !command.contains(&v.name) {
                b.outputs.push(v.value_reference);
                b.signals.push(v.name.clone());
            }
        }
        for name in parameters {
            let parameter =
                real(d, name, Causality::Parameter, "parameters").map_err(|e| e.at(name))?;
            b.parameters.push(parameter.value_reference);
            b.parameter_names.push(name.clone());
        }
        Ok(b)
    }

    /// The parameters' values in a case whose values are `case` (by name), into
    /// `values`; the name of one `case` lacks, if any.
    pub fn case_values(&self, case: &[(String, f64)], values: &mut Vec<f64>) -> Result<(), &str> {
        values.clear();
        for name in &self.parameter_names {
            let v = case.iter().find(|(n, _)| n == name).ok_or(name.as_str())?;
            values.push(v.1);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn description() -> ModelDescription {
        let vars = [
            ("k", 0, "parameter", "Real"),
            ("f", 1, "input", "Real"),
            ("J[1]", 2, "input", "Real"),
            ("J[2]", 3, "input", "Real"),
            ("tau[1]", 4, "output", "Real"),
            ("tau[2]", 5, "output", "Real"),
            ("e", 6, "output", "Real"),
            ("mode", 7, "parameter", "Integer"),
        ];
        ModelDescription {
            model_name: "m".into(),
            guid: "g".into(),
            co_simulation: Some("m".into()),
            only_once_per_process: false,
            variables: vars
                .iter()
                .map(|(name, vr, c, kind)| Variable {
                    name: name.to_string(),
                    value_reference: *vr,
                    causality: match *c {
                        "parameter" => Causality::Parameter,
                        "input" => Causality::Input,
                        _ => Causality::Output,
                    },
                    kind: kind.to_string(),
                })
                .collect(),
        }
    }

    const LAYOUT: [(&str, usize); 3] = [("t", 1), ("wrench", 6), ("jacobian", 2)];

    fn bind(
        inputs: &[(&str, &str)],
        outputs: &[&str],
        parameters: &[&str],
    ) -> Result<Binding, BindError> {
        let inputs = inputs
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect();
        let outputs: Vec<String> = outputs.iter().map(|s| s.to_string()).collect();
        let parameters: Vec<String> = parameters.iter().map(|s| s.to_string()).collect();
        Binding::new(&description(), (&inputs, &outputs, &parameters), &LAYOUT, 2)
    }

    #[test]
    fn fields_and_arrays_wire_by_name() {
        let b = bind(&[("f", "wrench[2]"), ("J", "jacobian")], &["tau"], &["k"]).unwrap();
        // the map is ordered by name: J's two elements, then f
        assert_eq!(b.inputs, [2, 3, 1]);
        assert_eq!(b.sources, [7, 8, 3]);
        assert_eq!(b.outputs, [4, 5, 6], "the command, then the other outputs");
        assert_eq!(b.signals, ["e"]);
        assert_eq!(b.parameters, [0]);
        assert_eq!(b.parameter_names, ["k"]);
        // a case's values by name, whatever their order; a name the case lacks is named
        let mut values = Vec::new();
        let case = [("x".to_string(), 1.0), ("k".to_string(), 3.5)];
        assert_eq!(b.case_values(&case, &mut values), Ok(()));
        assert_eq!(values, [3.5]);
        assert_eq!(b.case_values(&case[..1], &mut values), Err("k"));
        let each = bind(&[], &["tau[1]", "tau[2]"], &[]).unwrap();
        assert_eq!(each.outputs, [4, 5, 6]);
    }

    #[test]
    fn a_wrong_wiring_names_the_field_and_the_variable() {
        let e = bind(&[("g", "t")], &["tau"], &[]).unwrap_err();
        assert_eq!((e.field, e.key.as_deref()), ("inputs", Some("g")));
        assert!(e.message.contains("no variable \"g\""), "{}", e.message);
        let e = bind(&[("f", "wrench[6]")], &["tau"], &[]).unwrap_err();
        assert!(e.message.contains("beyond"), "{}", e.message);
        let e = bind(&[("f", "force")], &["tau"], &[]).unwrap_err();
        assert!(e.message.contains("no field \"force\""), "{}", e.message);
        let e = bind(&[("e", "t")], &["tau"], &[]).unwrap_err();
        assert!(
            e.message.contains("\"e\" is an output, not an input"),
            "{}",
            e.message
        );
        let e = bind(&[], &["tau[1]"], &[]).unwrap_err();
        assert_eq!(
            (e.field, e.key),
            ("outputs", None),
            "a list: no entry to name"
        );
        assert!(
            e.message
                .contains("1 values (tau[1]) for the arm's 2 joints"),
            "{}",
            e.message
        );
        let e = bind(&[], &["tau"], &["mode"]).unwrap_err();
        assert_eq!(
            (e.field, e.key.as_deref(), e.message.as_str()),
            ("parameters", Some("mode"), "\"mode\" is Integer, not Real")
        );
        let e = bind(&[], &["tau"], &["f"]).unwrap_err();
        assert!(
            e.message.contains("is an input, not a parameter"),
            "{}",
            e.message
        );
    }
}
