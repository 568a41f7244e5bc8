//! One motor unit: `n` identical elastic-bladder muscles at one pressure, with the regime
//! logic of recruitment (below threshold, lag, engaged).

use crate::params::{LagModel, ResistiveParams, UnitParams};
use crate::solve;
use fam_model::{ElasticBladderForce, Fam, FamForceLaw, FamGeometry, ForceLaw, check_pressure};
use sim_core::limits;
use sim_core::{EvalError, ParamError, validate};

/// What a unit is doing at a strain and pressure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnitRegime {
    /// Pressure below the threshold: the bladder does not bear on the braid; no force, no fluid
    /// consumed.
    BelowThreshold,
    /// At or above the threshold but held past its own free strain by the bundle (only with
    /// [`LagModel::SlackBraid`]): braid slack, no force, bladder inflated to its own free
    /// contraction.
    Lag,
    /// Braid bearing: the energy-method contact force of fam-model applies.
    Engaged,
}

/// State of one unit at a strain and pressure; forces and volumes are totals over its muscles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitEval {
    /// Regime of the unit.
    pub regime: UnitRegime,
    /// Contraction force $F_u$ \[N\].
    pub force_n: f64,
    /// $\partial F_u/\partial\varepsilon$ \[N\].
    pub dforce_dstrain_n: f64,
    /// $\partial F_u/\partial P_u$ \[m²\].
    pub dforce_dpressure_m2: f64,
    /// Fluid volume consumed since rest, $V_u = n [V(s) - V(0)]$ \[m³\].
    pub volume_m3: f64,
    /// $\partial V_u/\partial\varepsilon$ \[m³\].
    pub dvolume_dstrain_m3: f64,
    /// $\partial V_u/\partial P_u$ [m³/Pa].
    pub dvolume_dpressure_m3_per_pa: f64,
    /// Elastic energy stored in the bladders since rest, $U_u = n [U(s) - U(0)]$ \[J\]
    /// (the resistive force, if enabled, stores energy that is not counted here).
    pub elastic_energy_j: f64,
    /// Strain of the braid geometry the bladder fills, $s$ [-]: the bundle strain when engaged,
    /// the unit's own free strain in the lag regime, 0 below threshold.
    pub bladder_strain: f64,
}

/// A validated motor unit.
#[derive(Debug, Clone, PartialEq)]
pub struct MotorUnit {
    name: String,
    muscle_count: u32,
    muscle: Fam,
    law: ElasticBladderForce,
    rest_volume_m3: f64,
    rest_energy_j: f64,
}

impl MotorUnit {
    /// Validates a unit.
    ///
    /// # Errors
    /// [`ParamError`] for an invalid muscle, a `muscle_count` of 0, an empty name, or a force
    /// law other than `elastic_bladder`.
    pub fn new(params: &UnitParams) -> Result<MotorUnit, ParamError> {
        if params.name.is_empty() {
            return Err(ParamError::Inconsistent {
                name: "name",
                value: 0.0,
                reason: "a motor unit needs a non-empty name".into(),
            });
        }
        validate::within(
            "muscle_count",
            f64::from(params.muscle_count),
            limits::COUNT,
        )?;
        let muscle = Fam::new(params.muscle.clone())?;
        let law = match muscle.force_law() {
            FamForceLaw::ElasticBladder(law) => law.clone(),
            FamForceLaw::Ideal(_) | FamForceLaw::Corrected(_) => {
                return Err(ParamError::Inconsistent {
                    name: "force_law",
                    value: 0.0,
                    reason: format!(
                        "motor unit `{}` needs an elastic_bladder muscle (recruitment follows \
                         threshold pressures, which only that law has)",
                        params.name
                    ),
                });
            }
        };
        let geometry = *law.geometry();
        let rest_volume_m3 = eval_to_param(geometry.volume(0.0))?.volume_m3;
        let rest_energy_j = eval_to_param(law.strain_energy_j(0.0))?;
        Ok(MotorUnit {
            name: params.name.clone(),
            muscle_count: params.muscle_count,
            muscle,
            law,
            rest_volume_m3,
            rest_energy_j,
        })
    }

    /// Name of the unit.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of muscles in the unit [-].
    pub fn muscle_count(&self) -> u32 {
        self.muscle_count
    }

    /// One muscle of the unit.
    pub fn muscle(&self) -> &Fam {
        &self.muscle
    }

    /// The muscles' sleeve geometry.
    pub fn geometry(&self) -> &FamGeometry {
        self.law.geometry()
    }

    /// Threshold pressure $P_{th}$ \[Pa\] of the unit's muscles.
    pub fn threshold_pressure_pa(&self) -> f64 {
        self.law.threshold_pressure_pa()
    }

    /// Pressure at and above which the unit's braid bears at `strain` \[Pa\]:
    /// `max(P_th, P_lag(ε))` with [`LagModel::SlackBraid`], `P_th` with
    /// [`LagModel::ContactAtThreshold`]; infinite where no pressure makes it bear (strain at or
    /// beyond the ideal free strain, where `dV/dε ≤ 0`).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a negative strain or one outside the geometry's domain.
    pub fn engagement_pressure_pa(&self, strain: f64, model: LagModel) -> Result<f64, EvalError> {
        let eps = self.check_strain(strain)?;
        let p_th = self.threshold_pressure_pa();
        match model {
            LagModel::ContactAtThreshold => Ok(p_th),
            LagModel::SlackBraid if eps == 0.0 => Ok(p_th),
            LagModel::SlackBraid if eps >= self.geometry().ideal_free_strain() => Ok(f64::INFINITY),
            LagModel::SlackBraid => Ok(p_th.max(self.law.lag_pressure_pa(eps)?)),
        }
    }

