//! Steady-state operating point of the motor at a constant voltage and load torque.

use crate::params::DcMotor;
use crate::relations::MotorLosses;
use serde::{Deserialize, Serialize};
use sim_core::{Bound, EvalError, Range};

/// Why [`DcMotor::steady_state`] found no running operating point.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SteadyStateError {
    /// The load plus the Coulomb (breakaway) torque is at least the stall torque $k_t |V| / R$:
    /// the rotor does not turn in the driven direction.
    #[error(
        "dc_motor: stalled at {voltage_v} V: load + friction {resisting_torque_n_m} N·m \
         >= stall torque {stall_torque_n_m} N·m"
    )]
    Stalled {
        /// Applied voltage \[V\].
        voltage_v: f64,
        /// Stall torque $k_t |V| / R$ [N·m].
        stall_torque_n_m: f64,
        /// Load torque in the driven direction plus the Coulomb torque [N·m].
        resisting_torque_n_m: f64,
    },
    /// A non-finite voltage or load torque.
    #[error(transparent)]
    Eval(#[from] EvalError),
}

/// A steady operating point (all derivatives zero).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SteadyState {
    /// Shaft speed $\omega$ [rad/s].
    pub shaft_speed_rad_per_s: f64,
    /// Armature current $I$ \[A\].
    pub armature_current_a: f64,
    /// Electrical input power $V I$ \[W\].
    pub electrical_power_w: f64,
    /// Shaft power delivered to the load $\tau_{load}\,\omega$ \[W\].
    pub shaft_power_w: f64,
    /// The losses; `electrical_power_w = shaft_power_w + losses.total_w()`.
    pub losses: MotorLosses,
}

impl SteadyState {
    /// Motor efficiency $\tau_{load}\omega / (V I)$ [-] (0 when no electrical power flows).
    pub fn efficiency(&self) -> f64 {
        if self.electrical_power_w > 0.0 {
            self.shaft_power_w / self.electrical_power_w
        } else {
            0.0
        }
    }
}

fn finite(quantity: &'static str, value: f64) -> Result<f64, EvalError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(EvalError::OutOfDomain {
            subsystem: "dc_motor",
            quantity,
            value,
            range: Range {
                min: Bound::Unbounded,
                max: Bound::Unbounded,
            },
        })
    }
}

impl DcMotor {
    /// Steady state at voltage `voltage_v` against load torque `load_torque_n_m` (positive
    /// opposes positive rotation).
    ///
    /// Setting eqs. 20–21 to zero with the *exact* Coulomb law ($\tau_c\,\mathrm{sign}\,\omega$,
    /// the $\omega_s \to 0$ limit of the dynamics) gives the linear pair
    /// $$V = k_b\omega + R I,\qquad k_t I = B_m\omega + \tau_c\,\mathrm{sign}\,\omega + \tau_{load}$$
    /// so, with $s = \mathrm{sign}\,V$ the driven direction,
    /// $$\omega = \frac{k_t V/R - \tau_{load} - s\,\tau_c}{k_t k_b / R + B_m},\qquad
    ///   I = \frac{V - k_b\omega}{R}.$$
    /// The dynamic model's steady state differs from this by $\tau_c (1 - \tanh(|\omega|/\omega_s))$,
    /// which is zero in `f64` once $|\omega| > 20\,\omega_s$.
    ///
    /// # Errors
    /// [`SteadyStateError::Stalled`] when $s\,\tau_{load} + \tau_c \ge k_t |V| / R$ (the motor
    /// does not turn in the driven direction; with `V = 0` any nonnegative load stalls it), and
    /// [`SteadyStateError::Eval`] for non-finite inputs.
    pub fn steady_state(
        &self,
        voltage_v: f64,
        load_torque_n_m: f64,
    ) -> Result<SteadyState, SteadyStateError> {
        let v = finite("voltage_v", voltage_v)?;
        let tau_l = finite("load_torque_n_m", load_torque_n_m)?;
        let p = &self.params;
        let (r, k_t, k_b) = (
            p.armature_resistance_ohm,
            p.torque_constant_n_m_per_a,
            p.back_emf_constant_v_s_per_rad,
        );
        let s = if v < 0.0 { -1.0 } else { 1.0 };
        let stall = k_t * v.abs() / r;
        let resisting = s * tau_l + p.coulomb_friction_torque_n_m;
        if resisting >= stall {
            return Err(SteadyStateError::Stalled {
                voltage_v: v,
                stall_torque_n_m: stall,
                resisting_torque_n_m: resisting,
            });
        }
        let w = (k_t * v / r - tau_l - s * p.coulomb_friction_torque_n_m)
            / (k_t * k_b / r + p.viscous_friction_n_m_s_per_rad);
        let i = (v - k_b * w) / r;
        let losses = MotorLosses {
            copper_w: i * i * r,
            viscous_w: p.viscous_friction_n_m_s_per_rad * w * w,
            coulomb_w: p.coulomb_friction_torque_n_m * w.abs(),
        };
        Ok(SteadyState {
            shaft_speed_rad_per_s: w,
            armature_current_a: i,
            electrical_power_w: v * i,
            shaft_power_w: tau_l * w,
            losses,
        })
    }
}
