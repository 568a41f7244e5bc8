//! Hydraulic blocks beyond the supply's: the tank, a compliant volume (the node where a
//! muscle meets a flow-causal valve, docs/DECISIONS.md), a two-port throttling valve (on/off
//! by a 0/1 command, or proportional), and the ideal proportional pressure-control valve of
//! Chapter IV.

use hydraulics::Orifice;
use serde::Deserialize;
use serde_json::Value;
use sim_core::{
    EnergyAccounting, EvalError, JacobianSink, ParamError, PowerChannel, PowerFlows, Signal,
    Subsystem,
};

use super::finite_inputs;
use super::supply::build_orifice;
use crate::registry::{BlockType, Built, ParamDoc, Role, parse};

/// Tank.
pub(crate) const TANK: BlockType = BlockType {
    name: "tank",
    about: "reservoir at atmospheric pressure: 0 Pa gauge, takes any inflow",
    equation: "gauge_pressure = 0 (gauge pressures throughout); no energy is stored (the flow into it carries p Q = 0)",
    params: &[],
    example: "{}",
    operating_point: &[1.0e-6],
    defaults: &[("inflow", 0.0)],
    role: Role::Internal,
    gains: &[],
    build: |_| Ok(Built::plain(Tank)),
};

const TANK_INPUTS: &[Signal] = &[Signal::new("inflow", "m^3/s")];
const TANK_OUTPUTS: &[Signal] = &[Signal::new("gauge_pressure", "Pa")];

/// The tank block.
#[derive(Debug, Clone, Copy)]
struct Tank;

impl Subsystem for Tank {
    fn name(&self) -> &'static str {
        "tank"
    }
    fn states(&self) -> &'static [Signal] {
        &[]
    }
    fn inputs(&self) -> &'static [Signal] {
        TANK_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        TANK_OUTPUTS
    }
    fn initial_state(&self, _x0: &mut [f64]) {}
    fn eval_outputs(
        &self,
        _t: f64,
        _x: &[f64],
        _u: &[f64],
        y: &mut [f64],
    ) -> Result<(), EvalError> {
        y[0] = 0.0;
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        _d: &mut [f64],
    ) -> Result<(), EvalError> {
        finite_inputs("tank", TANK_INPUTS, u)
    }
    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        _u: &[f64],
        _j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        Ok(())
    }
}

impl EnergyAccounting for Tank {
    fn stored_energy_j(&self, _x: &[f64]) -> f64 {
        0.0
    }
    fn power_flows(
        &self,
        _t: f64,
        _x: &[f64],
        _u: &[f64],
        _c: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        Ok(PowerFlows::default())
    }
}

/// Parameters of a compliant volume.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct VolumeParams {
    volume_m3: f64,
    bulk_modulus_pa: f64,
    #[serde(default)]
    initial_gauge_pressure_pa: f64,
}

/// Compliant volume.
pub(crate) const HYDRAULIC_VOLUME: BlockType = BlockType {
    name: "hydraulic_volume",
    about: "a node of liquid with an effective bulk modulus: its pressure is a state (a muscle behind a flow-causal valve)",
    equation: "dp/dt = (beta / V) (inflow - outflow); stored energy V p^2 / (2 beta)",
    params: &[
        ParamDoc::new(
            "volume_m3",
            "m^3",
            "(0, inf)",
            "V, the liquid volume of the node",
        ),
        ParamDoc::new(
            "bulk_modulus_pa",
            "Pa",
            "(0, inf)",
            "beta, effective (water 2.2e9; lower it for a hose)",
        ),
        ParamDoc::new(
            "initial_gauge_pressure_pa",
            "Pa",
            "finite, default 0",
            "p at t = 0",
        ),
    ],
    example: r#"{"volume_m3": 5e-6, "bulk_modulus_pa": 2.2e8, "initial_gauge_pressure_pa": 3e5}"#,
    operating_point: &[2.0e-6, 1.5e-6],
    defaults: &[("inflow", 0.0), ("outflow", 0.0)],
    role: Role::Internal,
    gains: &[],
    build: build_volume,
};

fn build_volume(params: &Value) -> Result<Built, ParamError> {
    let p: VolumeParams = parse(params)?;
    sim_core::validate::positive("volume_m3", p.volume_m3)?;
    sim_core::validate::positive("bulk_modulus_pa", p.bulk_modulus_pa)?;
    sim_core::validate::finite("initial_gauge_pressure_pa", p.initial_gauge_pressure_pa)?;
    let mut built = Built::plain(Volume(p));
    // Gauge pressures of the supply are ~1e5 Pa.
    built.scales = vec![1.0e5];
    Ok(built)
}

