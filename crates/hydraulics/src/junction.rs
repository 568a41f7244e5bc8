//! Flow bookkeeping blocks for assembling a supply: a flow junction (inflow − outflow into a
//! node) and a prescribed muscle demand drawn through the supply line.
//!
//! Wires carry no math and no sign (style guide P8): a flow that *leaves* a node (relief flow,
//! muscle draw) cannot be wired into the accumulator's `net_inflow` directly. [`FlowJunction`]
//! does the subtraction; [`MuscleDemand`] turns a prescribed muscle flow into the flow leaving
//! the accumulator and the pressure at the muscle inlet (eqs. 18–19), with the line loss and the
//! hydraulic work delivered in its energy ledger.

use crate::check::finite;
use crate::line::SupplyLine;
use sim_core::{
    EnergyAccounting, EvalError, JacobianSink, PowerChannel, PowerFlows, Signal, Subsystem,
};

const JUNCTION: &str = "flow_junction";
const DEMAND: &str = "muscle_demand";

/// Inputs of [`FlowJunction`]: `[inflow, outflow]` (wire several flows into each; they are
/// summed).
pub const JUNCTION_INPUTS: &[Signal] = &[
    Signal::new("inflow", "m^3/s"),
    Signal::new("outflow", "m^3/s"),
];
/// Outputs of [`FlowJunction`]: `[net_inflow]` = inflow − outflow.
pub const JUNCTION_OUTPUTS: &[Signal] = &[Signal::new("net_inflow", "m^3/s")];

/// A hydraulic node's flow balance: `net_inflow = inflow − outflow` [m³/s].
///
/// Wire every flow entering the node (pump delivery) into `inflow` and every flow leaving it
/// (relief discharge, muscle draw) into `outflow`; `net_inflow` then feeds the accumulator. The
/// junction has no state and carries no pressure, so it neither stores nor converts energy:
/// its power flows are zero and the energy of each flow is accounted by the blocks on either
/// side at the node pressure (pump output, relief and demand inputs, accumulator charge).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FlowJunction;

impl Subsystem for FlowJunction {
    fn name(&self) -> &'static str {
        JUNCTION
    }
    fn states(&self) -> &'static [Signal] {
        &[]
    }
    fn inputs(&self) -> &'static [Signal] {
        JUNCTION_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        JUNCTION_OUTPUTS
    }
    fn initial_state(&self, _x0: &mut [f64]) {}
    fn eval_outputs(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        y: &mut [f64],
    ) -> Result<(), EvalError> {
        let q_in = finite(JUNCTION, "inflow_m3_per_s", u[0])?;
        let q_out = finite(JUNCTION, "outflow_m3_per_s", u[1])?;
        y[0] = q_in - q_out;
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        _dxdt: &mut [f64],
    ) -> Result<(), EvalError> {
        finite(JUNCTION, "inflow_m3_per_s", u[0])?;
        finite(JUNCTION, "outflow_m3_per_s", u[1]).map(|_| ())
    }
    fn jacobian(
        &self,
        _t_s: f64,
        _x: &[f64],
        _u: &[f64],
        jac: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        jac.dg_du(0, 0, 1.0);
        jac.dg_du(0, 1, -1.0);
        Ok(())
    }
}

impl EnergyAccounting for FlowJunction {
    /// A node stores nothing.
    fn stored_energy_j(&self, _x: &[f64]) -> f64 {
        0.0
    }
    /// Zero: the junction knows flows only (see the type's docs).
    fn power_flows(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        _channels: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        finite(JUNCTION, "inflow_m3_per_s", u[0])?;
        finite(JUNCTION, "outflow_m3_per_s", u[1])?;
        Ok(PowerFlows::default())
    }
}

/// Inputs of [`MuscleDemand`]: `[accumulator_gauge_pressure, pump_flow, demand_flow]`.
pub const DEMAND_INPUTS: &[Signal] = &[
    Signal::new("accumulator_gauge_pressure", "Pa"),
    Signal::new("pump_flow", "m^3/s"),
    Signal::new("demand_flow", "m^3/s"),
];
/// Outputs of [`MuscleDemand`]: `[flow, inlet_gauge_pressure]`.
pub const DEMAND_OUTPUTS: &[Signal] = &[
    Signal::new("flow", "m^3/s"),
    Signal::new("inlet_gauge_pressure", "Pa"),
];

/// Channels of [`MuscleDemand`]: the loss `line_loss` $\rho g h_l Q_m$ and the meter
/// `hydraulic_work` $P_{app} Q_m$ (the pressure work delivered at the muscle inlet, part of the
/// output), in W.
pub const DEMAND_CHANNELS: &[PowerChannel] = &[
    PowerChannel::loss("line_loss"),
    PowerChannel::meter("hydraulic_work"),
];

