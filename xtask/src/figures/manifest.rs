//! `data/figures/manifest.json` and the CSV format: types, reading and writing.
//!
//! Everything here is deterministic by construction: maps are `BTreeMap`s (sorted keys), JSON is
//! pretty-printed with a trailing newline, numbers in CSV files are written with Rust's `{:e}`
//! (shortest representation that round-trips, e.g. `1.5e0`, `-2.5e-3`, `0e0`), and no file
//! contains a timestamp, hostname or absolute path.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::status::{Status, is_status};
use crate::XtaskError;

/// Value of [`Manifest::format`]; bump it when the layout changes.
pub(crate) const FORMAT: &str = "famsim-figures/1";

/// The manifest: one entry per figure, keyed (and therefore sorted) by id.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Manifest {
    /// Layout version, [`FORMAT`].
    pub(crate) format: String,
    /// Figure id (`"fig08"`) → entry.
    pub(crate) figures: BTreeMap<String, FigureEntry>,
}

impl Default for Manifest {
    fn default() -> Manifest {
        Manifest {
            format: FORMAT.to_owned(),
            figures: BTreeMap::new(),
        }
    }
}

/// Resolution a figure was generated at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum Resolution {
    /// `cargo xtask figures` (the committed data).
    Full,
    /// `cargo xtask figures --quick`.
    Quick,
}

/// What one figure produced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FigureEntry {
    /// The dissertation's caption (from the registry).
    pub(crate) caption: String,
    /// Full or quick.
    pub(crate) resolution: Resolution,
    /// Parameter sets, scenarios and solver settings, as recorded by `FigureCtx::input`.
    pub(crate) inputs: BTreeMap<String, serde_json::Value>,
    /// Solver statistics and similar by-products, as recorded by `FigureCtx::stats`.
    pub(crate) stats: BTreeMap<String, serde_json::Value>,
    /// Table name → table description.
    pub(crate) tables: BTreeMap<String, TableEntry>,
    /// Scalar validation values, as recorded by `FigureCtx::value`.
    pub(crate) values: BTreeMap<String, ValueEntry>,
    /// Free-text notes, in the order they were added.
    pub(crate) notes: Vec<String>,
    /// Schematic drawings (`FigureCtx::drawing`): name → SVG. Omitted when empty.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub(crate) drawings: BTreeMap<String, DrawingEntry>,
    /// Text listings (`FigureCtx::listing`, e.g. a wire list): name → CSV of text cells.
    /// Omitted when empty.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub(crate) listings: BTreeMap<String, ListingEntry>,
}

/// One schematic drawing: an SVG drawn from the model (not a plot of a table).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DrawingEntry {
    /// SVG path relative to `data/figures/` (`"fig20/wiring.svg"`).
    pub(crate) plot: String,
}

/// One text listing: a CSV whose cells are text (names), not numbers.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ListingEntry {
    /// CSV path relative to `data/figures/` (`"fig20/wires.csv"`).
    pub(crate) file: String,
    /// Header cells, snake case, in file order.
    pub(crate) columns: Vec<String>,
    /// Number of data rows (without the header).
    pub(crate) n_rows: usize,
}

/// One CSV table (and its SVG plot).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TableEntry {
    /// CSV path relative to `data/figures/` (`"fig08/force.csv"`).
    pub(crate) file: String,
    /// SVG path relative to `data/figures/` (`"fig08/force.svg"`).
    pub(crate) plot: String,
    /// Columns in file order.
    pub(crate) columns: Vec<ColumnEntry>,
    /// Number of data rows (without the header).
    pub(crate) n_rows: usize,
}

/// One column: name and ASCII unit, as in the CSV header `name[unit]`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ColumnEntry {
    /// Snake-case name without unit suffix (`"contraction"`).
    pub(crate) name: String,
    /// ASCII unit (`"-"`, `"N"`, `"m^3/s"`).
    pub(crate) unit: String,
}

impl ColumnEntry {
    /// The CSV header cell, `name[unit]`.
    pub(crate) fn header(&self) -> String {
        format!("{}[{}]", self.name, self.unit)
    }
}

