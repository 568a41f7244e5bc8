//! Composition as data: blocks (subsystems) and the wires between their ports (style guide P8).
//!
//! An [`Assembly`] holds `Box<dyn EnergyAccounting>` blocks that never see each other. A wire
//! connects one block's output to another block's input, matched by signal name and checked
//! for equal units; several wires into one input are summed (flows into a node); an input can
//! instead be *external*, driven by the scenario (a supply voltage, a valve command). Every
//! input is driven exactly one way.
//!
//! Evaluation order: outputs may depend on the block's own inputs (feedthrough). The structural
//! pattern of `∂g/∂u`, read once from each block's Jacobian at build time, gives a dependency
//! graph between output *ports*; it is sorted topologically, and a cycle is an algebraic loop
//! ([`BuildError::AlgebraicLoop`]). A port-level (not block-level) order lets a motor feed a pump
//! whose torque feeds the motor back, because the motor's speed output depends on its state only.
//! A block's outputs that follow one another in that order are one call of its `eval_outputs`
//! (the sort takes a ready output of the block it has just placed before any other), so a block
//! whose outputs are ready together is evaluated once per right-hand side.
//!
//! Contract for blocks (from this design): the `∂g/∂u` pattern written at the initial state
//! must cover every feedthrough the block can ever have (write structural entries even when
//! their value is 0, as `sim_core::JacobianSink` asks), and `eval_outputs` must not fail on
//! inputs its outputs do not depend on: an output port is evaluated as soon as the inputs it
//! depends on are known, so the block's other inputs may still hold values from an earlier
//! evaluation (or 0 at the first one).
//!
//! The assembly's Jacobian is exact: each block's `∂f/∂x` on the diagonal, plus, through every
//! wire, `∂f_i/∂u_k · dy/dx`, where the total output sensitivities `dy/dx` are propagated through
//! feedthrough in the same topological order.

use std::cell::RefCell;

use sim_core::{EnergyAccounting, EvalError, JacobianSink, PowerChannel, PowerFlows, Signal};

/// Index of a block in its assembly.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BlockId(pub usize);

/// Index of an external input of an assembly (the order of [`AssemblyBuilder::external`] calls).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ExternalId(pub usize);

/// Why an assembly cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// A port name the block does not have.
    #[error("block `{block}` has no {kind} named `{signal}`")]
    UnknownSignal {
        /// Block instance name.
        block: String,
        /// `"input"` or `"output"`.
        kind: &'static str,
        /// The name asked for.
        signal: String,
    },
    /// A wire between signals of different units.
    #[error("wire `{from}` -> `{to}` joins unit `{from_unit}` to `{to_unit}`")]
    UnitMismatch {
        /// Source port `block.output`.
        from: String,
        /// Target port `block.input`.
        to: String,
        /// Unit of the source.
        from_unit: &'static str,
        /// Unit of the target.
        to_unit: &'static str,
    },
    /// An input with no wire and no external driver.
    #[error("input `{port}` is not driven")]
    Undriven {
        /// The port `block.input`.
        port: String,
    },
    /// An input driven both by wires and externally.
    #[error("input `{port}` is driven both by wires and externally")]
    DrivenTwice {
        /// The port `block.input`.
        port: String,
    },
    /// Two blocks with the same instance name.
    #[error("two blocks are named `{name}`")]
    DuplicateName {
        /// The instance name.
        name: String,
    },
    /// Outputs that depend on each other through feedthrough.
    #[error("algebraic loop through {}", cycle.join(" -> "))]
    AlgebraicLoop {
        /// The output ports `block.output` on the cycle.
        cycle: Vec<String>,
    },
    /// A block's Jacobian could not be evaluated at its initial state (to read its pattern).
    #[error("block `{block}`: {source}")]
    Eval {
        /// Block instance name.
        block: String,
        /// The evaluation error.
        source: EvalError,
    },
}

/// How one global input is driven.
#[derive(Debug, Clone)]
enum Driver {
    /// Sum of these global outputs.
    Wires(Vec<usize>),
    /// The external input with this index.
    External(usize),
}

