//! Least squares: Levenberg-Marquardt (the `levenberg-marquardt` crate, a port of MINPACK's
//! `lmder`) in bounded coordinates, and the statistics at the optimum: the covariance
//! `s² (JᵀJ)⁻¹` with `s² = Σ r² / (m − n)` and the identifiability check.
//!
//! Bounds: each parameter `θ ∈ [lo, hi]` (the validators' range) is written
//! `θ = lo + (hi − lo) σ(φ)`, `σ(φ) = 1 / (1 + e^−φ)`, and the solver moves `φ` freely, so no
//! step leaves the range; near a bound this is a logarithmic scale, which also makes a modulus
//! of 1e6 Pa and a factor of 1 equally easy to step. `φ` is held within ±[`PHI_MAX`] so that
//! `θ` never rounds onto an open bound. The covariance is computed in `θ` at the optimum (the
//! same matrix as the delta method through the transform gives).
//!
//! Identifiability: the Jacobian `J` (rows × parameters) at the optimum is column-scaled to
//! unit columns and decomposed (SVD). A singular value below [`RANK_TOLERANCE`] times the
//! largest marks a direction of the scaled parameters that changes the model forces 1e7 times
//! less than the best-determined one; the parameters with a large share of that direction
//! (above [`NULL_SHARE`] of its largest component) are the ones the data cannot separate. A
//! parameter whose column is zero (no row depends on it) is such a group on its own.

use std::cell::RefCell;

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use lm_nalgebra::storage::Owned;
use lm_nalgebra::{DMatrix, DVector, Dyn};

use crate::error::FitError;
use crate::model::Model;

/// Largest `|φ|` of the bounded coordinates: `σ(±35)` is `1e-15` inside the bound's range, so
/// `θ` never rounds onto an open bound (a thickness of exactly `r0`).
pub const PHI_MAX: f64 = 35.0;
/// Relative singular value below which a direction counts as not determined by the data: a
/// relative parameter change along it moves the model 1e7 times less than along the best one,
/// so even forces measured to 1e-7 of their range could not resolve it.
pub const RANK_TOLERANCE: f64 = 1e-7;
/// Share of a null direction's largest component from which a parameter is named in it.
pub const NULL_SHARE: f64 = 0.1;
/// A start on a bound is moved this fraction of the range inside (a prestrain of 0 starts at
/// 0.001), because the bounded coordinate of a bound is infinite.
const START_INSET: f64 = 1e-3;

/// A bounded least-squares problem in the coordinates `φ`.
struct Problem<'a> {
    model: &'a Model<'a>,
    bounds: &'a [(f64, f64)],
    measured: DVector<f64>,
    phi: DVector<f64>,
    /// The first model failure, reported instead of the solver's bare "user" termination.
    failure: RefCell<Option<FitError>>,
}

fn sigmoid(phi: f64) -> f64 {
    1.0 / (1.0 + (-phi.clamp(-PHI_MAX, PHI_MAX)).exp())
}

/// `θ(φ)` and `dθ/dφ`.
fn from_phi(phi: f64, (lo, hi): (f64, f64)) -> (f64, f64) {
    let s = sigmoid(phi);
    (lo + (hi - lo) * s, (hi - lo) * s * (1.0 - s))
}

fn to_phi(theta: f64, (lo, hi): (f64, f64)) -> f64 {
    let u = (theta - lo) / (hi - lo);
    let u = if u > 0.0 && u < 1.0 {
        u
    } else if u <= 0.0 {
        START_INSET
    } else {
        1.0 - START_INSET
    };
    (u / (1.0 - u)).ln()
}

impl Problem<'_> {
    fn theta(&self) -> (Vec<f64>, Vec<f64>) {
        self.phi
            .iter()
            .zip(self.bounds)
            .map(|(&phi, &b)| from_phi(phi, b))
            .unzip()
    }

    fn evaluate(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        let (theta, _) = self.theta();
        match self.model.evaluate(&theta) {
            Ok(out) => Some(out),
            Err(e) => {
                self.failure.borrow_mut().get_or_insert(e);
                None
            }
        }
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.phi.copy_from(x);
    }

    fn params(&self) -> DVector<f64> {
        self.phi.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let (forces, _) = self.evaluate()?;
        Some(DVector::from_vec(forces) - &self.measured)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let (_, jacobian) = self.evaluate()?;
        let (_, slopes) = self.theta();
        let n = slopes.len();
        let mut j = DMatrix::from_row_slice(self.measured.len(), n, &jacobian);
        for (c, slope) in slopes.iter().enumerate() {
            j.column_mut(c).scale_mut(*slope);
        }
        Some(j)
    }
}

