//! An FMU's variables, in value-reference order: the file's numbers as parameters (by their
//! field path, the path a sweep names), then the inputs, then the outputs.
//!
//! Co-simulation: the inputs are the `--input` signals, externally driven inputs of the system (a
//! component such as `constant` or `schedule` drives them in the file; the FMU's value replaces the
//! component's), starting at the component's value at t = 0; the outputs are the recorded columns
//! (`[outputs] signals`) and the per-block energy ledger since the start ([`ledger_terms`]), or
//! the `--output` ones among them, less any that is also an input. The muscle: inputs gauge
//! pressure, contraction (strain) and contraction rate; outputs force, volume, fluid demand rate
//! and braid friction force ([`MUSCLE_INPUTS`], [`MUSCLE_OUTPUTS`]).
//!
//! A parameter's unit is read from its name's suffix (`_pa`, `_m3_per_s`, ... [`SUFFIX_UNITS`]),
//! the project's naming rule; a name without a known suffix has no unit.

use coupled_sim::Scenario as _;
use serde_json::Value;

use super::{FmuKind, Spec};
use crate::error::CliError;

/// An FMU variable's causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Fixed before initialisation (a number of the file).
    Parameter,
    /// Set by the importer, piecewise constant between communication points.
    Input,
    /// Computed by the FMU.
    Output,
}

/// One scalar real variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Its name: the field path of a parameter, the signal of an input or output.
    pub name: String,
    /// Parameter, input or output.
    pub causality: Causality,
    /// Its unit (ASCII), if known.
    pub unit: Option<String>,
    /// Start value (parameters, inputs; outputs have none).
    pub start: Option<f64>,
    /// Smallest and largest allowed value, where known (a block parameter's documented range,
    /// its closure: an open bound's own value is refused when the model is built).
    pub range: Bounds,
    /// One line about it.
    pub description: String,
}

/// The muscle FMU's inputs: name, unit, start, description.
pub const MUSCLE_INPUTS: [(&str, &str, f64, &str); 3] = [
    (
        "gauge_pressure",
        "Pa",
        0.0,
        "gauge pressure of the fluid in the muscle",
    ),
    (
        "contraction",
        "1",
        0.0,
        "contraction strain (l0 - l) / l0, positive when shorter than at rest",
    ),
    (
        "contraction_rate",
        "1/s",
        0.0,
        "rate of the contraction strain",
    ),
];

/// The muscle FMU's outputs: name, unit, description.
pub const MUSCLE_OUTPUTS: [(&str, &str, &str); 4] = [
    (
        "force",
        "N",
        "axial force of the muscle's force law (without braid friction)",
    ),
    ("volume", "m3", "internal volume"),
    (
        "fluid_demand_rate",
        "m3/s",
        "fluid volume flow the motion demands, dV/de * de/dt",
    ),
    (
        "friction_force",
        "N",
        "braid friction force at the contraction rate (eqs. 12-14; 0 without friction), opposing the motion",
    ),
];

/// Unit of a field by its name's suffix, longest suffix first.
pub(super) const SUFFIX_UNITS: [(&str, &str); 24] = [
    ("_m3_per_rev", "m3/rev"),
    ("_kg_per_m3", "kg/m3"),
    ("_m3_per_s", "m3/s"),
    ("_rad_per_s", "rad/s"),
    ("_n_m_s_per_rad", "N.m.s/rad"),
    ("_v_s_per_rad", "V.s/rad"),
    ("_n_m_per_a", "N.m/A"),
    ("_m_per_s", "m/s"),
    ("_kg_m2", "kg.m2"),
    ("_pa_s", "Pa.s"),
    ("_n_m", "N.m"),
    ("_ohm", "Ohm"),
    ("_rad", "rad"),
    ("_deg", "deg"),
    ("_pa", "Pa"),
    ("_m3", "m3"),
    ("_m2", "m2"),
    ("_kg", "kg"),
    ("_s", "s"),
    ("_m", "m"),
    ("_n", "N"),
    ("_v", "V"),
    ("_a", "A"),
    ("_h", "H"),
];

/// The unit a field name's suffix states.
fn unit_of_name(name: &str) -> Option<&'static str> {
    SUFFIX_UNITS
        .iter()
        .find(|(suffix, _)| name.ends_with(suffix))
        .map(|&(_, unit)| unit)
}

/// Every number of `tree` with its path (dot-separated, array indices as numbers), in the
/// tree's order, skipping the top-level fields in `skip`.
fn numbers(tree: &Value, prefix: &str, skip: &[&str], out: &mut Vec<(String, f64)>) {
    let join = |key: &str| {
        if prefix.is_empty() {
            key.to_owned()
        } else {
            format!("{prefix}.{key}")
        }
    };
    match tree {
        Value::Object(map) => {
            for (key, value) in map {
                if prefix.is_empty() && skip.contains(&key.as_str()) {
                    continue;
                }
                numbers(value, &join(key), skip, out);
            }
        }
        Value::Array(items) => {
            for (k, value) in items.iter().enumerate() {
                numbers(value, &join(&k.to_string()), skip, out);
            }
        }
        Value::Number(n) => {
            if let Some(x) = n.as_f64() {
                out.push((prefix.to_owned(), x));
            }
        }
        _ => {}
    }
}

