//! Where the time of a step goes (issue 20, the mechanism of claims T8, T12, T18 and T19): the
//! last complete step of a run split into its contraction time and its refill time.
//!
//! The gait rule ends a step when the active leg has been quiet for the dwell and the
//! accumulator is back at the refill ratio of the operating pressure, so a step lasts about
//! `max(t_contraction + dwell, t_refill)`:
//!
//! - the **contraction time** is measured from the start of the step to the last sample at
//!   which the active pair's contraction rate `|Δx/Δt|` still exceeds the gait's rest speed
//!   (the leg's own quiet criterion);
//! - the **refill time** from the start of the step to the last sample at which the
//!   accumulator's gauge pressure is still below the refill ratio times the operating pressure
//!   (zero if it never drops below).
//!
//! A step whose refill time exceeds its contraction time plus the dwell is refill-limited (the
//! pump sets its duration: pump flow, accumulator size); otherwise it is contraction-limited
//! (the muscle, the friction and the load set it). Both are read from the last complete step
//! of the run ([`super::periodic_step`]), sampled `samples` times, so they resolve to a
//! `1/samples` part of the step.

use super::periodic::step_boundaries;
use super::{Knob, StudyError, check_rtol, with_knobs};
use crate::robot::{RobotModel, RobotParams};

/// The last complete step's times and energy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepTiming {
    /// Duration of the step \[s\].
    pub duration_s: f64,
    /// Contraction time (module docs) \[s\].
    pub contraction_s: f64,
    /// Refill time (module docs) \[s\].
    pub refill_s: f64,
    /// Electrical energy drawn over the step \[J\].
    pub electrical_input_j: f64,
    /// Body rise over the step \[m\].
    pub rise_m: f64,
    /// Accumulator gauge pressure at the start of the step \[Pa\] (above the operating
    /// pressure where the pump delivers more than the relief valve can bypass).
    pub start_pressure_pa: f64,
}

/// The last complete step of `params` with `knobs` applied (BDF at `rtol`), sampled `samples`
/// times, or `None` if the run has fewer than two completed steps (no step begins after a step
/// change).
///
/// # Errors
/// [`StudyError::Param`] for a bad knob, `rtol` or fewer than 10 samples; [`StudyError::Model`]
/// or [`StudyError::Eval`] if the robot cannot be built, run or evaluated.
pub fn step_timing(
    params: &RobotParams,
    knobs: &[Knob],
    rtol: f64,
    samples: usize,
) -> Result<Option<StepTiming>, StudyError> {
    let rtol = check_rtol(rtol)?;
    sim_core::validate::in_closed("samples", samples as f64, 10.0, 1e6)?;
    let p = with_knobs(params, knobs)?;
    let model = RobotModel::new(&p)?;
    let config = model.default_config(rtol);
    let run = model.run(&[], &config)?;
    let boundaries = step_boundaries(&model, &run);
    let [.., (t_start, start), (t_end, end)] = boundaries.as_slice() else {
        return Ok(None);
    };
    let (t_start, t_end) = (*t_start, *t_end);
    let ledger = model.ledger(start, end)?;
    let times: Vec<f64> = (1..samples)
        .map(|k| t_start + (t_end - t_start) * k as f64 / samples as f64)
        .collect();
    let sampled = model.run(&times, &config)?;
    let resolved = p.resolve()?;
    let accumulator = hydraulics::Accumulator::new(resolved.supply.accumulator)?;
    let gait = p.setup.gait;
    let refill_below_pa = gait.refill_pressure_ratio * p.operating_pressure_pa();
    let (theta, _, _) = model.climber_indices();
    let (_, _, gas) = model.supply_indices();
    let climber = model.climber();
    let (mut contraction_s, mut refill_s) = (0.0_f64, 0.0_f64);
    let mut previous: Option<(f64, f64)> = None;
    for s in &sampled.trajectory.samples {
        let x = climber.contraction_m(s.x[theta]);
        if let Some((t0, x0)) = previous
            && ((x - x0) / (s.t_s - t0)).abs() > gait.rest_speed_m_per_s
        {
            contraction_s = s.t_s - t_start;
        }
        if accumulator.gauge_pressure_pa(s.x[gas])? < refill_below_pa {
            refill_s = s.t_s - t_start;
        }
        previous = Some((s.t_s, x));
    }
    Ok(Some(StepTiming {
        duration_s: t_end - t_start,
        contraction_s,
        refill_s,
        electrical_input_j: ledger.supply.electrical_input_j,
        rise_m: ledger.potential_gain_j / climber.weight_n(),
        start_pressure_pa: accumulator.gauge_pressure_pa(start[gas])?,
    }))
}
