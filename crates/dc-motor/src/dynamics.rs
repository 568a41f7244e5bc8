//! The motor as a dynamic block ([`Subsystem`]) and its energy ledger ([`EnergyAccounting`]).

use crate::params::DcMotor;
use crate::relations::{MotorLosses, coulomb_friction_n_m, coulomb_friction_slope_n_m_s_per_rad};
use sim_core::{
    Bound, EnergyAccounting, EvalError, JacobianSink, PowerChannel, PowerFlows, Range, Signal,
    Subsystem,
};

/// Name used in errors and wiring.
const NAME: &str = "dc_motor";

/// State vector: `[armature_current, shaft_speed]`.
pub const STATES: &[Signal] = &[
    Signal::new("armature_current", "A"),
    Signal::new("shaft_speed", "rad/s"),
];
/// Input vector: `[voltage, load_torque]`.
pub const INPUTS: &[Signal] = &[
    Signal::new("voltage", "V"),
    Signal::new("load_torque", "N*m"),
];
/// Output vector: `[shaft_speed, armature_current, electrical_power]`.
pub const OUTPUTS: &[Signal] = &[
    Signal::new("shaft_speed", "rad/s"),
    Signal::new("armature_current", "A"),
    Signal::new("electrical_power", "W"),
];
/// Loss channels: `[copper_loss, viscous_loss, coulomb_loss]` ([`MotorLosses`]), in W.
pub const LOSS_CHANNELS: &[PowerChannel] = &[
    PowerChannel::loss("copper_loss"),
    PowerChannel::loss("viscous_loss"),
    PowerChannel::loss("coulomb_loss"),
];

/// `value` if finite, otherwise [`EvalError::OutOfDomain`] (the model is defined for every finite
/// state and input).
fn finite(quantity: &'static str, value: f64) -> Result<f64, EvalError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(EvalError::OutOfDomain {
            subsystem: NAME,
            quantity,
            value,
            range: Range {
                min: Bound::Unbounded,
                max: Bound::Unbounded,
            },
        })
    }
}

/// Checked `(I, ω, V, τ_load)`.
fn unpack(x: &[f64], u: &[f64]) -> Result<(f64, f64, f64, f64), EvalError> {
    debug_assert_eq!(x.len(), STATES.len());
    debug_assert_eq!(u.len(), INPUTS.len());
    Ok((
        finite("armature_current_a", x[0])?,
        finite("shaft_speed_rad_per_s", x[1])?,
        finite("voltage_v", u[0])?,
        finite("load_torque_n_m", u[1])?,
    ))
}

impl DcMotor {
    /// Regularised Coulomb friction torque at `shaft_speed_rad_per_s` [N·m] (see
    /// [`coulomb_friction_n_m`]).
    pub fn coulomb_torque_n_m(&self, shaft_speed_rad_per_s: f64) -> f64 {
        coulomb_friction_n_m(
            self.params.coulomb_friction_torque_n_m,
            shaft_speed_rad_per_s,
            self.params.friction_regularisation_speed_rad_per_s,
        )
    }

    /// The losses at armature current `armature_current_a` and speed `shaft_speed_rad_per_s`.
    pub fn losses(&self, armature_current_a: f64, shaft_speed_rad_per_s: f64) -> MotorLosses {
        let p = &self.params;
        let (i, w) = (armature_current_a, shaft_speed_rad_per_s);
        MotorLosses {
            copper_w: i * i * p.armature_resistance_ohm,
            viscous_w: p.viscous_friction_n_m_s_per_rad * w * w,
            coulomb_w: self.coulomb_torque_n_m(w) * w,
        }
    }

    /// The losses at state `x = [I, ω]`, checked.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a non-finite state.
    pub fn losses_at(&self, x: &[f64]) -> Result<MotorLosses, EvalError> {
        let i = finite("armature_current_a", x[0])?;
        let w = finite("shaft_speed_rad_per_s", x[1])?;
        Ok(self.losses(i, w))
    }
}