struct Block {
    name: String,
    model: Box<dyn EnergyAccounting>,
    state_offset: usize,
    input_offset: usize,
    output_offset: usize,
    channel_offset: usize,
    /// The lengths of the model's signal and channel tables, read once (the hot loops would
    /// otherwise ask the boxed model for each at every evaluation).
    n_states: usize,
    n_inputs: usize,
    n_outputs: usize,
    n_channels: usize,
}

/// Collects blocks, wires and external inputs, then checks them once in [`AssemblyBuilder::build`].
#[derive(Default)]
pub struct AssemblyBuilder {
    blocks: Vec<(String, Box<dyn EnergyAccounting>)>,
    wires: Vec<(BlockId, usize, BlockId, usize)>,
    externals: Vec<(BlockId, usize)>,
    errors: Vec<BuildError>,
}

impl AssemblyBuilder {
    /// An empty builder.
    pub fn new() -> AssemblyBuilder {
        AssemblyBuilder::default()
    }

    /// Adds a block under an instance name (unique in the assembly, used in errors and ledgers).
    pub fn add(&mut self, name: &str, block: impl EnergyAccounting + 'static) -> BlockId {
        self.add_boxed(name, Box::new(block))
    }

    /// [`AssemblyBuilder::add`] for a block already boxed (a block chosen at run time, as a
    /// system file's block library builds them).
    pub fn add_boxed(&mut self, name: &str, block: Box<dyn EnergyAccounting>) -> BlockId {
        self.blocks.push((name.to_owned(), block));
        BlockId(self.blocks.len() - 1)
    }

    /// Wires output `output` of block `from` to input `input` of block `to`.
    ///
    /// Errors (unknown names, unit mismatch) are collected and reported by
    /// [`AssemblyBuilder::build`], so wiring code reads as a plain list.
    pub fn connect(&mut self, from: BlockId, output: &str, to: BlockId, input: &str) {
        let (Some(out), Some(inp)) = (self.port(from, output, false), self.port(to, input, true))
        else {
            return;
        };
        let (src, dst) = (self.signal(from, out, false), self.signal(to, inp, true));
        if src.unit != dst.unit {
            self.errors.push(BuildError::UnitMismatch {
                from: format!("{}.{output}", self.blocks[from.0].0),
                to: format!("{}.{input}", self.blocks[to.0].0),
                from_unit: src.unit,
                to_unit: dst.unit,
            });
            return;
        }
        self.wires.push((from, out, to, inp));
    }

    /// Declares input `input` of block `to` as driven by the scenario; returns its index in the
    /// external-input vector passed to [`Assembly::rhs`] and friends.
    pub fn external(&mut self, to: BlockId, input: &str) -> ExternalId {
        if let Some(inp) = self.port(to, input, true) {
            self.externals.push((to, inp));
        }
        ExternalId(self.externals.len().saturating_sub(1))
    }

    fn signal(&self, block: BlockId, index: usize, input: bool) -> Signal {
        let model = &self.blocks[block.0].1;
        if input {
            model.inputs()[index]
        } else {
            model.outputs()[index]
        }
    }

    fn port(&mut self, block: BlockId, name: &str, input: bool) -> Option<usize> {
        let (block_name, model) = &self.blocks[block.0];
        let signals = if input {
            model.inputs()
        } else {
            model.outputs()
        };
        let found = signals.iter().position(|s| s.name == name);
        if found.is_none() {
            let err = BuildError::UnknownSignal {
                block: block_name.clone(),
                kind: if input { "input" } else { "output" },
                signal: name.to_owned(),
            };
            self.errors.push(err);
        }
        found
    }

