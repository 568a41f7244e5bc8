//! Discrete logic as components: a [`ScenarioBuilder`] hands out typed ids for mode slots,
//! guards and external inputs (and the right to schedule time events), the way [`crate::AssemblyBuilder`] hands out block
//! ids, and joins the [`Component`]s into one [`ComposedScenario`] (the [`Scenario`] that
//! [`crate::Coupled`] runs).
//!
//! A component declares what it needs once ([`ScenarioBuilder::component`] returns a
//! [`Declare`] handle), and from then on writes its guard functions, crossing directions and
//! resets in local terms: its guards are a slice `g[..n]` of its own, indexed by the
//! [`GuardId`]s it was given; its mode entries are [`ModeSlot`]s; the external inputs it drives
//! are [`InputId`]s. Two components may both have a local guard 0; the composed scenario
//! places each component's guards after the previous component's, in the order the
//! components were added, and routes every event back to the component that owns it.
//!
//! Rules the builder enforces (each a named [`ScenarioError`], never a panic): component
//! names are unique; a component declares a mode slot or a guard name at most once; an
//! external input of the assembly is driven by exactly one component.

use hybrid_ode::{Crossing, EventAction, EventKind, TimeEvent};
use sim_core::EvalError;

use crate::{Assembly, BlockId, ExternalId, Scenario};

/// An entry of the mode vector, owned by the component that declared it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ModeSlot(usize);

impl ModeSlot {
    /// Its index in the mode vector (for reading recorded modes of a trajectory).
    pub fn index(self) -> usize {
        self.0
    }
    /// Its value in `mode`.
    pub fn get(self, mode: &[i32]) -> i32 {
        mode[self.0]
    }
    /// Sets its value in `mode`.
    pub fn set(self, mode: &mut [i32], value: i32) {
        mode[self.0] = value;
    }
}

/// A guard of one component, in that component's local numbering.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct GuardId(usize);

impl GuardId {
    /// Its index in the component's own guard slice.
    pub fn local(self) -> usize {
        self.0
    }
}

/// An external input of the assembly that one component drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct InputId(usize);

/// An event as a component sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LocalEvent {
    /// One of its guards crossed zero.
    Guard(GuardId),
    /// One of its scheduled time events (the id it returned from
    /// [`Component::next_time_event`]).
    Time(usize),
}

/// Why a scenario could not be composed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ScenarioError {
    /// Two components with one name.
    #[error("scenario: two components are named `{component}`")]
    DuplicateComponent {
        /// The name.
        component: String,
    },
    /// A component asked for a mode slot of one name twice.
    #[error("component `{component}`: mode slot `{slot}` declared twice")]
    DuplicateModeSlot {
        /// The component.
        component: String,
        /// The slot.
        slot: String,
    },
    /// A component asked for a guard of one name twice.
    #[error("component `{component}`: guard `{guard}` declared twice")]
    DuplicateGuard {
        /// The component.
        component: String,
        /// The guard.
        guard: String,
    },
    /// A component asked twice to schedule time events.
    #[error("component `{component}`: time events declared twice")]
    DuplicateTimeEvents {
        /// The component.
        component: String,
    },
    /// An external input the assembly does not have.
    #[error("component `{component}`: the assembly has no external input {index} (it has {n})")]
    UnknownInput {
        /// The component.
        component: String,
        /// The index asked for.
        index: usize,
        /// How many the assembly has.
        n: usize,
    },
    /// Two components drive one external input.
    #[error("external input `{input}` is driven by both `{first}` and `{second}`")]
    InputDrivenTwice {
        /// The input (`block.input`).
        input: String,
        /// The component that claimed it first.
        first: String,
        /// The component that claimed it again.
        second: String,
    },
    /// No component drives an external input.
    #[error("external input `{input}` is driven by no component")]
    InputNotDriven {
        /// The input (`block.input`).
        input: String,
    },
}

/// What a component sees when its guards are evaluated or its reset runs: the assembly, the
/// time, the assembly's state, the mode and the external inputs of that mode.
pub struct Context<'c> {
    /// The continuous part.
    pub assembly: &'c Assembly,
    /// Time \[s\].
    pub t_s: f64,
    /// The assembly's state.
    pub x: &'c [f64],
    /// The mode vector.
    pub mode: &'c [i32],
    /// The external inputs at `(t_s, mode)`.
    pub external: &'c [f64],
}

