//! Braid-on-braid friction of the sleeve (Tondu & Lopez; dissertation eqs. 12–14).
//!
//! ```text
//! F_fric = f(ẋ) · (1/κ_c) · S_con(ε) · P · sgn(ẋ)                        (eq. 12)
//! f(ẋ)   = f_k + (f_s − f_k) · exp(−|ẋ| / ẋ_s)                           (eq. 13)
//! ```
//!
//! `ẋ` is the contraction rate [m/s] and `1/κ_c` the ratio of lateral self-contact (its symbol
//! was lost in the PDF extraction). The contact surface of eq. 14 survives only as tokens; both
//! readings that equal the rest lateral area `2π r0 l0` at `ε = 0` are offered
//! (`shared/docs/model-reconstruction.md` §1.3):
//!
//! ```text
//! S-a (fibre crossings, default): S = 2π r0 l0 sin α0 / [(1 − ε) sin α] = 2π r0 l0 sin 2α0 / sin 2α
//! S-b (lateral area):             S = 2π r0 l0 (1 − ε) sin α / sin α0  = 2π R L
//! ```
//!
//! For dynamics the sign is regularised, `sgn(ẋ) ≈ tanh(ẋ / v_ε)`, so the force is smooth and its
//! Jacobian finite. For quasi-static use (actuator efficiency, eq. 34) the force magnitude at
//! `ẋ → 0⁺` (`f = f_s`) or at large speed (`f = f_k`) opposes the motion.

use crate::geometry::FamGeometry;
use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{EvalError, ParamError, validate};

/// Which reading of eq. 14 gives the braid contact surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactSurface {
    /// S-a: area of fibre crossings, `2π r0 l0 sin 2α0 / sin 2α` (default; matches an
    /// independent Tondu–Lopez implementation).
    FibreCrossing,
    /// S-b: current lateral area `2π R L`.
    Lateral,
}

/// Which coefficient a quasi-static evaluation uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum QuasiStaticRegime {
    /// `ẋ → 0⁺`: the static coefficient `f_s`.
    Static,
    /// `|ẋ| ≫ ẋ_s`: the kinetic coefficient `f_k`.
    Kinetic,
}

/// Direction in which a sliding sleeve moves ([`BraidFriction::sliding_force`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Slip {
    /// `ẋ > 0`: the muscle shortens.
    Contracting,
    /// `ẋ < 0`: the muscle lengthens.
    Extending,
}

impl Slip {
    /// `+1` for [`Slip::Contracting`], `−1` for [`Slip::Extending`].
    pub fn sign(self) -> f64 {
        match self {
            Slip::Contracting => 1.0,
            Slip::Extending => -1.0,
        }
    }
}

/// Braid friction constants, as written in a parameter file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionParams {
    /// Static braid-on-braid friction coefficient $f_s$ [-].
    pub static_coefficient: f64,
    /// Kinetic braid-on-braid friction coefficient $f_k$ [-].
    pub kinetic_coefficient: f64,
    /// Stribeck velocity constant $\dot x_s$ [m/s].
    pub stribeck_velocity_m_per_s: f64,
    /// Lateral self-contact ratio $1/\kappa_c$ [-].
    pub contact_ratio: f64,
    /// Reading of the contact surface (eq. 14).
    pub contact_surface: ContactSurface,
    /// Velocity scale $v_\varepsilon$ of the regularised sign `tanh(ẋ/v_ε)` [m/s].
    pub sign_smoothing_velocity_m_per_s: f64,
}

/// Friction force and its partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionEval {
    /// Friction force \[N\], with the sign of `ẋ` (it opposes contraction when `ẋ > 0`).
    pub force_n: f64,
    /// $\partial F/\partial\varepsilon$ \[N\].
    pub dforce_dstrain_n: f64,
    /// $\partial F/\partial P$ \[m²\].
    pub dforce_dpressure_m2: f64,
    /// $\partial F/\partial\dot x$ [N·s/m].
    pub dforce_dvelocity_n_s_per_m: f64,
}

/// Validated braid friction model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BraidFriction {
    params: FrictionParams,
}

impl BraidFriction {
    /// Validates the friction constants.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] naming a coefficient or ratio that is negative or not finite,
    /// or a velocity constant that is not positive.
    pub fn new(params: FrictionParams) -> Result<BraidFriction, ParamError> {
        validate::up_to(
            "static_coefficient",
            params.static_coefficient,
            limits::FRICTION_COEFFICIENT,
        )?;
        validate::up_to(
            "kinetic_coefficient",
            params.kinetic_coefficient,
            limits::FRICTION_COEFFICIENT,
        )?;
        validate::within(
            "stribeck_velocity_m_per_s",
            params.stribeck_velocity_m_per_s,
            limits::SPEED_M_PER_S,
        )?;
        validate::up_to("contact_ratio", params.contact_ratio, limits::RATIO)?;
        validate::within(
            "sign_smoothing_velocity_m_per_s",
            params.sign_smoothing_velocity_m_per_s,
            limits::SPEED_M_PER_S,
        )?;
        Ok(BraidFriction { params })
    }

    /// The parameters.
    pub fn params(&self) -> &FrictionParams {
        &self.params
    }

    /// Stribeck-like coefficient `f(ẋ)` [-] (eq. 13).
    pub fn coefficient(&self, velocity_m_per_s: f64) -> f64 {
        let p = &self.params;
        p.kinetic_coefficient
            + (p.static_coefficient - p.kinetic_coefficient)
                * (-velocity_m_per_s.abs() / p.stribeck_velocity_m_per_s).exp()
    }

