//! Kind `supply`: the electrohydraulic supply alone ([`coupled_sim::supply::SupplyModel`]),
//! for a fixed time `run.t_end_s`, with the parameters of
//! [`coupled_sim::supply::SupplyScenarioParams`] at the top level of the scenario file.

use std::path::Path;

use coupled_sim::supply::SupplyModel;
use serde_json::Value;

use super::{columns, ledger_terms, ratio, run_for_fixed_time, sample_rows, supply_outcome};
use crate::error::CliError;
use crate::scenario::{RunOutput, RunSettings};

/// Parses, builds and runs a supply scenario.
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
        "the supply runs for a fixed time",
        SupplyModel::new,
        |m: &SupplyModel, t_end_s, times, rtol| m.run(t_end_s, times, &m.default_config(rtol)),
    )?;
    let rows = sample_rows(&run.trajectory.samples, file, |s| {
        let p = model.point(s.t_s, &s.x, &s.mode)?;
        Ok(vec![
            p.t_s,
            p.voltage_v,
            p.armature_current_a,
            p.shaft_speed_rad_per_s,
            p.accumulator_gauge_pressure_pa,
            p.gas_volume_m3,
            p.pump_flow_m3_per_s,
            p.relief_flow_m3_per_s,
            p.demand_flow_m3_per_s,
            p.inlet_gauge_pressure_pa,
        ])
    })?;
    let ledger = &run.ledger;
    let final_pressure = rows.last().map_or(0.0, |r| r[4]);
    let ledger_terms = ledger_terms(ledger.electrical_input_j, &ledger.terms());
    Ok(RunOutput {
        columns: columns(&[
            ("time", "s"),
            ("voltage", "V"),
            ("armature_current", "A"),
            ("shaft_speed", "rad/s"),
            ("accumulator_gauge_pressure", "Pa"),
            ("gas_volume", "m^3"),
            ("pump_flow", "m^3/s"),
            ("relief_flow", "m^3/s"),
            ("demand_flow", "m^3/s"),
            ("inlet_gauge_pressure", "Pa"),
        ]),
        rows,
        main_traces: vec![2, 3, 4, 8],
        metrics: vec![
            (
                "efficiency".to_owned(),
                "-".to_owned(),
                ratio(ledger.hydraulic_work_delivered_j, ledger.electrical_input_j),
            ),
            (
                "electrical_input".to_owned(),
                "J".to_owned(),
                ledger.electrical_input_j,
            ),
            (
                "hydraulic_work_delivered".to_owned(),
                "J".to_owned(),
                ledger.hydraulic_work_delivered_j,
            ),
            (
                "relief_loss".to_owned(),
                "J".to_owned(),
                ledger.relief_loss_j,
            ),
            (
                "final_accumulator_gauge_pressure".to_owned(),
                "Pa".to_owned(),
                final_pressure,
            ),
            (
                "end_time".to_owned(),
                "s".to_owned(),
                run.trajectory.final_t_s,
            ),
            (
                "ledger_relative_residual".to_owned(),
                "-".to_owned(),
                ledger.relative_residual(),
            ),
        ],
        ledger: ledger_terms,
        outcome: supply_outcome(run.outcome),
    })
}
