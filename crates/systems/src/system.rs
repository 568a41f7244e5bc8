//! [`SystemModel::new`]: a [`SystemDefinition`] checked and assembled, every mistake a named
//! [`SystemError`] (the block, wire or component by index and text, and what was expected).
//!
//! Order of checks: blocks (type, name, parameters, initial states), wires (both ends, the
//! target an input, units), components (type, the input each drives, inputs driven twice),
//! inputs left undriven (a type's default, or an error), then the assembly (algebraic loops)
//! and the scenario, then `[outputs]`, `[cycle]` and `[ledger]`.

use coupled_sim::scenario::{ComposedScenario, ModeSlot, ScenarioBuilder};
use coupled_sim::{Assembly, AssemblyBuilder, BlockId, BuildError, Coupled, ExternalId, Scenario};
use hybrid_ode::InitialState;
use sim_core::{EnergyAccounting, EvalError, PowerChannel, Signal};

use crate::components::{self, AddContext, BlockInfo, Probe};
use crate::cycle::{BlockTerms, Cycle};
use crate::definition::{SystemDefinition, split_signal};
use crate::error::SystemError;
use crate::intern;
use crate::registry::{self, BlockType, Role};

/// One block of the system, built.
struct Entry {
    name: String,
    kind: &'static BlockType,
    states: &'static [Signal],
    inputs: &'static [Signal],
    outputs: &'static [Signal],
    channels: &'static [PowerChannel],
    initial: Vec<f64>,
    scales: Vec<f64>,
    state_offset: usize,
    input_offset: usize,
    output_offset: usize,
}

/// Where a recorded column's value comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Source {
    /// A state, by global index.
    State(usize),
    /// An input, by global port index.
    Input(usize),
    /// An output, by global port index.
    Output(usize),
}

/// Which kind of port a signal reference names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Port {
    State,
    Input,
    Output,
}

/// How an input is driven.
#[derive(Debug, Clone, PartialEq)]
enum Driver {
    None,
    Wires(Vec<usize>),
    Component(usize),
    Default(f64),
}

/// A system built from a file: its assembly, its scenario, its initial state and what it
/// records. It is a [`coupled_sim::Model`] (module `model`).
pub struct SystemModel {
    pub(crate) assembly: Assembly,
    pub(crate) scenario: ComposedScenario,
    /// The assembly's initial state.
    pub(crate) x0: Vec<f64>,
    /// Typical magnitude of each state (absolute tolerance = rtol times it).
    pub(crate) scales: Vec<f64>,
    /// Recorded columns, time first.
    pub(crate) columns: &'static [Signal],
    pub(crate) sources: Vec<Source>,
    pub(crate) main: &'static [&'static str],
    /// Blocks whose input is the system's energy in, and whose output is delivered.
    pub(crate) energy_in: Vec<usize>,
    pub(crate) delivered: Vec<usize>,
    /// Blocks that have states (their stored change and event losses are ledger terms).
    pub(crate) stateful: Vec<bool>,
    /// Each block's gain channels ([`BlockType::gains`]).
    pub(crate) gains: Vec<&'static [&'static str]>,
    /// The accumulator-limits slots (a limit ends the run with its name as the outcome).
    pub(crate) limits: Vec<ModeSlot>,
    /// The cycle metrics asked for (`[cycle]`).
    pub(crate) cycle: Option<Cycle>,
    /// `block.signal` of every input and output, in global port order.
    port_names: (Vec<String>, Vec<String>),
}

