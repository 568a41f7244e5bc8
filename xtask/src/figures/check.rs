//! `--check`: compares freshly generated figures with the committed `data/figures/`.
//!
//! The rules (which comparisons apply at which resolution) are documented in the parent
//! module and in `docs/FIGURES.md`. Every difference is one line starting with the figure id.
//! The committed efficiencies are also checked against their bounds ([`bounds`]), at either
//! resolution.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use super::bounds;
use super::manifest::{self, FigureEntry, ListingEntry, Manifest, Resolution, TableEntry};

/// Relative tolerance of the full-resolution comparison.
pub(crate) const RTOL: f64 = 1e-9;

/// Differing cells reported per table before the rest are only counted.
const MAX_CELLS_REPORTED: usize = 5;

/// What to compare.
pub(crate) struct Compare<'a> {
    /// Figures that were regenerated.
    pub(crate) ids: &'a [&'a str],
    /// All registered figures were regenerated (no `--only`): unregistered committed figures
    /// are then reported too.
    pub(crate) all: bool,
    /// Regenerated at quick resolution: structure only, no numbers.
    pub(crate) quick: bool,
    /// The regenerated manifest.
    pub(crate) fresh: &'a Manifest,
    /// Where the regenerated files are.
    pub(crate) fresh_dir: &'a Path,
    /// The committed manifest.
    pub(crate) committed: &'a Manifest,
    /// Where the committed files are (`data/figures/`).
    pub(crate) committed_dir: &'a Path,
}

/// Every difference found, one line each (empty if all match).
pub(crate) fn compare(c: &Compare<'_>) -> Vec<String> {
    let mut out = Vec::new();
    if c.all {
        for id in c.committed.figures.keys() {
            if !c.ids.contains(&id.as_str()) {
                out.push(format!(
                    "{id}: in data/figures/manifest.json but not registered; run `cargo xtask figures`"
                ));
            }
        }
    }
    for &id in c.ids {
        let Some(fresh) = c.fresh.figures.get(id) else {
            out.push(format!("{id}: was not regenerated"));
            continue;
        };
        let Some(committed) = c.committed.figures.get(id) else {
            out.push(format!(
                "{id}: not in data/figures/manifest.json; run `cargo xtask figures --only {id}` \
                 and commit data/figures"
            ));
            continue;
        };
        compare_figure(c, id, fresh, committed, &mut out);
    }
    out
}

fn compare_figure(
    c: &Compare<'_>,
    id: &str,
    fresh: &FigureEntry,
    committed: &FigureEntry,
    out: &mut Vec<String>,
) {
    if committed.resolution != Resolution::Full {
        out.push(format!(
            "{id}: committed data is not full resolution; regenerate without --quick"
        ));
    }
    if fresh.caption != committed.caption {
        out.push(format!(
            "{id}: caption `{}` != committed `{}`",
            fresh.caption, committed.caption
        ));
    }
    same_keys(id, "inputs", &fresh.inputs, &committed.inputs, out);
    same_keys(id, "stats", &fresh.stats, &committed.stats, out);
    same_keys(id, "values", &fresh.values, &committed.values, out);
    same_keys(id, "tables", &fresh.tables, &committed.tables, out);
    same_keys(id, "drawings", &fresh.drawings, &committed.drawings, out);
    same_keys(id, "listings", &fresh.listings, &committed.listings, out);
    for (name, drawing) in &fresh.drawings {
        if let Some(old) = committed.drawings.get(name) {
            if drawing != old {
                out.push(format!(
                    "{id}: drawing `{name}` file name differs from the committed manifest"
                ));
            } else if !c.committed_dir.join(&old.plot).is_file() {
                out.push(format!("{id}: committed drawing {} is missing", old.plot));
            }
        }
    }
    for (name, listing) in &fresh.listings {
        if let Some(old) = committed.listings.get(name) {
            compare_listing(c, id, name, listing, old, out);
        }
    }
    for (name, value) in &fresh.values {
        if let Some(old) = committed.values.get(name) {
            if value.unit != old.unit {
                out.push(format!(
                    "{id}: value `{name}` unit `{}` != committed `{}`",
                    value.unit, old.unit
                ));
            } else if !c.quick && !close(value.value, old.value, 0.0) {
                out.push(format!(
                    "{id}: value `{name}` = {:e} != committed {:e}",
                    value.value, old.value
                ));
            }
        }
    }
    for (name, value) in &committed.values {
        bounds::check_value(id, name, value.value, out);
    }
    for (name, table) in &fresh.tables {
        if let Some(old) = committed.tables.get(name) {
            compare_table(c, id, name, table, old, out);
        }
    }
    check_no_extra_csv(c.committed_dir, id, committed, out);
    if !c.quick {
        for (kind, new, old) in [
            ("inputs", &fresh.inputs, &committed.inputs),
            ("stats", &fresh.stats, &committed.stats),
        ] {
            for (name, value) in new {
                if let Some(path) = old.get(name).and_then(|old| json_difference(value, old)) {
                    out.push(format!(
                        "{id}: {kind}.{name}{path} differs from the committed value"
                    ));
                }
            }
        }
        if fresh.notes != committed.notes {
            out.push(format!("{id}: notes differ from the committed ones"));
        }
    }
}

