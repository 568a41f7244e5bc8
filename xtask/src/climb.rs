//! The climbing robot as xtask uses it: the five parameter files, the sweep variations of
//! Ch. II (braid angle, radius, pump displacement, mass, pressure, voltage, contact ratio), one
//! run reduced to its figures of merit, and the breakaway crank length of the calibration.

use coupled_sim::robot::{ClimbRun, RobotModel, RobotParams};
use fam_model::{Fam, ForceLaw, QuasiStaticRegime};
use linkage_kinematics::{HoekenLeg, HoekenParams};
use rayon::prelude::*;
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

/// One parameter of the Ch. II sensitivity studies, and its value.
#[derive(Debug, Clone, Copy, PartialEq)]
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
}

/// Runs `params` with `knobs` applied (no samples).
///
/// # Errors
/// [`XtaskError::Model`] if the robot cannot be built or integrated.
pub(crate) fn climb(params: &RobotParams, knobs: &[Knob]) -> Result<ClimbRun, XtaskError> {
    run_model(&robot_model(params, knobs)?, &[])
}

/// The robot of `params` with `knobs` applied.
///
/// # Errors
/// [`XtaskError::Model`] naming the invalid parameter.
pub(crate) fn robot_model(params: &RobotParams, knobs: &[Knob]) -> Result<RobotModel, XtaskError> {
    let mut p = params.clone();
    for k in knobs {
        k.apply(&mut p);
    }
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

/// [`climb`] reduced to a [`ClimbPoint`].
///
/// # Errors
/// As [`climb`].
pub(crate) fn climb_point(params: &RobotParams, knobs: &[Knob]) -> Result<ClimbPoint, XtaskError> {
    let run = climb(params, knobs)?;
    Ok(ClimbPoint {
        efficiency: run.efficiency,
        velocity_m_per_s: run.average_velocity_m_per_s,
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

/// The initial braid angle \[deg\] in 25–40° at which the efficiency of `params` with `knobs`
/// peaks, and the peak efficiency: a scan every `scan_step_deg` (in parallel), then
/// golden-section search to `tolerance_deg` between the best scan point's neighbours (the peak
/// is a kink where refill and contraction times cross, so no smoothness is assumed).
///
/// # Errors
/// As [`climb`].
pub(crate) fn peak_braid_angle(
    params: &RobotParams,
    knobs: &[Knob],
    scan_step_deg: f64,
    tolerance_deg: f64,
) -> Result<Peak, XtaskError> {
    let efficiency = |deg: f64| -> Result<f64, XtaskError> {
        let mut all = knobs.to_vec();
        all.push(Knob::BraidAngle(deg * sim_core::units::DEG));
        Ok(climb_point(params, &all)?.efficiency)
    };
    let n = (15.0 / scan_step_deg).round().max(2.0) as usize;
    let grid: Vec<f64> = (0..=n).map(|k| 25.0 + 15.0 * k as f64 / n as f64).collect();
    let values: Vec<f64> = grid
        .par_iter()
        .map(|&a| efficiency(a))
        .collect::<Result<_, _>>()?;
    let best = values
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map_or(0, |(i, _)| i);
    let (mut a, mut b) = (
        grid[best.saturating_sub(1)],
        grid[(best + 1).min(grid.len() - 1)],
    );
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - phi * (b - a), a + phi * (b - a));
    let (mut fc, mut fd) = (efficiency(c)?, efficiency(d)?);
    let mut runs = grid.len() + 3;
    while b - a > tolerance_deg {
        runs += 1;
        if fc > fd {
            (b, d, fd) = (d, c, fc);
            c = b - phi * (b - a);
            fc = efficiency(c)?;
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + phi * (b - a);
            fd = efficiency(d)?;
        }
    }
    let peak = 0.5 * (a + b);
    Ok(Peak {
        angle_deg: peak,
        efficiency: efficiency(peak)?,
        runs,
    })
}

/// Where an efficiency peaks over the braid angle ([`peak_braid_angle`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Peak {
    /// Initial braid angle of the peak \[deg\].
    pub(crate) angle_deg: f64,
    /// Efficiency there [-].
    pub(crate) efficiency: f64,
    /// Robot runs the search made.
    pub(crate) runs: usize,
}

#[cfg(test)]
mod tests {
    use super::*;
    use coupled_sim::robot::Climber;
    use sim_core::units::DEG;

    /// The breakaway crank length makes the climber's own force balance at rest zero: net force
    /// equals static capacity to rounding, for the committed robot at the T9 point and at
    /// another angle and mass.
    #[test]
    fn breakaway_crank_zeroes_the_climbers_balance() {
        let base = read_robot().unwrap();
        for (alpha_deg, mass) in [(36.2, 5.0), (30.0, 3.0)] {
            let crank = breakaway_crank_m(&base, alpha_deg * DEG, mass).unwrap();
            let mut p = base.clone();
            p.fam.geometry.initial_braid_angle_rad = alpha_deg * DEG;
            p.setup.body.mass_kg = mass;
            p.leg = HoekenParams::standard(crank, p.leg.moment_arm_m, p.leg.max_crank_angle_rad);
            let fam = Fam::new(p.fam.clone()).unwrap();
            let climber = Climber::new(fam, HoekenLeg::new(p.leg).unwrap(), p.setup.body).unwrap();
            let drive = climber.drive(0.0, p.operating_pressure_pa()).unwrap();
            let gap = drive.net_force_n - drive.static_capacity_n;
            assert!(gap.abs() < 1e-9 * climber.weight_n(), "{drive:?}");
        }
    }

    /// Friction that exceeds the blocked force is a named error, not a negative length.
    #[test]
    fn breakaway_without_a_solution_is_an_error() {
        let mut base = read_robot().unwrap();
        if let Some(f) = base.fam.friction.as_mut() {
            f.contact_ratio = 3.0;
        }
        assert!(matches!(
            breakaway_crank_m(&base, 36.2 * DEG, 5.0),
            Err(XtaskError::Invalid(_))
        ));
    }
}