    /// Validates everything once and returns the assembly.
    ///
    /// # Errors
    /// The first [`BuildError`] found: a bad port name or unit, a duplicate block name, an input
    /// driven neither or both ways, an algebraic loop, or a block whose Jacobian fails at its
    /// initial state.
    pub fn build(mut self) -> Result<Assembly, BuildError> {
        if let Some(err) = self.errors.drain(..).next() {
            return Err(err);
        }
        let mut blocks = Vec::with_capacity(self.blocks.len());
        let (mut n_x, mut n_u, mut n_y, mut n_c) = (0, 0, 0, 0);
        for (name, model) in self.blocks {
            if blocks.iter().any(|b: &Block| b.name == name) {
                return Err(BuildError::DuplicateName { name });
            }
            let (sx, su, sy, sc) = (
                model.states().len(),
                model.inputs().len(),
                model.outputs().len(),
                model.power_channels().len(),
            );
            blocks.push(Block {
                name,
                model,
                state_offset: n_x,
                input_offset: n_u,
                output_offset: n_y,
                channel_offset: n_c,
                n_states: sx,
                n_inputs: su,
                n_outputs: sy,
                n_channels: sc,
            });
            n_x += sx;
            n_u += su;
            n_y += sy;
            n_c += sc;
        }
        let input_port = |b: &Block, k: usize| format!("{}.{}", b.name, b.model.inputs()[k].name);
        let mut wired: Vec<Vec<usize>> = vec![Vec::new(); n_u];
        for (from, out, to, inp) in &self.wires {
            wired[blocks[to.0].input_offset + inp].push(blocks[from.0].output_offset + out);
        }
        let mut external_of = vec![None; n_u];
        for (e, (to, inp)) in self.externals.iter().enumerate() {
            let g = blocks[to.0].input_offset + inp;
            if external_of[g].is_some() || !wired[g].is_empty() {
                return Err(BuildError::DrivenTwice {
                    port: input_port(&blocks[to.0], *inp),
                });
            }
            external_of[g] = Some(e);
        }
        let mut drivers = Vec::with_capacity(n_u);
        for (g, wires) in wired.into_iter().enumerate() {
            let driver = match external_of[g] {
                Some(e) => Driver::External(e),
                None if !wires.is_empty() => Driver::Wires(wires),
                None => {
                    let b = blocks
                        .iter()
                        .rposition(|b| b.input_offset <= g)
                        .unwrap_or(0);
                    return Err(BuildError::Undriven {
                        port: input_port(&blocks[b], g - blocks[b].input_offset),
                    });
                }
            };
            drivers.push(driver);
        }
        let pattern = feedthrough_pattern(&blocks)?;
        let order = output_order(&blocks, &drivers, &pattern, n_y)?;
        let scratch = Scratch {
            y: vec![0.0; n_y],
            u: vec![0.0; n_u],
            local_y: vec![0.0; blocks.iter().map(|b| b.n_outputs).max().unwrap_or(0)],
            sens_y: vec![0.0; n_y * n_x],
            sens_u: vec![0.0; n_u * n_x],
            local: Vec::new(),
            channels: vec![0.0; n_c],
        };
        Ok(Assembly {
            blocks,
            drivers,
            order,
            feedthrough: pattern,
            n_states: n_x,
            n_channels: n_c,
            n_external: self.externals.len(),
            scratch: RefCell::new(scratch),
        })
    }
}

/// For every block, which local inputs each local output depends on (structural `∂g/∂u`).
fn feedthrough_pattern(blocks: &[Block]) -> Result<Vec<Vec<Vec<usize>>>, BuildError> {
    let mut pattern = Vec::with_capacity(blocks.len());
    for b in blocks {
        let m = &b.model;
        let mut x0 = vec![0.0; m.states().len()];
        m.initial_state(&mut x0);
        let u0 = vec![0.0; m.inputs().len()];
        let mut sink = LocalJacobian::new(m.states().len(), m.inputs().len(), m.outputs().len());
        m.jacobian(0.0, &x0, &u0, &mut sink)
            .map_err(|source| BuildError::Eval {
                block: b.name.clone(),
                source,
            })?;
        let mut deps = vec![Vec::new(); m.outputs().len()];
        for &(row, col) in &sink.g_u_pattern {
            if !deps[row].contains(&col) {
                deps[row].push(col);
            }
        }
        pattern.push(deps);
    }
    Ok(pattern)
}

/// Consecutive outputs of one block in the evaluation order: one call of the block's
/// `eval_outputs` gives all of them, since no other output is evaluated in between and none of
/// them needs another of the run (the block's inputs are the same for each).
#[derive(Debug)]
struct OutputRun {
    block: usize,
    /// Local output indices, in evaluation order.
    outputs: Vec<usize>,
}