impl Context<'_> {
    /// Output `k` of `block` at this instant.
    ///
    /// # Errors
    /// An [`EvalError`] from a block.
    pub fn output(&self, block: BlockId, k: usize) -> Result<f64, EvalError> {
        self.assembly
            .output(self.t_s, self.x, self.external, block, k)
    }
}

/// What a component's reset may change: the assembly's state and the mode vector. External
/// inputs follow the mode, so [`ResetContext::output`] re-evaluates them for the mode as it is
/// now, including changes this reset already made.
pub struct ResetContext<'r> {
    scenario: &'r ComposedScenario,
    /// The continuous part.
    pub assembly: &'r Assembly,
    /// Time \[s\].
    pub t_s: f64,
    /// The assembly's state.
    pub x: &'r mut [f64],
    /// The mode vector.
    pub mode: &'r mut [i32],
}

impl ResetContext<'_> {
    /// Output `k` of `block` at the current state and mode.
    ///
    /// # Errors
    /// An [`EvalError`] from a block.
    pub fn output(&self, block: BlockId, k: usize) -> Result<f64, EvalError> {
        self.output_at(self.x, self.mode, block, k)
    }

    /// Output `k` of `block` at this time, at the assembly state `x` and mode `mode`.
    ///
    /// # Errors
    /// An [`EvalError`] from a block.
    pub fn output_at(
        &self,
        x: &[f64],
        mode: &[i32],
        block: BlockId,
        k: usize,
    ) -> Result<f64, EvalError> {
        self.scenario.with_external(self.t_s, mode, |external| {
            self.assembly.output(self.t_s, x, external, block, k)
        })
    }
}

/// The external inputs a component writes ([`Component::inputs`]).
pub struct Inputs<'u>(&'u mut [f64]);

impl Inputs<'_> {
    /// Sets the input `id` to `value`.
    pub fn set(&mut self, id: InputId, value: f64) {
        self.0[id.0] = value;
    }
}

/// One piece of discrete logic: what it drives, its guards, its time events and its resets,
/// all in local terms ([module docs](self)). Every method has a default that does nothing,
/// so a component implements only what it has.
pub trait Component: Send + Sync {
    /// Writes the external inputs it drives at `(t_s, mode)`.
    fn inputs(&self, t_s: f64, mode: &[i32], inputs: &mut Inputs<'_>) {
        let _ = (t_s, mode, inputs);
    }

    /// Writes its guard functions into `g` (its own slice, indexed by [`GuardId::local`]).
    ///
    /// # Errors
    /// An [`EvalError`] from the assembly.
    fn guards(&self, cx: &Context<'_>, g: &mut [f64]) -> Result<(), EvalError> {
        let _ = (cx, g);
        Ok(())
    }

    /// The crossing direction of `guard` in `mode`, if it differs from the declared one.
    fn direction(&self, guard: GuardId, mode: &[i32]) -> Option<Crossing> {
        let _ = (guard, mode);
        None
    }

    /// Its next scheduled event strictly after `t_s`: the time and an id of its own (only
    /// asked of components that declared [`Declare::time_events`]).
    fn next_time_event(&self, t_s: f64, mode: &[i32]) -> Option<(f64, usize)> {
        let _ = (t_s, mode);
        None
    }

    /// Sets up its part of the state and mode at the start of a run, after the blocks' initial
    /// states (the climbing robot's gait decides the first step's motion from the pressure).
    ///
    /// # Errors
    /// An [`EvalError`] from the assembly.
    fn start(&self, cx: &mut ResetContext<'_>) -> Result<(), EvalError> {
        let _ = cx;
        Ok(())
    }

    /// Applies one of its events.
    ///
    /// # Errors
    /// An [`EvalError`] from the assembly.
    fn reset(
        &self,
        event: LocalEvent,
        cx: &mut ResetContext<'_>,
    ) -> Result<EventAction, EvalError> {
        let _ = (event, cx);
        Ok(EventAction::Continue)
    }

    /// Runs after every event's reset, whichever component owned it (in the order the
    /// components were added): a component whose mode depends on what another one's reset
    /// may change at once (an input that a schedule steps) updates its mode here, since a
    /// guard that jumps across zero at an event is no crossing the integrator can see (an
    /// end stop lets go of a load whose net force a stepped input turned away).
    ///
    /// # Errors
    /// An [`EvalError`] from the assembly.
    fn after_event(&self, cx: &mut ResetContext<'_>) -> Result<(), EvalError> {
        let _ = cx;
        Ok(())
    }
}