/// A prescribed muscle flow $Q_m$ (`demand_flow`, from the scenario) drawn from the accumulator
/// through the [`SupplyLine`].
///
/// Outputs: `flow` $= Q_m$ (wire it into a [`FlowJunction`]'s `outflow`) and the muscle inlet
/// pressure $P_{app}$ of eq. 18 with the pipe loss of eq. 19 ([`SupplyLine::evaluate`]; it
/// needs the pump flow $Q_p$ for the accumulator-side velocity). No state.
///
/// **Energy.** Input: $P_{acc} Q_m$, the energy drawn from the accumulator node. Dissipated: the
/// line loss $\rho g h_l Q_m \ge 0$ ([`SupplyLine::loss_power_w`]). Output: the rest,
/// $(P_{acc} - \rho g h_l) Q_m = P_{app} Q_m + \tfrac\rho2 (v_{in}^2 - v_{acc}^2) Q_m$, i.e. the
/// hydraulic (pressure) work delivered at the inlet, [`MuscleDemand::hydraulic_power_w`],
/// plus the kinetic-energy flux the jet carries into the muscle
/// ([`MuscleDemand::kinetic_flux_w`]; eq. 18's Bernoulli terms are reversible, not a loss).
/// The balance closes exactly; signs follow $Q_m$ (a negative demand is a back flow).
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleDemand {
    line: SupplyLine,
}

impl MuscleDemand {
    /// A demand drawn through `line`.
    pub fn new(line: SupplyLine) -> MuscleDemand {
        MuscleDemand { line }
    }

    /// The supply line.
    pub fn line(&self) -> &SupplyLine {
        &self.line
    }

    fn point(&self, u: &[f64]) -> Result<crate::line::LinePoint, EvalError> {
        let q_m = finite(DEMAND, "demand_flow_m3_per_s", u[2])?;
        self.line.evaluate(u[0], u[1], q_m)
    }

    /// Hydraulic (pressure) work rate delivered at the muscle inlet $P_{app} Q_m$ \[W\] at inputs
    /// `u` = `[P_acc, Q_p, Q_m]`.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a non-finite input.
    pub fn hydraulic_power_w(&self, u: &[f64]) -> Result<f64, EvalError> {
        Ok(self.point(u)?.inlet_gauge_pressure_pa * u[2])
    }

    /// Kinetic-energy flux into the muscle $\tfrac\rho2 (v_{in}^2 - v_{acc}^2) Q_m$ \[W\] at
    /// inputs `u` (the reversible Bernoulli part of eq. 18).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a non-finite input.
    pub fn kinetic_flux_w(&self, u: &[f64]) -> Result<f64, EvalError> {
        let pt = self.point(u)?;
        Ok((u[0] - pt.loss_pressure_pa - pt.inlet_gauge_pressure_pa) * u[2])
    }
}

impl Subsystem for MuscleDemand {
    fn name(&self) -> &'static str {
        DEMAND
    }
    fn states(&self) -> &'static [Signal] {
        &[]
    }
    fn inputs(&self) -> &'static [Signal] {
        DEMAND_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        DEMAND_OUTPUTS
    }
    fn initial_state(&self, _x0: &mut [f64]) {}
    fn eval_outputs(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        y: &mut [f64],
    ) -> Result<(), EvalError> {
        let pt = self.point(u)?;
        y[0] = u[2];
        y[1] = pt.inlet_gauge_pressure_pa;
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        _dxdt: &mut [f64],
    ) -> Result<(), EvalError> {
        self.point(u).map(|_| ())
    }
    fn jacobian(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        jac: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        let pt = self.point(u)?;
        jac.dg_du(0, 2, 1.0);
        jac.dg_du(1, 0, pt.d_accumulator_pressure);
        jac.dg_du(1, 1, pt.d_pump_flow);
        jac.dg_du(1, 2, pt.d_muscle_flow);
        Ok(())
    }
}

impl EnergyAccounting for MuscleDemand {
    /// The line has no compliance or fluid inertia: it stores nothing.
    fn stored_energy_j(&self, _x: &[f64]) -> f64 {
        0.0
    }
    /// [`DEMAND_CHANNELS`].
    fn power_channels(&self) -> &'static [PowerChannel] {
        DEMAND_CHANNELS
    }
    /// Input $P_{acc} Q_m$, output $(P_{acc} - \rho g h_l) Q_m$, dissipated $\rho g h_l Q_m$
    /// (see the type's docs); the channels are the line loss and $P_{app} Q_m$.
    fn power_flows(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        channels: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        let pt = self.point(u)?;
        let drawn = u[0] * u[2];
        channels[0] = pt.loss_power_w;
        channels[1] = pt.inlet_gauge_pressure_pa * u[2];
        Ok(PowerFlows {
            input_w: drawn,
            output_w: drawn - pt.loss_power_w,
            dissipated_w: pt.loss_power_w,
        })
    }
}
