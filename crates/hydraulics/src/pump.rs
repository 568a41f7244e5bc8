//! Fixed-displacement pump (dissertation eq. 22 and the ideal flow relation).

use crate::check::finite;
use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{
    EnergyAccounting, EvalError, JacobianSink, ParamError, PowerChannel, PowerFlows, Signal,
    Subsystem, validate,
};
use std::f64::consts::TAU;

const NAME: &str = "pump";

fn ideal() -> f64 {
    1.0
}
fn default_speed_scale() -> f64 {
    1.0
}
fn default_pressure_scale() -> f64 {
    1.0e3
}

/// Parameters of a fixed-displacement pump.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PumpParams {
    /// Displacement per revolution $D$ [m³/rev] (Table 3: 0.023 cm³/rev = 2.3e-8 m³/rev).
    pub displacement_m3_per_rev: f64,
    /// Volumetric efficiency $\eta_v$ [-] in (0, 1] (default: 1, ideal, as in the dissertation).
    #[serde(default = "ideal")]
    pub volumetric_efficiency: f64,
    /// Mechanical (torque) efficiency $\eta_m$ [-] in (0, 1] (default: 1, ideal).
    #[serde(default = "ideal")]
    pub mechanical_efficiency: f64,
    /// Speed scale $\omega_s$ of the smooth quadrant switch of the losses [rad/s] (default: 1).
    #[serde(default = "default_speed_scale")]
    pub efficiency_regularisation_speed_rad_per_s: f64,
    /// Pressure scale $p_s$ of the smooth quadrant switch of the losses \[Pa\] (default: 1e3).
    #[serde(default = "default_pressure_scale")]
    pub efficiency_regularisation_pressure_pa: f64,
}

/// Ideal pump flow $Q = D\,\omega / 2\pi$ [m³/s], `displacement_m3_per_rev` $D$ per revolution,
/// `shaft_speed_rad_per_s` $\omega$. $\partial Q/\partial\omega = D/2\pi$.
pub fn ideal_pump_flow_m3_per_s(displacement_m3_per_rev: f64, shaft_speed_rad_per_s: f64) -> f64 {
    displacement_m3_per_rev * shaft_speed_rad_per_s / TAU
}

/// Ideal pump torque (eq. 22) $\tau_p = \Delta p\,D / 2\pi$ [N·m], `pressure_rise_pa`
/// $\Delta p$ = outlet − inlet \[Pa\]. $\partial\tau_p/\partial\Delta p = D/2\pi$.
pub fn ideal_pump_torque_n_m(displacement_m3_per_rev: f64, pressure_rise_pa: f64) -> f64 {
    displacement_m3_per_rev * pressure_rise_pa / TAU
}

/// Flow, torque and their partial derivatives at one operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PumpPoint {
    /// Delivered flow $Q$ [m³/s].
    pub flow_m3_per_s: f64,
    /// Shaft torque drawn from the motor $\tau_p$ [N·m].
    pub torque_n_m: f64,
    /// $\partial Q/\partial\omega$ [m³/rad].
    pub dflow_dspeed: f64,
    /// $\partial Q/\partial\Delta p$ [m³/(s·Pa)].
    pub dflow_dpressure: f64,
    /// $\partial\tau_p/\partial\omega$ [N·m·s/rad].
    pub dtorque_dspeed: f64,
    /// $\partial\tau_p/\partial\Delta p$ [m³/rad].
    pub dtorque_dpressure: f64,
}

/// The pump's losses by name \[W\]; each is `≥ 0`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PumpLosses {
    /// Leakage loss $\Delta p\,Q_{leak}$ \[W\].
    pub volumetric_w: f64,
    /// Torque (friction) loss $\tau_{loss}\,\omega$ \[W\].
    pub mechanical_w: f64,
}

/// Loss channels of [`Pump`] (and, scaled by the displacement fraction, of the variable pump):
/// `[volumetric_loss, mechanical_loss]` ([`PumpLosses`]), in W.
pub const PUMP_LOSS_CHANNELS: &[PowerChannel] = &[
    PowerChannel::loss("volumetric_loss"),
    PowerChannel::loss("mechanical_loss"),
];

