//! Sharp-edged orifice (throttle valve) with a regularised square root through zero flow.

use crate::check::finite;
use crate::fluid::Fluid;
use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{
    Bound, EnergyAccounting, EvalError, JacobianSink, ParamError, PowerChannel, PowerFlows, Range,
    Signal, Subsystem, validate,
};

const NAME: &str = "orifice";

/// Regularised signed square root [Pa^½]:
/// $$r(\Delta p) = \frac{\Delta p}{(\Delta p^2 + \Delta p_t^2)^{1/4}}$$
///
/// `transition_pressure_pa` $\Delta p_t > 0$. It is odd, $C^\infty$, has the finite slope
/// $1/\sqrt{\Delta p_t}$ at 0 (a laminar-like linear law), and tends to
/// $\mathrm{sign}(\Delta p)\sqrt{|\Delta p|}$ for $|\Delta p| \gg \Delta p_t$: the relative
/// difference is $1 - (1 + (\Delta p_t/\Delta p)^2)^{-1/4} \approx \tfrac14(\Delta p_t/\Delta p)^2$,
/// i.e. 2.5e-5 at $\Delta p = 100\,\Delta p_t$. This is a pressure-based transition; Simscape
/// uses a critical Reynolds number for the same purpose.
pub fn regularised_sqrt(pressure_drop_pa: f64, transition_pressure_pa: f64) -> f64 {
    // (Δp² + Δp_t²)^{1/4} = √hypot(Δp, Δp_t), which cannot overflow.
    pressure_drop_pa / pressure_drop_pa.hypot(transition_pressure_pa).sqrt()
}

/// $dr/d\Delta p = (\tfrac12\Delta p^2 + \Delta p_t^2)\,(\Delta p^2 + \Delta p_t^2)^{-5/4}$
/// [Pa^-½], same arguments as [`regularised_sqrt`]; equals $1/\sqrt{\Delta p_t}$ at 0.
pub fn regularised_sqrt_slope(pressure_drop_pa: f64, transition_pressure_pa: f64) -> f64 {
    // Divided through by h² = Δp² + Δp_t² so that nothing overflows.
    let h = pressure_drop_pa.hypot(transition_pressure_pa);
    let (a, b) = (pressure_drop_pa / h, transition_pressure_pa / h);
    (0.5 * a * a + b * b) / h.sqrt()
}

/// Orifice flow [m³/s]:
/// $$Q = C_d A \sqrt{2/\rho}\; r(\Delta p)$$
/// which is $C_d A\sqrt{2\Delta p/\rho}$ away from 0 ([`regularised_sqrt`]). `area_m2` $A \ge 0$,
/// `density_kg_per_m3` $\rho > 0$, `pressure_drop_pa` $\Delta p$ = upstream − downstream.
/// Partials: $\partial Q/\partial A = C_d\sqrt{2/\rho}\,r$,
/// $\partial Q/\partial\Delta p = C_d A\sqrt{2/\rho}\,r'$.
pub fn orifice_flow_m3_per_s(
    discharge_coefficient: f64,
    area_m2: f64,
    density_kg_per_m3: f64,
    pressure_drop_pa: f64,
    transition_pressure_pa: f64,
) -> f64 {
    discharge_coefficient
        * area_m2
        * (2.0 / density_kg_per_m3).sqrt()
        * regularised_sqrt(pressure_drop_pa, transition_pressure_pa)
}

/// Parameters of an orifice (throttle) valve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrificeParams {
    /// Discharge coefficient $C_d$ [-] in (0, 1] (sharp-edged orifice: about 0.6–0.7).
    pub discharge_coefficient: f64,
    /// Fully open flow area $A_{max}$ \[m²\].
    pub max_area_m2: f64,
    /// Transition pressure $\Delta p_t$ of the regularised square root \[Pa\] (numerical setting;
    /// keep it well below the working pressure drops, e.g. 1e3 Pa against 1e5 Pa).
    pub transition_pressure_pa: f64,
}

/// A validated orifice valve with opening $u \in [0, 1]$ and area $A = u\,A_{max}$.
#[derive(Debug, Clone, PartialEq)]
pub struct Orifice {
    params: OrificeParams,
    /// $C_d \sqrt{2/\rho}$.
    gain: f64,
}

impl Orifice {
    /// Validates the orifice for `fluid`.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] naming the field (`C_d` in (0, 1], area and transition
    /// pressure finite and `> 0`).
    pub fn new(params: OrificeParams, fluid: &Fluid) -> Result<Orifice, ParamError> {
        validate::positive("discharge_coefficient", params.discharge_coefficient)?;
        validate::in_closed(
            "discharge_coefficient",
            params.discharge_coefficient,
            0.0,
            1.0,
        )?;
        validate::within("max_area_m2", params.max_area_m2, limits::AREA_M2)?;
        validate::within(
            "transition_pressure_pa",
            params.transition_pressure_pa,
            limits::PRESSURE_PA,
        )?;
        let gain = params.discharge_coefficient * (2.0 / fluid.density_kg_per_m3()).sqrt();
        Ok(Orifice { params, gain })
    }

