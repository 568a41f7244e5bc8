//! The robot's derived couplings, resolved in one place ([`RobotParams::resolve`]): the supply
//! values that follow the muscle and the operating pressure, each with an explicit override.
//!
//! | supply field | follows | source |
//! |---|---|---|
//! | `line.inlet_area_m2` | `π r0²` (the muscle's initial section) | Table 3, `A_m,inlet = π r0²` |
//! | `accumulator.precharge_gauge_pressure_pa` | `P_op` | Table 3, `P_acc,i = P_op` |
//! | `relief.set_gauge_pressure_pa` | `P_op` | Ch. II: the bypass keeps `P_acc` from exceeding `P_op` |
//! | `relief.regulation_range_pa` | the supply file's fraction of its set pressure, times the set pressure | assumption (1 %) |
//! | `pressure_switch.high_gauge_pressure_pa` | `P_op` | Ch. IV intermittent band, gap 13 |
//! | `pressure_switch.low_gauge_pressure_pa` | the supply file's fraction of its high pressure, times the high pressure | gap 13 (0.9) |
//!
//! `P_op` is `setup.operating_pressure_pa`, or the supply file's accumulator charge pressure
//! when that is absent. Every field of [`SupplyOverrides`] that is present replaces the derived
//! value; the supply file's own values of these six fields are what the supply alone (Fig. 5)
//! runs, and the robot reads only their two ratios from it. The pressure switch is not used by
//! the robot's continuous pumping; it is kept consistent so that the resolved supply is.

use serde::{Deserialize, Serialize};
use sim_core::limits::{self, Limit};
use sim_core::{ParamError, validate};

use super::RobotParams;

/// Explicit values for the supply fields that otherwise follow the muscle radius and the
/// operating pressure (`setup.overrides` of `data/params/climbing_robot.json`). Absent means
/// derived (see the module docs); present means this value is used as written.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupplyOverrides {
    /// Muscle inlet area \[m²\]; derived: `π r0²`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inlet_area_m2: Option<f64>,
    /// Accumulator charge pressure, gauge \[Pa\]; derived: `P_op`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub precharge_gauge_pressure_pa: Option<f64>,
    /// Relief set pressure, gauge \[Pa\]; derived: `P_op`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relief_set_gauge_pressure_pa: Option<f64>,
    /// Relief regulation range \[Pa\]; derived: the supply file's range/set fraction times the
    /// set pressure.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relief_regulation_range_pa: Option<f64>,
    /// Pressure switch, pump-off pressure, gauge \[Pa\]; derived: `P_op`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub switch_high_gauge_pressure_pa: Option<f64>,
    /// Pressure switch, pump-on pressure, gauge \[Pa\]; derived: the supply file's low/high
    /// fraction times the pump-off pressure.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub switch_low_gauge_pressure_pa: Option<f64>,
}

/// `value` if present and within `limit`, else `derived`.
fn chosen(
    name: &'static str,
    value: Option<f64>,
    derived: f64,
    limit: Limit,
) -> Result<f64, ParamError> {
    match value {
        Some(v) => validate::within(name, v, limit),
        None => Ok(derived),
    }
}

impl RobotParams {
    /// The operating pressure `P_op` \[Pa\], gauge: `setup.operating_pressure_pa`, or the supply
    /// file's accumulator charge pressure when that is absent.
    pub fn operating_pressure_pa(&self) -> f64 {
        self.setup
            .operating_pressure_pa
            .unwrap_or(self.supply.accumulator.precharge_gauge_pressure_pa)
    }

