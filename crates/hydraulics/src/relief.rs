//! Pressure relief / bypass valve: a continuous characteristic (Simscape style) and an ideal
//! pressure limit (dissertation §II: the bypass keeps $P_{acc} \le P_{op}$).

use crate::check::finite;
use crate::fluid::Fluid;
use crate::orifice::{regularised_sqrt, regularised_sqrt_slope};
use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{
    Bound, EnergyAccounting, EvalError, JacobianSink, ParamError, PowerChannel, PowerFlows, Range,
    Signal, Subsystem, validate,
};

const NAME: &str = "relief_valve";

/// Parameters of a relief valve discharging to the tank (0 Pa gauge).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReliefValveParams {
    /// Set (cracking) gauge pressure $p_{set}$ \[Pa\] (Table 3 supply: the 689 kPa operating
    /// pressure).
    pub set_gauge_pressure_pa: f64,
    /// Regulation range $\Delta p_{reg}$ \[Pa\]: the valve is fully open at
    /// $p_{set} + \Delta p_{reg}$.
    pub regulation_range_pa: f64,
    /// Fully open flow area $A_{max}$ \[m²\].
    pub max_area_m2: f64,
    /// Leakage area when closed $A_{leak}$ \[m²\] in [0, $A_{max}$) (0: tight).
    pub leakage_area_m2: f64,
    /// Discharge coefficient $C_d$ [-] in (0, 1].
    pub discharge_coefficient: f64,
    /// Transition pressure of the regularised square root \[Pa\] (numerical setting, see
    /// [`regularised_sqrt`]).
    pub transition_pressure_pa: f64,
}

/// Opening fraction of the continuous characteristic [-]:
/// $s(p) = \mathrm{clamp}((p - p_{set})/\Delta p_{reg}, 0, 1)$, with slope
/// $1/\Delta p_{reg}$ inside the range and 0 outside (kinks at both ends, as Simscape's linear
/// parameterisation).
pub fn relief_opening(
    gauge_pressure_pa: f64,
    set_gauge_pressure_pa: f64,
    regulation_range_pa: f64,
) -> f64 {
    ((gauge_pressure_pa - set_gauge_pressure_pa) / regulation_range_pa).clamp(0.0, 1.0)
}

/// State of the *ideal* relief (mode for the event layer).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ReliefState {
    /// Pressure below the set pressure, or no surplus flow: nothing bypasses.
    Closed,
    /// Pressure held at the set pressure; the surplus flow goes to the tank.
    Bypassing,
}

impl ReliefState {
    /// Integer code of the mode for an event layer that carries modes as `i32` (`hybrid-ode`):
    /// Closed = 0, Bypassing = 1.
    pub const fn code(self) -> i32 {
        match self {
            ReliefState::Closed => 0,
            ReliefState::Bypassing => 1,
        }
    }

    /// The mode with integer code `code` (see [`ReliefState::code`]), `None` for an unknown code.
    pub const fn from_code(code: i32) -> Option<ReliefState> {
        match code {
            0 => Some(ReliefState::Closed),
            1 => Some(ReliefState::Bypassing),
            _ => None,
        }
    }
}

/// A validated relief valve. Build it with [`ReliefValve::new`].
///
/// **Continuous mode** (use with a stiff integrator; the regulation range sets the stiffness):
/// area $A(p) = A_{leak} + (A_{max} - A_{leak})\,s(p)$ ([`relief_opening`]) and flow
/// $Q_r = C_d A(p)\sqrt{2/\rho}\;r(p)$ to the tank ([`regularised_sqrt`]). Against a net inflow
/// $Q$ up to the rated flow $Q_r(p_{set} + \Delta p_{reg})$ the accumulator settles where
/// $Q_r(p) = Q$, inside $[p_{set}, p_{set} + \Delta p_{reg}]$. Wire it as a 0-state
/// [`Subsystem`] (input the accumulator gauge pressure, output the relief flow, subtracted from
/// the accumulator's net inflow).
///
/// **Ideal mode** (use with the event layer): the pressure is held exactly at $p_{set}$ and every
/// surplus goes to the tank. In state [`ReliefState::Closed`] the accumulator integrates
/// normally; the guard [`ReliefValve::ideal_guard`] $= p_{set} - p$ reaches 0 when it hits the
/// set pressure, and [`ReliefValve::ideal_next_state`] switches to
/// [`ReliefState::Bypassing`] if the surplus is positive. While bypassing, the accumulator
/// state is frozen (its accepted inflow is 0), the bypass flow is
/// [`ReliefValve::ideal_bypass_flow_m3_per_s`], the pump works against $p_{set}$, and the
/// guard is the surplus flow itself: when it falls to 0 (the muscles draw more than the pump
/// delivers), the valve closes and the pressure falls again.
#[derive(Debug, Clone, PartialEq)]
pub struct ReliefValve {
    params: ReliefValveParams,
    /// $C_d \sqrt{2/\rho}$.
    gain: f64,
}

