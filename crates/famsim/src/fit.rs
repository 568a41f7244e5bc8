//! `famsim fit DATA.csv --params PARAMS --fit NAMES [--contact-surface S] [--out DIR]`: a
//! muscle's parameters fitted to measured quasi-static data (issue 21), by the `muscle-fit`
//! crate.
//!
//! DATA is a CSV whose header states every unit (columns: `muscle_fit::Measurements`, and the
//! README's "famsim fit" section); PARAMS a muscle parameter file as `famsim muscle` reads it,
//! holding the geometry and the start of every fitted value; NAMES a comma-separated list of
//! `gamma_f`, `k_eps`, `f_s`, `f_k`, `x_dot_s`, `modulus`, `thickness`, `prestrain` (or their
//! parameter-file fields). Writes into DIR (default `famsim-out/<data stem>`):
//! `fitted_params.json` (the parameter file with the fitted values, its `source` saying what
//! data they were fitted to, each with its standard error; `famsim muscle` reads it),
//! `fit.json` and `fit.txt` (the report), `residuals.csv` and `residuals.svg`.
//!
//! Exit status: 2 for a bad table, parameter file or `--fit` list (the message names the line
//! and column, or the field); 3 when the fit cannot be made from valid input (the data cannot
//! separate the named parameters, the solver does not converge).

use std::path::Path;

use fam_model::{ContactSurface, Fam};
use muscle_fit::{Fit, FitError, FitOptions, FitParam, Measurements};
use serde::Serialize;
use sim_core::ParamFile;

use crate::api;
use crate::error::{CliError, num};
use crate::input;
use crate::output::{self, Column, Outputs};
use crate::plot;
use crate::read;

/// The report file of a `famsim fit` output directory.
pub(crate) const MARKER: &str = "fit.json";

#[derive(Debug, Serialize)]
struct Report<'a> {
    data_file: String,
    params_file: String,
    rows: usize,
    columns: &'a [String],
    ignored_columns: &'a [String],
    /// Names of the estimates that sit within one standard error of a bound.
    at_bound: Vec<&'static str>,
    fit: &'a Fit,
}

/// Fits and writes the outputs.
///
/// # Errors
/// As [`outputs`], or [`CliError::Io`] when writing.
pub(crate) fn main(
    data_file: &Path,
    params_file: &Path,
    names: &str,
    contact_surface: Option<ContactSurface>,
    out: Option<&Path>,
) -> Result<(), CliError> {
    let (outputs, text) = outputs(data_file, params_file, names, contact_surface)?;
    let out = out.map_or_else(|| output::default_out(data_file), Path::to_path_buf);
    outputs.commit(&out)?;
    say!("{text}");
    sayln!("written to {}", out.display());
    Ok(())
}

/// Fits and returns the files `famsim fit` writes, and its text report.
///
/// # Errors
/// [`CliError::Input`] for a bad table, parameter file or list; [`CliError::Run`] for a fit
/// that cannot be made.
pub(crate) fn outputs(
    data_file: &Path,
    params_file: &Path,
    names: &str,
    contact_surface: Option<ContactSurface>,
) -> Result<(Outputs, String), CliError> {
    let (fam, source) = api::read_muscle(&api::Source::File(params_file))?;
    let parameters = FitParam::parse_list(names)
        .map_err(|e| CliError::input(data_file, format!("argument `--fit`: {e}")))?;
    let text = read::bounded_text(data_file, input::MAX_FILE_BYTES)?;
    let data = Measurements::from_csv(&text, fam.geometry())
        .map_err(|e| CliError::input(data_file, e.to_string()))?;
    let options = FitOptions {
        parameters,
        contact_surface,
    };
    let result = muscle_fit::fit(fam.params(), &data, &options)
        .map_err(|e| fit_error(e, data_file, params_file))?;
    let data_name = file_name(data_file);
    let params_name = file_name(params_file);
    let fitted = ParamFile {
        source: source_note(&result, &data, &data_name, &params_name, source.as_deref()),
        params: result.params.clone(),
    };
    // The written file must read back as a muscle (it does: every value is in its bounds).
    Fam::new(fitted.params.clone()).map_err(|e| CliError::run(data_file, e))?;
    let (columns, rows) = residual_table(&result, &data);
    let estimates = result
        .estimates
        .iter()
        .flat_map(|e| [e.value, e.standard_error]);
    if let Some(why) = output::non_finite(&columns, &rows).or_else(|| {
        estimates
            .filter(|x| !x.is_finite())
            .map(|x| format!("the report would hold {x}"))
            .next()
    }) {
        return Err(CliError::run(data_file, why));
    }
    let report = Report {
        data_file: data_name.clone(),
        params_file: params_name.clone(),
        rows: data.rows().len(),
        columns: data.columns(),
        ignored_columns: data.ignored_columns(),
        at_bound: result
            .estimates
            .iter()
            .filter(|e| e.at_bound())
            .map(|e| e.name)
            .collect(),
        fit: &result,
    };
    let text = text_report(&report);
    let residual = columns.len() - 1;
    let svg = plot::scatter(
        &format!("{data_name}: measured minus fitted force"),
        &columns,
        2,
        &[residual],
        &rows,
    )
    .map_err(|e| CliError::run(data_file, format!("plot: {e}")))?;
    let mut outputs = Outputs::default();
    outputs.add(MARKER, output::json(&report));
    outputs.add("fit.txt", text.clone());
    outputs.add("fitted_params.json", output::json(&fitted));
    outputs.add("residuals.csv", output::csv(&columns, &rows));
    outputs.add("residuals.svg", svg);
    Ok((outputs, text))
}

