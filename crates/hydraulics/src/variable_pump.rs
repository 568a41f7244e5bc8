//! Variable-displacement pump and its pressure compensator (Kim & Bryant, ASME J. Dyn. Sys.
//! Meas. Control 146(3) 031005: a continuously running motor whose pump displacement is
//! commanded to match the demand).
//!
//! - [`VariablePump`]: the [`Pump`] of eq. 22 with its displacement scaled by a commanded
//!   fraction $\varphi \in [0, 1]$: $Q = \varphi\,Q_p(\omega, \Delta p)$,
//!   $\tau = \varphi\,\tau_p(\omega, \Delta p)$, losses $\varphi$ times the pump's.
//! - [`PressureCompensator`]: the classic displacement command of a pressure-compensated pump,
//!   $\varphi = \mathrm{clamp}\big((p_{zero} - p)/(p_{zero} - p_{full}),\ \varphi_{min},\ 1\big)$:
//!   full displacement at or below $p_{full}$, the minimum at or above $p_{zero}$, linear in
//!   between, so at a steady demand the delivery equals the draw with no bypass. The paper's
//!   controller is not given in its abstract; this is the standard hydraulic one (an
//!   assumption, `data/params/ch4_supply_variable.json`).
//!
//! | block (`name`) | kind | index | name | unit |
//! |---|---|---|---|---|
//! | [`VariablePump`] (`variable_pump`) | input | 0 | `shaft_speed` | rad/s |
//! | | input | 1 | `pressure_rise` | Pa |
//! | | input | 2 | `displacement_fraction` | - |
//! | | output | 0 | `flow` | m^3/s |
//! | | output | 1 | `shaft_torque` | N*m |
//! | [`PressureCompensator`] (`pressure_compensator`) | input | 0 | `gauge_pressure` | Pa |
//! | | output | 0 | `displacement_fraction` | - |

use crate::check::finite;
use crate::pump::{PUMP_LOSS_CHANNELS, Pump, PumpParams};
use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{
    Bound, EnergyAccounting, EvalError, JacobianSink, ParamError, PowerChannel, PowerFlows, Range,
    Signal, Subsystem, validate,
};

const PUMP: &str = "variable_pump";
const COMPENSATOR: &str = "pressure_compensator";

/// Inputs of [`VariablePump`].
pub const VARIABLE_PUMP_INPUTS: &[Signal] = &[
    Signal::new("shaft_speed", "rad/s"),
    Signal::new("pressure_rise", "Pa"),
    Signal::new("displacement_fraction", "-"),
];
/// Outputs of [`VariablePump`] (the same as the fixed pump's).
pub const VARIABLE_PUMP_OUTPUTS: &[Signal] = crate::pump::PUMP_OUTPUTS;
/// Inputs of [`PressureCompensator`].
pub const COMPENSATOR_INPUTS: &[Signal] = &[Signal::new("gauge_pressure", "Pa")];
/// Outputs of [`PressureCompensator`].
pub const COMPENSATOR_OUTPUTS: &[Signal] = &[Signal::new("displacement_fraction", "-")];

/// A pump whose displacement is `displacement_fraction` times the full displacement of its
/// [`PumpParams`]; `φ` outside `[0, 1]` is an evaluation error.
#[derive(Debug, Clone, PartialEq)]
pub struct VariablePump {
    pump: Pump,
}

impl VariablePump {
    /// Validates the full-displacement pump.
    ///
    /// # Errors
    /// As [`Pump::new`].
    pub fn new(params: PumpParams) -> Result<VariablePump, ParamError> {
        Ok(VariablePump {
            pump: Pump::new(params)?,
        })
    }

    /// The pump at full displacement.
    pub fn full(&self) -> &Pump {
        &self.pump
    }

    fn fraction(u: f64) -> Result<f64, EvalError> {
        validate::domain(PUMP, "displacement_fraction", u, 0.0, 1.0)
    }
}

impl Subsystem for VariablePump {
    fn name(&self) -> &'static str {
        PUMP
    }
    fn states(&self) -> &'static [Signal] {
        &[]
    }
    fn inputs(&self) -> &'static [Signal] {
        VARIABLE_PUMP_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        VARIABLE_PUMP_OUTPUTS
    }
    fn initial_state(&self, _x0: &mut [f64]) {}
    fn eval_outputs(&self, _: f64, _: &[f64], u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        let phi = Self::fraction(u[2])?;
        let pt = self.pump.evaluate(u[0], u[1])?;
        y[0] = phi * pt.flow_m3_per_s;
        y[1] = phi * pt.torque_n_m;
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _: f64,
        _: &[f64],
        u: &[f64],
        _: &mut [f64],
    ) -> Result<(), EvalError> {
        Self::fraction(u[2])?;
        self.pump.evaluate(u[0], u[1]).map(|_| ())
    }
    fn jacobian(
        &self,
        _: f64,
        _: &[f64],
        u: &[f64],
        jac: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        let phi = Self::fraction(u[2])?;
        let pt = self.pump.evaluate(u[0], u[1])?;
        jac.dg_du(0, 0, phi * pt.dflow_dspeed);
        jac.dg_du(0, 1, phi * pt.dflow_dpressure);
        jac.dg_du(0, 2, pt.flow_m3_per_s);
        jac.dg_du(1, 0, phi * pt.dtorque_dspeed);
        jac.dg_du(1, 1, phi * pt.dtorque_dpressure);
        jac.dg_du(1, 2, pt.torque_n_m);
        Ok(())
    }
}

