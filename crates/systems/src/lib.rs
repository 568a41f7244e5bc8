//! Your own FAM system from a file (issue 15): blocks from a documented library, wires between
//! their signals, event logic from components, and a [`SystemModel`] that runs it as any other
//! [`coupled_sim::Model`].
//!
//! - [`definition`]: the system file's serde types ([`SystemDefinition`]: `[[block]]`,
//!   `[[wire]]`, `[[component]]`, `[outputs]`, `[ledger]`).
//! - [`registry`]: the block library, type name → constructor from parameters, with each
//!   type's equation, signals with units and parameters with ranges ([`BLOCK_TYPES`]).
//! - [`components`]: the event-logic library (accumulator limits, pressure switch, constant,
//!   schedule), wired by signal name ([`COMPONENT_TYPES`]).
//! - [`SystemModel`]: the validated, assembled system (named [`SystemError`]s for every
//!   mistake in a file, naming the block or wire by index and text) and its run, with a ledger
//!   per block and per loss channel, and the cycle metrics of a periodic run (`[cycle]`).
//!
//! Library crates parse values, never files: `include`s of parameter files are resolved by the
//! caller (famsim) before the definition reaches [`SystemModel::new`].
//!
//! # Example
//!
//! A motor driving a pump into a gas-charged accumulator (Table 3 numbers), written as a
//! system: three blocks, four wires, the accumulator's limits, a constant 8 V supply and the
//! signals to record.
//!
//! ```
//! use coupled_sim::{Model, RunSettings};
//! use systems::{SystemDefinition, SystemModel};
//!
//! let file = r#"
//! [[block]]
//! name = "motor"
//! type = "dc_motor"
//! params = { armature_resistance_ohm = 0.45, armature_inductance_h = 0.000112,
//!            torque_constant_n_m_per_a = 0.0171, back_emf_constant_v_s_per_rad = 0.0171,
//!            rotor_inertia_kg_m2 = 9.45e-7, viscous_friction_n_m_s_per_rad = 1.23e-6,
//!            coulomb_friction_torque_n_m = 0.0063606,
//!            friction_regularisation_speed_rad_per_s = 1.0 }
//!
//! [[block]]
//! name = "pump"
//! type = "fixed_pump"
//! params = { displacement_m3_per_rev = 2.3e-8, volumetric_efficiency = 1.0,
//!            mechanical_efficiency = 1.0, efficiency_regularisation_speed_rad_per_s = 1.0,
//!            efficiency_regularisation_pressure_pa = 1000.0 }
//!
//! [[block]]
//! name = "accumulator"
//! type = "accumulator"
//! params = { accumulator = { total_volume_m3 = 5e-5, precharge_gas_volume_m3 = 2.5e-5,
//!                            precharge_gauge_pressure_pa = 689000.0,
//!                            min_gas_volume_m3 = 2.5e-6, polytropic_exponent = 1.0,
//!                            atmospheric_pressure_pa = 101325.0 },
//!            initial_gauge_pressure_pa = 300000.0 }
//!
//! [[wire]]
//! from = "motor.shaft_speed"
//! to = "pump.shaft_speed"
//! [[wire]]
//! from = "pump.shaft_torque"
//! to = "motor.load_torque"
//! [[wire]]
//! from = "accumulator.gauge_pressure"
//! to = "pump.pressure_rise"
//! [[wire]]
//! from = "pump.flow"
//! to = "accumulator.net_inflow"
//!
//! [[component]]
//! name = "limits"
//! type = "accumulator_limits"
//! params = { accumulator = "accumulator" }
//! [[component]]
//! name = "voltage"
//! type = "constant"
//! drives = "motor.voltage"
//! params = { value = 8.0 }
//!
//! [outputs]
//! signals = ["motor.shaft_speed", "accumulator.gauge_pressure"]
//! "#;
//! let definition: SystemDefinition = toml::from_str(file)?;
//! let model = SystemModel::build(&definition)?;
//! let run = model.simulate(&RunSettings {
//!     t_end_s: 0.2,
//!     output_times_s: vec![0.0, 0.2],
//!     rtol: 1e-6,
//! })?;
//! // The pump charged the accumulator: its pressure rose from 300 kPa.
//! let column = |name: &str| model.columns().iter().position(|c| c.name == name);
//! let p = column("accumulator.gauge_pressure").expect("a recorded signal");
//! assert!(run.rows[1][p] > run.rows[0][p]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(rustdoc::broken_intra_doc_links)]

pub mod builtin;
pub mod components;
mod cycle;
pub mod definition;
mod end_stop;
mod error;
mod intern;
mod library;
mod model;
pub mod registry;
mod system;

pub use components::{COMPONENT_TYPES, ComponentType};
pub use definition::SystemDefinition;
pub use error::SystemError;
pub use registry::{BLOCK_TYPES, BlockType};
pub use system::SystemModel;
