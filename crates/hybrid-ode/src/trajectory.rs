//! What a run returns: samples, events and statistics.

use serde::{Deserialize, Serialize};

use crate::system::EventKind;

/// The result of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// One sample per requested output time, in order. A sample at exactly an event time holds
    /// the state just before the event (the left limit); the event record holds both sides.
    pub samples: Vec<Sample>,
    /// Every event that was applied, in order.
    pub events: Vec<EventRecord>,
    /// Where the run ended \[s\]: the end time, or an event that returned
    /// [`EventAction::Stop`](crate::EventAction::Stop).
    pub final_t_s: f64,
    /// The state at `final_t_s`.
    pub final_x: Vec<f64>,
    /// The mode at `final_t_s`.
    pub final_mode: Vec<i32>,
    /// Whether an event stopped the run before the end time.
    pub stopped_by_event: bool,
    /// Solver statistics.
    pub stats: Stats,
}

/// The state at one requested output time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time \[s\].
    pub t_s: f64,
    /// Continuous state (dense output of the method).
    pub x: Vec<f64>,
    /// Discrete mode in force.
    pub mode: Vec<i32>,
}

/// One applied event.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventRecord {
    /// When \[s\] (the located root, or the scheduled time).
    pub t_s: f64,
    /// Which guard or time event.
    pub event: EventKind,
    /// Mode before the event.
    pub old_mode: Vec<i32>,
    /// Mode after the event.
    pub new_mode: Vec<i32>,
    /// State just before the event.
    pub x_before: Vec<f64>,
    /// State just after the reset.
    pub x_after: Vec<f64>,
}

/// Counters of one run (cumulative over all events and restarts).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Stats {
    /// Accepted steps.
    pub n_steps: usize,
    /// Steps rejected by the local error test.
    pub n_rejected_steps: usize,
    /// Newton iterations.
    pub n_newton_iters: usize,
    /// Newton convergence failures (each one retried with a new Jacobian or a smaller step).
    pub n_newton_failures: usize,
    /// Evaluations of `∂f/∂x`: analytic calls, or base points of the finite difference.
    pub n_jacobian_evals: usize,
    /// LU factorisations of the Newton matrix (diffsol's linear-solver setups).
    pub n_lu_factorizations: usize,
    /// Right-hand-side evaluations made for the integrator (not counting finite differences;
    /// the quadratures' evaluations, one per Newton solve, included).
    pub n_rhs_evals: usize,
    /// Events applied (guard and time events).
    pub n_events: usize,
    /// Of those, time events.
    pub n_time_events: usize,
    /// Guard crossings ignored because of their direction.
    pub n_crossings_filtered: usize,
    /// Same-instant re-detections dropped because their reset changed nothing.
    pub n_redetections_dropped: usize,
}
