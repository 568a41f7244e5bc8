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
