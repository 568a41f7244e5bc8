//! Integration tests of `hybrid-ode`, one binary (style guide P13).
//!
//! - `reference`: Robertson and Van der Pol against the Bari test set, CVODE's Robertson root
//!   times, and the order of convergence in the tolerance.
//! - `events`: closed-form event problems (bouncing ball, relay with hysteresis, Coulomb
//!   friction with stiction), time events, the direction filter and the re-detection rule.
//! - `errors`: every failure is a clear error naming time and state (non-finite RHS, model
//!   errors, Zeno, step budget, invalid settings).
//! - `api`: finite-difference Jacobian fallback, serde of results, statistics.
#![allow(clippy::unwrap_used)]

mod api;
mod errors;
mod events;
mod problems;
mod reference;

use hybrid_ode::{IntegratorConfig, Method};

/// Both methods, for tests that must hold for each.
pub(crate) const METHODS: [Method; 2] = [Method::Bdf, Method::Esdirk34];

/// A configuration with a scalar absolute tolerance for `n` states.
pub(crate) fn config(method: Method, rtol: f64, atol: f64, n: usize) -> IntegratorConfig {
    IntegratorConfig::new(rtol, vec![atol; n]).with_method(method)
}
