//! Integration tests of `hybrid-ode`, one binary (style guide P13).
//!
//! - `reference`: Robertson and Van der Pol against the Bari test set, CVODE's Robertson root
//!   times, and the order of convergence in the tolerance.
//! - `events`: closed-form event problems (bouncing ball, relay with hysteresis, Coulomb
//!   friction with stiction), time events, the direction filter and the re-detection rule.
//! - `errors`: every failure is a clear error naming time and state (non-finite RHS, model
//!   errors, Zeno, step budget, invalid settings).
//! - `api`: finite-difference Jacobian fallback, serde of results, statistics.
//! - `quadratures`: states integrated outside the Newton system, against the closed form and
//!   against the same integrals as ordinary states; false declarations refused.
//! - `sparse`: the sparse LU against the dense one, the declared pattern checked.
//!
//! Every behavioural test runs for each entry of [`SOLVERS`]: diffsol BDF and ESDIRK34, and, with
//! `--features cvode`, SUNDIALS CVODE through the same event layer.
#![allow(clippy::unwrap_used)]
// As in the library: an `IntegrationError` ends a run once; boxing it would only obscure matches.
#![allow(clippy::result_large_err)]

mod api;
mod contacts;
mod errors;
mod events;
mod problems;
mod quadratures;
mod reference;
mod sparse;

use hybrid_ode::{
    Diffsol, HybridSystem, InitialState, IntegrationError, Integrator, IntegratorConfig, Method,
    Trajectory,
};

/// A backend and method under test: every behavioural test runs for each.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Solver {
    /// diffsol with the given method.
    Diffsol(Method),
    /// SUNDIALS CVODE's BDF (feature `cvode`).
    #[cfg(feature = "cvode")]
    Cvode,
}

/// Every solver the tests must hold for: diffsol BDF and ESDIRK34, and CVODE with `cvode`.
pub(crate) const SOLVERS: &[Solver] = &[
    Solver::Diffsol(Method::Bdf),
    Solver::Diffsol(Method::Esdirk34),
    #[cfg(feature = "cvode")]
    Solver::Cvode,
];

impl Solver {
    /// [`Integrator::integrate`] with this backend; for diffsol, `config.method` is replaced by
    /// this solver's method.
    pub(crate) fn integrate(
        self,
        system: &dyn HybridSystem,
        start: &InitialState,
        t_end_s: f64,
        output_times_s: &[f64],
        config: &IntegratorConfig,
    ) -> Result<Trajectory, IntegrationError> {
        match self {
            Solver::Diffsol(method) => Diffsol.integrate(
                system,
                start,
                t_end_s,
                output_times_s,
                &config.clone().with_method(method),
            ),
            #[cfg(feature = "cvode")]
            Solver::Cvode => {
                hybrid_ode::Cvode.integrate(system, start, t_end_s, output_times_s, config)
            }
        }
    }
}

/// A configuration with a scalar absolute tolerance for `n` states.
pub(crate) fn config(rtol: f64, atol: f64, n: usize) -> IntegratorConfig {
    IntegratorConfig::new(rtol, vec![atol; n])
}
