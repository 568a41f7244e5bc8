//! Thin-walled elastic bladder inside the braid (reconstruction model E1, used by Chapters III
//! and IV; `shared/docs/model-reconstruction.md` §1.5).
//!
//! Energy method: the fluid does work `P dV`, the bladder stores strain energy `U = V_b W`, so
//! the contraction force is
//!
//! ```text
//! F(ε, P) = [P dV/dε − V_b dW/dε] / l0,            V_b = 2π r0 l0 t   (constant wall volume)
//! ```
//!
//! with `V(ε)` the ideal sleeve volume ([`crate::FamGeometry::volume`]). The bladder's natural
//! radius is smaller than the braid's by a hoop prestrain δ, so its strains, measured from its
//! natural state, are
//!
//! ```text
//! ε_z = −ε,     ε_θ = (1 + δ) λ_θ − 1,     λ_θ = sin α / sin α0 = R / r0.
//! ```
//!
//! Threshold and lag pressure (the pressure at which the contact force vanishes at rest, and at
//! strain ε):
//!
//! ```text
//! P_th = V_b dW/dε(0) / dV/dε(0),          P_lag(ε) = V_b dW/dε(ε) / dV/dε(ε),   P_lag(0) = P_th.
//! ```
//!
//! For the Hookean plane-stress law this is the closed form
//! `P_th = (2 t E' δ / r0) [(1 + δ) cot² α0 − ν] / (2 cot² α0 − 1)`, `E' = E / (1 − ν²)`.
//! Below `P_th` the bladder does not yet bear on the braid and the muscle makes no force at any
//! strain ([`ElasticBladderForce::evaluate`] returns 0); at and above it the contact force
//! applies, and is negative (the muscle resists) when the muscle is held beyond its free strain.
//!
//! Assumptions [A]: the wall is thin (`t < r0`; the fluid volume uses the braid radius, not the
//! inner radius `r0 − t`), its volume is constant, and the fluid that pre-inflates the bladder
//! up to contact is not counted. Material constants are unknown in the dissertation; defaults
//! (latex-like E = 1.5 MPa, ν = 0.5, δ = 0.15) live in `data/params/` with their source notes.

use crate::force::{ForceEval, ForceLaw, check_pressure};
use crate::geometry::FamGeometry;
use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{Bound, EvalError, ParamError, Range, validate};
use std::f64::consts::PI;

/// Strain-energy density of the bladder wall and its derivatives in the two in-plane strains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyDensity {
    /// Energy density $W$ [J/m³ = Pa].
    pub energy_pa: f64,
    /// $\partial W/\partial\varepsilon_z$ \[Pa\].
    pub d_axial_pa: f64,
    /// $\partial W/\partial\varepsilon_\theta$ \[Pa\].
    pub d_hoop_pa: f64,
    /// $\partial^2 W/\partial\varepsilon_z^2$ \[Pa\].
    pub d2_axial_pa: f64,
    /// $\partial^2 W/\partial\varepsilon_z\partial\varepsilon_\theta$ \[Pa\].
    pub d2_axial_hoop_pa: f64,
    /// $\partial^2 W/\partial\varepsilon_\theta^2$ \[Pa\].
    pub d2_hoop_pa: f64,
}

/// A plane-stress strain-energy law of the bladder wall, in engineering strains measured from the
/// wall's natural (stress-free) state.
pub trait StrainEnergy {
    /// Energy density and derivatives at axial strain `axial` and hoop strain `hoop` [-].
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] when a stretch `1 + strain` is not positive.
    fn density(&self, axial: f64, hoop: f64) -> Result<EnergyDensity, EvalError>;
}

/// Hookean plane stress: `W = (E'/2)(ε_z² + ε_θ² + 2ν ε_z ε_θ)`, `E' = E/(1 − ν²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hookean {
    plane_stress_modulus_pa: f64,
    poisson_ratio: f64,
}

impl Hookean {
    /// From Young's modulus \[Pa\] and Poisson's ratio [-].
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] for `youngs_modulus_pa` not positive or `poisson_ratio`
    /// outside `[0, 0.5]`.
    pub fn new(youngs_modulus_pa: f64, poisson_ratio: f64) -> Result<Hookean, ParamError> {
        let e = validate::within("youngs_modulus_pa", youngs_modulus_pa, limits::MODULUS_PA)?;
        let nu = validate::in_closed("poisson_ratio", poisson_ratio, 0.0, 0.5)?;
        Ok(Hookean {
            plane_stress_modulus_pa: e / (1.0 - nu * nu),
            poisson_ratio: nu,
        })
    }
}

