//! Gas-charged accumulator (dissertation eq. 17), with defined empty and full limits.

use crate::check::{finite, non_negative};
use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{
    EnergyAccounting, EvalError, JacobianSink, ParamError, PowerFlows, Signal, Subsystem, validate,
};

const NAME: &str = "accumulator";

fn isothermal() -> f64 {
    1.0
}
fn standard_atmosphere() -> f64 {
    101_325.0
}

/// Parameters of a gas-charged accumulator.
///
/// Pressures are **gauge** (relative to the tank/atmosphere, as the FAM force laws use); the gas
/// law is written in **absolute** pressure $p_{abs} = p_g + p_{atm}$. Setting
/// `atmospheric_pressure_pa` to 0 applies the gas law to the gauge numbers, which is the literal
/// form of the dissertation's eq. 17, $P_{acc} = P_{acc,i} V_{g,i}/V_g$ with
/// $P_{acc,i} = 689$ kPa.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AccumulatorParams {
    /// Total internal volume $V_{acc}$ (gas + liquid) \[m³\].
    pub total_volume_m3: f64,
    /// Gas volume at the charge point $V_{g,i}$ \[m³\] in (min gas volume, total volume]; also
    /// the initial state (Table 3: 50 % of the total volume). With
    /// `precharge_gas_volume_m3 = total_volume_m3` this is Simscape's "precharge pressure".
    pub precharge_gas_volume_m3: f64,
    /// Gauge gas pressure at the charge point $P_{acc,i}$ \[Pa\] (Table 3: the 689 kPa operating
    /// pressure).
    pub precharge_gauge_pressure_pa: f64,
    /// Smallest gas volume $V_{g,min}$ \[m³\], the hard stop when the accumulator is full of
    /// liquid (an ideal gas cannot be compressed to zero volume).
    pub min_gas_volume_m3: f64,
    /// Polytropic exponent $n$ [-] in [1, 1.7] of $p_{abs} V_g^n = $ const (default: 1,
    /// isothermal as in the dissertation; 1.4 is adiabatic nitrogen or air).
    #[serde(default = "isothermal")]
    pub polytropic_exponent: f64,
    /// Ambient (tank) absolute pressure $p_{atm}$ \[Pa\] (default: 101 325; 0 gives the literal
    /// gauge form of eq. 17).
    #[serde(default = "standard_atmosphere")]
    pub atmospheric_pressure_pa: f64,
}

/// Absolute gas pressure of a polytropic ideal gas (eq. 17 for $n = 1$) \[Pa\]:
/// $$p(V) = p_i \left(\frac{V_i}{V}\right)^n$$
/// `reference_absolute_pressure_pa` $p_i > 0$ at `reference_volume_m3` $V_i > 0$;
/// `gas_volume_m3` $V > 0$.
pub fn polytropic_pressure_pa(
    reference_absolute_pressure_pa: f64,
    reference_volume_m3: f64,
    exponent: f64,
    gas_volume_m3: f64,
) -> f64 {
    reference_absolute_pressure_pa * (reference_volume_m3 / gas_volume_m3).powf(exponent)
}

/// $\partial p/\partial V = -n\,p(V)/V$ [Pa/m³], same arguments as [`polytropic_pressure_pa`].
pub fn polytropic_pressure_slope_pa_per_m3(
    reference_absolute_pressure_pa: f64,
    reference_volume_m3: f64,
    exponent: f64,
    gas_volume_m3: f64,
) -> f64 {
    -exponent
        * polytropic_pressure_pa(
            reference_absolute_pressure_pa,
            reference_volume_m3,
            exponent,
            gas_volume_m3,
        )
        / gas_volume_m3
}

