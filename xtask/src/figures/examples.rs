//! Examples beyond the dissertation: systems composed from famsim's block library
//! (`data/scenarios/systems/`), run exactly as `famsim run` runs them (`famsim::api::run`), so
//! the gallery shows what a user's own file gives.

use famsim::api::{self, Source};
use sim_core::Signal;

use super::FigureCtx;
use crate::XtaskError;

/// The antagonistic joint's system file, relative to `data/scenarios/systems/`.
const JOINT_FILE: &str = "antagonistic_joint.toml";

/// The joint's traces: the figure's column, and the `famsim run` column it reads.
const JOINT_TRACES: [(Signal, &str); 8] = [
    (Signal::new("angle_reference", "rad"), "reference.position"),
    (Signal::new("angle_joint", "rad"), "joint.angle"),
    (
        Signal::new("pressure_flexor", "Pa"),
        "flexor_valve.load_pressure",
    ),
    (
        Signal::new("pressure_extensor", "Pa"),
        "extensor_valve.load_pressure",
    ),
    (
        Signal::new("pressure_accumulator", "Pa"),
        "accumulator.gauge_pressure",
    ),
    (Signal::new("force_flexor", "N"), "flexor.force"),
    (Signal::new("force_extensor", "N"), "extensor.force"),
    (Signal::new("current_motor", "A"), "motor.armature_current"),
];

/// Metrics of the run shown as values, with their units as `famsim run` reports them.
const JOINT_METRICS: [&str; 5] = [
    "cycle_efficiency",
    "cycle_energy_in",
    "cycle_useful_work",
    "energy_in",
    "ledger_relative_residual",
];

/// Ex. 1: an antagonistic pair of Table 3 muscles on a revolute joint, each behind its own
/// proportional pressure-control valve from one Table 3 supply, a joint-angle PD controller
/// around a co-contraction pressure, tracking ±20° at 0.5 Hz (the file documents its
/// assumptions). The joint's response, the muscles' pressures and forces and the motor current
/// over two periods; the tracking error over the second period, the cycle efficiency and the
/// ledger as values.
pub(crate) fn ex01(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let path = crate::workspace_root()
        .join("data/scenarios/systems")
        .join(JOINT_FILE);
    let text = std::fs::read_to_string(&path).map_err(XtaskError::io(&path))?;
    ctx.input(
        "system_file",
        &serde_json::json!({ "file": JOINT_FILE, "text": text }),
    )?;
    let run = api::run(&Source::File(&path)).map_err(XtaskError::model)?;
    ctx.simulations(1);
    let output = &run.output;
    let index = |name: &str| -> Result<usize, XtaskError> {
        output
            .columns
            .iter()
            .position(|c| c.name == name)
            .ok_or_else(|| XtaskError::Invalid(format!("{JOINT_FILE}: no column `{name}`")))
    };
    let picks = JOINT_TRACES
        .iter()
        .map(|(_, name)| index(name))
        .collect::<Result<Vec<_>, _>>()?;
    let rows: Vec<Vec<f64>> = output
        .rows
        .iter()
        .map(|r| {
            std::iter::once(r[0])
                .chain(picks.iter().map(|&j| r[j]))
                .collect()
        })
        .collect();
    let mut columns = vec![Signal::new("time", "s")];
    columns.extend(JOINT_TRACES.iter().map(|(s, _)| *s));
    ctx.table("joint_response", &columns, &rows)?;
    // Tracking error over the second period (the first starts from rest).
    let period_s = 2.0;
    let (peak, sum_sq, n) = rows
        .iter()
        .filter(|r| r[0] >= period_s)
        .map(|r| r[2] - r[1])
        .fold((0.0_f64, 0.0, 0usize), |(p, s, n), e| {
            (p.max(e.abs()), s + e * e, n + 1)
        });
    ctx.value("peak_tracking_error_second_period", "rad", peak)?;
    ctx.value(
        "rms_tracking_error_second_period",
        "rad",
        (sum_sq / n.max(1) as f64).sqrt(),
    )?;
    for name in JOINT_METRICS {
        let (_, unit, value) = output
            .metrics
            .iter()
            .find(|(n, _, _)| n == name)
            .ok_or_else(|| XtaskError::Invalid(format!("{JOINT_FILE}: no metric `{name}`")))?;
        ctx.value(name, unit, *value)?;
    }
    ctx.note(format!(
        "famsim run data/scenarios/systems/{JOINT_FILE} gives the same numbers; the ledger per \
         block and loss channel is in its summary.json (outcome: {})",
        output.outcome
    ));
    Ok(())
}
