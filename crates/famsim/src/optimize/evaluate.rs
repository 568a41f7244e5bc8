//! One design evaluated: the scenario with the design variables set, run, and reduced to the
//! objective and the constraint values. A metric the run does not define
//! (`coupled_sim::MetricValue::Undefined`) or a run that fails makes the design infeasible,
//! with the reason; a metric name the run does not report is bad input (exit 2).
//!
//! Metric names are those of the run's summary (`famsim run`), or `max:COLUMN` / `min:COLUMN`:
//! the largest or smallest sampled value of a trajectory column (`max:armature_current`); it
//! is the extreme of the samples, so sample as finely as the peak needs (`run.sample_interval_s`).

use crate::error::CliError;
use crate::runner::RunOutput;

use super::spec::{Constraint, Sense, Spec};

/// A constraint counts as met down to this relative margin (module docs of `optimize`):
/// COBYLA ends on an active constraint within its own rounding, ~1e-10 relative.
pub(crate) const FEASIBILITY_TOLERANCE: f64 = 1e-6;

/// Which part of the search asked for an evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Phase {
    /// The variables' `start`.
    Start,
    /// A point of the parallel start grid.
    Grid,
    /// A step of the local search (COBYLA).
    Local,
}

impl Phase {
    /// `start`, `grid`, `local`.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Phase::Start => "start",
            Phase::Grid => "grid",
            Phase::Local => "local",
        }
    }

    /// 0, 1, 2: the phase as a number of the history table.
    pub(crate) fn code(self) -> f64 {
        match self {
            Phase::Start => 0.0,
            Phase::Grid => 1.0,
            Phase::Local => 2.0,
        }
    }
}

/// One design and what its run gave.
#[derive(Debug, Clone)]
pub(crate) struct Evaluation {
    /// The design variables, in spec order, in the scenario's units.
    pub(crate) values: Vec<f64>,
    /// Who asked for it.
    pub(crate) phase: Phase,
    /// The objective as the spec states it (not negated), `None` if undefined.
    pub(crate) objective: Option<f64>,
    /// Each constraint's metric value (for an outcome constraint, 1 if met, else 0), `None`
    /// if undefined.
    pub(crate) values_constrained: Vec<Option<f64>>,
    /// Each constraint's margin relative to its bound (>= 0 met; -1 if undefined).
    pub(crate) margins: Vec<f64>,
    /// How the run ended, if it ran.
    pub(crate) outcome: Option<String>,
    /// Why the design is infeasible (`None` if it is feasible).
    pub(crate) reason: Option<String>,
}

impl Evaluation {
    /// Whether every constraint is met and the objective is defined.
    pub(crate) fn feasible(&self) -> bool {
        self.reason.is_none()
    }

    /// The objective with larger better (negated for `minimize`).
    pub(crate) fn merit(&self, sense: Sense) -> Option<f64> {
        self.objective.map(|f| match sense {
            Sense::Maximize => f,
            Sense::Minimize => -f,
        })
    }
}

/// A metric of a run: its value, or why it is undefined.
enum Lookup {
    Value(f64),
    Undefined(String),
}

/// The metric `name` of `result` (module docs), or `None` if the run reports no such metric.
fn lookup(result: &RunOutput, name: &str) -> Option<Lookup> {
    if let Some((extreme, column)) = name.split_once(':') {
        let j = result.columns.iter().position(|c| c.name == column)?;
        let samples = result.rows.iter().map(|r| r[j]);
        let value = match extreme {
            "max" => samples.fold(f64::NEG_INFINITY, f64::max),
            "min" => samples.fold(f64::INFINITY, f64::min),
            _ => return None,
        };
        return Some(if value.is_finite() {
            Lookup::Value(value)
        } else {
            Lookup::Undefined(format!("`{name}`: the run has no samples"))
        });
    }
    let (_, _, value) = result.metrics.iter().find(|(n, _, _)| n == name)?;
    Some(match result.undefined.get(name) {
        Some(reason) => Lookup::Undefined(format!("`{name}` is undefined ({reason})")),
        None => Lookup::Value(*value),
    })
}

/// The metric names a run reports, for the message about an unknown one.
fn known(result: &RunOutput) -> String {
    let mut names: Vec<String> = result.metrics.iter().map(|(n, _, _)| n.clone()).collect();
    names.extend(result.columns.iter().map(|c| format!("max:{}", c.name)));
    names.join(", ")
}

/// The unit of metric `name` in `result` (`-` if unknown), for table headers.
pub(crate) fn unit_of(result: &RunOutput, name: &str) -> String {
    let unit = match name.split_once(':') {
        Some((_, column)) => result
            .columns
            .iter()
            .find(|c| c.name == column)
            .map(|c| c.unit.clone()),
        None => result
            .metrics
            .iter()
            .find(|(n, _, _)| n == name)
            .map(|(_, u, _)| u.clone()),
    };
    unit.unwrap_or_else(|| "-".to_owned())
}

/// `bound`'s scale for a relative margin: its magnitude, or 1 (in the metric's unit) at 0.
fn scale(bound: f64) -> f64 {
    if bound == 0.0 { 1.0 } else { bound.abs() }
}

