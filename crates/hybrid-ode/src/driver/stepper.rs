//! What the event layer needs from a time-stepping backend: the [`Stepper`] trait, how a step
//! ended ([`StepEnd`]) and the backend's counters ([`BackendStats`]).

use crate::error::IntegrationError;

/// How a backend's step ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum StepEnd {
    /// An ordinary accepted step.
    Internal,
    /// The step ended exactly at the stop time set with [`Stepper::set_stop_time`] (the stop
    /// time is then unset).
    StopReached,
    /// Some guard changed sign within the step; the earliest such root is at `t_s` on the
    /// step's dense output, for guard `guard`. [`Stepper::t`] is still the end of the step.
    Root {
        /// The located root \[s\].
        t_s: f64,
        /// Which guard.
        guard: usize,
    },
}

/// The backend's own counters, cumulative over the run (every restart included).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct BackendStats {
    pub(crate) n_steps: usize,
    pub(crate) n_rejected_steps: usize,
    pub(crate) n_newton_iters: usize,
    pub(crate) n_newton_failures: usize,
    pub(crate) n_lu_factorizations: usize,
}

/// What the event layer needs from a time-stepping backend. Errors are the backend's own
/// mapped onto [`IntegrationError`]; the driver prefers a model error recorded in [`Shared`].
pub(crate) trait Stepper {
    /// The end of the last step (the start time before any step) \[s\].
    fn t(&self) -> f64;
    /// The full state at [`Stepper::t`], quadratures included.
    fn y(&self) -> Vec<f64>;
    /// `f(t0, x0)` in the initial mode.
    fn initial_derivative(&mut self) -> Vec<f64>;
    /// One accepted step (or the report of a root found within the last one).
    fn step(&mut self) -> Result<StepEnd, IntegrationError>;
    /// The dense output of the last step at `t_s` (the full state).
    fn interpolate(&self, t_s: f64) -> Result<Vec<f64>, IntegrationError>;
    /// Stop exactly at `t_s` (a time event or the end time).
    fn set_stop_time(&mut self, t_s: f64) -> Result<(), IntegrationError>;
    /// Moves the backend back to `t_s` within the last step, before a reset at `t_s`.
    fn rewind(&mut self, t_s: f64) -> Result<(), IntegrationError>;
    /// Restarts from the full state `(t_s, x)` with derivative `dy` (in the new mode) at order
    /// 1, its step re-estimated from the new derivative and capped by the step in use before the
    /// event and by `h_max_s` if given, with a Jacobian evaluated afresh at `(t_s, x)` in the
    /// current mode (the old one may hold couplings the new mode no longer has).
    fn restart(
        &mut self,
        t_s: f64,
        x: &[f64],
        dy: &[f64],
        h_max_s: Option<f64>,
    ) -> Result<(), IntegrationError>;
    /// A root in the last step was ignored: carry on from the end of that step, looking for no
    /// further roots in it (the driver has searched it already).
    fn skip_rest_of_step(&mut self);
    /// Counters so far.
    fn stats(&self) -> BackendStats;
}
