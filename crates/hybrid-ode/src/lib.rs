//! Stiff hybrid ODE integration for famsim: diffsol's BDF (and ESDIRK34) behind our own trait,
//! with an event layer we own.
//!
//! The coupled models are stiff (an electrical time constant of about 0.25 ms against strokes of
//! a second) and piecewise: valves open and close, legs hit stops, the relief valve cracks,
//! friction changes sign, the pump switches. This crate integrates such systems. It knows no
//! physics.
//!
//! # The system trait
//!
//! A model implements [`HybridSystem`]: the state size, the right-hand side
//! $\dot x = f(t, x, q)$ with a discrete mode $q$ (a vector of `i32`), optionally an analytic
//! Jacobian $\partial f/\partial x$ (otherwise a directional finite difference is used), guard
//! functions $g_k(t, x, q)$ with a crossing direction ([`Crossing`]), scheduled time events
//! ([`TimeEvent`]), and a reset map applied when an event fires (new mode, possibly new state).
//! Its last states may be declared quadratures ([`HybridSystem::n_quadratures`]: running
//! integrals nothing reads back, an energy ledger say); both backends then integrate them
//! outside the Newton iteration, so the linear algebra is the size of the dynamics alone.
//! The trait speaks `f64`/`i32` slices and [`sim_core::EvalError`] only: no diffsol or nalgebra
//! type crosses it, so a backend can be swapped without touching a model. It is object safe.
//!
//! A run is `integrate(&system, &start, t_end_s, &output_times_s, &config)` (or the
//! [`Integrator`] trait, for code that should not care which backend it gets). It returns a
//! [`Trajectory`]: samples at the requested times, every event (time, which guard or time
//! event, old and new mode, state before and after), and [`Stats`].
//!
//! # Event semantics
//!
//! - **Location.** diffsol locates a sign change of any guard within an accepted step on the
//!   method's dense output (CVODE's Illinois-modified secant), to about
//!   $100\,\varepsilon_{mach}(|t| + h)$ in time.
//! - **Direction filter.** A crossing counts only if [`HybridSystem::guard_direction`] allows
//!   it: [`Crossing::Rising`] needs the guard negative at the start of the step,
//!   [`Crossing::Falling`] positive, [`Crossing::Either`] nonzero. A guard that starts a step at
//!   exactly zero and leaves it is not a crossing. Ignored crossings are counted in
//!   [`Stats::n_crossings_filtered`].
//! - **Reset.** For an accepted crossing at $t^*$ the state is interpolated to $t^*$ (the left
//!   limit), [`HybridSystem::reset`] may change the mode and the state, `dy` is recomputed as
//!   $f(t^*, x^+, q^+)$ in the new mode, and the backend restarts from $(t^*, x^+)$ **at order 1**
//!   (BDF rebuilds its history from `dy`; ESDIRK34 is one-step anyway) with its root finder
//!   re-initialised and a **Jacobian evaluated afresh** at $(t^*, x^+)$ in the new mode (diffsol
//!   through a checkpoint, CVODE on `CVodeReInit`): the old mode's Jacobian would carry
//!   couplings the new mode no longer has into the first Newton corrections. A state whose
//!   derivative is exactly zero in a mode (a stuck mass) then stays bit-for-bit constant. The
//!   first step is re-estimated from the new derivative (Hairer–Nørsett–
//!   Wanner's initial-step rule, as CVODE does on `CVodeReInit`) and capped by the step in use
//!   before the event: a kept step can be longer than the whole next phase of motion.
//! - **Guards that restart at zero.** diffsol sees a crossing only as a strict sign change
//!   between step ends, so a guard reset to zero (a ball on the floor) and crossed back within
//!   the first step would be missed. After every event the layer *arms* each guard within its
//!   band of zero: [`HybridSystem::guard_tolerance`] (default: the most the guard moves when
//!   every state moves by its absolute tolerance) plus what the guard moves within the time
//!   uncertainty of a located root, 100 ε max(|t|, 1). An armed guard counts as exactly zero
//!   (so the direction filter never takes its leaving zero for a crossing, however the model
//!   placed the state), and the sign it leaves zero with (its change along `x + δẋ`) is
//!   recorded. If it has the opposite sign at the end of the first step, the crossing is
//!   located by bisection on the dense output. A root that collapses onto the start of the
//!   step (the dense output never shows the guard leaving: the step was too long to resolve the
//!   excursion, BDF1's interpolant being linear) is **not a crossing**: the step is redone, at
//!   most 1/8 as long, until the excursion is resolved (below the minimum step the root is
//!   taken as found).
//! - **Re-detection rule.** After a reset a guard can sit within rounding of zero and fire again
//!   at the same instant. A detection of the *same guard* as the previous event, within
//!   [`IntegratorConfig::redetection_window_s`] (default 10 ns) of it, whose reset would change
//!   *neither the mode nor the state*, is dropped ([`Stats::n_redetections_dropped`]).
//! - **Time events** are first-class: [`HybridSystem::next_time_event`] is asked after every
//!   event, and the backend stops exactly at that time (`set_stop_time`), where the reset is
//!   applied as for a guard. Time events at or after `t_end_s` are not applied.
//! - **Zeno rule.** More than [`ZenoGuard::max_events`] events (default 100) within any window
//!   of [`ZenoGuard::window_s`] (default 1 ns) stop the run with [`IntegrationError::Zeno`],
//!   instead of letting it grind (a ball with restitution < 1 bounces infinitely often before
//!   its accumulation time). So does a **burst** at a single instant: more than
//!   [`ZenoGuard::max_burst`] (default 10) events of one guard, each within
//!   [`IntegratorConfig::redetection_window_s`] of the burst's first; the error names the guard
//!   ([`IntegrationError::Zeno`]'s `event`) and the time.
//! - A sample requested at exactly an event time holds the state before the event.
//! - **Limitation.** As in every integrator that tests guards at step ends, a guard that
//!   crosses zero an even number of times within one step (and did not start it at zero) is not
//!   seen. Guards should change sign once per physical event, and the model should not make
//!   steps so long that a whole excursion fits inside one; there is no maximum step setting.
//! - **Resets must tolerate noise.** The state handed to a reset is the located root to within
//!   the tolerance, so a reset should depend on signs robustly (a bouncing ball should set
//!   `v = e |v|`, not `v = -e v`).
//!
//! # Contacts
//!
//! A stop, a floor or a stick band is robust when the model follows **the reset rule**:
//!
//! 1. *Set the contact velocity by its direction, not by flipping it*: `v := −e |v|` away from
//!    the stop (never `v := −e v`), so a detection handed a state already moving away still
//!    sends it away.
//! 2. *End the chatter physically*: below a rest velocity (`|v| < v_rest`) switch to a rest
//!    mode, `v := 0`, and there write derivatives that are **exactly** zero for the frozen
//!    states (`ẋ = 0`, `v̇ = 0`, not `v` times something small): the layer then keeps them bit
//!    for bit, and a guard on them cannot fire by drift. Leave the rest mode through a guard on
//!    the force (breakaway), not on the velocity.
//! 3. *Measure the contact from the stop*: make the state a guard reads near contact the gap
//!    itself (`y = x − x_max`, not `x`), so that its tolerance there is the absolute `atol_y`
//!    and can be set below the smallest bounce that matters. With `x` near 0.03 m the error
//!    test allows `rtol · 0.03` m, and bounces below that are not resolved (the count then
//!    depends on the tolerance: 83 / 99 / 117 impacts at rtol 1e-6 / 1e-8 / 1e-10 in the test
//!    below, 142 at each with the gap and `atol_y` = 1e-18 m).
//! 4. *Give guards a scale*: a guard in SI units of the quantity it tests (metres, newtons) has
//!    a sensible default band; if it is scaled otherwise, set
//!    [`HybridSystem::guard_tolerance`].
//!
//! The layer is robust even when a model breaks rule 1: a bounce below the resolution of the
//! dense output is never reported at the step start (the step is redone shorter), and a
//! guard that keeps firing at one instant stops the run with the Zeno burst error instead of
//! passing the stop. With e = 0.9 and `v_rest` = 1e-6 m/s a stop gives the same number of
//! impacts (142) at rtol 1e-6, 1e-8 and 1e-10 with either form of the reset, never passes the
//! stop by more than 5e-15 m, and comes to rest at times that agree to 1.1e-6 s
//! (`tests/it/contacts.rs`).
//!
//! # Backends
//!
//! [`Diffsol`] (the default behind [`integrate`]) uses diffsol 0.19.0 with nalgebra dense LU:
//! [`Method::Bdf`], variable order 1–5 (the default), or [`Method::Esdirk34`], SDIRK with the
//! ESDIRK34 tableau. The accepted-step budget is set from [`IntegratorConfig::max_steps`] (it is
//! cumulative over the whole run; diffsol's default of 5000 is far too small).
//!
//! `Cvode` (cargo feature `cvode`, off by default: building it needs cmake and libclang) runs
//! SUNDIALS CVODE 7.1 (vendored by `sundials-sys`; the CVODES library, which adds the pure
//! quadratures used for [`HybridSystem::n_quadratures`]): BDF orders 1–5, Newton with the dense
//! direct solver, the same dense Jacobian (analytic when provided), CVODE's root finding on every
//! guard, and the same event layer, so the direction filter, resets, order-1 restarts
//! (`CVodeReInit`), re-detection and Zeno rules are identical. It ignores
//! [`IntegratorConfig::method`]. It is the cross-check and the benchmark baseline.
//!
//! Both backends fill the same [`Stats`]: steps, rejected steps, Newton iterations and failures,
//! right-hand-side and Jacobian evaluations (counted by the event layer, so alike), and LU
//! factorisations (diffsol's linear-solver setups, CVODE's `nsetups`).
//!
//! # Errors
//!
//! Every failure is an [`IntegrationError`] naming the time and the state: step size too
//! small, Newton convergence failures, error-test failures, step budget, a model error that
//! persists ([`EvalError::OutOfDomain`](sim_core::EvalError::OutOfDomain) and non-finite
//! derivatives are first retried with smaller steps), a non-finite derivative
//! ([`IntegrationError::NonFiniteDerivative`]), Zeno. NaN is never passed on silently.
//!
//! # Units
//!
//! Time is in seconds; states and tolerances are in whatever SI units the model uses, with one
//! absolute tolerance per state.
//!
//! # Example
//!
//! Exponential decay $\dot x = -x$ with a guard that halves the state each time it falls
//! through 0.5, and a time event at 1 s that sets the mode to 1:
//!
//! ```
//! use hybrid_ode::{
//!     integrate, Crossing, EventAction, EventKind, HybridSystem, InitialState,
//!     IntegratorConfig, TimeEvent,
//! };
//! use sim_core::EvalError;
//!
//! struct Decay;
//!
//! impl HybridSystem for Decay {
//!     fn n_states(&self) -> usize { 1 }
//!     fn rhs(&self, _t_s: f64, x: &[f64], _mode: &[i32], dxdt: &mut [f64]) -> Result<(), EvalError> {
//!         dxdt[0] = -x[0];
//!         Ok(())
//!     }
//!     fn n_guards(&self) -> usize { 1 }
//!     fn guards(&self, _t_s: f64, x: &[f64], _mode: &[i32], g: &mut [f64]) -> Result<(), EvalError> {
//!         g[0] = x[0] - 0.5;
//!         Ok(())
//!     }
//!     fn guard_direction(&self, _guard_idx: usize, _mode: &[i32]) -> Crossing { Crossing::Falling }
//!     fn next_time_event(&self, t_s: f64, _mode: &[i32]) -> Option<TimeEvent> {
//!         (t_s < 1.0).then_some(TimeEvent { t_s: 1.0, id: 7 })
//!     }
//!     fn reset(&self, event: EventKind, _t_s: f64, x: &mut [f64], mode: &mut [i32])
//!         -> Result<EventAction, EvalError> {
//!         match event {
//!             EventKind::Guard(_) => x[0] *= 0.5,
//!             EventKind::Time(_) => mode[0] = 1,
//!         }
//!         Ok(EventAction::Continue)
//!     }
//! }
//!
//! let start = InitialState { t_s: 0.0, x: vec![1.0], mode: vec![0] };
//! let config = IntegratorConfig::new(1e-8, vec![1e-10]);
//! let run = integrate(&Decay, &start, 2.0, &[0.5, 2.0], &config).unwrap();
//!
//! // The guard fires at ln 2 (x = 0.5, halved to 0.25); the time event at 1 s.
//! assert_eq!(run.events.len(), 2);
//! assert!((run.events[0].t_s - std::f64::consts::LN_2).abs() < 1e-6);
//! assert_eq!(run.events[1].event, EventKind::Time(7));
//! assert_eq!(run.final_mode, vec![1]);
//! // x(2) = 0.25 e^{-(2 - ln 2)}
//! let expected = 0.25 * (-(2.0 - std::f64::consts::LN_2)).exp();
//! assert!((run.final_x[0] - expected).abs() < 1e-6);
//! ```
#![warn(rustdoc::broken_intra_doc_links)]
// An `IntegrationError` ends a run, once: its size (it carries the state and the model's error)
// costs nothing on the hot path, and boxing would make matching on it clumsier for callers.
#![allow(clippy::result_large_err)]

