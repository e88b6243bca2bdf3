//! An FMU's `modelDescription.xml` (FMI 2.0, section 2.2): its identity, its
//! co-simulation capabilities and its scalar variables.

use std::fmt;

/// What a variable is to the FMU's environment (FMI 2.0, section 2.2.7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Set before the simulation, may be tuned between runs.
    Parameter,
    /// Computed from parameters.
    CalculatedParameter,
    /// Set by the environment at every communication point.
    Input,
    /// Read by the environment after every step.
    Output,
    /// Internal.
    Local,
    /// The independent variable (time).
    Independent,
}

impl Causality {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "parameter" => Self::Parameter,
            "calculatedParameter" => Self::CalculatedParameter,
            "input" => Self::Input,
            "output" => Self::Output,
            "local" => Self::Local,
            "independent" => Self::Independent,
            _ => return None,
        })
    }

    /// The name the standard gives it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Parameter => "parameter",
            Self::CalculatedParameter => "calculatedParameter",
            Self::Input => "input",
            Self::Output => "output",
            Self::Local => "local",
            Self::Independent => "independent",
        }
    }
}

/// One `ScalarVariable`.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Its name (`tau[1]` for an element of an array, by the structured convention).
    pub name: String,
    /// Its value reference, the handle of the C API.
    pub value_reference: u32,
    /// What it is to the environment.
    pub causality: Causality,
    /// Its type element: `Real`, `Integer`, `Boolean`, `String` or `Enumeration`.
    pub kind: String,
}

/// The parts of `modelDescription.xml` the testbench uses.
#[derive(Clone, Debug)]
pub struct ModelDescription {
    /// The model's name.
    pub model_name: String,
    /// The `guid` every instantiation must quote.
    pub guid: String,
    /// The co-simulation interface's model identifier (the shared library's name), when
    /// the FMU has one.
    pub co_simulation: Option<String>,
    /// Whether only one instance may exist per process.
    pub only_once_per_process: bool,
    /// Its variables, in the file's order.
    pub variables: Vec<Variable>,
}

/// Why a model description cannot be used.
#[derive(Clone, Debug, PartialEq)]
pub struct DescriptionError(pub String);

impl fmt::Display for DescriptionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "modelDescription.xml: {}", self.0)
    }
}

impl ModelDescription {
    /// Parses the text of a `modelDescription.xml`.
    pub fn parse(xml: &str) -> Result<Self, DescriptionError> {
        let bad = |m: String| DescriptionError(m);
        let doc = roxmltree::Document::parse(xml).map_err(|e| bad(e.to_string()))?;
        let root = doc.root_element();
        if root.tag_name().name() != "fmiModelDescription" {
            return Err(bad(format!(
                "the root element is <{}>, not <fmiModelDescription>",
                root.tag_name().name()
            )));
        }
        let version = root.attribute("fmiVersion").unwrap_or("");
        if version != "2.0" {
            return Err(bad(format!(
                "fmiVersion is \"{version}\": the testbench imports FMI 2.0"
            )));
        }
        let attr = |name: &str| {
            root.attribute(name)
                .map(str::to_string)
                .ok_or_else(|| bad(format!("<fmiModelDescription> has no {name}")))
        };
        let cs = root.children().find(|n| n.has_tag_name("CoSimulation"));
        let co_simulation = cs
            .map(|c| {
                c.attribute("modelIdentifier")
                    .map(str::to_string)
                    .ok_or_else(|| bad("<CoSimulation> has no modelIdentifier".into()))
            })
            .transpose()?;
        let only_once_per_process =
            cs.and_then(|c| c.attribute("canBeInstantiatedOnlyOncePerProcess")) == Some("true");
        let mut variables = Vec::new();
        let list = root.children().find(|n| n.has_tag_name("ModelVariables"));
        for (i, v) in list
            .iter()
            .flat_map(|l| l.children())
            .filter(|n| n.has_tag_name("ScalarVariable"))
            .enumerate()
        {
            let name = v
                .attribute("name")
                .ok_or_else(|| bad(format!("ScalarVariable {} has no name", i + 1)))?;
            let value_reference = v
                .attribute("valueReference")
                .and_then(|r| r.parse().ok())
                .ok_or_else(|| bad(format!("\"{name}\" has no valueReference")))?;
            let causality = match v.attribute("causality") {
                None => Causality::Local,
                Some(c) => Causality::parse(c)
                    .ok_or_else(|| bad(format!("\"{name}\" has causality \"{c}\"")))?,
            };
            let kind = v
                .children()
                .find(|n| n.is_element())
                .map(|n| n.tag_name().name().to_string())
                .ok_or_else(|| bad(format!("\"{name}\" has no type element")))?;
            variables.push(Variable {
                name: name.to_string(),
                value_reference,
                causality,
                kind,
            });
        }
        Ok(Self {
            model_name: attr("modelName")?,
            guid: attr("guid")?,
            co_simulation,
            only_once_per_process,
            variables,
        })
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="pi" guid="{1}">
  <CoSimulation modelIdentifier="pi_cs" canBeInstantiatedOnlyOncePerProcess="true"/>
  <ModelVariables>
    <ScalarVariable name="k" valueReference="3" causality="parameter"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="u[1]" valueReference="0" causality="input"><Real/></ScalarVariable>
    <ScalarVariable name="y" valueReference="7" causality="output"><Integer/></ScalarVariable>
    <ScalarVariable name="x" valueReference="9"><Real/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;

    #[test]
    fn a_description_gives_its_interface_and_variables() {
        let d = ModelDescription::parse(XML).unwrap();
        assert_eq!(d.co_simulation.as_deref(), Some("pi_cs"));
        assert!(d.only_once_per_process);
        assert_eq!(d.guid, "{1}");
        let y = d.variable("y").unwrap();
        assert_eq!(
            (y.value_reference, y.causality, y.kind.as_str()),
            (7, Causality::Output, "Integer")
        );
        assert_eq!(d.variable("x").unwrap().causality, Causality::Local);
        assert_eq!(d.variable("u[1]").unwrap().value_reference, 0);
    }

    #[test]
    fn model_exchange_only_and_other_versions_are_told_apart() {
        let me = XML.replace(
            r#"<CoSimulation modelIdentifier="pi_cs" canBeInstantiatedOnlyOncePerProcess="true"/>"#,
            r#"<ModelExchange modelIdentifier="pi_me"/>"#,
        );
        assert_eq!(ModelDescription::parse(&me).unwrap().co_simulation, None);
        let v3 = XML.replace(r#"fmiVersion="2.0""#, r#"fmiVersion="3.0""#);
        assert!(ModelDescription::parse(&v3)
            .unwrap_err()
            .0
            .contains("FMI 2.0"));
        assert!(ModelDescription::parse("<a").is_err());
    }
}
