//! `modelDescription.xml` (FMI 2.0): the model's variables with units, the co-simulation or
//! model-exchange capabilities the binary has, the default experiment (the file's end time and
//! tolerance) and the model structure (outputs and initial unknowns, each depending on every
//! known: dependencies are not declared).

use std::collections::BTreeSet;
use std::fmt::Write as _;

use super::{Causality, FmuKind, Spec, Variable};
use crate::error::CliError;

/// Escapes text for an XML attribute.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// A number as XML writes it: shortest round-trip form.
fn number(x: f64) -> String {
    format!("{x:e}")
}

/// The text of `modelDescription.xml` for `spec` and its `variables`.
///
/// # Errors
/// As [`Spec::system`] (a co-simulation spec is built once more for its default experiment).
pub(super) fn model_description(spec: &Spec, variables: &[Variable]) -> Result<String, CliError> {
    let mut xml = String::new();
    let description = match spec.kind {
        FmuKind::CoSimulation => format!("famsim system {} (co-simulation)", spec.source_file),
        FmuKind::Muscle => format!("famsim muscle {} (model exchange)", spec.source_file),
    };
    let _ = writeln!(xml, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        xml,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{}" description="{}" generationTool="famsim {}" variableNamingConvention="flat" numberOfEventIndicators="0">"#,
        escape(&spec.identifier),
        escape(&spec.guid),
        escape(&description),
        env!("CARGO_PKG_VERSION"),
    );
    match spec.kind {
        FmuKind::CoSimulation => {
            let _ = writeln!(
                xml,
                r#"  <CoSimulation modelIdentifier="{}" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false"/>"#,
                escape(&spec.identifier)
            );
        }
        FmuKind::Muscle => {
            let _ = writeln!(
                xml,
                r#"  <ModelExchange modelIdentifier="{}" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false"/>"#,
                escape(&spec.identifier)
            );
        }
    }
    let units: BTreeSet<&str> = variables.iter().filter_map(|v| v.unit.as_deref()).collect();
    if !units.is_empty() {
        let _ = writeln!(xml, "  <UnitDefinitions>");
        for unit in units {
            let _ = writeln!(xml, r#"    <Unit name="{}"/>"#, escape(unit));
        }
        let _ = writeln!(xml, "  </UnitDefinitions>");
    }
    let _ = writeln!(xml, "  <LogCategories>");
    let _ = writeln!(
        xml,
        r#"    <Category name="logStatusError" description="errors: the field or the time at fault"/>"#
    );
    let _ = writeln!(xml, "  </LogCategories>");
    if spec.kind == FmuKind::CoSimulation {
        let setup = spec.system(&spec.tree)?;
        let stop = setup
            .t_end_s
            .map(|t| format!(r#" stopTime="{}""#, number(t)))
            .unwrap_or_default();
        let _ = writeln!(
            xml,
            r#"  <DefaultExperiment startTime="0"{stop} tolerance="{}"/>"#,
            number(setup.rtol)
        );
    }
    let _ = writeln!(xml, "  <ModelVariables>");
    for (vr, v) in variables.iter().enumerate() {
        let (causality, variability, initial) = match v.causality {
            Causality::Parameter => ("parameter", "fixed", r#" initial="exact""#),
            Causality::Input => ("input", "continuous", ""),
            Causality::Output => ("output", "continuous", r#" initial="calculated""#),
        };
        let _ = writeln!(
            xml,
            r#"    <ScalarVariable name="{}" valueReference="{vr}" description="{}" causality="{causality}" variability="{variability}"{initial}>"#,
            escape(&v.name),
            escape(&v.description),
        );
        let unit = v
            .unit
            .as_deref()
            .map(|u| format!(r#" unit="{}""#, escape(u)))
            .unwrap_or_default();
        let start = v
            .start
            .map(|s| format!(r#" start="{}""#, number(s)))
            .unwrap_or_default();
        let bound = |name: &str, b: Option<f64>| {
            b.map(|x| format!(r#" {name}="{}""#, number(x)))
                .unwrap_or_default()
        };
        let (min, max) = (bound("min", v.range.0), bound("max", v.range.1));
        let _ = writeln!(xml, "      <Real{start}{unit}{min}{max}/>");
        let _ = writeln!(xml, "    </ScalarVariable>");
    }
    let _ = writeln!(xml, "  </ModelVariables>");
    let _ = writeln!(xml, "  <ModelStructure>");
    let outputs: Vec<usize> = variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(k, _)| k + 1)
        .collect();
    for section in ["Outputs", "InitialUnknowns"] {
        if outputs.is_empty() {
            continue;
        }
        let _ = writeln!(xml, "    <{section}>");
        for index in &outputs {
            let _ = writeln!(xml, r#"      <Unknown index="{index}"/>"#);
        }
        let _ = writeln!(xml, "    </{section}>");
    }
    let _ = writeln!(xml, "  </ModelStructure>");
    let _ = writeln!(xml, "</fmiModelDescription>");
    Ok(xml)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn attributes_are_escaped_and_numbers_round_trip() {
        assert_eq!(escape(r#"a<b & "c">"#), "a&lt;b &amp; &quot;c&quot;&gt;");
        for x in [0.1, 689000.0, 1e-6, -2.5e-300] {
            assert_eq!(number(x).parse::<f64>().unwrap(), x);
        }
    }
}
