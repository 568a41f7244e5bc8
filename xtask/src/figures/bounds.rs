//! The efficiency bound of `--check`: every committed efficiency lies in [0, 1].
//!
//! An efficiency is a table column or a manifest value whose name contains `efficiency`. An
//! undefined one (an empty cell, next to its `_defined` code) is not a number and passes; a
//! number outside `[-SLACK, 1 + SLACK]` is a difference. The names in [`EXCEPTIONS`] are
//! not efficiencies in [0, 1] and carry their own range and reason (docs/FIGURES.md).

use super::manifest::CsvTable;

/// Rounding allowed beyond 0 and 1: an efficiency that is exactly 1 (the ideal FAM's, Figs 8
/// and 12) comes out as `1 ± 1e-15`.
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
        pattern: "_defined",
        range: (-2.0, 1.0),
        reason: "the code saying whether the efficiency beside it is defined (1) or why not \
                 (0 no periodic steady state, -1 did not complete, -2 no energy in)",
    },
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
    if !name.contains("efficiency") {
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

/// One line per efficiency cell of `table` (from `file` of figure `id`) out of its range
/// (the first per column, with the count of the others).
pub(crate) fn check_table(id: &str, file: &str, table: &CsvTable, out: &mut Vec<String>) {
    for (j, header) in table.header.iter().enumerate() {
        let name = header.split('[').next().unwrap_or(header);
        let Some((r, what)) = bound(name) else {
            continue;
        };
        let bad: Vec<(usize, f64)> = table
            .rows
            .iter()
            .enumerate()
            .map(|(i, row)| (i, row[j]))
            .filter(|&(_, x)| !within(x, r))
            .collect();
        if let Some(&(i, x)) = bad.first() {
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

/// A line if value `name` of figure `id` is an efficiency out of its range.
pub(crate) fn check_value(id: &str, name: &str, x: f64, out: &mut Vec<String>) {
    if let Some((r, what)) = bound(name).filter(|&(r, _)| !within(x, r)) {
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
        assert_eq!(range("efficiency_defined"), Some((-2.0, 1.0)));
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
        check_value("fig38", "cycle_efficiency", 1.2, &mut out);
        assert_eq!(out.len(), 1);
    }
}
