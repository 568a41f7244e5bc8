//! Toy blocks shared by the coupled-sim tests.

use sim_core::{
    EnergyAccounting, EvalError, JacobianSink, PowerChannel, PowerFlows, Signal, Subsystem,
};

/// A point mass with linear drag `m v̇ = F − c v`: states position and velocity (both also
/// outputs), input force; it stores kinetic energy, takes in `F v` and dissipates `c v²`, its
/// loss channel `drag_loss`; its meter `push_work` is `max(F v, 0)`. Starts at rest at
/// `initial_position_m`. `loss_sign = −1` models a sign error in the loss channel (a loss that
/// returns energy), for the negative-loss check.
pub(crate) struct Mass {
    pub(crate) mass_kg: f64,
    pub(crate) initial_position_m: f64,
    pub(crate) drag_n_s_per_m: f64,
    pub(crate) loss_sign: f64,
}

impl Mass {
    /// A drag-free mass.
    pub(crate) fn new(mass_kg: f64, initial_position_m: f64) -> Mass {
        Mass {
            mass_kg,
            initial_position_m,
            drag_n_s_per_m: 0.0,
            loss_sign: 1.0,
        }
    }
}

const CHANNELS: &[PowerChannel] = &[
    PowerChannel::loss("drag_loss"),
    PowerChannel::meter("push_work"),
];

const STATES: &[Signal] = &[Signal::new("position", "m"), Signal::new("velocity", "m/s")];
const INPUTS: &[Signal] = &[Signal::new("force", "N")];

impl Subsystem for Mass {
    fn name(&self) -> &'static str {
        "mass"
    }
    fn states(&self) -> &'static [Signal] {
        STATES
    }
    fn inputs(&self) -> &'static [Signal] {
        INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        STATES
    }
    fn initial_state(&self, x0: &mut [f64]) {
        x0.copy_from_slice(&[self.initial_position_m, 0.0]);
    }
    fn eval_outputs(&self, _: f64, x: &[f64], _: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        y.copy_from_slice(x);
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _: f64,
        x: &[f64],
        u: &[f64],
        d: &mut [f64],
    ) -> Result<(), EvalError> {
        d[0] = x[1];
        d[1] = (u[0] - self.drag_n_s_per_m * x[1]) / self.mass_kg;
        Ok(())
    }
    fn jacobian(
        &self,
        _: f64,
        _: &[f64],
        _: &[f64],
        j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        j.df_dx(0, 1, 1.0);
        j.df_dx(1, 1, -self.drag_n_s_per_m / self.mass_kg);
        j.df_du(1, 0, 1.0 / self.mass_kg);
        j.dg_dx(0, 0, 1.0);
        j.dg_dx(1, 1, 1.0);
        Ok(())
    }
}

impl EnergyAccounting for Mass {
    fn stored_energy_j(&self, x: &[f64]) -> f64 {
        0.5 * self.mass_kg * x[1] * x[1]
    }
    fn power_channels(&self) -> &'static [PowerChannel] {
        CHANNELS
    }
    fn power_flows(
        &self,
        _: f64,
        x: &[f64],
        u: &[f64],
        channels: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        let drag = self.drag_n_s_per_m * x[1] * x[1];
        channels[0] = self.loss_sign * drag;
        channels[1] = (u[0] * x[1]).max(0.0);
        Ok(PowerFlows {
            input_w: u[0] * x[1],
            output_w: 0.0,
            dissipated_w: drag,
        })
    }
}
