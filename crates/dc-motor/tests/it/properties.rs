//! Property tests over random valid motors and states: analytic Jacobian against finite
//! differences, instantaneous power balance, exact JSON round trip, friction never generating.

use dc_motor::{
    DcMotor, DcMotorParams, coulomb_friction_n_m, coulomb_friction_slope_n_m_s_per_rad,
};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use sim_core::ParamFile;
use sim_core::testing::{central_difference, check_jacobian_fd, check_power_balance, close};

/// Log-uniform in `[lo, hi]`.
/// Seed of every property test in this file.
const SEED: u64 = 0x00f4_2018;

fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

/// A magnitude log-uniform in `[lo, hi]` with a random sign. States are kept away from exactly 0
/// because `check_power_balance` scales its step by `|ẋᵢ/xᵢ|`, which a state of 1e-300 would
/// turn into a step far below round-off.
fn signed(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (log_uniform(lo, hi), any::<bool>()).prop_map(|(m, neg)| if neg { -m } else { m })
}

/// Supply voltage that sets the scale of every random case [V].
const V_MAX: f64 = 48.0;

/// A random valid motor and a state and input on its own scales.
///
/// R and k are log-uniform over small hobby motors to ~100 W machines, L and J follow from the
/// time constants τ_el = L/R ∈ [10 µs, 10 ms] and τ_mech = J R/k² = (0.5…1e4)·τ_el (real
/// motors: τ_mech/τ_el of about 1–100; unbounded inertia would give a 567 s mechanical time
/// constant next to a 16 µs electrical one, beyond what the power-balance check can resolve in
/// `f64`, see `power_balance_holds`). The frictions are
/// fractions of the motor's own scales (viscous up to the electrical damping k²/R, Coulomb up to
/// half the stall torque at `V_MAX`), and the state and input are fractions of the stall
/// current `V_MAX/R`, the no-load speed `V_MAX/k` and the stall torque. Scaling them so matters
/// for the finite-difference checks: `check_jacobian_fd` steps each variable by 1e-6 of
/// itself, so a current of 1 mA next to a back-EMF of 500 V would drown the step in round-off
/// (measured: a 3e-5 relative mismatch); here every term of each equation is within a factor
/// of ~100 of the others.
fn case() -> impl Strategy<Value = (DcMotorParams, [f64; 2], [f64; 2])> {
    (
        (
            log_uniform(0.05, 50.0),
            log_uniform(1e-5, 1e-2),
            log_uniform(1e-3, 0.5),
            log_uniform(0.5, 1e4),
            prop_oneof![Just(0.0), 0.001..1.0f64],
            prop_oneof![Just(0.0), 0.001..0.5f64],
            log_uniform(0.1, 10.0),
        ),
        (
            signed(0.05, 1.5),
            signed(0.05, 1.5),
            -1.0..1.0f64,
            -1.5..1.5f64,
        ),
    )
        .prop_map(|((r, tau_el, k, ratio, b, tc, ws), (ia, wa, va, ta))| {
            let stall_torque = k * V_MAX / r;
            let l = tau_el * r;
            let j = ratio * tau_el * k * k / r;
            let p = DcMotorParams {
                armature_resistance_ohm: r,
                armature_inductance_h: l,
                torque_constant_n_m_per_a: k,
                back_emf_constant_v_s_per_rad: k,
                rotor_inertia_kg_m2: j,
                viscous_friction_n_m_s_per_rad: b * k * k / r,
                coulomb_friction_torque_n_m: tc * stall_torque,
                friction_regularisation_speed_rad_per_s: ws,
            };
            let x = [ia * V_MAX / r, wa * V_MAX / k];
            let u = [va * V_MAX, ta * stall_torque];
            (p, x, u)
        })
}

/// Valid motor parameters alone.
fn params() -> impl Strategy<Value = DcMotorParams> {
    case().prop_map(|(p, _, _)| p)
}

proptest! {
    // Seeded (style guide P13), so CI sees the same 64 cases every run; widen locally with
    // PROPTEST_CASES=… and a different seed when hunting.
    #![proptest_config(ProptestConfig {
        rng_seed: RngSeed::Fixed(SEED),
        ..ProptestConfig::with_cases(64)
    })]

    /// Tolerance 1e-5: central differences with a 1e-6 relative step have truncation and
    /// round-off errors near 1e-9 relative to the block's largest entry; 1e-5 leaves margin
    /// yet catches any wrong coefficient (the smallest structural entry, B/J, is compared on the
    /// block's scale, see `check_jacobian_fd`).
    #[test]
    fn jacobian_matches_finite_differences((p, x, u) in case()) {
        let motor = DcMotor::new(p).unwrap();
        let res = check_jacobian_fd(&motor, 0.0, &x, &u, 1e-5);
        prop_assert!(res.is_ok(), "{}", res.unwrap_err());
    }

    /// Tolerance 1e-5 of the largest power flow. The stored energy is quadratic, so the central
    /// difference along ẋ has no truncation error; its round-off is ε·E/s, where the check's
    /// step s = 1e-3 / (fastest relative rate) is set by the electrical state while E is
    /// dominated by the rotor. That gives ≈ ε·1e3·(τ_mech/τ_el)/(state fraction) ≲ 1e-7 of
    /// the power for τ_mech/τ_el ≤ 1e4 and state fractions ≥ 0.05. The check also sums the three
    /// loss channels (copper, viscous, Coulomb) against the dissipation.
    #[test]
    fn power_balance_holds((p, x, u) in case()) {
        let motor = DcMotor::new(p).unwrap();
        let res = check_power_balance(&motor, 0.0, &x, &u, 1e-5);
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
