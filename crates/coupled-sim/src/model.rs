//! One interface for every system model ([`Model`]): build from parameters, run, and a
//! self-describing result ([`Run`]: columns with units, samples, metrics, the named ledger,
//! the per-block ledger and the outcome), so that a command line, a Python binding or an FMU
//! wrapper is one generic function over the supply, the robot and the tracking model alike.

use hybrid_ode::Trajectory;
use serde::de::DeserializeOwned;
use sim_core::Signal;

use crate::{LedgerEntry, SimError};

/// How long a model runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EndTime {
    /// For the time the caller gives (the supply, the tracking scenario).
    Given,
    /// Until its own logic stops it, at most `max_s` \[s\] (the climbing robot's gait).
    Own {
        /// The longest run \[s\].
        max_s: f64,
    },
}

/// What one run is asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSettings {
    /// End time \[s\] (for [`EndTime::Own`], the model's own maximum).
    pub t_end_s: f64,
    /// Sample times \[s\], increasing, within `[0, t_end_s]`.
    pub output_times_s: Vec<f64>,
    /// Relative tolerance of the integrator (absolute tolerances follow the model's state
    /// scales).
    pub rtol: f64,
}

/// A scalar result of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Metric {
    /// Name (snake case).
    pub name: &'static str,
    /// Unit (ASCII, as [`Signal`]).
    pub unit: &'static str,
    /// Value, or why the run does not define it.
    pub value: MetricValue,
}

impl Metric {
    /// A defined metric.
    pub fn new(name: &'static str, unit: &'static str, value: f64) -> Metric {
        Metric::with(name, unit, MetricValue::Defined(value))
    }

    /// A metric that may be undefined.
    pub fn with(name: &'static str, unit: &'static str, value: MetricValue) -> Metric {
        Metric { name, unit, value }
    }
}

/// A metric's value: a number where the run defines it, else the reason it does not
/// (docs/DECISIONS.md, "Efficiencies are defined or say why not").
///
/// Serialized as `{"defined": x}` or `{"undefined": "reason"}`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MetricValue {
    /// The run defines it.
    Defined(f64),
    /// The run does not define it, and why.
    Undefined(Undefined),
}

impl MetricValue {
    /// The number, if defined.
    pub fn defined(self) -> Option<f64> {
        match self {
            MetricValue::Defined(x) => Some(x),
            MetricValue::Undefined(_) => None,
        }
    }

    /// The reason, if undefined.
    pub fn undefined(self) -> Option<Undefined> {
        match self {
            MetricValue::Defined(_) => None,
            MetricValue::Undefined(u) => Some(u),
        }
    }
}

/// Why a run does not define a metric.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Undefined {
    /// The run did not reach its end (an accumulator limit or an integration failure).
    DidNotComplete,
    /// The measured cycles are not at periodic steady state: the accumulator lost more liquid
    /// per cycle than the criterion allows, so the useful work was paid partly from its charge.
    NoPeriodicSteadyState,
    /// No net energy was drawn: electrical input minus the rise of the stored energies is not
    /// positive.
    NoEnergyIn,
}

impl Undefined {
    /// Snake-case name (`no_periodic_steady_state`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Undefined::DidNotComplete => "did_not_complete",
            Undefined::NoPeriodicSteadyState => "no_periodic_steady_state",
            Undefined::NoEnergyIn => "no_energy_in",
        }
    }
}

/// A run, self-described: every sample row has one value per column of
/// [`Model::columns`].
#[derive(Debug, Clone)]
pub struct Run {
    /// The samples, one row per output time, one value per column.
    pub rows: Vec<Vec<f64>>,
    /// Scalar results (efficiency, velocity, final values, the ledger's relative residual).
    pub metrics: Vec<Metric>,
    /// The named ledger \[J\]: the energy in first, then every term of the balance (the
    /// residual last).
    pub ledger: Vec<(&'static str, f64)>,
    /// The generic ledger, per block.
    pub blocks: Vec<LedgerEntry>,
    /// How the run ended, snake case (`completed`, `accumulator_empty`, `cannot_lift`, ...).
    pub outcome: &'static str,
    /// The trajectory itself (full states, events, statistics).
    pub trajectory: Trajectory,
}

/// A system model with a uniform interface (implemented by
/// [`SupplyModel`](crate::supply::SupplyModel), [`RobotModel`](crate::robot::RobotModel) and
/// [`TrackingModel`](crate::tracking::TrackingModel)).
pub trait Model: Sized {
    /// Its parameters, as a scenario or parameter file spells them.
    type Params: DeserializeOwned;

    /// Validates `params` and builds the model.
    ///
    /// # Errors
    /// [`SimError::Param`] naming the invalid parameter, [`SimError::Build`] or
    /// [`SimError::Scenario`] if the wiring is rejected.
    fn build(params: &Self::Params) -> Result<Self, SimError>;

    /// What a sample row holds, with units; the first column is time.
    fn columns(&self) -> &'static [Signal];

    /// The columns worth plotting first, by name.
    fn main_traces(&self) -> &'static [&'static str];

    /// How long it runs.
    fn end_time(&self) -> EndTime;

    /// Runs it.
    ///
    /// # Errors
    /// [`SimError::Integration`] naming the time and state where the integrator stopped,
    /// [`SimError::Eval`] if a sample cannot be evaluated.
    fn simulate(&self, settings: &RunSettings) -> Result<Run, SimError>;
}

