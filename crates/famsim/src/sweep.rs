//! `famsim sweep SPEC [--shard K/N] [--out DIR]` and `famsim merge --out DIR SHARD...`.
//!
//! A sweep spec (TOML or JSON) names a scenario file and a grid of parameters by their path
//! in it:
//!
//! ```toml
//! scenario = "supply_continuous.toml"           # relative to the spec
//! [[grid]]
//! path = "supply.pump.displacement_m3_per_rev"  # any number in the scenario file
//! values = [1.5e-8, 2.3e-8, 3.0e-8]
//! [[grid]]
//! path = "voltage_v"
//! start = 6.0                                   # or evenly spaced: start, end, n
//! end = 10.0
//! n = 3
//! ```
//!
//! The grid is the Cartesian product, first axis slowest; point `i` is row `i`. Points run
//! in parallel (rayon) and the rows come back in point order, so the table is the same on any
//! number of threads. `--shard K/N` runs only the K-th of N contiguous slices of the points
//! (a Slurm array task `K = $SLURM_ARRAY_TASK_ID`, or GNU parallel); `famsim merge` joins the
//! shards' directories into the table an unsharded run writes, byte for byte, after checking
//! that they come from the same spec and scenario (a digest of both), cover every point once,
//! and agree on the columns.
//!
//! Output directory (default `famsim-out/<spec stem>`, or `<spec stem>-shard-K-of-N`):
//! `sweep.csv` (`point[-]`, one column per grid path, then each metric of the kind as
//! `name[unit]`) and `sweep.json` (spec, scenario, digest, axes, columns, points, shard).

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{CliError, num};
use crate::input;
use crate::output::{self, Column, Outputs};
use crate::scenario::Scenario;

/// The metadata file of a sweep output directory.
const META: &str = "sweep.json";
/// The table of a sweep output directory.
const TABLE: &str = "sweep.csv";
/// Most points one axis may have.
const MAX_AXIS_POINTS: usize = 10_000;
/// Most points a grid may have.
const MAX_GRID_POINTS: usize = 1_000_000;
/// Most slices `--shard K/N` may cut a grid into (a slice per point of the largest grid).
const MAX_SHARDS: usize = MAX_GRID_POINTS;
/// Largest magnitude of a swept integer field (every integer up to it is an exact `f64`).
const MAX_SWEPT_INTEGER: f64 = 9_007_199_254_740_992.0;
/// Largest `sweep.json` or `sweep.csv` read by `merge` \[bytes\].
const MAX_SHARD_BYTES: u64 = 256 << 20;

/// A sweep spec file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecFile {
    /// Scenario file, relative to the spec.
    scenario: String,
    /// The axes of the grid.
    grid: Vec<AxisSpec>,
}

/// One axis as written: explicit `values`, or `start`, `end`, `n`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisSpec {
    path: String,
    values: Option<Vec<f64>>,
    start: Option<f64>,
    end: Option<f64>,
    n: Option<usize>,
}

/// One axis: a path in the scenario and its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Axis {
    path: String,
    values: Vec<f64>,
}

/// `--shard K/N`: the K-th (1-based) of N slices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct Shard {
    /// 1-based slice number.
    pub(crate) k: usize,
    /// Number of slices.
    pub(crate) n: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Shard, String> {
        let parsed = s
            .split_once('/')
            .and_then(|(k, n)| Some((k.trim().parse().ok()?, n.trim().parse().ok()?)));
        match parsed {
            Some((k, n)) if (1..=MAX_SHARDS).contains(&n) && (1..=n).contains(&k) => {
                Ok(Shard { k, n })
            }
            _ => Err(format!(
                "`{}` is not K/N with 1 <= K <= N <= {MAX_SHARDS} (e.g. 3/8)",
                crate::error::clip(s, 40)
            )),
        }
    }
}

/// `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Meta {
    spec: String,
    scenario: String,
    /// FNV-1a 64 of the scenario tree and the axes: shards of one sweep share it.
    digest: String,
    axes: Vec<Axis>,
    columns: Vec<String>,
    n_points: usize,
    /// The points in this table, `[first, end)`.
    points: [usize; 2],
    /// The slice, for a shard; `null` for a whole sweep.
    shard: Option<Shard>,
}