/// Work done **on** the gas compressing it from `from_volume_m3` to `to_volume_m3` \[J\]:
/// $$W = -\int_{V_a}^{V_b} p\,dV = \begin{cases} p_i V_i \ln(V_a/V_b) & n = 1 \\
///   \dfrac{p_i V_i^n}{n-1}\left(V_b^{1-n} - V_a^{1-n}\right) & n \ne 1 \end{cases}$$
/// (the $n \ne 1$ branch is evaluated with `exp_m1` so it stays accurate as $n \to 1$).
/// Positive when $V_b < V_a$.
pub fn polytropic_compression_work_j(
    reference_absolute_pressure_pa: f64,
    reference_volume_m3: f64,
    exponent: f64,
    from_volume_m3: f64,
    to_volume_m3: f64,
) -> f64 {
    let c = reference_absolute_pressure_pa * reference_volume_m3.powf(exponent);
    let ln_ratio = (from_volume_m3 / to_volume_m3).ln();
    if exponent == 1.0 {
        c * ln_ratio
    } else {
        // V_b^{1-n} − V_a^{1-n} = V_a^{1-n} (exp((n−1) ln(V_a/V_b)) − 1)
        let k = exponent - 1.0;
        c * from_volume_m3.powf(-k) * (k * ln_ratio).exp_m1() / k
    }
}

/// Which limit, if any, the gas volume has reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AccumulatorLimit {
    /// Strictly between the limits.
    Normal,
    /// No liquid left ($V_g \ge V_{acc}$): it cannot deliver more.
    Empty,
    /// Gas at its minimum volume ($V_g \le V_{g,min}$): it cannot accept more.
    Full,
}

impl AccumulatorLimit {
    /// Integer code of the mode for an event layer that carries modes as `i32` (`hybrid-ode`):
    /// Normal = 0, Empty = 1, Full = 2.
    pub const fn code(self) -> i32 {
        match self {
            AccumulatorLimit::Normal => 0,
            AccumulatorLimit::Empty => 1,
            AccumulatorLimit::Full => 2,
        }
    }

    /// The mode with integer code `code` (see [`AccumulatorLimit::code`]), `None` for an unknown code.
    pub const fn from_code(code: i32) -> Option<AccumulatorLimit> {
        match code {
            0 => Some(AccumulatorLimit::Normal),
            1 => Some(AccumulatorLimit::Empty),
            2 => Some(AccumulatorLimit::Full),
            _ => None,
        }
    }
}

/// A validated gas-charged accumulator. Build it with [`Accumulator::new`].
///
/// State: the gas volume $V_g$. Input: the net liquid inflow $Q_{in}$ (pump in, minus muscles and
/// relief out). $\dot V_g = -Q_{in}$ (water is incompressible), and
/// $p_g = p_{abs}(V_g) - p_{atm}$.
///
/// **Limits.** The guard functions [`Accumulator::empty_guard_m3`] $= V_{acc} - V_g$ and
/// [`Accumulator::full_guard_m3`] $= V_g - V_{g,min}$ are positive inside and cross zero
/// (downwards) when the accumulator runs empty of liquid or full. Beyond a limit the behaviour
/// is a hard stop, defined and documented rather than NaN:
/// - the flow that would push the state further out is refused: $\dot V_g = 0$ when
///   $V_g \ge V_{acc}$ and $Q_{in} < 0$, or when $V_g \le V_{g,min}$ and $Q_{in} > 0$ (flow back
///   inside is always accepted);
/// - the pressure is evaluated at the gas volume clamped to $[V_{g,min}, V_{acc}]$, so an
///   integrator overshooting a limit sees the limit pressure (continuous, zero slope outside).
///
/// The refused flow must be handled by the network (the event layer stops at the guard and
/// switches the muscle valve or the pump). Gas volumes below 0 or non-finite are
/// [`EvalError::OutOfDomain`].
#[derive(Debug, Clone, PartialEq)]
pub struct Accumulator {
    params: AccumulatorParams,
    /// Absolute pressure at the charge point \[Pa\].
    p_abs_i: f64,
}