/// A scalar validation value with its unit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ValueEntry {
    /// ASCII unit.
    pub(crate) unit: String,
    /// The value (finite).
    pub(crate) value: f64,
}

/// Reads a manifest; a missing file is an empty manifest (no figures committed yet).
pub(crate) fn read_manifest(path: &Path) -> Result<Manifest, XtaskError> {
    let text = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Manifest::default()),
        Err(e) => return Err(XtaskError::io(path)(e)),
    };
    let manifest: Manifest = serde_json::from_str(&text).map_err(|source| XtaskError::Json {
        what: path.display().to_string(),
        source,
    })?;
    if manifest.format != FORMAT {
        return Err(XtaskError::Invalid(format!(
            "{}: format `{}`, expected `{FORMAT}`",
            path.display(),
            manifest.format
        )));
    }
    Ok(manifest)
}

/// Writes a manifest: pretty JSON, sorted keys, trailing newline.
pub(crate) fn write_manifest(path: &Path, manifest: &Manifest) -> Result<(), XtaskError> {
    let mut text = serde_json::to_string_pretty(manifest).map_err(|source| XtaskError::Json {
        what: path.display().to_string(),
        source,
    })?;
    text.push('\n');
    std::fs::write(path, text).map_err(XtaskError::io(path))
}

/// Formats one CSV number: `{:e}`, the shortest representation that parses back exactly; an
/// undefined value (NaN) is an empty cell.
pub(crate) fn format_number(x: f64) -> String {
    if x.is_nan() {
        // An undefined value (FigureCtx::table admits it only beside its `_status` code).
        String::new()
    } else {
        format!("{x:e}")
    }
}

/// Writes a CSV table: header `name[unit],...`, then one line per row, `\n` line ends; a
/// `_status` column holds the status's name ([`Status::name`]).
pub(crate) fn write_csv<R: AsRef<[f64]>>(
    path: &Path,
    columns: &[ColumnEntry],
    rows: &[R],
) -> Result<(), XtaskError> {
    let mut text = columns
        .iter()
        .map(ColumnEntry::header)
        .collect::<Vec<_>>()
        .join(",");
    text.push('\n');
    for row in rows {
        let cells: Vec<String> = row
            .as_ref()
            .iter()
            .zip(columns)
            .map(|(&x, column)| match Status::from_code(x) {
                Some(status) if is_status(&column.name) => status.name().to_owned(),
                _ => format_number(x),
            })
            .collect();
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    std::fs::write(path, text).map_err(XtaskError::io(path))
}

/// Writes a text listing: header, then one line per row, cells joined by `,`, `\n` line ends.
/// The caller has checked that no cell contains a comma, quote or line break.
pub(crate) fn write_listing(
    path: &Path,
    columns: &[String],
    rows: &[Vec<String>],
) -> Result<(), XtaskError> {
    let mut text = columns.join(",");
    text.push('\n');
    for row in rows {
        text.push_str(&row.join(","));
        text.push('\n');
    }
    std::fs::write(path, text).map_err(XtaskError::io(path))
}

/// A text listing read back: header cells and rows of text cells, checked rectangular.
pub(crate) fn read_listing(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>), XtaskError> {
    let text = std::fs::read_to_string(path).map_err(XtaskError::io(path))?;
    let mut lines = text.lines();
    let Some(header) = lines.next() else {
        return Err(XtaskError::Invalid(format!(
            "{}: empty file",
            path.display()
        )));
    };
    let header: Vec<String> = header.split(',').map(str::to_owned).collect();
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let row: Vec<String> = line.split(',').map(str::to_owned).collect();
        if row.len() != header.len() {
            return Err(XtaskError::Invalid(format!(
                "{}:{}: {} cells, header has {}",
                path.display(),
                i + 2,
                row.len(),
                header.len()
            )));
        }
        rows.push(row);
    }
    Ok((header, rows))
}

/// A CSV table read back: header cells and rows of numbers.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CsvTable {
    /// Header cells (`name[unit]`).
    pub(crate) header: Vec<String>,
    /// Data rows, each as long as the header.
    pub(crate) rows: Vec<Vec<f64>>,
}

