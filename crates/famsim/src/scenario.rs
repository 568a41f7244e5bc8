//! Scenario files and the kinds of system they describe.
//!
//! A scenario file (TOML or JSON) has a top-level `kind` naming the system, an optional `[run]`
//! table of simulation settings ([`RunSettings`]), and, at the top level, the parameters of
//! that kind, exactly as the library crate's parameter type spells them (so a field's path in
//! the file, `supply.pump.displacement_m3_per_rev`, is the path a sweep names). Any table may
//! be `{ include = "../params/table3_motor.json" }`: the `params` of that parameter file.
//!
//! # Adding a kind
//!
//! One function `fn(&Value, &RunSettings, &Path) -> Result<RunOutput, CliError>` (a module
//! under `kinds/`) and one line in [`KINDS`].

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::error::CliError;
use crate::input;
use crate::kinds;
use crate::output::Column;

/// A system famsim can run: its tag in scenario files and its runner.
pub(crate) struct Kind {
    /// The `kind` value in a scenario file.
    pub(crate) name: &'static str,
    /// One line for `--help` and error messages.
    pub(crate) about: &'static str,
    /// Parses the kind's parameters (the scenario without `kind` and `run`), builds the model
    /// and runs it.
    pub(crate) run: fn(&Value, &RunSettings, &Path) -> Result<RunOutput, CliError>,
}

/// Every kind, by tag.
pub(crate) const KINDS: &[Kind] = &[
    Kind {
        name: "supply",
        about: "the electrohydraulic supply alone (coupled_sim::supply): motor, pump, relief, accumulator, line, a muscle-flow demand",
        run: kinds::supply::run,
    },
    Kind {
        name: "climbing_robot",
        about: "the Chapter II climbing robot (coupled_sim::robot): supply, active muscle pair on Hoeken legs, gait",
        run: kinds::robot::run,
    },
    Kind {
        name: "tracking",
        about: "the Chapter IV actuator (coupled_sim::tracking): a hanging mass on a SEMU or AVR bundle tracking a path; continuous, intermittent or variable-displacement pump",
        run: kinds::tracking::run,
    },
];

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
    fn validate(&self, file: &Path) -> Result<(), CliError> {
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
pub(crate) struct RunOutput {
    /// Trajectory columns; the first is time.
    pub(crate) columns: Vec<Column>,
    /// One row per sample.
    pub(crate) rows: Vec<Vec<f64>>,
    /// The columns plotted as main traces (indices into `columns`).
    pub(crate) main_traces: Vec<usize>,
    /// Scalar results (efficiency, velocity, final values): name, unit, value.
    pub(crate) metrics: Vec<(String, String, f64)>,
    /// The energy ledger, term by name \[J\].
    pub(crate) ledger: Vec<(String, f64)>,
    /// How the run ended (`completed`, `accumulator_empty`, ...).
    pub(crate) outcome: String,
}

/// A parsed scenario file.
#[derive(Debug, Clone)]
pub(crate) struct Scenario {
    /// The file it was read from.
    pub(crate) file: PathBuf,
    /// The whole tree as read (includes resolved), for sweeps to modify.
    pub(crate) tree: Value,
}

impl Scenario {
    /// Reads and checks the structure of a scenario file (kind known, run settings valid).
    ///
    /// # Errors
    /// [`CliError::Input`] naming the file and the field.
    pub(crate) fn load(file: &Path) -> Result<Scenario, CliError> {
        let scenario = Scenario {
            file: file.to_path_buf(),
            tree: input::read_tree(file)?,
        };
        scenario.split()?;
        Ok(scenario)
    }

    /// The kind, run settings and the kind's parameter tree.
    ///
    /// # Errors
    /// [`CliError::Input`] for a missing or unknown `kind`, a non-table file or bad settings.
    pub(crate) fn split(&self) -> Result<(&'static Kind, RunSettings, Value), CliError> {
        let file = &self.file;
        let Value::Object(map) = &self.tree else {
            return Err(CliError::input(
                file,
                "a scenario file is a table of fields",
            ));
        };
        let mut params = map.clone();
        let names: Vec<&str> = KINDS.iter().map(|k| k.name).collect();
        let kind_name = match params.remove("kind") {
            Some(Value::String(name)) => name,
            Some(other) => {
                return Err(CliError::input(
                    file,
                    format!(
                        "field `kind` = {other} must be a string, one of: {}",
                        names.join(", ")
                    ),
                ));
            }
            None => {
                return Err(CliError::input(
                    file,
                    format!("missing field `kind` (one of: {})", names.join(", ")),
                ));
            }
        };
        let Some(kind) = KINDS.iter().find(|k| k.name == kind_name) else {
            return Err(CliError::input(
                file,
                format!(
                    "field `kind` = \"{kind_name}\" is not one of: {}",
                    names.join(", ")
                ),
            ));
        };
        let run_tree = params
            .remove("run")
            .unwrap_or_else(|| Value::Object(Default::default()));
        let run: RunSettings = input::parse(run_tree, file, "run")?;
        run.validate(file)?;
        Ok((kind, run, Value::Object(params)))
    }

    /// Runs the scenario.
    ///
    /// # Errors
    /// [`CliError::Input`] for bad parameters (naming the field and the allowed range),
    /// [`CliError::Run`] if the model fails.
    pub(crate) fn run(&self) -> Result<RunOutput, CliError> {
        let (kind, settings, params) = self.split()?;
        (kind.run)(&params, &settings, &self.file)
    }
}

/// A model constructor's error: a parameter error is bad input (exit 2), anything else a
/// failed run.
pub(crate) fn model_error(file: &Path, e: coupled_sim::SimError) -> CliError {
    match e {
        coupled_sim::SimError::Param(p) => CliError::input(file, format!("invalid parameter: {p}")),
        other => CliError::run(file, other),
    }
}