impl EnergyAccounting for VariablePump {
    /// The pump stores nothing.
    fn stored_energy_j(&self, _x: &[f64]) -> f64 {
        0.0
    }
    /// The fixed pump's channels ([`PUMP_LOSS_CHANNELS`]).
    fn power_channels(&self) -> &'static [PowerChannel] {
        PUMP_LOSS_CHANNELS
    }
    /// Input: shaft power; output: hydraulic power; dissipated: `φ` times the pump's losses
    /// (each channel scaled by `φ`).
    fn power_flows(
        &self,
        _: f64,
        _: &[f64],
        u: &[f64],
        channels: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        let phi = Self::fraction(u[2])?;
        let pt = self.pump.evaluate(u[0], u[1])?;
        let losses = self.pump.losses(u[0], u[1])?;
        channels.copy_from_slice(&[phi * losses.volumetric_w, phi * losses.mechanical_w]);
        Ok(PowerFlows {
            input_w: phi * pt.torque_n_m * u[0],
            output_w: phi * u[1] * pt.flow_m3_per_s,
            dissipated_w: phi * losses.total_w(),
        })
    }
}

/// Parameters of a [`PressureCompensator`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PressureCompensatorParams {
    /// Gauge pressure at and below which the displacement is full \[Pa\].
    pub full_displacement_gauge_pressure_pa: f64,
    /// Gauge pressure at and above which the displacement is the minimum \[Pa\], `>` the full one.
    pub zero_displacement_gauge_pressure_pa: f64,
    /// Minimum displacement fraction $\varphi_{min}$ [-] in `[0, 1)`.
    pub min_fraction: f64,
}

/// The displacement command of a pressure-compensated pump (module docs). A signal block: it
/// stores and converts no energy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PressureCompensator {
    params: PressureCompensatorParams,
}

impl PressureCompensator {
    /// Validates the compensator.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] naming the field: non-finite pressures, a zero-displacement
    /// pressure not above the full-displacement one, a minimum fraction outside `[0, 1)`.
    pub fn new(params: PressureCompensatorParams) -> Result<PressureCompensator, ParamError> {
        let full = validate::within(
            "full_displacement_gauge_pressure_pa",
            params.full_displacement_gauge_pressure_pa,
            limits::GAUGE_PRESSURE_PA,
        )?;
        validate::within(
            "zero_displacement_gauge_pressure_pa",
            params.zero_displacement_gauge_pressure_pa,
            limits::GAUGE_PRESSURE_PA,
        )?;
        if params.zero_displacement_gauge_pressure_pa <= full {
            return Err(ParamError::OutOfRange {
                name: "zero_displacement_gauge_pressure_pa",
                value: params.zero_displacement_gauge_pressure_pa,
                range: Range {
                    min: Bound::Exclusive(full),
                    max: Bound::Unbounded,
                },
            });
        }
        validate::in_closed("min_fraction", params.min_fraction, 0.0, 1.0 - f64::EPSILON)?;
        Ok(PressureCompensator { params })
    }

    /// The parameters.
    pub fn params(&self) -> &PressureCompensatorParams {
        &self.params
    }

    /// `(φ, ∂φ/∂p)` at gauge pressure `gauge_pressure_pa`.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a non-finite pressure.
    pub fn fraction(&self, gauge_pressure_pa: f64) -> Result<(f64, f64), EvalError> {
        let p = finite(COMPENSATOR, "gauge_pressure_pa", gauge_pressure_pa)?;
        let c = &self.params;
        let span = c.zero_displacement_gauge_pressure_pa - c.full_displacement_gauge_pressure_pa;
        let raw = (c.zero_displacement_gauge_pressure_pa - p) / span;
        Ok(if raw >= 1.0 {
            (1.0, 0.0)
        } else if raw <= c.min_fraction {
            (c.min_fraction, 0.0)
        } else {
            (raw, -1.0 / span)
        })
    }
}

impl Subsystem for PressureCompensator {
    fn name(&self) -> &'static str {
        COMPENSATOR
    }
    fn states(&self) -> &'static [Signal] {
        &[]
    }
    fn inputs(&self) -> &'static [Signal] {
        COMPENSATOR_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        COMPENSATOR_OUTPUTS
    }
    fn initial_state(&self, _x0: &mut [f64]) {}
    fn eval_outputs(&self, _: f64, _: &[f64], u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        y[0] = self.fraction(u[0])?.0;
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _: f64,
        _: &[f64],
        u: &[f64],
        _: &mut [f64],
    ) -> Result<(), EvalError> {
        self.fraction(u[0]).map(|_| ())
    }
    fn jacobian(
        &self,
        _: f64,
        _: &[f64],
        u: &[f64],
        jac: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        jac.dg_du(0, 0, self.fraction(u[0])?.1);
        Ok(())
    }
}

impl EnergyAccounting for PressureCompensator {
    /// A signal block stores nothing.
    fn stored_energy_j(&self, _x: &[f64]) -> f64 {
        0.0
    }
    /// No power flows through a signal.
    fn power_flows(
        &self,
        _: f64,
        _: &[f64],
        u: &[f64],
        _channels: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        self.fraction(u[0])?;
        Ok(PowerFlows::default())
    }
}
