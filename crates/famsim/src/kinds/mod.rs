//! The runners of each scenario kind (registered in `scenario::KINDS`).

pub(crate) mod robot;
pub(crate) mod supply;
pub(crate) mod tracking;

use std::path::Path;

use serde::de::DeserializeOwned;
use serde_json::Value;
use sim_core::EvalError;

use crate::error::CliError;
use crate::input;
use crate::output::Column;
use crate::scenario::{RunSettings, model_error};

/// The shared start of the kinds that run for a fixed time (`supply`, `tracking`): parses
/// `params` into `P`, requires `run.t_end_s` (`why` completes the error message: why the kind
/// needs it), builds the model with `build` and runs it with `run` (given the model, the end
/// time \[s\], the settings' sample times \[s\] and relative tolerance).
///
/// # Errors
/// [`CliError::Input`] for a bad field, a missing `run.t_end_s`, too many samples or an invalid
/// parameter; [`CliError::Run`] if the integrator fails.
pub(crate) fn run_for_fixed_time<P: DeserializeOwned, M, R>(
    params: &Value,
    settings: &RunSettings,
    file: &Path,
    why: &str,
    build: impl FnOnce(&P) -> Result<M, coupled_sim::SimError>,
    run: impl FnOnce(&M, f64, &[f64], f64) -> Result<R, coupled_sim::SimError>,
) -> Result<(M, R), CliError> {
    let params: P = input::parse(params.clone(), file, "")?;
    let Some(t_end_s) = settings.t_end_s else {
        return Err(CliError::input(
            file,
            format!("missing field `run.t_end_s`: {why}, allowed (0, inf) s"),
        ));
    };
    let model = build(&params).map_err(|e| model_error(file, e))?;
    let times = settings.sample_times(t_end_s, file)?;
    let output = run(&model, t_end_s, &times, settings.rtol).map_err(|e| model_error(file, e))?;
    Ok((model, output))
}

/// One trajectory row per sample, `row` evaluating it.
///
/// # Errors
/// [`CliError::Run`] if `row` fails on a sample.
pub(crate) fn sample_rows<S>(
    samples: &[S],
    file: &Path,
    row: impl Fn(&S) -> Result<Vec<f64>, EvalError>,
) -> Result<Vec<Vec<f64>>, CliError> {
    samples
        .iter()
        .map(|s| row(s).map_err(|e| CliError::run(file, e)))
        .collect()
}

/// A ledger as output rows: `electrical_input` first, then the named `terms` \[J\].
pub(crate) fn ledger_terms(
    electrical_input_j: f64,
    terms: &[(&'static str, f64)],
) -> Vec<(String, f64)> {
    let mut rows = vec![("electrical_input".to_owned(), electrical_input_j)];
    rows.extend(terms.iter().map(|&(n, v)| (n.to_owned(), v)));
    rows
}

/// `(name, unit)` pairs as trajectory columns.
pub(crate) fn columns(spec: &[(&str, &str)]) -> Vec<Column> {
    spec.iter()
        .map(|&(name, unit)| Column::new(name, unit))
        .collect()
}

/// A ratio `numerator / denominator`, 0 when nothing went in (no NaN).
pub(crate) fn ratio(numerator: f64, denominator: f64) -> f64 {
    if denominator > 0.0 {
        numerator / denominator
    } else {
        0.0
    }
}

/// The outcome name of a supply or tracking run.
pub(crate) fn supply_outcome(outcome: coupled_sim::supply::SupplyOutcome) -> String {
    use coupled_sim::supply::SupplyOutcome;
    match outcome {
        SupplyOutcome::Completed => "completed",
        SupplyOutcome::AccumulatorEmpty { .. } => "accumulator_empty",
        SupplyOutcome::AccumulatorFull { .. } => "accumulator_full",
    }
    .to_owned()
}

/// `CannotLift` → `cannot_lift`: an enum variant's `Debug` name as a snake-case outcome.
pub(crate) fn snake_case(camel: &str) -> String {
    let mut out = String::with_capacity(camel.len() + 4);
    for (i, c) in camel.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}
