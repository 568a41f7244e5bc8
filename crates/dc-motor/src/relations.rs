//! Static relations of the motor: the regularised Coulomb friction and the loss split, with their
//! partial derivatives next to them.

use serde::{Deserialize, Serialize};

/// Regularised Coulomb friction torque [N·m]:
/// $$\tau_c(\omega) = \tau_c \tanh(\omega / \omega_s)$$
///
/// `coulomb_torque_n_m` $\tau_c \ge 0$, `shaft_speed_rad_per_s` $\omega$ (any finite value),
/// `regularisation_speed_rad_per_s` $\omega_s > 0$. For $|\omega| \gg \omega_s$ this is
/// $\tau_c\,\mathrm{sign}(\omega)$ (at $|\omega| = 20\,\omega_s$ the difference is below 1e-17
/// relative, i.e. exactly $\tau_c$ in `f64`). Near rest it is a steep viscous slope $\tau_c/\omega_s$
/// that stands in for stiction: a rotor with a net driving torque $|\tau| < \tau_c$ creeps at
/// $\omega_s \operatorname{artanh}(\tau/\tau_c)$ instead of sticking exactly. The power
/// $\tau_c(\omega)\,\omega \ge 0$ for every $\omega$, so the friction never generates energy.
pub fn coulomb_friction_n_m(
    coulomb_torque_n_m: f64,
    shaft_speed_rad_per_s: f64,
    regularisation_speed_rad_per_s: f64,
) -> f64 {
    coulomb_torque_n_m * (shaft_speed_rad_per_s / regularisation_speed_rad_per_s).tanh()
}

/// $\partial\tau_c(\omega)/\partial\omega = (\tau_c/\omega_s)\,\mathrm{sech}^2(\omega/\omega_s)$
/// [N·m·s/rad], same arguments as [`coulomb_friction_n_m`].
pub fn coulomb_friction_slope_n_m_s_per_rad(
    coulomb_torque_n_m: f64,
    shaft_speed_rad_per_s: f64,
    regularisation_speed_rad_per_s: f64,
) -> f64 {
    let th = (shaft_speed_rad_per_s / regularisation_speed_rad_per_s).tanh();
    coulomb_torque_n_m / regularisation_speed_rad_per_s * (1.0 - th * th)
}

/// The motor's losses by name \[W\]; each is `≥ 0`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MotorLosses {
    /// Copper (Joule) loss $I^2 R$ \[W\].
    pub copper_w: f64,
    /// Viscous friction loss $B_m \omega^2$ \[W\].
    pub viscous_w: f64,
    /// Coulomb friction loss $\tau_c(\omega)\,\omega$ \[W\].
    pub coulomb_w: f64,
}

impl MotorLosses {
    /// Sum of the losses \[W\].
    pub fn total_w(&self) -> f64 {
        self.copper_w + self.viscous_w + self.coulomb_w
    }
}
