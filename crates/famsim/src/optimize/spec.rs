//! The optimisation spec file: the scenario, the design variables with their bounds, the
//! objective, the constraints and the search settings, read (module `read`, `input`) and
//! checked before any run, every error naming the spec's field.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

use crate::error::{CliError, num};
use crate::input;
use crate::scenario::Scenario;

/// Most design variables a spec may name (COBYLA builds a simplex of n + 1 runs, and the start
/// grid has `start_grid^n` points).
pub(crate) const MAX_VARIABLES: usize = 8;
/// Most points of the start grid.
const MAX_GRID_POINTS: usize = 10_000;
/// Most evaluations of the local search.
const MAX_EVALUATIONS: usize = 100_000;
/// Allowed range of `search.tolerance` (a fraction of each variable's range).
const TOLERANCE_RANGE: (f64, f64) = (1e-12, 0.5);

/// A spec file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecFile {
    /// Scenario or system file, relative to the spec.
    scenario: String,
    /// The design variables.
    variable: Vec<VariableSpec>,
    /// What to maximise or minimise.
    objective: ObjectiveSpec,
    /// The constraints (none: only the bounds).
    #[serde(default)]
    constraint: Vec<ConstraintSpec>,
    /// Search settings.
    #[serde(default)]
    search: SearchSpec,
}

/// One design variable as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct VariableSpec {
    path: String,
    lower: f64,
    upper: f64,
    start: Option<f64>,
}

/// The objective as written: exactly one of `maximize` and `minimize`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectiveSpec {
    maximize: Option<Terms>,
    minimize: Option<Terms>,
}

/// One metric, or a weighted sum of metrics `{name = weight, ...}`.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum Terms {
    One(String),
    Sum(BTreeMap<String, f64>),
}

/// One constraint as written: a metric with `min` and/or `max`, or the run's `outcome`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConstraintSpec {
    metric: Option<String>,
    min: Option<f64>,
    max: Option<f64>,
    outcome: Option<String>,
}

/// The `[search]` table.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct SearchSpec {
    /// Points per variable of the start grid, run in parallel; 0 or 1: no grid, the local
    /// search starts at the variables' `start`.
    pub(crate) start_grid: usize,
    /// Most evaluations of the local search (COBYLA).
    pub(crate) max_evaluations: usize,
    /// The local search stops when its trust region is below this fraction of every
    /// variable's range.
    pub(crate) tolerance: f64,
}

impl Default for SearchSpec {
    fn default() -> SearchSpec {
        SearchSpec {
            start_grid: 5,
            max_evaluations: 100,
            tolerance: 1e-4,
        }
    }
}

/// A design variable: a number of the scenario and its bounds.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Variable {
    /// Its path in the scenario (`fam.geometry.initial_braid_angle_rad`).
    pub(crate) path: String,
    /// Lower bound, in the scenario's units.
    pub(crate) lower: f64,
    /// Upper bound.
    pub(crate) upper: f64,
    /// Where the local search starts if there is no start grid (default: the middle).
    pub(crate) start: f64,
}

impl Variable {
    /// The value at `u` in `[0, 1]` of the range (clamped).
    pub(crate) fn at(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        self.lower + u * (self.upper - self.lower)
    }

    /// The fraction of the range at which `value` lies.
    pub(crate) fn fraction(&self, value: f64) -> f64 {
        (value - self.lower) / (self.upper - self.lower)
    }
}

/// Whether the objective is maximised or minimised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Sense {
    /// Larger is better.
    Maximize,
    /// Smaller is better.
    Minimize,
}

impl Sense {
    /// `maximize` or `minimize`, as in the spec.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Sense::Maximize => "maximize",
            Sense::Minimize => "minimize",
        }
    }
}

/// The objective: a weighted sum of metrics (one metric with weight 1), and its sense.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Objective {
    /// Maximise or minimise.
    pub(crate) sense: Sense,
    /// Metric names and weights.
    pub(crate) terms: Vec<(String, f64)>,
}

