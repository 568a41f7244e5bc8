//! [`FigureCtx`]: what a figure function writes its results through.
//!
//! A figure function receives `&mut FigureCtx`, reads [`FigureCtx::quick`] to pick its
//! resolution, and records everything it produces:
//!
//! | call | goes to |
//! |---|---|
//! | [`FigureCtx::input`]`(name, &params)` | manifest `inputs.<name>` (parameter sets, scenario, solver settings) |
//! | [`FigureCtx::table`]`(name, &columns, &rows)` | `<id>/<name>.csv`, `<id>/<name>.svg`, manifest `tables.<name>` |
//! | [`FigureCtx::value`]`(name, unit, x)` | manifest `values.<name>` (scalar validation values) |
//! | [`FigureCtx::stats`]`(name, &stats)` | manifest `stats.<name>` (solver statistics) |
//! | [`FigureCtx::note`]`(text)` | manifest `notes` |
//! | [`FigureCtx::claim`]`(Claim { .. })` | `data/reproduction.json` (one entry per dissertation claim `T<n>`) |
//! | [`FigureCtx::claim_under`]`(reading, Claim { .. })` | `data/reproduction.json` (one entry per claim and model reading) |
//! | [`FigureCtx::drawing`]`(name, draw)` | `<id>/<name>.svg`, manifest `drawings.<name>` (a schematic drawn from the model) |
//! | [`FigureCtx::listing`]`(name, &columns, rows)` | `<id>/<name>.csv` of text cells, manifest `listings.<name>` (a wire list) |
//!
//! and runs its expensive loops through [`FigureCtx::sweep`]: an order-preserving parallel map
//! (rayon) with a progress bar, whose points count as the simulations the figure ran (the
//! runner's one-line summary; [`FigureCtx::simulations`] counts runs made outside a sweep).
//!
//! Names (tables, columns, inputs, values) are snake case (`[a-z][a-z0-9_]*`), units are ASCII
//! without spaces, commas or brackets (`"-"`, `"N"`, `"m^3/s"`, style guide P11), and every
//! number must be finite: a figure that would write NaN or infinity fails with its id, table,
//! row and column instead. The one exception is an undefined value (an efficiency the run does
//! not define): NaN in column `x` where the row's `x_status` code (see [`Status`]) is not
//! [`Status::Defined`]; the CSV cell is empty. A `*_status` column must hold status codes and
//! pair with a column of its table. Each name may be used once per figure.

use std::collections::BTreeMap;
use std::path::PathBuf;

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use sim_core::Signal;

use super::inputs::Edit;
use super::manifest::{
    self, ClaimEntry, ColumnEntry, DrawingEntry, FigureEntry, ListingEntry, Resolution, TableEntry,
    ValueEntry, Verdict,
};
use super::plot;
use super::status::{STATUS_SUFFIX, Status, is_status};
use crate::XtaskError;

/// The output side of one figure run. See the module doc for the API at a glance.
///
/// ```ignore
/// /// Fig. 8: blocked force vs. contraction at three pressures.
/// pub(crate) fn fig08(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
///     let params: FamParams = load_params("data/params/fam_a.json")?;
///     ctx.input("fam", &params)?;
///     let n_points = ctx.resolution(11, 201);
///     let rows: Vec<[f64; 2]> = (0..n_points).map(|i| { /* public API call */ }).collect();
///     ctx.table("force", &[Signal::new("contraction", "-"), Signal::new("force", "N")], &rows)?;
///     ctx.value("max_force", "N", rows[0][1])
/// }
/// ```
#[derive(Debug)]
pub(crate) struct FigureCtx {
    /// Cheap resolution requested (`--quick`): use fewer points, coarser tolerances.
    ///
    /// The committed data is always full resolution; quick output never lands in `data/`.
    pub(crate) quick: bool,
    id: &'static str,
    /// Directory of this figure's files, `<out>/<id>/`.
    dir: PathBuf,
    entry: FigureEntry,
    n_rows_total: usize,
    n_simulations: usize,
    claims: Vec<ClaimEntry>,
    /// Where sweep progress bars are drawn (hidden unless stderr is a terminal).
    progress: MultiProgress,
    /// Replacements applied to the parameter files it reads (`cargo xtask sensitivity`; none
    /// for `cargo xtask figures`).
    edits: Vec<Edit>,
}

