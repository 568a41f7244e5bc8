//! The Chapter IV tracking controller on its own (reconstruction §1.11): the force target of
//! exact inverse dynamics with PD feedback, and the inverse force law of a bundle of
//! identical muscles that turns it into a valve pressure. [`super::TrackedLoad`] commands its
//! valves with them; the `systems` crate's `inverse_dynamics` block exposes them to system
//! files.
//!
//! ```text
//! F_target = m (g + ẍ_ref + ω_c² (x_ref − x) + 2ζω_c (ẋ_ref − ẋ))
//! P_req    = P_eng(ε) + F_target / α(ε),   α(ε) = Σ_recruited n_i V'(ε)/l0
//! ```
//!
//! (while the braid bears, the bundle force is `α (P − P_eng)`, linear in `P`).

use recruitment::{Bundle, LagModel, RecruitmentState};
use sim_core::limits;
use sim_core::{Bound, EvalError, ParamError, Range, validate};

/// Exact inverse dynamics of a hanging mass with PD feedback on the position error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseDynamics {
    mass_kg: f64,
    gravity_m_per_s2: f64,
    kp: f64,
    kd: f64,
}

impl InverseDynamics {
    /// The controller of a mass `mass_kg` under `gravity_m_per_s2`, closing the error loop at
    /// `natural_frequency_rad_per_s` with `damping_ratio`: `k_p = ω_c²`, `k_d = 2ζω_c`.
    ///
    /// # Errors
    /// [`ParamError`] naming a mass, gravity, frequency or damping ratio out of its range.
    pub fn new(
        mass_kg: f64,
        gravity_m_per_s2: f64,
        natural_frequency_rad_per_s: f64,
        damping_ratio: f64,
    ) -> Result<InverseDynamics, ParamError> {
        validate::within("mass_kg", mass_kg, limits::MASS_KG)?;
        validate::within(
            "gravity_m_per_s2",
            gravity_m_per_s2,
            limits::GRAVITY_M_PER_S2,
        )?;
        let wc = validate::within(
            "natural_frequency_rad_per_s",
            natural_frequency_rad_per_s,
            limits::FREQUENCY,
        )?;
        let zeta = validate::within("damping_ratio", damping_ratio, limits::DAMPING_RATIO)?;
        Ok(InverseDynamics {
            mass_kg,
            gravity_m_per_s2,
            kp: wc * wc,
            kd: 2.0 * zeta * wc,
        })
    }

    /// `(k_p, k_d)` [1/s², 1/s] (per unit mass).
    pub fn gains(&self) -> (f64, f64) {
        (self.kp, self.kd)
    }

    /// The mass \[kg\].
    pub fn mass_kg(&self) -> f64 {
        self.mass_kg
    }

    /// The force target at reference `(x_ref, ẋ_ref, ẍ_ref)` [m, m/s, m/s²] and measured
    /// `(x, ẋ)` \[N\].
    pub fn target_force_n(
        &self,
        reference: (f64, f64, f64),
        position_m: f64,
        velocity_m_per_s: f64,
    ) -> f64 {
        let (xr, vr, ar) = reference;
        self.mass_kg
            * (self.gravity_m_per_s2
                + ar
                + self.kp * (xr - position_m)
                + self.kd * (vr - velocity_m_per_s))
    }
}

/// The engaged bundle's force law at one strain: `F = α (P − P_eng)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearForce {
    /// `α = ∂F/∂P` of the recruited units \[m²\].
    pub area_m2: f64,
    /// `∂α/∂x` \[m\].
    pub darea_dposition_m: f64,
    /// Engagement pressure `P_eng(ε)` \[Pa\].
    pub engagement_pressure_pa: f64,
}

/// Refuses a bundle the controller cannot drive at one pressure: units of different muscles,
/// or a lag model other than the slack braid.
///
/// # Errors
/// [`ParamError::Inconsistent`] naming `muscle` or `lag_model`.
pub fn check_identical_units(bundle: &Bundle) -> Result<(), ParamError> {
    let units = &bundle.params().units;
    if units.iter().any(|u| u.muscle != units[0].muscle) {
        return Err(ParamError::Inconsistent {
            name: "muscle",
            value: 0.0,
            reason: "the tracking controller drives every recruited unit at one pressure, so \
                     all units need the same muscle"
                .into(),
        });
    }
    if bundle.lag_model() != LagModel::SlackBraid {
        return Err(ParamError::Inconsistent {
            name: "lag_model",
            value: 0.0,
            reason: "the tracking actuator needs the slack-braid lag model (force continuous \
                     in P)"
                .into(),
        });
    }
    Ok(())
}

/// `α`, `∂α/∂x` and `P_eng` of the units `recruited` of `bundle` (identical muscles,
/// [`check_identical_units`]) at `strain` in `[0, ideal free strain)`.
///
/// # Errors
/// [`EvalError::OutOfDomain`] naming `strain` outside that range.
pub fn linear_force(
    bundle: &Bundle,
    recruited: &RecruitmentState,
    strain: f64,
) -> Result<LinearForce, EvalError> {
    let l0 = bundle.initial_length_m();
    let units = bundle.units();
    let v = units[0].geometry().volume(strain)?;
    let count: f64 = units
        .iter()
        .enumerate()
        .filter(|(i, _)| recruited.is_recruited(*i))
        .map(|(_, u)| f64::from(u.muscle_count()))
        .sum();
    let p_eng = units[0].engagement_pressure_pa(strain, LagModel::SlackBraid)?;
    if !p_eng.is_finite() {
        return Err(EvalError::OutOfDomain {
            subsystem: "tracked_load",
            quantity: "strain",
            value: strain,
            range: Range {
                min: Bound::Inclusive(0.0),
                max: Bound::Exclusive(units[0].geometry().ideal_free_strain()),
            },
        });
    }
    Ok(LinearForce {
        area_m2: count * v.dvolume_dstrain_m3 / l0,
        darea_dposition_m: count * v.d2volume_dstrain2_m3 / (l0 * l0),
        engagement_pressure_pa: p_eng,
    })
}