/// One component inside a [`ComposedScenario`].
struct Entry {
    name: String,
    logic: Box<dyn Component>,
    guard_offset: usize,
    guards: Vec<(String, Crossing)>,
    time_events: bool,
}

/// Collects components over one assembly ([module docs](self)).
pub struct ScenarioBuilder {
    inputs: Vec<String>,
    drivers: Vec<Option<String>>,
    modes: Vec<(String, i32)>,
    entries: Vec<Entry>,
    n_guards: usize,
}

impl ScenarioBuilder {
    /// A builder for the discrete logic over `assembly`.
    pub fn new(assembly: &Assembly) -> ScenarioBuilder {
        let inputs: Vec<String> = assembly
            .external_inputs()
            .into_iter()
            .map(|(block, s)| format!("{block}.{}", s.name))
            .collect();
        ScenarioBuilder {
            drivers: vec![None; inputs.len()],
            inputs,
            modes: Vec::new(),
            entries: Vec::new(),
            n_guards: 0,
        }
    }

    /// Starts the declarations of a component named `name`; nothing is registered until
    /// [`Declare::finish`].
    ///
    /// # Errors
    /// [`ScenarioError::DuplicateComponent`] if a component of that name was added.
    pub fn component(&mut self, name: &str) -> Result<Declare<'_>, ScenarioError> {
        if self.entries.iter().any(|e| e.name == name) {
            return Err(ScenarioError::DuplicateComponent {
                component: name.to_owned(),
            });
        }
        Ok(Declare {
            builder: self,
            name: name.to_owned(),
            modes: Vec::new(),
            guards: Vec::new(),
            inputs: Vec::new(),
            time_events: false,
        })
    }

    /// The composed scenario.
    ///
    /// # Errors
    /// [`ScenarioError::InputNotDriven`] naming the first external input no component drives.
    pub fn build(self) -> Result<ComposedScenario, ScenarioError> {
        if let Some(k) = self.drivers.iter().position(Option::is_none) {
            return Err(ScenarioError::InputNotDriven {
                input: self.inputs[k].clone(),
            });
        }
        let mut guard_owner = Vec::with_capacity(self.n_guards);
        for (c, e) in self.entries.iter().enumerate() {
            guard_owner.extend((0..e.guards.len()).map(|k| (c, k)));
        }
        Ok(ComposedScenario {
            mode_names: self.modes.iter().map(|(n, _)| n.clone()).collect(),
            initial_mode: self.modes.iter().map(|(_, v)| *v).collect(),
            n_external: self.inputs.len(),
            timed: self
                .entries
                .iter()
                .enumerate()
                .filter(|(_, e)| e.time_events)
                .map(|(c, _)| c)
                .collect(),
            entries: self.entries,
            guard_owner,
        })
    }
}

/// The declarations of one component ([`ScenarioBuilder::component`]).
pub struct Declare<'b> {
    builder: &'b mut ScenarioBuilder,
    name: String,
    modes: Vec<(String, i32)>,
    guards: Vec<(String, Crossing)>,
    inputs: Vec<usize>,
    time_events: bool,
}