    /// Force, volume and energy of the unit at bundle `strain` and unit pressure
    /// `gauge_pressure_pa`.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a negative or out-of-domain strain or a negative or
    /// non-finite pressure.
    pub fn evaluate(
        &self,
        strain: f64,
        gauge_pressure_pa: f64,
        model: LagModel,
        resistive: Option<&ResistiveParams>,
    ) -> Result<UnitEval, EvalError> {
        let eps = self.check_strain(strain)?;
        let p = check_pressure(gauge_pressure_pa)?;
        let n = f64::from(self.muscle_count);
        // ds/dP of the bladder strain: nonzero only in the lag regime.
        let mut bladder_strain_rate = 0.0;
        let mut out = if p < self.threshold_pressure_pa() {
            UnitEval {
                regime: UnitRegime::BelowThreshold,
                force_n: 0.0,
                dforce_dstrain_n: 0.0,
                dforce_dpressure_m2: 0.0,
                volume_m3: 0.0,
                dvolume_dstrain_m3: 0.0,
                dvolume_dpressure_m3_per_pa: 0.0,
                elastic_energy_j: 0.0,
                bladder_strain: 0.0,
            }
        } else if p >= self.engagement_pressure_pa(eps, model)? {
            let contact = self.law.contact_force(eps, p)?;
            let volume = self.geometry().volume(eps)?;
            UnitEval {
                regime: UnitRegime::Engaged,
                force_n: n * contact.force_n,
                dforce_dstrain_n: n * contact.dforce_dstrain_n,
                dforce_dpressure_m2: n * contact.dforce_dpressure_m2,
                volume_m3: n * (volume.volume_m3 - self.rest_volume_m3),
                dvolume_dstrain_m3: n * volume.dvolume_dstrain_m3,
                dvolume_dpressure_m3_per_pa: 0.0,
                elastic_energy_j: n * (self.law.strain_energy_j(eps)? - self.rest_energy_j),
                bladder_strain: eps,
            }
        } else {
            // Lag: the bladder fills the braid geometry of its own free strain s, where the
            // contact force vanishes, P V'(s) = U'(s); 0 ≤ s < ε.
            let s = self.own_free_strain(eps, p)?;
            let contact = self.law.contact_force(s, p)?;
            let volume = self.geometry().volume(s)?;
            // Implicit function theorem on F_c(s, P) = 0.
            bladder_strain_rate = if contact.dforce_dstrain_n < 0.0 {
                -contact.dforce_dpressure_m2 / contact.dforce_dstrain_n
            } else {
                0.0
            };
            UnitEval {
                regime: UnitRegime::Lag,
                force_n: 0.0,
                dforce_dstrain_n: 0.0,
                dforce_dpressure_m2: 0.0,
                volume_m3: n * (volume.volume_m3 - self.rest_volume_m3),
                dvolume_dstrain_m3: 0.0,
                dvolume_dpressure_m3_per_pa: n * volume.dvolume_dstrain_m3 * bladder_strain_rate,
                elastic_energy_j: n * (self.law.strain_energy_j(s)? - self.rest_energy_j),
                bladder_strain: s,
            }
        };
        if let Some(res) = resistive
            && out.regime != UnitRegime::Engaged
        {
            let excess = eps - out.bladder_strain;
            if excess > 0.0 {
                let linear = res.stiffness_n * excess;
                if linear < res.buckling_force_n {
                    out.force_n -= n * linear;
                    out.dforce_dstrain_n -= n * res.stiffness_n;
                    out.dforce_dpressure_m2 += n * res.stiffness_n * bladder_strain_rate;
                } else {
                    out.force_n -= n * res.buckling_force_n;
                }
            }
        }
        Ok(out)
    }

    /// The root `s ∈ [0, ε)` of the contact force at pressure `p` (the unit's own free strain),
    /// given `F_c(0, p) ≥ 0 > F_c(ε, p)`.
    fn own_free_strain(&self, eps: f64, p: f64) -> Result<f64, EvalError> {
        let f = |s: f64| -> Result<(f64, f64), EvalError> {
            let c = self.law.contact_force(s, p)?;
            Ok((c.force_n, c.dforce_dstrain_n))
        };
        if f(0.0)?.0 <= 0.0 {
            return Ok(0.0);
        }
        solve::decreasing_root(f, 0.0, eps)
    }

    fn check_strain(&self, strain: f64) -> Result<f64, EvalError> {
        let upper = self.geometry().strain_domain().1;
        validate::domain("motor_unit", "strain", strain, 0.0, upper)?;
        self.geometry().check_strain(strain)
    }
}

fn eval_to_param<T>(r: Result<T, EvalError>) -> Result<T, ParamError> {
    r.map_err(|e| ParamError::Inconsistent {
        name: "muscle",
        value: 0.0,
        reason: format!("the muscle cannot be evaluated at rest: {e}"),
    })
}
