//! The one runner every scenario kind goes through: parse the kind's parameters, build its
//! [`coupled_sim::Model`], choose the end time and sample times from the `[run]` settings,
//! simulate, and return the self-described result as output tables ([`RunOutput`]).

use std::collections::BTreeMap;
use std::path::Path;

use coupled_sim::{EndTime, Model};
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::error::CliError;
use crate::input;
use crate::output::Column;

/// Simulation settings, the `[run]` table of a scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RunSettings {
    /// End time \[s\], for kinds that run for a fixed time (`supply`); kinds that stop by
    /// themselves (`climbing_robot`: the gait's `max_duration_s`) refuse it.
    #[serde(default)]
    pub(crate) t_end_s: Option<f64>,
    /// Spacing of the trajectory samples \[s\].
    #[serde(default = "default_sample_interval_s")]
    pub(crate) sample_interval_s: f64,
    /// Relative tolerance of the integrator [-].
    #[serde(default = "default_rtol")]
    pub(crate) rtol: f64,
}

fn default_sample_interval_s() -> f64 {
    1e-3
}

fn default_rtol() -> f64 {
    1e-6
}

/// Allowed range of [`RunSettings::rtol`].
const RTOL_RANGE: (f64, f64) = (1e-12, 1e-2);
/// Most trajectory samples a run may ask for.
pub(crate) const MAX_SAMPLES: f64 = 1e6;

impl RunSettings {
    /// Checks the settings that do not depend on the kind.
    pub(crate) fn validate(&self, file: &Path) -> Result<(), CliError> {
        let bad = |field: &str, value: f64, range: &str| {
            CliError::input(
                file,
                format!("field `run.{field}` = {value} is outside the allowed range {range}"),
            )
        };
        if !(self.sample_interval_s.is_finite() && self.sample_interval_s > 0.0) {
            return Err(bad(
                "sample_interval_s",
                self.sample_interval_s,
                "(0, inf) s",
            ));
        }
        if !(RTOL_RANGE.0..=RTOL_RANGE.1).contains(&self.rtol) {
            return Err(bad("rtol", self.rtol, "[1e-12, 1e-2]"));
        }
        if let Some(t) = self.t_end_s
            && !(t.is_finite() && t > 0.0)
        {
            return Err(bad("t_end_s", t, "(0, inf) s"));
        }
        Ok(())
    }

    /// Sample times `0, dt, 2 dt, ...` up to and including `t_end_s`.
    ///
    /// # Errors
    /// [`CliError::Input`] if that would be more than [`MAX_SAMPLES`] samples.
    pub(crate) fn sample_times(&self, t_end_s: f64, file: &Path) -> Result<Vec<f64>, CliError> {
        let n = (t_end_s / self.sample_interval_s).ceil();
        if n + 1.0 > MAX_SAMPLES {
            return Err(CliError::input(
                file,
                format!(
                    "field `run.sample_interval_s` = {}: {t_end_s} s would need {} samples, more \
                     than the allowed {MAX_SAMPLES}",
                    self.sample_interval_s,
                    n + 1.0
                ),
            ));
        }
        let n = n as usize;
        let mut times: Vec<f64> = (0..n).map(|k| k as f64 * self.sample_interval_s).collect();
        times.push(t_end_s);
        Ok(times)
    }
}

/// What a run produced, for the output files and for sweep tables.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutput {
    /// Trajectory columns; the first is time.
    pub columns: Vec<Column>,
    /// One row per sample.
    pub rows: Vec<Vec<f64>>,
    /// The columns plotted as main traces (indices into `columns`).
    pub main_traces: Vec<usize>,
    /// Scalar results (efficiency, velocity, final values): name, unit, value (NaN where the
    /// run does not define it; `undefined` says why).
    pub metrics: Vec<(String, String, f64)>,
    /// The metrics the run does not define, by name, with the reason (snake case).
    pub undefined: BTreeMap<String, &'static str>,
    /// The energy ledger, term by name \[J\].
    pub ledger: Vec<(String, f64)>,
    /// How the run ended (`completed`, `accumulator_empty`, ...).
    pub outcome: String,
    /// The ledger of every block: energy in, out, dissipated, lost at events, stored, and
    /// each power channel \[J\].
    pub blocks: Vec<coupled_sim::LedgerEntry>,
}

