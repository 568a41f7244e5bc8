//! A complete muscle as described by one parameter file: geometry, force law and optional braid
//! friction.

use crate::bladder::{BladderParams, ElasticBladderForce};
use crate::force::{
    CorrectedForce, CorrectionParams, ForceEval, ForceLaw, IdealForce, MeasuredPerformance,
};
use crate::friction::{BraidFriction, FrictionParams, QuasiStaticRegime};
use crate::geometry::{FamGeometry, GeometryParams};
use crate::quasi_static::QuasiStaticActuator;
use serde::{Deserialize, Serialize};
use sim_core::{EvalError, ParamError, ParamFile};

/// Parameters of one muscle, the `params` object of a `data/params/*fam*.json` file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FamParams {
    /// Rest geometry of the braided sleeve.
    pub geometry: GeometryParams,
    /// Which force law, with its constants.
    pub force_law: ForceLawParams,
    /// Braid friction; absent for a frictionless muscle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<FrictionParams>,
}

/// The force law of a parameter file, tagged by `"kind"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ForceLawParams {
    /// [`IdealForce`] (eq. 6).
    Ideal,
    /// [`CorrectedForce`] from its factors (eq. 9).
    Corrected(CorrectionParams),
    /// [`CorrectedForce`] from a measured blocked force and free strain (eqs. 10–11).
    CorrectedFromMeasurement(MeasuredPerformance),
    /// [`ElasticBladderForce`] (model E1).
    ElasticBladder(BladderParams),
}

/// The force law of a muscle built from a parameter file.
#[derive(Debug, Clone, PartialEq)]
pub enum FamForceLaw {
    /// Ideal virtual-work force.
    Ideal(IdealForce),
    /// Corrected force.
    Corrected(CorrectedForce),
    /// Elastic-bladder force.
    ElasticBladder(ElasticBladderForce),
}

impl ForceLaw for FamForceLaw {
    fn geometry(&self) -> &FamGeometry {
        match self {
            FamForceLaw::Ideal(law) => law.geometry(),
            FamForceLaw::Corrected(law) => law.geometry(),
            FamForceLaw::ElasticBladder(law) => law.geometry(),
        }
    }

    fn evaluate(&self, strain: f64, gauge_pressure_pa: f64) -> Result<ForceEval, EvalError> {
        match self {
            FamForceLaw::Ideal(law) => law.evaluate(strain, gauge_pressure_pa),
            FamForceLaw::Corrected(law) => law.evaluate(strain, gauge_pressure_pa),
            FamForceLaw::ElasticBladder(law) => law.evaluate(strain, gauge_pressure_pa),
        }
    }
}

/// One validated muscle.
#[derive(Debug, Clone, PartialEq)]
pub struct Fam {
    params: FamParams,
    law: FamForceLaw,
    friction: Option<BraidFriction>,
}

impl Fam {
    /// Validates the parameters and builds the muscle.
    ///
    /// # Errors
    /// [`ParamError`] naming the first invalid field.
    pub fn new(params: FamParams) -> Result<Fam, ParamError> {
        let geometry = FamGeometry::new(params.geometry)?;
        let law = match &params.force_law {
            ForceLawParams::Ideal => FamForceLaw::Ideal(IdealForce::new(geometry)),
            ForceLawParams::Corrected(c) => {
                FamForceLaw::Corrected(CorrectedForce::new(geometry, *c)?)
            }
            ForceLawParams::CorrectedFromMeasurement(m) => {
                FamForceLaw::Corrected(CorrectedForce::from_measurement(geometry, m)?)
            }
            ForceLawParams::ElasticBladder(b) => FamForceLaw::ElasticBladder(
                ElasticBladderForce::new(geometry, b.material()?, b.thickness_m, b.hoop_prestrain)?,
            ),
        };
        let friction = params.friction.map(BraidFriction::new).transpose()?;
        Ok(Fam {
            params,
            law,
            friction,
        })
    }

    /// Reads and validates a muscle parameter file (`{"source": …, "params": FamParams}`).
    ///
    /// # Errors
    /// [`ParamError::Parse`] for malformed JSON or an unknown field, otherwise as [`Fam::new`].
    pub fn from_json(json: &str) -> Result<Fam, ParamError> {
        Fam::new(ParamFile::<FamParams>::from_json(json)?.params)
    }

    /// The parameters the muscle was built from.
    pub fn params(&self) -> &FamParams {
        &self.params
    }

    /// The sleeve geometry.
    pub fn geometry(&self) -> &FamGeometry {
        self.law.geometry()
    }

    /// The force law.
    pub fn force_law(&self) -> &FamForceLaw {
        &self.law
    }

    /// The braid friction model, if the muscle has one.
    pub fn friction(&self) -> Option<&BraidFriction> {
        self.friction.as_ref()
    }

    /// Threshold pressure \[Pa\]: 0 unless the force law has an elastic bladder.
    pub fn threshold_pressure_pa(&self) -> f64 {
        match &self.law {
            FamForceLaw::ElasticBladder(law) => law.threshold_pressure_pa(),
            FamForceLaw::Ideal(_) | FamForceLaw::Corrected(_) => 0.0,
        }
    }

    /// The muscle at constant pressure, with its friction (if any) in the given regime.
    pub fn quasi_static(&self, regime: QuasiStaticRegime) -> QuasiStaticActuator<'_> {
        QuasiStaticActuator::new(&self.law, self.friction.as_ref().map(|f| (f, regime)))
    }
}
