//! What `famsim optimize` writes beside the optimum's run: `optimum.json` (the optimum, its
//! constraint values, the search settings and status, the whole history with the reason of
//! every infeasible design), `history.csv` (one row per evaluation), `convergence.svg` (the
//! objective of every evaluation and the best feasible one so far) and `optimize.txt`; and
//! the message of a problem no evaluated design satisfies, naming the constraints not met.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::Serialize;

use crate::error::{CliError, num};
use crate::output::{self, Column, Outputs};
use crate::plot;
use crate::runner::RunOutput;

use super::evaluate::{Evaluation, Phase, unit_of};
use super::search::Found;
use super::spec::{Constraint, Spec};

/// `optimum.json`.
#[derive(Debug, Serialize)]
struct ResultFile<'a> {
    spec: String,
    scenario: String,
    objective: ObjectiveOut<'a>,
    variables: Vec<VariableOut<'a>>,
    constraints: Vec<String>,
    optimum: Point<'a>,
    search: SearchOut,
    history: Vec<Point<'a>>,
}

#[derive(Debug, Serialize)]
struct ObjectiveOut<'a> {
    sense: &'static str,
    terms: BTreeMap<&'a str, f64>,
    unit: String,
}

#[derive(Debug, Serialize)]
struct VariableOut<'a> {
    path: &'a str,
    lower: f64,
    upper: f64,
    start: f64,
}

#[derive(Debug, Serialize)]
struct SearchOut {
    start_grid: usize,
    max_evaluations: usize,
    tolerance: f64,
    evaluations: usize,
    runs: BTreeMap<&'static str, usize>,
    local_start: usize,
    status: String,
}

/// One evaluation in `optimum.json`.
#[derive(Debug, Serialize)]
struct Point<'a> {
    evaluation: usize,
    phase: &'static str,
    values: BTreeMap<&'a str, f64>,
    objective: Option<f64>,
    constraints: Vec<ConstraintOut>,
    outcome: Option<&'a str>,
    feasible: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    infeasible: Option<&'a str>,
}

#[derive(Debug, Serialize)]
struct ConstraintOut {
    constraint: String,
    value: Option<f64>,
    /// Relative to the bound; >= 0 met.
    margin: f64,
}

fn point<'a>(spec: &'a Spec, i: usize, e: &'a Evaluation) -> Point<'a> {
    Point {
        evaluation: i,
        phase: e.phase.name(),
        values: spec
            .variables
            .iter()
            .map(|v| v.path.as_str())
            .zip(e.values.iter().copied())
            .collect(),
        objective: e.objective,
        constraints: spec
            .constraints
            .iter()
            .zip(e.values_constrained.iter().zip(&e.margins))
            .map(|(c, (&value, &margin))| ConstraintOut {
                constraint: c.text(),
                value,
                margin,
            })
            .collect(),
        outcome: e.outcome.as_deref(),
        feasible: e.feasible(),
        infeasible: e.reason.as_deref(),
    }
}

