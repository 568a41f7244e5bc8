//! The fittable parameters: their names, where they live in a muscle parameter file
//! ([`fam_model::FamParams`]), and their bounds, which are the ranges the model's validators
//! accept (`sim_core::limits`, and the bladder's own rules).

use fam_model::{ContactSurface, FamParams, ForceLawParams, FrictionParams};
use sim_core::limits;

use crate::error::FitError;

/// One fittable parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FitParam {
    /// Force correction factor γ_F [-] (eqs. 9–10), `force_law.force_correction`.
    ForceCorrection,
    /// Strain correction factor k_ε [-] (eqs. 9, 11), `force_law.strain_correction`.
    StrainCorrection,
    /// Static braid friction coefficient f_s [-] (eq. 13), `friction.static_coefficient`.
    StaticFriction,
    /// Kinetic braid friction coefficient f_k [-] (eq. 13), `friction.kinetic_coefficient`.
    KineticFriction,
    /// Stribeck velocity ẋ_s \[m/s\] (eq. 13), `friction.stribeck_velocity_m_per_s`.
    StribeckVelocity,
    /// Young's modulus E of the bladder wall \[Pa\] (model E1), `force_law.youngs_modulus_pa`.
    BladderModulus,
    /// Bladder wall thickness t \[m\] (model E1), `force_law.thickness_m`.
    BladderThickness,
    /// Bladder hoop prestrain δ [-] (model E1), `force_law.hoop_prestrain`.
    HoopPrestrain,
}

/// Which part of the muscle a parameter belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Group {
    Corrected,
    Friction,
    Bladder,
}

impl FitParam {
    /// Every fittable parameter, in the order a fit reports them.
    pub const ALL: [FitParam; 8] = [
        FitParam::ForceCorrection,
        FitParam::StrainCorrection,
        FitParam::StaticFriction,
        FitParam::KineticFriction,
        FitParam::StribeckVelocity,
        FitParam::BladderModulus,
        FitParam::BladderThickness,
        FitParam::HoopPrestrain,
    ];