impl ReliefValve {
    /// Validates the relief valve for `fluid`.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] naming the field (set pressure, range, max area, transition
    /// pressure `> 0`; leakage area in `[0, max area)`; `C_d` in (0, 1]; all finite).
    pub fn new(params: ReliefValveParams, fluid: &Fluid) -> Result<ReliefValve, ParamError> {
        validate::within(
            "set_gauge_pressure_pa",
            params.set_gauge_pressure_pa,
            limits::PRESSURE_PA,
        )?;
        validate::within(
            "regulation_range_pa",
            params.regulation_range_pa,
            limits::PRESSURE_PA,
        )?;
        let a_max = validate::within("max_area_m2", params.max_area_m2, limits::AREA_M2)?;
        validate::up_to("leakage_area_m2", params.leakage_area_m2, limits::AREA_M2)?;
        if params.leakage_area_m2 >= a_max {
            return Err(ParamError::OutOfRange {
                name: "leakage_area_m2",
                value: params.leakage_area_m2,
                range: Range {
                    min: Bound::Inclusive(0.0),
                    max: Bound::Exclusive(a_max),
                },
            });
        }
        validate::positive("discharge_coefficient", params.discharge_coefficient)?;
        validate::in_closed(
            "discharge_coefficient",
            params.discharge_coefficient,
            0.0,
            1.0,
        )?;
        validate::within(
            "transition_pressure_pa",
            params.transition_pressure_pa,
            limits::PRESSURE_PA,
        )?;
        let gain = params.discharge_coefficient * (2.0 / fluid.density_kg_per_m3()).sqrt();
        Ok(ReliefValve { params, gain })
    }

    /// The validated parameters.
    pub fn params(&self) -> &ReliefValveParams {
        &self.params
    }

    /// Set pressure $p_{set}$ [Pa gauge].
    pub fn set_gauge_pressure_pa(&self) -> f64 {
        self.params.set_gauge_pressure_pa
    }

    /// Continuous-mode flow to the tank at inlet gauge pressure `gauge_pressure_pa` [m³/s], and
    /// its slope $\partial Q_r/\partial p$ [m³/(s·Pa)] (one-sided at the two kinks: the value
    /// inside the range is used at its ends).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a non-finite pressure.
    pub fn flow_and_slope(&self, gauge_pressure_pa: f64) -> Result<(f64, f64), EvalError> {
        let p = finite(NAME, "gauge_pressure_pa", gauge_pressure_pa)?;
        let q = &self.params;
        let s = relief_opening(p, q.set_gauge_pressure_pa, q.regulation_range_pa);
        let inside =
            p >= q.set_gauge_pressure_pa && p <= q.set_gauge_pressure_pa + q.regulation_range_pa;
        let ds = if inside {
            1.0 / q.regulation_range_pa
        } else {
            0.0
        };
        let area = q.leakage_area_m2 + (q.max_area_m2 - q.leakage_area_m2) * s;
        let d_area = (q.max_area_m2 - q.leakage_area_m2) * ds;
        let r = regularised_sqrt(p, q.transition_pressure_pa);
        let dr = regularised_sqrt_slope(p, q.transition_pressure_pa);
        Ok((self.gain * area * r, self.gain * (d_area * r + area * dr)))
    }

    /// Continuous-mode flow to the tank [m³/s] (see [`ReliefValve::flow_and_slope`]).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a non-finite pressure.
    pub fn flow_m3_per_s(&self, gauge_pressure_pa: f64) -> Result<f64, EvalError> {
        self.flow_and_slope(gauge_pressure_pa).map(|(q, _)| q)
    }

    /// Rated flow: the continuous-mode flow when fully open at $p_{set} + \Delta p_{reg}$
    /// [m³/s]. Size $A_{max}$ so that it exceeds the largest pump flow.
    pub fn rated_flow_m3_per_s(&self) -> f64 {
        let p = self.params.set_gauge_pressure_pa + self.params.regulation_range_pa;
        self.gain
            * self.params.max_area_m2
            * regularised_sqrt(p, self.params.transition_pressure_pa)
    }

