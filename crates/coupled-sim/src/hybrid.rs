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
//! After them come the integrals of every block's power channels
//! ([`sim_core::EnergyAccounting::power_channels`]), blocks in order, each block's channels in
//! its declared order: `∫ p_c dt` [J]. The loss channels of a block split its `W_diss` by name
//! (copper, relief, braid friction, ...); meter channels measure powers that are not losses
//! (the hydraulic work at a muscle inlet, the lift work). [`LedgerEntry::channels`] reports
//! them.
//!
//! All ledger and channel states are declared quadratures ([`HybridSystem::n_quadratures`]):
//! nothing reads them back, so the integrator keeps them out of its Newton system (its LU is
//! the assembly's size, 9 states for the robot) while they stay in its error test.
//!
//! **A negative loss is an error.** A loss channel whose integral over a ledger's interval is
//! below `−`[`LOSS_NOISE_RTOL`]` · T − 1e-12 J`, with `T` the model's energy throughput (the
//! largest `|W_in| + |W_out| + W_diss + |W_event|` of any block over the interval), is a
//! modelling error (a loss that returns energy), reported by [`Coupled::ledger`] as
//! [`NegativeLoss`] naming the block, the channel and the energy. The scale is the model's, not
//! the block's: all ledger quadratures share one absolute tolerance set for the model's energy
//! scale, so the integration error of a nearly idle block's channel (a relief that barely
//! opens in a Fig. 52 cycle: −5e-10 J over a window with joules of input) is set by the model.
//! The instantaneous value is not tested: at a located event the integrator's last trial step
//! may overshoot a crossing by its tolerance (a friction power a hair negative while the
//! velocity crosses zero), which is integration noise, not a modelling error.

use hybrid_ode::{
    Crossing, EventAction, EventKind, HybridSystem, InitialState, IntegratorConfig, Jacobian,
    TimeEvent, Trajectory,
};
use serde::Serialize;
use sim_core::limits;
use sim_core::{ChannelKind, EvalError, ParamError, PowerFlows, Readable, validate};
use std::cell::RefCell;

use crate::assembly::Assembly;

/// Ledger states per block: input, output, dissipated, event loss.
pub const LEDGER_STATES_PER_BLOCK: usize = 4;

/// How far below zero a loss channel's integral may be, relative to the model's energy
/// throughput (module docs), before [`Coupled::ledger`] reports it as a [`NegativeLoss`] (module docs): far
/// above the quadratures' integration error (relative tolerances 1e-6 and tighter), far below
/// any real modelling error (a sign error is of the order of the throughput itself).
pub const LOSS_NOISE_RTOL: f64 = 1e-6;

/// Absolute floor of the negative-loss threshold \[J\] (a block through which nothing flowed).
const LOSS_NOISE_ATOL_J: f64 = 1e-12;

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
    channels: Vec<f64>,
    model_jacobian: Vec<f64>,
}

impl<'a, S: Scenario> Coupled<'a, S> {
    /// Couples `scenario` to `assembly`.
    pub fn new(assembly: &'a Assembly, scenario: &'a S) -> Coupled<'a, S> {
        let n = assembly.n_states();
        let scratch = Scratch {
            external: vec![0.0; assembly.n_external()],
            flows: vec![PowerFlows::default(); assembly.n_blocks()],
            channels: vec![0.0; assembly.n_channels()],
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

    /// What state `component` of the full state vector is, for error messages: the block and
    /// signal of an assembly state, or the ledger integral it is.
    pub fn state_label(&self, component: usize) -> String {
        let signals = self.assembly.state_signals();
        match signals.get(component) {
            Some((block, signal)) => format!(
                "state `{}` [{}] of block `{block}`",
                signal.name, signal.unit
            ),
            None => format!(
                "energy-ledger integral {} (after the {} block states)",
                component - signals.len(),
                signals.len()
            ),
        }
    }

    /// Absolute tolerances: `model_atol` for the assembly's states (one per state) followed by
    /// `ledger_atol_j` for every ledger and channel integral.
    pub fn atol(&self, model_atol: &[f64], ledger_atol_j: f64) -> Vec<f64> {
        let mut atol = model_atol.to_vec();
        atol.resize(self.n_states(), ledger_atol_j);
        atol
    }

    /// Index of the first channel integral in the full coupled state.
    fn channel_start(&self) -> usize {
        self.assembly.n_states() + LEDGER_STATES_PER_BLOCK * self.assembly.n_blocks()
    }

    /// The energy ledger of a state `x_end` reached from `x_start` (both full coupled states),
    /// per block and per channel.
    ///
    /// # Errors
    /// [`NegativeLoss`] for the first loss channel whose integral is below the noise threshold
    /// (module docs).
    pub fn ledger(&self, x_start: &[f64], x_end: &[f64]) -> Result<Vec<LedgerEntry>, NegativeLoss> {
        let n = self.assembly.n_states();
        let e0 = self.assembly.stored_energy_j(&x_start[..n]);
        let e1 = self.assembly.stored_energy_j(&x_end[..n]);
        let delta = |k: usize| x_end[k] - x_start[k];
        let c0 = self.channel_start();
        let entries = (0..self.assembly.n_blocks())
            .map(|b| {
                let w = |k: usize| delta(n + LEDGER_STATES_PER_BLOCK * b + k);
                let id = crate::BlockId(b);
                let (offset, declared) = self.assembly.channels(id);
                LedgerEntry {
                    block: self.assembly.block_name(id).to_owned(),
                    input_j: w(0),
                    output_j: w(1),
                    dissipated_j: w(2),
                    event_loss_j: w(3),
                    stored_change_j: e1[b] - e0[b],
                    channels: declared
                        .iter()
                        .enumerate()
                        .map(|(k, c)| ChannelEnergy {
                            name: c.name,
                            kind: c.kind,
                            energy_j: delta(c0 + offset + k),
                        })
                        .collect(),
                }
            })
            .collect::<Vec<_>>();
        let throughput_j = entries
            .iter()
            .map(LedgerEntry::throughput_j)
            .fold(0.0, f64::max);
        let threshold_j = LOSS_NOISE_RTOL * throughput_j + LOSS_NOISE_ATOL_J;
        for entry in &entries {
            entry.check_losses(threshold_j)?;
        }
        Ok(entries)
    }
}

/// The integral of one power channel of a block over a run \[J\].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelEnergy {
    /// Channel name (`"copper_loss"`).
    pub name: &'static str,
    /// Loss (part of the block's `dissipated_j`) or meter.
    pub kind: ChannelKind,
    /// `∫ p dt` over the run.
    pub energy_j: f64,
}