impl Declare<'_> {
    /// A mode slot named `slot` (recorded as `component.slot`) with its initial value.
    ///
    /// # Errors
    /// [`ScenarioError::DuplicateModeSlot`] if this component already declared `slot`.
    pub fn mode_slot(&mut self, slot: &str, initial: i32) -> Result<ModeSlot, ScenarioError> {
        if self.modes.iter().any(|(n, _)| n == slot) {
            return Err(ScenarioError::DuplicateModeSlot {
                component: self.name.clone(),
                slot: slot.to_owned(),
            });
        }
        self.modes.push((slot.to_owned(), initial));
        Ok(ModeSlot(self.builder.modes.len() + self.modes.len() - 1))
    }

    /// A guard named `guard` with its usual crossing direction.
    ///
    /// # Errors
    /// [`ScenarioError::DuplicateGuard`] if this component already declared `guard`.
    pub fn guard(&mut self, guard: &str, crossing: Crossing) -> Result<GuardId, ScenarioError> {
        if self.guards.iter().any(|(n, _)| n == guard) {
            return Err(ScenarioError::DuplicateGuard {
                component: self.name.clone(),
                guard: guard.to_owned(),
            });
        }
        self.guards.push((guard.to_owned(), crossing));
        Ok(GuardId(self.guards.len() - 1))
    }

    /// The right to drive the assembly's external input `input`.
    ///
    /// # Errors
    /// [`ScenarioError::UnknownInput`] for an id the assembly does not have,
    /// [`ScenarioError::InputDrivenTwice`] if another component (or this one) drives it.
    pub fn input(&mut self, input: ExternalId) -> Result<InputId, ScenarioError> {
        let k = input.0;
        let n = self.builder.inputs.len();
        if k >= n {
            return Err(ScenarioError::UnknownInput {
                component: self.name.clone(),
                index: k,
                n,
            });
        }
        let first = match &self.builder.drivers[k] {
            Some(owner) => Some(owner.clone()),
            None => self.inputs.contains(&k).then(|| self.name.clone()),
        };
        if let Some(first) = first {
            return Err(ScenarioError::InputDrivenTwice {
                input: self.builder.inputs[k].clone(),
                first,
                second: self.name.clone(),
            });
        }
        self.inputs.push(k);
        Ok(InputId(k))
    }

    /// The right to schedule time events ([`Component::next_time_event`]).
    ///
    /// # Errors
    /// [`ScenarioError::DuplicateTimeEvents`] if declared twice.
    pub fn time_events(&mut self) -> Result<(), ScenarioError> {
        if self.time_events {
            return Err(ScenarioError::DuplicateTimeEvents {
                component: self.name.clone(),
            });
        }
        self.time_events = true;
        Ok(())
    }

    /// Registers `logic` with these declarations.
    pub fn finish(self, logic: impl Component + 'static) {
        let b = self.builder;
        for k in self.inputs {
            b.drivers[k] = Some(self.name.clone());
        }
        b.modes.extend(
            self.modes
                .into_iter()
                .map(|(slot, v)| (format!("{}.{slot}", self.name), v)),
        );
        let n = self.guards.len();
        b.entries.push(Entry {
            name: self.name,
            logic: Box::new(logic),
            guard_offset: b.n_guards,
            guards: self.guards,
            time_events: self.time_events,
        });
        b.n_guards += n;
    }
}

/// Components over an assembly, joined into one [`Scenario`] ([module docs](self)).
pub struct ComposedScenario {
    entries: Vec<Entry>,
    mode_names: Vec<String>,
    initial_mode: Vec<i32>,
    n_external: usize,
    /// `(component, local guard)` of every global guard.
    guard_owner: Vec<(usize, usize)>,
    /// The components that schedule time events.
    timed: Vec<usize>,
}

impl std::fmt::Debug for ComposedScenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ComposedScenario")
            .field("components", &self.component_names())
            .field("modes", &self.mode_names)
            .field("guards", &self.guard_names())
            .finish()
    }
}

/// Mode vectors shorter than this are evaluated on the stack.
const STACK_INPUTS: usize = 8;

impl ComposedScenario {
    /// The components' names, in the order they were added.
    pub fn component_names(&self) -> Vec<&str> {
        self.entries.iter().map(|e| e.name.as_str()).collect()
    }

    /// Every mode entry's name, `component.slot`, in mode-vector order.
    pub fn mode_names(&self) -> &[String] {
        &self.mode_names
    }

    /// Every guard's name, `component.guard`, in the integrator's (global) order.
    pub fn guard_names(&self) -> Vec<String> {
        self.guard_owner
            .iter()
            .map(|&(c, k)| self.guard_name(c, k))
            .collect()
    }

    /// `component.guard` of local guard `k` of component `c`.
    fn guard_name(&self, c: usize, k: usize) -> String {
        format!("{}.{}", self.entries[c].name, self.entries[c].guards[k].0)
    }

    /// The global index of the guard `guard` of `component` (as the integrator reports it in
    /// [`EventKind::Guard`]).
    pub fn guard_index(&self, component: &str, guard: &str) -> Option<usize> {
        let e = self.entries.iter().find(|e| e.name == component)?;
        let k = e.guards.iter().position(|(n, _)| n == guard)?;
        Some(e.guard_offset + k)
    }

    /// The mode-vector index of `component.slot`.
    pub fn mode_index(&self, component: &str, slot: &str) -> Option<usize> {
        let name = format!("{component}.{slot}");
        self.mode_names.iter().position(|n| *n == name)
    }

    /// A readable name of an event the integrator reported: `component.guard`, or
    /// `component@time` for a scheduled event.
    pub fn event_name(&self, event: EventKind) -> String {
        match event {
            EventKind::Guard(g) => match self.guard_owner.get(g) {
                Some(&(c, k)) => self.guard_name(c, k),
                None => format!("guard {g}"),
            },
            EventKind::Time(id) => {
                let (c, _) = self.split_time_id(id);
                self.entries
                    .get(c)
                    .map_or_else(|| format!("time {id}"), |e| format!("{}@time", e.name))
            }
        }
    }