/// Parses the spec, checks every path against the scenario, and returns the scenario, the
/// axes and the digest.
fn load(spec_file: &Path, text: Option<&str>) -> Result<(Scenario, Vec<Axis>, String), CliError> {
    let spec: SpecFile = input::parse(input::read_tree_from(spec_file, text)?.0, spec_file, "")?;
    let scenario_file = spec_file
        .parent()
        .unwrap_or(Path::new("."))
        .join(&spec.scenario);
    if !scenario_file.is_file() {
        return Err(CliError::input(
            spec_file,
            format!(
                "field `scenario` = \"{}\": no such file {}",
                spec.scenario,
                scenario_file.display()
            ),
        ));
    }
    let scenario = Scenario::load(&scenario_file)?;
    if spec.grid.is_empty() {
        return Err(CliError::input(
            spec_file,
            "field `grid`: at least one axis is needed",
        ));
    }
    let mut axes = Vec::with_capacity(spec.grid.len());
    let mut total: usize = 1;
    for (i, a) in spec.grid.into_iter().enumerate() {
        let field = format!("grid[{i}]");
        let bad = |what: String| CliError::input(spec_file, format!("field `{field}`: {what}"));
        let values = match (a.values, a.start, a.end, a.n) {
            (Some(values), None, None, None) => values,
            (None, Some(start), Some(end), Some(n)) if (1..=MAX_AXIS_POINTS).contains(&n) => {
                if n == 1 {
                    vec![start]
                } else {
                    (0..n)
                        .map(|k| start + (end - start) * k as f64 / (n - 1) as f64)
                        .collect()
                }
            }
            (None, Some(_), Some(_), Some(n)) => {
                return Err(bad(format!(
                    "n = {n} is outside the allowed range [1, {MAX_AXIS_POINTS}]"
                )));
            }
            _ => {
                return Err(bad(
                    "give either `values = [...]` or all of `start`, `end`, `n`".to_owned(),
                ));
            }
        };
        if values.is_empty() || values.len() > MAX_AXIS_POINTS {
            return Err(bad(format!(
                "{} values; allowed 1 to {MAX_AXIS_POINTS}",
                values.len()
            )));
        }
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(bad(format!("value {} is not a finite number", num(*v))));
        }
        if scenario.check_path(spec_file, &field, &a.path)?
            && let Some(v) = values
                .iter()
                .find(|v| v.fract() != 0.0 || v.abs() > MAX_SWEPT_INTEGER)
        {
            return Err(bad(format!(
                "`{}` is a whole number in the scenario; the value {} is not one (allowed \
                 whole numbers up to 2^53 in magnitude)",
                a.path,
                num(*v)
            )));
        }
        total = total.saturating_mul(values.len());
        axes.push(Axis {
            path: a.path,
            values,
        });
    }
    if total > MAX_GRID_POINTS {
        return Err(CliError::input(
            spec_file,
            format!("field `grid`: {total} points, more than the allowed {MAX_GRID_POINTS}"),
        ));
    }
    let digest = fnv1a(
        serde_json::json!({ "scenario": scenario.tree, "axes": axes })
            .to_string()
            .as_bytes(),
    );
    Ok((scenario, axes, digest))
}

/// FNV-1a 64 as 16 hex digits (stable across runs and platforms; not cryptographic).
fn fnv1a(bytes: &[u8]) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{hash:016x}")
}

/// The values of point `index` (first axis slowest).
fn point(axes: &[Axis], mut index: usize) -> Vec<f64> {
    let mut values = vec![0.0; axes.len()];
    for (slot, axis) in values.iter_mut().zip(axes).rev() {
        *slot = axis.values[index % axis.values.len()];
        index /= axis.values.len();
    }
    values
}

/// `[first, end)` of slice `shard` of `n_points`.
fn slice(n_points: usize, shard: Option<Shard>) -> [usize; 2] {
    match shard {
        None => [0, n_points],
        // In u128: k * n_points cannot overflow (both are below 2^64).
        Some(Shard { k, n }) => {
            let at = |k: usize| (k as u128 * n_points as u128 / n.max(1) as u128) as usize;
            [at(k.saturating_sub(1)), at(k)]
        }
    }
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Runs the sweep (or one shard) and writes its table.
///
/// # Errors
/// [`CliError::Input`] for a bad spec, path, scenario or a grid point with an invalid
/// parameter (naming the point); [`CliError::Run`] if a point's run fails.
pub(crate) fn main(
    spec_file: &Path,
    shard: Option<Shard>,
    out: Option<&Path>,
) -> Result<(), CliError> {
    let (SweepTable { columns, rows }, meta) = table(spec_file, None, shard, &|| true)?;
    let (points, n_points) = (meta.points, meta.n_points);
    let default_out = || {
        let base = output::default_out(spec_file);
        match shard {
            Some(Shard { k, n }) => {
                let name = format!("{}-shard-{k}-of-{n}", file_name(&base));
                base.with_file_name(name)
            }
            None => base,
        }
    };
    let out = out.map_or_else(default_out, Path::to_path_buf);
    let mut outputs = Outputs::default();
    outputs.add(TABLE, output::csv(&columns, &rows));
    outputs.add(META, output::json(&meta));
    outputs.commit(&out)?;
    sayln!(
        "{}: points {}..{} of {n_points} written to {}",
        file_name(spec_file),
        points[0],
        points[1],
        out.display()
    );
    Ok(())
}

/// A sweep's table: `point[-]`, one column per grid path, then each metric of the kind (NaN
/// where a run does not define it), one row per point in point order, as `famsim sweep`
/// writes `sweep.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepTable {
    /// The columns, in order.
    pub columns: Vec<Column>,
    /// One row per point.
    pub rows: Vec<Vec<f64>>,
}