/// Reads a CSV table written by [`write_csv`], checking that it is rectangular and finite; an
/// empty cell (an undefined value) reads as NaN, a status name as its code.
pub(crate) fn read_csv(path: &Path) -> Result<CsvTable, XtaskError> {
    let text = std::fs::read_to_string(path).map_err(XtaskError::io(path))?;
    let mut lines = text.lines();
    let header: Vec<String> = match lines.next() {
        Some(line) => line.split(',').map(str::to_owned).collect(),
        None => {
            return Err(XtaskError::Invalid(format!(
                "{}: empty file",
                path.display()
            )));
        }
    };
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let line_no = i + 2;
        let row = line
            .split(',')
            .zip(
                // Past the header's end (a ragged row, refused below) no column is a status.
                header
                    .iter()
                    .map(|h| is_status(h.split('[').next().unwrap_or(h)))
                    .chain(std::iter::repeat(false)),
            )
            .map(|(cell, status_column)| match cell.parse::<f64>() {
                _ if cell.is_empty() => Ok(f64::NAN),
                Ok(x) if x.is_finite() && !status_column => Ok(x),
                _ if status_column => Status::from_name(cell).map(Status::code).ok_or_else(|| {
                    XtaskError::Invalid(format!(
                        "{}:{line_no}: `{cell}` is not a status (defined, \
                         no_periodic_steady_state, did_not_complete, no_energy_in)",
                        path.display()
                    ))
                }),
                _ => Err(XtaskError::Invalid(format!(
                    "{}:{line_no}: `{cell}` is not a finite number",
                    path.display()
                ))),
            })
            .collect::<Result<Vec<f64>, XtaskError>>()?;
        if row.len() != header.len() {
            return Err(XtaskError::Invalid(format!(
                "{}:{line_no}: {} cells, header has {}",
                path.display(),
                row.len(),
                header.len()
            )));
        }
        rows.push(row);
    }
    Ok(CsvTable { header, rows })
}

/// Value of [`Reproduction::format`]; bump it when the layout changes.
pub(crate) const REPRODUCTION_FORMAT: &str = "famsim-reproduction/1";

/// `data/reproduction.json`: the verdict on each quantitative claim of the dissertation
/// (reconstruction §3, ids `T1`…), gathered from the figures that check them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Reproduction {
    /// Layout version, [`REPRODUCTION_FORMAT`].
    pub(crate) format: String,
    /// Claims sorted by the number in their id (`T2` before `T10`); the readings of one claim
    /// in the order their figure recorded them.
    pub(crate) claims: Vec<ClaimEntry>,
}

impl Default for Reproduction {
    fn default() -> Reproduction {
        Reproduction {
            format: REPRODUCTION_FORMAT.to_owned(),
            claims: Vec::new(),
        }
    }
}

/// Whether the model reproduces a claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum Verdict {
    /// The model data satisfy the claim (by the criterion in `criterion`).
    Holds,
    /// They do not; `criterion` says by how much.
    DoesNotHold,
    /// The model cannot check it (missing data, experiment only).
    NotCheckable,
}

impl Verdict {
    /// [`Verdict::Holds`] if `holds`, else [`Verdict::DoesNotHold`]: a checkable claim's verdict.
    pub(crate) fn of(holds: bool) -> Verdict {
        if holds {
            Verdict::Holds
        } else {
            Verdict::DoesNotHold
        }
    }
}

