//! Property tests over random valid motors and states: analytic Jacobian against finite
//! differences, instantaneous power balance, exact JSON round trip, friction never generating.

use dc_motor::{
    DcMotor, DcMotorParams, coulomb_friction_n_m, coulomb_friction_slope_n_m_s_per_rad,
};
use proptest::prelude::*;
use sim_core::ParamFile;
use sim_core::testing::{central_difference, check_jacobian_fd, check_power_balance, close};

/// Log-uniform in `[lo, hi]`.
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

/// A magnitude log-uniform in `[lo, hi]` with a random sign. States are kept away from exactly 0
/// because `check_power_balance` scales its step by `|ẋᵢ/xᵢ|`, which a state of 1e-300 would
/// turn into a step far below round-off.
fn signed(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (log_uniform(lo, hi), any::<bool>()).prop_map(|(m, neg)| if neg { -m } else { m })
}

/// Valid motors spanning small hobby motors to ~100 W machines (every decade log-uniform).
fn params() -> impl Strategy<Value = DcMotorParams> {
    (
        log_uniform(0.05, 50.0),
        log_uniform(1e-5, 1e-2),
        log_uniform(1e-3, 0.5),
        log_uniform(1e-7, 1e-3),
        prop_oneof![Just(0.0), log_uniform(1e-8, 1e-3)],
        prop_oneof![Just(0.0), log_uniform(1e-4, 0.1)],
        log_uniform(0.1, 10.0),
    )
        .prop_map(|(r, l, k, j, b, tc, ws)| DcMotorParams {
            armature_resistance_ohm: r,
            armature_inductance_h: l,
            torque_constant_n_m_per_a: k,
            back_emf_constant_v_s_per_rad: k,
            rotor_inertia_kg_m2: j,
            viscous_friction_n_m_s_per_rad: b,
            coulomb_friction_torque_n_m: tc,
            friction_regularisation_speed_rad_per_s: ws,
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Tolerance 1e-5: central differences with a 1e-6 relative step have truncation and
    /// round-off errors near 1e-9 relative to the block's largest entry; 1e-5 leaves margin
    /// yet catches any wrong coefficient (the smallest structural entry, B/J, is compared on the
    /// block's scale, see `check_jacobian_fd`).
    #[test]
    fn jacobian_matches_finite_differences(
        p in params(), i in signed(1e-3, 20.0), w in signed(1e-2, 1000.0),
        v in -48.0..48.0f64, tau in -1.0..1.0f64,
    ) {
        let motor = DcMotor::new(p).unwrap();
        let res = check_jacobian_fd(&motor, 0.0, &[i, w], &[v, tau], 1e-5);
        prop_assert!(res.is_ok(), "{}", res.unwrap_err());
    }

    /// Tolerance 1e-6 of the largest power flow: the stored energy is quadratic, so the central
    /// difference along ẋ is exact up to round-off (~1e-12 relative).
    #[test]
    fn power_balance_holds(
        p in params(), i in signed(1e-3, 20.0), w in signed(1e-2, 1000.0),
        v in -48.0..48.0f64, tau in -1.0..1.0f64,
    ) {
        let motor = DcMotor::new(p).unwrap();
        let res = check_power_balance(&motor, 0.0, &[i, w], &[v, tau], 1e-6);
        prop_assert!(res.is_ok(), "{}", res.unwrap_err());
    }

    /// Any accepted parameter set survives params → JSON → params bit for bit (needs
    /// serde_json's `float_roundtrip`), both bare and inside the parameter-file layout.
    #[test]
    fn json_round_trip_is_exact(p in params()) {
        let json = serde_json::to_string(&p).unwrap();
        let back: DcMotorParams = serde_json::from_str(&json).unwrap();
        prop_assert_eq!(&back, &p);
        let file = ParamFile { source: "test".to_string(), params: p.clone() };
        let text = serde_json::to_string_pretty(&file).unwrap();
        prop_assert_eq!(DcMotorParams::from_json(&text).unwrap(), p);
    }

    /// The Coulomb friction only dissipates (τ_c(ω)·ω ≥ 0) and its analytic slope matches a
    /// central difference (1e-6 relative, plus 1e-9 of the peak slope τ_c/ω_s for the
    /// cancellation where sech² underflows).
    #[test]
    fn coulomb_friction_dissipates_and_slope_is_right(
        tc in log_uniform(1e-4, 0.1), ws in log_uniform(0.1, 10.0), w in -100.0..100.0f64,
    ) {
        prop_assert!(coulomb_friction_n_m(tc, w, ws) * w >= 0.0);
        let fd = central_difference(|s| coulomb_friction_n_m(tc, s, ws), w, ws, 1e-6);
        let an = coulomb_friction_slope_n_m_s_per_rad(tc, w, ws);
        prop_assert!(close(an, fd, 1e-6, 1e-9 * tc / ws), "analytic {an} vs fd {fd}");
    }
}