/// The optimum and how the solver got there.
pub(crate) struct Optimum {
    pub(crate) values: Vec<f64>,
    pub(crate) evaluations: usize,
    pub(crate) termination: String,
}

/// Minimises `Σ (F_model − F_measured)²` from `start` within `bounds`.
pub(crate) fn minimise(
    model: &Model<'_>,
    measured: &[f64],
    start: &[f64],
    bounds: &[(f64, f64)],
) -> Result<Optimum, FitError> {
    let problem = Problem {
        model,
        bounds,
        measured: DVector::from_column_slice(measured),
        phi: DVector::from_iterator(
            start.len(),
            start.iter().zip(bounds).map(|(&t, &b)| to_phi(t, b)),
        ),
        failure: RefCell::new(None),
    };
    let (problem, report) = LevenbergMarquardt::new()
        .with_ftol(1e-12)
        .with_xtol(1e-12)
        .with_gtol(1e-12)
        .minimize(problem);
    if let Some(e) = problem.failure.into_inner() {
        return Err(e);
    }
    let termination = format!("{:?}", report.termination);
    let converged = report.termination.was_successful()
        || matches!(
            report.termination,
            TerminationReason::NoImprovementPossible(_)
        );
    if !converged {
        return Err(FitError::NotConverged {
            reason: termination,
            evaluations: report.number_of_evaluations,
        });
    }
    let values = problem
        .phi
        .iter()
        .zip(bounds)
        .map(|(&phi, &b)| from_phi(phi, b).0)
        .collect();
    Ok(Optimum {
        values,
        evaluations: report.number_of_evaluations,
        termination,
    })
}

/// `(JᵀJ)⁻¹` of a `rows × n` row-major Jacobian, or the groups of parameters (indices) it
/// cannot separate.
pub(crate) fn inverse_normal_matrix(
    jacobian: &[f64],
    rows: usize,
    n: usize,
) -> Result<DMatrix<f64>, Vec<Vec<usize>>> {
    let j = DMatrix::from_row_slice(rows, n, jacobian);
    let norms: Vec<f64> = (0..n).map(|c| j.column(c).norm()).collect();
    let zero: Vec<Vec<usize>> = (0..n)
        .filter(|&c| !(norms[c] > 0.0 && norms[c].is_finite()))
        .map(|c| vec![c])
        .collect();
    if !zero.is_empty() {
        return Err(zero);
    }
    let mut scaled = j;
    for (c, norm) in norms.iter().enumerate() {
        scaled.column_mut(c).unscale_mut(*norm);
    }
    let svd = scaled.svd(false, true);
    let Some(v_t) = svd.v_t else {
        return Err(vec![(0..n).collect()]);
    };
    let largest = svd.singular_values.max();
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (k, &s) in svd.singular_values.iter().enumerate() {
        if s <= RANK_TOLERANCE * largest {
            let row = v_t.row(k);
            let top = row.amax();
            let group: Vec<usize> = (0..n)
                .filter(|&c| row[c].abs() >= NULL_SHARE * top)
                .collect();
            if !groups.contains(&group) {
                groups.push(group);
            }
        }
    }
    if !groups.is_empty() {
        groups.sort();
        return Err(groups);
    }
    // (JᵀJ)⁻¹ = D V Σ⁻² Vᵀ D with D = diag(1/‖J_c‖).
    let mut inverse = DMatrix::zeros(n, n);
    for (k, &s) in svd.singular_values.iter().enumerate() {
        let v = v_t.row(k).transpose();
        inverse += (&v * v.transpose()) / (s * s);
    }
    for a in 0..n {
        for b in 0..n {
            inverse[(a, b)] /= norms[a] * norms[b];
        }
    }
    Ok(inverse)
}
