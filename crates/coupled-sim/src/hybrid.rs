//! The hybrid layer: a [`Scenario`] (discrete logic) over an [`Assembly`] (continuous blocks),
//! with an energy ledger integrated alongside, handed to `hybrid-ode` as one [`HybridSystem`].
//!
//! The scenario owns the modes (valve positions, pump switch, gait phase) and everything that
//! depends on them: the external inputs of the assembly, guard functions, scheduled time events
//! and resets. The blocks stay mode-free.
//!
//! # Energy ledger
//!
//! For every block `b` four running integrals are appended to the state vector, after the
//! assembly's own states, in block order:
//!
//! ```text
//! W_in,b = ∫ input_w dt,   W_out,b = ∫ output_w dt,   W_diss,b = ∫ dissipated_w dt,
//! W_event,b = Σ over resets of (E_b(x⁻) − E_b(x⁺))
//! ```
//!
//! so that for each block `E_b(T) − E_b(0) = W_in − W_out − W_diss − W_event` holds up to the
//! integration error ([`LedgerEntry::residual_j`]). `W_event` is the energy a reset removes (a
//! muscle vented to the tank, a leg stopped by a hard stop); it is a named loss, not a leak.
//!
//! The ledger states are declared quadratures ([`HybridSystem::n_quadratures`]): nothing reads
//! them back, so the integrator keeps them out of its Newton system (its LU is the assembly's
//! size, 13-16 states for the robot instead of 52) while they stay in its error test.

use hybrid_ode::{
    Crossing, EventAction, EventKind, HybridSystem, InitialState, IntegratorConfig, Jacobian,
    TimeEvent, Trajectory,
};
use serde::Serialize;
use sim_core::{EvalError, PowerFlows};
use std::cell::RefCell;

use crate::assembly::Assembly;

/// Ledger states per block: input, output, dissipated, event loss.
pub const LEDGER_STATES_PER_BLOCK: usize = 4;

/// Discrete logic over an assembly: modes, external inputs, guards, time events and resets.
///
/// `x` is always the assembly's state (ledger states are handled by [`Coupled`]).
pub trait Scenario {
    /// Initial discrete mode (its length fixes the mode vector's length).
    fn initial_mode(&self) -> Vec<i32>;

    /// Writes the assembly's external inputs at `(t, mode)`.
    fn external_inputs(&self, t_s: f64, mode: &[i32], external: &mut [f64]);

    /// Number of guard functions (default 0).
    fn n_guards(&self) -> usize {
        0
    }

    /// Writes the guard functions; see [`HybridSystem::guards`].
    ///
    /// # Errors
    /// An [`EvalError`] from the assembly.
    fn guards(
        &self,
        assembly: &Assembly,
        t_s: f64,
        x: &[f64],
        mode: &[i32],
        g: &mut [f64],
    ) -> Result<(), EvalError> {
        let _ = (assembly, t_s, x, mode, g);
        Ok(())
    }

    /// Crossing direction of guard `guard_idx` (default either).
    fn guard_direction(&self, guard_idx: usize, mode: &[i32]) -> Crossing {
        let _ = (guard_idx, mode);
        Crossing::Either
    }

    /// Next scheduled event strictly after `t_s` (default none).
    fn next_time_event(&self, t_s: f64, mode: &[i32]) -> Option<TimeEvent> {
        let _ = (t_s, mode);
        None
    }

    /// Applies an event: new mode, possibly a new assembly state; see [`HybridSystem::reset`].
    ///
    /// # Errors
    /// An [`EvalError`] from the assembly.
    fn reset(
        &self,
        assembly: &Assembly,
        event: EventKind,
        t_s: f64,
        x: &mut [f64],
        mode: &mut [i32],
    ) -> Result<EventAction, EvalError> {
        let _ = (assembly, event, t_s, x, mode);
        Ok(EventAction::Continue)
    }
}

/// An assembly, its scenario and the ledger: the [`HybridSystem`] that `hybrid-ode` integrates.
pub struct Coupled<'a, S: Scenario> {
    assembly: &'a Assembly,
    scenario: &'a S,
    scratch: RefCell<Scratch>,
}

