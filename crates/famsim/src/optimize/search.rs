//! The search: the variables' start, a start grid over the bounds run in parallel (rayon),
//! then COBYLA (the `cobyla` crate, Powell 1994: linear models of the objective and of each
//! constraint on a simplex, a trust region shrinking to the tolerance) from the best point
//! found, in the variables scaled to `[0, 1]` of their bounds. Every run is recorded in the
//! history in the order it was asked for; a point asked for twice is run once.

use std::cell::RefCell;
use std::collections::HashMap;

use cobyla::{Func, RhoBeg, StopTols};
use indicatif::ProgressBar;
use rayon::prelude::*;

use crate::error::CliError;

use super::evaluate::{Evaluation, Phase, evaluate};
use super::spec::Spec;

/// What the search found: every evaluation in order, and how COBYLA ended.
#[derive(Debug)]
pub(crate) struct Found {
    /// Every evaluation, in the order asked for.
    pub(crate) history: Vec<Evaluation>,
    /// Index into `history` of the COBYLA start.
    pub(crate) local_start: usize,
    /// COBYLA's end status (`XtolReached`, `MaxEvalReached`, ...).
    pub(crate) status: String,
}

impl Found {
    /// The index of the best feasible evaluation (the earliest of equals), if any.
    pub(crate) fn best(&self, spec: &Spec) -> Option<usize> {
        let sense = spec.objective.sense;
        let mut best: Option<(usize, f64)> = None;
        for (i, e) in self.history.iter().enumerate() {
            if let (true, Some(m)) = (e.feasible(), e.merit(sense))
                && best.is_none_or(|(_, b)| m > b)
            {
                best = Some((i, m));
            }
        }
        best.map(|(i, _)| i)
    }
}

/// The evaluations so far and the first fatal error.
struct State<'a> {
    spec: &'a Spec,
    progress: &'a ProgressBar,
    history: Vec<Evaluation>,
    /// Scaled point (bits) -> index into `history`.
    memo: HashMap<Vec<u64>, usize>,
    fatal: Option<CliError>,
}

impl State<'_> {
    fn key(u: &[f64]) -> Vec<u64> {
        u.iter().map(|x| x.to_bits()).collect()
    }

    fn values(&self, u: &[f64]) -> Vec<f64> {
        self.spec
            .variables
            .iter()
            .zip(u)
            .map(|(v, &x)| v.at(x))
            .collect()
    }

    fn record(&mut self, u: &[f64], evaluation: Evaluation) -> usize {
        let i = self.history.len();
        self.memo.insert(State::key(u), i);
        self.history.push(evaluation);
        i
    }

    /// The index of the evaluation at scaled point `u` (clamped to `[0, 1]`), run now if it
    /// has not been; `None` after a fatal error.
    fn at(&mut self, u: &[f64], phase: Phase) -> Option<usize> {
        let u: Vec<f64> = u.iter().map(|x| x.clamp(0.0, 1.0)).collect();
        if let Some(&i) = self.memo.get(&State::key(&u)) {
            return Some(i);
        }
        if self.fatal.is_some() {
            return None;
        }
        let result = evaluate(self.spec, self.values(&u), phase);
        self.progress.inc(1);
        match result {
            Ok((evaluation, _)) => Some(self.record(&u, evaluation)),
            Err(e) => {
                self.fatal = Some(e);
                None
            }
        }
    }
}

/// The points of the start grid in `[0, 1]^n`, `g` per variable, first variable slowest.
fn grid(n: usize, g: usize) -> Vec<Vec<f64>> {
    let total = g.pow(n as u32);
    (0..total)
        .map(|mut index| {
            let mut u = vec![0.0; n];
            for slot in u.iter_mut().rev() {
                *slot = (index % g) as f64 / (g - 1) as f64;
                index /= g;
            }
            u
        })
        .collect()
}

/// The evaluation COBYLA starts from: the best feasible one, else the least violating one
/// that ran (the largest smallest margin), else the first.
fn local_start(spec: &Spec, history: &[Evaluation]) -> usize {
    let sense = spec.objective.sense;
    let score = |e: &Evaluation| {
        let worst = e.margins.iter().copied().fold(f64::INFINITY, f64::min);
        let defined = e.objective.is_some() && e.outcome.is_some();
        match (e.feasible(), e.merit(sense)) {
            (true, Some(m)) => (2, m),
            _ if defined => (1, worst),
            _ => (0, 0.0),
        }
    };
    let mut best = 0;
    for (i, e) in history.iter().enumerate() {
        let (a, b) = (score(e), score(&history[best]));
        if a.0 > b.0 || (a.0 == b.0 && a.1 > b.1) {
            best = i;
        }
    }
    best
}