/// Runs the sweep of `spec_file` (or of `text` standing for it, [`input::read_tree_from`]),
/// or one shard of it, in parallel on rayon's current pool, and returns its table and
/// metadata. A point starts only while `keep_going()` is true; once it is false, the sweep
/// ends with a [`CliError::Run`] saying it was interrupted.
///
/// # Errors
/// As [`main`], without writing.
pub(crate) fn table(
    spec_file: &Path,
    text: Option<&str>,
    shard: Option<Shard>,
    keep_going: &(dyn Fn() -> bool + Sync),
) -> Result<(SweepTable, Meta), CliError> {
    let (scenario, axes, digest) = load(spec_file, text)?;
    let n_points: usize = axes.iter().map(|a| a.values.len()).product();
    let points = slice(n_points, shard);
    let indices: Vec<usize> = (points[0]..points[1]).collect();
    let results: Vec<Result<PointResult, CliError>> = indices
        .par_iter()
        .map(|&i| {
            if keep_going() {
                run_point(&scenario, &axes, i)
            } else {
                Err(CliError::run(spec_file, "the sweep was interrupted"))
            }
        })
        .collect();
    let results: Vec<PointResult> = results.into_iter().collect::<Result<_, _>>()?;
    // An empty shard (more shards than points) still names the kind's metrics: from point 0.
    let metrics = match results.first() {
        Some((_, metrics)) => metrics.clone(),
        None => run_point(&scenario, &axes, 0)?.1,
    };
    let metric_columns = metrics
        .iter()
        .map(|(n, u, _)| Column::new(n.as_str(), u.as_str()));
    let mut columns = vec![Column::new("point", "-")];
    columns.extend(axes.iter().map(|a| Column::new(a.path.as_str(), "")));
    columns.extend(metric_columns);
    let rows: Vec<Vec<f64>> = indices
        .iter()
        .zip(&results)
        .map(|(&i, (values, metrics))| {
            let mut row = vec![i as f64];
            row.extend(values);
            row.extend(metrics.iter().map(|m| m.2));
            row
        })
        .collect();
    let meta = Meta {
        spec: file_name(spec_file),
        scenario: file_name(&scenario.file),
        digest,
        axes,
        columns: columns.iter().map(Column::header).collect(),
        n_points,
        points,
        shard,
    };
    Ok((SweepTable { columns, rows }, meta))
}

/// A point's parameter values and the metrics of its run.
type PointResult = (Vec<f64>, Vec<(String, String, f64)>);

/// Runs grid point `index`; errors name the point and its values.
fn run_point(scenario: &Scenario, axes: &[Axis], index: usize) -> Result<PointResult, CliError> {
    let values = point(axes, index);
    let at = scenario.with_numbers(
        axes.iter()
            .map(|a| a.path.as_str())
            .zip(values.iter().copied()),
    );
    match at.run() {
        Ok(output) => Ok((values, output.metrics)),
        Err(e) => Err(at_point(e, index, axes, &values)),
    }
}

/// Prefixes a point's error with its index and parameter values.
fn at_point(e: CliError, index: usize, axes: &[Axis], values: &[f64]) -> CliError {
    let at: Vec<String> = axes
        .iter()
        .zip(values)
        .map(|(a, v)| format!("{} = {v:e}", a.path))
        .collect();
    let prefix = format!("sweep point {index} ({})", at.join(", "));
    match e {
        CliError::Input {
            file,
            field,
            message,
            param,
        } => CliError::Input {
            file,
            field,
            message: format!("{message} (at {prefix})"),
            param,
        },
        CliError::Run {
            file,
            message,
            time_s,
            state,
        } => CliError::Run {
            file,
            message: format!("{prefix}: {message}"),
            time_s,
            state,
        },
        other => other,
    }
}

