//! Hydraulic components of a FAM electrohydraulic supply (dissertation eqs. 16–19, 22).
//!
//! Working fluid: water, incompressible ([`Fluid`], density a parameter). Pressures are
//! **gauge** (0 = tank/atmosphere) everywhere except inside the gas law, which uses absolute
//! pressure. SI units throughout; the pump displacement is per revolution (m³/rev), so the flow
//! is $D\omega/2\pi$.
//!
//! # Components and equations
//!
//! - [`Pump`], fixed displacement: $Q_p = D\omega/2\pi$, $\tau_p = \Delta p\,D/2\pi$ (eq. 22),
//!   optional volumetric and mechanical efficiencies (default 1, ideal as in the dissertation;
//!   smooth four-quadrant form documented on [`Pump`]).
//! - [`Accumulator`], gas-charged (eq. 17): $p_{abs} V_g^n = p_{abs,i} V_{g,i}^n$, $n = 1$
//!   (isothermal, default) or polytropic; $\dot V_g = -Q_{in}$. **Gauge vs absolute:** the
//!   dissertation's $P_{acc,i} = 689$ kPa (100 psi) is read as a *gauge* pressure (it is the FAM
//!   operating pressure, and FAM force laws use gauge pressure) and the gas law is written in
//!   absolute pressure, $p_{abs} = p_g + p_{atm}$ with $p_{atm} = 101\,325$ Pa. Setting
//!   `atmospheric_pressure_pa = 0` reproduces the literal eq. 17, $P_{acc} = P_{acc,i}
//!   V_{g,i}/V_g$ on gauge numbers (`data/params/table3_supply_literal_eq17.json`). Empty (no
//!   liquid) and full (gas at its minimum volume) are guard functions with a documented hard
//!   stop. Stored energy: the compression work of the gas minus the work against the
//!   atmosphere.
//! - [`ReliefValve`]: continuous characteristic (set pressure + regulation range, opening area
//!   linear in pressure, orifice flow to the tank, as Simscape's Pressure Relief Valve) or an
//!   ideal limit (pressure held exactly, surplus to tank) driven by guards and
//!   [`ReliefState`].
//! - [`SupplyLine`]: Bernoulli transmission (eq. 18)
//!   $P_{app} = P_{acc} + \frac\rho2[((Q_p - Q_m)/A_{acc})^2 - (Q_m/A_{m,inlet})^2] - \rho g h_l$
//!   and pipe loss (eq. 19) $h_l = k_{fl} v^2/2g$, $v = Q_m/A_{m,inlet}$; loss power for the
//!   ledger.
//! - [`ValvePosition`], instantaneous on/off valve (closed, connect to supply, vent to tank):
//!   [`muscle_gauge_pressure_pa`], [`route_muscle_flow`].
//! - [`Orifice`], throttle valve $Q = C_d A \sqrt{2\Delta p/\rho}$ with the $C^\infty$
//!   regularised root [`regularised_sqrt`] (finite slope $1/\sqrt{\Delta p_t}$ at 0);
//!   dissipated power $Q\,\Delta p$.
//! - [`VariablePump`] and [`PressureCompensator`]: the pump with a commanded displacement
//!   fraction and the pressure-compensator command (Kim & Bryant 2024; `variable_pump` module).
//! - [`PressureSwitch`], intermittent pumping: motor on at $p \le P_{low}$, off at
//!   $p \ge P_{high}$, as a [`MotorSwitch`] mode plus guard functions.
//!
//! **Events.** Every guard function of this crate (accumulator empty/full, ideal relief,
//! pressure switch) is positive while its mode is valid and falls through zero at the event (a
//! falling crossing); the modes ([`MotorSwitch`], [`ReliefState`], [`ValvePosition`],
//! [`AccumulatorLimit`]) convert to and from `i32` codes (`code`, `from_code`) for an event
//! layer that carries the mode as integers.
//!
//! Static relations are free functions with their derivatives next to them
//! ([`ideal_pump_flow_m3_per_s`], [`polytropic_pressure_pa`] /
//! [`polytropic_pressure_slope_pa_per_m3`], [`regularised_sqrt`] / [`regularised_sqrt_slope`],
//! [`orifice_flow_m3_per_s`], [`relief_opening`], [`inlet_gauge_pressure_pa`],
//! [`line_loss_pressure_pa`]).
//!
//! # Signals ([`Subsystem`](sim_core::Subsystem) implementations)
//!
//! | block (`name`)           | kind   | index | name                   | unit  |
//! |--------------------------|--------|-------|------------------------|-------|
//! | [`Accumulator`] (`accumulator`) | state  | 0 | `gas_volume`       | m^3   |
//! |                          | input  | 0     | `net_inflow`           | m^3/s |
//! |                          | output | 0     | `gauge_pressure`       | Pa    |
//! |                          | output | 1     | `liquid_volume`        | m^3   |
//! | [`Pump`] (`pump`)        | input  | 0     | `shaft_speed`          | rad/s |
//! |                          | input  | 1     | `pressure_rise`        | Pa    |
//! |                          | output | 0     | `flow`                 | m^3/s |
//! |                          | output | 1     | `shaft_torque`         | N*m   |
//! | [`ReliefValve`] (`relief_valve`) | input | 0 | `inlet_gauge_pressure` | Pa |
//! |                          | output | 0     | `relief_flow`          | m^3/s |
//! | [`Orifice`] (`orifice`)  | input  | 0     | `pressure_drop`        | Pa    |
//! |                          | input  | 1     | `opening`              | -     |
//! |                          | output | 0     | `flow`                 | m^3/s |
//!
//! | [`FlowJunction`] (`flow_junction`) | input | 0 | `inflow`       | m^3/s |
//! |                          | input  | 1     | `outflow`              | m^3/s |
//! |                          | output | 0     | `net_inflow`           | m^3/s |
//! | [`MuscleDemand`] (`muscle_demand`) | input | 0 | `accumulator_gauge_pressure` | Pa |
//! |                          | input  | 1     | `pump_flow`            | m^3/s |
//! |                          | input  | 2     | `demand_flow`          | m^3/s |
//! |                          | output | 0     | `flow`                 | m^3/s |
//! |                          | output | 1     | `inlet_gauge_pressure` | Pa    |
//!
//! Wires carry no sign, so flows leaving a node go through a [`FlowJunction`]
//! (`net_inflow = inflow − outflow`); [`MuscleDemand`] is a prescribed muscle flow drawn through
//! the [`SupplyLine`] (line loss dissipated, hydraulic work delivered as its output).
//!
//! The pump, relief valve, orifice, junction and demand have no states (pure feedthrough). All
//! of them implement
//! [`EnergyAccounting`](sim_core::EnergyAccounting): accumulator stored energy, pump shaft power
//! in / hydraulic power out / [`PumpLosses`], relief and orifice throttling losses. Non-finite
//! inputs (and negative gas volumes) give
//! [`EvalError::OutOfDomain`](sim_core::EvalError::OutOfDomain), never NaN.
//!
//! # Assumptions
//!
//! Incompressible water, no line compliance or fluid inertia, no temperature change of the gas
//! beyond the polytropic law, relief and muscle valves discharge to a tank at 0 Pa gauge.
//! Vented muscles return fluid to the tank, not to the accumulator. Accumulator size (50 cm³,
//! half gas), $A_{acc}$, $k_{fl}$, the relief range and area, and the switch band are
//! assumptions (reconstruction gap 6; see the `source` note of each parameter file).
//!
//! # Parameter files
//!
//! `data/params/table3_supply.json` has the workspace layout
//! `{"source": "<provenance note>", "params": { …SupplyParams… }}` ([`sim_core::ParamFile`]),
//! where `params` has one object per component: `fluid`, `pump`, `accumulator`, `relief`,
//! `line`, `pressure_switch`. Unknown fields at any level are a
//! [`ParamError::Parse`](sim_core::ParamError::Parse).
//!
//! # Example
//!
//! ```
//! use hydraulics::Supply;
//!
//! let json = r#"{
//!   "source": "Table 3 of Chapman (2018) plus assumptions",
//!   "params": {
//!     "fluid": { "density_kg_per_m3": 998.0 },
//!     "pump": { "displacement_m3_per_rev": 2.3e-8 },
//!     "accumulator": {
//!       "total_volume_m3": 5.0e-5, "precharge_gas_volume_m3": 2.5e-5,
//!       "precharge_gauge_pressure_pa": 689.0e3, "min_gas_volume_m3": 2.5e-6
//!     },
//!     "relief": {
//!       "set_gauge_pressure_pa": 689.0e3, "regulation_range_pa": 6.89e3,
//!       "max_area_m2": 1.0e-7, "leakage_area_m2": 0.0,
//!       "discharge_coefficient": 0.7, "transition_pressure_pa": 1.0e3
//!     },
//!     "line": { "accumulator_area_m2": 4.9e-4, "inlet_area_m2": 3.267e-5,
//!               "loss_coefficient": 10.0 },
//!     "pressure_switch": { "low_gauge_pressure_pa": 620.1e3, "high_gauge_pressure_pa": 689.0e3 }
//!   }
//! }"#;
//! let supply = Supply::from_json(json)?;
//! // Pump torque at 689 kPa (eq. 22): 2.52e-3 N·m; flow at 453 rad/s: 1.66 cm³/s.
//! let pt = supply.pump().evaluate(453.0, 689.0e3)?;
//! assert!((pt.torque_n_m - 2.522e-3).abs() < 1e-6);
//! assert!((pt.flow_m3_per_s - 1.658e-6).abs() < 1e-9);
//! // Delivering 7.4 cm³ from 25 cm³ of gas at 689 kPa gauge (isothermal, absolute law).
//! let p = supply.accumulator().gauge_pressure_pa(2.5e-5 + 7.4e-6)?;
//! assert!((p - ((689.0e3 + 101_325.0) * 25.0 / 32.4 - 101_325.0)).abs() < 1e-6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(rustdoc::broken_intra_doc_links)]