/// What a finished figure run hands back to the runner.
#[derive(Debug)]
pub(super) struct FigureOutput {
    /// The figure's manifest entry.
    pub(super) entry: FigureEntry,
    /// Rows written over all tables.
    pub(super) n_rows: usize,
    /// Simulations run: sweep points plus [`FigureCtx::simulations`] counts.
    pub(super) n_simulations: usize,
    /// The claims the figure recorded.
    pub(super) claims: Vec<ClaimEntry>,
}

/// A dissertation claim checked by a figure, for [`FigureCtx::claim`].
///
/// Never adjust a model to make a claim hold: report a miss as [`Verdict::DoesNotHold`] with
/// the reason in `criterion`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Claim<'a> {
    /// `T<n>`, the id of reconstruction §3.
    pub(crate) id: &'a str,
    /// The claim, paraphrased.
    pub(crate) text: &'a str,
    /// The dissertation's number, if any.
    pub(crate) dissertation_value: Option<f64>,
    /// The model's number for the same quantity, if any.
    pub(crate) model_value: Option<f64>,
    /// ASCII unit of both numbers.
    pub(crate) unit: &'a str,
    /// The test applied (and its tolerance), with the numbers behind the verdict.
    pub(crate) criterion: String,
    /// Verdict.
    pub(crate) verdict: Verdict,
    /// Whether a model parameter was calibrated to this claim.
    pub(crate) calibrated: bool,
    /// Where the parameters come from.
    pub(crate) basis: &'a str,
}

impl FigureCtx {
    /// A context writing into `dir` (which must exist) for figure `id`.
    pub(super) fn new(id: &'static str, caption: &str, dir: PathBuf, quick: bool) -> FigureCtx {
        FigureCtx {
            quick,
            id,
            dir,
            entry: FigureEntry {
                caption: caption.to_owned(),
                resolution: if quick {
                    Resolution::Quick
                } else {
                    Resolution::Full
                },
                inputs: BTreeMap::new(),
                stats: BTreeMap::new(),
                tables: BTreeMap::new(),
                values: BTreeMap::new(),
                notes: Vec::new(),
                drawings: BTreeMap::new(),
                listings: BTreeMap::new(),
            },
            n_rows_total: 0,
            n_simulations: 0,
            claims: Vec::new(),
            progress: MultiProgress::with_draw_target(ProgressDrawTarget::hidden()),
            edits: Vec::new(),
        }
    }

    /// Applies `edits` to every parameter file the figure reads ([`super::inputs::load_params`]).
    pub(super) fn with_edits(mut self, edits: Vec<Edit>) -> FigureCtx {
        self.edits = edits;
        self
    }

    /// The replacements applied to the parameter files (see [`FigureCtx::with_edits`]).
    pub(super) fn edits(&self) -> &[Edit] {
        &self.edits
    }

    /// Draws this figure's sweep progress bars in `progress` (the runner's, shared by every
    /// figure) instead of nowhere.
    pub(super) fn with_progress(mut self, progress: MultiProgress) -> FigureCtx {
        self.progress = progress;
        self
    }