impl StrainEnergy for Hookean {
    fn density(&self, axial: f64, hoop: f64) -> Result<EnergyDensity, EvalError> {
        let (e, nu) = (self.plane_stress_modulus_pa, self.poisson_ratio);
        Ok(EnergyDensity {
            energy_pa: 0.5 * e * (axial * axial + hoop * hoop + 2.0 * nu * axial * hoop),
            d_axial_pa: e * (axial + nu * hoop),
            d_hoop_pa: e * (hoop + nu * axial),
            d2_axial_pa: e,
            d2_axial_hoop_pa: e * nu,
            d2_hoop_pa: e,
        })
    }
}

/// Incompressible neo-Hookean membrane:
/// `W = (μ/2)(λ_z² + λ_θ² + λ_z⁻² λ_θ⁻² − 3)`, `λ = 1 + strain`, `μ = E/3`.
///
/// Its small-strain limit is the Hookean law with ν = 0.5 (`4μ = E/(1 − ν²)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NeoHookean {
    shear_modulus_pa: f64,
}

impl NeoHookean {
    /// From the small-strain Young's modulus \[Pa\] (incompressible, so ν = 0.5).
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] for `youngs_modulus_pa` not positive.
    pub fn new(youngs_modulus_pa: f64) -> Result<NeoHookean, ParamError> {
        let e = validate::within("youngs_modulus_pa", youngs_modulus_pa, limits::MODULUS_PA)?;
        Ok(NeoHookean {
            shear_modulus_pa: e / 3.0,
        })
    }
}

impl StrainEnergy for NeoHookean {
    fn density(&self, axial: f64, hoop: f64) -> Result<EnergyDensity, EvalError> {
        let stretch_axial =
            validate::domain("neo_hookean", "axial_stretch", 1.0 + axial, 1e-9, f64::MAX)?;
        let stretch_hoop =
            validate::domain("neo_hookean", "hoop_stretch", 1.0 + hoop, 1e-9, f64::MAX)?;
        let (l1, l2, mu) = (stretch_axial, stretch_hoop, self.shear_modulus_pa);
        let inv = 1.0 / (l1 * l1 * l2 * l2);
        Ok(EnergyDensity {
            energy_pa: 0.5 * mu * (l1 * l1 + l2 * l2 + inv - 3.0),
            d_axial_pa: mu * (l1 - inv / l1),
            d_hoop_pa: mu * (l2 - inv / l2),
            d2_axial_pa: mu * (1.0 + 3.0 * inv / (l1 * l1)),
            d2_axial_hoop_pa: mu * 2.0 * inv / (l1 * l2),
            d2_hoop_pa: mu * (1.0 + 3.0 * inv / (l2 * l2)),
        })
    }
}

/// Which strain-energy law a parameter file selects.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StrainEnergyKind {
    /// [`Hookean`] plane stress.
    Hookean,
    /// [`NeoHookean`] incompressible membrane (requires `poisson_ratio` = 0.5).
    NeoHookean,
}

/// The built-in strain-energy laws, selected by a parameter file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BladderMaterial {
    /// Hookean plane stress.
    Hookean(Hookean),
    /// Incompressible neo-Hookean.
    NeoHookean(NeoHookean),
}

impl StrainEnergy for BladderMaterial {
    fn density(&self, axial: f64, hoop: f64) -> Result<EnergyDensity, EvalError> {
        match self {
            BladderMaterial::Hookean(law) => law.density(axial, hoop),
            BladderMaterial::NeoHookean(law) => law.density(axial, hoop),
        }
    }
}

/// Bladder of the elastic model, as written in a parameter file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BladderParams {
    /// Wall thickness $t$ \[m\]; must be below the braid radius.
    pub thickness_m: f64,
    /// Young's modulus $E$ of the wall \[Pa\].
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio $\nu$ [-], in `[0, 0.5]`.
    pub poisson_ratio: f64,
    /// Hoop prestrain $\delta$ [-]: the bladder's natural radius is `r0 / (1 + δ)`; in `[0, 1)`.
    pub hoop_prestrain: f64,
    /// Strain-energy law of the wall.
    pub strain_energy: StrainEnergyKind,
}