impl SystemModel {
    /// Checks and assembles `def` (module docs for the order of checks).
    ///
    /// # Errors
    /// The first [`SystemError`] found.
    pub fn new(def: &SystemDefinition) -> Result<SystemModel, SystemError> {
        let (entries, blocks) = build_blocks(def)?;
        let drivers = drivers(def, &entries)?;
        let (assembly, externals, ids) = assemble(def, &entries, blocks, &drivers)?;
        let x0: Vec<f64> = entries
            .iter()
            .flat_map(|e| e.initial.iter().copied())
            .collect();
        let at = Composition {
            def,
            entries: &entries,
            drivers: &drivers,
            externals: &externals,
            ids: &ids,
            assembly: &assembly,
        };
        // Composed twice: the second time a component may read the blocks' outputs at the
        // start under the first composition's inputs (an end stop's load starting held).
        let (first, _) = compose(&at, None)?;
        let mut external = vec![0.0; assembly.n_external()];
        first.external_inputs(0.0, &first.initial_mode(), &mut external);
        let probe = |block: BlockId, k: usize| assembly.output(0.0, &x0, &external, block, k).ok();
        let (scenario, limits) = compose(&at, Some(&probe))?;
        let (columns, sources) = recorded(def, &entries, &drivers)?;
        let main = main_traces(def, columns)?;
        let cycle = match &def.cycle {
            None => None,
            Some(c) => {
                let terms: Vec<BlockTerms<'_>> = entries
                    .iter()
                    .map(|e| BlockTerms {
                        name: &e.name,
                        channels: e.channels,
                    })
                    .collect();
                Some(Cycle::new(c, &terms)?)
            }
        };
        let boundary = |field: &'static str, given: &Option<Vec<String>>, role: Role| {
            ledger_blocks(&entries, field, given, role)
        };
        let port_names = entries
            .iter()
            .flat_map(|e| e.inputs.iter().map(|s| format!("{}.{}", e.name, s.name)))
            .collect();
        let output_names = entries
            .iter()
            .flat_map(|e| e.outputs.iter().map(|s| format!("{}.{}", e.name, s.name)))
            .collect();
        Ok(SystemModel {
            port_names: (port_names, output_names),
            x0,
            scales: entries
                .iter()
                .flat_map(|e| e.scales.iter().copied())
                .collect(),
            energy_in: boundary("input", &def.ledger.input, Role::Source)?,
            delivered: boundary("delivered", &def.ledger.delivered, Role::Sink)?,
            stateful: entries.iter().map(|e| !e.states.is_empty()).collect(),
            gains: entries.iter().map(|e| e.kind.gains).collect(),
            assembly,
            scenario,
            columns,
            sources,
            main,
            limits,
            cycle,
        })
    }

    /// The assembly (continuous part).
    pub fn assembly(&self) -> &Assembly {
        &self.assembly
    }

    /// The scenario (discrete part).
    pub fn scenario(&self) -> &ComposedScenario {
        &self.scenario
    }

    /// The state and mode a run starts from: the blocks' initial states (the file's `initial`
    /// applied), the components' initial modes, then each component's start
    /// ([`coupled_sim::scenario::Component::start`]: the gait's first step).
    ///
    /// # Errors
    /// An [`EvalError`] from a component's start.
    pub fn initial_state(&self) -> Result<InitialState, EvalError> {
        let mut start = Coupled::new(&self.assembly, &self.scenario).initial_state();
        let n = self.x0.len();
        start.x[..n].copy_from_slice(&self.x0);
        self.scenario
            .start(&self.assembly, 0.0, &mut start.x[..n], &mut start.mode)?;
        Ok(start)
    }

    /// The names `block.signal` of every input and output, in global port order (as
    /// [`Assembly::ports`] returns their values).
    pub fn port_names(&self) -> &(Vec<String>, Vec<String>) {
        &self.port_names
    }
}

/// The blocks (checked, built) and the checked description of each.
type Blocks = (Vec<Entry>, Vec<Box<dyn EnergyAccounting>>);

fn build_blocks(def: &SystemDefinition) -> Result<Blocks, SystemError> {
    let mut entries: Vec<Entry> = Vec::with_capacity(def.blocks.len());
    let mut blocks = Vec::with_capacity(def.blocks.len());
    let (mut nx, mut nu, mut ny) = (0, 0, 0);
    for (index, b) in def.blocks.iter().enumerate() {
        if b.name.is_empty() || b.name.contains('.') {
            return Err(SystemError::BadBlockName {
                index,
                name: b.name.clone(),
            });
        }
        if let Some(first) = entries.iter().position(|e| e.name == b.name) {
            return Err(SystemError::DuplicateBlock {
                index,
                name: b.name.clone(),
                first,
            });
        }
        let kind = registry::find(&b.kind).ok_or_else(|| SystemError::UnknownBlockType {
            index,
            name: b.name.clone(),
            kind: b.kind.clone(),
            known: registry::known_names(),
        })?;
        let built = (kind.build)(&b.params).map_err(|source| SystemError::BlockParams {
            index,
            name: b.name.clone(),
            kind: b.kind.clone(),
            source,
        })?;
        let block = built.block;
        let states = block.states();
        let mut initial = built.initial.unwrap_or_else(|| {
            let mut x = vec![0.0; states.len()];
            block.initial_state(&mut x);
            x
        });
        for (state, &value) in &b.initial {
            let Some(k) = states.iter().position(|s| s.name == state) else {
                return Err(SystemError::UnknownInitialState {
                    index,
                    name: b.name.clone(),
                    state: state.clone(),
                    known: list(states),
                });
            };
            initial[k] = value;
        }
        let (sx, su, sy) = (states.len(), block.inputs().len(), block.outputs().len());
        entries.push(Entry {
            name: b.name.clone(),
            kind,
            states,
            inputs: block.inputs(),
            outputs: block.outputs(),
            channels: block.power_channels(),
            initial,
            scales: built.scales,
            state_offset: nx,
            input_offset: nu,
            output_offset: ny,
        });
        (nx, nu, ny) = (nx + sx, nu + su, ny + sy);
        blocks.push(block);
    }
    Ok((entries, blocks))
}

