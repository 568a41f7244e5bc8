//! The system side of the integrator boundary: [`HybridSystem`] and its event vocabulary.

use serde::{Deserialize, Serialize};
use sim_core::EvalError;

/// A stiff hybrid ODE `ẋ = f(t, x, q)` with a discrete mode `q`, guards and resets, whose last
/// states may be quadratures ([`HybridSystem::n_quadratures`]).
///
/// This is the only thing the integrator knows about a model. It speaks `f64` and `i32` slices
/// only, so no linear-algebra or backend type leaks into model crates, and it is object safe, so
/// `coupled-sim` can pass `&dyn HybridSystem`.
///
/// - `t_s` is time \[s\]; `x` is the continuous state (length [`HybridSystem::n_states`]); `mode`
///   is the discrete mode `q`, a vector of integers whose length the caller fixes with the
///   initial mode (one entry per switching subsystem, say). The integrator never interprets the
///   mode: it passes it in, and records it before and after every event.
/// - Slice lengths are the caller's contract (the integrator always passes the right lengths).
///
/// Required: [`n_states`](HybridSystem::n_states) and [`rhs`](HybridSystem::rhs). Everything
/// else has a correct default: no analytic Jacobian (a directional finite difference is used), no
/// guards, no time events, and a reset that changes nothing.
pub trait HybridSystem {
    /// Number of continuous states `n`, quadratures included.
    fn n_states(&self) -> usize;

    /// How many of the last states are **quadratures** (default 0): running integrals
    /// `q̇ = f_q(t, x, mode)` of the other states, which no derivative, Jacobian column or guard
    /// reads back. An energy ledger is the typical case.
    ///
    /// A backend integrates quadratures outside its Newton iteration (diffsol's integrated
    /// outputs, CVODE's `CVodeQuadInit`), so its linear algebra is done on the `n − n_q`
    /// remaining states only, while the quadratures stay in the error test with their own
    /// `atol` entries. Everything the system sees and returns keeps the full length `n`:
    /// `rhs` writes every derivative, `reset` may change quadratures (an event loss added to a
    /// ledger), samples and events hold full states. During a step the quadrature entries of
    /// the `x` passed to `rhs`, `jacobian` and `guards` are those of the last accepted step,
    /// not the trial values, which is why nothing may depend on them; the Jacobian's
    /// quadrature rows are never read.
    ///
    /// The integrator checks the claim once at the start (perturbing the quadratures must
    /// change no other derivative, no guard and no Jacobian column) and reports
    /// [`IntegrationError::InvalidSetting`](crate::IntegrationError::InvalidSetting) for
    /// `n_quadratures` otherwise. At least one state must be left that is not a quadrature.
    fn n_quadratures(&self) -> usize {
        0
    }

    /// Right-hand side: writes `dxdt = f(t, x, q)`.
    ///
    /// # Errors
    ///
    /// [`EvalError::OutOfDomain`] is recoverable: the integrator rejects the trial step and
    /// retries with a smaller one, and reports the error only if it cannot get past it. Any other
    /// [`EvalError`] stops the integration. A non-finite entry written into `dxdt` is treated like
    /// `OutOfDomain` (retry smaller) and is reported as
    /// [`IntegrationError::NonFiniteDerivative`](crate::IntegrationError::NonFiniteDerivative)
    /// if it persists; it is never passed on.
    fn rhs(&self, t_s: f64, x: &[f64], mode: &[i32], dxdt: &mut [f64]) -> Result<(), EvalError>;

    /// Analytic Jacobian `∂f/∂x`, written row-major into `jac` (`jac[row * n + col]`), whose
    /// rows of the states that are not quadratures are zeroed before the call (the quadrature
    /// rows are never read, and may hold what an earlier call wrote there).
    ///
    /// Return [`Jacobian::Analytic`] after writing it. The default returns
    /// [`Jacobian::NotProvided`] and writes nothing; the integrator then uses the directional
    /// finite difference `J v ≈ (f(x + εv) − f(x)) / ε` with
    /// `ε = √ε_mach / max_j(|v_j| / max(|x_j|, atol_j / rtol))`, so no component moves by more
    /// than √ε_mach of its typical size.
    /// The answer is asked once per run, at the initial point, and must not change.
    ///
    /// # Errors
    ///
    /// As for [`HybridSystem::rhs`].
    fn jacobian(
        &self,
        t_s: f64,
        x: &[f64],
        mode: &[i32],
        jac: &mut [f64],
    ) -> Result<Jacobian, EvalError> {
        let _ = (t_s, x, mode, jac);
        Ok(Jacobian::NotProvided)
    }

