//! The climb meter: holds the losses that the gait's resets book (vent and impact) and runs the
//! gait's quiet clock.
//!
//! The climber's continuous losses (braid friction, leg damping, conversion) are its power
//! channels, integrated by [`crate::Coupled`] as quadratures; only what a reset writes or the
//! gait reads back stays a state here. A measurement: it stores and converts no energy, so its
//! own ledger entry is zero and the climber's event losses equal `vent_loss + impact_loss`
//! (tested).

use sim_core::{EnergyAccounting, EvalError, JacobianSink, PowerFlows, Signal, Subsystem};

/// State index: spring energy vented at step changes (changed by resets only).
pub const VENT_LOSS: usize = 0;
/// State index: kinetic energy removed at stops and claw changes (changed by resets only).
pub const IMPACT_LOSS: usize = 1;
/// State index: the gait's quiet clock, `dτ/dt = 1`, reset by the gait.
pub const CLOCK: usize = 2;

const STATES: &[Signal] = &[
    Signal::new("vent_loss", "J"),
    Signal::new("impact_loss", "J"),
    Signal::new("quiet_clock", "s"),
];

/// The climb meter: holds the vent and impact losses that the gait's resets book and runs the
/// gait's quiet clock (`dτ/dt = 1`). A measurement: it stores and converts no energy, so its
/// own ledger entry is zero and the climber's event losses equal vent plus impact losses.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ClimbMeter;

impl Subsystem for ClimbMeter {
    fn name(&self) -> &'static str {
        "climb_meter"
    }
    fn states(&self) -> &'static [Signal] {
        STATES
    }
    fn inputs(&self) -> &'static [Signal] {
        &[]
    }
    fn outputs(&self) -> &'static [Signal] {
        &[]
    }
    fn initial_state(&self, x0: &mut [f64]) {
        x0.fill(0.0);
    }
    fn eval_outputs(&self, _: f64, _: &[f64], _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t_s: f64,
        _x: &[f64],
        _u: &[f64],
        dxdt: &mut [f64],
    ) -> Result<(), EvalError> {
        dxdt[VENT_LOSS] = 0.0;
        dxdt[IMPACT_LOSS] = 0.0;
        dxdt[CLOCK] = 1.0;
        Ok(())
    }
    /// All partials are zero (the rates are constants).
    fn jacobian(
        &self,
        _t_s: f64,
        _x: &[f64],
        _u: &[f64],
        _jac: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        Ok(())
    }
}

impl EnergyAccounting for ClimbMeter {
    fn stored_energy_j(&self, _x: &[f64]) -> f64 {
        0.0
    }
    fn power_flows(
        &self,
        _: f64,
        _: &[f64],
        _: &[f64],
        _: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        Ok(PowerFlows::default())
    }
}