fn same_keys<T>(
    id: &str,
    kind: &str,
    fresh: &BTreeMap<String, T>,
    committed: &BTreeMap<String, T>,
    out: &mut Vec<String>,
) {
    let new: BTreeSet<&String> = fresh.keys().collect();
    let old: BTreeSet<&String> = committed.keys().collect();
    for name in new.difference(&old) {
        out.push(format!(
            "{id}: {kind} `{name}` is new (not in the committed manifest)"
        ));
    }
    for name in old.difference(&new) {
        out.push(format!(
            "{id}: {kind} `{name}` is committed but no longer produced"
        ));
    }
}

fn compare_table(
    c: &Compare<'_>,
    id: &str,
    name: &str,
    fresh: &TableEntry,
    committed: &TableEntry,
    out: &mut Vec<String>,
) {
    let headers = |t: &TableEntry| t.columns.iter().map(|col| col.header()).collect::<Vec<_>>();
    if fresh.columns != committed.columns {
        out.push(format!(
            "{id}: table `{name}` columns {:?} != committed {:?}",
            headers(fresh),
            headers(committed)
        ));
        return;
    }
    if fresh.file != committed.file || fresh.plot != committed.plot {
        out.push(format!(
            "{id}: table `{name}` file names differ from the committed manifest"
        ));
    }
    // The committed CSV must be what the committed manifest says.
    let old = match manifest::read_csv(&c.committed_dir.join(&committed.file)) {
        Ok(t) => t,
        Err(e) => {
            out.push(format!("{id}: committed table `{name}`: {e}"));
            return;
        }
    };
    if old.header != headers(committed) {
        out.push(format!(
            "{id}: committed {} header {:?} != manifest columns",
            committed.file, old.header
        ));
        return;
    }
    if old.rows.len() != committed.n_rows {
        out.push(format!(
            "{id}: committed {} has {} rows, manifest says {}",
            committed.file,
            old.rows.len(),
            committed.n_rows
        ));
        return;
    }
    bounds::check_table(id, &committed.file, &old, out);
    if c.quick {
        return;
    }
    if fresh.n_rows != committed.n_rows {
        out.push(format!(
            "{id}: table `{name}` has {} rows, committed {}",
            fresh.n_rows, committed.n_rows
        ));
        return;
    }
    let new = match manifest::read_csv(&c.fresh_dir.join(&fresh.file)) {
        Ok(t) => t,
        Err(e) => {
            out.push(format!("{id}: regenerated table `{name}`: {e}"));
            return;
        }
    };
    let scales: Vec<f64> = (0..old.header.len())
        .map(|j| old.rows.iter().map(|r| r[j].abs()).fold(0.0, f64::max))
        .collect();
    let mut n_bad = 0;
    for (i, (a_row, b_row)) in new.rows.iter().zip(&old.rows).enumerate() {
        for (j, (&a, &b)) in a_row.iter().zip(b_row).enumerate() {
            if !close(a, b, scales[j]) {
                n_bad += 1;
                if n_bad <= MAX_CELLS_REPORTED {
                    out.push(format!(
                        "{id}: {} row {i} column `{}`: {a:e} != committed {b:e}",
                        fresh.file, old.header[j]
                    ));
                }
            }
        }
    }
    if n_bad > MAX_CELLS_REPORTED {
        out.push(format!(
            "{id}: {}: {} more differing cells",
            fresh.file,
            n_bad - MAX_CELLS_REPORTED
        ));
    }
}

/// A listing: same columns and file; the committed CSV as its manifest says; at full
/// resolution the regenerated cells equal the committed ones exactly (they are names).
fn compare_listing(
    c: &Compare<'_>,
    id: &str,
    name: &str,
    fresh: &ListingEntry,
    committed: &ListingEntry,
    out: &mut Vec<String>,
) {
    if fresh.columns != committed.columns || fresh.file != committed.file {
        out.push(format!(
            "{id}: listing `{name}` columns {:?} or file differ from committed {:?}",
            fresh.columns, committed.columns
        ));
        return;
    }
    let old = match manifest::read_listing(&c.committed_dir.join(&committed.file)) {
        Ok(listing) => listing,
        Err(e) => {
            out.push(format!("{id}: committed listing `{name}`: {e}"));
            return;
        }
    };
    if old.0 != committed.columns || old.1.len() != committed.n_rows {
        out.push(format!(
            "{id}: committed {} does not match its manifest entry (header or {} rows)",
            committed.file, committed.n_rows
        ));
        return;
    }
    if c.quick {
        return;
    }
    match manifest::read_listing(&c.fresh_dir.join(&fresh.file)) {
        Ok(new) if new == old => {}
        Ok(_) => out.push(format!(
            "{id}: listing {} differs from the committed one",
            fresh.file
        )),
        Err(e) => out.push(format!("{id}: regenerated listing `{name}`: {e}")),
    }
}

