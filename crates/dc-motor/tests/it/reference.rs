//! Closed-form reference values for the Table 3 motor (dissertation §1.7 / §2.4 anchors).
//!
//! Every expected number is derived here from the Table 3 constants by hand-written linear
//! algebra (Cramer's rule, the 2×2 characteristic polynomial), not from the crate's output.

use crate::{table3, table3_params};
use dc_motor::{DcMotor, STATES, SteadyStateError, coulomb_friction_from_no_load_n_m};
use sim_core::testing::close;
use sim_core::{EnergyAccounting, JacobianSink, Subsystem};
use std::f64::consts::PI;

/// Pump torque at 689 kPa, D = 0.023 cm³/rev (eq. 22): P D / 2π = 2.522e-3 N·m.
const TAU_PUMP_N_M: f64 = 689e3 * 0.023e-6 / (2.0 * PI);

/// Steady state of `R I + k_b ω = V`, `k_t I − B ω = τ_c + τ_l` by Cramer's rule → `(ω, I)`.
fn cramer(v: f64, tau_l: f64) -> (f64, f64) {
    let p = table3_params();
    let (r, kb, kt, b, tc) = (
        p.armature_resistance_ohm,
        p.back_emf_constant_v_s_per_rad,
        p.torque_constant_n_m_per_a,
        p.viscous_friction_n_m_s_per_rad,
        p.coulomb_friction_torque_n_m,
    );
    // | r   kb | |i|   | v       |
    // | kt  -b | |w| = | tc + tl |
    let det = r * (-b) - kb * kt;
    let i = (v * (-b) - kb * (tc + tau_l)) / det;
    let w = (r * (tc + tau_l) - kt * v) / det;
    (w, i)
}

#[test]
fn table3_file_holds_the_table3_numbers_and_the_derived_coulomb_torque() {
    let p = table3_params();
    assert_eq!(p.armature_resistance_ohm, 0.45);
    assert_eq!(p.armature_inductance_h, 0.112e-3);
    assert_eq!(p.torque_constant_n_m_per_a, 17.1e-3);
    assert_eq!(p.back_emf_constant_v_s_per_rad, 17.1e-3);
    assert_eq!(p.rotor_inertia_kg_m2, 9.45e-7);
    assert_eq!(p.viscous_friction_n_m_s_per_rad, 1.23e-6);
    // τ_c = k_t I_nl − B_m ω_nl with I_nl = 0.5 A, ω_nl = 1780 rad/s (§1.7): 6.3606e-3 N·m.
    let derived = coulomb_friction_from_no_load_n_m(17.1e-3, 1.23e-6, 0.5, 1780.0).unwrap();
    assert!(close(derived, 6.3606e-3, 1e-12, 0.0), "{derived}");
    assert!(close(p.coulomb_friction_torque_n_m, derived, 1e-12, 0.0));
}

/// 8 V against the pump at 689 kPa: ω ≈ 453 rad/s, I ≈ 0.55 A (§2.4: 453 rad/s, 0.55 A,
/// 1.66 cm³/s, 1.14 W hydraulic, 4.42 W electrical).
#[test]
fn steady_state_at_8_v_against_the_pump_at_689_kpa() {
    let motor = table3();
    let (w, i) = cramer(8.0, TAU_PUMP_N_M);
    let op = motor.steady_state(8.0, TAU_PUMP_N_M).unwrap();
    // The solver and Cramer's rule are two roundings of the same linear solution: 1e-12.
    assert!(
        close(op.shaft_speed_rad_per_s, w, 1e-12, 0.0),
        "{op:?} vs {w}"
    );
    assert!(close(op.armature_current_a, i, 1e-12, 0.0), "{op:?} vs {i}");
    // Against the dissertation-level rounding (453 rad/s, 0.55 A at two significant digits).
    assert!((w - 453.0).abs() < 0.5, "ω = {w}");
    assert!((i - 0.55).abs() < 0.01, "I = {i}");
    assert!((8.0 * i - 4.42).abs() < 0.03, "P_el = {}", 8.0 * i);
    let q_cm3_per_s = 0.023 * w / (2.0 * PI);
    assert!((q_cm3_per_s - 1.66).abs() < 0.005, "Q = {q_cm3_per_s}");
    assert!((689e3 * q_cm3_per_s * 1e-6 - 1.14).abs() < 0.005);
    // The ledger of the operating point closes: V I = τ ω + losses.
    let balance = op.electrical_power_w - op.shaft_power_w - op.losses.total_w();
    assert!(balance.abs() < 1e-12 * op.electrical_power_w, "{balance}");
    // And it is a rest point of the dynamic model (tanh(453/1) = 1 in f64): the residual
    // derivatives are round-off of terms of size V/L = 7e4 A/s and τ/J = 1e4 rad/s².
    let mut dxdt = [0.0; 2];
    motor
        .eval_derivatives(0.0, &[i, w], &[8.0, TAU_PUMP_N_M], &mut dxdt)
        .unwrap();
    assert!(dxdt[0].abs() < 1e-8 && dxdt[1].abs() < 1e-8, "{dxdt:?}");
}

