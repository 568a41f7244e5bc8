//! Supply line from the accumulator to the muscle inlet: Bernoulli transmission (eq. 18) and
//! pipe loss (eq. 19).

use crate::check::finite;
use crate::fluid::Fluid;
use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{EvalError, ParamError, validate};

const NAME: &str = "supply_line";

/// Parameters of the supply line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupplyLineParams {
    /// Accumulator cross-section $A_{acc}$ \[m²\] (assumed: π·(12.5 mm)² = 4.9e-4 m²).
    pub accumulator_area_m2: f64,
    /// Muscle inlet cross-section $A_{m,inlet}$ \[m²\] (the FAM's initial section π r0²; Table 3:
    /// 3.267e-5 m²).
    pub inlet_area_m2: f64,
    /// Lumped loss coefficient of fittings and piping $k_{fl}$ [-] (assumed: 10).
    pub loss_coefficient: f64,
}

/// Inlet pressure and its partial derivatives at one operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinePoint {
    /// Gauge pressure at the muscle inlet $P_{app}$ \[Pa\].
    pub inlet_gauge_pressure_pa: f64,
    /// Pressure lost to friction $\rho g h_l$ \[Pa\] (same sign as the muscle flow).
    pub loss_pressure_pa: f64,
    /// Power dissipated in the line $\rho g h_l\,Q_m \ge 0$ \[W\].
    pub loss_power_w: f64,
    /// $\partial P_{app}/\partial P_{acc}$ [-] (1).
    pub d_accumulator_pressure: f64,
    /// $\partial P_{app}/\partial Q_p$ [Pa·s/m³].
    pub d_pump_flow: f64,
    /// $\partial P_{app}/\partial Q_m$ [Pa·s/m³].
    pub d_muscle_flow: f64,
}

/// Pipe-loss pressure (eq. 19, $\rho g h_l$ with $h_l = k_{fl} v^2/2g$) \[Pa\]:
/// $$\Delta p_l = k_{fl}\,\frac{\rho}{2}\,v\,|v|,\qquad v = Q_m / A_{m,inlet}$$
/// written with $v|v|$ so the loss opposes the flow in both directions. Slope
/// $\partial\Delta p_l/\partial Q_m = k_{fl}\,\rho\,|v| / A_{m,inlet}$.
pub fn line_loss_pressure_pa(
    loss_coefficient: f64,
    density_kg_per_m3: f64,
    inlet_area_m2: f64,
    muscle_flow_m3_per_s: f64,
) -> f64 {
    let v = muscle_flow_m3_per_s / inlet_area_m2;
    loss_coefficient * 0.5 * density_kg_per_m3 * v * v.abs()
}

/// Inlet gauge pressure (eqs. 18–19) \[Pa\]:
/// $$P_{app} = P_{acc} + \frac{\rho}{2}\left[\left(\frac{Q_p - Q_m}{A_{acc}}\right)^2 -
///   \left(\frac{Q_m}{A_{m,inlet}}\right)^2\right] - k_{fl}\frac{\rho}{2} v|v|$$
/// `accumulator_gauge_pressure_pa` $P_{acc}$, `pump_flow_m3_per_s` $Q_p$ (into the
/// accumulator), `muscle_flow_m3_per_s` $Q_m$ (out to the muscle).
pub fn inlet_gauge_pressure_pa(
    params: &SupplyLineParams,
    density_kg_per_m3: f64,
    accumulator_gauge_pressure_pa: f64,
    pump_flow_m3_per_s: f64,
    muscle_flow_m3_per_s: f64,
) -> f64 {
    let v_acc = (pump_flow_m3_per_s - muscle_flow_m3_per_s) / params.accumulator_area_m2;
    let v_in = muscle_flow_m3_per_s / params.inlet_area_m2;
    accumulator_gauge_pressure_pa + 0.5 * density_kg_per_m3 * (v_acc * v_acc - v_in * v_in)
        - line_loss_pressure_pa(
            params.loss_coefficient,
            density_kg_per_m3,
            params.inlet_area_m2,
            muscle_flow_m3_per_s,
        )
}

