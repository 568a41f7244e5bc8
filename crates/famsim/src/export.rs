//! `famsim system SCENARIO --out NEW.toml`: a scenario of a built-in kind (supply,
//! climbing_robot, tracking) written as the equivalent `kind = "system"` file
//! ([`systems::builtin`]: the same blocks, wires and components, so `famsim run` of the new file
//! runs the same system), for a user to edit and extend block by block. Parameters are written
//! out in full (includes resolved, derived couplings such as the robot's accumulator charge
//! made explicit), `[run]` is the scenario's, with the end time made explicit for a kind that
//! stops by itself (the robot: `setup.gait.max_duration_s`). TOML or JSON by the extension of
//! `--out`; an existing file is never overwritten, a missing folder is made.

use std::path::Path;

use serde_json::Value;

use crate::error::CliError;
use crate::scenario::Scenario;

/// The system file of `scenario_file`, as a tree (`kind`, the definition, `run`).
///
/// # Errors
/// [`CliError::Input`] for a bad scenario (as `famsim run` names it).
pub(crate) fn system_tree(scenario_file: &Path) -> Result<Value, CliError> {
    let scenario = Scenario::load(scenario_file)?;
    let (kind, settings, params) = scenario.split()?;
    let definition =
        (kind.system)(&params, scenario_file).map_err(|e| scenario.origins.relocate(e, &params))?;
    let mut run = scenario
        .tree
        .get("run")
        .cloned()
        .unwrap_or_else(|| Value::Object(Default::default()));
    if settings.t_end_s.is_none()
        && let Some(max) = params.pointer("/setup/gait/max_duration_s")
    {
        run["t_end_s"] = max.clone();
    }
    let mut tree = serde_json::to_value(&definition)
        .map_err(|e| CliError::input(scenario_file, e.to_string()))?;
    if let Value::Object(map) = &mut tree {
        map.insert("kind".to_owned(), Value::from("system"));
        map.insert("run".to_owned(), run);
    }
    drop_nulls(&mut tree);
    Ok(tree)
}

/// Removes every `null` (an absent optional field; TOML has no null).
fn drop_nulls(tree: &mut Value) {
    match tree {
        Value::Object(map) => {
            map.retain(|_, v| !v.is_null());
            map.values_mut().for_each(drop_nulls);
        }
        Value::Array(items) => items.iter_mut().for_each(drop_nulls),
        _ => {}
    }
}

/// `famsim system`: writes the system file of `scenario_file` to `out` (`.toml` or `.json`),
/// which must not exist.
///
/// # Errors
/// [`CliError::Input`] for a bad scenario, an `--out` that exists or has another extension;
/// [`CliError::Io`] when writing.
pub(crate) fn main(scenario_file: &Path, out: &Path) -> Result<(), CliError> {
    let toml_out = match out.extension().and_then(|e| e.to_str()) {
        Some("toml") => true,
        Some("json") => false,
        _ => {
            return Err(CliError::input(
                out,
                "--out must be a new .toml or .json file",
            ));
        }
    };
    let tree = system_tree(scenario_file)?;
    let header = format!(
        "# {} written as a system file by `famsim system` (famsim {}): the same blocks, wires\n\
         # and components its kind assembles. Run it with:  famsim run {}\n",
        scenario_file.display(),
        env!("CARGO_PKG_VERSION"),
        out.display()
    );
    let text = if toml_out {
        let body = toml::to_string(&tree).map_err(|e| CliError::input(out, e.to_string()))?;
        format!("{header}{body}")
    } else {
        crate::output::json(&tree)
    };
    // Its folder made as every --out's is; the file created new, never truncated: a file
    // that exists (even one made since) is refused.
    crate::output::make_parent(out)?;
    let mut file = match std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(out)
    {
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            return Err(CliError::input(
                out,
                "refusing --out: the file exists; famsim writes a new file and overwrites nothing",
            ));
        }
        other => other.map_err(CliError::io(out))?,
    };
    if let Err(e) = std::io::Write::write_all(&mut file, text.as_bytes()) {
        // Nothing is left on error: the part written goes (the file is ours, made above).
        drop(file);
        let _ = std::fs::remove_file(out);
        return Err(CliError::io(out)(e));
    }
    sayln!(
        "system file of {} written to {}",
        scenario_file.display(),
        out.display()
    );
    Ok(())
}