const VOLUME_STATES: &[Signal] = &[Signal::new("gauge_pressure", "Pa")];
const VOLUME_INPUTS: &[Signal] = &[
    Signal::new("inflow", "m^3/s"),
    Signal::new("outflow", "m^3/s"),
];
const VOLUME_OUTPUTS: &[Signal] = &[Signal::new("gauge_pressure", "Pa")];

/// The compliant volume block.
#[derive(Debug, Clone, Copy)]
struct Volume(VolumeParams);

impl Volume {
    fn stiffness(&self) -> f64 {
        self.0.bulk_modulus_pa / self.0.volume_m3
    }
}

impl Subsystem for Volume {
    fn name(&self) -> &'static str {
        "hydraulic_volume"
    }
    fn states(&self) -> &'static [Signal] {
        VOLUME_STATES
    }
    fn inputs(&self) -> &'static [Signal] {
        VOLUME_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        VOLUME_OUTPUTS
    }
    fn initial_state(&self, x0: &mut [f64]) {
        x0[0] = self.0.initial_gauge_pressure_pa;
    }
    fn eval_outputs(&self, _t: f64, x: &[f64], _u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        y[0] = sim_core::validate::domain(
            "hydraulic_volume",
            "gauge_pressure",
            x[0],
            f64::MIN,
            f64::MAX,
        )?;
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        d: &mut [f64],
    ) -> Result<(), EvalError> {
        finite_inputs("hydraulic_volume", VOLUME_INPUTS, u)?;
        d[0] = self.stiffness() * (u[0] - u[1]);
        Ok(())
    }
    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        _u: &[f64],
        j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        j.df_du(0, 0, self.stiffness());
        j.df_du(0, 1, -self.stiffness());
        j.dg_dx(0, 0, 1.0);
        Ok(())
    }
}

impl EnergyAccounting for Volume {
    fn stored_energy_j(&self, x: &[f64]) -> f64 {
        0.5 * x[0] * x[0] / self.stiffness()
    }
    /// Input `p · inflow`, output `p · outflow`; lossless.
    fn power_flows(
        &self,
        _t: f64,
        x: &[f64],
        u: &[f64],
        _c: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        Ok(PowerFlows {
            input_w: x[0] * u[0],
            output_w: x[0] * u[1],
            dissipated_w: 0.0,
        })
    }
}

/// Two-port valve.
pub(crate) const VALVE: BlockType = BlockType {
    name: "valve",
    about: "throttling valve between two pressures: on/off with a 0/1 opening (a schedule), proportional with a continuous one",
    equation: "Q = C_d u A_max sqrt_reg(2 (p_up - p_down) / rho) (hydraulics::Orifice); loss (p_up - p_down) Q",
    params: &[
        ParamDoc::new("fluid.density_kg_per_m3", "kg/m^3", "(0, inf)", "rho"),
        ParamDoc::new(
            "orifice",
            "-",
            "table",
            "hydraulics::OrificeParams (discharge_coefficient (0, 1], max_area_m2 (0, inf), transition_pressure_pa (0, inf))",
        ),
    ],
    example: r#"{"fluid": {"density_kg_per_m3": 998.0}, "orifice": {"discharge_coefficient": 0.7, "max_area_m2": 1e-6, "transition_pressure_pa": 1000.0}}"#,
    operating_point: &[6.8e5, 3.0e5, 0.8],
    defaults: &[("opening", 1.0)],
    role: Role::Internal,
    gains: &[],
    build: |p| Ok(Built::plain(Valve(build_orifice(p)?))),
};

const VALVE_INPUTS: &[Signal] = &[
    Signal::new("upstream_pressure", "Pa"),
    Signal::new("downstream_pressure", "Pa"),
    Signal::new("opening", "-"),
];
const VALVE_OUTPUTS: &[Signal] = &[Signal::new("flow", "m^3/s")];
const THROTTLE: &[PowerChannel] = &[PowerChannel::loss("throttle_loss")];

/// The two-port valve: an orifice on the difference of two pressures.
#[derive(Debug, Clone)]
struct Valve(Orifice);

impl Subsystem for Valve {
    fn name(&self) -> &'static str {
        "valve"
    }
    fn states(&self) -> &'static [Signal] {
        &[]
    }
    fn inputs(&self) -> &'static [Signal] {
        VALVE_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        VALVE_OUTPUTS
    }
    fn initial_state(&self, _x0: &mut [f64]) {}
    fn eval_outputs(&self, _t: f64, _x: &[f64], u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        y[0] = self.0.flow_m3_per_s(u[0] - u[1], u[2])?;
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        _d: &mut [f64],
    ) -> Result<(), EvalError> {
        self.0.flow_m3_per_s(u[0] - u[1], u[2]).map(|_| ())
    }
    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        let (d_dp, d_open) = self.0.flow_partials(u[0] - u[1], u[2])?;
        j.dg_du(0, 0, d_dp);
        j.dg_du(0, 1, -d_dp);
        j.dg_du(0, 2, d_open);
        Ok(())
    }
}