/// A loss channel that integrated to a negative energy beyond integration noise (module docs):
/// a modelling error, reported by [`Coupled::ledger`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "block `{block}`: loss channel `{channel}` integrated to {energy_j:e} J, below the noise \
     threshold -{threshold_j:e} J (a loss never returns energy)"
)]
pub struct NegativeLoss {
    /// Block instance name.
    pub block: String,
    /// The channel.
    pub channel: &'static str,
    /// Its integral \[J\].
    pub energy_j: f64,
    /// The threshold's magnitude for this ledger \[J\].
    pub threshold_j: f64,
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
    /// The integrals of the block's power channels, in its declared order (the loss channels
    /// sum to `dissipated_j` up to integration error).
    pub channels: Vec<ChannelEnergy>,
}

impl LedgerEntry {
    /// The integral of channel `name` \[J\], if the block has it.
    pub fn channel_j(&self, name: &str) -> Option<f64> {
        self.channels
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.energy_j)
    }

    /// The sum of the loss channels \[J\] (equal to `dissipated_j` up to integration error).
    pub fn named_losses_j(&self) -> f64 {
        self.channels
            .iter()
            .filter(|c| c.kind == ChannelKind::Loss)
            .map(|c| c.energy_j)
            .sum()
    }

    /// `|input| + |output| + |dissipated| + |event loss|` \[J\].
    fn throughput_j(&self) -> f64 {
        self.input_j.abs() + self.output_j.abs() + self.dissipated_j.abs() + self.event_loss_j.abs()
    }

    /// [`NegativeLoss`] for the first loss channel below `−threshold_j` (or NaN).
    fn check_losses(&self, threshold_j: f64) -> Result<(), NegativeLoss> {
        match self.channels.iter().find(|c| {
            c.kind == ChannelKind::Loss && (c.energy_j < -threshold_j || c.energy_j.is_nan())
        }) {
            Some(c) => Err(NegativeLoss {
                block: self.block.clone(),
                channel: c.name,
                energy_j: c.energy_j,
                threshold_j,
            }),
            None => Ok(()),
        }
    }

    /// `input − output − dissipated − event loss − stored change`: zero up to integration error.
    pub fn residual_j(&self) -> f64 {
        self.input_j - self.output_j - self.dissipated_j - self.event_loss_j - self.stored_change_j
    }
}

