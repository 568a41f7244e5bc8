//! The two-number calibration of the climbing robot (issue 5): exactly two unknowns fitted to
//! exactly two published numbers.
//!
//! 1. **Mechanical advantage at the start of a step**, the crank length `L` (standard Hoeken
//!    proportions, moment arm `r5` kept), from the mass that no longer lifts at a given
//!    initial braid angle (Fig. 9a, claim T9: 5 kg at 36.2°): [`breakaway_crank_m`].
//! 2. **Braid-friction scale** `1/κ_c` (eq. 12, `friction.contact_ratio`), from the angle of
//!    peak efficiency of another mass (Fig. 9a, claim T8: 1 kg at 32.6°): for each trial
//!    `1/κ_c`, `L` follows from step 1, the efficiency is maximised over α0
//!    ([`peak_braid_angle`]), and `1/κ_c` is bisected until the peak sits at the target.
//!
//! The peak moves to lower angles as friction grows (the contraction time grows with it, and
//! the peak sits where refill and contraction times cross), so the bisection keeps the half of
//! the bracket whose ends straddle the target.

use linkage_kinematics::HoekenParams;
use sim_core::limits;
use sim_core::validate;

use super::{Knob, PeakSearch, PointMap, StudyError, breakaway_crank_m, peak_braid_angle};
use crate::robot::RobotParams;

/// The two published numbers and how closely to meet them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationTargets {
    /// Angle at which the breakaway mass stops lifting \[deg\] (T9: 36.2).
    pub zero_efficiency_angle_deg: f64,
    /// That mass \[kg\] (T9: 5).
    pub zero_efficiency_mass_kg: f64,
    /// Angle of peak efficiency \[deg\] (T8: 32.6).
    pub peak_angle_deg: f64,
    /// The mass of that peak \[kg\] (T8: 1).
    pub peak_mass_kg: f64,
    /// Bracket of `friction.contact_ratio` searched, `(low, high)` [-].
    pub contact_ratio_bracket: (f64, f64),
    /// The bisection stops when the peak is this close to the target \[deg\] (or the bracket
    /// is narrower than 1e-6).
    pub peak_tolerance_deg: f64,
    /// The peak search of every trial (angles in degrees).
    pub search: PeakSearch,
    /// Relative tolerance of every run [-].
    pub rtol: f64,
}

/// One trial friction scale and what it gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trial {
    /// `friction.contact_ratio` [-].
    pub contact_ratio: f64,
    /// The breakaway crank length for it \[m\].
    pub crank_m: f64,
    /// Angle of peak efficiency of the peak mass \[deg\].
    pub peak_angle_deg: f64,
    /// That peak efficiency [-].
    pub peak_efficiency: f64,
}

/// The result of [`calibrate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The calibrated parameters (friction scale and leg set).
    pub params: RobotParams,
    /// The accepted trial.
    pub best: Trial,
    /// Every trial, in the order made (the bracket ends first).
    pub search: Vec<Trial>,
}

/// `base` with friction scale `contact_ratio` and the standard leg whose crank length puts the
/// breakaway of [`CalibrationTargets::zero_efficiency_mass_kg`] at
/// [`CalibrationTargets::zero_efficiency_angle_deg`] (branch, claw ratio, moment arm and stop
/// angle kept).
///
/// # Errors
/// [`StudyError::Param`] for a non-positive `contact_ratio`; as [`breakaway_crank_m`].
pub fn calibrated(
    base: &RobotParams,
    contact_ratio: f64,
    targets: &CalibrationTargets,
) -> Result<RobotParams, StudyError> {
    let contact_ratio = validate::up_to("contact_ratio", contact_ratio, limits::RATIO)?;
    let mut p = base.clone();
    if let Some(f) = p.fam.friction.as_mut() {
        f.contact_ratio = contact_ratio;
    }
    let crank = breakaway_crank_m(
        &p,
        targets.zero_efficiency_angle_deg * sim_core::units::DEG,
        targets.zero_efficiency_mass_kg,
    )?;
    let mut leg =
        HoekenParams::standard(crank, base.leg.moment_arm_m, base.leg.max_crank_angle_rad);
    leg.branch = base.leg.branch;
    leg.claw_ratio = base.leg.claw_ratio;
    p.leg = leg;
    Ok(p)
}

fn trial<M: PointMap>(
    base: &RobotParams,
    contact_ratio: f64,
    targets: &CalibrationTargets,
    map: &mut M,
) -> Result<Trial, StudyError> {
    let p = calibrated(base, contact_ratio, targets)?;
    let peak = peak_braid_angle(
        &p,
        &[Knob::Mass(targets.peak_mass_kg)],
        &targets.search,
        targets.rtol,
        map,
    )?;
    Ok(Trial {
        contact_ratio,
        crank_m: p.leg.crank_m,
        peak_angle_deg: peak.at,
        peak_efficiency: peak.value,
    })
}

/// Fits the crank length and the friction scale of `params` to `targets` (module docs):
/// bisection over [`CalibrationTargets::contact_ratio_bracket`], each trial a
/// [`peak_braid_angle`] through `map`.
///
/// # Errors
/// [`StudyError::Param`] naming a target that is not positive and finite, or a bracket that is
/// not increasing; [`StudyError::NotBracketed`] if the peaks at the bracket's ends do not
/// straddle the target; as [`peak_braid_angle`] and [`breakaway_crank_m`].
pub fn calibrate<M: PointMap>(
    params: &RobotParams,
    targets: &CalibrationTargets,
    map: &mut M,
) -> Result<Calibration, StudyError> {
    validate::within("peak_angle_deg", targets.peak_angle_deg, limits::ANGLE_DEG)?;
    validate::within("peak_mass_kg", targets.peak_mass_kg, limits::MASS_KG)?;
    validate::within(
        "peak_tolerance_deg",
        targets.peak_tolerance_deg,
        limits::ANGLE_DEG,
    )?;
    let (mut lo, mut hi) = targets.contact_ratio_bracket;
    validate::within("contact_ratio_bracket.0", lo, limits::RATIO)?;
    validate::in_open("contact_ratio_bracket.1", hi, lo, f64::INFINITY)?;
    let target = targets.peak_angle_deg;
    let at_lo = trial(params, lo, targets, map)?;
    let at_hi = trial(params, hi, targets, map)?;
    let mut search = vec![at_lo, at_hi];
    if !(at_lo.peak_angle_deg > target && at_hi.peak_angle_deg < target) {
        return Err(StudyError::NotBracketed {
            target_deg: target,
            low: lo,
            high: hi,
            at_low_deg: at_lo.peak_angle_deg,
            at_high_deg: at_hi.peak_angle_deg,
        });
    }
    let best = loop {
        let mid = trial(params, 0.5 * (lo + hi), targets, map)?;
        search.push(mid);
        if (mid.peak_angle_deg - target).abs() < targets.peak_tolerance_deg || hi - lo < 1e-6 {
            break mid;
        }
        if mid.peak_angle_deg > target {
            lo = mid.contact_ratio;
        } else {
            hi = mid.contact_ratio;
        }
    };
    Ok(Calibration {
        params: calibrated(params, best.contact_ratio, targets)?,
        best,
        search,
    })
}