/// The parameters of `tree`: every number but those of `skip`.
fn parameters(tree: &Value, skip: &[&str]) -> Vec<Variable> {
    let mut found = Vec::new();
    numbers(tree, "", skip, &mut found);
    found
        .into_iter()
        .map(|(path, value)| {
            let leaf = path.rsplit('.').next().unwrap_or(&path);
            Variable {
                unit: unit_of_name(leaf).map(str::to_owned),
                name: path.clone(),
                causality: Causality::Parameter,
                start: Some(value),
                range: (None, None),
                description: format!("field `{path}` of the file"),
            }
        })
        .collect()
}

/// [`Spec::variables`].
pub(super) fn of(spec: &Spec) -> Result<Vec<Variable>, CliError> {
    match spec.kind {
        FmuKind::Muscle => {
            spec.muscle(&spec.tree)?;
            let mut vars = parameters(&spec.tree, &[]);
            vars.extend(
                MUSCLE_INPUTS
                    .iter()
                    .map(|&(name, unit, start, about)| Variable {
                        name: name.to_owned(),
                        causality: Causality::Input,
                        unit: Some(unit.to_owned()),
                        start: Some(start),
                        range: (None, None),
                        description: about.to_owned(),
                    }),
            );
            vars.extend(MUSCLE_OUTPUTS.iter().map(|&(name, unit, about)| Variable {
                name: name.to_owned(),
                causality: Causality::Output,
                unit: Some(unit.to_owned()),
                start: None,
                range: (None, None),
                description: about.to_owned(),
            }));
            Ok(vars)
        }
        FmuKind::CoSimulation => co_simulation(spec),
    }
}

/// The variables of a co-simulation spec.
fn co_simulation(spec: &Spec) -> Result<Vec<Variable>, CliError> {
    let setup = spec.system(&spec.tree)?;
    let model = &setup.model;
    let mut vars = parameters(&spec.tree, &["kind", "run"]);
    for v in &mut vars {
        if let Some((about, range)) = block_param_doc(&spec.tree, &v.name) {
            v.description = format!("{} ({about})", v.description);
            v.range = range;
        }
    }
    let externals = external_inputs(model);
    let mut external = vec![0.0; model.assembly().n_external()];
    let mode = model.scenario().initial_mode();
    model.scenario().external_inputs(0.0, &mode, &mut external);
    for name in &spec.inputs {
        let Some(k) = externals.iter().position(|(n, _)| n == name) else {
            let known: Vec<&str> = externals.iter().map(|(n, _)| n.as_str()).collect();
            return Err(CliError::input(
                &spec.file(),
                format!(
                    "--input `{name}` is not an externally driven input of the system (driven \
                     by a component, not a wire); those are: {}",
                    known.join(", ")
                ),
            ));
        };
        if vars.iter().any(|v| v.name == *name) {
            return Err(CliError::input(
                &spec.file(),
                format!("--input `{name}` is given twice"),
            ));
        }
        vars.push(Variable {
            name: name.clone(),
            causality: Causality::Input,
            unit: Some(externals[k].1.to_owned()),
            start: Some(external[k]),
            range: (None, None),
            description: format!(
                "input `{name}`, in place of the component that drives it in the file"
            ),
        });
    }
    let columns = coupled_sim::Model::columns(model);
    let mut recorded: Vec<(String, &str, String)> = columns
        .iter()
        .skip(1)
        .map(|s| {
            (
                s.name.to_owned(),
                s.unit,
                format!("recorded signal `{}`", s.name),
            )
        })
        .collect();
    let coupled = coupled_sim::Coupled::new(model.assembly(), model.scenario());
    let x0 = coupled.initial_state().x;
    let entries = coupled
        .ledger(&x0, &x0)
        .map_err(|e| CliError::run(&spec.file(), e))?;
    recorded.extend(ledger_terms(&entries).into_iter().map(|(name, _)| {
        let about = format!("energy ledger term `{name}` since the start");
        (name, "J", about)
    }));
    let chosen: Vec<&str> = if spec.outputs.is_empty() {
        recorded.iter().map(|s| s.0.as_str()).collect()
    } else {
        spec.outputs.iter().map(String::as_str).collect()
    };
    for name in chosen {
        let Some((_, unit, about)) = recorded.iter().find(|s| s.0 == name) else {
            let known: Vec<&str> = recorded.iter().map(|s| s.0.as_str()).collect();
            return Err(CliError::input(
                &spec.file(),
                format!(
                    "--output `{name}` is neither a recorded signal of the system (add it to \
                     `[outputs] signals`) nor a ledger term; those are: {}",
                    known.join(", ")
                ),
            ));
        };
        if spec.inputs.iter().any(|i| i == name) {
            continue;
        }
        if vars.iter().any(|v| v.name == name) {
            return Err(CliError::input(
                &spec.file(),
                format!("--output `{name}` is given twice"),
            ));
        }
        vars.push(Variable {
            name: name.to_owned(),
            causality: Causality::Output,
            unit: Some((*unit).to_owned()),
            start: None,
            range: (None, None),
            description: about.clone(),
        });
    }
    Ok(vars)
}