/// `name [unit], ...`.
fn list(signals: &[Signal]) -> String {
    if signals.is_empty() {
        return String::from("(none)");
    }
    signals
        .iter()
        .map(|s| format!("{} [{}]", s.name, s.unit))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Resolves `block.signal`, looking in `ports` in that order; `place` names the reference in
/// errors.
fn resolve(
    entries: &[Entry],
    text: &str,
    ports: &[Port],
    place: &str,
) -> Result<(usize, Port, usize), SystemError> {
    let unknown = |reason: String| SystemError::UnknownSignal {
        place: place.to_owned(),
        text: text.to_owned(),
        reason,
    };
    let (block, signal) =
        split_signal(text).ok_or_else(|| unknown(String::from("expected `block.signal`")))?;
    let Some(bi) = entries.iter().position(|e| e.name == block) else {
        let names: Vec<&str> = entries.iter().map(|e| e.name.as_str()).collect();
        return Err(unknown(format!(
            "no block is named `{block}`; the blocks are: {}",
            names.join(", ")
        )));
    };
    let b = &entries[bi];
    for &port in ports {
        let table = table(b, port);
        if let Some(k) = table.iter().position(|s| s.name == signal) {
            return Ok((bi, port, k));
        }
    }
    let wanted: Vec<String> = ports
        .iter()
        .map(|&p| format!("{} {}", port_name(p), list(table(b, p))))
        .collect();
    Err(unknown(format!(
        "block `{block}` (type `{}`) has no such signal; expected one of its {}",
        entries[bi].kind.name,
        wanted.join("; ")
    )))
}

fn table(entry: &Entry, port: Port) -> &'static [Signal] {
    match port {
        Port::State => entry.states,
        Port::Input => entry.inputs,
        Port::Output => entry.outputs,
    }
}

fn port_name(port: Port) -> &'static str {
    match port {
        Port::State => "states",
        Port::Input => "inputs",
        Port::Output => "outputs",
    }
}

