//! The climb meter: integrates the climber's named dissipation channels, holds the losses that
//! the gait's resets book (vent and impact), and runs the gait's quiet clock.
//!
//! A measurement: it stores and converts no energy, so its own ledger entry is zero and the
//! climber's event losses equal `vent_loss + impact_loss` (tested).

use sim_core::{EnergyAccounting, EvalError, JacobianSink, PowerFlows, Signal, Subsystem};

/// State index: braid friction loss.
pub(crate) const FRICTION_LOSS: usize = 0;
/// State index: leg damping loss.
pub(crate) const DAMPING_LOSS: usize = 1;
/// State index: net conversion loss.
pub(crate) const CONVERSION_LOSS: usize = 2;
/// State index: spring energy vented at step changes (changed by resets only).
pub(crate) const VENT_LOSS: usize = 3;
/// State index: kinetic energy removed at stops and claw changes (changed by resets only).
pub(crate) const IMPACT_LOSS: usize = 4;
/// State index: the gait's quiet clock, `dτ/dt = 1`, reset by the gait.
pub(crate) const CLOCK: usize = 5;

const STATES: &[Signal] = &[
    Signal::new("friction_loss", "J"),
    Signal::new("damping_loss", "J"),
    Signal::new("conversion_loss", "J"),
    Signal::new("vent_loss", "J"),
    Signal::new("impact_loss", "J"),
    Signal::new("quiet_clock", "s"),
];
const INPUTS: &[Signal] = &[
    Signal::new("friction_power", "W"),
    Signal::new("damping_power", "W"),
    Signal::new("conversion_power", "W"),
];

/// The climb meter: integrates the climber's `[friction, damping, conversion]` power into J,
/// holds the vent and impact losses that the gait's resets book, and runs the gait's quiet
/// clock (`dτ/dt = 1`). A measurement: it stores and converts no energy, so its own ledger
/// entry is zero and the climber's event losses equal vent plus impact losses.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ClimbMeter;

fn check(u: &[f64]) -> Result<(), EvalError> {
    crate::supply::finite_inputs("climb_meter", INPUTS, u)
}

impl Subsystem for ClimbMeter {
    fn name(&self) -> &'static str {
        "climb_meter"
    }
    fn states(&self) -> &'static [Signal] {
        STATES
    }
    fn inputs(&self) -> &'static [Signal] {
        INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        &[]
    }
    fn initial_state(&self, x0: &mut [f64]) {
        x0.fill(0.0);
    }
    fn eval_outputs(&self, _: f64, _: &[f64], u: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
        check(u)
    }
    fn eval_derivatives(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        dxdt: &mut [f64],
    ) -> Result<(), EvalError> {
        check(u)?;
        dxdt[..3].copy_from_slice(&u[..3]);
        dxdt[VENT_LOSS] = 0.0;
        dxdt[IMPACT_LOSS] = 0.0;
        dxdt[CLOCK] = 1.0;
        Ok(())
    }
    fn jacobian(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        jac: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        check(u)?;
        for k in 0..3 {
            jac.df_du(k, k, 1.0);
        }
        Ok(())
    }
}

impl EnergyAccounting for ClimbMeter {
    fn stored_energy_j(&self, _x: &[f64]) -> f64 {
        0.0
    }
    fn power_flows(&self, _: f64, _: &[f64], u: &[f64]) -> Result<PowerFlows, EvalError> {
        check(u)?;
        Ok(PowerFlows::default())
    }
}