/// A fit error as a command-line error: the user's input (2) or a fit valid input cannot
/// give (3).
fn fit_error(e: FitError, data_file: &Path, params_file: &Path) -> CliError {
    match e {
        FitError::Data(_) | FitError::TooFewRows { .. } | FitError::NeedsRate { .. } => {
            CliError::input(data_file, e.to_string())
        }
        FitError::UnknownParameter { .. }
        | FitError::NoParameters
        | FitError::RepeatedParameter { .. }
        | FitError::NotInForceLaw { .. } => {
            CliError::input(params_file, format!("argument `--fit`: {e}"))
        }
        FitError::Param(error) => CliError::Param {
            file: params_file.to_path_buf(),
            error,
        },
        FitError::Model { .. }
        | FitError::NotConverged { .. }
        | FitError::NotIdentifiable { .. } => CliError::run(data_file, e),
    }
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The fitted file's `source`: what data, what values, and where the rest came from.
fn source_note(
    fit: &Fit,
    data: &Measurements,
    data_name: &str,
    params_name: &str,
    start_source: Option<&str>,
) -> String {
    let rows = data.rows();
    let span = |f: fn(&muscle_fit::Measurement) -> f64| {
        rows.iter()
            .map(f)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            })
    };
    let (p_lo, p_hi) = span(|m| m.gauge_pressure_pa);
    let (e_lo, e_hi) = span(|m| m.strain);
    let rates = if data.has_rate() {
        ", with contraction rates"
    } else {
        ", static (no contraction rate)"
    };
    format!(
        "FITTED by `famsim fit` to {data_name} ({} rows, gauge pressure {}-{} kPa, strain \
         {:.4}-{:.4}{rates}): {} (1 s.e.); residual standard deviation {:.4} N over {} degrees of \
         freedom. Standard errors are the linearised least-squares ones, s^2 (J^T J)^-1 at the \
         optimum. \
         Every other value as in {params_name}{}",
        rows.len(),
        num(p_lo / 1e3),
        num(p_hi / 1e3),
        e_lo,
        e_hi,
        fit.summary(),
        fit.residual_sd_n,
        fit.degrees_of_freedom,
        start_source.map_or_else(|| ".".to_owned(), |s| format!(", whose source reads: {s}"))
    )
}

/// `residuals.csv`: each row's line, pressure, strain, rate, measured and model force and the
/// residual.
fn residual_table(fit: &Fit, data: &Measurements) -> (Vec<Column>, Vec<Vec<f64>>) {
    let rate = data.has_rate();
    let mut columns = vec![
        Column::new("line", "-"),
        Column::new("gauge_pressure", "Pa"),
        Column::new("strain", "-"),
    ];
    if rate {
        columns.push(Column::new("contraction_rate", "m/s"));
    }
    columns.extend([
        Column::new("measured_force", "N"),
        Column::new("model_force", "N"),
        Column::new("residual", "N"),
    ]);
    let rows = data
        .rows()
        .iter()
        .zip(data.lines())
        .zip(fit.model_force_n.iter().zip(&fit.residual_n))
        .map(|((m, &line), (&model, &residual))| {
            let mut row = vec![line as f64, m.gauge_pressure_pa, m.strain];
            if rate {
                row.push(m.contraction_rate_m_per_s.unwrap_or(0.0));
            }
            row.extend([m.force_n, model, residual]);
            row
        })
        .collect();
    (columns, rows)
}

fn text_report(report: &Report<'_>) -> String {
    let fit = report.fit;
    let mut s = format!(
        "fit of {} ({} rows) from {}:\n",
        report.data_file, report.rows, report.params_file
    );
    for e in &fit.estimates {
        s.push_str(&format!(
            "  {} = {} [{}] (1 s.e.; start {})\n",
            e.name,
            muscle_fit::with_error(e.value, e.standard_error),
            e.unit,
            num(e.initial)
        ));
    }
    s.push_str(&format!(
        "  residual standard deviation = {:.4} N (RMS {:.4} N), {} degrees of freedom\n",
        fit.residual_sd_n, fit.residual_rms_n, fit.degrees_of_freedom
    ));
    for (a, ea) in fit.estimates.iter().enumerate() {
        for (b, eb) in fit.estimates.iter().enumerate().skip(a + 1) {
            s.push_str(&format!(
                "  correlation {} / {} = {:.3}\n",
                ea.name, eb.name, fit.correlation[a][b]
            ));
        }
    }
    s.push_str(&format!(
        "  solver: {} after {} evaluations\n",
        fit.termination, fit.evaluations
    ));
    for name in &report.at_bound {
        s.push_str(&format!(
            "  warning: {name} lies within one standard error of its bound: the bound, not the \
             data, decides it\n"
        ));
    }
    if let Some(v) = &fit.volume {
        s.push_str(&format!(
            "  volume check: measured minus geometric volume RMS {} m^3, largest {:.2} %\n",
            num(v.rms_deviation_m3),
            100.0 * v.max_relative_deviation
        ));
    }
    if !report.ignored_columns.is_empty() {
        s.push_str(&format!(
            "  ignored columns: {}\n",
            report.ignored_columns.join(", ")
        ));
    }
    s
}