/// One shard as read and checked by [`read_shard`].
struct Part {
    meta: Meta,
    /// The table's rows, without the header.
    body: Vec<String>,
    dir: PathBuf,
}

/// Reads the shard in `dir` and checks it against its own metadata: a shard (not a whole
/// sweep) whose slice is the one `--shard K/N` gives, `n_points` the size of its axes, and a
/// table, whole (its last line ended), whose header is its columns and whose rows are exactly
/// its points, each with the point's index and axis values, every number finite (a metric the
/// run does not define is an empty cell).
fn read_shard(dir: &Path) -> Result<Part, CliError> {
    let meta_path = dir.join(META);
    let meta: Meta = input::parse(input::read_tree(&meta_path)?.0, &meta_path, "")?;
    check_meta(&meta).map_err(|why| {
        CliError::input(
            &meta_path,
            format!("{why}; was it edited? (refusing to merge)"),
        )
    })?;
    let table_path = dir.join(TABLE);
    let text = crate::read::bounded_text(&table_path, MAX_SHARD_BYTES)?;
    // famsim ends every line of a table with a line end: a table without one at its end was
    // cut short, maybe inside its last number (which would still read as a number).
    if !text.ends_with('\n') {
        let line = text.lines().count();
        return Err(CliError::input(
            &table_path,
            format!(
                "line {line} has no line end: the table was cut short (famsim ends every line \
                 of sweep.csv with one; refusing to merge)"
            ),
        ));
    }
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default();
    let body: Vec<String> = lines.map(str::to_owned).collect();
    let edited = |why: String| {
        CliError::input(
            &table_path,
            format!("{why}; does not match sweep.json (was it edited?)"),
        )
    };
    if header != meta.columns.join(",") {
        return Err(edited(
            "the header is not the columns of sweep.json".to_owned(),
        ));
    }
    let [first, end] = meta.points;
    if body.len() != end - first {
        return Err(edited(format!(
            "{} rows for the {} points {first}..{end}",
            body.len(),
            end - first
        )));
    }
    for (row, i) in body.iter().zip(first..end) {
        // An empty cell is a metric the point's run does not define (written as NaN here).
        let cells: Result<Vec<f64>, _> = row
            .split(',')
            .map(|c| {
                if c.is_empty() {
                    Ok(f64::NAN)
                } else {
                    c.parse::<f64>()
                }
            })
            .collect();
        let cells = cells.map_err(|_| edited(format!("the row of point {i} is not numbers")))?;
        let expected = point(&meta.axes, i);
        let (point_cells, metric_cells) = cells.split_at(cells.len().min(expected.len() + 1));
        let ok = cells.len() == meta.columns.len()
            && point_cells.iter().all(|x| x.is_finite())
            && metric_cells
                .iter()
                .zip(row.split(',').skip(expected.len() + 1))
                .all(|(x, text)| x.is_finite() || text.is_empty())
            && cells[0] == i as f64
            && cells[1..=expected.len()] == expected[..];
        if !ok {
            return Err(edited(format!(
                "the row for point {i} does not hold that point (its index, its axis values, \
                 one finite number or an empty cell per metric)"
            )));
        }
    }
    Ok(Part {
        meta,
        body,
        dir: dir.to_path_buf(),
    })
}

/// Whether `meta` is the metadata famsim writes for a shard.
fn check_meta(meta: &Meta) -> Result<(), String> {
    let Some(shard) = meta.shard else {
        return Err("this is a whole sweep, not a shard".to_owned());
    };
    if !((1..=MAX_SHARDS).contains(&shard.n) && (1..=shard.n).contains(&shard.k)) {
        return Err(format!(
            "shard {}/{} is not K/N with 1 <= K <= N",
            shard.k, shard.n
        ));
    }
    if meta.axes.is_empty() {
        return Err("no axes".to_owned());
    }
    let mut n_points: usize = 1;
    for axis in &meta.axes {
        if !(1..=MAX_AXIS_POINTS).contains(&axis.values.len())
            || axis.values.iter().any(|v| !v.is_finite())
        {
            return Err(format!("axis `{}` has a bad list of values", axis.path));
        }
        n_points = n_points.saturating_mul(axis.values.len());
    }
    if meta.n_points != n_points || n_points > MAX_GRID_POINTS {
        return Err(format!(
            "n_points = {} but the axes have {n_points} points",
            meta.n_points
        ));
    }
    if meta.points != slice(n_points, Some(shard)) {
        return Err(format!(
            "points {:?} are not the slice {}/{} of {n_points} points",
            meta.points, shard.k, shard.n
        ));
    }
    let axis_columns = meta.axes.iter().map(|a| a.path.as_str());
    let leading: Vec<&str> = std::iter::once("point[-]").chain(axis_columns).collect();
    if !meta
        .columns
        .starts_with(&leading.iter().map(|c| (*c).to_owned()).collect::<Vec<_>>())
    {
        return Err("the columns do not start with point[-] and the axis paths".to_owned());
    }
    Ok(())
}

