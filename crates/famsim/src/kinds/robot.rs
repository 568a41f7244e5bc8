//! Kind `climbing_robot`: the Chapter II climbing robot ([`coupled_sim::robot::RobotModel`]),
//! run until its gait stops (all steps done, cannot lift, accumulator limit, or the gait's
//! `setup.gait.max_duration_s`), with the parameters of [`coupled_sim::robot::RobotParams`]
//! (`fam`, `leg`, `motor`, `supply`, `setup`) at the top level of the scenario file.

use std::path::Path;

use coupled_sim::robot::{RobotModel, RobotParams};
use serde_json::Value;

use super::{columns, ledger_terms, sample_rows, snake_case};
use crate::error::CliError;
use crate::input;
use crate::scenario::{RunOutput, RunSettings, model_error};

/// Parses, builds and runs a climbing-robot scenario.
///
/// # Errors
/// [`CliError::Input`] for a bad field, a `run.t_end_s` (the gait decides when to stop) or an
/// invalid parameter; [`CliError::Run`] if the integrator fails.
pub(crate) fn run(
    params: &Value,
    settings: &RunSettings,
    file: &Path,
) -> Result<RunOutput, CliError> {
    let params: RobotParams = input::parse(params.clone(), file, "")?;
    if settings.t_end_s.is_some() {
        return Err(CliError::input(
            file,
            "field `run.t_end_s` is not used by climbing_robot: the run ends with the gait; \
             bound it with `setup.gait.max_duration_s`",
        ));
    }
    let model = RobotModel::new(&params).map_err(|e| model_error(file, e))?;
    let times = settings.sample_times(params.setup.gait.max_duration_s, file)?;
    let config = model.default_config(settings.rtol);
    let run = model
        .run(&times, &config)
        .map_err(|e| model_error(file, e))?;
    let (theta, velocity, _) = model.climber_indices();
    let (current, speed, gas) = model.supply_indices();
    let n = model.assembly().n_states();
    let rows = sample_rows(&run.trajectory.samples, file, |s| {
        let height = model.climber().body_height_m(&s.x[theta..n])?;
        Ok(vec![
            s.t_s,
            height,
            s.x[velocity],
            s.x[theta],
            s.x[current],
            s.x[speed],
            s.x[gas],
        ])
    })?;
    let ledger = &run.ledger;
    let ledger_terms = ledger_terms(ledger.supply.electrical_input_j, &ledger.terms());
    Ok(RunOutput {
        columns: columns(&[
            ("time", "s"),
            ("body_height", "m"),
            ("body_velocity", "m/s"),
            ("crank_angle", "rad"),
            ("armature_current", "A"),
            ("shaft_speed", "rad/s"),
            ("gas_volume", "m^3"),
        ]),
        rows,
        main_traces: vec![1, 3, 4, 6],
        metrics: vec![
            ("efficiency".to_owned(), "-".to_owned(), run.efficiency),
            (
                "average_velocity".to_owned(),
                "m/s".to_owned(),
                run.average_velocity_m_per_s,
            ),
            ("total_rise".to_owned(), "m".to_owned(), run.total_rise_m),
            ("steps".to_owned(), "-".to_owned(), run.steps.len() as f64),
            (
                "electrical_input".to_owned(),
                "J".to_owned(),
                ledger.supply.electrical_input_j,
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
        outcome: snake_case(&format!("{:?}", run.outcome)),
    })
}