/// 8 V, no load: ω ≈ 457 rad/s, I ≈ 0.41 A (§2.4).
#[test]
fn no_load_steady_state_at_8_v() {
    let (w, i) = cramer(8.0, 0.0);
    let op = table3().steady_state(8.0, 0.0).unwrap();
    assert!(close(op.shaft_speed_rad_per_s, w, 1e-12, 0.0));
    assert!(close(op.armature_current_a, i, 1e-12, 0.0));
    assert!((w - 457.0).abs() < 0.5, "ω = {w}");
    // 0.405 A: the dissertation-level "0.41 A" at two significant digits.
    assert!((i - 0.41).abs() < 0.006, "I = {i}");
    assert_eq!(op.shaft_power_w, 0.0);
    assert_eq!(op.efficiency(), 0.0);
}

#[test]
fn stall_is_an_error_and_reverse_voltage_mirrors_forward() {
    let motor = table3();
    // Stall torque k_t V / R = 17.1e-3 · 8 / 0.45 = 0.304 N·m; with τ_c the motor stops at
    // τ_l = 0.304 − 0.00636 N·m.
    let stall = 17.1e-3 * 8.0 / 0.45;
    let limit = stall - 6.3606e-3;
    assert!(motor.steady_state(8.0, 0.99 * limit).is_ok());
    match motor.steady_state(8.0, 1.01 * limit) {
        Err(SteadyStateError::Stalled {
            stall_torque_n_m,
            resisting_torque_n_m,
            ..
        }) => {
            assert!(close(stall_torque_n_m, stall, 1e-12, 0.0));
            assert!(resisting_torque_n_m > stall_torque_n_m);
        }
        other => panic!("expected a stall, got {other:?}"),
    }
    let fwd = motor.steady_state(8.0, TAU_PUMP_N_M).unwrap();
    let rev = motor.steady_state(-8.0, -TAU_PUMP_N_M).unwrap();
    assert!(close(
        rev.shaft_speed_rad_per_s,
        -fwd.shaft_speed_rad_per_s,
        1e-14,
        0.0
    ));
    assert!(close(
        rev.armature_current_a,
        -fwd.armature_current_a,
        1e-14,
        0.0
    ));
    assert!(matches!(
        motor.steady_state(0.0, 0.0),
        Err(SteadyStateError::Stalled { .. })
    ));
    assert!(matches!(
        motor.steady_state(f64::NAN, 0.0),
        Err(SteadyStateError::Eval(_))
    ));
}

/// Dense 2×2 ∂f/∂x collected from the analytic Jacobian.
struct Dense([[f64; 2]; 2]);
impl JacobianSink for Dense {
    fn df_dx(&mut self, row: usize, col: usize, value: f64) {
        self.0[row][col] += value;
    }
    fn df_du(&mut self, _: usize, _: usize, _: f64) {}
    fn dg_dx(&mut self, _: usize, _: usize, _: f64) {}
    fn dg_du(&mut self, _: usize, _: usize, _: f64) {}
}