    /// Runs every component's [`Component::start`], in order, on the assembly state `x` and the
    /// mode `mode` at time `t_s` (the start of a run).
    ///
    /// # Errors
    /// The first component's [`EvalError`].
    pub fn start(
        &self,
        assembly: &Assembly,
        t_s: f64,
        x: &mut [f64],
        mode: &mut [i32],
    ) -> Result<(), EvalError> {
        let mut cx = self.reset_context(assembly, t_s, x, mode);
        for e in &self.entries {
            e.logic.start(&mut cx)?;
        }
        Ok(())
    }

    /// A reset context over this scenario.
    fn reset_context<'r>(
        &'r self,
        assembly: &'r Assembly,
        t_s: f64,
        x: &'r mut [f64],
        mode: &'r mut [i32],
    ) -> ResetContext<'r> {
        ResetContext {
            scenario: self,
            assembly,
            t_s,
            x,
            mode,
        }
    }

    fn split_time_id(&self, id: usize) -> (usize, usize) {
        let n = self.entries.len().max(1);
        (id % n, id / n)
    }

    fn with_external<R>(&self, t_s: f64, mode: &[i32], f: impl FnOnce(&[f64]) -> R) -> R {
        let mut stack = [0.0; STACK_INPUTS];
        let mut heap;
        let external = if self.n_external <= STACK_INPUTS {
            &mut stack[..self.n_external]
        } else {
            heap = vec![0.0; self.n_external];
            &mut heap[..]
        };
        self.external_inputs(t_s, mode, external);
        f(external)
    }
}

impl Scenario for ComposedScenario {
    fn initial_mode(&self) -> Vec<i32> {
        self.initial_mode.clone()
    }

    fn external_inputs(&self, t_s: f64, mode: &[i32], external: &mut [f64]) {
        let mut inputs = Inputs(external);
        for e in &self.entries {
            e.logic.inputs(t_s, mode, &mut inputs);
        }
    }

    fn n_guards(&self) -> usize {
        self.guard_owner.len()
    }

    fn guards(
        &self,
        assembly: &Assembly,
        t_s: f64,
        x: &[f64],
        mode: &[i32],
        g: &mut [f64],
    ) -> Result<(), EvalError> {
        self.with_external(t_s, mode, |external| {
            let cx = Context {
                assembly,
                t_s,
                x,
                mode,
                external,
            };
            for e in &self.entries {
                let own = &mut g[e.guard_offset..e.guard_offset + e.guards.len()];
                e.logic.guards(&cx, own)?;
            }
            Ok(())
        })
    }

    fn guard_direction(&self, guard_idx: usize, mode: &[i32]) -> Crossing {
        let Some(&(c, k)) = self.guard_owner.get(guard_idx) else {
            return Crossing::Either;
        };
        let e = &self.entries[c];
        e.logic.direction(GuardId(k), mode).unwrap_or(e.guards[k].1)
    }

    fn next_time_event(&self, t_s: f64, mode: &[i32]) -> Option<TimeEvent> {
        let n = self.entries.len();
        let mut next: Option<TimeEvent> = None;
        for &c in &self.timed {
            if let Some((t, local)) = self.entries[c].logic.next_time_event(t_s, mode)
                && next.is_none_or(|e| t < e.t_s)
            {
                next = Some(TimeEvent {
                    t_s: t,
                    id: local * n + c,
                });
            }
        }
        next
    }

    fn reset(
        &self,
        assembly: &Assembly,
        event: EventKind,
        t_s: f64,
        x: &mut [f64],
        mode: &mut [i32],
    ) -> Result<EventAction, EvalError> {
        let (c, local) = match event {
            EventKind::Guard(g) => match self.guard_owner.get(g) {
                Some(&(c, k)) => (c, LocalEvent::Guard(GuardId(k))),
                None => return Ok(EventAction::Continue),
            },
            EventKind::Time(id) => {
                let (c, k) = self.split_time_id(id);
                (c, LocalEvent::Time(k))
            }
        };
        let Some(entry) = self.entries.get(c) else {
            return Ok(EventAction::Continue);
        };
        let action = entry
            .logic
            .reset(local, &mut self.reset_context(assembly, t_s, x, mode))?;
        for e in &self.entries {
            e.logic
                .after_event(&mut self.reset_context(assembly, t_s, x, mode))?;
        }
        Ok(action)
    }
}