    /// Ideal-mode bypass flow [m³/s]: `surplus_inflow_m3_per_s` (pump flow minus the muscle
    /// draw) when bypassing and positive, else 0.
    pub fn ideal_bypass_flow_m3_per_s(
        &self,
        state: ReliefState,
        surplus_inflow_m3_per_s: f64,
    ) -> f64 {
        match state {
            ReliefState::Bypassing => surplus_inflow_m3_per_s.max(0.0),
            ReliefState::Closed => 0.0,
        }
    }

    /// Ideal-mode power thrown away by the bypass $p_{set}\,Q_{bypass}$ \[W\].
    pub fn ideal_bypass_power_w(&self, state: ReliefState, surplus_inflow_m3_per_s: f64) -> f64 {
        self.params.set_gauge_pressure_pa
            * self.ideal_bypass_flow_m3_per_s(state, surplus_inflow_m3_per_s)
    }

    /// Ideal-mode guard: $p_{set} - p$ when closed (zero at the set pressure), the surplus flow
    /// when bypassing (zero when the muscles start drawing more than the pump delivers). Units:
    /// Pa when closed, m³/s when bypassing; only its sign and zero crossing matter.
    pub fn ideal_guard(
        &self,
        state: ReliefState,
        gauge_pressure_pa: f64,
        surplus_inflow_m3_per_s: f64,
    ) -> f64 {
        match state {
            ReliefState::Closed => self.params.set_gauge_pressure_pa - gauge_pressure_pa,
            ReliefState::Bypassing => surplus_inflow_m3_per_s,
        }
    }

    /// Ideal-mode transition at (or after) a guard event: opens when $p \ge p_{set}$ with a
    /// positive surplus, closes when the surplus is $\le 0$; otherwise keeps `state`.
    pub fn ideal_next_state(
        &self,
        state: ReliefState,
        gauge_pressure_pa: f64,
        surplus_inflow_m3_per_s: f64,
    ) -> ReliefState {
        match state {
            ReliefState::Closed
                if gauge_pressure_pa >= self.params.set_gauge_pressure_pa
                    && surplus_inflow_m3_per_s > 0.0 =>
            {
                ReliefState::Bypassing
            }
            ReliefState::Bypassing if surplus_inflow_m3_per_s <= 0.0 => ReliefState::Closed,
            s => s,
        }
    }
}

/// Inputs: `[inlet_gauge_pressure]`.
pub const RELIEF_INPUTS: &[Signal] = &[Signal::new("inlet_gauge_pressure", "Pa")];
/// Outputs: `[relief_flow]` (to the tank).
pub const RELIEF_OUTPUTS: &[Signal] = &[Signal::new("relief_flow", "m^3/s")];

impl Subsystem for ReliefValve {
    fn name(&self) -> &'static str {
        NAME
    }
    fn states(&self) -> &'static [Signal] {
        &[]
    }
    fn inputs(&self) -> &'static [Signal] {
        RELIEF_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        RELIEF_OUTPUTS
    }
    fn initial_state(&self, _x0: &mut [f64]) {}
    fn eval_outputs(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        y: &mut [f64],
    ) -> Result<(), EvalError> {
        y[0] = self.flow_m3_per_s(u[0])?;
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        _dxdt: &mut [f64],
    ) -> Result<(), EvalError> {
        finite(NAME, "gauge_pressure_pa", u[0]).map(|_| ())
    }
    fn jacobian(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        jac: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        let (_, slope) = self.flow_and_slope(u[0])?;
        jac.dg_du(0, 0, slope);
        Ok(())
    }
}

/// Loss channel of [`ReliefValve`]: `relief_loss` $p\,Q_r$ (throttled to the tank), in W.
pub const RELIEF_CHANNELS: &[PowerChannel] = &[PowerChannel::loss("relief_loss")];

impl EnergyAccounting for ReliefValve {
    /// The valve stores nothing.
    fn stored_energy_j(&self, _x: &[f64]) -> f64 {
        0.0
    }
    /// [`RELIEF_CHANNELS`].
    fn power_channels(&self) -> &'static [PowerChannel] {
        RELIEF_CHANNELS
    }
    /// Input: hydraulic power $p\,Q_r$ from the inlet, all dissipated (throttled to the tank).
    fn power_flows(
        &self,
        _t_s: f64,
        _x: &[f64],
        u: &[f64],
        channels: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        let p = self.flow_m3_per_s(u[0])? * u[0];
        channels[0] = p;
        Ok(PowerFlows {
            input_w: p,
            output_w: 0.0,
            dissipated_w: p,
        })
    }
}
