//! Pressure switch of intermittent pumping (dissertation Ch. IV): motor on below a low pressure,
//! off above a high one.

use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{ParamError, validate};

/// Parameters of the pressure switch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PressureSwitchParams {
    /// Switch-on gauge pressure $P_{low}$ \[Pa\] (assumed: 0.9 $P_{source}$).
    pub low_gauge_pressure_pa: f64,
    /// Switch-off gauge pressure $P_{high}$ \[Pa\] (assumed: $P_{source}$).
    pub high_gauge_pressure_pa: f64,
}

/// Motor state commanded by the switch (the discrete mode the event layer carries).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum MotorSwitch {
    /// Motor powered: the accumulator is charging towards $P_{high}$.
    On,
    /// Motor unpowered: the accumulator is discharging towards $P_{low}$.
    Off,
}

impl MotorSwitch {
    /// Integer code of the mode for an event layer that carries modes as `i32` (`hybrid-ode`):
    /// Off = 0, On = 1.
    pub const fn code(self) -> i32 {
        match self {
            MotorSwitch::Off => 0,
            MotorSwitch::On => 1,
        }
    }

    /// The mode with integer code `code` (see [`MotorSwitch::code`]), `None` for an unknown code.
    pub const fn from_code(code: i32) -> Option<MotorSwitch> {
        match code {
            0 => Some(MotorSwitch::Off),
            1 => Some(MotorSwitch::On),
            _ => None,
        }
    }
}

/// A validated hysteresis switch. Build it with [`PressureSwitch::new`].
///
/// Event-layer use: carry a [`MotorSwitch`] mode; monitor [`PressureSwitch::guard_pa`] (positive
/// while the mode is valid, crossing zero downwards at the switching pressure); at the root apply
/// [`PressureSwitch::next_state`]. The motor voltage is [`PressureSwitch::motor_voltage_v`].
#[derive(Debug, Clone, PartialEq)]
pub struct PressureSwitch {
    params: PressureSwitchParams,
}

impl PressureSwitch {
    /// Validates the switch.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] for a non-finite pressure; [`ParamError::Inconsistent`] naming
    /// `high_gauge_pressure_pa` unless it exceeds the low pressure.
    pub fn new(params: PressureSwitchParams) -> Result<PressureSwitch, ParamError> {
        let lo = validate::within(
            "low_gauge_pressure_pa",
            params.low_gauge_pressure_pa,
            limits::GAUGE_PRESSURE_PA,
        )?;
        let hi = validate::within(
            "high_gauge_pressure_pa",
            params.high_gauge_pressure_pa,
            limits::GAUGE_PRESSURE_PA,
        )?;
        if hi <= lo {
            return Err(ParamError::Inconsistent {
                name: "high_gauge_pressure_pa",
                value: hi,
                reason: format!("must exceed low_gauge_pressure_pa = {lo} (hysteresis band)"),
            });
        }
        Ok(PressureSwitch { params })
    }

    /// The validated parameters.
    pub fn params(&self) -> &PressureSwitchParams {
        &self.params
    }

    /// Mode at the start of a run: [`MotorSwitch::On`] if $p \le P_{low}$, else
    /// [`MotorSwitch::Off`] (a charged accumulator waits until it has discharged to $P_{low}$).
    pub fn initial_state(&self, gauge_pressure_pa: f64) -> MotorSwitch {
        if gauge_pressure_pa <= self.params.low_gauge_pressure_pa {
            MotorSwitch::On
        } else {
            MotorSwitch::Off
        }
    }

    /// Guard \[Pa\]: $P_{high} - p$ while on, $p - P_{low}$ while off; the mode changes where it
    /// reaches zero from above.
    pub fn guard_pa(&self, state: MotorSwitch, gauge_pressure_pa: f64) -> f64 {
        match state {
            MotorSwitch::On => self.params.high_gauge_pressure_pa - gauge_pressure_pa,
            MotorSwitch::Off => gauge_pressure_pa - self.params.low_gauge_pressure_pa,
        }
    }

    /// Hysteresis update: on → off at $p \ge P_{high}$, off → on at $p \le P_{low}$, otherwise
    /// unchanged.
    pub fn next_state(&self, state: MotorSwitch, gauge_pressure_pa: f64) -> MotorSwitch {
        match state {
            MotorSwitch::On if gauge_pressure_pa >= self.params.high_gauge_pressure_pa => {
                MotorSwitch::Off
            }
            MotorSwitch::Off if gauge_pressure_pa <= self.params.low_gauge_pressure_pa => {
                MotorSwitch::On
            }
            s => s,
        }
    }

    /// Voltage applied to the motor: `supply_voltage_v` when on, 0 when off \[V\].
    pub fn motor_voltage_v(&self, state: MotorSwitch, supply_voltage_v: f64) -> f64 {
        match state {
            MotorSwitch::On => supply_voltage_v,
            MotorSwitch::Off => 0.0,
        }
    }
}