impl BladderParams {
    /// Builds the selected material law.
    ///
    /// # Errors
    /// [`ParamError`] for a modulus or Poisson ratio out of range, or a neo-Hookean law with
    /// `poisson_ratio` other than 0.5.
    pub fn material(&self) -> Result<BladderMaterial, ParamError> {
        match self.strain_energy {
            StrainEnergyKind::Hookean => Ok(BladderMaterial::Hookean(Hookean::new(
                self.youngs_modulus_pa,
                self.poisson_ratio,
            )?)),
            StrainEnergyKind::NeoHookean => {
                if self.poisson_ratio != 0.5 {
                    return Err(ParamError::Inconsistent {
                        name: "poisson_ratio",
                        value: self.poisson_ratio,
                        reason: "the neo-Hookean law is incompressible and needs 0.5".into(),
                    });
                }
                Ok(BladderMaterial::NeoHookean(NeoHookean::new(
                    self.youngs_modulus_pa,
                )?))
            }
        }
    }
}

/// Muscle force with a thin-walled elastic bladder (model E1, see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ElasticBladderForce<E: StrainEnergy = BladderMaterial> {
    geometry: FamGeometry,
    material: E,
    hoop_prestrain: f64,
    thickness_m: f64,
    bladder_volume_m3: f64,
    threshold_pressure_pa: f64,
}

/// `dW/dε` and `d²W/dε²` of the bladder at a strain.
struct EnergyRate {
    first_pa: f64,
    second_pa: f64,
}

impl<E: StrainEnergy> ElasticBladderForce<E> {
    /// The elastic law of a bladder of `thickness_m` and `hoop_prestrain` in this geometry.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] for a thickness not in `(0, r0)` or a prestrain not in
    /// `[0, 1)`; [`ParamError::Inconsistent`] when the material cannot be evaluated at rest.
    pub fn new(
        geometry: FamGeometry,
        material: E,
        thickness_m: f64,
        hoop_prestrain: f64,
    ) -> Result<ElasticBladderForce<E>, ParamError> {
        let r0 = geometry.initial_braid_radius_m();
        let t = validate::in_open("thickness_m", thickness_m, 0.0, r0)?;
        let delta = validate::in_closed("hoop_prestrain", hoop_prestrain, 0.0, 1.0 - 1e-12)?;
        let mut law = ElasticBladderForce {
            geometry,
            material,
            hoop_prestrain: delta,
            thickness_m: t,
            bladder_volume_m3: 2.0 * PI * r0 * geometry.initial_length_m() * t,
            threshold_pressure_pa: 0.0,
        };
        let at_rest = law.energy_rate(0.0).map_err(|e| ParamError::Inconsistent {
            name: "hoop_prestrain",
            value: delta,
            reason: format!("the bladder energy cannot be evaluated at rest: {e}"),
        })?;
        let dv0 = law
            .dvolume_dstrain(0.0)
            .map_err(|e| ParamError::Inconsistent {
                name: "initial_braid_angle_rad",
                value: geometry.initial_braid_angle_rad(),
                reason: e.to_string(),
            })?;
        law.threshold_pressure_pa = (law.bladder_volume_m3 * at_rest.first_pa / dv0).max(0.0);
        Ok(law)
    }

    /// Threshold pressure $P_{th}$ \[Pa\]: below it the muscle makes no force.
    pub fn threshold_pressure_pa(&self) -> f64 {
        self.threshold_pressure_pa
    }

    /// Bladder wall volume $V_b = 2\pi r_0 l_0 t$ \[m³\].
    pub fn bladder_volume_m3(&self) -> f64 {
        self.bladder_volume_m3
    }

    /// Wall thickness $t$ \[m\].
    pub fn thickness_m(&self) -> f64 {
        self.thickness_m
    }

    /// Strain energy stored in the bladder at `strain`, $U = V_b W$ \[J\].
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a strain outside the geometry's domain.
    pub fn strain_energy_j(&self, strain: f64) -> Result<f64, EvalError> {
        let eps = self.geometry.check_strain(strain)?;
        let (axial, hoop) = self.strains(eps);
        Ok(self.bladder_volume_m3 * self.material.density(axial, hoop)?.energy_pa)
    }

