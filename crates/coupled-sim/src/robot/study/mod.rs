//! Studies of the climbing robot (Ch. II, issue 5): named variations of a parameter set
//! ([`Knob`]), one run reduced to its figures of merit ([`climb_point`]), a grid of runs over
//! one knob for several series of another ([`Study`], Figs 9–11, 13–19), the breakaway crank
//! length ([`breakaway_crank_m`]), the peak-efficiency search ([`find_peak`],
//! [`peak_braid_angle`]), the two-number calibration ([`calibrate`]) and the gait at periodic
//! steady state ([`periodic_step`]) with its step split into contraction and refill time
//! ([`step_timing`]).
//!
//! Parallelism is the caller's choice: every function that evaluates independent runs takes a
//! [`PointMap`] ([`Sequential`] is the plain loop; xtask passes a rayon map). Inputs are
//! validated: an empty grid, a non-finite or out-of-range value is a [`StudyError`] naming
//! it, never a panic.

mod breakaway;
mod calibration;
mod grid;
mod knob;
mod peak;
mod periodic;
mod timing;

pub use breakaway::breakaway_crank_m;
pub use calibration::{Calibration, CalibrationTargets, Trial, calibrate, calibrated};
pub use grid::{Merit, Study};
pub use knob::{ClimbPoint, Knob, climb, climb_point, with_knobs};
pub use peak::{Peak, PeakSearch, find_peak, peak_braid_angle};
pub use periodic::{PERIODIC_PRESSURE_TOLERANCE, PeriodicStep, periodic_step};
pub use timing::{StepTiming, step_timing};

use sim_core::{EvalError, ParamError};

use crate::SimError;

/// Why a study could not be run.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A study was given no points (`what` names the axis).
    #[error("study: `{what}` is empty; give at least one point")]
    EmptyGrid {
        /// The empty axis or list.
        what: &'static str,
    },
    /// A study setting or knob value outside its range (named, with the allowed range).
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A robot could not be built or run.
    #[error(transparent)]
    Model(#[from] SimError),
    /// A static relation could not be evaluated.
    #[error(transparent)]
    Eval(#[from] EvalError),
    /// A point of a study whose run defines no efficiency (it stopped short of its steps).
    #[error(
        "study: the climb with {knobs:?} defines no efficiency ({}): it ended `{outcome}`",
        reason.name()
    )]
    Undefined {
        /// The knobs of the point.
        knobs: Vec<Knob>,
        /// How the run ended ([`crate::robot::ClimbOutcome::name`]).
        outcome: &'static str,
        /// Why the efficiency is undefined.
        reason: crate::Undefined,
    },
    /// Static friction alone holds the leg at rest: no crank length breaks away.
    #[error(
        "no crank length breaks away at alpha0 = {alpha0_rad} rad: static friction {holding_n} N \
         is not below the blocked force {force_n} N"
    )]
    NoBreakaway {
        /// Initial braid angle \[rad\].
        alpha0_rad: f64,
        /// Static friction force at rest \[N\].
        holding_n: f64,
        /// Blocked force at the operating pressure \[N\].
        force_n: f64,
    },
    /// The calibration target is not between the peaks at the ends of the friction bracket.
    #[error(
        "calibration: the peak moves from {at_low_deg} deg to {at_high_deg} deg over contact \
         ratios {low}..{high}; the target {target_deg} deg is not bracketed"
    )]
    NotBracketed {
        /// The target peak angle \[deg\].
        target_deg: f64,
        /// Low end of the contact-ratio bracket [-].
        low: f64,
        /// High end [-].
        high: f64,
        /// Peak angle at `low` \[deg\].
        at_low_deg: f64,
        /// Peak angle at `high` \[deg\].
        at_high_deg: f64,
    },
    /// A [`PointMap`] returned another number of results than it was given points.
    #[error("a point map returned {got} results for {expected} points")]
    MapLength {
        /// Points given.
        expected: usize,
        /// Results returned.
        got: usize,
    },
}

/// How a study evaluates independent points: the library hands over the points and the
/// per-point function, the caller decides the order and the threads, and returns the results
/// in point order.
pub trait PointMap {
    /// `f` at every point of `points`, in point order.
    fn map<P: Sync, R: Send>(&mut self, points: &[P], f: &(dyn Fn(&P) -> R + Sync)) -> Vec<R>;
}

/// The plain loop: one point after the other on the calling thread.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Sequential;

impl PointMap for Sequential {
    fn map<P: Sync, R: Send>(&mut self, points: &[P], f: &(dyn Fn(&P) -> R + Sync)) -> Vec<R> {
        points.iter().map(f).collect()
    }
}

/// `f` over `points` through `map`, checking that every point came back, first error first.
fn map_all<P: Sync, R: Send, M: PointMap>(
    map: &mut M,
    points: &[P],
    f: &(dyn Fn(&P) -> Result<R, StudyError> + Sync),
) -> Result<Vec<R>, StudyError> {
    let results = map.map(points, f);
    if results.len() != points.len() {
        return Err(StudyError::MapLength {
            expected: points.len(),
            got: results.len(),
        });
    }
    results.into_iter().collect()
}

/// `rtol` checked to lie in [`sim_core::limits::RTOL`].
fn check_rtol(rtol: f64) -> Result<f64, StudyError> {
    Ok(sim_core::validate::within(
        "rtol",
        rtol,
        sim_core::limits::RTOL,
    )?)
}