    /// Short name (`gamma_f`, `k_eps`, `f_s`, `f_k`, `x_dot_s`, `modulus`, `thickness`,
    /// `prestrain`), as `famsim fit --fit` takes it.
    pub fn name(self) -> &'static str {
        match self {
            FitParam::ForceCorrection => "gamma_f",
            FitParam::StrainCorrection => "k_eps",
            FitParam::StaticFriction => "f_s",
            FitParam::KineticFriction => "f_k",
            FitParam::StribeckVelocity => "x_dot_s",
            FitParam::BladderModulus => "modulus",
            FitParam::BladderThickness => "thickness",
            FitParam::HoopPrestrain => "prestrain",
        }
    }

    /// The field of the parameter file that holds it (also accepted as a name).
    pub fn field(self) -> &'static str {
        match self {
            FitParam::ForceCorrection => "force_correction",
            FitParam::StrainCorrection => "strain_correction",
            FitParam::StaticFriction => "static_coefficient",
            FitParam::KineticFriction => "kinetic_coefficient",
            FitParam::StribeckVelocity => "stribeck_velocity_m_per_s",
            FitParam::BladderModulus => "youngs_modulus_pa",
            FitParam::BladderThickness => "thickness_m",
            FitParam::HoopPrestrain => "hoop_prestrain",
        }
    }

    /// ASCII unit.
    pub fn unit(self) -> &'static str {
        match self {
            FitParam::StribeckVelocity => "m/s",
            FitParam::BladderModulus => "Pa",
            FitParam::BladderThickness => "m",
            _ => "-",
        }
    }

    /// The parameter named `name` (its short name or its field, any case).
    ///
    /// # Errors
    /// [`FitError::UnknownParameter`] listing the fittable names.
    pub fn from_name(name: &str) -> Result<FitParam, FitError> {
        let key = name.trim().to_ascii_lowercase();
        FitParam::ALL
            .into_iter()
            .find(|p| p.name() == key || p.field() == key)
            .ok_or_else(|| FitError::UnknownParameter {
                name: name.to_owned(),
                accepted: FitParam::ALL
                    .iter()
                    .map(|p| format!("`{}`", p.name()))
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// Parameters from a comma-separated list (`gamma_f,k_eps`).
    ///
    /// # Errors
    /// [`FitError::UnknownParameter`], [`FitError::RepeatedParameter`] or
    /// [`FitError::NoParameters`].
    pub fn parse_list(list: &str) -> Result<Vec<FitParam>, FitError> {
        let mut out: Vec<FitParam> = Vec::new();
        for name in list.split(',').filter(|n| !n.trim().is_empty()) {
            let p = FitParam::from_name(name)?;
            if out.contains(&p) {
                return Err(FitError::RepeatedParameter { name: p.name() });
            }
            out.push(p);
        }
        if out.is_empty() {
            return Err(FitError::NoParameters);
        }
        Ok(out)
    }

    pub(crate) fn group(self) -> Group {
        match self {
            FitParam::ForceCorrection | FitParam::StrainCorrection => Group::Corrected,
            FitParam::StaticFriction | FitParam::KineticFriction | FitParam::StribeckVelocity => {
                Group::Friction
            }
            FitParam::BladderModulus | FitParam::BladderThickness | FitParam::HoopPrestrain => {
                Group::Bladder
            }
        }
    }

    /// `[lower, upper]` the validators accept (the thickness below the braid radius `r0`, the
    /// prestrain below 1), the range the fit keeps the parameter in.
    pub fn bounds(self, params: &FamParams) -> (f64, f64) {
        let limit = |l: limits::Limit| (l.min, l.max);
        match self {
            FitParam::ForceCorrection | FitParam::StrainCorrection => limit(limits::RATIO),
            FitParam::StaticFriction | FitParam::KineticFriction => {
                (0.0, limits::FRICTION_COEFFICIENT.max)
            }
            FitParam::StribeckVelocity => limit(limits::SPEED_M_PER_S),
            FitParam::BladderModulus => limit(limits::MODULUS_PA),
            FitParam::BladderThickness => (0.0, params.geometry.initial_braid_radius_m),
            FitParam::HoopPrestrain => (0.0, 1.0),
        }
    }

    /// The parameter's value in `params` (`None` if the file has no place for it yet).
    pub fn get(self, params: &FamParams) -> Option<f64> {
        let friction = params.friction.as_ref();
        match (&params.force_law, self) {
            (ForceLawParams::Corrected(c), FitParam::ForceCorrection) => Some(c.force_correction),
            (ForceLawParams::Corrected(c), FitParam::StrainCorrection) => Some(c.strain_correction),
            (ForceLawParams::ElasticBladder(b), FitParam::BladderModulus) => {
                Some(b.youngs_modulus_pa)
            }
            (ForceLawParams::ElasticBladder(b), FitParam::BladderThickness) => Some(b.thickness_m),
            (ForceLawParams::ElasticBladder(b), FitParam::HoopPrestrain) => Some(b.hoop_prestrain),
            (_, FitParam::StaticFriction) => friction.map(|f| f.static_coefficient),
            (_, FitParam::KineticFriction) => friction.map(|f| f.kinetic_coefficient),
            (_, FitParam::StribeckVelocity) => friction.map(|f| f.stribeck_velocity_m_per_s),
            _ => None,
        }
    }

    /// Writes `value` into `params`, which must hold the parameter's place (see
    /// [`crate::prepare`]).
    pub(crate) fn set(self, params: &mut FamParams, value: f64) {
        let friction = params.friction.as_mut();
        match (&mut params.force_law, self) {
            (ForceLawParams::Corrected(c), FitParam::ForceCorrection) => c.force_correction = value,
            (ForceLawParams::Corrected(c), FitParam::StrainCorrection) => {
                c.strain_correction = value;
            }
            (ForceLawParams::ElasticBladder(b), FitParam::BladderModulus) => {
                b.youngs_modulus_pa = value;
            }
            (ForceLawParams::ElasticBladder(b), FitParam::BladderThickness) => {
                b.thickness_m = value;
            }
            (ForceLawParams::ElasticBladder(b), FitParam::HoopPrestrain) => {
                b.hoop_prestrain = value;
            }
            (_, FitParam::StaticFriction) => {
                if let Some(f) = friction {
                    f.static_coefficient = value;
                }
            }
            (_, FitParam::KineticFriction) => {
                if let Some(f) = friction {
                    f.kinetic_coefficient = value;
                }
            }
            (_, FitParam::StribeckVelocity) => {
                if let Some(f) = friction {
                    f.stribeck_velocity_m_per_s = value;
                }
            }
            _ => {}
        }
    }
}

/// Starting friction when the parameter file has none and friction is fitted [assumption,
/// docs/DECISIONS.md]: f_s = 0.2 > f_k = 0.1 (so the Stribeck velocity's derivative is not
/// zero at the start), ẋ_s = 0.05 m/s, no contact-ratio correction (1/κ_c = 1; it multiplies
/// f_s and f_k and so cannot be fitted with them), the default S-a contact surface and the
/// 1e-4 m/s sign smoothing of the Table 3 file.
pub const DEFAULT_FRICTION: FrictionParams = FrictionParams {
    static_coefficient: 0.2,
    kinetic_coefficient: 0.1,
    stribeck_velocity_m_per_s: 0.05,
    contact_ratio: 1.0,
    contact_surface: ContactSurface::FibreCrossing,
    sign_smoothing_velocity_m_per_s: 1e-4,
};