/// Runs the design `values` of `spec` and reduces it (module docs).
///
/// # Errors
/// [`CliError::Input`] naming the spec's field if the objective or a constraint names a
/// metric the run does not report. A run that fails is not an error: the design is
/// infeasible with the failure as its reason.
pub(crate) fn evaluate(
    spec: &Spec,
    values: Vec<f64>,
    phase: Phase,
) -> Result<(Evaluation, Option<RunOutput>), CliError> {
    let at = spec.scenario.with_numbers(
        spec.variables
            .iter()
            .map(|v| v.path.as_str())
            .zip(values.iter().copied()),
    );
    let n_c = spec.constraints.len();
    let result = match at.run() {
        Ok(result) => result,
        Err(e) => {
            let evaluation = Evaluation {
                values,
                phase,
                objective: None,
                values_constrained: vec![None; n_c],
                margins: vec![-1.0; n_c],
                outcome: None,
                reason: Some(format!("the run failed: {e}")),
            };
            return Ok((evaluation, None));
        }
    };
    let unknown = |field: String, name: &str| {
        CliError::field(
            &spec.file,
            &field,
            format!(
                "= \"{name}\": the run reports no such metric; it reports: {}",
                known(&result)
            ),
        )
    };
    let mut reasons = Vec::new();
    let mut objective = Some(0.0);
    for (name, weight) in &spec.objective.terms {
        let field = match spec.objective.terms.len() {
            1 => format!("objective.{}", spec.objective.sense.name()),
            _ => format!("objective.{}.{name}", spec.objective.sense.name()),
        };
        match lookup(&result, name).ok_or_else(|| unknown(field, name))? {
            Lookup::Value(v) => objective = objective.map(|f| f + weight * v),
            Lookup::Undefined(why) => {
                objective = None;
                reasons.push(format!("objective: {why}"));
            }
        }
    }
    let mut values_constrained = Vec::with_capacity(n_c);
    let mut margins = Vec::with_capacity(n_c);
    for (i, c) in spec.constraints.iter().enumerate() {
        let (value, margin) = match c {
            Constraint::AtLeast { metric, bound } | Constraint::AtMost { metric, bound } => {
                let field = format!("constraint[{i}].metric");
                match lookup(&result, metric).ok_or_else(|| unknown(field, metric))? {
                    Lookup::Value(v) => {
                        let m = match c {
                            Constraint::AtLeast { .. } => (v - bound) / scale(*bound),
                            _ => (bound - v) / scale(*bound),
                        };
                        (Some(v), m)
                    }
                    Lookup::Undefined(why) => {
                        reasons.push(format!("constraint[{i}] `{}`: {why}", c.text()));
                        (None, -1.0)
                    }
                }
            }
            Constraint::Outcome(wanted) => {
                let met = result.outcome == *wanted;
                (Some(f64::from(u8::from(met))), if met { 1.0 } else { -1.0 })
            }
        };
        if margin < -FEASIBILITY_TOLERANCE && value.is_some() {
            let got = match c {
                Constraint::Outcome(_) => format!("outcome {}", result.outcome),
                _ => format!("{:e}", value.unwrap_or(f64::NAN)),
            };
            reasons.push(format!("constraint[{i}] `{}` not met ({got})", c.text()));
        }
        values_constrained.push(value);
        margins.push(margin);
    }
    let evaluation = Evaluation {
        values,
        phase,
        objective,
        values_constrained,
        margins,
        outcome: Some(result.outcome.clone()),
        reason: (!reasons.is_empty()).then(|| reasons.join("; ")),
    };
    Ok((evaluation, Some(result)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::Column;

    fn run() -> RunOutput {
        RunOutput {
            columns: vec![Column::new("time", "s"), Column::new("current", "A")],
            rows: vec![vec![0.0, 1.0], vec![0.5, 3.0], vec![1.0, 2.0]],
            main_traces: vec![1],
            metrics: vec![
                ("efficiency".to_owned(), "-".to_owned(), f64::NAN),
                ("average_velocity".to_owned(), "m/s".to_owned(), 0.007),
            ],
            undefined: [("efficiency".to_owned(), "did_not_complete")].into(),
            ledger: Vec::new(),
            outcome: "cannot_lift".to_owned(),
            blocks: Vec::new(),
        }
    }

    #[test]
    fn metrics_are_the_summarys_or_a_columns_extreme_and_undefined_ones_say_why() {
        let r = run();
        assert!(matches!(lookup(&r, "average_velocity"), Some(Lookup::Value(v)) if v == 0.007));
        assert!(matches!(lookup(&r, "max:current"), Some(Lookup::Value(v)) if v == 3.0));
        assert!(matches!(lookup(&r, "min:current"), Some(Lookup::Value(v)) if v == 1.0));
        assert!(
            matches!(lookup(&r, "efficiency"), Some(Lookup::Undefined(why)) if why.contains("did_not_complete"))
        );
        assert!(lookup(&r, "nope").is_none());
        assert!(lookup(&r, "mean:current").is_none());
        assert!(lookup(&r, "max:nope").is_none());
        assert_eq!(unit_of(&r, "max:current"), "A");
        assert_eq!(unit_of(&r, "average_velocity"), "m/s");
        assert!(known(&r).contains("efficiency, average_velocity, max:time, max:current"));
        assert_eq!(scale(0.0), 1.0);
        assert_eq!(scale(-0.5), 0.5);
    }
}