/// τ_el = L/R = 0.25 ms and τ_mech = J R / (k_t k_b) = 1.45 ms (§1.7), and the linearised
/// dynamics have the characteristic polynomial they imply.
#[test]
fn time_constants_and_eigenvalues_of_the_linear_ode() {
    let motor = table3();
    // Hand numbers: 0.112e-3 / 0.45 = 2.4889e-4 s; 9.45e-7 · 0.45 / 17.1e-3² = 1.45430e-3 s.
    assert!(close(
        motor.electrical_time_constant_s(),
        2.488_889e-4,
        1e-6,
        0.0
    ));
    assert!(close(
        motor.mechanical_time_constant_s(),
        1.454_293e-3,
        1e-6,
        0.0
    ));

    // At 450 rad/s the friction slope is zero, so the RHS is linear: f = A x + B u.
    let mut a = Dense([[0.0; 2]; 2]);
    motor
        .jacobian(0.0, &[0.5, 450.0], &[8.0, 0.0], &mut a)
        .unwrap();
    let a = a.0;
    assert_eq!(STATES[0].name, "armature_current");
    let (tau_el, tau_m) = (0.112e-3 / 0.45, 9.45e-7 * 0.45 / (17.1e-3 * 17.1e-3));
    let b_over_j = 1.23e-6 / 9.45e-7;
    // Locked rotor (ω frozen): the current relaxes with rate −R/L = −1/τ_el.
    assert!(close(a[0][0], -1.0 / tau_el, 1e-12, 0.0));
    // λ² − tr λ + det = 0 with tr = −(1/τ_el + B/J), det = (1 + R B/(k_t k_b)) / (τ_el τ_mech).
    let tr = a[0][0] + a[1][1];
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    assert!(close(tr, -(1.0 / tau_el + b_over_j), 1e-12, 0.0));
    let rb = 0.45 * 1.23e-6 / (17.1e-3 * 17.1e-3);
    assert!(close(det, (1.0 + rb) / (tau_el * tau_m), 1e-12, 0.0));
    // τ_mech > 4 τ_el, so both eigenvalues are real and negative (overdamped start-up):
    // −3.14e3 and −0.88e3 1/s, i.e. 0.319 ms and 1.133 ms, bracketed by τ_el and τ_mech
    // (hand calculation: tr = −4019 1/s, det = 2.768e6 1/s², √(tr² − 4 det) = 2254 1/s).
    let disc = tr * tr - 4.0 * det;
    assert!(disc > 0.0);
    let (fast, slow) = ((tr - disc.sqrt()) / 2.0, (tr + disc.sqrt()) / 2.0);
    assert!(fast < slow && slow < 0.0);
    assert!(-1.0 / fast > tau_el && -1.0 / slow < tau_m, "{fast} {slow}");
    assert!((-1.0 / fast - 0.319e-3).abs() < 0.001e-3, "{}", -1.0 / fast);
    assert!((-1.0 / slow - 1.133e-3).abs() < 0.001e-3, "{}", -1.0 / slow);
}

#[test]
fn start_up_derivatives_and_stored_energy() {
    let motor = table3();
    let mut x0 = [1.0; 2];
    motor.initial_state(&mut x0);
    assert_eq!(x0, [0.0, 0.0]);
    let mut dxdt = [0.0; 2];
    motor
        .eval_derivatives(0.0, &x0, &[8.0, TAU_PUMP_N_M], &mut dxdt)
        .unwrap();
    // dI/dt = V/L; dω/dt = −τ_pump/J (no friction at ω = 0 with the regularised sign).
    assert!(close(dxdt[0], 8.0 / 0.112e-3, 1e-14, 0.0));
    assert!(close(dxdt[1], -TAU_PUMP_N_M / 9.45e-7, 1e-14, 0.0));
    // ½ L I² + ½ J ω² at (1 A, 100 rad/s) = 5.6e-5 + 4.725e-3 J.
    let e = motor.stored_energy_j(&[1.0, 100.0]);
    assert!(close(e, 0.5 * 0.112e-3 + 0.5 * 9.45e-7 * 1e4, 1e-14, 0.0));
    let losses = motor.losses(1.0, 100.0);
    assert!(close(losses.copper_w, 0.45, 1e-14, 0.0));
    assert!(close(losses.viscous_w, 1.23e-6 * 1e4, 1e-14, 0.0));
    assert!(close(losses.coulomb_w, 6.3606e-3 * 100.0, 1e-14, 0.0));
    let mut y = [0.0; 3];
    motor
        .eval_outputs(0.0, &[0.5, 400.0], &[8.0, 0.0], &mut y)
        .unwrap();
    assert_eq!(y, [400.0, 0.5, 4.0]);
    let _: &dyn Subsystem = &motor as &DcMotor;
}