    /// Evaluates `f` at every point of `points` in parallel (rayon) and returns the results
    /// **in the order of `points`**, so tables built from them are byte-for-byte the same as
    /// from a serial loop, on any number of threads.
    ///
    /// `f` must not depend on evaluation order (it sees one point, never the context); each
    /// point counts as one simulation in the runner's summary. A progress bar (figure id,
    /// points done) is drawn while it runs if stderr is a terminal. If any point fails, the
    /// error of the **first** failing point in `points` order is returned (all points are
    /// still evaluated), so the message is deterministic too.
    ///
    /// ```ignore
    /// let pressures_pa: Vec<f64> = linspace(1e5, 6e5, ctx.resolution(5, 51)).collect();
    /// let runs = ctx.sweep(&pressures_pa, |&p| simulate(&params, p).map_err(XtaskError::model))?;
    /// ```
    ///
    /// Sweeps may be nested inside figures that run in parallel (rayon shares one pool).
    ///
    /// # Errors
    /// The first error returned by `f`, in `points` order.
    pub(crate) fn sweep<P, T, F>(&mut self, points: &[P], f: F) -> Result<Vec<T>, XtaskError>
    where
        P: Sync,
        T: Send,
        F: Fn(&P) -> Result<T, XtaskError> + Sync,
    {
        let bar = self.progress.add(ProgressBar::new(points.len() as u64));
        bar.set_style(
            ProgressStyle::with_template("{prefix:>6} {bar:30} {pos}/{len} sweep points {elapsed}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.set_prefix(self.id);
        let results: Vec<Result<T, XtaskError>> = points
            .par_iter()
            .map(|p| {
                let result = f(p);
                bar.inc(1);
                result
            })
            .collect();
        bar.finish_and_clear();
        self.progress.remove(&bar);
        self.n_simulations += points.len();
        results.into_iter().collect()
    }

    /// Counts `n` simulations run outside [`FigureCtx::sweep`] for the runner's summary.
    pub(crate) fn simulations(&mut self, n: usize) {
        self.n_simulations += n;
    }

    /// `quick` in quick mode, else `full`: `let n_points = ctx.resolution(11, 201);`.
    pub(crate) fn resolution<T>(&self, quick: T, full: T) -> T {
        if self.quick { quick } else { full }
    }

    /// Records an input (parameter set, scenario, solver settings) in the manifest under `name`.
    ///
    /// # Errors
    /// [`XtaskError::Invalid`] for a bad or repeated name, [`XtaskError::Json`] if `value`
    /// does not serialize.
    pub(crate) fn input(&mut self, name: &str, value: &impl Serialize) -> Result<(), XtaskError> {
        let json = to_json(name, value)?;
        insert_once(&mut self.entry.inputs, "input", name, json)
    }

    /// Records solver statistics (step counts, Jacobian evaluations, ...) under `name`.
    ///
    /// Unlike inputs they are outputs of the run; `--check` compares them like table numbers.
    ///
    /// # Errors
    /// As [`FigureCtx::input`].
    pub(crate) fn stats(&mut self, name: &str, value: &impl Serialize) -> Result<(), XtaskError> {
        let json = to_json(name, value)?;
        insert_once(&mut self.entry.stats, "stats", name, json)
    }

    /// Writes table `name`: `<id>/<name>.csv` with header cells `column[unit]`, its SVG plot
    /// `<id>/<name>.svg` (first column on x, the others as y series), and its manifest entry.
    ///
    /// `rows` may be `&[Vec<f64>]` or `&[[f64; N]]`; every row has one number per column.
    ///
    /// # Errors
    /// [`XtaskError::Invalid`] for a bad or repeated name, no columns, a repeated column, a
    /// row of the wrong length, or a non-finite number (naming row and column);
    /// [`XtaskError::Io`] or [`XtaskError::Plot`] if a file cannot be written.
    pub(crate) fn table<R: AsRef<[f64]>>(
        &mut self,
        name: &str,
        columns: &[Signal],
        rows: &[R],
    ) -> Result<(), XtaskError> {
        // "Fig. 10: efficiency" (the figure's number and the table's name in words).
        let label = match (self.id.strip_prefix("fig"), self.id.strip_prefix("ex")) {
            (Some(number), _) => format!("Fig. {number}"),
            (None, Some(number)) => format!("Example {number}"),
            (None, None) => self.id.to_owned(),
        };
        let title = format!("{label}: {}", super::reader::words(name));
        self.table_with_plot(name, columns, rows, |svg, entries| {
            plot::render(svg, &title, entries, rows)
        })
    }

    /// Writes table `name` as [`FigureCtx::table`] does, but its SVG `<id>/<name>.svg` is drawn
    /// by `draw` (for example a heatmap of a table over two variables) instead of the line plot.
    ///
    /// # Errors
    /// As [`FigureCtx::table`]; [`XtaskError::Plot`] with the message of `draw`.
    pub(crate) fn table_drawn<R: AsRef<[f64]>>(
        &mut self,
        name: &str,
        columns: &[Signal],
        rows: &[R],
        draw: impl FnOnce(&std::path::Path) -> Result<(), String>,
    ) -> Result<(), XtaskError> {
        self.table_with_plot(name, columns, rows, |svg, _| {
            draw(svg).map_err(|message| XtaskError::Plot {
                path: svg.to_path_buf(),
                message,
            })
        })
    }

    fn table_with_plot<R: AsRef<[f64]>>(
        &mut self,
        name: &str,
        columns: &[Signal],
        rows: &[R],
        plot: impl FnOnce(&std::path::Path, &[ColumnEntry]) -> Result<(), XtaskError>,
    ) -> Result<(), XtaskError> {
        check_name("table", name)?;
        if self.entry.tables.contains_key(name) {
            return Err(XtaskError::Invalid(format!("table `{name}` written twice")));
        }
        self.check_file_name(name)?;
        if columns.is_empty() {
            return Err(XtaskError::Invalid(format!(
                "table `{name}` has no columns"
            )));
        }
        for (j, column) in columns.iter().enumerate() {
            check_name("column", column.name)?;
            check_unit(column.unit)?;
            if columns[..j].iter().any(|c| c.name == column.name) {
                return Err(XtaskError::Invalid(format!(
                    "table `{name}`: column `{}` appears twice",
                    column.name
                )));
            }
            if let Some(base) = column.name.strip_suffix(STATUS_SUFFIX)
                && !columns.iter().any(|c| c.name == base)
            {
                return Err(XtaskError::Invalid(format!(
                    "table `{name}`: status column `{}` has no column `{base}`",
                    column.name
                )));
            }
        }
        for (i, row) in rows.iter().enumerate() {
            let row = row.as_ref();
            if row.len() != columns.len() {
                return Err(XtaskError::Invalid(format!(
                    "table `{name}` row {i}: {} numbers for {} columns",
                    row.len(),
                    columns.len()
                )));
            }
            if let Some(j) = (0..row.len())
                .find(|&j| is_status(columns[j].name) && Status::from_code(row[j]).is_none())
            {
                return Err(XtaskError::Invalid(format!(
                    "table `{name}` row {i} column `{}`: {} is not a status code (0 defined, \
                     1 no periodic steady state, 2 did not complete, 3 no energy in)",
                    columns[j].name, row[j]
                )));
            }
            if let Some(j) = (0..row.len()).find(|&j| !admissible(columns, row, j)) {
                return Err(XtaskError::Invalid(format!(
                    "table `{name}` row {i} column `{}`: non-finite value {} (an undefined \
                     value is NaN beside a `{}{STATUS_SUFFIX}` code other than 0)",
                    columns[j].name, row[j], columns[j].name
                )));
            }
        }
        let column_entries: Vec<ColumnEntry> = columns
            .iter()
            .map(|c| ColumnEntry {
                name: c.name.to_owned(),
                unit: c.unit.to_owned(),
            })
            .collect();
        let csv = self.dir.join(format!("{name}.csv"));
        manifest::write_csv(&csv, &column_entries, rows)?;
        let svg = self.dir.join(format!("{name}.svg"));
        plot(&svg, &column_entries)?;
        self.n_rows_total += rows.len();
        self.entry.tables.insert(
            name.to_owned(),
            TableEntry {
                file: format!("{}/{name}.csv", self.id),
                plot: format!("{}/{name}.svg", self.id),
                columns: column_entries,
                n_rows: rows.len(),
            },
        );
        Ok(())
    }

    /// Writes schematic `name`: `draw` renders the SVG file at the path it is given
    /// (`<id>/<name>.svg`) and reports failure as a message; the manifest lists it under
    /// `drawings.<name>` and the gallery shows it. A drawing should be drawn from the model
    /// (an assembly's wiring, a linkage's poses), so it cannot drift from it.
    ///
    /// # Errors
    /// [`XtaskError::Invalid`] for a bad or repeated name (shared with tables), or
    /// [`XtaskError::Plot`] with the message of `draw`.
    pub(crate) fn drawing(
        &mut self,
        name: &str,
        draw: impl FnOnce(&std::path::Path) -> Result<(), String>,
    ) -> Result<(), XtaskError> {
        self.check_file_name(name)?;
        let svg = self.dir.join(format!("{name}.svg"));
        draw(&svg).map_err(|message| XtaskError::Plot {
            path: svg.clone(),
            message,
        })?;
        self.entry.drawings.insert(
            name.to_owned(),
            DrawingEntry {
                plot: format!("{}/{name}.svg", self.id),
            },
        );
        Ok(())
    }

    /// Writes listing `name`: `<id>/<name>.csv` with snake-case header cells `columns` and one
    /// line of text cells per row (names, not numbers: a wire list), and its manifest entry
    /// `listings.<name>`. `--check` compares listings exactly.
    ///
    /// # Errors
    /// [`XtaskError::Invalid`] for a bad or repeated name, a bad or repeated column, a row of
    /// the wrong length, or a cell that is empty or holds a comma, quote, or line break.
    pub(crate) fn listing(
        &mut self,
        name: &str,
        columns: &[&str],
        rows: &[Vec<String>],
    ) -> Result<(), XtaskError> {
        self.check_file_name(name)?;
        if columns.is_empty() {
            return Err(XtaskError::Invalid(format!(
                "listing `{name}` has no columns"
            )));
        }
        for (j, column) in columns.iter().enumerate() {
            check_name("column", column)?;
            if columns[..j].contains(column) {
                return Err(XtaskError::Invalid(format!(
                    "listing `{name}`: column `{column}` appears twice"
                )));
            }
        }
        for (i, row) in rows.iter().enumerate() {
            if row.len() != columns.len() {
                return Err(XtaskError::Invalid(format!(
                    "listing `{name}` row {i}: {} cells for {} columns",
                    row.len(),
                    columns.len()
                )));
            }
            if let Some(j) = row
                .iter()
                .position(|c| c.is_empty() || c.contains([',', '"', '\n', '\r']))
            {
                return Err(XtaskError::Invalid(format!(
                    "listing `{name}` row {i} column `{}`: cell `{}` is empty or holds a comma, \
                     quote or line break",
                    columns[j], row[j]
                )));
            }
        }
        let columns: Vec<String> = columns.iter().map(|c| (*c).to_owned()).collect();
        let csv = self.dir.join(format!("{name}.csv"));
        manifest::write_listing(&csv, &columns, rows)?;
        self.n_rows_total += rows.len();
        self.entry.listings.insert(
            name.to_owned(),
            ListingEntry {
                file: format!("{}/{name}.csv", self.id),
                columns,
                n_rows: rows.len(),
            },
        );
        Ok(())
    }

    /// A table, drawing or listing name: snake case and not yet used by any of them (they
    /// share the figure's directory).
    fn check_file_name(&self, name: &str) -> Result<(), XtaskError> {
        check_name("file", name)?;
        if self.entry.tables.contains_key(name)
            || self.entry.drawings.contains_key(name)
            || self.entry.listings.contains_key(name)
        {
            return Err(XtaskError::Invalid(format!("`{name}` written twice")));
        }
        Ok(())
    }

    /// Records a scalar validation value (a peak force, an efficiency, an error norm, ...).
    ///
    /// # Errors
    /// [`XtaskError::Invalid`] for a bad or repeated name, a bad unit, a non-finite value or
    /// a `*_status` value that is not a status code.
    pub(crate) fn value(&mut self, name: &str, unit: &str, value: f64) -> Result<(), XtaskError> {
        check_unit(unit)?;
        if !value.is_finite() {
            return Err(XtaskError::Invalid(format!("value `{name}` is {value}")));
        }
        if is_status(name) && Status::from_code(value).is_none() {
            return Err(XtaskError::Invalid(format!(
                "value `{name}`: {value} is not a status code"
            )));
        }
        let entry = ValueEntry {
            unit: unit.to_owned(),
            value,
        };
        insert_once(&mut self.entry.values, "value", name, entry)
    }

    /// Appends a free-text note (an assumption, a deviation from the dissertation, ...).
    pub(crate) fn note(&mut self, text: impl Into<String>) {
        self.entry.notes.push(text.into());
    }

    /// Records the verdict on dissertation claim `claim.id` for `data/reproduction.json`.
    ///
    /// # Errors
    /// [`XtaskError::Invalid`] for an id that is not `T<n>`, a claim recorded twice, a bad
    /// unit, a non-finite number or an empty text or criterion.
    pub(crate) fn claim(&mut self, claim: Claim<'_>) -> Result<(), XtaskError> {
        self.record_claim(claim, None)
    }

    /// Records the verdict on claim `claim.id` under model reading `reading` (a claim reported
    /// under several readings, one entry each; see `ClaimEntry::reading`).
    ///
    /// # Errors
    /// As [`FigureCtx::claim`], and for an empty reading.
    pub(crate) fn claim_under(
        &mut self,
        reading: &str,
        claim: Claim<'_>,
    ) -> Result<(), XtaskError> {
        if reading.trim().is_empty() {
            return Err(XtaskError::Invalid(format!(
                "claim `{}`: empty reading",
                claim.id
            )));
        }
        self.record_claim(claim, Some(reading.to_owned()))
    }

    fn record_claim(
        &mut self,
        claim: Claim<'_>,
        reading: Option<String>,
    ) -> Result<(), XtaskError> {
        let digits = claim.id.strip_prefix('T').unwrap_or("");
        if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
            return Err(XtaskError::Invalid(format!(
                "claim id `{}` is not T<n>",
                claim.id
            )));
        }
        if self
            .claims
            .iter()
            .any(|c| c.id == claim.id && c.reading == reading)
        {
            return Err(XtaskError::Invalid(format!(
                "claim `{}` recorded twice",
                claim.id
            )));
        }
        check_unit(claim.unit)?;
        for value in [claim.dissertation_value, claim.model_value]
            .into_iter()
            .flatten()
        {
            if !value.is_finite() {
                return Err(XtaskError::Invalid(format!(
                    "claim `{}`: value {value}",
                    claim.id
                )));
            }
        }
        if claim.text.trim().is_empty() || claim.criterion.trim().is_empty() {
            return Err(XtaskError::Invalid(format!(
                "claim `{}` needs a text and a criterion",
                claim.id
            )));
        }
        self.claims.push(ClaimEntry {
            id: claim.id.to_owned(),
            reading,
            figure: self.id.to_owned(),
            text: claim.text.to_owned(),
            dissertation_value: claim.dissertation_value,
            model_value: claim.model_value,
            unit: claim.unit.to_owned(),
            criterion: claim.criterion,
            verdict: claim.verdict,
            calibrated: claim.calibrated,
            basis: claim.basis.to_owned(),
        });
        Ok(())
    }

    /// Ends the run: the manifest entry, rows and simulations counted, and the claims.
    ///
    /// # Errors
    /// [`XtaskError::Invalid`] if the figure wrote no table and no listing.
    pub(super) fn finish(self) -> Result<FigureOutput, XtaskError> {
        if self.entry.tables.is_empty() && self.entry.listings.is_empty() {
            return Err(XtaskError::Invalid("the figure wrote no table".to_owned()));
        }
        Ok(FigureOutput {
            entry: self.entry,
            n_rows: self.n_rows_total,
            n_simulations: self.n_simulations,
            claims: self.claims,
        })
    }
}

/// The undefined cell (NaN) of column `j` is admissible where the row's `<column>_status` code
/// is a reason (not [`Status::Defined`], docs/FIGURES.md); every other cell must be finite.
fn admissible(columns: &[Signal], row: &[f64], j: usize) -> bool {
    let x = row[j];
    if x.is_finite() {
        return true;
    }
    let code = format!("{}{STATUS_SUFFIX}", columns[j].name);
    x.is_nan()
        && columns
            .iter()
            .position(|c| c.name == code)
            .and_then(|k| Status::from_code(row[k]))
            .is_some_and(|s| s != Status::Defined)
}

fn to_json(name: &str, value: &impl Serialize) -> Result<serde_json::Value, XtaskError> {
    serde_json::to_value(value).map_err(|source| XtaskError::Json {
        what: name.to_owned(),
        source,
    })
}

fn insert_once<T>(
    map: &mut BTreeMap<String, T>,
    kind: &str,
    name: &str,
    value: T,
) -> Result<(), XtaskError> {
    check_name(kind, name)?;
    if map.contains_key(name) {
        return Err(XtaskError::Invalid(format!(
            "{kind} `{name}` recorded twice"
        )));
    }
    map.insert(name.to_owned(), value);
    Ok(())
}

/// Snake case: `[a-z][a-z0-9_]*`.
pub(crate) fn is_snake_case(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_lowercase())
        && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
}

fn check_name(kind: &str, name: &str) -> Result<(), XtaskError> {
    if is_snake_case(name) {
        Ok(())
    } else {
        Err(XtaskError::Invalid(format!(
            "{kind} name `{name}` is not snake case [a-z][a-z0-9_]*"
        )))
    }
}

fn check_unit(unit: &str) -> Result<(), XtaskError> {
    let ok = !unit.is_empty()
        && unit
            .chars()
            .all(|c| c.is_ascii_graphic() && !matches!(c, ',' | '[' | ']' | '"'));
    if ok {
        Ok(())
    } else {
        Err(XtaskError::Invalid(format!(
            "unit `{unit}` must be non-empty ASCII without spaces, commas, brackets or quotes"
        )))
    }
}