/// A validated supply line. Build it with [`SupplyLine::new`].
///
/// The Bernoulli terms are reversible (kinetic) and are not counted as losses; only the
/// $k_{fl}$ term dissipates ([`LinePoint::loss_power_w`], for the energy ledger). For the
/// Table 3 muscle they are below 1 % of $P_{acc}$ (dissertation claim), so a coupled model may
/// drop them; $P_{app}$ depends on $Q_m$, which depends on the muscle velocity, so keeping them
/// makes an algebraic loop (one fixed-point pass is enough).
#[derive(Debug, Clone, PartialEq)]
pub struct SupplyLine {
    params: SupplyLineParams,
    density_kg_per_m3: f64,
}

impl SupplyLine {
    /// Validates the line for `fluid`.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] naming the field (areas finite and `> 0`, loss coefficient
    /// finite and `≥ 0`).
    pub fn new(params: SupplyLineParams, fluid: &Fluid) -> Result<SupplyLine, ParamError> {
        validate::within(
            "accumulator_area_m2",
            params.accumulator_area_m2,
            limits::AREA_M2,
        )?;
        validate::within("inlet_area_m2", params.inlet_area_m2, limits::AREA_M2)?;
        validate::up_to(
            "loss_coefficient",
            params.loss_coefficient,
            limits::LOSS_COEFFICIENT,
        )?;
        Ok(SupplyLine {
            params,
            density_kg_per_m3: fluid.density_kg_per_m3(),
        })
    }

    /// The validated parameters.
    pub fn params(&self) -> &SupplyLineParams {
        &self.params
    }

    /// Inlet pressure, loss and partials at accumulator pressure $P_{acc}$, pump flow $Q_p$ and
    /// muscle flow $Q_m$.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a non-finite input.
    pub fn evaluate(
        &self,
        accumulator_gauge_pressure_pa: f64,
        pump_flow_m3_per_s: f64,
        muscle_flow_m3_per_s: f64,
    ) -> Result<LinePoint, EvalError> {
        let p_acc = finite(
            NAME,
            "accumulator_gauge_pressure_pa",
            accumulator_gauge_pressure_pa,
        )?;
        let q_p = finite(NAME, "pump_flow_m3_per_s", pump_flow_m3_per_s)?;
        let q_m = finite(NAME, "muscle_flow_m3_per_s", muscle_flow_m3_per_s)?;
        let p = &self.params;
        let rho = self.density_kg_per_m3;
        let loss = line_loss_pressure_pa(p.loss_coefficient, rho, p.inlet_area_m2, q_m);
        let a_acc2 = p.accumulator_area_m2 * p.accumulator_area_m2;
        let a_in2 = p.inlet_area_m2 * p.inlet_area_m2;
        let d_loss = p.loss_coefficient * rho * (q_m / p.inlet_area_m2).abs() / p.inlet_area_m2;
        Ok(LinePoint {
            inlet_gauge_pressure_pa: inlet_gauge_pressure_pa(p, rho, p_acc, q_p, q_m),
            loss_pressure_pa: loss,
            loss_power_w: loss * q_m,
            d_accumulator_pressure: 1.0,
            d_pump_flow: rho * (q_p - q_m) / a_acc2,
            d_muscle_flow: -rho * (q_p - q_m) / a_acc2 - rho * q_m / a_in2 - d_loss,
        })
    }

    /// Line loss power $\rho g h_l\,Q_m$ \[W\] at muscle flow $Q_m$ (for the energy ledger).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a non-finite flow.
    pub fn loss_power_w(&self, muscle_flow_m3_per_s: f64) -> Result<f64, EvalError> {
        let q_m = finite(NAME, "muscle_flow_m3_per_s", muscle_flow_m3_per_s)?;
        let p = &self.params;
        Ok(line_loss_pressure_pa(
            p.loss_coefficient,
            self.density_kg_per_m3,
            p.inlet_area_m2,
            q_m,
        ) * q_m)
    }
}
