//! The crank length at which a robot exactly fails to break away at the start of a step (the
//! first number of the calibration, claim T9).

use fam_model::{Fam, ForceLaw, QuasiStaticRegime};
use linkage_kinematics::{HoekenLeg, HoekenParams};
use sim_core::limits;
use sim_core::units::STANDARD_GRAVITY;
use sim_core::validate;

use super::StudyError;
use crate::robot::RobotParams;

/// The crank length `L` \[m\] at which a robot of `mass_kg` with initial braid angle
/// `alpha0_rad` exactly fails to break away at `θ3 = 0` and the operating pressure `P_op`
/// (standard Hoeken proportions, moment arm `r5` kept). The static balance of the active pair
/// at rest, friction included,
///
/// `n (F_m(0, P_op) − F_s(0, P_op)) r5 / Δy'(0) = m g`, with `Δy'(0) = c0 L`,
///
/// is solved in closed form: `L = n (F_m − F_s) r5 / (c0 m g)`. `F_m` is the muscle's force
/// law at zero strain (eqs. 9–11), `F_s` its static braid friction (eqs. 12–14, quasi-static),
/// `n` the active legs, `c0` the slope of the body rise at rest of the standard leg per unit
/// crank (eq. 24).
///
/// # Errors
/// [`StudyError::Param`] if `alpha0_rad` is outside (0, π/2) or `mass_kg` is not positive, or
/// the muscle or leg is invalid; [`StudyError::Eval`] if a force cannot be evaluated;
/// [`StudyError::NoBreakaway`] if static friction alone reaches the blocked force.
pub fn breakaway_crank_m(
    params: &RobotParams,
    alpha0_rad: f64,
    mass_kg: f64,
) -> Result<f64, StudyError> {
    let alpha0_rad = validate::in_open("alpha0_rad", alpha0_rad, 0.0, std::f64::consts::FRAC_PI_2)?;
    let mass_kg = validate::within("mass_kg", mass_kg, limits::MASS_KG)?;
    let mut fam_params = params.fam.clone();
    fam_params.geometry.initial_braid_angle_rad = alpha0_rad;
    let fam = Fam::new(fam_params)?;
    let p = validate::within(
        "setup.operating_pressure_pa",
        params.operating_pressure_pa(),
        limits::PRESSURE_PA,
    )?;
    let force_n = fam.force_law().force_n(0.0, p)?;
    let holding_n = match fam.friction() {
        Some(f) => f.quasi_static_force_n(fam.geometry(), 0.0, p, QuasiStaticRegime::Static)?,
        None => 0.0,
    };
    if force_n <= holding_n {
        return Err(StudyError::NoBreakaway {
            alpha0_rad,
            holding_n,
            force_n,
        });
    }
    let unit = HoekenParams::standard(1.0, 1.0, params.leg.max_crank_angle_rad);
    let c0 = HoekenLeg::new(unit)?.body_rise(0.0)?[1];
    let n = f64::from(params.setup.body.active_legs);
    Ok(n * (force_n - holding_n) * params.leg.moment_arm_m / (c0 * mass_kg * STANDARD_GRAVITY))
}
