//! The event layer, independent of the backend: it drives any [`Stepper`] (diffsol's BDF and
//! ESDIRK34 in [`crate::diffsol_backend`], CVODE in `crate::cvode` behind the `cvode` feature).
//!
//! A backend's callbacks are infallible from its point of view, so the model's errors travel
//! through [`Shared`]: a failing evaluation writes NaN (or the backend's recoverable-error code)
//! and records what happened; after every step the driver looks at the record. The mode lives in
//! a `RefCell` that the callbacks read and only the driver writes, between steps.
//!
//! The rules (direction filter, reset and order-1 restart, zero-start guards, re-detection,
//! time events, Zeno) are described in the crate documentation; they are written once, here.
//!
//! The driver speaks full states (quadratures included, [`HybridSystem::n_quadratures`]); a
//! backend's Newton iteration sees only the first [`Shared::n_dynamic`] of them. Its callbacks
//! (`*_dynamic`, [`Shared::eval_quadratures`]) take those, and [`Shared`] pads them with the
//! quadratures of the last accepted step before calling the system.
//!
//! Modules: [`shared`] (the callbacks' state and failure record), [`jacobian`] (its cached
//! Jacobian), [`validate`] (checks before any step), [`stepper`] (the backend trait),
//! [`step_loop`] (the loop), [`locate`] (root finding the backends cannot do), [`rules`] (the
//! event rules), [`output`] (samples and the trajectory).

mod jacobian;
mod locate;
mod output;
mod rules;
mod shared;
mod step_loop;
mod stepper;
mod validate;

use std::collections::VecDeque;

use crate::InitialState;
use crate::config::IntegratorConfig;
use crate::error::IntegrationError;
use crate::system::{EventKind, HybridSystem, Jacobian};
use crate::trajectory::{EventRecord, Sample, Trajectory};

pub(crate) use shared::Shared;
pub(crate) use stepper::{BackendStats, StepEnd, Stepper};

/// A backend: builds its [`Stepper`] over the callbacks in [`Driver::shared`] and runs
/// [`Driver::drive`] on it.
pub(crate) trait Backend {
    fn run(&self, driver: &Driver<'_, '_>) -> Result<Trajectory, IntegrationError>;
}

/// Checks the settings, builds the shared callback state and hands it to `backend`: the one
/// entry point of every [`crate::Integrator`].
pub(crate) fn integrate_with(
    backend: &impl Backend,
    system: &dyn HybridSystem,
    start: &InitialState,
    t_end_s: f64,
    output_times_s: &[f64],
    config: &IntegratorConfig,
) -> Result<Trajectory, IntegrationError> {
    let n_states = system.n_states();
    validate::validate(n_states, start, t_end_s, output_times_s, config)?;

    // Ask once whether the Jacobian is analytic.
    let mut probe = vec![0.0; n_states * n_states];
    let analytic = match system.jacobian(start.t_s, &start.x, &start.mode, &mut probe) {
        Ok(Jacobian::Analytic) => true,
        Ok(Jacobian::NotProvided) => false,
        Err(source) => {
            return Err(IntegrationError::Rhs {
                t_s: start.t_s,
                state: start.x.clone(),
                source,
            });
        }
    };
    let probe = analytic.then_some(probe.as_slice());
    validate::check_quadratures(system, start, probe)?;
    let pattern = validate::check_pattern(system, n_states - system.n_quadratures(), probe)?;
    let guard_tolerances = validate::guard_tolerances(system)?;
    let shared = Shared::new(system, analytic, pattern, start, config);
    let driver = Driver {
        shared: &shared,
        config,
        start,
        t_end_s,
        output_times_s,
        guard_tolerances,
    };
    backend.run(&driver)
}

/// The event layer of one run.
pub(crate) struct Driver<'d, 's> {
    pub(crate) shared: &'d Shared<'s>,
    pub(crate) config: &'d IntegratorConfig,
    pub(crate) start: &'d InitialState,
    pub(crate) t_end_s: f64,
    output_times_s: &'d [f64],
    /// [`HybridSystem::guard_tolerance`] of every guard, asked once.
    guard_tolerances: Vec<Option<f64>>,
}

/// Mutable bookkeeping of one run.
struct RunState {
    samples: Vec<Sample>,
    events: Vec<EventRecord>,
    next_output: usize,
    /// Guard values at the start of the current step.
    g_before: Vec<f64>,
    /// For guards armed as zero at the start of the step (within their band of zero after an
    /// event, or carried over within it): the sign they leave zero with; 0 when not armed.
    zero_start: Vec<f64>,
    /// Per guard: the band `|g| <=` which counts as zero, set when the guard is armed.
    zero_band: Vec<f64>,
    /// Where the backend restarted, `(t, x, ẋ)`, while its first step is the current one: the
    /// armed guards left zero there, and a step too long to resolve their excursion is redone
    /// from it with a shorter step.
    restart_point: Option<(f64, Vec<f64>, Vec<f64>)>,
    /// Start of the current step \[s\].
    t_step_start: f64,
    /// The current burst of one guard's events at a single instant: the guard, the time of its
    /// first event, how many.
    burst: Option<(EventKind, f64, usize)>,
    /// Recent event times, for the Zeno guard.
    recent_events: VecDeque<f64>,
    /// The stop time currently set in the backend.
    stop_set: Option<f64>,
    /// The time event that `stop_set` stands for, if it is not the end time.
    pending_time_event: Option<usize>,
    n_time_events: usize,
    n_crossings_filtered: usize,
    n_redetections_dropped: usize,
}

impl Driver<'_, '_> {
    /// A backend failure, or rather the model error recorded behind it, if any.
    pub(crate) fn prefer_pending(&self, error: IntegrationError) -> IntegrationError {
        match self.shared.take_pending() {
            Some(pending) => pending.into_error(),
            None => error,
        }
    }

    fn backend<T>(&self, result: Result<T, IntegrationError>) -> Result<T, IntegrationError> {
        result.map_err(|error| self.prefer_pending(error))
    }

    fn guards_at(&self, t_s: f64, x: &[f64], g: &mut [f64]) -> Result<(), IntegrationError> {
        self.shared.eval_guards(t_s, x, g);
        match self.shared.take_pending() {
            Some(pending) => Err(pending.into_error()),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests;
