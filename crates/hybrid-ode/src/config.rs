//! Integrator settings: backend, method, tolerances, step budget, event-layer limits.

use serde::{Deserialize, Serialize};

/// The time-stepping method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Method {
    /// diffsol's variable-order (1–5), variable-step BDF with nalgebra dense LU. The default:
    /// fastest on smooth stiff problems, but it restarts at order 1 after every event.
    Bdf,
    /// diffsol's SDIRK solver with the ESDIRK34 tableau (Jørgensen, Kristensen & Thomsen 2018:
    /// four stages, third order, explicit first stage), nalgebra dense LU. A one-step method, so
    /// an event costs it no order build-up; worth trying on event-dense runs.
    Esdirk34,
}

/// Which backend [`integrate`](crate::integrate) runs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum BackendKind {
    /// [`Diffsol`](crate::Diffsol) with [`IntegratorConfig::method`] (the default).
    #[default]
    Diffsol,
    /// SUNDIALS CVODE's BDF (`Cvode`, which ignores [`IntegratorConfig::method`]). Needs the
    /// crate's `cvode` feature; without it a run asking for it fails with
    /// [`IntegrationError::BackendNotBuilt`](crate::IntegrationError::BackendNotBuilt).
    Cvode,
}

/// Newton states from which [`LinearSolver::Auto`] takes the sparse LU, by default.
///
/// Measured on N antagonistic joints on one Table 3 supply (docs/PERFORMANCE.md, "Scaling in
/// the number of muscles"; `cargo bench -p systems --bench scaling`): with 2N + 3 Newton states
/// the dense LU is the faster below PLACEHOLDER states and the sparse LU from there on. Every
/// model of the dissertation (supply 3, robot 9, Ch. IV 6 Newton states) stays far below it, on
/// the dense LU.
pub const SPARSE_LU_MIN_STATES: usize = 28;

/// The linear solver of diffsol's Newton iteration. It changes the cost of a run, not its
/// result beyond the tolerance: the Newton iteration converges to the same step solution with
/// either factorisation (they differ by rounding, about 1e-13 relative at these sizes), and
/// the step sequences then agree to the error test's tolerance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LinearSolver {
    /// The dense LU below `sparse_from_states` Newton states (the states that are not
    /// quadratures), the sparse LU at and above it, when the system declares its Jacobian's
    /// pattern ([`HybridSystem::jacobian_pattern`](crate::HybridSystem::jacobian_pattern));
    /// without a pattern always dense.
    Auto {
        /// The crossover \[Newton states\] (default [`SPARSE_LU_MIN_STATES`]).
        sparse_from_states: usize,
    },
    /// nalgebra's dense LU (partial pivoting).
    Dense,
    /// faer's sparse LU (diffsol's `FaerSparseLU`) on the pattern the system declares, or on a
    /// full pattern (correct, but slower than dense) if it declares none.
    Sparse,
}

impl Default for LinearSolver {
    fn default() -> Self {
        LinearSolver::Auto {
            sparse_from_states: SPARSE_LU_MIN_STATES,
        }
    }
}

impl LinearSolver {
    /// Whether this is [`LinearSolver::default`].
    pub fn is_default(&self) -> bool {
        *self == LinearSolver::default()
    }

    /// Whether a run with `n_newton` Newton states and a declared pattern (`has_pattern`)
    /// factorises sparse.
    pub fn is_sparse(self, n_newton: usize, has_pattern: bool) -> bool {
        match self {
            LinearSolver::Auto { sparse_from_states } => {
                has_pattern && n_newton >= sparse_from_states
            }
            LinearSolver::Dense => false,
            LinearSolver::Sparse => true,
        }
    }
}

/// Settings of one integration run.
///
/// Construct with [`IntegratorConfig::new`], which fills the numerical settings with the
/// documented defaults, then adjust public fields.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IntegratorConfig {
    /// The backend [`integrate`](crate::integrate) runs (default: [`BackendKind::Diffsol`]).
    /// The backend types themselves ([`Diffsol`](crate::Diffsol), `Cvode`) ignore it.
    #[serde(default)]
    pub backend: BackendKind,
    /// Time-stepping method of the diffsol backend (default: [`Method::Bdf`]).
    pub method: Method,
    /// The diffsol backend's linear solver (default: [`LinearSolver::Auto`] at
    /// [`SPARSE_LU_MIN_STATES`]). CVODE always factorises dense. Serialised only when not
    /// the default, so records written before the field existed read the same.
    #[serde(default, skip_serializing_if = "LinearSolver::is_default")]
    pub linear_solver: LinearSolver,
    /// Relative tolerance [-]. Must be finite and in (0, 1).
    pub rtol: f64,
    /// Absolute tolerance per state, in that state's unit; length `n_states`, each finite and
    /// positive. The local error test is `‖e_i / (atol_i + rtol |x_i|)‖_rms ≤ 1`.
    pub atol: Vec<f64>,
    /// Budget of accepted steps for the whole run (default: 1 000 000). diffsol's own default
    /// (5000) is cumulative too and far too small for a multi-second event-dense run, so it is
    /// always set from this field.
    pub max_steps: usize,
    /// Initial step size \[s\], or `None` for diffsol's automatic choice (default: `None`).
    pub initial_step_s: Option<f64>,
    /// Smallest step size \[s\] before the run fails with
    /// [`IntegrationError::StepSizeTooSmall`](crate::IntegrationError::StepSizeTooSmall)
    /// (default: 1e-14).
    pub min_step_s: f64,
    /// Two detections of the same guard less than this far apart \[s\] are the same instant; the
    /// second is dropped when its reset changes neither the mode nor the state (default: 1e-8).
    pub redetection_window_s: f64,
    /// The Zeno guard: more than `max_events` events within any window of `window_s` stops the
    /// run with [`IntegrationError::Zeno`](crate::IntegrationError::Zeno).
    pub zeno: ZenoGuard,
}

/// The Zeno guard's limits: more than `max_events` events within `window_s` is an error, and so
/// is a burst of more than `max_burst` events of one guard at a single instant (each within
/// [`IntegratorConfig::redetection_window_s`] of the one before).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ZenoGuard {
    /// Number of events allowed within one window (default: 100).
    pub max_events: usize,
    /// Window length \[s\] (default: 1e-9).
    pub window_s: f64,
    /// Number of events of one guard allowed at a single instant (default: 10): a chain of
    /// events of the same guard, each within the re-detection window of the one before.
    #[serde(default = "default_max_burst")]
    pub max_burst: usize,
}

fn default_max_burst() -> usize {
    10
}

impl Default for ZenoGuard {
    fn default() -> Self {
        Self {
            max_events: 100,
            window_s: 1e-9,
            max_burst: default_max_burst(),
        }
    }
}

impl IntegratorConfig {
    /// BDF with relative tolerance `rtol` [-] and per-state absolute tolerances `atol`; every
    /// other field takes its documented default. Values are checked when a run starts.
    pub fn new(rtol: f64, atol: Vec<f64>) -> Self {
        Self {
            backend: BackendKind::Diffsol,
            method: Method::Bdf,
            linear_solver: LinearSolver::default(),
            rtol,
            atol,
            max_steps: 1_000_000,
            initial_step_s: None,
            min_step_s: 1e-14,
            redetection_window_s: 1e-8,
            zeno: ZenoGuard::default(),
        }
    }

    /// The same settings with another method.
    pub fn with_method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }

    /// The same settings with another backend.
    pub fn with_backend(mut self, backend: BackendKind) -> Self {
        self.backend = backend;
        self
    }
}
