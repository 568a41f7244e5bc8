//! Outputs are built in memory and written at the very end into a fresh directory that
//! replaces the target in one rename, so a failed command never leaves partial files.
//!
//! CSV: header cells `name[unit]` (or a plain name for a sweep's parameter paths), numbers
//! in Rust's `{:e}` format (the shortest that parses back exactly), `\n` line ends; the same
//! convention as `data/figures/`.

use std::path::{Path, PathBuf};

use crate::error::CliError;

/// One column of a numeric table: name and ASCII unit.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Column {
    /// Snake-case name (or a parameter path in a sweep table).
    pub(crate) name: String,
    /// ASCII unit, `-` if dimensionless; empty for a parameter path (no brackets written).
    pub(crate) unit: String,
}

impl Column {
    /// A column `name[unit]`.
    pub(crate) fn new(name: impl Into<String>, unit: impl Into<String>) -> Column {
        Column {
            name: name.into(),
            unit: unit.into(),
        }
    }

    /// The CSV header cell.
    pub(crate) fn header(&self) -> String {
        if self.unit.is_empty() {
            self.name.clone()
        } else {
            format!("{}[{}]", self.name, self.unit)
        }
    }
}

/// A numeric table as CSV text.
pub(crate) fn csv(columns: &[Column], rows: &[Vec<f64>]) -> String {
    let mut text = columns
        .iter()
        .map(Column::header)
        .collect::<Vec<_>>()
        .join(",");
    text.push('\n');
    for row in rows {
        let cells: Vec<String> = row.iter().map(|x| format!("{x:e}")).collect();
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    text
}

/// Files to write into one output directory, held in memory until [`Outputs::commit`].
#[derive(Debug, Default)]
pub(crate) struct Outputs {
    files: Vec<(String, String)>,
}

impl Outputs {
    /// Adds file `name` (no directories) with `contents`.
    pub(crate) fn add(&mut self, name: &str, contents: String) {
        self.files.push((name.to_owned(), contents));
    }

    /// Writes every file into `out`, which must not exist, be empty, or hold an earlier famsim
    /// output (a file named `marker`); the old contents are replaced as a whole.
    ///
    /// # Errors
    /// [`CliError::Input`] if `out` is a file or a non-empty directory without `marker`;
    /// [`CliError::Io`] if writing fails (the staging directory is then removed).
    pub(crate) fn commit(self, out: &Path, marker: &str) -> Result<(), CliError> {
        if out.exists() {
            if !out.is_dir() {
                return Err(CliError::input(
                    out,
                    "the output path exists and is not a directory",
                ));
            }
            let empty = std::fs::read_dir(out)
                .map_err(CliError::io(out))?
                .next()
                .is_none();
            if !empty && !out.join(marker).is_file() {
                return Err(CliError::input(
                    out,
                    format!(
                        "refusing to replace this directory: it is not empty and holds no \
                         {marker}, so famsim did not write it; choose another --out"
                    ),
                ));
            }
        }
        let staging = staging_dir(out);
        let result = self.write_all(&staging).and_then(|()| {
            if out.exists() {
                std::fs::remove_dir_all(out).map_err(CliError::io(out))?;
            }
            std::fs::rename(&staging, out).map_err(CliError::io(out))
        });
        if result.is_err() {
            let _ = std::fs::remove_dir_all(&staging);
        }
        result
    }

    fn write_all(&self, dir: &Path) -> Result<(), CliError> {
        if dir.exists() {
            std::fs::remove_dir_all(dir).map_err(CliError::io(dir))?;
        }
        std::fs::create_dir_all(dir).map_err(CliError::io(dir))?;
        for (name, contents) in &self.files {
            let path = dir.join(name);
            std::fs::write(&path, contents).map_err(CliError::io(&path))?;
        }
        Ok(())
    }
}

/// A sibling of `out` for writing before the rename: `.<name>.famsim-partial-<pid>`.
fn staging_dir(out: &Path) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".to_owned());
    let parent = out.parent().unwrap_or(Path::new("."));
    parent.join(format!(".{name}.famsim-partial-{}", std::process::id()))
}

/// `famsim-out/<file stem>`: the default output directory for an input file.
pub(crate) fn default_out(input: &Path) -> PathBuf {
    let stem = input
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run".to_owned());
    Path::new("famsim-out").join(stem)
}

/// Pretty JSON with a trailing newline.
pub(crate) fn json(value: &impl serde::Serialize) -> String {
    let mut text = serde_json::to_string_pretty(value).unwrap_or_else(|e| format!("\"{e}\""));
    text.push('\n');
    text
}
