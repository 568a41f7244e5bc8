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
    Scenario, SimError, simulate,
};
pub use model::{EndTime, Metric, MetricValue, Model, Run, RunSettings, Undefined};