impl PumpLosses {
    /// Sum of the losses \[W\].
    pub fn total_w(&self) -> f64 {
        self.volumetric_w + self.mechanical_w
    }
}

/// A validated fixed-displacement pump. Build it with [`Pump::new`].
///
/// With efficiencies below 1 the relations are (smooth in all four quadrants, and exactly the
/// textbook $Q = \eta_v D\omega/2\pi$, $\tau = \Delta p D / (2\pi\eta_m)$ once
/// $\omega \gg \omega_s$ and $\Delta p \gg p_s$):
/// $$Q = \frac{D}{2\pi}\left[\omega - (1-\eta_v)\,\omega\tanh\frac{\omega}{\omega_s}
///   \tanh\frac{\Delta p}{p_s}\right],\qquad
///   \tau = \frac{D}{2\pi}\left[\Delta p + \left(\tfrac{1}{\eta_m}-1\right)\Delta p
///   \tanh\frac{\Delta p}{p_s}\tanh\frac{\omega}{\omega_s}\right].$$
/// Both loss terms are products of $\omega\tanh(\omega/\omega_s) \ge 0$ and
/// $\Delta p\tanh(\Delta p/p_s) \ge 0$, so the losses never turn negative when the pump is
/// back-driven (e.g. the brief reverse rotation at start-up, before the motor builds torque).
#[derive(Debug, Clone, PartialEq)]
pub struct Pump {
    params: PumpParams,
    /// $D / 2\pi$ [m³/rad].
    d_per_rad: f64,
}

impl Pump {
    /// Validates the pump.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] naming the field: displacement and the two scales must be
    /// finite and `> 0`, the efficiencies in (0, 1].
    pub fn new(params: PumpParams) -> Result<Pump, ParamError> {
        let d = validate::within(
            "displacement_m3_per_rev",
            params.displacement_m3_per_rev,
            limits::DISPLACEMENT_M3_PER_REV,
        )?;
        in_unit("volumetric_efficiency", params.volumetric_efficiency)?;
        in_unit("mechanical_efficiency", params.mechanical_efficiency)?;
        validate::within(
            "efficiency_regularisation_speed_rad_per_s",
            params.efficiency_regularisation_speed_rad_per_s,
            limits::ANGULAR_SPEED_RAD_PER_S,
        )?;
        validate::within(
            "efficiency_regularisation_pressure_pa",
            params.efficiency_regularisation_pressure_pa,
            limits::PRESSURE_PA,
        )?;
        Ok(Pump {
            params,
            d_per_rad: d / TAU,
        })
    }

    /// The validated parameters.
    pub fn params(&self) -> &PumpParams {
        &self.params
    }

    /// Displacement per radian $D/2\pi$ [m³/rad].
    pub fn displacement_m3_per_rad(&self) -> f64 {
        self.d_per_rad
    }

    /// Flow, torque and partials at shaft speed $\omega$ and pressure rise $\Delta p$.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a non-finite input.
    pub fn evaluate(
        &self,
        shaft_speed_rad_per_s: f64,
        pressure_rise_pa: f64,
    ) -> Result<PumpPoint, EvalError> {
        let w = finite(NAME, "shaft_speed_rad_per_s", shaft_speed_rad_per_s)?;
        let dp = finite(NAME, "pressure_rise_pa", pressure_rise_pa)?;
        let p = &self.params;
        let a = self.d_per_rad;
        let cv = 1.0 - p.volumetric_efficiency;
        let cm = 1.0 / p.mechanical_efficiency - 1.0;
        let (ws, ps) = (
            p.efficiency_regularisation_speed_rad_per_s,
            p.efficiency_regularisation_pressure_pa,
        );
        let tw = (w / ws).tanh();
        let tp = (dp / ps).tanh();
        let dtw = (1.0 - tw * tw) / ws;
        let dtp = (1.0 - tp * tp) / ps;
        Ok(PumpPoint {
            flow_m3_per_s: a * (w - cv * w * tw * tp),
            torque_n_m: a * (dp + cm * dp * tp * tw),
            dflow_dspeed: a * (1.0 - cv * (tw + w * dtw) * tp),
            dflow_dpressure: -a * cv * w * tw * dtp,
            dtorque_dspeed: a * cm * dp * tp * dtw,
            dtorque_dpressure: a * (1.0 + cm * (tp + dp * dtp) * tw),
        })
    }

