//! [`fit`]: the fitted parameter file, each estimate with its standard error, the residuals
//! and the checks, from a start parameter file, the measurements and the names of the
//! parameters to fit.

use fam_model::{ContactSurface, CorrectionParams, Fam, FamForceLaw, FamParams, ForceLawParams};
use serde::Serialize;

use crate::data::Measurements;
use crate::error::FitError;
use crate::model::Model;
use crate::param::{DEFAULT_FRICTION, FitParam, Group};
use crate::solve;

/// What to fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// The parameters to fit, in any combination (the others keep the start file's values).
    pub parameters: Vec<FitParam>,
    /// The contact-surface reading of eq. 14 to fit friction with; `None` keeps the start
    /// file's (or the default S-a when it has no friction).
    pub contact_surface: Option<ContactSurface>,
}

/// One fitted parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Estimate {
    /// Short name (`gamma_f`).
    pub name: &'static str,
    /// Field of the parameter file (`force_correction`).
    pub field: &'static str,
    /// ASCII unit.
    pub unit: &'static str,
    /// Value the fit started from.
    pub initial: f64,
    /// Fitted value.
    pub value: f64,
    /// Standard error, `sqrt` of the covariance's diagonal (0 for noise-free data).
    pub standard_error: f64,
    /// Lower end of the range the fit keeps it in (the validators').
    pub lower_bound: f64,
    /// Upper end of that range.
    pub upper_bound: f64,
}

impl Estimate {
    /// Whether the estimate lies within one standard error of a bound (then the bound, not the
    /// data, decides it and the standard error does not describe it).
    pub fn at_bound(&self) -> bool {
        let margin = self
            .standard_error
            .max(1e-9 * (self.upper_bound - self.lower_bound));
        self.value - self.lower_bound <= margin || self.upper_bound - self.value <= margin
    }
}

/// The check of a volume column against the sleeve geometry, which no fitted parameter
/// changes (eqs. 4, 15).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VolumeCheck {
    /// RMS of measured minus geometric volume \[m³\].
    pub rms_deviation_m3: f64,
    /// Largest `|measured − geometric| / geometric` [-].
    pub max_relative_deviation: f64,
}

/// A finished fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fit {
    /// The start parameters with the fitted values in place (a corrected law where the
    /// correction factors were fitted).
    pub params: FamParams,
    /// The fitted parameters, in the order asked.
    pub estimates: Vec<Estimate>,
    /// Covariance `s² (JᵀJ)⁻¹` of the estimates (units: products of theirs).
    pub covariance: Vec<Vec<f64>>,
    /// Correlation matrix of the estimates [-].
    pub correlation: Vec<Vec<f64>>,
    /// Model force at each row \[N\].
    pub model_force_n: Vec<f64>,
    /// Measured minus model force at each row \[N\].
    pub residual_n: Vec<f64>,
    /// Residual degrees of freedom `m − n`.
    pub degrees_of_freedom: usize,
    /// RMS residual \[N\].
    pub residual_rms_n: f64,
    /// Residual standard deviation `s = sqrt(Σ r² / (m − n))` \[N\], the noise estimate.
    pub residual_sd_n: f64,
    /// Residual evaluations of the solver.
    pub evaluations: usize,
    /// The solver's termination reason.
    pub termination: String,
    /// The volume check, when the data have a volume column.
    pub volume: Option<VolumeCheck>,
}

