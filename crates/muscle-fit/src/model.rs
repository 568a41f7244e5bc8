//! The model the fit compares with the data: the muscle's static force law minus its braid
//! friction, and the analytic derivatives of that force in every fittable parameter.
//!
//! ```text
//! F_model(ε, P, ẋ) = F_law(ε, P) − sgn(ẋ) f(ẋ) (1/κ_c) S_con(ε) P        (ẋ ≠ 0; eqs. 9–14)
//! F_model(ε, P)    = F_law(ε, P)                                        (ẋ = 0 or no rate column)
//! ```
//!
//! A row without a contraction rate, or at `ẋ = 0`, is static: the friction of a sleeve at
//! rest lies anywhere in its stick band, so it carries no information and is left out
//! (docs/DECISIONS.md). While the sleeve slides the sign is exact (`BraidFriction::sliding_force`).
//!
//! Derivatives, from the laws' own partials (`ForceEval`) where the law is linear in the
//! parameter:
//!
//! ```text
//! ∂F/∂γ_F = F_law / γ_F                         (eq. 9 is linear in γ_F)
//! ∂F/∂k_ε = ε ∂F_law/∂ε / k_ε                   (eq. 9 depends on k_ε and ε through k_ε ε)
//! ∂F/∂f_s = −sgn(ẋ) e (1/κ_c) S P,  ∂F/∂f_k = −sgn(ẋ) (1 − e) (1/κ_c) S P,  e = exp(−|ẋ|/ẋ_s)
//! ∂F/∂ẋ_s = −sgn(ẋ) (f_s − f_k) e |ẋ|/ẋ_s² (1/κ_c) S P
//! B = V_b dW/dε / l0 = P ∂F/∂P − F              (the bladder's share of the contact force)
//! ∂F/∂E = −B / E,  ∂F/∂t = −B / t               (W is linear in E, V_b = 2π r0 l0 t)
//! ∂F/∂δ = −(V_b/l0) [−W_zθ λ + W_θθ λ h' + W_θ λ'],  ε_θ = (1 + δ) λ − 1,  h' = (1 + δ) λ'
//! λ = R/r0 = sin α / sin α0,  λ' = cos² α0 (1 − ε) / (λ sin² α0)
//! ```
//!
//! Below the bladder's threshold pressure the force and every derivative are zero.

use fam_model::{
    BladderMaterial, BladderParams, Fam, FamForceLaw, FamParams, ForceLaw, ForceLawParams, Slip,
    StrainEnergy,
};
use sim_core::EvalError;

use crate::data::{Measurement, Measurements};
use crate::error::FitError;
use crate::param::FitParam;

/// The model force at one measured point \[N\]: the force law, minus the sliding friction
/// when the row has a non-zero contraction rate and the muscle has friction.
///
/// # Errors
/// [`EvalError::OutOfDomain`] for a point outside the muscle's domain.
pub fn model_force_n(fam: &Fam, m: &Measurement) -> Result<f64, EvalError> {
    let force = fam.force_law().force_n(m.strain, m.gauge_pressure_pa)?;
    let friction = match (fam.friction(), sliding(m)) {
        (Some(friction), Some((v, slip))) => {
            friction
                .sliding_force(fam.geometry(), m.strain, m.gauge_pressure_pa, v, slip)?
                .force_n
        }
        _ => 0.0,
    };
    Ok(force - friction)
}

/// The contraction rate and slip direction of a sliding row; `None` when static.
fn sliding(m: &Measurement) -> Option<(f64, Slip)> {
    match m.contraction_rate_m_per_s {
        Some(v) if v > 0.0 => Some((v, Slip::Contracting)),
        Some(v) if v < 0.0 => Some((v, Slip::Extending)),
        _ => None,
    }
}

/// The fitted model: a start parameter set, the parameters that vary, the data.
pub(crate) struct Model<'a> {
    pub(crate) base: FamParams,
    pub(crate) parameters: &'a [FitParam],
    pub(crate) data: &'a Measurements,
}

impl Model<'_> {
    /// The parameter set with `values` in place of the fitted parameters.
    pub(crate) fn params_at(&self, values: &[f64]) -> FamParams {
        let mut params = self.base.clone();
        for (p, &v) in self.parameters.iter().zip(values) {
            p.set(&mut params, v);
        }
        params
    }

    /// Model forces at every row, and the Jacobian `∂F_i/∂θ_j` (row-major, rows × parameters).
    pub(crate) fn evaluate(&self, values: &[f64]) -> Result<(Vec<f64>, Vec<f64>), FitError> {
        let fam = Fam::new(self.params_at(values))?;
        let bladder = Bladder::of(&fam)?;
        let rows = self.data.rows();
        let n = self.parameters.len();
        let mut forces = Vec::with_capacity(rows.len());
        let mut jacobian = Vec::with_capacity(rows.len() * n);
        for (i, m) in rows.iter().enumerate() {
            let model_error = |e: EvalError| FitError::Model {
                message: format!("data row {} (line {}): {e}", i + 1, self.data.lines()[i]),
            };
            forces.push(model_force_n(&fam, m).map_err(model_error)?);
            for &p in self.parameters {
                jacobian.push(derivative(&fam, bladder.as_ref(), m, p).map_err(model_error)?);
            }
        }
        Ok((forces, jacobian))
    }
}