impl Accumulator {
    /// Validates the accumulator.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] naming the field (volumes `> 0`, precharge gas volume in
    /// `(0, total]`, minimum gas volume in `(0, precharge gas volume)`, exponent in [1, 1.7],
    /// atmospheric pressure `≥ 0`, all finite); [`ParamError::Inconsistent`] naming
    /// `precharge_gauge_pressure_pa` when the absolute charge pressure is not positive.
    pub fn new(params: AccumulatorParams) -> Result<Accumulator, ParamError> {
        let v_tot = validate::within("total_volume_m3", params.total_volume_m3, limits::VOLUME_M3)?;
        let v_i = validate::within(
            "precharge_gas_volume_m3",
            params.precharge_gas_volume_m3,
            limits::VOLUME_M3,
        )?;
        validate::in_closed("precharge_gas_volume_m3", v_i, 0.0, v_tot)?;
        validate::within(
            "min_gas_volume_m3",
            params.min_gas_volume_m3,
            limits::VOLUME_M3,
        )?;
        validate::in_open("min_gas_volume_m3", params.min_gas_volume_m3, 0.0, v_i)?;
        let p_g = validate::within(
            "precharge_gauge_pressure_pa",
            params.precharge_gauge_pressure_pa,
            limits::GAUGE_PRESSURE_PA,
        )?;
        validate::in_closed("polytropic_exponent", params.polytropic_exponent, 1.0, 1.7)?;
        let p_atm = validate::within(
            "atmospheric_pressure_pa",
            params.atmospheric_pressure_pa,
            limits::ATMOSPHERIC_PRESSURE_PA,
        )?;
        let p_abs_i = p_g + p_atm;
        if p_abs_i <= 0.0 {
            return Err(ParamError::Inconsistent {
                name: "precharge_gauge_pressure_pa",
                value: p_g,
                reason: format!(
                    "the absolute charge pressure p_g + p_atm = {p_abs_i} Pa must be positive \
                     (atmospheric_pressure_pa = {p_atm})"
                ),
            });
        }
        Ok(Accumulator { params, p_abs_i })
    }

    /// The validated parameters.
    pub fn params(&self) -> &AccumulatorParams {
        &self.params
    }

    fn clamp(&self, gas_volume_m3: f64) -> f64 {
        gas_volume_m3.clamp(self.params.min_gas_volume_m3, self.params.total_volume_m3)
    }

    fn check(&self, gas_volume_m3: f64) -> Result<f64, EvalError> {
        non_negative(NAME, "gas_volume_m3", gas_volume_m3)
    }

    /// Absolute gas pressure at gas volume `gas_volume_m3` (clamped to the limits) \[Pa\].
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a negative or non-finite gas volume.
    pub fn absolute_pressure_pa(&self, gas_volume_m3: f64) -> Result<f64, EvalError> {
        let v = self.clamp(self.check(gas_volume_m3)?);
        Ok(polytropic_pressure_pa(
            self.p_abs_i,
            self.params.precharge_gas_volume_m3,
            self.params.polytropic_exponent,
            v,
        ))
    }

    /// Gauge pressure $P_{acc}$ at gas volume `gas_volume_m3` (clamped to the limits) \[Pa\].
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a negative or non-finite gas volume.
    pub fn gauge_pressure_pa(&self, gas_volume_m3: f64) -> Result<f64, EvalError> {
        Ok(self.absolute_pressure_pa(gas_volume_m3)? - self.params.atmospheric_pressure_pa)
    }

    /// $\partial P_{acc}/\partial V_g$ [Pa/m³]; 0 outside the limits (clamped pressure).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a negative or non-finite gas volume.
    pub fn pressure_slope_pa_per_m3(&self, gas_volume_m3: f64) -> Result<f64, EvalError> {
        let v = self.check(gas_volume_m3)?;
        if v < self.params.min_gas_volume_m3 || v > self.params.total_volume_m3 {
            return Ok(0.0);
        }
        Ok(polytropic_pressure_slope_pa_per_m3(
            self.p_abs_i,
            self.params.precharge_gas_volume_m3,
            self.params.polytropic_exponent,
            v,
        ))
    }