/// Topological order of all global outputs (Kahn's algorithm), or the cycle of an algebraic loop,
/// grouped into runs of one block. Among the ready outputs the next is one of the block just
/// placed when there is one: a greedy rule that keeps together the outputs that are ready
/// together (all of a block's outputs that depend on states alone, for example), though it does
/// not always find the fewest runs.
fn output_order(
    blocks: &[Block],
    drivers: &[Driver],
    pattern: &[Vec<Vec<usize>>],
    n_y: usize,
) -> Result<Vec<OutputRun>, BuildError> {
    // prerequisites[o] = global outputs that output o needs before it can be evaluated.
    let mut prerequisites: Vec<Vec<usize>> = vec![Vec::new(); n_y];
    let mut owner = vec![(0, 0); n_y];
    for (bi, b) in blocks.iter().enumerate() {
        for (m, deps) in pattern[bi].iter().enumerate() {
            let o = b.output_offset + m;
            owner[o] = (bi, m);
            for &k in deps {
                if let Driver::Wires(sources) = &drivers[b.input_offset + k] {
                    prerequisites[o].extend(sources);
                }
            }
        }
    }
    let mut remaining: Vec<usize> = prerequisites.iter().map(Vec::len).collect();
    let mut dependents: Vec<Vec<usize>> = vec![Vec::new(); n_y];
    for (o, pre) in prerequisites.iter().enumerate() {
        for &p in pre {
            dependents[p].push(o);
        }
    }
    let mut ready: Vec<usize> = (0..n_y).rev().filter(|&o| remaining[o] == 0).collect();
    let mut order: Vec<OutputRun> = Vec::new();
    let mut n_ordered = 0;
    while let Some(o) = ready.pop() {
        let (bi, m) = owner[o];
        // An output that needs one of the current run's (its block's own output, wired back to
        // its input) starts a new run: the run's inputs are gathered before its one call.
        let fed_by_run = |run: &OutputRun| {
            prerequisites[o]
                .iter()
                .any(|&p| owner[p].0 == run.block && run.outputs.contains(&owner[p].1))
        };
        match order.last_mut() {
            Some(run) if run.block == bi && !fed_by_run(run) => run.outputs.push(m),
            _ => order.push(OutputRun {
                block: bi,
                outputs: vec![m],
            }),
        }
        n_ordered += 1;
        for &d in &dependents[o] {
            remaining[d] -= 1;
            if remaining[d] == 0 {
                ready.push(d);
            }
        }
        if let Some(same) = ready.iter().rposition(|&r| owner[r].0 == bi) {
            let last = ready.len() - 1;
            ready.swap(same, last);
        }
    }
    if n_ordered < n_y {
        let name = |o: usize| {
            let (bi, m) = owner[o];
            format!("{}.{}", blocks[bi].name, blocks[bi].model.outputs()[m].name)
        };
        let cycle = (0..n_y).filter(|&o| remaining[o] > 0).map(name).collect();
        return Err(BuildError::AlgebraicLoop { cycle });
    }
    Ok(order)
}

/// Dense local Jacobian blocks of one subsystem, plus the pattern of `∂g/∂u`.
struct LocalJacobian {
    n_x: usize,
    n_u: usize,
    f_x: Vec<f64>,
    f_u: Vec<f64>,
    g_x: Vec<f64>,
    g_u: Vec<f64>,
    g_u_pattern: Vec<(usize, usize)>,
}

impl LocalJacobian {
    fn new(n_x: usize, n_u: usize, n_y: usize) -> LocalJacobian {
        LocalJacobian {
            n_x,
            n_u,
            f_x: vec![0.0; n_x * n_x],
            f_u: vec![0.0; n_x * n_u],
            g_x: vec![0.0; n_y * n_x],
            g_u: vec![0.0; n_y * n_u],
            g_u_pattern: Vec::new(),
        }
    }

    fn clear(&mut self) {
        for v in [&mut self.f_x, &mut self.f_u, &mut self.g_x, &mut self.g_u] {
            v.fill(0.0);
        }
    }
}

impl JacobianSink for LocalJacobian {
    fn df_dx(&mut self, row: usize, col: usize, value: f64) {
        self.f_x[row * self.n_x + col] += value;
    }
    fn df_du(&mut self, row: usize, col: usize, value: f64) {
        self.f_u[row * self.n_u + col] += value;
    }
    fn dg_dx(&mut self, row: usize, col: usize, value: f64) {
        self.g_x[row * self.n_x + col] += value;
    }
    fn dg_du(&mut self, row: usize, col: usize, value: f64) {
        self.g_u[row * self.n_u + col] += value;
        self.g_u_pattern.push((row, col));
    }
}