/// A constraint on one run.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Constraint {
    /// `min <= metric`.
    AtLeast {
        /// The metric.
        metric: String,
        /// The bound.
        bound: f64,
    },
    /// `metric <= max`.
    AtMost {
        /// The metric.
        metric: String,
        /// The bound.
        bound: f64,
    },
    /// The run ends with this outcome (`completed`).
    Outcome(String),
}

impl Constraint {
    /// `average_velocity >= 0.007`, `outcome = completed`: for messages and tables.
    pub(crate) fn text(&self) -> String {
        match self {
            Constraint::AtLeast { metric, bound } => format!("{metric} >= {}", num(*bound)),
            Constraint::AtMost { metric, bound } => format!("{metric} <= {}", num(*bound)),
            Constraint::Outcome(outcome) => format!("outcome = {outcome}"),
        }
    }
}

/// A checked spec.
#[derive(Debug)]
pub(crate) struct Spec {
    /// The spec file.
    pub(crate) file: std::path::PathBuf,
    /// The scenario it optimises.
    pub(crate) scenario: Scenario,
    /// The design variables.
    pub(crate) variables: Vec<Variable>,
    /// The objective.
    pub(crate) objective: Objective,
    /// The constraints, in spec order (`constraint[i]`).
    pub(crate) constraints: Vec<Constraint>,
    /// The search settings.
    pub(crate) search: SearchSpec,
}

/// Reads and checks the spec `file` and the scenario it names.
///
/// # Errors
/// [`CliError::Input`] naming the field of the spec (or the scenario file) at fault.
pub(crate) fn load(file: &Path) -> Result<Spec, CliError> {
    let raw: SpecFile = input::parse(input::read_tree(file)?.0, file, "")?;
    let scenario_file = file.parent().unwrap_or(Path::new(".")).join(&raw.scenario);
    if !scenario_file.is_file() {
        return Err(CliError::field(
            file,
            "scenario",
            format!(
                "= \"{}\": no such file {}",
                raw.scenario,
                scenario_file.display()
            ),
        ));
    }
    let scenario = Scenario::load(&scenario_file)?;
    if raw.variable.is_empty() || raw.variable.len() > MAX_VARIABLES {
        return Err(CliError::field(
            file,
            "variable",
            format!(
                "{} variables; allowed 1 to {MAX_VARIABLES}",
                raw.variable.len()
            ),
        ));
    }
    let mut variables: Vec<Variable> = Vec::with_capacity(raw.variable.len());
    for (i, v) in raw.variable.into_iter().enumerate() {
        let field = format!("variable[{i}]");
        variables.push(variable(file, &scenario, &field, v, &variables)?);
    }
    let objective = objective(file, raw.objective)?;
    let constraints = raw
        .constraint
        .into_iter()
        .enumerate()
        .map(|(i, c)| constraint(file, &format!("constraint[{i}]"), c))
        .collect::<Result<Vec<_>, _>>()?;
    let search = raw.search;
    let grid = search
        .start_grid
        .checked_pow(variables.len() as u32)
        .filter(|&n| n <= MAX_GRID_POINTS);
    if grid.is_none() {
        return Err(CliError::field(
            file,
            "search.start_grid",
            format!(
                "= {}: {} variables make more than the allowed {MAX_GRID_POINTS} grid points",
                search.start_grid,
                variables.len()
            ),
        ));
    }
    if !(1..=MAX_EVALUATIONS).contains(&search.max_evaluations) {
        return Err(CliError::field(
            file,
            "search.max_evaluations",
            format!(
                "= {} is outside the allowed range [1, {MAX_EVALUATIONS}]",
                search.max_evaluations
            ),
        ));
    }
    if !(TOLERANCE_RANGE.0..=TOLERANCE_RANGE.1).contains(&search.tolerance) {
        return Err(CliError::field(
            file,
            "search.tolerance",
            format!(
                "= {} is outside the allowed range [{}, {}] (a fraction of each variable's range)",
                num(search.tolerance),
                num(TOLERANCE_RANGE.0),
                num(TOLERANCE_RANGE.1)
            ),
        ));
    }
    Ok(Spec {
        file: file.to_path_buf(),
        scenario,
        variables,
        objective,
        constraints,
        search,
    })
}

