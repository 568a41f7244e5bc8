//! Brushed permanent-magnet DC motor that drives the pump (dissertation eqs. 20–21, Table 3).
//!
//! # Model
//!
//! Armature circuit (eq. 21) and rotor (eq. 20):
//! $$L\,\dot I = V - k_b\,\omega - R\,I$$
//! $$J\,\dot\omega = k_t\,I - B_m\,\omega - \tau_c(\omega) - \tau_{load}$$
//! with the regularised Coulomb friction $\tau_c(\omega) = \tau_c \tanh(\omega/\omega_s)$
//! ([`coulomb_friction_n_m`]). The dissertation calls the torque constant "k_e"; the load torque
//! is the pump's $P D / 2\pi$ (eq. 22, computed by the `hydraulics` crate and wired in by
//! `coupled-sim`).
//!
//! Energy (used by [`EnergyAccounting`](sim_core::EnergyAccounting)):
//! stored $E = \tfrac12 L I^2 + \tfrac12 J\omega^2$; input $V I$; output $\tau_{load}\,\omega$;
//! dissipated $I^2 R + B_m\omega^2 + \tau_c(\omega)\,\omega$ ([`MotorLosses`]). Because
//! $k_t = k_b$ (enforced by [`DcMotor::new`]), $\dot E = VI - \tau_{load}\omega - $ losses exactly.
//!
//! # Signals ([`Subsystem`](sim_core::Subsystem), name `"dc_motor"`)
//!
//! | kind   | index | name               | symbol          | unit  |
//! |--------|-------|--------------------|-----------------|-------|
//! | state  | 0     | `armature_current` | $I$             | A     |
//! | state  | 1     | `shaft_speed`      | $\omega$        | rad/s |
//! | input  | 0     | `voltage`          | $V$             | V     |
//! | input  | 1     | `load_torque`      | $\tau_{load}$   | N*m   |
//! | output | 0     | `shaft_speed`      | $\omega$        | rad/s |
//! | output | 1     | `armature_current` | $I$             | A     |
//! | output | 2     | `electrical_power` | $V I$           | W     |
//!
//! The initial state is $I = 0$, $\omega = 0$ (the switch has just closed, Table 1). The model is
//! defined for every finite state and input; a non-finite one gives
//! [`EvalError::OutOfDomain`](sim_core::EvalError::OutOfDomain), never NaN.
//!
//! # Assumptions
//!
//! - Linear magnetics, constant $R$ (no temperature), no brush drop or armature reaction.
//! - $\tau_c$ is not in the dissertation. The Table 3 file derives it from the no-load current
//!   with [`coulomb_friction_from_no_load_n_m`]: $\tau_c = k_t I_{nl} - B_m\omega_{nl}$
//!   = 6.36e-3 N·m (dissertation gap 7). It is also the breakaway torque at rest.
//! - Stiction is represented by the steep slope $\tau_c/\omega_s$ of the regularised sign around
//!   $\omega = 0$ (no separate stuck mode, so the dynamics stay smooth for the stiff solver).
//!   [`DcMotor::steady_state`] uses the exact Coulomb law and reports a stall as an error.
//! - $k_t = k_b$ in SI; the Table 3 no-load speed (17 000 rpm) contradicts $k_b$ at 8 V (the model
//!   runs at about 457 rad/s there), so the constants are trusted over that figure.
//!
//! Time constants of the Table 3 motor: $\tau_{el} = L/R = 0.25$ ms,
//! $\tau_{mech} = J R/(k_t k_b) = 1.45$ ms (stiff: use an implicit integrator).
//!
//! # Parameter files
//!
//! `data/params/table3_motor.json` has the workspace layout
//! `{"source": "<provenance note>", "params": { …DcMotorParams fields… }}`
//! ([`sim_core::ParamFile`]`<`[`DcMotorParams`]`>`, read by [`DcMotorParams::from_json`]);
//! unknown fields at either level are a [`ParamError::Parse`](sim_core::ParamError::Parse).
//!
//! # Example
//!
//! ```
//! use dc_motor::DcMotor;
//! use sim_core::Subsystem;
//!
//! let json = r#"{
//!   "source": "Table 3 of Chapman (2018); tau_c derived from no-load current",
//!   "params": {
//!     "armature_resistance_ohm": 0.45,
//!     "armature_inductance_h": 0.112e-3,
//!     "torque_constant_n_m_per_a": 17.1e-3,
//!     "back_emf_constant_v_s_per_rad": 17.1e-3,
//!     "rotor_inertia_kg_m2": 9.45e-7,
//!     "viscous_friction_n_m_s_per_rad": 1.23e-6,
//!     "coulomb_friction_torque_n_m": 6.3606e-3,
//!     "friction_regularisation_speed_rad_per_s": 1.0
//!   }
//! }"#;
//! let motor = DcMotor::from_json(json)?;
//! // Pump torque at 689 kPa with D = 0.023 cm³/rev: P D / 2π.
//! let tau_pump = 689e3 * 0.023e-6 / (2.0 * std::f64::consts::PI);
//! let op = motor.steady_state(8.0, tau_pump)?;
//! assert!((op.shaft_speed_rad_per_s - 453.0).abs() < 1.0);
//! assert!((op.armature_current_a - 0.556).abs() < 0.01);
//!
//! let mut dxdt = [0.0; 2];
//! motor.eval_derivatives(0.0, &[0.0, 0.0], &[8.0, 0.0], &mut dxdt)?;
//! assert!((dxdt[0] - 8.0 / 0.112e-3).abs() < 1e-6); // dI/dt = V/L at start-up
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(rustdoc::broken_intra_doc_links)]

mod dynamics;
mod params;
mod relations;
mod steady;

pub use dynamics::{INPUTS, LOSS_CHANNELS, OUTPUTS, STATES};
pub use params::{DcMotor, DcMotorParams, coulomb_friction_from_no_load_n_m};
pub use relations::{MotorLosses, coulomb_friction_n_m, coulomb_friction_slope_n_m_s_per_rad};
pub use steady::{SteadyState, SteadyStateError};
