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
//!   per block and per loss channel.
//!
//! Library crates parse values, never files: `include`s of parameter files are resolved by the
//! caller (famsim) before the definition reaches [`SystemModel::new`].
#![warn(rustdoc::broken_intra_doc_links)]

pub mod components;
pub mod definition;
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
