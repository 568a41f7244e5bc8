//! Named variations of a robot parameter set ([`Knob`]) and one run reduced to its figures of
//! merit ([`ClimbPoint`]).

use sim_core::{ParamError, validate};

use super::{PeriodicStep, StudyError, check_rtol, periodic_step};
use crate::MetricValue;
use crate::robot::{ClimbRun, RobotModel, RobotParams};

/// One parameter of the Ch. II sensitivity studies and its value. Each knob sets exactly one
/// field, [`Knob::path`], so a famsim sweep over that path on the same parameter set runs the
/// same model; what follows from it (the inlet area from `r0`, the supply pressures from
/// `P_op`) is derived by [`RobotParams::resolve`] when the model is built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Knob {
    /// Initial braid angle α0 \[rad\].
    BraidAngle(f64),
    /// Initial braid radius r0 \[m\].
    Radius(f64),
    /// Pump displacement \[m³/rev\].
    Displacement(f64),
    /// Robot mass \[kg\].
    Mass(f64),
    /// Operating pressure `P_op` \[Pa\], gauge.
    Pressure(f64),
    /// Supply voltage \[V\].
    Voltage(f64),
}

impl Knob {
    /// The field it sets, as a path in a famsim scenario file.
    pub fn path(self) -> &'static str {
        match self {
            Knob::BraidAngle(_) => "fam.geometry.initial_braid_angle_rad",
            Knob::Radius(_) => "fam.geometry.initial_braid_radius_m",
            Knob::Displacement(_) => "supply.pump.displacement_m3_per_rev",
            Knob::Mass(_) => "setup.body.mass_kg",
            Knob::Pressure(_) => "setup.operating_pressure_pa",
            Knob::Voltage(_) => "setup.voltage_v",
        }
    }

    /// Its value (SI, as in the variant's docs).
    pub fn value(self) -> f64 {
        match self {
            Knob::BraidAngle(v)
            | Knob::Radius(v)
            | Knob::Displacement(v)
            | Knob::Mass(v)
            | Knob::Pressure(v)
            | Knob::Voltage(v) => v,
        }
    }

    /// Sets [`Knob::path`] of `params` to [`Knob::value`].
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] naming the path if the value is not positive and finite
    /// (every knob is a positive quantity; the model checks the rest when it is built).
    pub fn apply(self, params: &mut RobotParams) -> Result<(), ParamError> {
        let v = validate::positive(self.path(), self.value())?;
        match self {
            Knob::BraidAngle(_) => params.fam.geometry.initial_braid_angle_rad = v,
            Knob::Radius(_) => params.fam.geometry.initial_braid_radius_m = v,
            Knob::Displacement(_) => params.supply.pump.displacement_m3_per_rev = v,
            Knob::Mass(_) => params.setup.body.mass_kg = v,
            Knob::Pressure(_) => params.setup.operating_pressure_pa = Some(v),
            Knob::Voltage(_) => params.setup.voltage_v = v,
        }
        Ok(())
    }
}

/// `params` with `knobs` applied in order.
///
/// # Errors
/// As [`Knob::apply`].
pub fn with_knobs(params: &RobotParams, knobs: &[Knob]) -> Result<RobotParams, StudyError> {
    let mut p = params.clone();
    for k in knobs {
        k.apply(&mut p)?;
    }
    Ok(p)
}

/// A run reduced to what the sweeps plot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClimbPoint {
    /// System efficiency (eq. 33, the whole run from a charged accumulator at rest) [-], of a
    /// run that defines it.
    pub efficiency: f64,
    /// Average velocity over the whole run \[m/s\].
    pub velocity_m_per_s: f64,
    /// The last complete step at periodic steady state ([`periodic_step`]).
    pub periodic: PeriodicStep,
}

/// Runs `params` with `knobs` applied, BDF at relative tolerance `rtol`
/// ([`RobotModel::default_config`]), without samples.
///
/// # Errors
/// [`StudyError::Param`] for a bad knob or `rtol` outside (0, 1); [`StudyError::Model`] if the
/// robot cannot be built or integrated.
pub fn climb(params: &RobotParams, knobs: &[Knob], rtol: f64) -> Result<ClimbRun, StudyError> {
    let rtol = check_rtol(rtol)?;
    let model = RobotModel::new(&with_knobs(params, knobs)?)?;
    Ok(model.run(&[], &model.default_config(rtol))?)
}

/// [`climb`] reduced to a [`ClimbPoint`], with its step at periodic steady state.
///
/// # Errors
/// As [`climb`]; [`StudyError::Undefined`] if the run defines no efficiency (it stopped short
/// of its steps, [`ClimbRun::efficiency`]), so that no study plots one. A map that shows such
/// cells blank runs [`climb`] and reads [`ClimbRun::efficiency`] instead.
pub fn climb_point(
    params: &RobotParams,
    knobs: &[Knob],
    rtol: f64,
) -> Result<ClimbPoint, StudyError> {
    let rtol = check_rtol(rtol)?;
    let p = with_knobs(params, knobs)?;
    let model = RobotModel::new(&p)?;
    let run = model.run(&[], &model.default_config(rtol))?;
    match run.efficiency {
        MetricValue::Defined(efficiency) => Ok(ClimbPoint {
            efficiency,
            velocity_m_per_s: run.average_velocity_m_per_s,
            periodic: periodic_step(&model, &p, &run)?,
        }),
        MetricValue::Undefined(reason) => Err(StudyError::Undefined {
            knobs: knobs.to_vec(),
            outcome: run.outcome.name(),
            reason,
        }),
    }
}