/// Joins shard directories into one sweep table in `out`.
///
/// # Errors
/// [`CliError::Input`] naming the shard that is missing, repeated, from another sweep, or
/// whose table or metadata is inconsistent ([`read_shard`]).
pub(crate) fn merge(shards: &[PathBuf], out: &Path) -> Result<(), CliError> {
    let mut parts = shards
        .iter()
        .map(|dir| read_shard(dir))
        .collect::<Result<Vec<Part>, CliError>>()?;
    let Some(first) = parts.first() else {
        return Err(CliError::input(
            out,
            "famsim merge needs at least one shard directory",
        ));
    };
    let first_meta = first.meta.clone();
    let first_dir = first.dir.clone();
    for part in &parts {
        let (m, f) = (&part.meta, &first_meta);
        let same = m.spec == f.spec
            && m.scenario == f.scenario
            && m.digest == f.digest
            && m.axes == f.axes
            && m.columns == f.columns
            && m.n_points == f.n_points
            && m.shard.map(|s| s.n) == f.shard.map(|s| s.n);
        if !same {
            return Err(CliError::input(
                &part.dir.join(META),
                format!(
                    "not a shard of the same sweep as {} (spec, scenario, digest, axes, columns, \
                     points and N must agree)",
                    first_dir.display()
                ),
            ));
        }
    }
    parts.sort_by_key(|part| part.meta.points[0]);
    let n = first_meta.shard.map_or(1, |s| s.n);
    for k in 1..=n {
        let count = parts
            .iter()
            .filter(|part| part.meta.shard.map(|s| s.k) == Some(k))
            .count();
        if count != 1 {
            return Err(CliError::input(
                out,
                format!("shard {k}/{n} is given {count} times; every shard exactly once"),
            ));
        }
    }
    let mut text = first_meta.columns.join(",");
    text.push('\n');
    for part in &parts {
        for line in &part.body {
            text.push_str(line);
            text.push('\n');
        }
    }
    let meta = Meta {
        points: [0, first_meta.n_points],
        shard: None,
        ..first_meta
    };
    let mut outputs = Outputs::default();
    outputs.add(TABLE, text);
    outputs.add(META, output::json(&meta));
    outputs.commit(out)?;
    sayln!(
        "{n} shard(s), {} points merged into {}",
        meta.n_points,
        out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_points_run_first_axis_slowest_and_shards_tile_the_points() {
        let axes = [
            Axis {
                path: "a".into(),
                values: vec![1.0, 2.0],
            },
            Axis {
                path: "b".into(),
                values: vec![10.0, 20.0, 30.0],
            },
        ];
        assert_eq!(point(&axes, 0), [1.0, 10.0]);
        assert_eq!(point(&axes, 2), [1.0, 30.0]);
        assert_eq!(point(&axes, 3), [2.0, 10.0]);
        for n in 1..9 {
            let mut covered = Vec::new();
            for k in 1..=n {
                let [a, b] = slice(6, Some(Shard { k, n }));
                covered.extend(a..b);
            }
            assert_eq!(covered, (0..6).collect::<Vec<_>>(), "n = {n}");
        }
        // No overflow at the largest sizes: the last slice ends at the last point.
        let big = Shard {
            k: MAX_SHARDS,
            n: MAX_SHARDS,
        };
        assert_eq!(slice(usize::MAX, Some(big))[1], usize::MAX);
        assert_eq!(slice(3, Some(Shard { k: 2, n: 7 })), [0, 0]);
        assert_eq!("2/3".parse::<Shard>(), Ok(Shard { k: 2, n: 3 }));
        assert!(
            "18446744073709551615/18446744073709551615"
                .parse::<Shard>()
                .is_err()
        );
        assert!("1/0".parse::<Shard>().is_err());
        assert!("0/3".parse::<Shard>().is_err());
        assert!("4/3".parse::<Shard>().is_err());
        assert!("x".parse::<Shard>().is_err());
        // FNV-1a 64 of "a" (published test vector).
        assert_eq!(fnv1a(b"a"), "af63dc4c8601ec8c");
    }
}
