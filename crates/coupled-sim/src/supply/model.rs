//! The supply as a [`Model`]: its sample columns with units and its metrics.

use sim_core::{EvalError, Signal};

use super::{SupplyModel, SupplyPoint, SupplyScenarioParams};
use crate::SimError;
use crate::model::{
    EndTime, Metric, Model, Run, RunSettings, checked, ledger_rows, net_efficiency,
};

const SUPPLY_COLUMNS: &[Signal] = &[
    Signal::new("time", "s"),
    Signal::new("voltage", "V"),
    Signal::new("armature_current", "A"),
    Signal::new("shaft_speed", "rad/s"),
    Signal::new("accumulator_gauge_pressure", "Pa"),
    Signal::new("gas_volume", "m^3"),
    Signal::new("pump_flow", "m^3/s"),
    Signal::new("relief_flow", "m^3/s"),
    Signal::new("demand_flow", "m^3/s"),
    Signal::new("inlet_gauge_pressure", "Pa"),
];

impl SupplyPoint {
    /// The point as a row of [`Model::columns`].
    fn row(&self) -> Vec<f64> {
        vec![
            self.t_s,
            self.voltage_v,
            self.armature_current_a,
            self.shaft_speed_rad_per_s,
            self.accumulator_gauge_pressure_pa,
            self.gas_volume_m3,
            self.pump_flow_m3_per_s,
            self.relief_flow_m3_per_s,
            self.demand_flow_m3_per_s,
            self.inlet_gauge_pressure_pa,
        ]
    }
}

/// The supply as a [`Model`]: metrics are the supply efficiency net of storage (hydraulic work
/// delivered over the electrical input less the rise of the stored energies,
/// [`SupplyLedger::stored_change_j`](crate::supply::SupplyLedger::stored_change_j); undefined if
/// nothing was drawn), the electrical input, the hydraulic work delivered, the relief loss, the
/// final accumulator pressure, the end time and the ledger's relative residual.
impl Model for SupplyModel {
    type Params = SupplyScenarioParams;

    fn build(params: &SupplyScenarioParams) -> Result<SupplyModel, SimError> {
        SupplyModel::new(params)
    }

    fn columns(&self) -> &'static [Signal] {
        SUPPLY_COLUMNS
    }

    fn main_traces(&self) -> &'static [&'static str] {
        &[
            "armature_current",
            "shaft_speed",
            "accumulator_gauge_pressure",
            "demand_flow",
        ]
    }

    fn end_time(&self) -> EndTime {
        EndTime::Given
    }

    fn simulate(&self, settings: &RunSettings) -> Result<Run, SimError> {
        let config = self.default_config(settings.rtol);
        let run = self.run(settings.t_end_s, &settings.output_times_s, &config)?;
        let tr = &run.trajectory;
        let rows = tr
            .samples
            .iter()
            .map(|s| Ok(self.point(s.t_s, &s.x, &s.mode)?.row()))
            .collect::<Result<Vec<_>, EvalError>>()?;
        let end = self.point(tr.final_t_s, &tr.final_x, &tr.final_mode)?;
        let l = &run.ledger;
        let metrics = vec![
            Metric::with(
                "efficiency",
                "-",
                net_efficiency(
                    l.hydraulic_work_delivered_j,
                    l.electrical_input_j,
                    l.stored_change_j(),
                ),
            ),
            Metric::new("electrical_input", "J", l.electrical_input_j),
            Metric::new(
                "hydraulic_work_delivered",
                "J",
                l.hydraulic_work_delivered_j,
            ),
            Metric::new("relief_loss", "J", l.relief_loss_j),
            Metric::new(
                "final_accumulator_gauge_pressure",
                "Pa",
                end.accumulator_gauge_pressure_pa,
            ),
            Metric::new("end_time", "s", tr.final_t_s),
            Metric::new("ledger_relative_residual", "-", l.relative_residual()),
        ];
        checked(
            Run {
                rows,
                metrics,
                ledger: ledger_rows("electrical_input", l.electrical_input_j, &l.terms()),
                blocks: l.blocks.clone(),
                outcome: run.outcome.name(),
                trajectory: run.trajectory,
            },
            settings.rtol,
        )
    }
}