/// How every input (global index) is driven, checked: wires with matching units, components,
/// defaults.
fn drivers(def: &SystemDefinition, entries: &[Entry]) -> Result<Vec<Driver>, SystemError> {
    let n_u: usize = entries.iter().map(|e| e.inputs.len()).sum();
    let mut drivers = vec![Driver::None; n_u];
    for (index, w) in def.wires.iter().enumerate() {
        let place = format!("wire {index} (`{} -> {}`)", w.from, w.to);
        let (fb, _, fk) = match resolve(entries, &w.from, &[Port::Output], &place) {
            Ok(found) => found,
            Err(e) => {
                // An input named as a source gets the more helpful message.
                return Err(match resolve(entries, &w.from, &[Port::Input], &place) {
                    Ok(_) => SystemError::UnknownSignal {
                        place,
                        text: w.from.clone(),
                        reason: String::from("is an input; a wire comes from an output"),
                    },
                    Err(_) => e,
                });
            }
        };
        let (tb, _, tk) = match resolve(entries, &w.to, &[Port::Input], &place) {
            Ok(found) => found,
            Err(e) => {
                return Err(match resolve(entries, &w.to, &[Port::Output], &place) {
                    Ok((tb, _, _)) => SystemError::WireIntoOutput {
                        index,
                        from: w.from.clone(),
                        to: w.to.clone(),
                        inputs: list(entries[tb].inputs),
                    },
                    Err(_) => e,
                });
            }
        };
        let (src, dst) = (entries[fb].outputs[fk], entries[tb].inputs[tk]);
        if src.unit != dst.unit {
            return Err(SystemError::UnitMismatch {
                index,
                from: w.from.clone(),
                to: w.to.clone(),
                from_unit: src.unit,
                to_unit: dst.unit,
            });
        }
        let g = entries[tb].input_offset + tk;
        match &mut drivers[g] {
            Driver::Wires(list) => list.push(index),
            other => *other = Driver::Wires(vec![index]),
        }
    }
    let wire_text = |i: usize| {
        let w = &def.wires[i];
        format!("wire {i} (`{} -> {}`)", w.from, w.to)
    };
    for (index, c) in def.components.iter().enumerate() {
        let kind = components::find(&c.kind).ok_or_else(|| SystemError::UnknownComponentType {
            index,
            name: c.name.clone(),
            kind: c.kind.clone(),
            known: components::known_names(),
        })?;
        let place = format!("component {index} (`{}`) field `drives`", c.name);
        let bad = |message: &str| SystemError::ComponentParams {
            index,
            name: c.name.clone(),
            kind: c.kind.clone(),
            message: message.to_owned(),
        };
        let Some(text) = &c.drives else {
            if kind.drives {
                return Err(bad("needs `drives = \"block.input\"`, the input it drives"));
            }
            continue;
        };
        if !kind.drives {
            return Err(bad("drives no input: remove `drives`"));
        }
        let (b, _, k) = resolve(entries, text, &[Port::Input], &place)?;
        let g = entries[b].input_offset + k;
        let this = format!("component {index} (`{}`)", c.name);
        let first = match &drivers[g] {
            Driver::Wires(list) => Some(wire_text(list[0])),
            Driver::Component(other) => Some(format!(
                "component {other} (`{}`)",
                def.components[*other].name
            )),
            Driver::None | Driver::Default(_) => None,
        };
        if let Some(first) = first {
            return Err(SystemError::DrivenTwice {
                input: text.clone(),
                first,
                second: this,
            });
        }
        drivers[g] = Driver::Component(index);
    }
    for e in entries {
        for (k, s) in e.inputs.iter().enumerate() {
            let g = e.input_offset + k;
            if drivers[g] == Driver::None {
                drivers[g] = match e.kind.default_of(s.name) {
                    Some(v) => Driver::Default(v),
                    None => {
                        return Err(SystemError::Unconnected {
                            input: format!("{}.{}", e.name, s.name),
                            unit: s.unit,
                        });
                    }
                };
            }
        }
    }
    Ok(drivers)
}

/// The assembly, the external id of every input that has one, and the blocks' ids.
type Assembled = (Assembly, Vec<Option<ExternalId>>, Vec<BlockId>);

/// The assembly: blocks in order, externals (component-driven and defaulted inputs) in block
/// and input order, wires in file order.
fn assemble(
    def: &SystemDefinition,
    entries: &[Entry],
    blocks: Vec<Box<dyn EnergyAccounting>>,
    drivers: &[Driver],
) -> Result<Assembled, SystemError> {
    let mut b = AssemblyBuilder::new();
    let ids: Vec<_> = entries
        .iter()
        .zip(blocks)
        .map(|(e, block)| b.add_boxed(&e.name, block))
        .collect();
    let mut externals = vec![None; drivers.len()];
    for (e, &id) in entries.iter().zip(&ids) {
        for (k, s) in e.inputs.iter().enumerate() {
            let g = e.input_offset + k;
            if matches!(drivers[g], Driver::Component(_) | Driver::Default(_)) {
                externals[g] = Some(b.external(id, s.name));
            }
        }
    }
    for w in &def.wires {
        let (Some((fb, fs)), Some((tb, ts))) = (split_signal(&w.from), split_signal(&w.to)) else {
            continue;
        };
        let find = |name: &str| entries.iter().position(|e| e.name == name);
        if let (Some(f), Some(t)) = (find(fb), find(tb)) {
            b.connect(ids[f], fs, ids[t], ts);
        }
    }
    let assembly = b.build().map_err(|e| match e {
        BuildError::AlgebraicLoop { cycle } => SystemError::AlgebraicLoop { cycle },
        other => SystemError::Composition(other.to_string()),
    })?;
    Ok((assembly, externals, ids))
}

/// What the scenario is composed over.
struct Composition<'a> {
    def: &'a SystemDefinition,
    entries: &'a [Entry],
    drivers: &'a [Driver],
    externals: &'a [Option<ExternalId>],
    ids: &'a [BlockId],
    assembly: &'a Assembly,
}