/// Buffers reused by every evaluation, so the hot path allocates nothing after the first
/// Jacobian.
struct Scratch {
    y: Vec<f64>,
    u: Vec<f64>,
    local_y: Vec<f64>,
    sens_y: Vec<f64>,
    sens_u: Vec<f64>,
    local: Vec<LocalJacobian>,
    channels: Vec<f64>,
}

/// A validated composition of blocks: the continuous part of a coupled model.
///
/// `x` is the concatenation of the blocks' states in the order they were added; `external`
/// holds the external inputs in the order they were declared.
pub struct Assembly {
    blocks: Vec<Block>,
    drivers: Vec<Driver>,
    /// Every output once, in dependency order.
    order: Vec<OutputRun>,
    /// Per block, the local inputs each local output depends on (structural `∂g/∂u`).
    feedthrough: Vec<Vec<Vec<usize>>>,
    n_states: usize,
    n_channels: usize,
    n_external: usize,
    scratch: RefCell<Scratch>,
}

impl Assembly {
    /// Number of continuous states.
    pub fn n_states(&self) -> usize {
        self.n_states
    }

    /// Number of external inputs.
    pub fn n_external(&self) -> usize {
        self.n_external
    }

    /// Number of blocks.
    pub fn n_blocks(&self) -> usize {
        self.blocks.len()
    }

    /// Number of power channels of all blocks together (the length of the `channels` slice of
    /// [`Assembly::rhs_and_power_flows`]).
    pub fn n_channels(&self) -> usize {
        self.n_channels
    }

    /// The power channels of `block` and the index of its first one among all channels
    /// (blocks in the order added, each block's channels in its declared order).
    pub fn channels(&self, block: BlockId) -> (usize, &'static [PowerChannel]) {
        let b = &self.blocks[block.0];
        (b.channel_offset, b.model.power_channels())
    }

    /// Instance name of a block.
    pub fn block_name(&self, block: BlockId) -> &str {
        &self.blocks[block.0].name
    }

    /// Instance names of every block, in the order they were added (read-only introspection,
    /// for drawing an assembly's wiring).
    pub fn block_names(&self) -> Vec<&str> {
        self.blocks.iter().map(|b| b.name.as_str()).collect()
    }

    /// Every wire as `(from block, output signal, to block, input signal)`, ordered by the
    /// driven input (blocks in the order added, then their inputs in declaration order) and,
    /// for an input fed by several wires (summed), by the order they were connected.
    pub fn wires(&self) -> Vec<(&str, Signal, &str, Signal)> {
        let mut out = Vec::new();
        for to in &self.blocks {
            for (k, input) in to.model.inputs().iter().enumerate() {
                if let Driver::Wires(sources) = &self.drivers[to.input_offset + k] {
                    for &o in sources {
                        let (from, m) = self.output_owner(o);
                        out.push((
                            from.name.as_str(),
                            from.model.outputs()[m],
                            to.name.as_str(),
                            *input,
                        ));
                    }
                }
            }
        }
        out
    }

    /// The externally driven inputs as `(block, input signal)`, in external-index order (the
    /// order of [`AssemblyBuilder::external`] calls).
    pub fn external_inputs(&self) -> Vec<(&str, Signal)> {
        let mut out: Vec<(usize, &str, Signal)> = Vec::with_capacity(self.n_external);
        for b in &self.blocks {
            for (k, input) in b.model.inputs().iter().enumerate() {
                if let Driver::External(e) = self.drivers[b.input_offset + k] {
                    out.push((e, b.name.as_str(), *input));
                }
            }
        }
        out.sort_by_key(|&(e, _, _)| e);
        out.into_iter()
            .map(|(_, name, signal)| (name, signal))
            .collect()
    }

    /// The block owning global output `o`, and the output's local index.
    fn output_owner(&self, o: usize) -> (&Block, usize) {
        let bi = self
            .blocks
            .iter()
            .rposition(|b| b.output_offset <= o)
            .unwrap_or(0);
        (&self.blocks[bi], o - self.blocks[bi].output_offset)
    }

    /// Global index of local state `state` of `block`.
    pub fn state_index(&self, block: BlockId, state: usize) -> usize {
        self.blocks[block.0].state_offset + state
    }