    /// The parameters with every derived coupling resolved, and `setup.operating_pressure_pa`
    /// made explicit. [`super::RobotModel::new`] calls it; nothing else derives these values.
    ///
    /// | supply field | follows (unless [`SupplyOverrides`] names it) | source |
    /// |---|---|---|
    /// | `line.inlet_area_m2` | `π r0²` | Table 3, `A_m,inlet = π r0²` |
    /// | `accumulator.precharge_gauge_pressure_pa` | `P_op` | Table 3, `P_acc,i = P_op` |
    /// | `relief.set_gauge_pressure_pa` | `P_op` | Ch. II: the bypass keeps `P_acc` at most `P_op` |
    /// | `relief.regulation_range_pa` | the supply file's range/set fraction × the set pressure | assumed 1 % |
    /// | `pressure_switch.high_gauge_pressure_pa` | `P_op` | gap 13 |
    /// | `pressure_switch.low_gauge_pressure_pa` | the supply file's low/high fraction × the high pressure | gap 13 (0.9) |
    ///
    /// `P_op` is [`RobotParams::operating_pressure_pa`]. The supply file's own values of these
    /// six fields are what the supply alone runs; the robot reads only the two fractions.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] naming `setup.operating_pressure_pa`, an override, or the
    /// supply or muscle value a ratio is taken from, if it is not a positive finite number.
    pub fn resolve(&self) -> Result<RobotParams, ParamError> {
        let p_op = validate::within(
            "setup.operating_pressure_pa",
            self.operating_pressure_pa(),
            limits::PRESSURE_PA,
        )?;
        let r0 = validate::within(
            "fam.geometry.initial_braid_radius_m",
            self.fam.geometry.initial_braid_radius_m,
            limits::LENGTH_M,
        )?;
        let file = &self.supply;
        let range_fraction = validate::within(
            "supply.relief.regulation_range_pa",
            file.relief.regulation_range_pa,
            limits::PRESSURE_PA,
        )? / validate::within(
            "supply.relief.set_gauge_pressure_pa",
            file.relief.set_gauge_pressure_pa,
            limits::PRESSURE_PA,
        )?;
        let switch_fraction = validate::within(
            "supply.pressure_switch.low_gauge_pressure_pa",
            file.pressure_switch.low_gauge_pressure_pa,
            limits::PRESSURE_PA,
        )? / validate::within(
            "supply.pressure_switch.high_gauge_pressure_pa",
            file.pressure_switch.high_gauge_pressure_pa,
            limits::PRESSURE_PA,
        )?;
        let o = self.setup.overrides;
        let mut out = self.clone();
        out.setup.operating_pressure_pa = Some(p_op);
        let s = &mut out.supply;
        s.line.inlet_area_m2 = chosen(
            "setup.overrides.inlet_area_m2",
            o.inlet_area_m2,
            std::f64::consts::PI * r0 * r0,
            limits::AREA_M2,
        )?;
        s.accumulator.precharge_gauge_pressure_pa = chosen(
            "setup.overrides.precharge_gauge_pressure_pa",
            o.precharge_gauge_pressure_pa,
            p_op,
            limits::PRESSURE_PA,
        )?;
        s.relief.set_gauge_pressure_pa = chosen(
            "setup.overrides.relief_set_gauge_pressure_pa",
            o.relief_set_gauge_pressure_pa,
            p_op,
            limits::PRESSURE_PA,
        )?;
        s.relief.regulation_range_pa = chosen(
            "setup.overrides.relief_regulation_range_pa",
            o.relief_regulation_range_pa,
            range_fraction * s.relief.set_gauge_pressure_pa,
            limits::PRESSURE_PA,
        )?;
        s.pressure_switch.high_gauge_pressure_pa = chosen(
            "setup.overrides.switch_high_gauge_pressure_pa",
            o.switch_high_gauge_pressure_pa,
            p_op,
            limits::PRESSURE_PA,
        )?;
        s.pressure_switch.low_gauge_pressure_pa = chosen(
            "setup.overrides.switch_low_gauge_pressure_pa",
            o.switch_low_gauge_pressure_pa,
            switch_fraction * s.pressure_switch.high_gauge_pressure_pa,
            limits::PRESSURE_PA,
        )?;
        Ok(out)
    }
}
