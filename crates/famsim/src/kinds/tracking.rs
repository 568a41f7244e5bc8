//! Kind `tracking`: the Chapter IV actuator ([`coupled_sim::tracking::TrackingModel`]), a
//! hanging mass on a SEMU or an AVR bundle tracking its path for a fixed time `run.t_end_s`,
//! with the parameters of [`coupled_sim::tracking::TrackingParams`] (`motor`, `supply`,
//! `actuator`, `load`, `voltage_v`, `operation`) at the top level of the scenario file.

use std::path::Path;

use coupled_sim::tracking::TrackingModel;
use serde_json::Value;

use super::{columns, ledger_terms, ratio, run_for_fixed_time, sample_rows, supply_outcome};
use crate::error::CliError;
use crate::scenario::{RunOutput, RunSettings};

/// Parses, builds and runs a tracking scenario.
///
/// # Errors
/// [`CliError::Input`] for a bad field, a missing `run.t_end_s` or an invalid parameter;
/// [`CliError::Run`] if the integrator fails.
pub(crate) fn run(
    params: &Value,
    settings: &RunSettings,
    file: &Path,
) -> Result<RunOutput, CliError> {
    let (model, run) = run_for_fixed_time(
        params,
        settings,
        file,
        "a tracking run lasts a fixed time",
        TrackingModel::new,
        |m: &TrackingModel, t_end_s, times, rtol| m.run(t_end_s, times, &m.default_config(rtol)),
    )?;
    let rows = sample_rows(&run.trajectory.samples, file, |s| {
        let p = model.point(s.t_s, &s.x, &s.mode)?;
        Ok(vec![
            p.t_s,
            p.reference_m,
            p.position_m,
            p.accumulator_gauge_pressure_pa,
            p.muscle_gauge_pressure_pa,
            p.recruited_muscles,
            p.voltage_v,
            p.armature_current_a,
            p.shaft_speed_rad_per_s,
            p.pump_flow_m3_per_s,
            p.relief_flow_m3_per_s,
            p.draw_m3_per_s,
        ])
    })?;
    // Root-mean-square and largest tracking error over the samples.
    let errors: Vec<f64> = rows.iter().map(|r| r[2] - r[1]).collect();
    let rms_error_m = if errors.is_empty() {
        0.0
    } else {
        (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt()
    };
    let max_error_m = errors.iter().fold(0.0, |m: f64, e| m.max(e.abs()));
    let ledger = &run.ledger;
    let ledger_terms = ledger_terms(ledger.electrical_input_j, &ledger.terms());
    let metric = |name: &str, unit: &str, value: f64| (name.to_owned(), unit.to_owned(), value);
    Ok(RunOutput {
        columns: columns(&[
            ("time", "s"),
            ("reference_position", "m"),
            ("position", "m"),
            ("accumulator_gauge_pressure", "Pa"),
            ("muscle_gauge_pressure", "Pa"),
            ("recruited_muscles", "-"),
            ("voltage", "V"),
            ("armature_current", "A"),
            ("shaft_speed", "rad/s"),
            ("pump_flow", "m^3/s"),
            ("relief_flow", "m^3/s"),
            ("valve_draw", "m^3/s"),
        ]),
        rows,
        main_traces: vec![2, 4, 5, 7],
        metrics: vec![
            metric(
                "efficiency",
                "-",
                ratio(ledger.lift_work_j, ledger.electrical_input_j),
            ),
            metric("rms_tracking_error", "m", rms_error_m),
            metric("max_tracking_error", "m", max_error_m),
            metric("lift_work", "J", ledger.lift_work_j),
            metric("electrical_input", "J", ledger.electrical_input_j),
            metric("end_time", "s", run.trajectory.final_t_s),
            metric("ledger_relative_residual", "-", ledger.relative_residual()),
        ],
        ledger: ledger_terms,
        outcome: supply_outcome(run.outcome),
    })
}
