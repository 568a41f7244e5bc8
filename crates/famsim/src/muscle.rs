//! `famsim muscle PARAMS [--pressure-kpa P,...] [--out DIR]`: a muscle's blocked force, free
//! strain and threshold pressure, and its force–strain curves.
//!
//! PARAMS is a muscle parameter file (`data/params/*fam*.json`, `{"source", "params"}`, or the
//! same in TOML, or the bare `params` table). Forces are the muscle's static force law
//! `F(ε, P)` without braid friction (`fam_model::QuasiStaticActuator` with no friction): the
//! blocked force is `F(0, P)`, the free strain the root of `F(ε, P) = 0`. The threshold
//! pressure (below it the muscle does not pull) exists for the elastic-bladder law only.
//!
//! Writes into DIR (default `famsim-out/<params stem>`): `muscle.json`, `force_strain.csv`
//! (strain, then one force column per pressure) and `force_strain.svg`.

use std::path::Path;

use fam_model::{FamForceLaw, ForceLaw, QuasiStaticActuator};
use serde::Serialize;

use crate::api::{self, Source};
use crate::error::CliError;
use crate::output::{self, Column, Outputs};
use crate::plot;

/// The report file of a `famsim muscle` output directory.
pub(crate) const MARKER: &str = "muscle.json";
/// Pressures used when none are given \[kPa\].
pub(crate) const DEFAULT_PRESSURES_KPA: [f64; 3] = [200.0, 400.0, 600.0];
/// Highest pressure accepted \[kPa\] (10 MPa, far above any braided muscle's rating).
const MAX_PRESSURE_KPA: f64 = 10_000.0;
/// Points of each force–strain curve.
const N_STRAINS: usize = 51;

#[derive(Debug, Serialize)]
struct AtPressure {
    gauge_pressure_pa: f64,
    blocked_force_n: f64,
    free_strain: f64,
}

#[derive(Debug, Serialize)]
struct Report {
    file: String,
    /// `None` when the force law has no threshold.
    threshold_pressure_pa: Option<f64>,
    pressures: Vec<AtPressure>,
}

/// Evaluates the muscle of `params_file` at `pressures_kpa` and writes the outputs.
///
/// # Errors
/// [`CliError::Input`] for a bad file, field, parameter or pressure; [`CliError::Run`] if an
/// evaluation fails; [`CliError::Io`] when writing.
pub(crate) fn main(
    params_file: &Path,
    pressures_kpa: &[f64],
    out: Option<&Path>,
) -> Result<(), CliError> {
    let fam = api::muscle(&Source::File(params_file))?;
    let pressures_kpa = if pressures_kpa.is_empty() {
        &DEFAULT_PRESSURES_KPA[..]
    } else {
        pressures_kpa
    };
    for &p in pressures_kpa {
        if !(p.is_finite() && p > 0.0 && p <= MAX_PRESSURE_KPA) {
            return Err(CliError::input(
                params_file,
                format!(
                    "argument `--pressure-kpa` = {p} is outside the allowed range (0, \
                     {MAX_PRESSURE_KPA}] kPa"
                ),
            ));
        }
    }
    let law = fam.force_law();
    let actuator = QuasiStaticActuator::new(law, None);
    let run_err = |e: sim_core::EvalError| CliError::run(params_file, e);
    let mut at = Vec::with_capacity(pressures_kpa.len());
    for &p_kpa in pressures_kpa {
        let p = p_kpa * 1e3;
        let blocked_force_n = actuator.blocked_force_n(p).map_err(run_err)?;
        // At or below the threshold the muscle does not pull: it stays at rest.
        let free_strain = if blocked_force_n > 0.0 {
            actuator.free_strain(p).map_err(run_err)?
        } else {
            0.0
        };
        at.push(AtPressure {
            gauge_pressure_pa: p,
            blocked_force_n,
            free_strain,
        });
    }
    let threshold_pressure_pa = match law {
        FamForceLaw::ElasticBladder(l) => Some(l.threshold_pressure_pa()),
        FamForceLaw::Ideal(_) | FamForceLaw::Corrected(_) => None,
    };
    // Strains from 0 to the largest free strain, inside the geometry's domain.
    let (_, max_domain) = law.geometry().strain_domain();
    let max_strain = at
        .iter()
        .map(|a| a.free_strain)
        .fold(0.0, f64::max)
        .min(max_domain);
    let mut columns = vec![Column::new("strain", "-")];
    columns.extend(
        pressures_kpa
            .iter()
            .map(|p| Column::new(format!("force_{}kpa", format_kpa(*p)), "N")),
    );
    let mut rows = Vec::with_capacity(N_STRAINS);
    for i in 0..N_STRAINS {
        let strain = max_strain * i as f64 / (N_STRAINS - 1) as f64;
        let mut row = vec![strain];
        for a in &at {
            row.push(law.force_n(strain, a.gauge_pressure_pa).map_err(run_err)?);
        }
        rows.push(row);
    }
    let name = params_file
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let values = at
        .iter()
        .flat_map(|a| [a.blocked_force_n, a.free_strain])
        .chain(threshold_pressure_pa);
    if let Some(why) = output::non_finite(&columns, &rows).or_else(|| {
        values
            .filter(|x| !x.is_finite())
            .map(|x| format!("the report would hold {x}"))
            .next()
    }) {
        return Err(CliError::run(params_file, why));
    }
    let report = Report {
        file: name.clone(),
        threshold_pressure_pa,
        pressures: at,
    };
    let text = text_report(&report);
    let ys: Vec<usize> = (1..columns.len()).collect();
    let svg = plot::traces(&format!("{name}: force vs strain"), &columns, 0, &ys, &rows)
        .map_err(|e| CliError::run(params_file, format!("plot: {e}")))?;
    let mut outputs = Outputs::default();
    outputs.add(MARKER, output::json(&report));
    outputs.add("force_strain.csv", output::csv(&columns, &rows));
    outputs.add("force_strain.svg", svg);
    let out = out.map_or_else(|| output::default_out(params_file), Path::to_path_buf);
    outputs.commit(&out)?;
    say!("{text}");
    sayln!("written to {}", out.display());
    Ok(())
}

/// `250` or `250p5`: a pressure in kPa as part of a column name.
fn format_kpa(p_kpa: f64) -> String {
    format!("{p_kpa}").replace('.', "p")
}

fn text_report(report: &Report) -> String {
    let mut s = format!("{}:\n", report.file);
    match report.threshold_pressure_pa {
        Some(p) => s.push_str(&format!("  threshold pressure = {:.1} kPa\n", p / 1e3)),
        None => s.push_str("  threshold pressure: none (the force law has no threshold)\n"),
    }
    for a in &report.pressures {
        s.push_str(&format!(
            "  at {:.1} kPa: blocked force = {:.3} N, free strain = {:.4}\n",
            a.gauge_pressure_pa / 1e3,
            a.blocked_force_n,
            a.free_strain
        ));
    }
    s
}
