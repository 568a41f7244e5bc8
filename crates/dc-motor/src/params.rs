//! Motor parameters (serde, public SI fields), the parameter-file layout, and the validated
//! [`DcMotor`] built from them.

use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{ParamError, ParamFile, validate};

/// Parameters of a brushed permanent-magnet DC motor (dissertation eqs. 20–21, Table 3).
///
/// Every field is SI and named as in the JSON parameter file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DcMotorParams {
    /// Armature resistance $R$ \[Ω\].
    pub armature_resistance_ohm: f64,
    /// Armature inductance $L$ \[H\].
    pub armature_inductance_h: f64,
    /// Torque constant $k_t$ [N·m/A] (the dissertation's "k_e").
    pub torque_constant_n_m_per_a: f64,
    /// Back-EMF constant $k_b$ [V·s/rad]; in SI it must equal the torque constant (see
    /// [`DcMotor::new`]).
    pub back_emf_constant_v_s_per_rad: f64,
    /// Rotor (plus pump) inertia $J$ [kg·m²].
    pub rotor_inertia_kg_m2: f64,
    /// Viscous friction coefficient $B_m$ [N·m·s/rad].
    pub viscous_friction_n_m_s_per_rad: f64,
    /// Coulomb friction torque $\tau_c$ [N·m], also the breakaway (stiction) torque at rest.
    /// See [`coulomb_friction_from_no_load_n_m`] to derive it from no-load data.
    pub coulomb_friction_torque_n_m: f64,
    /// Speed scale $\omega_s$ of the regularised sign $\tanh(\omega/\omega_s)$ used for the
    /// Coulomb friction in the dynamics [rad/s] (numerical setting; Table 3 file: 1 rad/s).
    pub friction_regularisation_speed_rad_per_s: f64,
}

impl DcMotorParams {
    /// Parses the `params` of a parameter file (`{"source": …, "params": {…}}`, the workspace
    /// layout [`ParamFile`]); the source note is discarded (use
    /// `ParamFile::<DcMotorParams>::from_json` to keep it).
    ///
    /// # Errors
    /// [`ParamError::Parse`] on malformed JSON, a missing field or an unknown field (serde's
    /// message names it).
    pub fn from_json(json: &str) -> Result<DcMotorParams, ParamError> {
        ParamFile::<DcMotorParams>::from_json(json).map(|f| f.params)
    }
}

/// Coulomb friction torque from no-load data [N·m]:
/// $$\tau_c = k_t I_{nl} - B_m \omega_{nl}$$
///
/// **Assumption** (dissertation gap 7): at no load the whole electromagnetic torque $k_t I_{nl}$
/// is spent on viscous plus Coulomb friction, so the Coulomb part is what the viscous term does not
/// explain. For the Table 3 motor (17.1e-3 N·m/A, 0.5 A, 1.23e-6 N·m·s/rad, 1780 rad/s) this gives
/// 6.36e-3 N·m. Note that the Table 3 no-load speed (17 000 rpm) is inconsistent with $k_b$ at
/// 8 V; it is used here only because it is the datasheet pair that goes with $I_{nl}$.
///
/// # Errors
/// [`ParamError::OutOfRange`] for a non-finite or negative input, and
/// [`ParamError::Inconsistent`] (named `no_load_current_a`) when the no-load torque does not
/// even cover the viscous part (a negative Coulomb torque).
pub fn coulomb_friction_from_no_load_n_m(
    torque_constant_n_m_per_a: f64,
    viscous_friction_n_m_s_per_rad: f64,
    no_load_current_a: f64,
    no_load_speed_rad_per_s: f64,
) -> Result<f64, ParamError> {
    let k_t = validate::within(
        "torque_constant_n_m_per_a",
        torque_constant_n_m_per_a,
        limits::MOTOR_CONSTANT_N_M_PER_A,
    )?;
    let b = validate::up_to(
        "viscous_friction_n_m_s_per_rad",
        viscous_friction_n_m_s_per_rad,
        limits::ROTARY_DAMPING_N_M_S_PER_RAD,
    )?;
    let i_nl = validate::up_to("no_load_current_a", no_load_current_a, limits::CURRENT_A)?;
    let w_nl = validate::up_to(
        "no_load_speed_rad_per_s",
        no_load_speed_rad_per_s,
        limits::ANGULAR_SPEED_RAD_PER_S,
    )?;
    let tau = k_t * i_nl - b * w_nl;
    if tau < 0.0 {
        return Err(ParamError::Inconsistent {
            name: "no_load_current_a",
            value: i_nl,
            reason: format!(
                "k_t I_nl = {:e} N·m is below the viscous torque B_m ω_nl = {:e} N·m, so the \
                 derived Coulomb torque would be negative",
                k_t * i_nl,
                b * w_nl
            ),
        });
    }
    Ok(tau)
}