/// One claim's verdict, as recorded by `FigureCtx::claim`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ClaimEntry {
    /// Claim id, `T<n>` (reconstruction §3).
    pub(crate) id: String,
    /// The model reading the verdict is under, for a claim reported under more than one
    /// (`"slack_braid"`, `"contact_at_threshold"`: the Ch. III lag readings); absent otherwise.
    /// A claim is identified by its id and reading ([`ClaimEntry::key`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) reading: Option<String>,
    /// Figure that checks it (`"fig27"`).
    pub(crate) figure: String,
    /// The claim, paraphrased from the dissertation.
    pub(crate) text: String,
    /// The dissertation's number, if it gives one.
    pub(crate) dissertation_value: Option<f64>,
    /// The model's number for the same quantity, if there is one.
    pub(crate) model_value: Option<f64>,
    /// ASCII unit of both numbers (`"-"` if dimensionless or none).
    pub(crate) unit: String,
    /// How the verdict was decided (the test applied and the tolerance).
    pub(crate) criterion: String,
    /// The verdict.
    pub(crate) verdict: Verdict,
    /// Whether any model parameter was calibrated to this claim (then it is not evidence).
    pub(crate) calibrated: bool,
    /// Where the model's parameters come from (dissertation table, or documented assumption).
    pub(crate) basis: String,
}

impl ClaimEntry {
    /// What identifies the claim: its id, and its reading in parentheses if it has one
    /// (`"T24"`, `"T24 (contact_at_threshold)"`).
    pub(crate) fn key(&self) -> String {
        match &self.reading {
            Some(reading) => format!("{} ({reading})", self.id),
            None => self.id.clone(),
        }
    }
}

/// Sort key of a claim id or [`ClaimEntry::key`]: the number after `T`, then the whole text.
/// Sorted by id (a stable sort), the readings of one claim keep the order their figure
/// recorded them in.
pub(crate) fn claim_order(key: &str) -> (u64, String) {
    let digits: String = key
        .strip_prefix('T')
        .unwrap_or("")
        .chars()
        .take_while(char::is_ascii_digit)
        .collect();
    (digits.parse().unwrap_or(u64::MAX), key.to_owned())
}

/// Reads `reproduction.json`; a missing file has no claims.
pub(crate) fn read_reproduction(path: &Path) -> Result<Reproduction, XtaskError> {
    let text = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Reproduction::default()),
        Err(e) => return Err(XtaskError::io(path)(e)),
    };
    let file: Reproduction = serde_json::from_str(&text).map_err(|source| XtaskError::Json {
        what: path.display().to_string(),
        source,
    })?;
    if file.format != REPRODUCTION_FORMAT {
        return Err(XtaskError::Invalid(format!(
            "{}: format `{}`, expected `{REPRODUCTION_FORMAT}`",
            path.display(),
            file.format
        )));
    }
    Ok(file)
}

/// Writes `reproduction.json` with the claims sorted by id: pretty JSON, trailing newline.
pub(crate) fn write_reproduction(path: &Path, file: &Reproduction) -> Result<(), XtaskError> {
    let mut sorted = file.clone();
    sorted.claims.sort_by_key(|c| claim_order(&c.id));
    let mut text = serde_json::to_string_pretty(&sorted).map_err(|source| XtaskError::Json {
        what: path.display().to_string(),
        source,
    })?;
    text.push('\n');
    std::fs::write(path, text).map_err(XtaskError::io(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A status is written as its word and read back as its code; a number in a status column
    /// (a code a reader could take for an efficiency) and a word anywhere else are refused.
    #[test]
    fn status_cells_are_words() {
        let dir = crate::figures::test_dir("status-words");
        let path = dir.join("t.csv");
        let columns = [
            ColumnEntry {
                name: "efficiency".into(),
                unit: "-".into(),
            },
            ColumnEntry {
                name: "efficiency_status".into(),
                unit: "-".into(),
            },
        ];
        write_csv(&path, &columns, &[[0.5, 0.0], [f64::NAN, 2.0]]).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            text,
            "efficiency[-],efficiency_status[-]\n5e-1,defined\n,did_not_complete\n"
        );
        let table = read_csv(&path).unwrap();
        assert_eq!(table.rows[0], vec![0.5, 0.0]);
        assert!(table.rows[1][0].is_nan() && table.rows[1][1] == 2.0);
        for bad in ["5e-1,2e0\n", "defined,defined\n"] {
            std::fs::write(&path, format!("efficiency[-],efficiency_status[-]\n{bad}")).unwrap();
            assert!(read_csv(&path).is_err(), "{bad}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