/// Buffers reused by every evaluation, so the right-hand side and the Jacobian allocate nothing.
struct Scratch {
    external: Vec<f64>,
    flows: Vec<PowerFlows>,
    model_jacobian: Vec<f64>,
}

impl<'a, S: Scenario> Coupled<'a, S> {
    /// Couples `scenario` to `assembly`.
    pub fn new(assembly: &'a Assembly, scenario: &'a S) -> Coupled<'a, S> {
        let n = assembly.n_states();
        let scratch = Scratch {
            external: vec![0.0; assembly.n_external()],
            flows: vec![PowerFlows::default(); assembly.n_blocks()],
            model_jacobian: vec![0.0; n * n],
        };
        Coupled {
            assembly,
            scenario,
            scratch: RefCell::new(scratch),
        }
    }

    /// The initial state: the blocks' initial states and a zero ledger.
    pub fn initial_state(&self) -> InitialState {
        let mut x = vec![0.0; self.n_states()];
        self.assembly
            .initial_state(&mut x[..self.assembly.n_states()]);
        InitialState {
            t_s: 0.0,
            x,
            mode: self.scenario.initial_mode(),
        }
    }

    /// Absolute tolerances: `model_atol` for the assembly's states (one per state) followed by
    /// `ledger_atol_j` for every ledger integral.
    pub fn atol(&self, model_atol: &[f64], ledger_atol_j: f64) -> Vec<f64> {
        let mut atol = model_atol.to_vec();
        atol.resize(self.n_states(), ledger_atol_j);
        atol
    }

    /// The energy ledger of a state `x_end` reached from `x_start` (both full coupled states).
    pub fn ledger(&self, x_start: &[f64], x_end: &[f64]) -> Vec<LedgerEntry> {
        let n = self.assembly.n_states();
        let e0 = self.assembly.stored_energy_j(&x_start[..n]);
        let e1 = self.assembly.stored_energy_j(&x_end[..n]);
        (0..self.assembly.n_blocks())
            .map(|b| {
                let w = &x_end[n + LEDGER_STATES_PER_BLOCK * b..][..LEDGER_STATES_PER_BLOCK];
                let w0 = &x_start[n + LEDGER_STATES_PER_BLOCK * b..][..LEDGER_STATES_PER_BLOCK];
                LedgerEntry {
                    block: self.assembly.block_name(crate::BlockId(b)).to_owned(),
                    input_j: w[0] - w0[0],
                    output_j: w[1] - w0[1],
                    dissipated_j: w[2] - w0[2],
                    event_loss_j: w[3] - w0[3],
                    stored_change_j: e1[b] - e0[b],
                }
            })
            .collect()
    }
}

/// Energy balance of one block over a run \[J\].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LedgerEntry {
    /// Block instance name.
    pub block: String,
    /// Energy in across the block's ports.
    pub input_j: f64,
    /// Energy out across the block's ports.
    pub output_j: f64,
    /// Energy dissipated (its named losses).
    pub dissipated_j: f64,
    /// Energy removed by resets (venting, hard stops).
    pub event_loss_j: f64,
    /// Change of the block's stored energy.
    pub stored_change_j: f64,
}

impl LedgerEntry {
    /// `input − output − dissipated − event loss − stored change`: zero up to integration error.
    pub fn residual_j(&self) -> f64 {
        self.input_j - self.output_j - self.dissipated_j - self.event_loss_j - self.stored_change_j
    }
}

