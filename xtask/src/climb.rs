//! The climbing robot as xtask uses it: the five parameter files, the sweep variations of
//! Ch. II (braid angle, radius, pump displacement, mass, pressure, voltage, contact ratio), one
//! run reduced to its figures of merit, and the breakaway crank length of the calibration.

use coupled_sim::robot::{ClimbOutcome, ClimbRun, RobotModel, RobotParams};
use fam_model::{Fam, ForceLaw, QuasiStaticRegime};
use linkage_kinematics::{HoekenLeg, HoekenParams};
use serde::Serialize;
use sim_core::units::STANDARD_GRAVITY;

use crate::XtaskError;

/// The parameter files of the robot, in [`RobotParams::from_json`] order, with the input name a
/// figure records each under.
pub(crate) const ROBOT_FILES: [(&str, &str); 5] = [
    ("muscle", "table3_fam.json"),
    ("leg", "hoeken_leg.json"),
    ("motor", "table3_motor.json"),
    ("supply", "table3_supply.json"),
    ("robot", "climbing_robot.json"),
];

/// Relative tolerance of every robot run of the figures and the calibration (efficiencies to
/// about 1e-6 relative; measured: 1e-7 and 1e-9 agree to 2e-6 on the baseline).
pub(crate) const ROBOT_RTOL: f64 = 1e-7;

/// Reads the five committed parameter files.
///
/// # Errors
/// [`XtaskError::Io`] or a parse error naming the file.
pub(crate) fn read_robot() -> Result<RobotParams, XtaskError> {
    let mut texts = Vec::with_capacity(ROBOT_FILES.len());
    for (_, file) in ROBOT_FILES {
        let path = crate::workspace_root().join("data").join("params").join(file);
        texts.push(std::fs::read_to_string(&path).map_err(XtaskError::io(&path))?);
    }
    Ok(RobotParams::from_json(
        &texts[0], &texts[1], &texts[2], &texts[3], &texts[4],
    )?)
}

/// One parameter of the Ch. II sensitivity studies, and its value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) enum Knob {
    /// Initial braid angle α0 \[rad\].
    BraidAngle(f64),
    /// Initial braid radius r0 \[m\] (the line's inlet area follows it, `π r0²`).
    Radius(f64),
    /// Pump displacement [m³/rev].
    Displacement(f64),
    /// Robot mass \[kg\].
    Mass(f64),
    /// Operating pressure \[Pa\].
    Pressure(f64),
    /// Supply voltage \[V\].
    Voltage(f64),
}

impl Knob {
    /// Applies the setting to `params`.
    pub(crate) fn apply(self, params: &mut RobotParams) {
        match self {
            Knob::BraidAngle(a) => params.fam.geometry.initial_braid_angle_rad = a,
            Knob::Radius(r) => {
                params.fam.geometry.initial_braid_radius_m = r;
                params.supply.line.inlet_area_m2 = std::f64::consts::PI * r * r;
            }
            Knob::Displacement(d) => params.supply.pump.displacement_m3_per_rev = d,
            Knob::Mass(m) => params.setup.body.mass_kg = m,
            Knob::Pressure(p) => params.set_operating_pressure(p),
            Knob::Voltage(v) => params.setup.voltage_v = v,
        }
    }
}

/// A run reduced to what the sweeps plot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ClimbPoint {
    /// System efficiency (eq. 33) [-].
    pub(crate) efficiency: f64,
    /// Average velocity [m/s].
    pub(crate) velocity_m_per_s: f64,
    /// Steps completed.
    pub(crate) steps: usize,
    /// How the run ended.
    pub(crate) outcome: ClimbOutcome,
}

/// Runs `params` with `knobs` applied (no samples).
///
/// # Errors
/// [`XtaskError::Model`] if the robot cannot be built or integrated.
pub(crate) fn climb(params: &RobotParams, knobs: &[Knob]) -> Result<ClimbRun, XtaskError> {
    climb_sampled(params, knobs, &[])
}

/// Runs `params` with `knobs` applied, sampling at `times_s`.
///
/// # Errors
/// As [`climb`].
pub(crate) fn climb_sampled(
    params: &RobotParams,
    knobs: &[Knob],
    times_s: &[f64],
) -> Result<ClimbRun, XtaskError> {
    let mut p = params.clone();
    for k in knobs {
        k.apply(&mut p);
    }
    let model = RobotModel::new(&p).map_err(XtaskError::model)?;
    model
        .run(times_s, &model.default_config(ROBOT_RTOL))
        .map_err(XtaskError::model)
}

/// [`climb`] reduced to a [`ClimbPoint`].
///
/// # Errors
/// As [`climb`].
pub(crate) fn climb_point(params: &RobotParams, knobs: &[Knob]) -> Result<ClimbPoint, XtaskError> {
    let run = climb(params, knobs)?;
    Ok(ClimbPoint {
        efficiency: run.efficiency,
        velocity_m_per_s: run.average_velocity_m_per_s,
        steps: run.steps.len(),
        outcome: run.outcome,
    })
}

/// The crank length `L` \[m\] at which a robot of `mass_kg` with braid angle `alpha0_rad`
/// exactly fails to break away at `θ3 = 0` and the operating pressure (standard Hoeken
/// proportions, moment arm kept):
/// `n (F_m(0, P) − F_s(0, P)) r5 / Δy'(0) = m g`, with `Δy'(0) = c0 L` (`c0` the standard leg's
/// slope at rest per unit crank, 1).
///
/// # Errors
/// A parameter or evaluation error, or [`XtaskError::Invalid`] if static friction alone exceeds
/// the blocked force (no crank length breaks away).
pub(crate) fn breakaway_crank_m(
    params: &RobotParams,
    alpha0_rad: f64,
    mass_kg: f64,
) -> Result<f64, XtaskError> {
    let mut fam_params = params.fam.clone();
    fam_params.geometry.initial_braid_angle_rad = alpha0_rad;
    let fam = Fam::new(fam_params)?;
    let p = params.operating_pressure_pa();
    let force = fam.force_law().force_n(0.0, p)?;
    let holding = match fam.friction() {
        Some(f) => f.quasi_static_force_n(fam.geometry(), 0.0, p, QuasiStaticRegime::Static)?,
        None => 0.0,
    };
    if force <= holding {
        return Err(XtaskError::Invalid(format!(
            "at alpha0 = {alpha0_rad} rad static friction {holding} N exceeds the blocked force \
             {force} N: no leg breaks away"
        )));
    }
    let unit = HoekenParams::standard(1.0, 1.0, params.leg.max_crank_angle_rad);
    let c0 = HoekenLeg::new(unit)?.body_rise(0.0)?[1];
    let n = f64::from(params.setup.body.active_legs);
    Ok(n * (force - holding) * params.leg.moment_arm_m / (c0 * mass_kg * STANDARD_GRAVITY))
}