impl<S: Scenario> HybridSystem for Coupled<'_, S> {
    fn n_states(&self) -> usize {
        self.channel_start() + self.assembly.n_channels()
    }

    fn n_quadratures(&self) -> usize {
        LEDGER_STATES_PER_BLOCK * self.assembly.n_blocks() + self.assembly.n_channels()
    }

    fn rhs(&self, t_s: f64, x: &[f64], mode: &[i32], dxdt: &mut [f64]) -> Result<(), EvalError> {
        let n = self.assembly.n_states();
        let scratch = &mut *self.scratch.borrow_mut();
        let Scratch {
            external,
            flows,
            channels,
            ..
        } = scratch;
        self.scenario.external_inputs(t_s, mode, external);
        self.assembly.rhs_and_power_flows(
            t_s,
            &x[..n],
            external,
            &mut dxdt[..n],
            flows,
            channels,
        )?;
        for (b, f) in flows.iter().enumerate() {
            let d = &mut dxdt[n + LEDGER_STATES_PER_BLOCK * b..][..LEDGER_STATES_PER_BLOCK];
            d.copy_from_slice(&[f.input_w, f.output_w, f.dissipated_w, 0.0]);
        }
        dxdt[self.channel_start()..].copy_from_slice(channels);
        Ok(())
    }

    /// The model block is the assembly's exact Jacobian ([`Assembly::jacobian`]). The ledger
    /// and channel rows are left zero: those states are quadratures, whose Jacobian rows the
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

    /// The assembly's structural pattern ([`Assembly::jacobian_pattern`]): its states are the
    /// ones that are not quadratures.
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        Some(self.assembly.jacobian_pattern())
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
/// [`SimError::Param`] for run settings outside their physical range ([`check_run`]);
/// [`SimError::Integration`], naming the time and state where integration failed.
pub fn simulate<S: Scenario>(
    coupled: &Coupled<'_, S>,
    start: &InitialState,
    t_end_s: f64,
    output_times_s: &[f64],
    config: &IntegratorConfig,
) -> Result<Trajectory, SimError> {
    check_run(start.t_s, t_end_s, output_times_s.len(), config.rtol)?;
    hybrid_ode::integrate(coupled, start, t_end_s, output_times_s, config).map_err(|error| {
        SimError::Integration {
            at: error.component().map(|c| coupled.state_label(c)),
            error: Box::new(error),
        }
    })
}

/// Checks the settings of one run against their physical ranges (issue 19): a run lasts
/// between [`limits::DURATION_S`]'s 1 µs and 1e6 s after `t0_s` (`t_end_s = 1e-300` is no run
/// an integrator can take a step of), holds at most [`limits::SAMPLES_PER_RUN`] samples and
/// uses a relative tolerance within [`limits::RTOL`].
///
/// # Errors
/// [`ParamError::OutOfRange`] naming `t_end_s`, `output_times_s` (its length) or `rtol`.
pub fn check_run(t0_s: f64, t_end_s: f64, n_samples: usize, rtol: f64) -> Result<(), ParamError> {
    let span = limits::DURATION_S;
    validate::in_closed("t_end_s", t_end_s, t0_s + span.min, t0_s + span.max)?;
    validate::in_closed(
        "output_times_s",
        n_samples as f64,
        0.0,
        limits::SAMPLES_PER_RUN.max,
    )?;
    validate::within("rtol", rtol, limits::RTOL)?;
    Ok(())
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
    /// The integrator stopped on valid input. The message names the time and, where one
    /// state is at fault (a non-finite state or derivative), its block and signal; a model
    /// error names its block through the [`EvalError`]. It never prints the state vector
    /// (`error`'s `state` field holds it).
    #[error("{error}{}", at.as_ref().map(|a| format!(", at {a}")).unwrap_or_default())]
    Integration {
        /// The integrator's error (boxed: it carries the state where it failed).
        error: Box<hybrid_ode::IntegrationError>,
        /// The state at fault, named ([`Coupled::state_label`]), where one is.
        at: Option<String>,
    },
    /// A run whose energy ledger does not close (issue 19): `|residual| / energy in` above
    /// the threshold of [`LEDGER_RESIDUAL_FLOOR`](crate::model::LEDGER_RESIDUAL_FLOOR).
    #[error(
        "the energy ledger does not close: residual {} J of {} J in, relative {} above the \
         threshold {}",
        Readable(*.residual_j),
        Readable(*.input_j),
        Readable(*.relative_residual),
        Readable(*.threshold)
    )]
    LedgerNotClosed {
        /// `|residual| / energy in`.
        relative_residual: f64,
        /// The threshold it exceeds.
        threshold: f64,
        /// The residual \[J\].
        residual_j: f64,
        /// The energy in \[J\].
        input_j: f64,
    },
    /// A result outside the range its definition allows (an efficiency outside `[0, 1]`),
    /// which no valid run can produce: the run is refused instead of the number printed.
    #[error(
        "result `{name}` = {} is outside its physical range [{}, {}]",
        Readable(*.value),
        Readable(*.min),
        Readable(*.max)
    )]
    Unphysical {
        /// The metric's name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// Lower end of its range.
        min: f64,
        /// Upper end of its range.
        max: f64,
    },
    /// A loss channel integrated to a negative energy (a modelling error).
    #[error(transparent)]
    NegativeLoss(#[from] NegativeLoss),
}