/// The scenario: the file's components in order, then a constant for every defaulted input;
/// `probe` gives block outputs at the start (the second composition).
fn compose(
    at: &Composition<'_>,
    probe: Option<Probe<'_>>,
) -> Result<(ComposedScenario, Vec<ModeSlot>), SystemError> {
    let Composition {
        def,
        entries,
        drivers,
        externals,
        ids,
        assembly,
    } = *at;
    let mut sb = ScenarioBuilder::new(assembly);
    let lookup = |name: &str| {
        let i = entries.iter().position(|e| e.name == name)?;
        Some(BlockInfo {
            kind: entries[i].kind.name,
            params: &def.blocks[i].params,
            state_offset: entries[i].state_offset,
            initial: &entries[i].initial,
            id: ids[i],
            outputs: entries[i].outputs,
        })
    };
    let mut limits = Vec::new();
    for (index, c) in def.components.iter().enumerate() {
        let driven = drivers
            .iter()
            .position(|d| *d == Driver::Component(index))
            .and_then(|g| externals[g]);
        let Some(kind) = components::find(&c.kind) else {
            continue;
        };
        let mut cx = AddContext {
            builder: &mut sb,
            def: c,
            index,
            driven,
            blocks: &lookup,
            probe,
        };
        if let Some(slot) = (kind.add)(&mut cx)? {
            limits.push(slot);
        }
    }
    for e in entries {
        for (k, s) in e.inputs.iter().enumerate() {
            let g = e.input_offset + k;
            if let (Driver::Default(v), Some(id)) = (&drivers[g], externals[g]) {
                let name = format!("default:{}.{}", e.name, s.name);
                coupled_sim::components::Schedule::constant(&mut sb, &name, id, *v)
                    .map_err(|e| SystemError::Composition(e.to_string()))?;
            }
        }
    }
    let scenario = sb
        .build()
        .map_err(|e| SystemError::Composition(e.to_string()))?;
    Ok((scenario, limits))
}

/// The recorded columns (time first) and where each comes from.
fn recorded(
    def: &SystemDefinition,
    entries: &[Entry],
    drivers: &[Driver],
) -> Result<(&'static [Signal], Vec<Source>), SystemError> {
    let mut columns = vec![Signal::new("time", "s")];
    let mut sources = Vec::new();
    let mut push = |e: &Entry, port: Port, k: usize| {
        let s = table(e, port)[k];
        columns.push(Signal::new(
            intern::name(&format!("{}.{}", e.name, s.name)),
            s.unit,
        ));
        sources.push(match port {
            Port::State => Source::State(e.state_offset + k),
            Port::Input => Source::Input(e.input_offset + k),
            Port::Output => Source::Output(e.output_offset + k),
        });
    };
    match &def.outputs.signals {
        Some(list) => {
            for (i, text) in list.iter().enumerate() {
                let place = format!("outputs.signals[{i}]");
                let (b, port, k) = resolve(
                    entries,
                    text,
                    &[Port::State, Port::Output, Port::Input],
                    &place,
                )?;
                push(&entries[b], port, k);
            }
        }
        None => {
            for e in entries {
                for k in 0..e.states.len() {
                    push(e, Port::State, k);
                }
            }
            for e in entries {
                for k in 0..e.inputs.len() {
                    if matches!(drivers[e.input_offset + k], Driver::Component(_)) {
                        push(e, Port::Input, k);
                    }
                }
            }
        }
    }
    Ok((intern::signals(&columns), sources))
}

fn main_traces(
    def: &SystemDefinition,
    columns: &'static [Signal],
) -> Result<&'static [&'static str], SystemError> {
    let names: Vec<&'static str> = match &def.outputs.main {
        None => columns.iter().skip(1).take(4).map(|s| s.name).collect(),
        Some(list) => list
            .iter()
            .enumerate()
            .map(|(i, text)| {
                columns
                    .iter()
                    .find(|s| s.name == text)
                    .map(|s| s.name)
                    .ok_or_else(|| SystemError::UnknownSignal {
                        place: format!("outputs.main[{i}]"),
                        text: text.clone(),
                        reason: String::from("is not a recorded signal (`outputs.signals`)"),
                    })
            })
            .collect::<Result<_, _>>()?,
    };
    Ok(intern::names(&names))
}

fn ledger_blocks(
    entries: &[Entry],
    field: &'static str,
    given: &Option<Vec<String>>,
    role: Role,
) -> Result<Vec<usize>, SystemError> {
    match given {
        None => Ok((0..entries.len())
            .filter(|&b| entries[b].kind.role == role)
            .collect()),
        Some(names) => names
            .iter()
            .map(|n| {
                entries.iter().position(|e| &e.name == n).ok_or_else(|| {
                    SystemError::UnknownLedgerBlock {
                        field,
                        block: n.clone(),
                    }
                })
            })
            .collect(),
    }
}