impl<S: Scenario> HybridSystem for Coupled<'_, S> {
    fn n_states(&self) -> usize {
        self.assembly.n_states() + LEDGER_STATES_PER_BLOCK * self.assembly.n_blocks()
    }

    fn n_quadratures(&self) -> usize {
        LEDGER_STATES_PER_BLOCK * self.assembly.n_blocks()
    }

    fn rhs(&self, t_s: f64, x: &[f64], mode: &[i32], dxdt: &mut [f64]) -> Result<(), EvalError> {
        let n = self.assembly.n_states();
        let scratch = &mut *self.scratch.borrow_mut();
        let Scratch {
            external, flows, ..
        } = scratch;
        self.scenario.external_inputs(t_s, mode, external);
        self.assembly
            .rhs_and_power_flows(t_s, &x[..n], external, &mut dxdt[..n], flows)?;
        for (b, f) in flows.iter().enumerate() {
            let d = &mut dxdt[n + LEDGER_STATES_PER_BLOCK * b..][..LEDGER_STATES_PER_BLOCK];
            d.copy_from_slice(&[f.input_w, f.output_w, f.dissipated_w, 0.0]);
        }
        Ok(())
    }

    /// The model block is the assembly's exact Jacobian ([`Assembly::jacobian`]). The ledger
    /// rows are left zero: the ledger states are quadratures, whose Jacobian rows the
    /// integrator never reads.
    fn jacobian(
        &self,
        t_s: f64,
        x: &[f64],
        mode: &[i32],
        jac: &mut [f64],
    ) -> Result<Jacobian, EvalError> {
        let n = self.assembly.n_states();
        let total = self.n_states();
        let scratch = &mut *self.scratch.borrow_mut();
        let Scratch {
            external,
            model_jacobian: model,
            ..
        } = scratch;
        self.scenario.external_inputs(t_s, mode, external);
        self.assembly.jacobian(t_s, &x[..n], external, model)?;
        for r in 0..n {
            jac[r * total..r * total + n].copy_from_slice(&model[r * n..(r + 1) * n]);
        }
        Ok(Jacobian::Analytic)
    }

    fn n_guards(&self) -> usize {
        self.scenario.n_guards()
    }

    fn guards(&self, t_s: f64, x: &[f64], mode: &[i32], g: &mut [f64]) -> Result<(), EvalError> {
        let n = self.assembly.n_states();
        self.scenario.guards(self.assembly, t_s, &x[..n], mode, g)
    }

    fn guard_direction(&self, guard_idx: usize, mode: &[i32]) -> Crossing {
        self.scenario.guard_direction(guard_idx, mode)
    }

    fn next_time_event(&self, t_s: f64, mode: &[i32]) -> Option<TimeEvent> {
        self.scenario.next_time_event(t_s, mode)
    }

    fn reset(
        &self,
        event: EventKind,
        t_s: f64,
        x: &mut [f64],
        mode: &mut [i32],
    ) -> Result<EventAction, EvalError> {
        let n = self.assembly.n_states();
        let before = self.assembly.stored_energy_j(&x[..n]);
        let action = self
            .scenario
            .reset(self.assembly, event, t_s, &mut x[..n], mode)?;
        let after = self.assembly.stored_energy_j(&x[..n]);
        for (b, (e0, e1)) in before.iter().zip(&after).enumerate() {
            x[n + LEDGER_STATES_PER_BLOCK * b + 3] += e0 - e1;
        }
        Ok(action)
    }
}

/// `|residual| / input`, the measure every named ledger reports (0 when nothing flowed in).
pub(crate) fn relative_residual(residual_j: f64, input_j: f64) -> f64 {
    if input_j == 0.0 {
        0.0
    } else {
        (residual_j / input_j).abs()
    }
}

/// Integrates a coupled model from `start` (for example [`Coupled::initial_state`] with the
/// model's own initial conditions written in) to `t_end_s`, sampling at `output_times_s`, with
/// the backend and method `config` names. Every model's run goes through here.
///
/// # Errors
/// [`SimError::Integration`], naming the time and state where integration failed.
pub fn simulate<S: Scenario>(
    coupled: &Coupled<'_, S>,
    start: &InitialState,
    t_end_s: f64,
    output_times_s: &[f64],
    config: &IntegratorConfig,
) -> Result<Trajectory, SimError> {
    hybrid_ode::integrate(coupled, start, t_end_s, output_times_s, config)
        .map_err(|e| SimError::Integration(Box::new(e)))
}

/// Why a coupled simulation failed.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The model could not be assembled.
    #[error(transparent)]
    Build(#[from] crate::BuildError),
    /// A parameter set was invalid.
    #[error(transparent)]
    Param(#[from] sim_core::ParamError),
    /// The discrete logic could not be composed.
    #[error(transparent)]
    Scenario(#[from] crate::scenario::ScenarioError),
    /// A model evaluation failed outside the integrator (initial conditions, post-processing).
    #[error(transparent)]
    Eval(#[from] EvalError),
    /// The integrator stopped (boxed: the error carries the state where it failed).
    #[error(transparent)]
    Integration(Box<hybrid_ode::IntegrationError>),
}