/// Checks one variable: a non-integer number of the scenario, not named twice, finite bounds
/// `lower < upper`, a start within them.
fn variable(
    file: &Path,
    scenario: &Scenario,
    field: &str,
    v: VariableSpec,
    earlier: &[Variable],
) -> Result<Variable, CliError> {
    if scenario.check_path(file, field, &v.path)? {
        return Err(CliError::field(
            file,
            &format!("{field}.path"),
            format!(
                "= \"{}\" is a whole number in the scenario; a design variable must be a \
                 continuous quantity (sweep whole numbers with famsim sweep)",
                v.path
            ),
        ));
    }
    if earlier.iter().any(|e| e.path == v.path) {
        return Err(CliError::field(
            file,
            &format!("{field}.path"),
            format!("= \"{}\" is named twice", v.path),
        ));
    }
    if !(v.lower.is_finite() && v.upper.is_finite() && v.lower < v.upper) {
        return Err(CliError::field(
            file,
            field,
            format!(
                "lower = {} and upper = {} must be finite with lower < upper",
                num(v.lower),
                num(v.upper)
            ),
        ));
    }
    let start = v.start.unwrap_or(0.5 * (v.lower + v.upper));
    if !(v.lower..=v.upper).contains(&start) {
        return Err(CliError::field(
            file,
            &format!("{field}.start"),
            format!(
                "= {} is outside the bounds [{}, {}]",
                num(start),
                num(v.lower),
                num(v.upper)
            ),
        ));
    }
    Ok(Variable {
        path: v.path,
        lower: v.lower,
        upper: v.upper,
        start,
    })
}

/// Checks the objective: exactly one of `maximize`, `minimize`; finite non-zero weights.
fn objective(file: &Path, o: ObjectiveSpec) -> Result<Objective, CliError> {
    let (sense, terms) = match (o.maximize, o.minimize) {
        (Some(t), None) => (Sense::Maximize, t),
        (None, Some(t)) => (Sense::Minimize, t),
        _ => {
            return Err(CliError::field(
                file,
                "objective",
                "give exactly one of `maximize` and `minimize` (a metric, or a table of \
                 metric = weight)",
            ));
        }
    };
    let field = format!("objective.{}", sense.name());
    let terms = match terms {
        Terms::One(name) => vec![(name, 1.0)],
        Terms::Sum(map) => map.into_iter().collect(),
    };
    if terms.is_empty() {
        return Err(CliError::field(file, &field, "name at least one metric"));
    }
    if let Some((name, w)) = terms.iter().find(|(_, w)| !(w.is_finite() && *w != 0.0)) {
        return Err(CliError::field(
            file,
            &format!("{field}.{name}"),
            format!("= {} must be a finite, non-zero weight", num(*w)),
        ));
    }
    Ok(Objective { sense, terms })
}

/// Checks one constraint: a metric with `min` and/or `max` (finite, `min <= max`), or an
/// `outcome` alone.
fn constraint(file: &Path, field: &str, c: ConstraintSpec) -> Result<Constraint, CliError> {
    let bad = |what: &str| CliError::field(file, field, what.to_owned());
    match (c.metric, c.min, c.max, c.outcome) {
        (Some(metric), Some(bound), None, None) if bound.is_finite() => {
            Ok(Constraint::AtLeast { metric, bound })
        }
        (Some(metric), None, Some(bound), None) if bound.is_finite() => {
            Ok(Constraint::AtMost { metric, bound })
        }
        (None, None, None, Some(outcome)) => Ok(Constraint::Outcome(outcome)),
        (Some(_), Some(_), Some(_), None) => Err(bad(
            "give `min` or `max`, not both (write two constraints for a band)",
        )),
        (Some(_), ..) => Err(bad(
            "a metric constraint needs one finite bound, `min` or `max`",
        )),
        _ => Err(bad(
            "give `metric` with `min` or `max`, or `outcome` (e.g. outcome = \"completed\")",
        )),
    }
}