mod config;
#[cfg(feature = "cvode")]
mod cvode;
mod diffsol_backend;
mod driver;
mod error;
mod system;
mod trajectory;

/// Where a run starts.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InitialState {
    /// Initial time \[s\].
    pub t_s: f64,
    /// Initial continuous state (length [`HybridSystem::n_states`]).
    pub x: Vec<f64>,
    /// Initial discrete mode (any length; the integrator keeps it).
    pub mode: Vec<i32>,
}

/// An integration backend. Implemented by [`Diffsol`] and, with the `cvode` feature, `Cvode`.
pub trait Integrator {
    /// Integrates `system` from `start` to `t_end_s` \[s\], sampling the state at
    /// `output_times_s` (non-decreasing, within `[start.t_s, t_end_s]`).
    ///
    /// # Errors
    ///
    /// See [`IntegrationError`]; invalid settings are reported before any step.
    fn integrate(
        &self,
        system: &dyn HybridSystem,
        start: &InitialState,
        t_end_s: f64,
        output_times_s: &[f64],
        config: &IntegratorConfig,
    ) -> Result<Trajectory, IntegrationError>;
}

/// Integrates with the backend [`IntegratorConfig::backend`] names ([`Diffsol`] by default).
/// See [`Integrator::integrate`].
///
/// # Errors
///
/// See [`IntegrationError`]; [`BackendKind::Cvode`] without the `cvode` feature is
/// [`IntegrationError::BackendNotBuilt`].
pub fn integrate(
    system: &dyn HybridSystem,
    start: &InitialState,
    t_end_s: f64,
    output_times_s: &[f64],
    config: &IntegratorConfig,
) -> Result<Trajectory, IntegrationError> {
    match config.backend {
        BackendKind::Diffsol => Diffsol.integrate(system, start, t_end_s, output_times_s, config),
        #[cfg(feature = "cvode")]
        BackendKind::Cvode => Cvode.integrate(system, start, t_end_s, output_times_s, config),
        #[cfg(not(feature = "cvode"))]
        BackendKind::Cvode => Err(IntegrationError::BackendNotBuilt {
            backend: BackendKind::Cvode,
            feature: "cvode",
        }),
    }
}

pub use config::{
    BackendKind, IntegratorConfig, LinearSolver, Method, SPARSE_LU_MIN_STATES, ZenoGuard,
};
#[cfg(feature = "cvode")]
pub use cvode::Cvode;
pub use diffsol_backend::Diffsol;
pub use error::{BackendFailure, IntegrationError};
pub use system::{Crossing, EventAction, EventKind, HybridSystem, Jacobian, TimeEvent};
pub use trajectory::{EventRecord, Sample, Stats, Trajectory};
