//! famsim as function calls: what `famsim run`, `sweep`, `muscle`, `fit` and `optimize`
//! compute, returned as values instead of written as files (the Python package `famsim` is a thin layer over this
//! module).
//!
//! Every input is a [`Source`]: a file, or text standing for one (a TOML or JSON string, or a
//! dictionary serialised as JSON), read with the limits, include rules and checks of the
//! command line, so a value refused by `famsim run` is refused here with the same message, and
//! a result equals the command line's bit for bit (the same code computes both).
//!
//! ```no_run
//! use famsim::api::{self, Source};
//! use std::path::Path;
//!
//! let run = api::run(&Source::File(Path::new("data/scenarios/supply_continuous.toml")))?;
//! println!("{} samples, outcome {}", run.output.rows.len(), run.output.outcome);
//! # Ok::<(), famsim::Error>(())
//! ```

use std::path::{Path, PathBuf};

use fam_model::{ContactSurface, Fam, FamParams};
use serde_json::Value;

use crate::error::CliError;
pub use crate::output::Column;
pub use crate::runner::RunOutput;
use crate::scenario::{self, Scenario};
pub use crate::sweep::SweepTable;
use crate::{fit as fit_cmd, input, optimize as optimize_cmd, run as run_cmd, sweep};

/// The format of a text [`Source`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// TOML, as scenario files are usually written.
    Toml,
    /// JSON (also what a dictionary is serialised to).
    Json,
}

/// Where an input comes from.
#[derive(Debug, Clone, Copy)]
pub enum Source<'a> {
    /// A file; includes are resolved relative to it.
    File(&'a Path),
    /// Text standing for a file in `base_dir`: includes and a sweep's `scenario` are resolved
    /// relative to `base_dir`, and messages name the text as `<text>.toml` (or `.json`) there.
    Text {
        /// The whole text.
        text: &'a str,
        /// Its format.
        format: Format,
        /// The folder it stands in.
        base_dir: &'a Path,
    },
}

impl Source<'_> {
    /// The file the input is (or stands for), and its text if it is not read from disk.
    fn file_and_text(&self) -> (PathBuf, Option<&str>) {
        match *self {
            Source::File(path) => (path.to_path_buf(), None),
            Source::Text {
                text,
                format,
                base_dir,
            } => {
                let name = match format {
                    Format::Toml => "<text>.toml",
                    Format::Json => "<text>.json",
                };
                (base_dir.join(name), Some(text))
            }
        }
    }
}

/// One run of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioRun {
    /// The scenario kind (`supply`, `climbing_robot`, `tracking`, `system`).
    pub kind: &'static str,
    /// The trajectory, metrics, ledger and outcome.
    pub output: RunOutput,
    /// What `famsim run` writes as `summary.json`, as JSON text.
    pub summary_json: String,
}

/// Runs a scenario, as `famsim run` does, without writing anything.
///
/// # Errors
/// [`CliError::Input`] for bad input (naming the file that holds the value and the field's
/// full path), [`CliError::Run`] if the model cannot run it.
pub fn run(source: &Source<'_>) -> Result<ScenarioRun, CliError> {
    let (file, text) = source.file_and_text();
    let scenario = Scenario::load_from(&file, text)?;
    let (kind, _, _) = scenario.split()?;
    let output = scenario.run()?;
    let name = file
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let summary_json = run_cmd::summary(&name, kind.name, &output);
    Ok(ScenarioRun {
        kind: kind.name,
        output,
        summary_json,
    })
}

/// Runs a sweep spec, as `famsim sweep` does (all points, in parallel on rayon's current
/// thread pool), without writing anything. A point starts only while `keep_going()` is true;
/// once it turns false the sweep stops with a [`CliError::Run`] saying it was interrupted.
///
/// # Errors
/// As [`run`], for the spec and for each point (naming the point).
pub fn sweep(
    source: &Source<'_>,
    keep_going: &(dyn Fn() -> bool + Sync),
) -> Result<SweepTable, CliError> {
    let (file, text) = source.file_and_text();
    Ok(sweep::table(&file, text, None, keep_going)?.0)
}

/// Reads a muscle parameter file (`{"source", "params"}` or the bare `params` table, TOML or
/// JSON), as `famsim muscle` does, and builds the muscle.
///
/// # Errors
/// [`CliError::Input`] for a bad file or field, or a parameter the muscle refuses (naming
/// its full path, value and range).
pub fn muscle(source: &Source<'_>) -> Result<Fam, CliError> {
    read_muscle(source).map(|(fam, _)| fam)
}

/// [`muscle`], and the file's `source` note (if it has one).
pub(crate) fn read_muscle(source: &Source<'_>) -> Result<(Fam, Option<String>), CliError> {
    let (file, text) = source.file_and_text();
    let (file_tree, origins) = input::read_tree_from(&file, text)?;
    let (tree, prefix) = match &file_tree {
        Value::Object(map) if map.contains_key("params") => {
            (map.get("params").cloned().unwrap_or(Value::Null), "params")
        }
        other => (other.clone(), ""),
    };
    if !tree.is_object() {
        return Err(CliError::input(
            &file,
            format!(
                "{}a muscle parameter file is a table, not {}",
                if prefix.is_empty() {
                    ""
                } else {
                    "field `params`: "
                },
                input::kind_of(&tree)
            ),
        ));
    }
    let relocate = |e: CliError| origins.relocate(e, &file_tree);
    let params: FamParams = input::parse(tree, &file, prefix).map_err(relocate)?;
    let fam = Fam::new(params).map_err(|error| relocate(CliError::Param { file, error }))?;
    let note = file_tree
        .get("source")
        .and_then(Value::as_str)
        .map(str::to_owned);
    Ok((fam, note))
}

/// The files a command writes, by name, with their contents (text: JSON, CSV, SVG), in the
/// order it writes them; nothing is written to disk.
pub type Files = Vec<(String, String)>;

/// Fits a muscle to measurements, as `famsim fit` does: `data` is the measurement CSV,
/// `params` the muscle parameter file, `names` the parameters to fit (comma-separated, as
/// `--fit`). Returns the files the command writes (`fit.json`, `fit.txt`,
/// `fitted_params.json`, `residuals.csv`, `residuals.svg`).
///
/// # Errors
/// [`CliError::Input`] for a bad table, file or list; [`CliError::Run`] for a fit the data
/// cannot give (the parameters they cannot separate are named).
pub fn fit(
    data: &Path,
    params: &Path,
    names: &str,
    contact_surface: Option<ContactSurface>,
) -> Result<Files, CliError> {
    let (outputs, _) = fit_cmd::outputs(data, params, names, contact_surface)?;
    Ok(outputs.into_files())
}

/// Optimises a design, as `famsim optimize` does (without a progress bar). Returns the files
/// the command writes: the optimum's run as `famsim run` writes it, `optimum.json`,
/// `history.csv`, `convergence.svg` and `optimize.txt`.
///
/// # Errors
/// [`CliError::Input`] for a bad spec, [`CliError::Run`] if no evaluated design is feasible
/// (naming the constraints never met).
pub fn optimize(spec: &Path) -> Result<Files, CliError> {
    let (outputs, _, _) = optimize_cmd::outputs(spec, indicatif::ProgressDrawTarget::hidden())?;
    Ok(outputs.into_files())
}

/// The scenario kinds: tag and one line about each.
pub fn kinds() -> Vec<(&'static str, &'static str)> {
    scenario::KINDS.iter().map(|k| (k.name, k.about)).collect()
}