/// The bladder of a muscle with an elastic-bladder law: its parameters, its material law and
/// its wall volume `V_b`.
struct Bladder<'a> {
    params: &'a BladderParams,
    material: BladderMaterial,
    volume_m3: f64,
}

impl Bladder<'_> {
    fn of(fam: &Fam) -> Result<Option<Bladder<'_>>, FitError> {
        Ok(match (&fam.params().force_law, fam.force_law()) {
            (ForceLawParams::ElasticBladder(params), FamForceLaw::ElasticBladder(law)) => {
                Some(Bladder {
                    params,
                    material: params.material()?,
                    volume_m3: law.bladder_volume_m3(),
                })
            }
            _ => None,
        })
    }
}

/// `∂F_model/∂p` at one row.
fn derivative(
    fam: &Fam,
    bladder: Option<&Bladder<'_>>,
    m: &Measurement,
    p: FitParam,
) -> Result<f64, EvalError> {
    let (eps, pressure) = (m.strain, m.gauge_pressure_pa);
    let law = fam.force_law().evaluate(eps, pressure)?;
    Ok(match (p, bladder) {
        (FitParam::ForceCorrection, _) => law.force_n / correction(fam, p),
        (FitParam::StrainCorrection, _) => eps * law.dforce_dstrain_n / correction(fam, p),
        (FitParam::StaticFriction | FitParam::KineticFriction | FitParam::StribeckVelocity, _) => {
            friction_derivative(fam, m, p)?
        }
        (_, Some(b)) if pressure >= fam.threshold_pressure_pa() => {
            // B = V_b dW/dε / l0, the bladder's share of the contact force.
            let bladder_n = pressure * law.dforce_dpressure_m2 - law.force_n;
            match p {
                FitParam::BladderModulus => -bladder_n / b.params.youngs_modulus_pa,
                FitParam::BladderThickness => -bladder_n / b.params.thickness_m,
                _ => prestrain_derivative(fam, b, eps)?,
            }
        }
        // Below the threshold the force is zero whatever the bladder.
        _ => 0.0,
    })
}

/// The current value of a correction factor (the model holds a corrected law whenever one is
/// fitted, see [`crate::prepare`]).
fn correction(fam: &Fam, p: FitParam) -> f64 {
    match fam.force_law() {
        FamForceLaw::Corrected(law) => match p {
            FitParam::ForceCorrection => law.corrections().force_correction,
            _ => law.corrections().strain_correction,
        },
        FamForceLaw::Ideal(_) | FamForceLaw::ElasticBladder(_) => 1.0,
    }
}

fn friction_derivative(fam: &Fam, m: &Measurement, p: FitParam) -> Result<f64, EvalError> {
    let (Some(friction), Some((v, slip))) = (fam.friction(), sliding(m)) else {
        return Ok(0.0);
    };
    let q = friction.params();
    let (surface, _) = friction.contact_surface_m2(fam.geometry(), m.strain)?;
    let scale = slip.sign() * q.contact_ratio * surface * m.gauge_pressure_pa;
    let vs = q.stribeck_velocity_m_per_s;
    let decay = (-v.abs() / vs).exp();
    Ok(-scale
        * match p {
            FitParam::StaticFriction => decay,
            FitParam::KineticFriction => 1.0 - decay,
            _ => (q.static_coefficient - q.kinetic_coefficient) * decay * v.abs() / (vs * vs),
        })
}

/// `∂F/∂δ` of the contact force (module docs).
fn prestrain_derivative(fam: &Fam, b: &Bladder<'_>, eps: f64) -> Result<f64, EvalError> {
    let geometry = fam.geometry();
    let (sin0, cos0) = geometry.initial_braid_angle_rad().sin_cos();
    let lambda = geometry.radius_m(eps)? / geometry.initial_braid_radius_m();
    let dlambda = cos0 * cos0 * (1.0 - eps) / (lambda * sin0 * sin0);
    let delta = b.params.hoop_prestrain;
    let w = b.material.density(-eps, (1.0 + delta) * lambda - 1.0)?;
    let hoop_rate = (1.0 + delta) * dlambda;
    let d_energy_rate =
        -w.d2_axial_hoop_pa * lambda + w.d2_hoop_pa * lambda * hoop_rate + w.d_hoop_pa * dlambda;
    Ok(-b.volume_m3 * d_energy_rate / geometry.initial_length_m())
}