mod accumulator;
mod check;
mod fluid;
mod junction;
mod line;
mod orifice;
mod pump;
mod relief;
mod supply;
mod switch;
mod valve;
mod variable_pump;

pub use accumulator::{
    ACCUMULATOR_INPUTS, ACCUMULATOR_OUTPUTS, ACCUMULATOR_STATES, Accumulator, AccumulatorLimit,
    AccumulatorParams, polytropic_compression_work_j, polytropic_pressure_pa,
    polytropic_pressure_slope_pa_per_m3,
};
pub use fluid::{Fluid, FluidParams};
pub use junction::{
    DEMAND_CHANNELS, DEMAND_INPUTS, DEMAND_OUTPUTS, FlowJunction, JUNCTION_INPUTS,
    JUNCTION_OUTPUTS, MuscleDemand,
};
pub use line::{
    LinePoint, SupplyLine, SupplyLineParams, inlet_gauge_pressure_pa, line_loss_pressure_pa,
};
pub use orifice::{
    ORIFICE_CHANNELS, ORIFICE_INPUTS, ORIFICE_OUTPUTS, Orifice, OrificeParams,
    orifice_flow_m3_per_s, regularised_sqrt, regularised_sqrt_slope,
};
pub use pump::{
    PUMP_INPUTS, PUMP_LOSS_CHANNELS, PUMP_OUTPUTS, Pump, PumpLosses, PumpParams, PumpPoint,
    ideal_pump_flow_m3_per_s, ideal_pump_torque_n_m,
};
pub use relief::{
    RELIEF_CHANNELS, RELIEF_INPUTS, RELIEF_OUTPUTS, ReliefState, ReliefValve, ReliefValveParams,
    relief_opening,
};
pub use supply::{Supply, SupplyParams};
pub use switch::{MotorSwitch, PressureSwitch, PressureSwitchParams};
pub use valve::{ValveFlows, ValvePosition, muscle_gauge_pressure_pa, route_muscle_flow};
pub use variable_pump::{
    COMPENSATOR_INPUTS, COMPENSATOR_OUTPUTS, PressureCompensator, PressureCompensatorParams,
    VARIABLE_PUMP_INPUTS, VARIABLE_PUMP_OUTPUTS, VariablePump,
};