/// Relative ledger residual `|residual| / energy in` above which a run is refused: the larger
/// of this floor and [`LEDGER_RESIDUAL_PER_RTOL`] × rtol. At rtol 1e-6 the worst of 768
/// random valid systems (`cargo xtask soak`, 256 per kind) closes to 2.2e-5 (robot; supply
/// 1.2e-5, tracking 8.9e-6); 0.1 % is some fifty times that and far below any error a reader
/// would call a result.
pub const LEDGER_RESIDUAL_FLOOR: f64 = 1e-3;

/// The rtol-proportional part of the ledger threshold: the ledger integrals carry the
/// integrator's local errors, which scale with rtol (a 0.1 rtol may leave 10 %).
pub const LEDGER_RESIDUAL_PER_RTOL: f64 = 100.0;

/// A model's [`Run`], checked before it is returned (issue 19): its named ledger closes to the
/// threshold of [`LEDGER_RESIDUAL_FLOOR`] (the residual is the last row, the energy in the
/// first; with no energy in, the largest term is the scale), and every defined metric named
/// `*efficiency*` lies in `[0, 1]`, its definition's range.
///
/// # Errors
/// [`SimError::LedgerNotClosed`] with the residual and the threshold;
/// [`SimError::Unphysical`] naming the metric.
pub fn checked(run: Run, rtol: f64) -> Result<Run, SimError> {
    let threshold = LEDGER_RESIDUAL_FLOOR.max(LEDGER_RESIDUAL_PER_RTOL * rtol);
    if let (Some(&(_, input_j)), Some(&(_, residual_j))) = (run.ledger.first(), run.ledger.last()) {
        let scale = if input_j == 0.0 {
            run.ledger.iter().map(|(_, v)| v.abs()).fold(0.0, f64::max)
        } else {
            input_j.abs()
        };
        let relative = if scale > 0.0 {
            residual_j.abs() / scale
        } else {
            0.0
        };
        if relative.is_nan() || relative > threshold {
            return Err(SimError::LedgerNotClosed {
                relative_residual: relative,
                threshold,
                residual_j,
                input_j,
            });
        }
    }
    for m in run.metrics.iter().filter(|m| m.name.contains("efficiency")) {
        // An undefined efficiency says why it is not a number; a defined one is a fraction.
        let Some(value) = m.value.defined() else {
            continue;
        };
        if !(0.0..=1.0).contains(&value) {
            return Err(SimError::Unphysical {
                name: m.name,
                value,
                min: 0.0,
                max: 1.0,
            });
        }
    }
    Ok(run)
}

/// The efficiency net of storage, `useful / (input − Δstored)` (docs/DECISIONS.md): the
/// energy drawn is the input less the rise of every stored energy other than the useful output,
/// so storage drained counts as drawn and storage filled as not yet spent; undefined
/// ([`Undefined::NoEnergyIn`]) when nothing was drawn.
pub fn net_efficiency(useful_j: f64, input_j: f64, stored_change_j: f64) -> MetricValue {
    let drawn = input_j - stored_change_j;
    if drawn > 0.0 {
        MetricValue::Defined(useful_j / drawn)
    } else {
        MetricValue::Undefined(Undefined::NoEnergyIn)
    }
}

/// A named ledger as [`Run::ledger`] rows: the energy in (`input_name`) first, then `terms`.
pub(crate) fn ledger_rows(
    input_name: &'static str,
    input_j: f64,
    terms: &[(&'static str, f64)],
) -> Vec<(&'static str, f64)> {
    let mut rows = vec![(input_name, input_j)];
    rows.extend_from_slice(terms);
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(ledger: Vec<(&'static str, f64)>, efficiency: f64) -> Run {
        Run {
            rows: vec![],
            metrics: vec![Metric::new("efficiency", "-", efficiency)],
            ledger,
            blocks: vec![],
            outcome: "completed",
            trajectory: Trajectory {
                samples: vec![],
                events: vec![],
                final_t_s: 1.0,
                final_x: vec![],
                final_mode: vec![],
                stopped_by_event: false,
                stats: hybrid_ode::Stats::default(),
            },
        }
    }

    /// Issue 19: a ledger that leaves 1 % of the input unexplained, or an efficiency of -5.4e7
    /// or 4.9e301, is an error; a ledger within the threshold passes.
    #[test]
    fn an_open_ledger_or_an_efficiency_outside_0_1_is_refused() {
        let closes = run(
            vec![("in", 10.0), ("loss", 10.0 - 1e-7), ("residual", 1e-7)],
            0.5,
        );
        assert!(checked(closes, 1e-6).is_ok());
        let open = run(vec![("in", 10.0), ("loss", 9.9), ("residual", 0.1)], 0.5);
        match checked(open, 1e-6) {
            Err(SimError::LedgerNotClosed {
                relative_residual,
                threshold,
                ..
            }) => {
                assert!((relative_residual - 0.01).abs() < 1e-12);
                assert_eq!(threshold, LEDGER_RESIDUAL_FLOOR);
            }
            other => panic!("{other:?}"),
        }
        for efficiency in [-5.4e7, 4.9e301, f64::NAN] {
            let result = checked(run(vec![("in", 1.0), ("residual", 0.0)], efficiency), 1e-6);
            assert!(
                matches!(
                    result,
                    Err(SimError::Unphysical {
                        name: "efficiency",
                        ..
                    })
                ),
                "{result:?}"
            );
        }
    }
}
