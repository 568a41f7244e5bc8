//! The efficiency bound of `--check`: every committed efficiency lies in [0, 1].
//!
//! An efficiency is a table column or a manifest value whose name contains `efficiency` and
//! is not a status code (`*_status`, [`super::status`]: those must be one of the codes). An
//! undefined efficiency (an empty cell, next to its status code) is not a number and passes;
//! a number outside `[-SLACK, 1 + SLACK]` is a difference. The names in [`EXCEPTIONS`] are
//! not efficiencies in [0, 1] and carry their own range and reason (docs/FIGURES.md).

use super::manifest::CsvTable;
use super::status::{Status, is_status};

/// Rounding allowed beyond 0 and 1. An efficiency that is exactly 1 in exact arithmetic (the
/// ideal FAM's, Figs 8 and 12) comes out within 2.5e-13 of 1 in the committed data (about
/// 1100 ulp, largest at alpha0 = 40 deg, Fig. 8, the smallest contractions); 1e-9 bounds that
/// rounding with margin and lies far below any physical excess (the 1.25 of a drained
/// accumulator). No value is clamped: a rounding excess is written as computed.
const SLACK: f64 = 1e-9;

/// An efficiency-named quantity that is not an efficiency in [0, 1].
pub(crate) struct Exception {
    /// Matched as a part of the column or value name.
    pub(crate) pattern: &'static str,
    /// Its allowed range.
    pub(crate) range: (f64, f64),
    /// Why.
    pub(crate) reason: &'static str,
}

/// The stated exceptions, matched in order (the first match decides).
pub(crate) const EXCEPTIONS: &[Exception] = &[
    Exception {
        pattern: "efficiency_difference",
        range: (-1.0, 1.0),
        reason: "a difference of two efficiencies (Fig. 27: PVR minus SEMU)",
    },
    Exception {
        pattern: "efficiency_gain",
        range: (-1.0, f64::INFINITY),
        reason: "a relative gain eta_b / eta_a - 1 (Fig. 52, claim T31), unbounded above",
    },
];

/// The range `name` must lie in, if it is an efficiency or an exception, and what it is.
fn bound(name: &str) -> Option<((f64, f64), &'static str)> {
    if !name.contains("efficiency") || is_status(name) {
        return None;
    }
    Some(
        EXCEPTIONS
            .iter()
            .find(|e| name.contains(e.pattern))
            .map_or(((0.0, 1.0), "an efficiency"), |e| (e.range, e.reason)),
    )
}

/// Whether `x` is undefined (NaN) or within `(lo, hi)` to [`SLACK`].
fn within(x: f64, (lo, hi): (f64, f64)) -> bool {
    x.is_nan() || (x >= lo - SLACK && x <= hi + SLACK)
}

/// Whether `x` is admissible for `name`: a status code if `name` is a status, else within
/// the bound of `name` if it has one; the bound and what it is.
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
    match bound(name) {
        Some((r, what)) if !within(x, r) => Err((r, what)),
        _ => Ok(()),
    }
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

    fn range(name: &str) -> Option<(f64, f64)> {
        bound(name).map(|b| b.0)
    }

    #[test]
    fn efficiencies_are_bounded_except_the_stated_exceptions() {
        assert_eq!(range("velocity"), None);
        assert_eq!(range("efficiency_strain_05pct"), Some((0.0, 1.0)));
        assert_eq!(range("efficiency_status"), None);
        assert_eq!(range("efficiency_defined"), Some((0.0, 1.0)));
        assert_eq!(range("efficiency_difference_integral"), Some((-1.0, 1.0)));
        assert_eq!(range("largest_efficiency_gain").map(|r| r.0), Some(-1.0));
        assert!(within(1.0 + 1e-15, (0.0, 1.0)));
        assert!(within(f64::NAN, (0.0, 1.0)));
        assert!(!within(1.25, (0.0, 1.0)));
        assert!(!within(-1e-6, (0.0, 1.0)));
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
        check_value("fig52", "largest_efficiency_gain", 3.97, &mut out);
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
