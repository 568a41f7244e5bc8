//! [`IntegrationError`]: every way a run can fail, each naming the time and the state.
//!
//! Messages name the time and, where one is at fault, the state component; they never print
//! the state vector (a robot's has dozens of entries, ledger quadratures included). The vector
//! stays in the error's `state` field for a caller that maps components to names.

use sim_core::{EvalError, Readable};

use crate::system::EventKind;

/// Why an integration run failed.
///
/// Every failure during time stepping names the time `t_s` \[s\] and holds the continuous state
/// `state` where it happened (for right-hand-side failures, the point at which the model was
/// evaluated); [`IntegrationError::t_s`] and [`IntegrationError::component`] read them.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntegrationError {
    /// A configuration or initial-value number out of range (tolerances, step limits, times).
    #[error(
        "invalid setting `{name}`{} = {}: must be {requirement}",
        index.map(|i| format!("[{i}]")).unwrap_or_default(),
        Readable(*.value)
    )]
    InvalidSetting {
        /// Which setting.
        name: &'static str,
        /// For per-state settings, the state index.
        index: Option<usize>,
        /// The offending value.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// [`IntegratorConfig::backend`](crate::IntegratorConfig) names a backend this build does
    /// not have.
    #[error("backend {backend:?} is not built: enable hybrid-ode's `{feature}` feature")]
    BackendNotBuilt {
        /// The backend asked for.
        backend: crate::BackendKind,
        /// The cargo feature that builds it.
        feature: &'static str,
    },
    /// A vector of the wrong length (initial state, `atol`).
    #[error("`{name}` has length {found}, expected {expected}")]
    WrongLength {
        /// Which vector.
        name: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// The step size fell below [`IntegratorConfig::min_step_s`](crate::IntegratorConfig).
    #[error("step size too small at t = {} s (h = {h_s:e} s)", Readable(*.t_s))]
    StepSizeTooSmall {
        /// Time of failure \[s\].
        t_s: f64,
        /// Last step size tried \[s\].
        h_s: f64,
        /// State at `t_s`.
        state: Vec<f64>,
    },
    /// Newton's iteration failed to converge too many times within one step.
    #[error(
        "newton iteration failed {n_failures} times in one step at t = {} s",
        Readable(*.t_s)
    )]
    ConvergenceFailure {
        /// Time of failure \[s\].
        t_s: f64,
        /// Convergence failures within the step.
        n_failures: usize,
        /// State at `t_s`.
        state: Vec<f64>,
    },
    /// The local error test failed too many times within one step.
    #[error("local error test failed {n_failures} times at t = {} s", Readable(*.t_s))]
    ErrorTestFailures {
        /// Time of failure \[s\].
        t_s: f64,
        /// Error-test failures counted by the backend.
        n_failures: usize,
        /// State at `t_s`.
        state: Vec<f64>,
    },
    /// The step budget [`IntegratorConfig::max_steps`](crate::IntegratorConfig) is used up.
    #[error("step budget of {max_steps} steps exhausted at t = {} s", Readable(*.t_s))]
    StepBudgetExhausted {
        /// Time reached \[s\].
        t_s: f64,
        /// The budget.
        max_steps: usize,
        /// State at `t_s`.
        state: Vec<f64>,
    },
    /// The right-hand side (or its Jacobian) returned an error the integrator could not get past.
    #[error("right-hand side failed at t = {} s: {source}", Readable(*.t_s))]
    Rhs {
        /// Time of the failing evaluation \[s\].
        t_s: f64,
        /// State of the failing evaluation.
        state: Vec<f64>,
        /// The model's error.
        source: EvalError,
    },
    /// The right-hand side (or its Jacobian) produced a non-finite number that persisted.
    #[error(
        "non-finite derivative at t = {} s: component {component} = {value}",
        Readable(*.t_s)
    )]
    NonFiniteDerivative {
        /// Time of the evaluation \[s\].
        t_s: f64,
        /// Index of the first state whose derivative is non-finite (for a Jacobian entry, its row:
        /// the state whose derivative has the non-finite partial).
        component: usize,
        /// The value (NaN or ±∞).
        value: f64,
        /// State of the evaluation.
        state: Vec<f64>,
    },
    /// The state itself became non-finite.
    #[error(
        "non-finite state at t = {} s: component {component} = {value}",
        Readable(*.t_s)
    )]
    NonFiniteState {
        /// Time \[s\].
        t_s: f64,
        /// Index of the first non-finite component.
        component: usize,
        /// The value.
        value: f64,
    },
    /// A guard function returned an error.
    #[error("guard evaluation failed at t = {} s: {source}", Readable(*.t_s))]
    Guard {
        /// Time \[s\].
        t_s: f64,
        /// State.
        state: Vec<f64>,
        /// The model's error.
        source: EvalError,
    },
    /// A reset map returned an error.
    #[error("reset for {event:?} failed at t = {} s: {source}", Readable(*.t_s))]
    Reset {
        /// Time of the event \[s\].
        t_s: f64,
        /// Which event.
        event: EventKind,
        /// State at the event (before the reset).
        state: Vec<f64>,
        /// The model's error.
        source: EvalError,
    },
    /// [`HybridSystem::next_time_event`](crate::HybridSystem::next_time_event) returned a time
    /// that is not strictly after the current time.
    #[error(
        "time event {id} scheduled at t = {} s, not after the current t = {} s",
        Readable(*.event_t_s),
        Readable(*.t_s)
    )]
    TimeEventNotAhead {
        /// Current time \[s\].
        t_s: f64,
        /// The scheduled time \[s\].
        event_t_s: f64,
        /// The event's id.
        id: usize,
    },
    /// Events piled up without time advancing (a Zeno execution, or chattering).
    #[error(
        "zeno guard: {n_events} events within {window_s:e} s, the last ({event:?}) at t = {} s",
        Readable(*.t_s)
    )]
    Zeno {
        /// Time of the last event \[s\].
        t_s: f64,
        /// Events counted within the window.
        n_events: usize,
        /// The window \[s\].
        window_s: f64,
        /// The last event.
        event: EventKind,
        /// State after the last event.
        state: Vec<f64>,
    },
    /// The backend failed in a way none of the variants above describes.
    #[error("integrator backend failed ({failure:?}) at t = {} s", Readable(*.t_s))]
    Backend {
        /// Time \[s\].
        t_s: f64,
        /// What kind of failure.
        failure: BackendFailure,
        /// State at `t_s`.
        state: Vec<f64>,
    },
}