/// Parses `params` into `M`'s parameters, builds `M`, runs it as `settings` ask and returns
/// its result as output tables.
///
/// The end time: a model that runs for a given time ([`EndTime::Given`]) needs `run.t_end_s`;
/// one that stops by itself ([`EndTime::Own`]) refuses it and is sampled up to its own
/// maximum.
///
/// # Errors
/// [`CliError::Input`] for a bad field, a missing or refused `run.t_end_s`, too many samples
/// or an invalid parameter; [`CliError::Run`] if the model fails.
pub(crate) fn run<M: Model>(
    params: &Value,
    settings: &RunSettings,
    file: &Path,
) -> Result<RunOutput, CliError> {
    let params: M::Params = input::parse(params.clone(), file, "")?;
    let model = M::build(&params).map_err(|e| model_error(file, e))?;
    let t_end_s = match (model.end_time(), settings.t_end_s) {
        (EndTime::Given, Some(t)) => t,
        (EndTime::Given, None) => {
            return Err(CliError::input(
                file,
                "missing field `run.t_end_s`: this kind runs for a given time, allowed (0, inf) s",
            ));
        }
        (EndTime::Own { max_s }, None) => max_s,
        (EndTime::Own { .. }, Some(_)) => {
            return Err(CliError::input(
                file,
                "field `run.t_end_s` is not used by this kind: the run ends by its own logic \
                 (for the climbing robot, the gait; bound it with `setup.gait.max_duration_s`)",
            ));
        }
    };
    let run_settings = coupled_sim::RunSettings {
        t_end_s,
        output_times_s: settings.sample_times(t_end_s, file)?,
        rtol: settings.rtol,
    };
    let run = model
        .simulate(&run_settings)
        .map_err(|e| model_error(file, e))?;
    let signals = model.columns();
    let main_traces = model
        .main_traces()
        .iter()
        .filter_map(|name| signals.iter().position(|s| s.name == *name))
        .collect();
    Ok(RunOutput {
        columns: signals
            .iter()
            .map(|s| Column::new(s.name, s.unit))
            .collect(),
        rows: run.rows,
        main_traces,
        metrics: run
            .metrics
            .iter()
            .map(|m| {
                let value = m.value.defined().unwrap_or(f64::NAN);
                (m.name.to_owned(), m.unit.to_owned(), value)
            })
            .collect(),
        undefined: run
            .metrics
            .iter()
            .filter_map(|m| Some((m.name.to_owned(), m.value.undefined()?.name())))
            .collect(),
        ledger: run
            .ledger
            .iter()
            .map(|&(name, v)| (name.to_owned(), v))
            .collect(),
        outcome: run.outcome.to_owned(),
        blocks: run.blocks,
    })
}

/// Parses `params` into `M`'s parameters, builds `M` (so the same checks as [`run`] refuse bad
/// input, with the same messages) and returns them as a system definition (`to`, one of
/// [`systems::builtin`]).
///
/// # Errors
/// As [`run`] for a bad field or parameter.
pub(crate) fn as_system<M: Model>(
    params: &Value,
    file: &Path,
    to: fn(&M::Params) -> Result<systems::SystemDefinition, sim_core::ParamError>,
) -> Result<systems::SystemDefinition, CliError> {
    let params: M::Params = input::parse(params.clone(), file, "")?;
    M::build(&params).map_err(|e| model_error(file, e))?;
    to(&params).map_err(|error| CliError::Param {
        file: file.to_path_buf(),
        error,
    })
}

/// A model's error: a parameter error is bad input (exit 2; the caller locates the field);
/// anything else (a composition error of a built-in model is a bug, not input) is a run the
/// model cannot do (exit 3).
pub(crate) fn model_error(file: &Path, e: coupled_sim::SimError) -> CliError {
    match e {
        coupled_sim::SimError::Param(error) => CliError::Param {
            file: file.to_path_buf(),
            error,
        },
        other => CliError::model(file, &other),
    }
}