    /// The structural pattern of the analytic Jacobian among the states that are not
    /// quadratures: every `(row, col)` with `row, col < n_states − n_quadratures` at which
    /// [`HybridSystem::jacobian`] can ever write a non-zero, in any mode (a superset is allowed
    /// and costs only fill). Default `None`: no pattern, and the dense LU is used.
    ///
    /// With a pattern, a run whose Newton system is large enough factorises it with a sparse LU
    /// ([`LinearSolver`](crate::LinearSolver)). The integrator checks at the start that the
    /// Jacobian there has no non-zero outside the pattern, and reports
    /// [`IntegrationError::InvalidSetting`](crate::IntegrationError::InvalidSetting) for
    /// `jacobian_pattern` otherwise. Asked once per run.
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        None
    }

    /// Number of guard functions (default 0).
    fn n_guards(&self) -> usize {
        0
    }

    /// Guard functions: writes `g_k(t, x, q)` for `k < n_guards()`. A zero crossing of `g_k` in
    /// the direction [`HybridSystem::guard_direction`] allows is an event, and the integrator
    /// then calls [`HybridSystem::reset`] with [`EventKind::Guard`]`(k)`.
    ///
    /// A guard that is inactive in the current mode should write a constant (for example
    /// `1.0`). Guards should be continuous in `(t, x)` within a mode.
    ///
    /// # Errors
    ///
    /// Any error stops the integration with
    /// [`IntegrationError::Guard`](crate::IntegrationError::Guard).
    fn guards(&self, t_s: f64, x: &[f64], mode: &[i32], g: &mut [f64]) -> Result<(), EvalError> {
        let _ = (t_s, x, mode, g);
        Ok(())
    }

    /// Absolute tolerance of guard `guard_idx` \[the guard's unit\], or `None` (the default) for
    /// the event layer's own estimate: the most the guard can move when every state moves by its
    /// absolute tolerance, `Σ_j |g(t, x + atol_j e_j) − g(t, x)|`, evaluated where it is needed.
    ///
    /// The event layer uses it for guards that restart at zero after an event: a guard within
    /// this band of zero (widened by what it moves within a located root's time uncertainty)
    /// counts as exactly zero, and its leaving zero is never a crossing; see "Guards that
    /// restart at zero" and "Contacts" in the crate documentation. Must be finite and
    /// non-negative; `Some(0.0)` leaves only the root-time term.
    fn guard_tolerance(&self, guard_idx: usize) -> Option<f64> {
        let _ = guard_idx;
        None
    }

    /// Which crossings of guard `guard_idx` are events in mode `mode` (default
    /// [`Crossing::Either`]). Crossings in the other direction are ignored.
    fn guard_direction(&self, guard_idx: usize, mode: &[i32]) -> Crossing {
        let _ = (guard_idx, mode);
        Crossing::Either
    }

    /// The next scheduled (time) event strictly after `t_s` in mode `mode`, if any (default
    /// none). The integrator stops exactly at its time and calls [`HybridSystem::reset`] with
    /// [`EventKind::Time`]`(id)`. It asks again after every event, so a schedule may depend on
    /// the mode. Time events at or after the end of the run are not applied.
    fn next_time_event(&self, t_s: f64, mode: &[i32]) -> Option<TimeEvent> {
        let _ = (t_s, mode);
        None
    }

    /// Applies an event at time `t_s`: may change the mode and the state in place (a reset map),
    /// and says whether the integration goes on. The default changes nothing and continues.
    ///
    /// `x` holds the state at the event (the left limit) on entry.
    ///
    /// # Errors
    ///
    /// Any error stops the integration with
    /// [`IntegrationError::Reset`](crate::IntegrationError::Reset).
    fn reset(
        &self,
        event: EventKind,
        t_s: f64,
        x: &mut [f64],
        mode: &mut [i32],
    ) -> Result<EventAction, EvalError> {
        let _ = (event, t_s, x, mode);
        Ok(EventAction::Continue)
    }
}

/// Whether [`HybridSystem::jacobian`] wrote an analytic Jacobian.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Jacobian {
    /// `jac` holds `∂f/∂x`, row-major.
    Analytic,
    /// Nothing was written; use finite differences.
    NotProvided,
}

/// The crossing direction of a guard that counts as an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Crossing {
    /// From negative to positive.
    Rising,
    /// From positive to negative.
    Falling,
    /// Either way.
    Either,
}

impl Crossing {
    /// Whether a crossing whose guard value was `g_before` before it is accepted.
    pub(crate) fn accepts(self, g_before: f64) -> bool {
        match self {
            Crossing::Rising => g_before < 0.0,
            Crossing::Falling => g_before > 0.0,
            Crossing::Either => true,
        }
    }
}

/// Which event fired.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum EventKind {
    /// A zero crossing of guard `k` (index into [`HybridSystem::guards`]).
    Guard(usize),
    /// A scheduled time event, with the `id` its [`TimeEvent`] gave.
    Time(usize),
}

/// A scheduled event: the integrator stops exactly at `t_s`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TimeEvent {
    /// When \[s\].
    pub t_s: f64,
    /// The system's own identifier, handed back in [`EventKind::Time`].
    pub id: usize,
}

/// What the integration does after an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum EventAction {
    /// Go on integrating.
    Continue,
    /// Stop here; the trajectory ends at the event.
    Stop,
}