    /// `(block name, signal)` of every state, in state-vector order.
    pub fn state_signals(&self) -> Vec<(String, Signal)> {
        let mut out = Vec::with_capacity(self.n_states);
        for b in &self.blocks {
            out.extend(b.model.states().iter().map(|s| (b.name.clone(), *s)));
        }
        out
    }

    /// Writes every block's initial state.
    pub fn initial_state(&self, x0: &mut [f64]) {
        debug_assert_eq!(x0.len(), self.n_states);
        for b in &self.blocks {
            let n = b.n_states;
            b.model
                .initial_state(&mut x0[b.state_offset..b.state_offset + n]);
        }
    }

    /// Evaluates every output in dependency order into the scratch buffer.
    fn eval_outputs(
        &self,
        t_s: f64,
        x: &[f64],
        external: &[f64],
        s: &mut Scratch,
    ) -> Result<(), EvalError> {
        for run in &self.order {
            let b = &self.blocks[run.block];
            self.gather_inputs(b, external, s);
            let (nx, nu, ny) = (b.n_states, b.n_inputs, b.n_outputs);
            b.model.eval_outputs(
                t_s,
                &x[b.state_offset..b.state_offset + nx],
                &s.u[b.input_offset..b.input_offset + nu],
                &mut s.local_y[..ny],
            )?;
            for &m in &run.outputs {
                s.y[b.output_offset + m] = s.local_y[m];
            }
        }
        Ok(())
    }

    /// Every output as `(block, local output)`, in dependency order.
    fn outputs_in_order(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.order
            .iter()
            .flat_map(|run| run.outputs.iter().map(|&m| (run.block, m)))
    }

    fn gather_inputs(&self, b: &Block, external: &[f64], s: &mut Scratch) {
        for k in 0..b.n_inputs {
            let g = b.input_offset + k;
            s.u[g] = match &self.drivers[g] {
                Driver::External(e) => external[*e],
                Driver::Wires(sources) => sources.iter().map(|&o| s.y[o]).sum(),
            };
        }
    }

    /// Right-hand side of the assembled model.
    ///
    /// # Errors
    /// The first block's [`EvalError`].
    pub fn rhs(
        &self,
        t_s: f64,
        x: &[f64],
        external: &[f64],
        dxdt: &mut [f64],
    ) -> Result<(), EvalError> {
        debug_assert_eq!(x.len(), self.n_states);
        debug_assert_eq!(external.len(), self.n_external);
        let s = &mut *self.scratch.borrow_mut();
        self.eval_outputs(t_s, x, external, s)?;
        for b in &self.blocks {
            self.gather_inputs(b, external, s);
            let (nx, nu) = (b.n_states, b.n_inputs);
            let range = b.state_offset..b.state_offset + nx;
            b.model.eval_derivatives(
                t_s,
                &x[range.clone()],
                &s.u[b.input_offset..b.input_offset + nu],
                &mut dxdt[range],
            )?;
        }
        Ok(())
    }

    /// Right-hand side, every block's power flows and every power channel in one pass over the
    /// outputs (what an integrator with an energy ledger needs at each evaluation); `flows` has
    /// one entry per block, `channels` one per channel ([`Assembly::channels`]) \[W\].
    ///
    /// # Errors
    /// The first block's [`EvalError`].
    pub fn rhs_and_power_flows(
        &self,
        t_s: f64,
        x: &[f64],
        external: &[f64],
        dxdt: &mut [f64],
        flows: &mut [PowerFlows],
        channels: &mut [f64],
    ) -> Result<(), EvalError> {
        debug_assert_eq!(flows.len(), self.blocks.len());
        debug_assert_eq!(channels.len(), self.n_channels);
        let s = &mut *self.scratch.borrow_mut();
        self.eval_outputs(t_s, x, external, s)?;
        for (b, flow) in self.blocks.iter().zip(flows.iter_mut()) {
            self.gather_inputs(b, external, s);
            let (nx, nu) = (b.n_states, b.n_inputs);
            let states = b.state_offset..b.state_offset + nx;
            let u = &s.u[b.input_offset..b.input_offset + nu];
            let own = b.channel_offset..b.channel_offset + b.n_channels;
            *flow = b.model.derivatives_and_power_flows(
                t_s,
                &x[states.clone()],
                u,
                &mut dxdt[states],
                &mut channels[own],
            )?;
        }
        Ok(())
    }

