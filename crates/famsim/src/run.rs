//! `famsim run SCENARIO [--out DIR]`: one scenario, its trajectory, summary and plots.
//!
//! Writes into DIR (default `famsim-out/<scenario stem>`):
//!
//! - `trajectory.csv`: every sample, columns `name[unit]`, time first;
//! - `summary.json`: kind, outcome, metrics `{name: {unit, value}}` (a metric the run does not
//!   define has `value: null` and `undefined: reason`), ledger `{term: J}`;
//! - `summary.txt`: the same for people;
//! - `traces.svg`: the main traces against time, one panel each.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use crate::error::CliError;
use crate::output::{self, Outputs};
use crate::plot;
use crate::runner::RunOutput;
use crate::scenario::Scenario;

/// The summary file of a `famsim run` output directory.
pub(crate) const MARKER: &str = "summary.json";

/// A metric in `summary.json`: its value, or `null` and the reason the run does not define it.
#[derive(Debug, Serialize)]
struct Metric<'a> {
    unit: &'a str,
    value: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    undefined: Option<&'a str>,
}

/// `summary.json`.
#[derive(Debug, Serialize)]
struct Summary<'a> {
    scenario: String,
    kind: &'a str,
    outcome: &'a str,
    metrics: BTreeMap<&'a str, Metric<'a>>,
    ledger_j: BTreeMap<&'a str, f64>,
    n_samples: usize,
}

/// Runs `scenario_file` and writes its outputs into `out` (or the default directory).
///
/// # Errors
/// As [`Scenario::load`] and [`Scenario::run`], or [`CliError::Io`] when writing.
pub(crate) fn main(scenario_file: &Path, out: Option<&Path>) -> Result<(), CliError> {
    let scenario = Scenario::load(scenario_file)?;
    let result = scenario.run()?;
    let out = out.map_or_else(|| output::default_out(scenario_file), Path::to_path_buf);
    let mut outputs = Outputs::default();
    let text = add_run(&mut outputs, &scenario, &result)?;
    outputs.commit(&out)?;
    say!("{text}");
    sayln!("written to {}", out.display());
    Ok(())
}

/// Adds the files of `famsim run` for `result`, a run of `scenario` (trajectory, summary
/// JSON and text, traces), to `outputs`, and returns the text summary.
///
/// # Errors
/// [`CliError::Input`] for a scenario without a valid kind, [`CliError::Run`] if the plot
/// cannot be drawn.
pub(crate) fn add_run(
    outputs: &mut Outputs,
    scenario: &Scenario,
    result: &RunOutput,
) -> Result<String, CliError> {
    let (kind, _, _) = scenario.split()?;
    let name = scenario
        .file
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    outputs.add("trajectory.csv", output::csv(&result.columns, &result.rows));
    outputs.add(MARKER, summary(&name, kind.name, result));
    let text = report(&name, kind.name, result);
    outputs.add("summary.txt", text.clone());
    let svg = plot::traces(
        &format!("{name} ({})", kind.name),
        &result.columns,
        0,
        &result.main_traces,
        &result.rows,
    )
    .map_err(|e| CliError::run(&scenario.file, format!("plot: {e}")))?;
    outputs.add("traces.svg", svg);
    Ok(text)
}

/// `summary.json` of the run `result` of scenario file `name` of kind `kind`.
pub(crate) fn summary(name: &str, kind: &str, result: &RunOutput) -> String {
    let summary = Summary {
        scenario: name.to_owned(),
        kind,
        outcome: &result.outcome,
        metrics: result
            .metrics
            .iter()
            .map(|(n, u, v)| {
                let undefined = result.undefined.get(n).copied();
                let value = undefined.is_none().then_some(*v);
                (
                    n.as_str(),
                    Metric {
                        unit: u,
                        value,
                        undefined,
                    },
                )
            })
            .collect(),
        ledger_j: result
            .ledger
            .iter()
            .map(|(n, v)| (n.as_str(), *v))
            .collect(),
        n_samples: result.rows.len(),
    };
    output::json(&summary)
}

/// The text summary: outcome, metrics, ledger.
fn report(name: &str, kind: &str, result: &RunOutput) -> String {
    let mut s = format!("{name}: {kind}, {}\n", result.outcome);
    for (metric, unit, value) in &result.metrics {
        match result.undefined.get(metric) {
            Some(reason) => {
                let _ = writeln!(s, "  {metric} = undefined ({reason})");
            }
            None => {
                let _ = writeln!(s, "  {metric} = {value:.6e} {unit}");
            }
        }
    }
    s.push_str("energy ledger [J]:\n");
    for (term, value) in &result.ledger {
        let _ = writeln!(s, "  {term} = {value:.6e}");
    }
    s
}