impl EnergyAccounting for Valve {
    fn stored_energy_j(&self, _x: &[f64]) -> f64 {
        0.0
    }
    fn power_channels(&self) -> &'static [PowerChannel] {
        THROTTLE
    }
    /// Input `p_up Q`, output `p_down Q`, the difference throttled.
    fn power_flows(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        c: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        let q = self.0.flow_m3_per_s(u[0] - u[1], u[2])?;
        c[0] = (u[0] - u[1]) * q;
        Ok(PowerFlows {
            input_w: u[0] * q,
            output_w: u[1] * q,
            dissipated_w: c[0],
        })
    }
}

/// Ideal pressure-control valve.
pub(crate) const PRESSURE_CONTROL_VALVE: BlockType = BlockType {
    name: "pressure_control_valve",
    about: "ideal proportional pressure-control valve (Ch. IV): holds the load at the commanded pressure, fills from the supply, vents to the tank",
    equation: "p_load = clamp(command, 0, p_supply); Q_supply = max(Q_load, 0); losses (p_supply - p_load) Q_supply (fill) and p_load max(-Q_load, 0) (vent)",
    params: &[],
    example: "{}",
    operating_point: &[6.8e5, 3.0e5, 2.0e-6],
    defaults: &[],
    role: Role::Internal,
    gains: &[],
    build: |_| Ok(Built::plain(PressureControlValve)),
};

const PCV_INPUTS: &[Signal] = &[
    Signal::new("supply_pressure", "Pa"),
    Signal::new("command", "Pa"),
    Signal::new("load_flow", "m^3/s"),
];
const PCV_OUTPUTS: &[Signal] = &[
    Signal::new("load_pressure", "Pa"),
    Signal::new("supply_flow", "m^3/s"),
];
const PCV_CHANNELS: &[PowerChannel] = &[
    PowerChannel::loss("fill_loss"),
    PowerChannel::loss("vent_loss"),
];

/// The ideal pressure-control valve block.
#[derive(Debug, Clone, Copy)]
struct PressureControlValve;

impl PressureControlValve {
    /// `(p_load, ∂p_load/∂p_supply, ∂p_load/∂command)`.
    fn load_pressure(u: &[f64]) -> Result<(f64, f64, f64), EvalError> {
        finite_inputs("pressure_control_valve", PCV_INPUTS, u)?;
        let (supply, command) = (u[0].max(0.0), u[1]);
        Ok(if command <= 0.0 {
            (0.0, 0.0, 0.0)
        } else if command >= supply {
            (supply, if u[0] > 0.0 { 1.0 } else { 0.0 }, 0.0)
        } else {
            (command, 0.0, 1.0)
        })
    }
}

impl Subsystem for PressureControlValve {
    fn name(&self) -> &'static str {
        "pressure_control_valve"
    }
    fn states(&self) -> &'static [Signal] {
        &[]
    }
    fn inputs(&self) -> &'static [Signal] {
        PCV_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        PCV_OUTPUTS
    }
    fn initial_state(&self, _x0: &mut [f64]) {}
    fn eval_outputs(&self, _t: f64, _x: &[f64], u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        y[0] = Self::load_pressure(u)?.0;
        y[1] = u[2].max(0.0);
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        _d: &mut [f64],
    ) -> Result<(), EvalError> {
        Self::load_pressure(u).map(|_| ())
    }
    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        let (_, d_supply, d_command) = Self::load_pressure(u)?;
        j.dg_du(0, 0, d_supply);
        j.dg_du(0, 1, d_command);
        j.dg_du(1, 2, if u[2] > 0.0 { 1.0 } else { 0.0 });
        Ok(())
    }
}

impl EnergyAccounting for PressureControlValve {
    fn stored_energy_j(&self, _x: &[f64]) -> f64 {
        0.0
    }
    fn power_channels(&self) -> &'static [PowerChannel] {
        PCV_CHANNELS
    }
    /// Input `p_supply Q_supply`, output `p_load Q_load` (negative while venting: the load
    /// pushes energy in), the rest throttled in filling or venting.
    fn power_flows(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        c: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        let (p_load, _, _) = Self::load_pressure(u)?;
        let (fill, vent) = (u[2].max(0.0), (-u[2]).max(0.0));
        c[0] = (u[0] - p_load) * fill;
        c[1] = p_load * vent;
        Ok(PowerFlows {
            input_w: u[0] * fill,
            output_w: p_load * u[2],
            dissipated_w: c[0] + c[1],
        })
    }
}
