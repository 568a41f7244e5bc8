//! The status code beside a value a run may leave undefined (an efficiency): column or value
//! `<name>_status` says whether `<name>` is defined and, if not, why (docs/FIGURES.md).
//!
//! In memory a status is a small non-negative code (0 defined, 1 no periodic steady state,
//! 2 did not complete, 3 no energy in), so a table row stays numbers; in a CSV file the cell
//! holds its name (`defined`, `no_periodic_steady_state`, `did_not_complete`,
//! `no_energy_in`), so that no reader takes a code of 2 or 3 in a column named after an
//! efficiency for an efficiency. `--check` ([`super::bounds`]) checks a `_status` column
//! against this list, not against the efficiency bound.

use coupled_sim::{MetricValue, Undefined};

/// Suffix of a status column or value: `efficiency_status` is the status of `efficiency`.
pub(crate) const STATUS_SUFFIX: &str = "_status";

/// Whether a value is defined, and why not.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Status {
    /// Defined: the cell beside holds the number.
    Defined,
    /// Not defined: the measured cycles are not at periodic steady state (the accumulator
    /// drains, so the useful work is paid partly from its charge).
    NoPeriodicSteadyState,
    /// Not defined: the run did not complete (the solver stopped).
    DidNotComplete,
    /// Not defined: no net energy was drawn (electrical input minus the rise of the stored
    /// energies is not positive).
    NoEnergyIn,
}

/// Every status, in the order of its code.
const ALL: [Status; 4] = [
    Status::Defined,
    Status::NoPeriodicSteadyState,
    Status::DidNotComplete,
    Status::NoEnergyIn,
];

impl Status {
    /// The code written in the table: 0 defined, 1 no periodic steady state, 2 did not
    /// complete, 3 no energy in.
    pub(crate) fn code(self) -> f64 {
        match self {
            Status::Defined => 0.0,
            Status::NoPeriodicSteadyState => 1.0,
            Status::DidNotComplete => 2.0,
            Status::NoEnergyIn => 3.0,
        }
    }

    /// The status whose code is `x`, if any.
    pub(crate) fn from_code(x: f64) -> Option<Status> {
        ALL.into_iter().find(|s| s.code() == x)
    }

    /// The word a CSV cell holds (`defined`, `did_not_complete`, ...): a status is written as
    /// its name, never as a number a reader could take for the efficiency beside it.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Status::Defined => "defined",
            Status::NoPeriodicSteadyState => Undefined::NoPeriodicSteadyState.name(),
            Status::DidNotComplete => Undefined::DidNotComplete.name(),
            Status::NoEnergyIn => Undefined::NoEnergyIn.name(),
        }
    }

    /// The status named `word`, if any.
    pub(crate) fn from_name(word: &str) -> Option<Status> {
        ALL.into_iter().find(|s| s.name() == word)
    }

    /// The status of a library metric.
    pub(crate) fn of(v: MetricValue) -> Status {
        match v {
            MetricValue::Defined(_) => Status::Defined,
            MetricValue::Undefined(Undefined::NoPeriodicSteadyState) => {
                Status::NoPeriodicSteadyState
            }
            MetricValue::Undefined(Undefined::DidNotComplete) => Status::DidNotComplete,
            MetricValue::Undefined(Undefined::NoEnergyIn) => Status::NoEnergyIn,
        }
    }
}

/// A metric as two table cells: its value (NaN, an empty cell, when undefined) and its status
/// code.
pub(crate) fn cells(v: MetricValue) -> [f64; 2] {
    [v.defined().unwrap_or(f64::NAN), Status::of(v).code()]
}

/// Whether `name` is a status column or value (ends in [`STATUS_SUFFIX`]).
pub(crate) fn is_status(name: &str) -> bool {
    name.ends_with(STATUS_SUFFIX)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_distinct_non_negative_and_round_trip() {
        for s in ALL {
            assert!(s.code() >= 0.0 && s.code().fract() == 0.0, "{s:?}");
            assert_eq!(Status::from_code(s.code()), Some(s));
        }
        assert_eq!(Status::from_code(-1.0), None);
        for s in ALL {
            assert_eq!(Status::from_name(s.name()), Some(s));
        }
        assert_eq!(Status::from_name("2"), None);
        assert_eq!(Status::from_code(0.5), None);
        assert_eq!(cells(MetricValue::Defined(0.25)), [0.25, 0.0]);
        let [x, code] = cells(MetricValue::Undefined(Undefined::DidNotComplete));
        assert!(x.is_nan());
        assert_eq!(code, 2.0);
        assert!(is_status("net_efficiency_status") && !is_status("status_of_x"));
    }
}