#[cfg(test)]
mod tests {
    //! The analytic derivatives against central differences of the model force.
    #![allow(clippy::unwrap_used)]

    use super::*;
    use crate::param::DEFAULT_FRICTION;

    fn data(geometry: &fam_model::FamGeometry, rates: bool) -> Measurements {
        let mut rows = Vec::new();
        for (k, p) in [150e3, 300e3, 450e3].into_iter().enumerate() {
            for eps in [0.0, 0.04, 0.09, 0.13] {
                let rate =
                    rates.then_some([0.003, -0.02, 0.08][k] * if eps > 0.05 { -1.0 } else { 1.0 });
                rows.push(Measurement {
                    gauge_pressure_pa: p,
                    strain: eps,
                    force_n: 0.0,
                    contraction_rate_m_per_s: rate,
                    volume_m3: None,
                });
            }
        }
        Measurements::from_rows(rows, geometry).unwrap()
    }

    /// Largest difference between the analytic and the central-difference Jacobian, relative
    /// to each column's largest entry.
    fn worst_relative_error(params: FamParams, parameters: &[FitParam], rates: bool) -> f64 {
        let fam = Fam::new(params.clone()).unwrap();
        let data = data(fam.geometry(), rates);
        let model = Model {
            base: params,
            parameters,
            data: &data,
        };
        let values: Vec<f64> = parameters
            .iter()
            .map(|p| p.get(&model.base).unwrap())
            .collect();
        let (_, analytic) = model.evaluate(&values).unwrap();
        let n = parameters.len();
        let mut worst: f64 = 0.0;
        for j in 0..n {
            // Step 1e-6 relative: truncation ~1e-12 relative, rounding ~1e-10.
            let h = 1e-6 * values[j].abs();
            let mut plus = values.clone();
            let mut minus = values.clone();
            plus[j] += h;
            minus[j] -= h;
            let (fp, _) = model.evaluate(&plus).unwrap();
            let (fm, _) = model.evaluate(&minus).unwrap();
            let column: Vec<f64> = (0..fp.len()).map(|i| analytic[i * n + j]).collect();
            let scale = column.iter().fold(0.0_f64, |a, c| a.max(c.abs()));
            assert!(scale > 0.0, "column {j} is zero");
            for i in 0..fp.len() {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                worst = worst.max((fd - column[i]).abs() / scale);
            }
        }
        worst
    }

    fn geometry_json() -> &'static str {
        r#""geometry": { "initial_length_m": 0.1, "initial_braid_radius_m": 0.006,
                         "initial_braid_angle_rad": 0.4363323129985824 }"#
    }

    #[test]
    fn corrected_and_friction_derivatives_match_central_differences() {
        let mut params: FamParams = serde_json::from_str(&format!(
            r#"{{ {}, "force_law": {{ "kind": "corrected", "force_correction": 0.93,
                 "strain_correction": 1.4 }} }}"#,
            geometry_json()
        ))
        .unwrap();
        params.friction = Some(fam_model::FrictionParams {
            static_coefficient: 0.03,
            kinetic_coefficient: 0.012,
            ..DEFAULT_FRICTION
        });
        let all = FitParam::ALL[..5].to_vec();
        // Agreement to 1e-6 of the column's scale: the differences' own error is ~1e-9.
        assert!(worst_relative_error(params.clone(), &all, true) < 1e-6);
        if let Some(f) = params.friction.as_mut() {
            f.contact_surface = fam_model::ContactSurface::Lateral;
        }
        assert!(worst_relative_error(params, &all, true) < 1e-6);
    }

    #[test]
    fn bladder_derivatives_match_central_differences_for_both_materials() {
        for (energy, nu) in [("hookean", 0.45), ("neo_hookean", 0.5)] {
            let params: FamParams = serde_json::from_str(&format!(
                r#"{{ {}, "force_law": {{ "kind": "elastic_bladder", "thickness_m": 0.001,
                     "youngs_modulus_pa": 1.5e6, "poisson_ratio": {nu}, "hoop_prestrain": 0.15,
                     "strain_energy": "{energy}" }} }}"#,
                geometry_json()
            ))
            .unwrap();
            let worst = worst_relative_error(params, &FitParam::ALL[5..], false);
            assert!(worst < 1e-6, "{energy}: {worst}");
        }
    }
}