impl Fit {
    /// `gamma_f = 0.97037 ± 0.00090 [-]; k_eps = ...`: each estimate with its standard error
    /// ([`with_error`]).
    pub fn summary(&self) -> String {
        self.estimates
            .iter()
            .map(|e| {
                format!(
                    "{} = {} [{}]",
                    e.name,
                    with_error(e.value, e.standard_error),
                    e.unit
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    }
}

/// `value ± error` with the error to two significant digits and the value to the same
/// decimal place (`0.97037 ± 0.00090`, `1.5012e6 ± 3.1e3`); an error of 0 prints the value in
/// full.
pub fn with_error(value: f64, error: f64) -> String {
    if !(error > 0.0 && error.is_finite() && value.is_finite()) {
        return format!("{value} ± {error}");
    }
    let error_exp = error.log10().floor() as i32;
    let value_exp = if value == 0.0 {
        error_exp
    } else {
        value.abs().log10().floor() as i32
    };
    if (-3..5).contains(&value_exp) {
        let places = (1 - error_exp).max(0) as usize;
        format!("{value:.places$} ± {error:.places$}")
    } else {
        let digits = (value_exp - error_exp + 1).max(1) as usize;
        format!("{value:.digits$e} ± {error:.1e}")
    }
}

/// The force-law kind of a parameter file, as its `kind` tag reads.
fn kind(params: &FamParams) -> &'static str {
    match params.force_law {
        ForceLawParams::Ideal => "ideal",
        ForceLawParams::Corrected(_) => "corrected",
        ForceLawParams::CorrectedFromMeasurement(_) => "corrected_from_measurement",
        ForceLawParams::ElasticBladder(_) => "elastic_bladder",
    }
}

/// The start parameters made ready for the fit: an ideal or measured-corrected law becomes a
/// corrected law with its factors when a factor is fitted, a muscle without friction gets
/// [`DEFAULT_FRICTION`] when friction is fitted, and the contact surface is the one asked for.
///
/// # Errors
/// [`FitError::NotInForceLaw`] for a correction factor with an elastic bladder or a bladder
/// parameter without one; [`FitError::NeedsRate`] for friction without a rate column;
/// [`FitError::Param`] for a start the validators refuse.
pub fn prepare(
    start: &FamParams,
    options: &FitOptions,
    has_rate: bool,
) -> Result<FamParams, FitError> {
    let mut params = start.clone();
    let fam = Fam::new(params.clone())?;
    for &p in &options.parameters {
        match p.group() {
            Group::Corrected => {
                let corrections = match fam.force_law() {
                    FamForceLaw::Corrected(law) => *law.corrections(),
                    FamForceLaw::Ideal(_) => CorrectionParams {
                        force_correction: 1.0,
                        strain_correction: 1.0,
                    },
                    FamForceLaw::ElasticBladder(_) => {
                        return Err(FitError::NotInForceLaw {
                            parameter: p.name(),
                            belongs: "corrected",
                            kind: kind(start),
                        });
                    }
                };
                params.force_law = ForceLawParams::Corrected(corrections);
            }
            Group::Bladder => {
                if !matches!(params.force_law, ForceLawParams::ElasticBladder(_)) {
                    return Err(FitError::NotInForceLaw {
                        parameter: p.name(),
                        belongs: "elastic_bladder",
                        kind: kind(start),
                    });
                }
            }
            Group::Friction => {
                if !has_rate {
                    return Err(FitError::NeedsRate {
                        parameter: p.name(),
                    });
                }
                params.friction.get_or_insert(DEFAULT_FRICTION);
            }
        }
    }
    if let (Some(surface), Some(friction)) = (options.contact_surface, params.friction.as_mut()) {
        friction.contact_surface = surface;
    }
    Fam::new(params.clone())?;
    Ok(params)
}

/// Fits `options.parameters` of the muscle `start` to `data` by least squares on the force.
///
/// # Errors
/// [`FitError`]: no or repeated parameters, a parameter the start's force law does not have,
/// friction without a rate column, not more rows than parameters, a model that cannot be
/// evaluated, a fit that does not converge, or data that cannot separate some parameters
/// ([`FitError::NotIdentifiable`], naming them).
pub fn fit(start: &FamParams, data: &Measurements, options: &FitOptions) -> Result<Fit, FitError> {
    let parameters = &options.parameters;
    if parameters.is_empty() {
        return Err(FitError::NoParameters);
    }
    for (i, p) in parameters.iter().enumerate() {
        if parameters[..i].contains(p) {
            return Err(FitError::RepeatedParameter { name: p.name() });
        }
    }
    let base = prepare(start, options, data.has_rate())?;
    let (rows, n) = (data.rows().len(), parameters.len());
    if rows <= n {
        return Err(FitError::TooFewRows {
            rows,
            parameters: n,
        });
    }
    let bounds: Vec<(f64, f64)> = parameters.iter().map(|p| p.bounds(&base)).collect();
    let initial: Vec<f64> = parameters
        .iter()
        .map(|p| p.get(&base).unwrap_or(f64::NAN))
        .collect();
    let model = Model {
        base,
        parameters,
        data,
    };
    let measured: Vec<f64> = data.rows().iter().map(|m| m.force_n).collect();
    let optimum = solve::minimise(&model, &measured, &initial, &bounds)?;
    let (model_force_n, jacobian) = model.evaluate(&optimum.values)?;
    let inverse = solve::inverse_normal_matrix(&jacobian, rows, n).map_err(|groups| {
        FitError::NotIdentifiable {
            groups: groups
                .iter()
                .map(|g| g.iter().map(|&i| parameters[i].name()).collect())
                .collect(),
        }
    })?;
    let residual_n: Vec<f64> = measured
        .iter()
        .zip(&model_force_n)
        .map(|(m, f)| m - f)
        .collect();
    let ssr: f64 = residual_n.iter().map(|r| r * r).sum();
    let degrees_of_freedom = rows - n;
    let variance = ssr / degrees_of_freedom as f64;
    let covariance: Vec<Vec<f64>> = (0..n)
        .map(|a| (0..n).map(|b| variance * inverse[(a, b)]).collect())
        .collect();
    let sd: Vec<f64> = (0..n).map(|a| covariance[a][a].sqrt()).collect();
    // A residual or a covariance that overflows (forces of absurd size that still pass the
    // table's checks) has no standard error: refuse it rather than report an infinite one.
    if let Some(i) = sd.iter().position(|s| !s.is_finite()) {
        return Err(FitError::Model {
            message: format!(
                "the standard error of `{}` is not finite (residual sum of squares {ssr:e} N^2)",
                parameters[i].name()
            ),
        });
    }
    let correlation = (0..n)
        .map(|a| {
            (0..n)
                .map(|b| {
                    if a == b {
                        1.0
                    } else if sd[a] > 0.0 && sd[b] > 0.0 {
                        covariance[a][b] / (sd[a] * sd[b])
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    let estimates = parameters
        .iter()
        .enumerate()
        .map(|(i, p)| Estimate {
            name: p.name(),
            field: p.field(),
            unit: p.unit(),
            initial: initial[i],
            value: optimum.values[i],
            standard_error: sd[i],
            lower_bound: bounds[i].0,
            upper_bound: bounds[i].1,
        })
        .collect();
    let params = model.params_at(&optimum.values);
    let volume = volume_check(&params, data)?;
    Ok(Fit {
        params,
        estimates,
        covariance,
        correlation,
        model_force_n,
        residual_n,
        degrees_of_freedom,
        residual_rms_n: (ssr / rows as f64).sqrt(),
        residual_sd_n: variance.sqrt(),
        evaluations: optimum.evaluations,
        termination: optimum.termination,
        volume,
    })
}

/// Measured volumes against the sleeve geometry, when every row has one.
fn volume_check(params: &FamParams, data: &Measurements) -> Result<Option<VolumeCheck>, FitError> {
    let fam = Fam::new(params.clone())?;
    let mut sum = 0.0;
    let mut max_relative: f64 = 0.0;
    for m in data.rows() {
        let Some(measured) = m.volume_m3 else {
            return Ok(None);
        };
        let geometric = fam
            .geometry()
            .volume(m.strain)
            .map_err(|e| FitError::Model {
                message: e.to_string(),
            })?
            .volume_m3;
        sum += (measured - geometric).powi(2);
        max_relative = max_relative.max(((measured - geometric) / geometric).abs());
    }
    Ok(Some(VolumeCheck {
        rms_deviation_m3: (sum / data.rows().len() as f64).sqrt(),
        max_relative_deviation: max_relative,
    }))
}
