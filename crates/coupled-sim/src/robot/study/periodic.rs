//! The gait at periodic steady state (issue 20): the efficiency and velocity of one step in
//! the repeating regime, beside eq. 33's efficiency of the whole run from a charged
//! accumulator at rest.
//!
//! Eq. 33 ([`ClimbRun::efficiency`]) divides the potential energy gained over the run by the
//! electrical energy drawn from switch-on: the first step is paid partly by the accumulator's
//! charge and the motor's start-up, and a run that empties the accumulator before completing a
//! step still counts the work done from the charge. At periodic steady state a step starts
//! where the previous one started: the accumulator pressure at the start of the step after
//! the last complete step equals (within [`PERIODIC_PRESSURE_TOLERANCE`]) that at its start.
//! The periodic efficiency is then `m g Δy_step / ∫ V I dt` over the last complete step and
//! the periodic velocity `Δy_step / t_step`, both from the run's own ledger between the two
//! step boundaries ([`RobotModel::ledger`]).
//!
//! Undefined, with the reason: fewer than two completed steps ([`Undefined::DidNotComplete`]:
//! there is no step whose start and end both follow a step change), or the start pressures of
//! the last two boundaries differ by more than the tolerance
//! ([`Undefined::NoPeriodicSteadyState`]), or no energy drawn over the step
//! ([`Undefined::NoEnergyIn`]).

use hybrid_ode::EventKind;

use super::StudyError;
use crate::model::{MetricValue, Undefined};
use crate::robot::{ClimbRun, RobotModel, RobotParams};

/// Largest relative change of the accumulator's gauge pressure between the starts of two
/// consecutive steps at periodic steady state [-]: 1e-3 is the width of the default refill
/// band (a step starts once the accumulator is back at 0.999 of the operating pressure), so
/// two starts within it are the same state of the gait rule.
pub const PERIODIC_PRESSURE_TOLERANCE: f64 = 1e-3;

/// One step of the gait at periodic steady state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicStep {
    /// System efficiency of the step, `m g Δy_step / ∫ V I dt` [-].
    pub efficiency: MetricValue,
    /// Average velocity of the step, `Δy_step / t_step` \[m/s\].
    pub velocity_m_per_s: MetricValue,
    /// Relative change of the accumulator gauge pressure from the start of the last complete
    /// step to the start of the next [-] (`None` if there is no such step).
    pub start_pressure_change: Option<f64>,
}

impl PeriodicStep {
    fn undefined(why: Undefined, start_pressure_change: Option<f64>) -> PeriodicStep {
        PeriodicStep {
            efficiency: MetricValue::Undefined(why),
            velocity_m_per_s: MetricValue::Undefined(why),
            start_pressure_change,
        }
    }
}

/// Time and state just after every step change of `run` (a run of `model`), in order.
pub(super) fn step_boundaries<'a>(model: &RobotModel, run: &'a ClimbRun) -> Vec<(f64, &'a [f64])> {
    let step = model.gait().slots().step;
    run.trajectory
        .events
        .iter()
        .filter(|e| {
            matches!(e.event, EventKind::Guard(_)) && step.get(&e.new_mode) > step.get(&e.old_mode)
        })
        .map(|e| (e.t_s, e.x_after.as_slice()))
        .collect()
}

/// The last complete step of `run` (a run of `model`, built from `params`) at periodic steady
/// state (module docs).
///
/// # Errors
/// [`StudyError::Param`] if the accumulator of `params` is invalid, [`StudyError::Eval`] for a
/// state outside the accumulator's or the leg's range, or [`StudyError::Model`] if the ledger
/// between the step boundaries cannot be evaluated.
pub fn periodic_step(
    model: &RobotModel,
    params: &RobotParams,
    run: &ClimbRun,
) -> Result<PeriodicStep, StudyError> {
    let boundaries = step_boundaries(model, run);
    let [.., (t_start, start), (t_end, end)] = boundaries.as_slice() else {
        return Ok(PeriodicStep::undefined(Undefined::DidNotComplete, None));
    };
    let (_, _, gas) = model.supply_indices();
    let accumulator = hydraulics::Accumulator::new(params.resolve()?.supply.accumulator)?;
    let p_start = accumulator.gauge_pressure_pa(start[gas])?;
    let p_end = accumulator.gauge_pressure_pa(end[gas])?;
    let change = (p_end - p_start) / p_start;
    if change.abs() > PERIODIC_PRESSURE_TOLERANCE {
        return Ok(PeriodicStep::undefined(
            Undefined::NoPeriodicSteadyState,
            Some(change),
        ));
    }
    let ledger = model.ledger(start, end)?;
    let input = ledger.supply.electrical_input_j;
    if input <= 0.0 {
        return Ok(PeriodicStep::undefined(Undefined::NoEnergyIn, Some(change)));
    }
    let rise_m = ledger.potential_gain_j / model.climber().weight_n();
    let duration_s = t_end - t_start;
    if duration_s <= 0.0 {
        return Ok(PeriodicStep::undefined(
            Undefined::DidNotComplete,
            Some(change),
        ));
    }
    Ok(PeriodicStep {
        efficiency: MetricValue::Defined(ledger.potential_gain_j / input),
        velocity_m_per_s: MetricValue::Defined(rise_m / duration_s),
        start_pressure_change: Some(change),
    })
}