/// Reports CSV files in the committed figure directory that its manifest entry does not list.
fn check_no_extra_csv(
    committed_dir: &Path,
    id: &str,
    committed: &FigureEntry,
    out: &mut Vec<String>,
) {
    let dir = committed_dir.join(id);
    let Ok(entries) = std::fs::read_dir(&dir) else {
        out.push(format!(
            "{id}: committed directory data/figures/{id}/ is missing"
        ));
        return;
    };
    let listed: BTreeSet<&str> = committed
        .tables
        .values()
        .map(|t| t.file.as_str())
        .chain(committed.listings.values().map(|l| l.file.as_str()))
        .collect();
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        if file.ends_with(".csv") && !listed.contains(format!("{id}/{file}").as_str()) {
            out.push(format!(
                "{id}: data/figures/{id}/{file} is not listed in the manifest"
            ));
        }
    }
}

/// `a` and `b` agree within [`RTOL`], relative to their own magnitude or to `scale`.
/// Two undefined cells (NaN, an empty CSV cell) agree; an undefined and a number do not.
pub(crate) fn close(a: f64, b: f64, scale: f64) -> bool {
    let diff = (a - b).abs();
    a == b
        || (a.is_nan() && b.is_nan())
        || diff <= RTOL * a.abs().max(b.abs())
        || diff <= RTOL * scale
}

/// `None` if equal (numbers within [`RTOL`], everything else exactly), else the JSON path of
/// the first difference (`".pressure_pa"`, `"[3]"`, or `""` for the root).
pub(crate) fn json_difference(a: &serde_json::Value, b: &serde_json::Value) -> Option<String> {
    use serde_json::Value;
    match (a, b) {
        // Integers (counts, sizes) exactly; floating-point numbers within RTOL.
        (Value::Number(x), Value::Number(y)) => match (x.as_f64(), y.as_f64()) {
            _ if x == y => None,
            (Some(xf), Some(yf)) if (x.is_f64() || y.is_f64()) && close(xf, yf, 0.0) => None,
            _ => Some(String::new()),
        },
        (Value::Array(xs), Value::Array(ys)) => {
            if xs.len() != ys.len() {
                return Some(String::new());
            }
            xs.iter()
                .zip(ys)
                .enumerate()
                .find_map(|(i, (x, y))| json_difference(x, y).map(|p| format!("[{i}]{p}")))
        }
        (Value::Object(xs), Value::Object(ys)) => {
            if xs.len() != ys.len() || xs.keys().zip(ys.keys()).any(|(k, l)| k != l) {
                return Some(String::new());
            }
            xs.iter()
                .zip(ys.values())
                .find_map(|((k, x), y)| json_difference(x, y).map(|p| format!(".{k}{p}")))
        }
        _ if a == b => None,
        _ => Some(String::new()),
    }
}

/// Differences between the regenerated claims of figures `ids` and the committed
/// `data/reproduction.json` (see the parent module for which fields are compared when).
pub(crate) fn compare_claims(
    ids: &[&str],
    all: bool,
    quick: bool,
    fresh: &manifest::Reproduction,
    committed: &manifest::Reproduction,
) -> Vec<String> {
    let mut out = Vec::new();
    let selected = |figure: &str| ids.contains(&figure);
    for old in &committed.claims {
        if !selected(&old.figure) {
            if all {
                out.push(format!(
                    "{}: claim {} in data/reproduction.json but the figure is not registered",
                    old.figure,
                    old.key()
                ));
            }
            continue;
        }
        if !fresh.claims.iter().any(|c| c.key() == old.key()) {
            out.push(format!(
                "{}: claim {} is committed but no longer produced",
                old.figure,
                old.key()
            ));
        }
    }
    for new in &fresh.claims {
        let Some(old) = committed.claims.iter().find(|c| c.key() == new.key()) else {
            out.push(format!(
                "{}: claim {} is not in data/reproduction.json; regenerate and commit it",
                new.figure,
                new.key()
            ));
            continue;
        };
        let mut differs = Vec::new();
        if new.figure != old.figure {
            differs.push("figure");
        }
        if new.text != old.text {
            differs.push("text");
        }
        if new.unit != old.unit {
            differs.push("unit");
        }
        if !quick {
            if new.criterion != old.criterion {
                differs.push("criterion");
            }
            if new.verdict != old.verdict {
                differs.push("verdict");
            }
            if new.calibrated != old.calibrated || new.basis != old.basis {
                differs.push("calibrated/basis");
            }
            let same = |a: Option<f64>, b: Option<f64>| match (a, b) {
                (Some(x), Some(y)) => close(x, y, 0.0),
                (None, None) => true,
                _ => false,
            };
            if !same(new.dissertation_value, old.dissertation_value)
                || !same(new.model_value, old.model_value)
            {
                differs.push("values");
            }
        }
        if !differs.is_empty() {
            out.push(format!(
                "{}: claim {} differs from data/reproduction.json in {}",
                new.figure,
                new.key(),
                differs.join(", ")
            ));
        }
    }
    out
}
