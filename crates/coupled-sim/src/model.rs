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
    /// Value.
    pub value: f64,
}

impl Metric {
    /// A metric.
    pub fn new(name: &'static str, unit: &'static str, value: f64) -> Metric {
        Metric { name, unit, value }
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

/// `numerator / denominator`, 0 when nothing went in (never NaN).
pub(crate) fn ratio(numerator: f64, denominator: f64) -> f64 {
    if denominator > 0.0 {
        numerator / denominator
    } else {
        0.0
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
