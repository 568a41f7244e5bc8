//! The efficiency bound of `--check`: every committed efficiency lies in [0, 1].
//!
//! An efficiency is a table column or a manifest value whose name contains `efficiency` and
//! is not a status code (`*_status`, [`super::status`]: those must be one of the codes). An
//! undefined efficiency (an empty cell, next to its status code) is not a number and passes.
//! The bound is exact: no rounding slack, no exceptions. A quantity that is not an efficiency
//! in [0, 1] does not carry the word (Fig. 27's `pvr_minus_semu_*` differences, Fig. 52's
//! `largest_relative_gain`), so a reader never meets an "efficiency" of -0.3 or 3.97.

use super::manifest::CsvTable;
use super::status::{Status, is_status};

/// The range of an efficiency.
const UNIT_INTERVAL: (f64, f64) = (0.0, 1.0);

/// Whether `name` is an efficiency (bounded by [`UNIT_INTERVAL`]).
fn is_efficiency(name: &str) -> bool {
    name.contains("efficiency") && !is_status(name)
}

/// Whether `x` is admissible for `name`: a status code if `name` is a status, in [0, 1] or
/// undefined (NaN) if it is an efficiency; the range and what it is otherwise.
fn admissible(name: &str, x: f64) -> Result<(), ((f64, f64), &'static str)> {
    if is_status(name) {
        return match Status::from_code(x) {
            Some(_) => Ok(()),
            None => Err((
                (0.0, 3.0),
                "a status code (0 defined, 1 no periodic steady state, 2 did not complete, \
                 3 no energy in)",
            )),
        };
    }
    let (lo, hi) = UNIT_INTERVAL;
    if is_efficiency(name) && !(x.is_nan() || (lo..=hi).contains(&x)) {
        return Err((UNIT_INTERVAL, "an efficiency"));
    }
    Ok(())
}

/// One line per efficiency or status cell of `table` (from `file` of figure `id`) out of its
/// range (the first per column, with the count of the others).
pub(crate) fn check_table(id: &str, file: &str, table: &CsvTable, out: &mut Vec<String>) {
    for (j, header) in table.header.iter().enumerate() {
        let name = header.split('[').next().unwrap_or(header);
        let bad: Vec<_> = table
            .rows
            .iter()
            .enumerate()
            .filter_map(|(i, row)| admissible(name, row[j]).err().map(|w| (i, row[j], w)))
            .collect();
        if let Some(&(i, x, (r, what))) = bad.first() {
            out.push(format!(
                "{id}: {file} row {i} column `{header}`: {x:e} outside [{}, {}], the range of \
                 {what} ({} cells in all)",
                r.0,
                r.1,
                bad.len()
            ));
        }
    }
}

/// A line if value `name` of figure `id` is an efficiency or a status out of its range.
pub(crate) fn check_value(id: &str, name: &str, x: f64, out: &mut Vec<String>) {
    if let Err((r, what)) = admissible(name, x) {
        out.push(format!(
            "{id}: value `{name}`: {x:e} outside [{}, {}], the range of {what}",
            r.0, r.1
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn efficiencies_are_bounded_exactly() {
        assert!(!is_efficiency("velocity"));
        assert!(is_efficiency("efficiency_strain_05pct"));
        assert!(!is_efficiency("efficiency_status"));
        assert!(is_efficiency("efficiency_defined"));
        assert!(!is_efficiency("pvr_minus_semu_integral"));
        assert!(admissible("efficiency", 1.0).is_ok());
        assert!(admissible("efficiency", 0.0).is_ok());
        assert!(admissible("efficiency", f64::NAN).is_ok());
        assert!(admissible("efficiency", 1.0 + f64::EPSILON).is_err());
        assert!(admissible("efficiency", -1e-300).is_err());
        assert!(admissible("efficiency", 1.25).is_err());
        let table = CsvTable {
            header: vec!["frequency[Hz]".into(), "efficiency[-]".into()],
            rows: vec![vec![0.1, 0.5], vec![0.8, 1.25], vec![0.9, 1.5]],
        };
        let mut out = Vec::new();
        check_table("fig47", "fig47/m.csv", &table, &mut out);
        assert_eq!(out.len(), 1, "{out:?}");
        assert!(out[0].contains("row 1 column `efficiency[-]`"), "{out:?}");
        assert!(out[0].contains("(2 cells in all)"), "{out:?}");
        out.clear();
        check_value("fig52", "largest_relative_gain", 3.97, &mut out);
        check_value("fig38", "cycle_efficiency", 0.2, &mut out);
        assert!(out.is_empty(), "{out:?}");
        check_value("fig38", "cycle_efficiency_status", 2.0, &mut out);
        assert!(out.is_empty(), "{out:?}");
        check_value("fig38", "cycle_efficiency", 1.2, &mut out);
        assert_eq!(out.len(), 1);
        // A status column holds codes, not an efficiency: -1 (the old "did not complete") is
        // refused, 2 passes.
        let table = CsvTable {
            header: vec!["efficiency[-]".into(), "efficiency_status[-]".into()],
            rows: vec![vec![f64::NAN, 2.0], vec![f64::NAN, -1.0]],
        };
        out.clear();
        check_table("fig49", "fig49/m.csv", &table, &mut out);
        assert_eq!(out.len(), 1, "{out:?}");
        assert!(
            out[0].contains("row 1 column `efficiency_status[-]`"),
            "{out:?}"
        );
    }
}