impl Subsystem for DcMotor {
    fn name(&self) -> &'static str {
        NAME
    }
    fn states(&self) -> &'static [Signal] {
        STATES
    }
    fn inputs(&self) -> &'static [Signal] {
        INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        OUTPUTS
    }
    /// `I = 0`, `ω = 0`: the switch has just closed (dissertation Table 1).
    fn initial_state(&self, x0: &mut [f64]) {
        x0.fill(0.0);
    }
    fn eval_outputs(
        &self,
        _t_s: f64,
        x: &[f64],
        u: &[f64],
        y: &mut [f64],
    ) -> Result<(), EvalError> {
        let (i, w, v, _) = unpack(x, u)?;
        debug_assert_eq!(y.len(), OUTPUTS.len());
        y[0] = w;
        y[1] = i;
        y[2] = v * i;
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t_s: f64,
        x: &[f64],
        u: &[f64],
        dxdt: &mut [f64],
    ) -> Result<(), EvalError> {
        let (i, w, v, tau_l) = unpack(x, u)?;
        debug_assert_eq!(dxdt.len(), STATES.len());
        let p = &self.params;
        dxdt[0] = (v - p.back_emf_constant_v_s_per_rad * w - p.armature_resistance_ohm * i)
            / p.armature_inductance_h;
        dxdt[1] = (p.torque_constant_n_m_per_a * i
            - p.viscous_friction_n_m_s_per_rad * w
            - self.coulomb_torque_n_m(w)
            - tau_l)
            / p.rotor_inertia_kg_m2;
        Ok(())
    }
    fn jacobian(
        &self,
        _t_s: f64,
        x: &[f64],
        u: &[f64],
        jac: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        let (_, w, v, _) = unpack(x, u)?;
        let p = &self.params;
        let (l, j) = (p.armature_inductance_h, p.rotor_inertia_kg_m2);
        let slope = coulomb_friction_slope_n_m_s_per_rad(
            p.coulomb_friction_torque_n_m,
            w,
            p.friction_regularisation_speed_rad_per_s,
        );
        jac.df_dx(0, 0, -p.armature_resistance_ohm / l);
        jac.df_dx(0, 1, -p.back_emf_constant_v_s_per_rad / l);
        jac.df_dx(1, 0, p.torque_constant_n_m_per_a / j);
        jac.df_dx(1, 1, -(p.viscous_friction_n_m_s_per_rad + slope) / j);
        jac.df_du(0, 0, 1.0 / l);
        jac.df_du(1, 1, -1.0 / j);
        jac.dg_dx(0, 1, 1.0);
        jac.dg_dx(1, 0, 1.0);
        jac.dg_dx(2, 0, v);
        jac.dg_du(2, 0, x[0]);
        Ok(())
    }
}

impl EnergyAccounting for DcMotor {
    /// Magnetic plus kinetic energy $\tfrac12 L I^2 + \tfrac12 J \omega^2$ \[J\].
    fn stored_energy_j(&self, x: &[f64]) -> f64 {
        let p = &self.params;
        0.5 * p.armature_inductance_h * x[0] * x[0] + 0.5 * p.rotor_inertia_kg_m2 * x[1] * x[1]
    }
    /// [`LOSS_CHANNELS`]: copper, viscous and Coulomb loss.
    fn power_channels(&self) -> &'static [PowerChannel] {
        LOSS_CHANNELS
    }
    /// Input $V I$, output $\tau_{load}\,\omega$ (shaft power delivered to the load), dissipated
    /// copper + viscous + Coulomb ([`MotorLosses`]), each in its channel.
    fn power_flows(
        &self,
        _t_s: f64,
        x: &[f64],
        u: &[f64],
        channels: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        let (i, w, v, tau_l) = unpack(x, u)?;
        let losses = self.losses(i, w);
        channels.copy_from_slice(&[losses.copper_w, losses.viscous_w, losses.coulomb_w]);
        Ok(PowerFlows {
            input_w: v * i,
            output_w: tau_l * w,
            dissipated_w: losses.total_w(),
        })
    }
}