    /// The validated parameters.
    pub fn params(&self) -> &OrificeParams {
        &self.params
    }

    fn check(&self, pressure_drop_pa: f64, opening: f64) -> Result<(f64, f64), EvalError> {
        let dp = finite(NAME, "pressure_drop_pa", pressure_drop_pa)?;
        let range = Range {
            min: Bound::Inclusive(0.0),
            max: Bound::Inclusive(1.0),
        };
        if !range.contains(opening) {
            return Err(EvalError::OutOfDomain {
                subsystem: NAME,
                quantity: "opening",
                value: opening,
                range,
            });
        }
        Ok((dp, opening))
    }

    /// Flow $Q$ [m³/s] at pressure drop $\Delta p$ \[Pa\] and opening $u$ [-].
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a non-finite drop or an opening outside [0, 1].
    pub fn flow_m3_per_s(&self, pressure_drop_pa: f64, opening: f64) -> Result<f64, EvalError> {
        let (dp, u) = self.check(pressure_drop_pa, opening)?;
        Ok(self.gain
            * u
            * self.params.max_area_m2
            * regularised_sqrt(dp, self.params.transition_pressure_pa))
    }

    /// $(\partial Q/\partial\Delta p, \partial Q/\partial u)$ [m³/(s·Pa), m³/s].
    ///
    /// # Errors
    /// As [`Orifice::flow_m3_per_s`].
    pub fn flow_partials(
        &self,
        pressure_drop_pa: f64,
        opening: f64,
    ) -> Result<(f64, f64), EvalError> {
        let (dp, u) = self.check(pressure_drop_pa, opening)?;
        let (a, pt) = (self.params.max_area_m2, self.params.transition_pressure_pa);
        Ok((
            self.gain * u * a * regularised_sqrt_slope(dp, pt),
            self.gain * a * regularised_sqrt(dp, pt),
        ))
    }

    /// Power dissipated in the throttle $Q\,\Delta p \ge 0$ \[W\].
    ///
    /// # Errors
    /// As [`Orifice::flow_m3_per_s`].
    pub fn dissipated_power_w(
        &self,
        pressure_drop_pa: f64,
        opening: f64,
    ) -> Result<f64, EvalError> {
        Ok(self.flow_m3_per_s(pressure_drop_pa, opening)? * pressure_drop_pa)
    }
}

/// Inputs: `[pressure_drop, opening]`.
pub const ORIFICE_INPUTS: &[Signal] = &[
    Signal::new("pressure_drop", "Pa"),
    Signal::new("opening", "-"),
];
/// Outputs: `[flow]`.
pub const ORIFICE_OUTPUTS: &[Signal] = &[Signal::new("flow", "m^3/s")];

impl Subsystem for Orifice {
    fn name(&self) -> &'static str {
        NAME
    }
    fn states(&self) -> &'static [Signal] {
        &[]
    }
    fn inputs(&self) -> &'static [Signal] {
        ORIFICE_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        ORIFICE_OUTPUTS
    }
    fn initial_state(&self, _x0: &mut [f64]) {}
    fn eval_outputs(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        y: &mut [f64],
    ) -> Result<(), EvalError> {
        y[0] = self.flow_m3_per_s(u[0], u[1])?;
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        _dxdt: &mut [f64],
    ) -> Result<(), EvalError> {
        self.check(u[0], u[1]).map(|_| ())
    }
    fn jacobian(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        jac: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        let (d_dp, d_u) = self.flow_partials(u[0], u[1])?;
        jac.dg_du(0, 0, d_dp);
        jac.dg_du(0, 1, d_u);
        Ok(())
    }
}

/// Loss channel of [`Orifice`]: `throttle_loss` $Q\,\Delta p$, in W.
pub const ORIFICE_CHANNELS: &[PowerChannel] = &[PowerChannel::loss("throttle_loss")];

impl EnergyAccounting for Orifice {
    /// The orifice stores nothing.
    fn stored_energy_j(&self, _x: &[f64]) -> f64 {
        0.0
    }
    /// [`ORIFICE_CHANNELS`].
    fn power_channels(&self) -> &'static [PowerChannel] {
        ORIFICE_CHANNELS
    }
    /// Input: hydraulic power $Q\,\Delta p$ across the throttle, all of it dissipated.
    fn power_flows(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        channels: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        let p = self.dissipated_power_w(u[0], u[1])?;
        channels[0] = p;
        Ok(PowerFlows {
            input_w: p,
            output_w: 0.0,
            dissipated_w: p,
        })
    }
}