    /// Every input and output of every block at `(t, x, external)`, for recording and ledgers:
    /// `(inputs, outputs)` in global port order (blocks in order, each block's ports in its
    /// signal-table order).
    ///
    /// # Errors
    /// The first block's [`EvalError`].
    pub fn ports(
        &self,
        t_s: f64,
        x: &[f64],
        external: &[f64],
    ) -> Result<(Vec<f64>, Vec<f64>), EvalError> {
        let s = &mut *self.scratch.borrow_mut();
        self.eval_outputs(t_s, x, external, s)?;
        for b in &self.blocks {
            self.gather_inputs(b, external, s);
        }
        Ok((s.u.clone(), s.y.clone()))
    }

    /// Value of output `output` of `block` at `(t, x, external)`.
    ///
    /// # Errors
    /// [`EvalError`] from any block, or [`EvalError::OutOfDomain`] naming `output_index` if the
    /// index is out of range.
    pub fn output(
        &self,
        t_s: f64,
        x: &[f64],
        external: &[f64],
        block: BlockId,
        output: usize,
    ) -> Result<f64, EvalError> {
        let s = &mut *self.scratch.borrow_mut();
        self.eval_outputs(t_s, x, external, s)?;
        let b = &self.blocks[block.0];
        sim_core::validate::domain(
            "assembly",
            "output_index",
            output as f64,
            0.0,
            b.n_outputs as f64 - 1.0,
        )?;
        Ok(s.y[b.output_offset + output])
    }

    /// Stored energy of each block at `x` \[J\], in block order.
    pub fn stored_energy_j(&self, x: &[f64]) -> Vec<f64> {
        self.blocks
            .iter()
            .map(|b| {
                let n = b.n_states;
                b.model
                    .stored_energy_j(&x[b.state_offset..b.state_offset + n])
            })
            .collect()
    }

    /// Power flows of each block at `(t, x, external)`, in block order (the channels are
    /// evaluated and dropped; [`Assembly::rhs_and_power_flows`] returns them).
    ///
    /// # Errors
    /// The first block's [`EvalError`].
    pub fn power_flows(
        &self,
        t_s: f64,
        x: &[f64],
        external: &[f64],
    ) -> Result<Vec<PowerFlows>, EvalError> {
        let s = &mut *self.scratch.borrow_mut();
        self.eval_outputs(t_s, x, external, s)?;
        let mut flows = Vec::with_capacity(self.blocks.len());
        for b in &self.blocks {
            self.gather_inputs(b, external, s);
            let (nx, nu) = (b.n_states, b.n_inputs);
            let own = b.channel_offset..b.channel_offset + b.n_channels;
            flows.push(b.model.power_flows(
                t_s,
                &x[b.state_offset..b.state_offset + nx],
                &s.u[b.input_offset..b.input_offset + nu],
                &mut s.channels[own],
            )?);
        }
        Ok(flows)
    }