impl IntegrationError {
    /// The time of the failure \[s\], for failures during time stepping.
    pub fn t_s(&self) -> Option<f64> {
        match self {
            IntegrationError::InvalidSetting { .. }
            | IntegrationError::BackendNotBuilt { .. }
            | IntegrationError::WrongLength { .. } => None,
            IntegrationError::StepSizeTooSmall { t_s, .. }
            | IntegrationError::ConvergenceFailure { t_s, .. }
            | IntegrationError::ErrorTestFailures { t_s, .. }
            | IntegrationError::StepBudgetExhausted { t_s, .. }
            | IntegrationError::Rhs { t_s, .. }
            | IntegrationError::NonFiniteDerivative { t_s, .. }
            | IntegrationError::NonFiniteState { t_s, .. }
            | IntegrationError::Guard { t_s, .. }
            | IntegrationError::Reset { t_s, .. }
            | IntegrationError::TimeEventNotAhead { t_s, .. }
            | IntegrationError::Zeno { t_s, .. }
            | IntegrationError::Backend { t_s, .. } => Some(*t_s),
        }
    }

    /// The state component at fault, where one is: the non-finite state, or the state whose
    /// derivative (or a partial of it) is non-finite.
    pub fn component(&self) -> Option<usize> {
        match self {
            IntegrationError::NonFiniteState { component, .. }
            | IntegrationError::NonFiniteDerivative { component, .. } => Some(*component),
            _ => None,
        }
    }
}

/// Classification of a backend failure with no dedicated [`IntegrationError`] variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BackendFailure {
    /// The LU factorisation or solve of the Newton matrix failed (singular matrix).
    LinearSolver,
    /// The nonlinear solver failed outside a step (for example, initial consistency).
    NonlinearSolver,
    /// Interpolation was asked outside the last step.
    Interpolation,
    /// Building the problem or the solver failed.
    Setup,
    /// Anything else the backend reported.
    Unclassified,
}
