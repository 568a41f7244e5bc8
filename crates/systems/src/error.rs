//! [`SystemError`]: every mistake a system file can make, naming the block, wire or component
//! (its index in the file and its text) and what was expected.

use sim_core::ParamError;

/// Why a system definition cannot be built. Indices count from 0 in file order.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SystemError {
    /// A block type the library does not have.
    #[error("block {index} (`{name}`): unknown type `{kind}`, expected one of: {known}")]
    UnknownBlockType {
        /// Index of the `[[block]]`.
        index: usize,
        /// Its name.
        name: String,
        /// The type asked for.
        kind: String,
        /// The library's types, comma-separated.
        known: String,
    },
    /// Two blocks with one name.
    #[error("block {index} (`{name}`): the name is already used by block {first}")]
    DuplicateBlock {
        /// Index of the second `[[block]]`.
        index: usize,
        /// The name.
        name: String,
        /// Index of the first.
        first: usize,
    },
    /// A block name that cannot name signals (empty, or with a dot).
    #[error("block {index} (`{name}`): a block name is non-empty and has no `.`")]
    BadBlockName {
        /// Index of the `[[block]]`.
        index: usize,
        /// The name.
        name: String,
    },
    /// A block's parameters are rejected by its type.
    #[error("block {index} (`{name}`, type `{kind}`): {source}")]
    BlockParams {
        /// Index of the `[[block]]`.
        index: usize,
        /// Its name.
        name: String,
        /// Its type.
        kind: String,
        /// The type's error, naming the parameter and its allowed range.
        source: ParamError,
    },
    /// An initial value for a state the block does not have.
    #[error("block {index} (`{name}`): `initial.{state}` is not a state; its states are: {known}")]
    UnknownInitialState {
        /// Index of the `[[block]]`.
        index: usize,
        /// Its name.
        name: String,
        /// The state asked for.
        state: String,
        /// The block's states.
        known: String,
    },
    /// A signal reference that names no block or no signal of the right kind.
    #[error("{place} (`{text}`): {reason}")]
    UnknownSignal {
        /// Where: `wire 3`, `component 1 (`switch`) field accumulator`, `outputs.signals[2]`.
        place: String,
        /// The text as written.
        text: String,
        /// What was expected (the block's signals of that kind).
        reason: String,
    },
    /// A wire whose target is an output, not an input.
    #[error(
        "wire {index} (`{from} -> {to}`): `{to}` is an output; a wire goes into an input, one of: {inputs}"
    )]
    WireIntoOutput {
        /// Index of the `[[wire]]`.
        index: usize,
        /// Its `from`.
        from: String,
        /// Its `to`.
        to: String,
        /// The block's inputs.
        inputs: String,
    },
    /// A wire between signals of different units.
    #[error(
        "wire {index} (`{from} -> {to}`): unit `{from_unit}` into an input of unit `{to_unit}`"
    )]
    UnitMismatch {
        /// Index of the `[[wire]]`.
        index: usize,
        /// Its `from`.
        from: String,
        /// Its `to`.
        to: String,
        /// Unit of the source.
        from_unit: &'static str,
        /// Unit of the target.
        to_unit: &'static str,
    },
    /// An input with no wire, no component and no default.
    #[error(
        "input `{input}` [{unit}] is not connected: wire an output into it or drive it by a component (its type has no default)"
    )]
    Unconnected {
        /// `block.input`.
        input: String,
        /// Its unit.
        unit: &'static str,
    },
    /// An input driven both by wires and by a component, or by two components.
    #[error("input `{input}` is driven twice: by {first} and by {second}")]
    DrivenTwice {
        /// `block.input`.
        input: String,
        /// The first driver (`wire 2 (...)` or `component 0 (name)`).
        first: String,
        /// The second.
        second: String,
    },
    /// Outputs that depend on each other through feedthrough.
    #[error("algebraic loop through {}: break it with a block that has a state (a volume, a mass)", cycle.join(" -> "))]
    AlgebraicLoop {
        /// The output ports on the cycle.
        cycle: Vec<String>,
    },
    /// A component type the library does not have.
    #[error("component {index} (`{name}`): unknown type `{kind}`, expected one of: {known}")]
    UnknownComponentType {
        /// Index of the `[[component]]`.
        index: usize,
        /// Its name.
        name: String,
        /// The type asked for.
        kind: String,
        /// The library's types.
        known: String,
    },
    /// A component's parameters are rejected by its type.
    #[error("component {index} (`{name}`, type `{kind}`): {message}")]
    ComponentParams {
        /// Index of the `[[component]]`.
        index: usize,
        /// Its name.
        name: String,
        /// Its type.
        kind: String,
        /// What is wrong, naming the field and what is allowed.
        message: String,
    },
    /// A ledger boundary naming no block.
    #[error("`ledger.{field}` names `{block}`, which is not a block")]
    UnknownLedgerBlock {
        /// `input` or `delivered`.
        field: &'static str,
        /// The name.
        block: String,
    },
    /// A `[cycle]` field out of its range.
    #[error("`cycle.{field}`: {message}")]
    Cycle {
        /// The field.
        field: &'static str,
        /// What was expected.
        message: String,
    },
    /// Any other rejection by the assembly or scenario builders (an invariant they check).
    #[error("{0}")]
    Composition(String),
}

impl From<SystemError> for coupled_sim::SimError {
    /// A mistake in a system file is bad input: a [`ParamError::Parse`] carrying the message.
    fn from(e: SystemError) -> coupled_sim::SimError {
        coupled_sim::SimError::Param(ParamError::Parse {
            message: e.to_string(),
        })
    }
}
