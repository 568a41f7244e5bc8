//! The supply's discrete logic as components: the accumulator limits and the motor voltage
//! (constant or through the pressure switch).

use hydraulics::Supply;

use super::PumpOperation;
use crate::ExternalId;
use crate::components::{AccumulatorLimits, PressureSwitchControl, Schedule};
use crate::scenario::{ModeSlot, ScenarioBuilder, ScenarioError};

/// The mode slots of the supply's discrete logic (the accumulator limits and the pressure switch).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SupplySlots {
    /// The [`AccumulatorLimits`] slot: which limit stopped the run, if any.
    pub limit: ModeSlot,
    /// The [`PressureSwitchControl`] slot (intermittent operation only).
    pub motor_switch: Option<ModeSlot>,
}

/// The supply's own discrete logic, shared by the scenarios built on it.
pub(crate) struct SupplyLogic<'s> {
    pub(crate) supply: &'s Supply,
    /// Global index of the accumulator's gas volume.
    pub(crate) gas_index: usize,
    /// The motor's voltage input.
    pub(crate) voltage: ExternalId,
    /// Supply voltage while the motor is on \[V\].
    pub(crate) voltage_v: f64,
    /// Accumulator gauge pressure at the start \[Pa\] (sets the switch's initial state).
    pub(crate) initial_gauge_pressure_pa: f64,
}

impl SupplyLogic<'_> {
    /// Adds the accumulator limits (component `accumulator_limits`) and the motor voltage:
    /// through the pressure switch for intermittent operation (`pressure_switch`), constant
    /// otherwise (`voltage`). The limits' guards come first, then the switch's.
    ///
    /// # Errors
    /// A [`ScenarioError`] from the builder.
    pub(crate) fn add(
        &self,
        sb: &mut ScenarioBuilder,
        operation: PumpOperation,
    ) -> Result<SupplySlots, ScenarioError> {
        let acc = self.supply.accumulator();
        let limit = AccumulatorLimits::add(sb, "accumulator_limits", acc.clone(), self.gas_index)?;
        let motor_switch = match operation {
            PumpOperation::Intermittent => Some(PressureSwitchControl::add(
                sb,
                "pressure_switch",
                self.supply.pressure_switch().clone(),
                acc.clone(),
                self.gas_index,
                self.voltage,
                self.voltage_v,
                self.initial_gauge_pressure_pa,
            )?),
            PumpOperation::Continuous | PumpOperation::VariableDisplacement => {
                Schedule::constant(sb, "voltage", self.voltage, self.voltage_v)?;
                None
            }
        };
        Ok(SupplySlots {
            limit,
            motor_switch,
        })
    }
}
