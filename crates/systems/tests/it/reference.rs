//! Reference tests of the equations of the block types added for the Ch. IV case, recomputed
//! here from their sources: the tracked load's exact inverse-dynamics tracking (reconstruction
//! §1.11: the error obeys `ë + 2ζω_c ė + ω_c² e = 0` while the valve follows the command) and
//! its draw `Q = n V'(ε)/l0 ẋ` (eqs. 4–5 of the ideal sleeve), and the DC motor's steady
//! start (eqs. 20–21 at rest: both derivatives vanish).

use std::f64::consts::{PI, TAU};
use systems::registry;

/// The tracked load's example (two Ch. IV units of 1 and 2 muscles, 10 kg, 18 mm at 0.25 Hz,
/// ω_c = 30 rad/s, ζ = 1) at level 0 (the 1-muscle unit), moving, fed 450 kPa.
#[test]
fn the_tracked_load_tracks_by_exact_inverse_dynamics_and_draws_its_volume_rate() {
    let built = registry::find("tracked_load")
        .unwrap()
        .build_example()
        .unwrap();
    let b = built.block;
    let (x, v, t) = (0.004, 0.012, 0.7);
    let state = [x, v, 0.0];
    let u = [4.5e5, 0.0];
    let mut dxdt = [0.0; 3];
    b.eval_derivatives(t, &state, &u, &mut dxdt).unwrap();
    // Reference path x_ref = (x_max/2)(1 - cos 2 pi f t) and the closed-loop error dynamics.
    let (amp, f, wc, zeta) = (0.018, 0.25, 30.0, 1.0);
    let w = TAU * f;
    let (xr, vr, ar) = (
        0.5 * amp * (1.0 - (w * t).cos()),
        0.5 * amp * w * (w * t).sin(),
        0.5 * amp * w * w * (w * t).cos(),
    );
    let accel = ar + wc * wc * (xr - x) + 2.0 * zeta * wc * (vr - v);
    assert_eq!(dxdt[0], v);
    // 1e-12: the block computes F_target / alpha and alpha (P - P_eng) / m, a round trip.
    assert!(
        (dxdt[1] - accel).abs() <= 1e-12 * accel.abs().max(1.0),
        "{} vs {accel}",
        dxdt[1]
    );
    assert_eq!(dxdt[2], 0.0, "the level changes by resets only");
    // Draw: V(eps) = pi r0^2 l0 (1 - eps)(1 - cos^2 a0 (1 - eps)^2) / sin^2 a0 (eqs. 4-5), one
    // muscle recruited.
    let (l0, r0, a0) = (0.12, 0.006, 25f64.to_radians());
    let eps = x / l0;
    let dv_deps =
        PI * r0 * r0 * l0 / a0.sin().powi(2) * (3.0 * a0.cos().powi(2) * (1.0 - eps).powi(2) - 1.0);
    let mut y = [0.0];
    b.eval_outputs(t, &state, &u, &mut y).unwrap();
    let q = dv_deps / l0 * v;
    assert!((y[0] - q).abs() <= 1e-12 * q, "{} vs {q}", y[0]);
    // Extending vents to the tank: nothing is drawn from the supply.
    b.eval_outputs(t, &[x, -v, 0.0], &u, &mut y).unwrap();
    assert_eq!(y[0], 0.0);
    // Resting on the stop: no motion, no draw.
    b.eval_derivatives(t, &state, &[4.5e5, 1.0], &mut dxdt)
        .unwrap();
    assert_eq!(dxdt, [0.0; 3]);
}

#[test]
fn a_motor_with_a_steady_start_starts_at_rest_in_its_equations() {
    let t = registry::find("dc_motor").unwrap();
    let motor: serde_json::Value = serde_json::from_str(t.example).unwrap();
    let torque = 0.0286;
    let built = (t.build)(&serde_json::json!({
        "motor": motor,
        "initial_steady_state": { "voltage_v": 8.0, "load_torque_n_m": torque },
    }))
    .unwrap();
    let x0 = built
        .initial
        .expect("a steady start sets the initial state");
    assert!(x0[1] > 100.0, "running: {} rad/s", x0[1]);
    let mut d = [0.0; 2];
    built
        .block
        .eval_derivatives(0.0, &x0, &[8.0, torque], &mut d)
        .unwrap();
    // dI/dt against V / L and dw/dt against k_t I / J: the exact-Coulomb steady state differs
    // from the tanh law by tau_c (1 - tanh(w / w_s)), 0 in f64 at these speeds.
    let (l, j, kt) = (0.000112, 9.45e-7, 0.0171);
    assert!(d[0].abs() <= 1e-9 * 8.0 / l, "dI/dt = {}", d[0]);
    assert!(d[1].abs() <= 1e-9 * kt * x0[0] / j, "dw/dt = {}", d[1]);
    // A torque the motor cannot turn against is named.
    let err = (t.build)(&serde_json::json!({
        "motor": motor,
        "initial_steady_state": { "voltage_v": 8.0, "load_torque_n_m": 5.0 },
    }))
    .err()
    .unwrap();
    assert!(err.to_string().contains("load_torque_n_m"), "{err}");
}