    /// Gas volume at which the gauge pressure equals `gauge_pressure_pa` \[m³\] (the inverse of
    /// [`Accumulator::gauge_pressure_pa`] inside the limits, not clamped).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] when the absolute pressure would not be positive.
    pub fn gas_volume_at_m3(&self, gauge_pressure_pa: f64) -> Result<f64, EvalError> {
        let p = finite(NAME, "gauge_pressure_pa", gauge_pressure_pa)?;
        let p_abs = p + self.params.atmospheric_pressure_pa;
        if p_abs <= 0.0 {
            return Err(EvalError::OutOfDomain {
                subsystem: NAME,
                quantity: "gauge_pressure_pa",
                value: p,
                range: sim_core::Range {
                    min: sim_core::Bound::Exclusive(-self.params.atmospheric_pressure_pa),
                    max: sim_core::Bound::Unbounded,
                },
            });
        }
        Ok(self.params.precharge_gas_volume_m3
            * (self.p_abs_i / p_abs).powf(1.0 / self.params.polytropic_exponent))
    }

    /// Liquid volume $V_{acc} - V_g$ \[m³\] (negative past the empty limit).
    pub fn liquid_volume_m3(&self, gas_volume_m3: f64) -> f64 {
        self.params.total_volume_m3 - gas_volume_m3
    }

    /// Guard of the empty limit, $V_{acc} - V_g$ \[m³\]: zero when no liquid is left.
    pub fn empty_guard_m3(&self, gas_volume_m3: f64) -> f64 {
        self.params.total_volume_m3 - gas_volume_m3
    }

    /// Guard of the full limit, $V_g - V_{g,min}$ \[m³\]: zero when the gas is at its minimum.
    pub fn full_guard_m3(&self, gas_volume_m3: f64) -> f64 {
        gas_volume_m3 - self.params.min_gas_volume_m3
    }

    /// The limit the gas volume is at or beyond.
    pub fn limit(&self, gas_volume_m3: f64) -> AccumulatorLimit {
        if gas_volume_m3 >= self.params.total_volume_m3 {
            AccumulatorLimit::Empty
        } else if gas_volume_m3 <= self.params.min_gas_volume_m3 {
            AccumulatorLimit::Full
        } else {
            AccumulatorLimit::Normal
        }
    }

    /// The inflow the accumulator accepts at this state: `net_inflow_m3_per_s`, or 0 where the
    /// hard stop refuses it (see the type's docs).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a negative or non-finite gas volume or a non-finite flow.
    pub fn accepted_inflow_m3_per_s(
        &self,
        gas_volume_m3: f64,
        net_inflow_m3_per_s: f64,
    ) -> Result<f64, EvalError> {
        let v = self.check(gas_volume_m3)?;
        let q = finite(NAME, "net_inflow_m3_per_s", net_inflow_m3_per_s)?;
        let blocked = match self.limit(v) {
            AccumulatorLimit::Empty => q < 0.0,
            AccumulatorLimit::Full => q > 0.0,
            AccumulatorLimit::Normal => false,
        };
        Ok(if blocked { 0.0 } else { q })
    }

    /// Energy stored \[J\]: the gauge-pressure work done by the liquid since the accumulator was
    /// empty of liquid, $E(V_g) = \int_{V_g}^{V_{acc}} (p_{abs} - p_{atm})\,dV$, i.e. the
    /// polytropic compression work of the gas ([`polytropic_compression_work_j`]) minus the work
    /// done against the atmosphere. Outside the limits it continues linearly with the clamped
    /// pressure, so $\dot E = P_{acc}\,\dot V_{liquid}$ holds everywhere.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a non-finite gas volume (the linear continuation makes
    /// it defined even for a negative one).
    pub fn stored_energy_at_j(&self, gas_volume_m3: f64) -> Result<f64, EvalError> {
        let v = finite(NAME, "gas_volume_m3", gas_volume_m3)?;
        let vc = self.clamp(v);
        let p = &self.params;
        let work = polytropic_compression_work_j(
            self.p_abs_i,
            p.precharge_gas_volume_m3,
            p.polytropic_exponent,
            p.total_volume_m3,
            vc,
        ) - p.atmospheric_pressure_pa * (p.total_volume_m3 - vc);
        Ok(work + self.gauge_pressure_pa(vc)? * (vc - v))
    }
}

