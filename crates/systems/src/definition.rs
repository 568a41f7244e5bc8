//! The system file as data: blocks, wires, components, recorded outputs, ledger boundaries and
//! cycle metrics.
//!
//! ```toml
//! [[block]]
//! name = "pump"
//! type = "fixed_pump"
//! params = { include = "../../params/table3_supply.json#pump" }
//!
//! [[wire]]
//! from = "pump.flow"
//! to = "junction.inflow"
//!
//! [[component]]
//! name = "voltage"
//! type = "constant"
//! drives = "motor.voltage"
//! params = { value = 8.0 }
//! ```
//!
//! Signals are named `block.signal`. Several wires into one input are summed (flows into a
//! node); an input is driven by wires, by one component (`drives`), or by its block type's
//! default. Field names follow TOML's array-of-tables spelling: `[[block]]` is the field
//! `block` of [`SystemDefinition`].

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use serde_json::Value;

/// A whole system file (without famsim's `kind` and `[run]`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemDefinition {
    /// The blocks, in the order their states appear in the state vector.
    #[serde(rename = "block", default)]
    pub blocks: Vec<BlockDef>,
    /// The wires, in the order they are connected (the order of a sum into one input).
    #[serde(rename = "wire", default)]
    pub wires: Vec<WireDef>,
    /// The event logic, in the order its guards are placed.
    #[serde(rename = "component", default)]
    pub components: Vec<ComponentDef>,
    /// Which signals to record.
    #[serde(default)]
    pub outputs: OutputsDef,
    /// Where energy enters and leaves the system.
    #[serde(default)]
    pub ledger: LedgerDef,
    /// A periodic run's cycle metrics, if wanted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cycle: Option<CycleDef>,
}

/// One `[[block]]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockDef {
    /// Instance name, unique in the system (`"pump"`); signals are `name.signal`.
    pub name: String,
    /// Block type, a name of [`crate::BLOCK_TYPES`] (`"fixed_pump"`).
    #[serde(rename = "type")]
    pub kind: String,
    /// The type's parameters (an included parameter file once famsim resolved it).
    #[serde(default = "empty_table")]
    pub params: Value,
    /// Initial values of states by name, overriding the type's own initial state.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub initial: BTreeMap<String, f64>,
}

/// One `[[wire]]`: output `from` into input `to`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireDef {
    /// `block.output`.
    pub from: String,
    /// `block.input`.
    pub to: String,
}

/// One `[[component]]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComponentDef {
    /// Component name, unique in the system (mode slots are recorded as `name.slot`).
    pub name: String,
    /// Component type, a name of [`crate::COMPONENT_TYPES`].
    #[serde(rename = "type")]
    pub kind: String,
    /// The input `block.input` it drives, if any (then no wire may drive it).
    #[serde(default)]
    pub drives: Option<String>,
    /// The type's parameters (blocks it reads are named by instance name).
    #[serde(default = "empty_table")]
    pub params: Value,
}

/// `[outputs]`: the recorded signals.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputsDef {
    /// Signals to record, `block.signal` (a state, an input or an output); default: every
    /// state and every input a component drives.
    #[serde(default)]
    pub signals: Option<Vec<String>>,
    /// The signals to plot first; default: the first four recorded.
    #[serde(default)]
    pub main: Option<Vec<String>>,
}

/// `[ledger]`: the boundary of the energy balance.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LedgerDef {
    /// Blocks whose input energy enters from outside (default: the blocks whose type is a
    /// source, the DC motor).
    #[serde(default)]
    pub input: Option<Vec<String>>,
    /// Blocks whose output energy leaves the system, delivered (default: the blocks whose type
    /// is a sink, the supply line's prescribed demand).
    #[serde(default)]
    pub delivered: Option<Vec<String>>,
}

/// `[cycle]`: the cycle efficiency of a periodic run (crate `cycle` module docs). The run is
/// measured over `measure_cycles` periods after `settle_cycles`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CycleDef {
    /// The period \[s\] (the path's, `1 / frequency_hz`).
    pub period_s: f64,
    /// Periods run before measuring.
    pub settle_cycles: u32,
    /// Periods measured, at least 1.
    pub measure_cycles: u32,
    /// The useful work, summed: `block.channel` (a power channel's energy, e.g.
    /// `load.lift_work`), `block.input` or `block.output` (a block's ledger input or output).
    pub useful: Vec<String>,
    /// Periodic steady state: the stored energies of the blocks change over the measured
    /// window by at most this fraction of the energy in, summed block by block in absolute
    /// value, in (0, 1]; default 0.01.
    #[serde(default = "stored_change_fraction")]
    pub max_stored_change_fraction: f64,
}

fn stored_change_fraction() -> f64 {
    0.01
}

fn empty_table() -> Value {
    Value::Object(serde_json::Map::new())
}

/// `block.signal` split at its first dot, or `None` without one.
pub(crate) fn split_signal(text: &str) -> Option<(&str, &str)> {
    text.split_once('.')
        .filter(|(b, s)| !b.is_empty() && !s.is_empty())
}