    /// Lag pressure $P_{lag}(\varepsilon)$ \[Pa\]: the pressure at which the contact force
    /// vanishes at `strain`, i.e. the inverse of the free-strain curve. `P_lag(0) = P_th`.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a strain outside `(lower domain end, ideal free strain)`,
    /// where `dV/dε ≤ 0` and no pressure can hold the muscle.
    pub fn lag_pressure_pa(&self, strain: f64) -> Result<f64, EvalError> {
        let limit = self.geometry.ideal_free_strain();
        if strain.is_nan() || strain >= limit {
            return Err(EvalError::OutOfDomain {
                subsystem: "elastic_bladder",
                quantity: "strain",
                value: strain,
                range: Range {
                    min: Bound::Exclusive(self.geometry.strain_domain().0),
                    max: Bound::Exclusive(limit),
                },
            });
        }
        let rate = self.energy_rate(strain)?;
        Ok(self.bladder_volume_m3 * rate.first_pa / self.dvolume_dstrain(strain)?)
    }

    /// The energy-method contact force `[P dV/dε − V_b dW/dε]/l0` and its partials, without
    /// the below-threshold rule; negative where the bladder resists.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a strain outside the geometry's domain or a negative or
    /// non-finite pressure.
    pub fn contact_force(
        &self,
        strain: f64,
        gauge_pressure_pa: f64,
    ) -> Result<ForceEval, EvalError> {
        let p = check_pressure(gauge_pressure_pa)?;
        let volume = self.geometry.volume(strain)?;
        let rate = self.energy_rate(strain)?;
        let l0 = self.geometry.initial_length_m();
        Ok(ForceEval {
            force_n: (p * volume.dvolume_dstrain_m3 - self.bladder_volume_m3 * rate.first_pa) / l0,
            dforce_dstrain_n: (p * volume.d2volume_dstrain2_m3
                - self.bladder_volume_m3 * rate.second_pa)
                / l0,
            dforce_dpressure_m2: volume.dvolume_dstrain_m3 / l0,
        })
    }

    fn dvolume_dstrain(&self, strain: f64) -> Result<f64, EvalError> {
        Ok(self.geometry.volume(strain)?.dvolume_dstrain_m3)
    }

    /// `(ε_z, ε_θ)` at a checked strain.
    fn strains(&self, eps: f64) -> (f64, f64) {
        let lambda_hoop = self.geometry.sin_alpha(eps) / self.geometry.sin_alpha0();
        (-eps, (1.0 + self.hoop_prestrain) * lambda_hoop - 1.0)
    }

    /// `dW/dε` and `d²W/dε²` by the chain rule through `ε_z(ε)` and `ε_θ(ε)`.
    fn energy_rate(&self, strain: f64) -> Result<EnergyRate, EvalError> {
        let eps = self.geometry.check_strain(strain)?;
        let (axial, hoop) = self.strains(eps);
        let w = self.material.density(axial, hoop)?;
        let c2 = self.geometry.cos_alpha0() * self.geometry.cos_alpha0();
        let s = self.geometry.sin_alpha(eps);
        let scale = (1.0 + self.hoop_prestrain) / self.geometry.sin_alpha0();
        // d sin α/dε = c² (1 − ε)/sin α;  d² sin α/dε² = −c²/sin³ α.
        let hoop_rate = scale * c2 * (1.0 - eps) / s;
        let hoop_curvature = -scale * c2 / (s * s * s);
        let axial_rate = -1.0;
        Ok(EnergyRate {
            first_pa: w.d_axial_pa * axial_rate + w.d_hoop_pa * hoop_rate,
            second_pa: w.d2_axial_pa * axial_rate * axial_rate
                + 2.0 * w.d2_axial_hoop_pa * axial_rate * hoop_rate
                + w.d2_hoop_pa * hoop_rate * hoop_rate
                + w.d_hoop_pa * hoop_curvature,
        })
    }
}

impl<E: StrainEnergy> ForceLaw for ElasticBladderForce<E> {
    fn geometry(&self) -> &FamGeometry {
        &self.geometry
    }

    /// Zero below the threshold pressure; the contact force at and above it.
    fn evaluate(&self, strain: f64, gauge_pressure_pa: f64) -> Result<ForceEval, EvalError> {
        let p = check_pressure(gauge_pressure_pa)?;
        if p < self.threshold_pressure_pa {
            self.geometry.check_strain(strain)?;
            return Ok(ForceEval {
                force_n: 0.0,
                dforce_dstrain_n: 0.0,
                dforce_dpressure_m2: 0.0,
            });
        }
        self.contact_force(strain, p)
    }
}