/// States: `[gas_volume]`.
pub const ACCUMULATOR_STATES: &[Signal] = &[Signal::new("gas_volume", "m^3")];
/// Inputs: `[net_inflow]` (liquid into the accumulator).
pub const ACCUMULATOR_INPUTS: &[Signal] = &[Signal::new("net_inflow", "m^3/s")];
/// Outputs: `[gauge_pressure, liquid_volume]`.
pub const ACCUMULATOR_OUTPUTS: &[Signal] = &[
    Signal::new("gauge_pressure", "Pa"),
    Signal::new("liquid_volume", "m^3"),
];

impl Subsystem for Accumulator {
    fn name(&self) -> &'static str {
        NAME
    }
    fn states(&self) -> &'static [Signal] {
        ACCUMULATOR_STATES
    }
    fn inputs(&self) -> &'static [Signal] {
        ACCUMULATOR_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        ACCUMULATOR_OUTPUTS
    }
    /// The charge point $V_{g,i}$ (pressure $P_{acc,i}$).
    fn initial_state(&self, x0: &mut [f64]) {
        x0[0] = self.params.precharge_gas_volume_m3;
    }
    fn eval_outputs(
        &self,
        _t_s: f64,
        x: &[f64],
        _u: &[f64],
        y: &mut [f64],
    ) -> Result<(), EvalError> {
        y[0] = self.gauge_pressure_pa(x[0])?;
        y[1] = self.liquid_volume_m3(x[0]);
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t_s: f64,
        x: &[f64],
        u: &[f64],
        dxdt: &mut [f64],
    ) -> Result<(), EvalError> {
        dxdt[0] = -self.accepted_inflow_m3_per_s(x[0], u[0])?;
        Ok(())
    }
    fn jacobian(
        &self,
        _t_s: f64,
        x: &[f64],
        u: &[f64],
        jac: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        let q = self.accepted_inflow_m3_per_s(x[0], u[0])?;
        // Refused exactly when the accepted flow is 0 for a nonzero request.
        let passes = q != 0.0 || u[0] == 0.0;
        jac.df_dx(0, 0, 0.0);
        jac.df_du(0, 0, if passes { -1.0 } else { 0.0 });
        jac.dg_dx(0, 0, self.pressure_slope_pa_per_m3(x[0])?);
        jac.dg_dx(1, 0, -1.0);
        Ok(())
    }
}

impl EnergyAccounting for Accumulator {
    /// [`Accumulator::stored_energy_at_j`]; only a non-finite gas volume gives NaN here (the
    /// trait has no error channel; the RHS reports that state as out of domain anyway).
    fn stored_energy_j(&self, x: &[f64]) -> f64 {
        self.stored_energy_at_j(x[0]).unwrap_or(f64::NAN)
    }
    /// Charging: input $P_{acc} Q$; discharging: output $-P_{acc} Q$ (with the accepted flow);
    /// nothing is dissipated (the ideal gas is lossless).
    fn power_flows(
        &self,
        _t_s: f64,
        x: &[f64],
        u: &[f64],
        _channels: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        let q = self.accepted_inflow_m3_per_s(x[0], u[0])?;
        let power = self.gauge_pressure_pa(x[0])? * q;
        Ok(PowerFlows {
            input_w: power.max(0.0),
            output_w: (-power).max(0.0),
            dissipated_w: 0.0,
        })
    }
}