    /// Contact surface `S_con(ε)` \[m²\] and `dS/dε` \[m²\] (eq. 14, reading per
    /// [`FrictionParams::contact_surface`]).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a strain outside the geometry's domain.
    pub fn contact_surface_m2(
        &self,
        geometry: &FamGeometry,
        strain: f64,
    ) -> Result<(f64, f64), EvalError> {
        let eps = geometry.check_strain(strain)?;
        let s = geometry.sin_alpha(eps);
        let c2 = geometry.cos_alpha0() * geometry.cos_alpha0();
        let u = 1.0 - eps;
        // g = (1 − ε) sin α and dg/dε = −sin α + (1 − ε)² cos² α0 / sin α.
        let g = u * s;
        let dg = -s + u * u * c2 / s;
        let rest = geometry.rest_lateral_area_m2();
        let sin0 = geometry.sin_alpha0();
        Ok(match self.params.contact_surface {
            ContactSurface::FibreCrossing => (rest * sin0 / g, -rest * sin0 * dg / (g * g)),
            ContactSurface::Lateral => (rest * g / sin0, rest * dg / sin0),
        })
    }

    /// Dynamic friction force with the regularised sign, and its partials (eqs. 12–14).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a strain outside the geometry's domain, a negative
    /// pressure or a non-finite velocity.
    pub fn force(
        &self,
        geometry: &FamGeometry,
        strain: f64,
        gauge_pressure_pa: f64,
        velocity_m_per_s: f64,
    ) -> Result<FrictionEval, EvalError> {
        let m = self.magnitude(geometry, strain, gauge_pressure_pa, velocity_m_per_s)?;
        let v_eps = self.params.sign_smoothing_velocity_m_per_s;
        let sign = (velocity_m_per_s / v_eps).tanh();
        let dsign = (1.0 - sign * sign) / v_eps;
        Ok(FrictionEval {
            force_n: m.force_n * sign,
            dforce_dstrain_n: m.dforce_dstrain_n * sign,
            dforce_dpressure_m2: m.dforce_dpressure_m2 * sign,
            dforce_dvelocity_n_s_per_m: m.dforce_dvelocity_n_s_per_m * sign + m.force_n * dsign,
        })
    }

    /// Friction force of a sleeve known to slide in direction `slip`, and its partials: eqs.
    /// 12–14 with the exact sign, `F = s · f(ẋ) · (1/κ_c) · S_con · P`, `s = ±1`.
    ///
    /// This is the sliding branch of a stick–slip (Karnopp) model: the caller decides, from the
    /// static capacity [`BraidFriction::quasi_static_force_n`] and the driving force, whether
    /// the sleeve sticks or slides and which way; while it slides the friction has no
    /// regularisation and `f(0⁺) = f_s` joins the static capacity continuously.
    ///
    /// # Errors
    /// As [`BraidFriction::force`].
    pub fn sliding_force(
        &self,
        geometry: &FamGeometry,
        strain: f64,
        gauge_pressure_pa: f64,
        velocity_m_per_s: f64,
        slip: Slip,
    ) -> Result<FrictionEval, EvalError> {
        let m = self.magnitude(geometry, strain, gauge_pressure_pa, velocity_m_per_s)?;
        let sign = slip.sign();
        Ok(FrictionEval {
            force_n: m.force_n * sign,
            dforce_dstrain_n: m.dforce_dstrain_n * sign,
            dforce_dpressure_m2: m.dforce_dpressure_m2 * sign,
            dforce_dvelocity_n_s_per_m: m.dforce_dvelocity_n_s_per_m * sign,
        })
    }

    /// `f(ẋ) · (1/κ_c) · S_con(ε) · P` \[N\] (no sign) and its partials.
    fn magnitude(
        &self,
        geometry: &FamGeometry,
        strain: f64,
        gauge_pressure_pa: f64,
        velocity_m_per_s: f64,
    ) -> Result<FrictionEval, EvalError> {
        let p = crate::force::check_pressure(gauge_pressure_pa)?;
        let v = validate::domain(
            "braid_friction",
            "velocity_m_per_s",
            velocity_m_per_s,
            f64::MIN,
            f64::MAX,
        )?;
        let (surface, dsurface) = self.contact_surface_m2(geometry, strain)?;
        let q = &self.params;
        let decay = (-v.abs() / q.stribeck_velocity_m_per_s).exp();
        let f = q.kinetic_coefficient + (q.static_coefficient - q.kinetic_coefficient) * decay;
        let df = -(q.static_coefficient - q.kinetic_coefficient) * decay * v.signum()
            / q.stribeck_velocity_m_per_s;
        let k = q.contact_ratio;
        Ok(FrictionEval {
            force_n: f * k * surface * p,
            dforce_dstrain_n: f * k * dsurface * p,
            dforce_dpressure_m2: f * k * surface,
            dforce_dvelocity_n_s_per_m: k * surface * p * df,
        })
    }

    /// Quasi-static friction magnitude `f · (1/κ_c) · S_con · P` \[N\] with `f = f_s` or `f_k`;
    /// it opposes the motion.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a strain outside the geometry's domain or a negative
    /// pressure.
    pub fn quasi_static_force_n(
        &self,
        geometry: &FamGeometry,
        strain: f64,
        gauge_pressure_pa: f64,
        regime: QuasiStaticRegime,
    ) -> Result<f64, EvalError> {
        let p = crate::force::check_pressure(gauge_pressure_pa)?;
        let (surface, _) = self.contact_surface_m2(geometry, strain)?;
        let f = match regime {
            QuasiStaticRegime::Static => self.params.static_coefficient,
            QuasiStaticRegime::Kinetic => self.params.kinetic_coefficient,
        };
        Ok(f * self.params.contact_ratio * surface * p)
    }
}
