//! The whole supply's parameter set (one parameter file) and the validated components built
//! from it.

use crate::accumulator::{Accumulator, AccumulatorParams};
use crate::fluid::{Fluid, FluidParams};
use crate::line::{SupplyLine, SupplyLineParams};
use crate::pump::{Pump, PumpParams};
use crate::relief::{ReliefValve, ReliefValveParams};
use crate::switch::{PressureSwitch, PressureSwitchParams};
use serde::{Deserialize, Serialize};
use sim_core::{ParamError, ParamFile};

/// Parameters of an electrohydraulic supply (minus the motor, which is the `dc-motor` crate's):
/// the `params` object of `data/params/table3_supply.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupplyParams {
    /// Working fluid.
    pub fluid: FluidParams,
    /// Fixed-displacement pump.
    pub pump: PumpParams,
    /// Gas-charged accumulator.
    pub accumulator: AccumulatorParams,
    /// Relief / bypass valve.
    pub relief: ReliefValveParams,
    /// Line from the accumulator to the muscle inlet.
    pub line: SupplyLineParams,
    /// Pressure switch for intermittent pumping.
    pub pressure_switch: PressureSwitchParams,
}

impl SupplyParams {
    /// Parses the `params` of a parameter file (`{"source": …, "params": {…}}`, the workspace
    /// layout [`ParamFile`]); the source note is discarded.
    ///
    /// # Errors
    /// [`ParamError::Parse`] on malformed JSON, a missing field or an unknown field at any level
    /// (serde's message names it).
    pub fn from_json(json: &str) -> Result<SupplyParams, ParamError> {
        ParamFile::<SupplyParams>::from_json(json).map(|f| f.params)
    }
}

/// The validated components of a supply.
#[derive(Debug, Clone, PartialEq)]
pub struct Supply {
    fluid: Fluid,
    pump: Pump,
    accumulator: Accumulator,
    relief: ReliefValve,
    line: SupplyLine,
    pressure_switch: PressureSwitch,
}

impl Supply {
    /// Validates every component.
    ///
    /// # Errors
    /// The first component's [`ParamError`], naming the field as it is spelt inside its
    /// component object.
    pub fn new(params: SupplyParams) -> Result<Supply, ParamError> {
        let fluid = Fluid::new(params.fluid)?;
        Ok(Supply {
            pump: Pump::new(params.pump)?,
            accumulator: Accumulator::new(params.accumulator)?,
            relief: ReliefValve::new(params.relief, &fluid)?,
            line: SupplyLine::new(params.line, &fluid)?,
            pressure_switch: PressureSwitch::new(params.pressure_switch)?,
            fluid,
        })
    }

    /// Parses a parameter file and validates it.
    ///
    /// # Errors
    /// [`ParamError::Parse`], then as [`Supply::new`].
    pub fn from_json(json: &str) -> Result<Supply, ParamError> {
        Supply::new(SupplyParams::from_json(json)?)
    }

    /// The fluid.
    pub fn fluid(&self) -> &Fluid {
        &self.fluid
    }
    /// The pump.
    pub fn pump(&self) -> &Pump {
        &self.pump
    }
    /// The accumulator.
    pub fn accumulator(&self) -> &Accumulator {
        &self.accumulator
    }
    /// The relief valve.
    pub fn relief(&self) -> &ReliefValve {
        &self.relief
    }
    /// The supply line.
    pub fn line(&self) -> &SupplyLine {
        &self.line
    }
    /// The pressure switch.
    pub fn pressure_switch(&self) -> &PressureSwitch {
        &self.pressure_switch
    }
}
