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
//! A model of the library implementing [`coupled_sim::Model`] and one line in [`KINDS`]: every
//! kind runs through the one generic [`runner::run`].

use std::path::{Path, PathBuf};

use serde_json::Value;

use coupled_sim::robot::RobotModel;
use coupled_sim::supply::SupplyModel;
use coupled_sim::tracking::TrackingModel;
use systems::{SystemDefinition, builtin};

use crate::error::CliError;
use crate::input::{self, Origins};
use crate::output;
use crate::runner::{self, RunOutput, RunSettings};

/// A system famsim can run: its tag in scenario files and its runner.
pub(crate) struct Kind {
    /// The `kind` value in a scenario file.
    pub(crate) name: &'static str,
    /// One line for `--help` and error messages.
    pub(crate) about: &'static str,
    /// Parses the kind's parameters (the scenario without `kind` and `run`), builds the model
    /// and runs it.
    pub(crate) run: fn(&Value, &RunSettings, &Path) -> Result<RunOutput, CliError>,
    /// Parses the kind's parameters and writes them as the equivalent system definition
    /// ([`systems::builtin`]), after the checks `famsim run` makes.
    pub(crate) system: fn(&Value, &Path) -> Result<SystemDefinition, CliError>,
}

/// Every kind, by tag.
pub(crate) const KINDS: &[Kind] = &[
    Kind {
        name: "supply",
        about: "the electrohydraulic supply alone (coupled_sim::supply): motor, pump, relief, accumulator, line, a muscle-flow demand",
        run: runner::run::<SupplyModel>,
        system: |params, file| runner::as_system::<SupplyModel>(params, file, builtin::supply),
    },
    Kind {
        name: "climbing_robot",
        about: "the Chapter II climbing robot (coupled_sim::robot): supply, active muscle pair on Hoeken legs, gait",
        run: runner::run::<RobotModel>,
        system: |params, file| {
            runner::as_system::<RobotModel>(params, file, builtin::climbing_robot)
        },
    },
    Kind {
        name: "tracking",
        about: "the Chapter IV actuator (coupled_sim::tracking): a hanging mass on a SEMU or AVR bundle tracking a path; continuous, intermittent or variable-displacement pump",
        run: runner::run::<TrackingModel>,
        system: |params, file| runner::as_system::<TrackingModel>(params, file, builtin::tracking),
    },
    Kind {
        name: "system",
        about: "your own system from blocks, wires and components (systems::SystemModel; `famsim blocks` lists the block types)",
        run: runner::run::<systems::SystemModel>,
        system: |params, file| input::parse(params.clone(), file, ""),
    },
];

/// A parsed scenario file.
#[derive(Debug, Clone)]
pub(crate) struct Scenario {
    /// The file it was read from.
    pub(crate) file: PathBuf,
    /// The whole tree as read (includes resolved), for sweeps to modify.
    pub(crate) tree: Value,
    /// Which file each value of `tree` came from, for error messages.
    pub(crate) origins: Origins,
}

impl Scenario {
    /// Reads and checks the structure of a scenario file (kind known, run settings valid).
    ///
    /// # Errors
    /// [`CliError::Input`] naming the file that holds the value and the field.
    pub(crate) fn load(file: &Path) -> Result<Scenario, CliError> {
        Scenario::load_from(file, None)
    }

    /// [`Scenario::load`] of `file`, or of `text` standing for it
    /// ([`input::read_tree_from`]).
    ///
    /// # Errors
    /// As [`Scenario::load`].
    pub(crate) fn load_from(file: &Path, text: Option<&str>) -> Result<Scenario, CliError> {
        let (tree, origins) = input::read_tree_from(file, text)?;
        let scenario = Scenario {
            file: file.to_path_buf(),
            tree,
            origins,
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
        let run: RunSettings = input::parse(run_tree, file, "run")
            .map_err(|e| self.origins.relocate(e, &self.tree))?;
        run.validate(file)?;
        Ok((kind, run, Value::Object(params)))
    }

    /// Checks that `path` names a number of the scenario that a sweep or an optimisation may
    /// set (anything but `kind`); `field` is where the spec file `spec_file` names it
    /// (`grid[0]`, `variable[1]`). Returns whether the number is written as an integer.
    ///
    /// # Errors
    /// [`CliError::Input`] naming `field` of `spec_file`, the path and the fields that exist.
    pub(crate) fn check_path(
        &self,
        spec_file: &Path,
        field: &str,
        path: &str,
    ) -> Result<bool, CliError> {
        if path == "kind" || path.is_empty() {
            return Err(CliError::input(
                spec_file,
                format!("field `{field}`: path `{path}` cannot be varied"),
            ));
        }
        if let Err(why) = input::number_at(&self.tree, path) {
            return Err(CliError::input(
                spec_file,
                format!(
                    "field `{field}.path` = \"{path}\": scenario {} has no such number: {why}",
                    self.file.display()
                ),
            ));
        }
        Ok(input::is_integer_at(&self.tree, path))
    }

    /// The scenario with the number at each `(path, value)` set (paths checked by
    /// [`Scenario::check_path`]; an integer field gets an integer).
    pub(crate) fn with_numbers<'a>(
        &self,
        numbers: impl IntoIterator<Item = (&'a str, f64)>,
    ) -> Scenario {
        let mut tree = self.tree.clone();
        for (path, value) in numbers {
            input::set_number(&mut tree, path, value);
        }
        Scenario {
            file: self.file.clone(),
            tree,
            origins: self.origins.clone(),
        }
    }

    /// Runs the scenario.
    ///
    /// # Errors
    /// [`CliError::Input`] for bad parameters (naming the field's full path, the file that
    /// holds it and the allowed range), [`CliError::Run`] if the model cannot run.
    pub(crate) fn run(&self) -> Result<RunOutput, CliError> {
        let (kind, settings, params) = self.split()?;
        let result = (kind.run)(&params, &settings, &self.file)
            .map_err(|e| self.origins.relocate(e, &params))?;
        // An undefined metric (an efficiency the run does not define) is NaN beside its reason
        // and written as an empty cell; any other non-finite number is a failure.
        let metrics = result
            .metrics
            .iter()
            .find(|(name, _, v)| !v.is_finite() && !result.undefined.contains_key(name));
        match (output::non_finite(&result.columns, &result.rows), metrics) {
            (Some(why), _) => Err(CliError::run(&self.file, why)),
            (None, Some((name, _, value))) => Err(CliError::run(
                &self.file,
                format!("the result holds {value} as metric `{name}`"),
            )),
            (None, None) => Ok(result),
        }
    }
}