/// Runs the search of `spec`, ticking `progress` once per run (the grid's as they end).
///
/// # Errors
/// [`CliError::Input`] if the objective or a constraint names a metric the runs do not
/// report (the first run that works says which exist).
pub(crate) fn run(spec: &Spec, progress: &ProgressBar) -> Result<Found, CliError> {
    let n = spec.variables.len();
    let mut state = State {
        spec,
        progress,
        history: Vec::new(),
        memo: HashMap::new(),
        fatal: None,
    };
    let start: Vec<f64> = spec.variables.iter().map(|v| v.fraction(v.start)).collect();
    state.at(&start, Phase::Start);
    let g = spec.search.start_grid;
    if g >= 2 {
        let points: Vec<Vec<f64>> = grid(n, g)
            .into_iter()
            .filter(|u| !state.memo.contains_key(&State::key(u)))
            .collect();
        let values: Vec<Vec<f64>> = points.iter().map(|u| state.values(u)).collect();
        let results: Vec<Result<(Evaluation, _), CliError>> = values
            .into_par_iter()
            .map(|v| {
                let r = evaluate(spec, v, Phase::Grid);
                progress.inc(1);
                r
            })
            .collect();
        for (u, result) in points.iter().zip(results) {
            state.record(u, result?.0);
        }
    }
    if let Some(e) = state.fatal.take() {
        return Err(e);
    }
    let from = local_start(spec, &state.history);
    let (status, state) = local(state, from);
    if let Some(e) = state.fatal {
        return Err(e);
    }
    Ok(Found {
        history: state.history,
        local_start: from,
        status,
    })
}

/// COBYLA from evaluation `from`, with trust radius half a grid step (a quarter of the range
/// without a grid) down to the spec's tolerance. Returns COBYLA's status and the state.
fn local(state: State<'_>, from: usize) -> (String, State<'_>) {
    let spec = state.spec;
    let sense = spec.objective.sense;
    let e = &state.history[from];
    let u0: Vec<f64> = spec
        .variables
        .iter()
        .zip(&e.values)
        .map(|(v, &x)| v.fraction(x))
        .collect();
    // An undefined objective is given the worst defined one seen so far, so that COBYLA sees
    // finite numbers; the last constraint (`defined`) keeps it away from there.
    let fill = state
        .history
        .iter()
        .filter_map(|e| e.merit(sense))
        .fold(f64::INFINITY, f64::min);
    let fill = if fill.is_finite() { fill } else { 0.0 };
    let scale = e
        .merit(sense)
        .map(f64::abs)
        .filter(|s| s.is_finite() && *s > 0.0)
        .unwrap_or(1.0);
    let n = spec.variables.len();
    let n_c = spec.constraints.len();
    let g = spec.search.start_grid;
    let rho = if g >= 2 { 0.5 / (g - 1) as f64 } else { 0.25 };
    let stop = StopTols {
        xtol_abs: vec![spec.search.tolerance.min(rho); n],
        ..StopTols::default()
    };
    let cell = RefCell::new(state);
    let status = {
        // Objective (to minimise) and constraints (>= 0 met) at scaled point `u`.
        let at = |u: &[f64]| -> (f64, Vec<f64>) {
            let mut state = cell.borrow_mut();
            match state.at(u, Phase::Local) {
                Some(i) => {
                    let e = &state.history[i];
                    let f = -e.merit(sense).unwrap_or(fill) / scale;
                    let mut c = e.margins.clone();
                    c.push(if e.objective.is_some() { 1.0 } else { -1.0 });
                    (f, c)
                }
                None => (0.0, vec![0.0; n_c + 1]),
            }
        };
        let objective = |u: &[f64], _: &mut ()| at(u).0;
        let constraints: Vec<Box<dyn Func<()> + '_>> = (0..=n_c)
            .map(|k| Box::new(move |u: &[f64], _: &mut ()| at(u).1[k]) as Box<dyn Func<()> + '_>)
            .collect();
        // The crate hands each constraint's data to a callback typed by the objective's type:
        // both are given as `&dyn Func`, so that the two types are the same (DECISIONS.md).
        let objective: &dyn Func<()> = &objective;
        let cons: Vec<&dyn Func<()>> = constraints.iter().map(|c| c.as_ref()).collect();
        let result = cobyla::minimize(
            objective,
            &u0,
            &vec![(0.0, 1.0); n],
            &cons,
            (),
            spec.search.max_evaluations,
            RhoBeg::All(rho),
            Some(stop),
        );
        match result {
            Ok((s, _, _)) => format!("{s:?}"),
            Err((s, _, _)) => format!("{s:?}"),
        }
    };
    (status, cell.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_start_grid_spans_the_bounds_first_variable_slowest() {
        let g = grid(2, 3);
        assert_eq!(g.len(), 9);
        assert_eq!(g[0], [0.0, 0.0]);
        assert_eq!(g[1], [0.0, 0.5]);
        assert_eq!(g[3], [0.5, 0.0]);
        assert_eq!(g[8], [1.0, 1.0]);
        assert_eq!(grid(1, 2), [vec![0.0], vec![1.0]]);
    }
}