fn file_name(path: &std::path::Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The objective's unit: the metric's for one metric, `-` for a weighted sum.
fn objective_unit(spec: &Spec, run: &RunOutput) -> String {
    match spec.objective.terms.as_slice() {
        [(name, _)] => unit_of(run, name),
        _ => "-".to_owned(),
    }
}

/// Adds `optimum.json`, `history.csv`, `convergence.svg` and `optimize.txt` for `found`,
/// whose best feasible evaluation is `best` and whose run is `run`; returns the text.
///
/// # Errors
/// [`CliError::Run`] if the convergence plot cannot be drawn.
pub(crate) fn add(
    outputs: &mut Outputs,
    spec: &Spec,
    found: &Found,
    best: usize,
    run: &RunOutput,
) -> Result<String, CliError> {
    let unit = objective_unit(spec, run);
    let mut runs = BTreeMap::new();
    for e in &found.history {
        *runs.entry(e.phase.name()).or_insert(0) += 1;
    }
    let result = ResultFile {
        spec: file_name(&spec.file),
        scenario: file_name(&spec.scenario.file),
        objective: ObjectiveOut {
            sense: spec.objective.sense.name(),
            terms: spec
                .objective
                .terms
                .iter()
                .map(|(n, w)| (n.as_str(), *w))
                .collect(),
            unit: unit.clone(),
        },
        variables: spec
            .variables
            .iter()
            .map(|v| VariableOut {
                path: &v.path,
                lower: v.lower,
                upper: v.upper,
                start: v.start,
            })
            .collect(),
        constraints: spec.constraints.iter().map(Constraint::text).collect(),
        optimum: point(spec, best, &found.history[best]),
        search: SearchOut {
            start_grid: spec.search.start_grid,
            max_evaluations: spec.search.max_evaluations,
            tolerance: spec.search.tolerance,
            evaluations: found.history.len(),
            runs,
            local_start: found.local_start,
            status: found.status.clone(),
        },
        history: found
            .history
            .iter()
            .enumerate()
            .map(|(i, e)| point(spec, i, e))
            .collect(),
    };
    outputs.add("optimum.json", output::json(&result));
    let (columns, rows) = history_table(spec, found, run, &unit);
    outputs.add("history.csv", output::csv(&columns, &rows));
    // The objective's column, then the best so far; plotted where both are defined.
    let k = 2 + spec.variables.len();
    let plotted: Vec<Vec<f64>> = rows
        .iter()
        .filter(|r| r[k].is_finite() && r[k + 1].is_finite())
        .cloned()
        .collect();
    let svg = plot::traces(
        &format!(
            "{} ({})",
            file_name(&spec.file),
            spec.objective.sense.name()
        ),
        &columns,
        0,
        &[k, k + 1],
        &plotted,
    )
    .map_err(|e| CliError::run(&spec.file, format!("plot: {e}")))?;
    outputs.add("convergence.svg", svg);
    let text = summary(spec, found, best, &unit);
    outputs.add("optimize.txt", text.clone());
    Ok(text)
}

/// `history.csv`: evaluation, phase (0 start, 1 grid, 2 local), the variables, the objective
/// (empty where undefined), the best feasible objective so far, each constraint's value, and
/// whether the design is feasible (1) or not (0).
fn history_table(
    spec: &Spec,
    found: &Found,
    run: &RunOutput,
    unit: &str,
) -> (Vec<Column>, Vec<Vec<f64>>) {
    let mut columns = vec![Column::new("evaluation", "-"), Column::new("phase", "-")];
    columns.extend(
        spec.variables
            .iter()
            .map(|v| Column::new(v.path.as_str(), "")),
    );
    columns.push(Column::new("objective", unit));
    columns.push(Column::new("best_feasible_objective", unit));
    for (i, c) in spec.constraints.iter().enumerate() {
        columns.push(match c {
            Constraint::AtLeast { metric, .. } | Constraint::AtMost { metric, .. } => {
                Column::new(format!("constraint_{i}_{metric}"), unit_of(run, metric))
            }
            Constraint::Outcome(outcome) => Column::new(format!("constraint_{i}_{outcome}"), "-"),
        });
    }
    columns.push(Column::new("feasible", "-"));
    let sense = spec.objective.sense;
    let mut best: Option<(f64, f64)> = None;
    let rows = found
        .history
        .iter()
        .enumerate()
        .map(|(i, e)| {
            if let (true, Some(m), Some(f)) = (e.feasible(), e.merit(sense), e.objective)
                && best.is_none_or(|(b, _)| m > b)
            {
                best = Some((m, f));
            }
            let mut row = vec![i as f64, e.phase.code()];
            row.extend(&e.values);
            row.push(e.objective.unwrap_or(f64::NAN));
            row.push(best.map_or(f64::NAN, |(_, f)| f));
            row.extend(e.values_constrained.iter().map(|v| v.unwrap_or(f64::NAN)));
            row.push(f64::from(u8::from(e.feasible())));
            row
        })
        .collect();
    (columns, rows)
}

/// The text summary: the optimum, its constraints, the search.
fn summary(spec: &Spec, found: &Found, best: usize, unit: &str) -> String {
    let e = &found.history[best];
    let mut s = format!(
        "{}: {} {} = {:.9e} {unit} at evaluation {best} of {} ({} from the start grid), \
         COBYLA {}\n",
        file_name(&spec.file),
        spec.objective.sense.name(),
        spec.objective
            .terms
            .iter()
            .map(|(n, w)| if *w == 1.0 {
                n.clone()
            } else {
                format!("{w} {n}")
            })
            .collect::<Vec<_>>()
            .join(" + "),
        e.objective.unwrap_or(f64::NAN),
        found.history.len(),
        found
            .history
            .iter()
            .filter(|e| e.phase == Phase::Grid)
            .count(),
        found.status,
    );
    for (v, x) in spec.variables.iter().zip(&e.values) {
        let _ = writeln!(
            s,
            "  {} = {:.9e}   (bounds [{}, {}])",
            v.path,
            x,
            num(v.lower),
            num(v.upper)
        );
    }
    for ((c, value), margin) in spec
        .constraints
        .iter()
        .zip(&e.values_constrained)
        .zip(&e.margins)
    {
        let _ = writeln!(
            s,
            "  constraint {}: value {:.6e}, margin {:+.3e} of the bound",
            c.text(),
            value.unwrap_or(f64::NAN),
            margin
        );
    }
    s
}

/// The error of a problem none of whose evaluated designs is feasible: each constraint no
/// design met (with the closest value found and where), or, if each was met somewhere, that
/// they are not met together; exit status 3 (valid input, no design within the bounds).
pub(crate) fn infeasible(spec: &Spec, found: &Found) -> CliError {
    let values = |e: &Evaluation| -> String {
        spec.variables
            .iter()
            .zip(&e.values)
            .map(|(v, x)| format!("{} = {x:e}", v.path))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut never = Vec::new();
    for (i, c) in spec.constraints.iter().enumerate() {
        let closest = found
            .history
            .iter()
            .filter(|e| e.values_constrained[i].is_some())
            .max_by(|a, b| a.margins[i].total_cmp(&b.margins[i]));
        match closest {
            Some(e) if e.margins[i] >= -super::evaluate::FEASIBILITY_TOLERANCE => {}
            Some(e) => never.push(format!(
                "constraint[{i}] `{}` is never met: the closest is {} (at {})",
                c.text(),
                match c {
                    Constraint::Outcome(_) =>
                        format!("outcome {}", e.outcome.as_deref().unwrap_or("none")),
                    _ => format!("{:e}", e.values_constrained[i].unwrap_or(f64::NAN)),
                },
                values(e)
            )),
            None => never.push(format!("constraint[{i}] `{}` is never defined", c.text())),
        }
    }
    let n = found.history.len();
    let message = if never.is_empty() {
        let reason = found
            .history
            .iter()
            .find_map(|e| e.reason.as_deref())
            .unwrap_or("no design ran");
        format!(
            "no feasible design in {n} evaluations: the constraints are each met somewhere \
             but never together with a defined objective (first reason: {reason})"
        )
    } else {
        format!(
            "no feasible design in {n} evaluations within the bounds: {}",
            never.join("; ")
        )
    };
    CliError::run(&spec.file, message)
}