/// The documentation of the block parameter at `path` (`block.K.params.NAME`, a field the
/// block type documents): what it is, and its range's bounds where it starts with an interval
/// (`(0, inf)`, `[0, 1]`).
fn block_param_doc(tree: &Value, path: &str) -> Option<(&'static str, Bounds)> {
    let mut parts = path.split('.');
    let (Some("block"), Some(k), Some("params"), Some(name), None) = (
        parts.next(),
        parts.next(),
        parts.next(),
        parts.next(),
        parts.next(),
    ) else {
        return None;
    };
    let kind = tree
        .get("block")?
        .get(k.parse::<usize>().ok()?)?
        .get("type")?
        .as_str()?;
    let doc = systems::registry::find(kind)?
        .params
        .iter()
        .find(|d| d.name == name)?;
    Some((doc.about, interval(doc.range)))
}

/// Smallest and largest allowed value, where known.
type Bounds = (Option<f64>, Option<f64>);

/// The bounds of a range text that starts with an interval (`(0, inf)`, `[0, 1], default 1`);
/// infinite bounds and texts that are not intervals give `None`.
fn interval(text: &str) -> Bounds {
    let text = text.trim_start();
    if !(text.starts_with('(') || text.starts_with('[')) {
        return (None, None);
    }
    let Some(close) = text.find([')', ']']) else {
        return (None, None);
    };
    let mut bounds = text[1..close]
        .split(',')
        .map(|b| b.trim().parse::<f64>().ok());
    let finite = |b: Option<Option<f64>>| b.flatten().filter(|x| x.is_finite());
    let lo = finite(bounds.next());
    let hi = finite(bounds.next());
    (lo, hi)
}

/// The ledger terms of a co-simulation output, by name, from the per-block ledger: for each
/// block `ledger.<block>.input`, `.output`, `.dissipated`, `.event_loss`, `.stored_change` and
/// each power channel `ledger.<block>.<channel>` \[J\] (since the start of the run).
pub fn ledger_terms(entries: &[coupled_sim::LedgerEntry]) -> Vec<(String, f64)> {
    let mut terms = Vec::new();
    for e in entries {
        let name = |term: &str| format!("ledger.{}.{term}", e.block);
        terms.extend([
            (name("input"), e.input_j),
            (name("output"), e.output_j),
            (name("dissipated"), e.dissipated_j),
            (name("event_loss"), e.event_loss_j),
            (name("stored_change"), e.stored_change_j),
        ]);
        terms.extend(e.channels.iter().map(|c| (name(c.name), c.energy_j)));
    }
    terms
}

/// The externally driven inputs of a system as `(block.signal, unit)`, in external-index
/// order.
pub fn external_inputs(model: &systems::SystemModel) -> Vec<(String, &'static str)> {
    model
        .assembly()
        .external_inputs()
        .into_iter()
        .map(|(block, signal)| (format!("{block}.{}", signal.name), signal.unit))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_follow_the_longest_suffix() {
        assert_eq!(unit_of_name("displacement_m3_per_rev"), Some("m3/rev"));
        assert_eq!(unit_of_name("initial_gauge_pressure_pa"), Some("Pa"));
        assert_eq!(unit_of_name("flow_m3_per_s"), Some("m3/s"));
        assert_eq!(unit_of_name("gamma_f"), None);
    }

    #[test]
    fn intervals_give_their_finite_bounds() {
        assert_eq!(interval("(0, inf)"), (Some(0.0), None));
        assert_eq!(interval("(0, 1], default 1"), (Some(0.0), Some(1.0)));
        assert_eq!(interval("[-1, 2.5)"), (Some(-1.0), Some(2.5)));
        assert_eq!(interval("finite"), (None, None));
    }

    #[test]
    fn numbers_are_found_by_path_skipping_fields() {
        let tree = serde_json::json!({"kind": "system", "run": {"rtol": 1e-6},
            "block": [{"params": {"r_ohm": 2.0, "edges": [[0.5, 1]]}}]});
        let vars = parameters(&tree, &["kind", "run"]);
        let names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
        // A table's keys in the tree's (sorted) order, arrays in index order.
        assert_eq!(
            names,
            [
                "block.0.params.edges.0.0",
                "block.0.params.edges.0.1",
                "block.0.params.r_ohm"
            ]
        );
        assert_eq!(vars[2].unit.as_deref(), Some("Ohm"));
        assert_eq!(vars[1].unit, None);
        assert_eq!(vars[1].start, Some(1.0));
    }
}