    /// The losses at shaft speed $\omega$ and pressure rise $\Delta p$ (both 0 for an ideal
    /// pump).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a non-finite input.
    pub fn losses(
        &self,
        shaft_speed_rad_per_s: f64,
        pressure_rise_pa: f64,
    ) -> Result<PumpLosses, EvalError> {
        let w = finite(NAME, "shaft_speed_rad_per_s", shaft_speed_rad_per_s)?;
        let dp = finite(NAME, "pressure_rise_pa", pressure_rise_pa)?;
        let p = &self.params;
        let common = self.d_per_rad
            * (w * (w / p.efficiency_regularisation_speed_rad_per_s).tanh())
            * (dp * (dp / p.efficiency_regularisation_pressure_pa).tanh());
        Ok(PumpLosses {
            volumetric_w: (1.0 - p.volumetric_efficiency) * common,
            mechanical_w: (1.0 / p.mechanical_efficiency - 1.0) * common,
        })
    }
}

fn in_unit(name: &'static str, value: f64) -> Result<f64, ParamError> {
    validate::positive(name, value)?;
    validate::in_closed(name, value, 0.0, 1.0)
}

/// Inputs: `[shaft_speed, pressure_rise]`.
pub const PUMP_INPUTS: &[Signal] = &[
    Signal::new("shaft_speed", "rad/s"),
    Signal::new("pressure_rise", "Pa"),
];
/// Outputs: `[flow, shaft_torque]`.
pub const PUMP_OUTPUTS: &[Signal] = &[
    Signal::new("flow", "m^3/s"),
    Signal::new("shaft_torque", "N*m"),
];

impl Subsystem for Pump {
    fn name(&self) -> &'static str {
        NAME
    }
    fn states(&self) -> &'static [Signal] {
        &[]
    }
    fn inputs(&self) -> &'static [Signal] {
        PUMP_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        PUMP_OUTPUTS
    }
    fn initial_state(&self, _x0: &mut [f64]) {}
    fn eval_outputs(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        y: &mut [f64],
    ) -> Result<(), EvalError> {
        let pt = self.evaluate(u[0], u[1])?;
        y[0] = pt.flow_m3_per_s;
        y[1] = pt.torque_n_m;
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        _dxdt: &mut [f64],
    ) -> Result<(), EvalError> {
        self.evaluate(u[0], u[1]).map(|_| ())
    }
    fn jacobian(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        jac: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        let pt = self.evaluate(u[0], u[1])?;
        jac.dg_du(0, 0, pt.dflow_dspeed);
        jac.dg_du(0, 1, pt.dflow_dpressure);
        jac.dg_du(1, 0, pt.dtorque_dspeed);
        jac.dg_du(1, 1, pt.dtorque_dpressure);
        Ok(())
    }
}

impl EnergyAccounting for Pump {
    /// The pump stores nothing.
    fn stored_energy_j(&self, _x: &[f64]) -> f64 {
        0.0
    }
    /// [`PUMP_LOSS_CHANNELS`].
    fn power_channels(&self) -> &'static [PowerChannel] {
        PUMP_LOSS_CHANNELS
    }
    /// Input: shaft power $\tau_p\,\omega$; output: hydraulic power $\Delta p\,Q$; dissipated:
    /// [`PumpLosses`], each in its channel.
    fn power_flows(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        channels: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        let pt = self.evaluate(u[0], u[1])?;
        let losses = self.losses(u[0], u[1])?;
        channels.copy_from_slice(&[losses.volumetric_w, losses.mechanical_w]);
        Ok(PowerFlows {
            input_w: pt.torque_n_m * u[0],
            output_w: u[1] * pt.flow_m3_per_s,
            dissipated_w: losses.total_w(),
        })
    }
}