    /// The structural pattern of [`Assembly::jacobian`]: every `(row, col)` it can ever write
    /// a non-zero at. Conservative within a block (each derivative and output taken to depend
    /// on all of its block's states and inputs), exact between blocks: an output depends on the
    /// states its block's structural `∂g/∂u` reaches through the wires (the pattern the
    /// evaluation order is built from), and a block's derivatives on its own states and on
    /// everything its inputs depend on. Sorted by row, then column.
    pub fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        let n = self.n_states;
        let n_y: usize = self.blocks.iter().map(|b| b.n_outputs).sum();
        // deps[o * n + j]: output o depends on state j.
        let mut deps = vec![false; n_y * n];
        let mut input_deps = vec![false; n];
        let gather = |g: usize, deps: &[bool], into: &mut [bool]| {
            if let Driver::Wires(sources) = &self.drivers[g] {
                for &o in sources {
                    for (d, &s) in into.iter_mut().zip(&deps[o * n..(o + 1) * n]) {
                        *d |= s;
                    }
                }
            }
        };
        for (bi, m) in self.outputs_in_order() {
            let b = &self.blocks[bi];
            let o = b.output_offset + m;
            input_deps.fill(false);
            input_deps[b.state_offset..b.state_offset + b.n_states].fill(true);
            for &k in &self.feedthrough[bi][m] {
                gather(b.input_offset + k, &deps, &mut input_deps);
            }
            deps[o * n..(o + 1) * n].copy_from_slice(&input_deps);
        }
        let mut entries = Vec::new();
        for b in &self.blocks {
            let nx = b.n_states;
            if nx == 0 {
                continue;
            }
            input_deps.fill(false);
            input_deps[b.state_offset..b.state_offset + nx].fill(true);
            for k in 0..b.n_inputs {
                gather(b.input_offset + k, &deps, &mut input_deps);
            }
            for row in b.state_offset..b.state_offset + nx {
                entries.extend((0..n).filter(|&j| input_deps[j]).map(|col| (row, col)));
            }
        }
        entries
    }

    /// Exact Jacobian `∂f/∂x` of the assembled model, row-major (`jac[row * n + col]`), with the
    /// external inputs held fixed.
    ///
    /// # Errors
    /// The first block's [`EvalError`].
    pub fn jacobian(
        &self,
        t_s: f64,
        x: &[f64],
        external: &[f64],
        jac: &mut [f64],
    ) -> Result<(), EvalError> {
        let n = self.n_states;
        debug_assert_eq!(jac.len(), n * n);
        let s = &mut *self.scratch.borrow_mut();
        self.eval_outputs(t_s, x, external, s)?;
        if s.local.is_empty() {
            s.local = self
                .blocks
                .iter()
                .map(|b| LocalJacobian::new(b.n_states, b.n_inputs, b.n_outputs))
                .collect();
        }
        for (bi, b) in self.blocks.iter().enumerate() {
            self.gather_inputs(b, external, s);
            let (nx, nu) = (b.n_states, b.n_inputs);
            let local = &mut s.local[bi];
            local.clear();
            local.g_u_pattern.clear();
            b.model.jacobian(
                t_s,
                &x[b.state_offset..b.state_offset + nx],
                &s.u[b.input_offset..b.input_offset + nu],
                local,
            )?;
        }
        // Total output sensitivities dy/dx, in dependency order.
        s.sens_y.fill(0.0);
        s.sens_u.fill(0.0);
        for (bi, m) in self.outputs_in_order() {
            let b = &self.blocks[bi];
            let (nx, nu) = (b.n_states, b.n_inputs);
            let o = b.output_offset + m;
            for k in 0..nu {
                let g = b.input_offset + k;
                input_sensitivity(&self.drivers[g], g, n, &s.sens_y, &mut s.sens_u);
            }
            let local = &s.local[bi];
            for c in 0..nx {
                s.sens_y[o * n + b.state_offset + c] += local.g_x[m * nx + c];
            }
            for k in 0..nu {
                let w = local.g_u[m * nu + k];
                if w != 0.0 {
                    let g = b.input_offset + k;
                    for col in 0..n {
                        s.sens_y[o * n + col] += w * s.sens_u[g * n + col];
                    }
                }
            }
        }
        jac.fill(0.0);
        for (bi, b) in self.blocks.iter().enumerate() {
            let (nx, nu) = (b.n_states, b.n_inputs);
            for k in 0..nu {
                let g = b.input_offset + k;
                input_sensitivity(&self.drivers[g], g, n, &s.sens_y, &mut s.sens_u);
            }
            let local = &s.local[bi];
            for r in 0..nx {
                let row = b.state_offset + r;
                for c in 0..nx {
                    jac[row * n + b.state_offset + c] += local.f_x[r * nx + c];
                }
                for k in 0..nu {
                    let w = local.f_u[r * nu + k];
                    if w != 0.0 {
                        let g = b.input_offset + k;
                        for col in 0..n {
                            jac[row * n + col] += w * s.sens_u[g * n + col];
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

/// `du_g/dx` = sum of the sensitivities of the outputs wired into input `g` (0 if external).
fn input_sensitivity(driver: &Driver, g: usize, n: usize, sens_y: &[f64], sens_u: &mut [f64]) {
    let row = &mut sens_u[g * n..(g + 1) * n];
    row.fill(0.0);
    if let Driver::Wires(sources) = driver {
        for &o in sources {
            for (col, v) in row.iter_mut().enumerate() {
                *v += sens_y[o * n + col];
            }
        }
    }
}
