//! The climbing robot as xtask uses it: the five parameter files, the tolerance of every
//! robot run, and the library's studies (`coupled_sim::robot::study`) at that tolerance on
//! rayon's pool.

use coupled_sim::MetricValue;
use coupled_sim::robot::study::{self, ClimbPoint, Knob, Peak, PeakSearch, PointMap, with_knobs};
use coupled_sim::robot::{ClimbRun, RobotModel, RobotParams};
use rayon::prelude::*;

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

/// Relative tolerance of every robot run of the figures and the calibration, BDF. Measured on
/// the baseline 10-step climb against rtol 1e-10: efficiency error 2.7e-5 at 1e-5, 5.1e-7 at
/// 1e-6, 5.4e-7 at 1e-7, 1.6e-7 at 1e-8, with 1504 / 2008 / 2745 / 3714 steps; ESDIRK34 needs
/// 1.5-2x the time for the same error. 1e-6 keeps efficiencies to about 1e-6.
pub(crate) const ROBOT_RTOL: f64 = 1e-6;

/// Reads the five committed parameter files.
///
/// # Errors
/// [`XtaskError::Io`] or a parse error naming the file.
pub(crate) fn read_robot() -> Result<RobotParams, XtaskError> {
    let mut texts = Vec::with_capacity(ROBOT_FILES.len());
    for (_, file) in ROBOT_FILES {
        let path = crate::workspace_root()
            .join("data")
            .join("params")
            .join(file);
        texts.push(std::fs::read_to_string(&path).map_err(XtaskError::io(&path))?);
    }
    Ok(RobotParams::from_json(
        &texts[0], &texts[1], &texts[2], &texts[3], &texts[4],
    )?)
}

/// The robot of `params` with `knobs` applied.
///
/// # Errors
/// [`XtaskError::Model`] naming the invalid parameter.
pub(crate) fn robot_model(params: &RobotParams, knobs: &[Knob]) -> Result<RobotModel, XtaskError> {
    let p = with_knobs(params, knobs).map_err(XtaskError::model)?;
    RobotModel::new(&p).map_err(XtaskError::model)
}

/// Runs `model` at [`ROBOT_RTOL`], sampling at `times_s`.
///
/// # Errors
/// [`XtaskError::Model`] if the integrator fails.
pub(crate) fn run_model(model: &RobotModel, times_s: &[f64]) -> Result<ClimbRun, XtaskError> {
    model
        .run(times_s, &model.default_config(ROBOT_RTOL))
        .map_err(XtaskError::model)
}

/// [`study::climb_point`] at [`ROBOT_RTOL`].
///
/// # Errors
/// [`XtaskError::Model`] if the robot cannot be built or integrated.
pub(crate) fn climb_point(params: &RobotParams, knobs: &[Knob]) -> Result<ClimbPoint, XtaskError> {
    study::climb_point(params, knobs, ROBOT_RTOL).map_err(XtaskError::model)
}

/// The system efficiency (eq. 33) of `params` with `knobs` at [`ROBOT_RTOL`], undefined when
/// the climb stopped short ([`ClimbRun::efficiency`]): for a map that leaves such cells blank,
/// where a study ([`climb_point`]) refuses them.
///
/// # Errors
/// [`XtaskError::Model`] if the robot cannot be built or integrated.
pub(crate) fn climb_efficiency(
    params: &RobotParams,
    knobs: &[Knob],
) -> Result<MetricValue, XtaskError> {
    Ok(study::climb(params, knobs, ROBOT_RTOL)
        .map_err(XtaskError::model)?
        .efficiency)
}

/// The library's studies on rayon's pool: every point of a [`PointMap`] in parallel.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Rayon;

impl PointMap for Rayon {
    fn map<P: Sync, R: Send>(&mut self, points: &[P], f: &(dyn Fn(&P) -> R + Sync)) -> Vec<R> {
        points.par_iter().map(f).collect()
    }
}

/// [`study::peak_braid_angle`] over 25–40° with a scan every `scan_step_deg` (in parallel)
/// and golden-section search to `tolerance_deg`, at [`ROBOT_RTOL`].
///
/// # Errors
/// [`XtaskError::Model`] for a bad setting or a failed run.
pub(crate) fn peak_braid_angle(
    params: &RobotParams,
    knobs: &[Knob],
    scan_step_deg: f64,
    tolerance_deg: f64,
) -> Result<Peak, XtaskError> {
    let search =
        PeakSearch::new(25.0, 40.0, scan_step_deg, tolerance_deg).map_err(XtaskError::model)?;
    study::peak_braid_angle(params, knobs, &search, ROBOT_RTOL, &mut Rayon)
        .map_err(XtaskError::model)
}
