//! [`RecruitmentError`]: what can go wrong when a bundle is built, solved or sized.

use sim_core::{EvalError, ParamError};

/// Errors of the recruitment crate beyond the shared [`ParamError`] and [`EvalError`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecruitmentError {
    /// A parameter that a bundle or muscle cannot be built from.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// An evaluation outside the model's domain, or a search without a solution.
    #[error(transparent)]
    Eval(#[from] EvalError),
    /// No single muscle of the given bladder thickness has the bundle's blocked force and free
    /// strain at the source pressure.
    #[error(
        "no single equivalent motor unit with a {thickness_m} m bladder has blocked force \
         {blocked_force_n} N and free strain {free_strain} at {gauge_pressure_pa} Pa: {reason}"
    )]
    NoEquivalentMuscle {
        /// Bladder thickness the SEMU was required to have \[m\].
        thickness_m: f64,
        /// Target blocked force \[N\].
        blocked_force_n: f64,
        /// Target free strain [-].
        free_strain: f64,
        /// Source pressure of the match \[Pa\].
        gauge_pressure_pa: f64,
        /// Why the search failed, with the numbers it found.
        reason: String,
    },
}