/// Relative tolerance within which the torque and back-EMF constants must agree.
const CONSTANT_MATCH_RTOL: f64 = 1e-9;

/// A validated brushed DC motor. Build it with [`DcMotor::new`].
///
/// Invariants: `R, L, k_t = k_b, J, ω_s` finite and `> 0`; `B_m, τ_c` finite and `≥ 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct DcMotor {
    pub(crate) params: DcMotorParams,
}

impl DcMotor {
    /// Validates `params` and builds the motor.
    ///
    /// The torque and back-EMF constants must be equal (to a relative 1e-9): in SI they are the
    /// same number for one machine, and only then is the electromechanical conversion
    /// `k_t I ω = k_b ω I` lossless, which the energy ledger relies on. A datasheet that lists
    /// slightly different values must be reconciled in the parameter file.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] naming the first field that is non-finite, non-positive (`R`,
    /// `L`, `k_t`, `k_b`, `J`, `ω_s`) or negative (`B_m`, `τ_c`);
    /// [`ParamError::Inconsistent`] naming `back_emf_constant_v_s_per_rad` when it differs from
    /// the torque constant.
    pub fn new(params: DcMotorParams) -> Result<DcMotor, ParamError> {
        validate::within(
            "armature_resistance_ohm",
            params.armature_resistance_ohm,
            limits::RESISTANCE_OHM,
        )?;
        validate::within(
            "armature_inductance_h",
            params.armature_inductance_h,
            limits::INDUCTANCE_H,
        )?;
        let k_t = validate::within(
            "torque_constant_n_m_per_a",
            params.torque_constant_n_m_per_a,
            limits::MOTOR_CONSTANT_N_M_PER_A,
        )?;
        let k_b = validate::within(
            "back_emf_constant_v_s_per_rad",
            params.back_emf_constant_v_s_per_rad,
            limits::MOTOR_CONSTANT_N_M_PER_A,
        )?;
        validate::within(
            "rotor_inertia_kg_m2",
            params.rotor_inertia_kg_m2,
            limits::INERTIA_KG_M2,
        )?;
        validate::up_to(
            "viscous_friction_n_m_s_per_rad",
            params.viscous_friction_n_m_s_per_rad,
            limits::ROTARY_DAMPING_N_M_S_PER_RAD,
        )?;
        validate::up_to(
            "coulomb_friction_torque_n_m",
            params.coulomb_friction_torque_n_m,
            limits::TORQUE_N_M,
        )?;
        validate::within(
            "friction_regularisation_speed_rad_per_s",
            params.friction_regularisation_speed_rad_per_s,
            limits::ANGULAR_SPEED_RAD_PER_S,
        )?;
        if (k_t - k_b).abs() > CONSTANT_MATCH_RTOL * k_t.max(k_b) {
            return Err(ParamError::Inconsistent {
                name: "back_emf_constant_v_s_per_rad",
                value: k_b,
                reason: format!(
                    "must equal torque_constant_n_m_per_a = {k_t} (in SI k_b [V·s/rad] and k_t \
                     [N·m/A] of one machine are the same number; otherwise energy is not \
                     conserved)"
                ),
            });
        }
        Ok(DcMotor { params })
    }

    /// Parses a parameter file (`{"source": …, "params": {…}}`) and builds the motor.
    ///
    /// # Errors
    /// [`ParamError::Parse`] for bad JSON or unknown fields, then as [`DcMotor::new`].
    pub fn from_json(json: &str) -> Result<DcMotor, ParamError> {
        DcMotor::new(DcMotorParams::from_json(json)?)
    }

    /// The validated parameters.
    pub fn params(&self) -> &DcMotorParams {
        &self.params
    }

    /// Electrical time constant $\tau_{el} = L/R$ \[s\] (locked rotor).
    pub fn electrical_time_constant_s(&self) -> f64 {
        self.params.armature_inductance_h / self.params.armature_resistance_ohm
    }

    /// Mechanical time constant $\tau_{mech} = J R / (k_t k_b)$ \[s\] (inductance and friction
    /// neglected).
    pub fn mechanical_time_constant_s(&self) -> f64 {
        let p = &self.params;
        p.rotor_inertia_kg_m2 * p.armature_resistance_ohm
            / (p.torque_constant_n_m_per_a * p.back_emf_constant_v_s_per_rad)
    }

    /// Stall torque $k_t V / R$ [N·m] at armature voltage `voltage_v` (rotor locked, steady
    /// current $V/R$).
    pub fn stall_torque_n_m(&self, voltage_v: f64) -> f64 {
        self.params.torque_constant_n_m_per_a * voltage_v / self.params.armature_resistance_ohm
    }
}
