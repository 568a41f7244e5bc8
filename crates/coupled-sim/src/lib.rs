//! Assembly of famsim subsystems into one stiff hybrid ODE, and the dissertation's scenarios.
//!
//! - [`assembly`](AssemblyBuilder): blocks implementing [`sim_core::EnergyAccounting`] wired
//!   output → input by signal name, with unit checks, feedthrough ordering, algebraic-loop
//!   detection and an exact chain-rule Jacobian ([`Assembly`]).
//! - [`Scenario`] and [`Coupled`]: the discrete logic (modes, external inputs, guards, time
//!   events, resets) over an assembly, plus a per-block energy ledger integrated with the
//!   state; [`Coupled`] is the [`hybrid_ode::HybridSystem`] the integrator sees, and
//!   [`simulate`] runs it.
//! - [`scenario`] and [`components`]: the discrete logic as components (mode slots, guards,
//!   external inputs handed out as typed ids, time events as a declared right, by a
//!   [`ScenarioBuilder`](scenario::ScenarioBuilder)), joined into one
//!   [`ComposedScenario`](scenario::ComposedScenario); the reusable ones (accumulator limits,
//!   pressure switch, schedules) in [`components`].
//! - [`supply`]: the electrohydraulic supply scenario (motor, pump, relief, accumulator, line)
//!   with continuous or intermittent pumping and a named energy ledger ([`supply::SupplyModel`]).
//! - [`tracking`]: the Chapter IV scenario, a hanging load tracking a path on a SEMU or an AVR
//!   bundle, continuous, intermittent or variable-displacement pumping, with its ledger,
//!   cycle metrics, bandwidth search and analytic upper limit ([`tracking::TrackingModel`]).
//! - [`robot`]: the Chapter II climbing robot (supply, active pair of muscles on Hoeken legs,
//!   stick–slip friction, stops, the gait rule), its ledger, efficiency and velocity
//!   ([`robot::RobotModel`]).
//!
//! - [`Model`]: the one interface of the supply, robot and tracking models (build from
//!   parameters, run, a self-describing [`Run`]).
//!
//! Subsystems never see each other; wires do (style guide P8).
//!
//! # Example
//!
//! The Table 3 supply (motor, pump, relief, accumulator, line) switched on at 8 V against its
//! charged accumulator, for 0.2 s; every joule drawn is booked as storage or a named loss:
//!
//! ```
//! use coupled_sim::supply::{SupplyModel, SupplyScenarioParams};
//! use coupled_sim::{Model, RunSettings};
//!
//! let motor = r#"{ "source": "Table 3 motor (example)", "params": {
//!     "armature_resistance_ohm": 0.45, "armature_inductance_h": 0.000112,
//!     "torque_constant_n_m_per_a": 0.0171, "back_emf_constant_v_s_per_rad": 0.0171,
//!     "rotor_inertia_kg_m2": 9.45e-7, "viscous_friction_n_m_s_per_rad": 1.23e-6,
//!     "coulomb_friction_torque_n_m": 0.0063606,
//!     "friction_regularisation_speed_rad_per_s": 1.0 } }"#;
//! let supply = r#"{ "source": "Table 3 supply (example)", "params": {
//!     "fluid": { "density_kg_per_m3": 998.0 },
//!     "pump": { "displacement_m3_per_rev": 2.3e-8, "volumetric_efficiency": 1.0,
//!               "mechanical_efficiency": 1.0,
//!               "efficiency_regularisation_speed_rad_per_s": 1.0,
//!               "efficiency_regularisation_pressure_pa": 1000.0 },
//!     "accumulator": { "total_volume_m3": 5e-5, "precharge_gas_volume_m3": 2.5e-5,
//!                      "precharge_gauge_pressure_pa": 689000.0, "min_gas_volume_m3": 2.5e-6,
//!                      "polytropic_exponent": 1.0, "atmospheric_pressure_pa": 101325.0 },
//!     "relief": { "set_gauge_pressure_pa": 689000.0, "regulation_range_pa": 6890.0,
//!                 "max_area_m2": 1e-7, "leakage_area_m2": 0.0, "discharge_coefficient": 0.7,
//!                 "transition_pressure_pa": 1000.0 },
//!     "line": { "accumulator_area_m2": 0.00049, "inlet_area_m2": 3.2674e-5,
//!               "loss_coefficient": 10.0 },
//!     "pressure_switch": { "low_gauge_pressure_pa": 620100.0,
//!                          "high_gauge_pressure_pa": 689000.0 } } }"#;
//!
//! let params = SupplyScenarioParams::from_json(motor, supply, 8.0)?;
//! let model = SupplyModel::build(&params)?;
//! let run = model.simulate(&RunSettings {
//!     t_end_s: 0.2,
//!     output_times_s: vec![0.0, 0.1, 0.2],
//!     rtol: 1e-6,
//! })?;
//!
//! // One row per output time; the ledger's first row is the electrical energy drawn, its
//! // last the residual of the balance.
//! assert_eq!(run.rows.len(), 3);
//! let (_, drawn_j) = run.ledger[0];
//! let (_, residual_j) = run.ledger[run.ledger.len() - 1];
//! assert!(drawn_j > 0.0 && residual_j.abs() < 1e-6 * drawn_j);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(rustdoc::broken_intra_doc_links)]

mod assembly;
pub mod components;
mod hybrid;
pub mod model;
pub mod robot;
pub mod scenario;
pub mod supply;
pub mod tracking;

pub use assembly::{Assembly, AssemblyBuilder, BlockId, BuildError, ExternalId};
pub use hybrid::{
    ChannelEnergy, Coupled, LEDGER_STATES_PER_BLOCK, LOSS_NOISE_RTOL, LedgerEntry, NegativeLoss,
    Scenario, SimError, check_run, simulate,
};
pub use model::{EndTime, Metric, MetricValue, Model, Run, RunSettings, Undefined};
