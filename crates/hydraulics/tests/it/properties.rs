//! Property tests over random valid components and states: analytic Jacobians against finite
//! differences, instantaneous power balance, exact JSON round trips, and the partial
//! derivatives of the static relations.

use hydraulics::{
    Accumulator, AccumulatorParams, Fluid, FluidParams, Orifice, OrificeParams, Pump, PumpParams,
    ReliefValve, ReliefValveParams, SupplyLine, SupplyLineParams, SupplyParams, regularised_sqrt,
    regularised_sqrt_slope,
};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use sim_core::ParamFile;
use sim_core::testing::{central_difference, check_jacobian_fd, check_power_balance, close};

/// Seed of every property test in this file.
const SEED: u64 = 0x00f4_2018;

fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

/// A magnitude log-uniform in `[lo, hi]` with a random sign.
fn signed(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (log_uniform(lo, hi), any::<bool>()).prop_map(|(m, neg)| if neg { -m } else { m })
}

fn water() -> Fluid {
    Fluid::new(FluidParams {
        density_kg_per_m3: 998.0,
    })
    .unwrap()
}

/// Accumulators from 1 cm³ to 10 L, charged at 0.1–20 MPa gauge, with a gas state strictly
/// inside the limits (given as a fraction of the way from the minimum to the total volume).
fn accumulator() -> impl Strategy<Value = (AccumulatorParams, f64)> {
    (
        log_uniform(1e-6, 1e-2),
        0.2..1.0f64,
        log_uniform(1e5, 2e7),
        0.01..0.5f64,
        prop_oneof![Just(1.0), 1.0..1.7f64],
        prop_oneof![Just(0.0), Just(101_325.0)],
        0.01..0.99f64,
    )
        .prop_map(|(v_tot, frac_i, p_i, frac_min, n, p_atm, s)| {
            let v_i = frac_i * v_tot;
            let v_min = frac_min * v_i;
            let p = AccumulatorParams {
                total_volume_m3: v_tot,
                precharge_gas_volume_m3: v_i,
                precharge_gauge_pressure_pa: p_i,
                min_gas_volume_m3: v_min,
                polytropic_exponent: n,
                atmospheric_pressure_pa: p_atm,
            };
            (p, v_min + s * (v_tot - v_min))
        })
}

fn pump() -> impl Strategy<Value = PumpParams> {
    (
        log_uniform(1e-9, 1e-5),
        prop_oneof![Just(1.0), 0.5..1.0f64],
        prop_oneof![Just(1.0), 0.5..1.0f64],
        log_uniform(0.1, 10.0),
        log_uniform(1e2, 1e4),
    )
        .prop_map(|(d, ev, em, ws, ps)| PumpParams {
            displacement_m3_per_rev: d,
            volumetric_efficiency: ev,
            mechanical_efficiency: em,
            efficiency_regularisation_speed_rad_per_s: ws,
            efficiency_regularisation_pressure_pa: ps,
        })
}

fn relief() -> impl Strategy<Value = ReliefValveParams> {
    (
        log_uniform(1e5, 2e7),
        0.001..0.2f64,
        log_uniform(1e-8, 1e-4),
        prop_oneof![Just(0.0), 1e-4..0.1f64],
        0.5..1.0f64,
        log_uniform(10.0, 1e4),
    )
        .prop_map(
            |(p_set, range_frac, a, leak_frac, cd, pt)| ReliefValveParams {
                set_gauge_pressure_pa: p_set,
                regulation_range_pa: range_frac * p_set,
                max_area_m2: a,
                leakage_area_m2: leak_frac * a,
                discharge_coefficient: cd,
                transition_pressure_pa: pt,
            },
        )
}

fn orifice() -> impl Strategy<Value = OrificeParams> {
    (0.5..1.0f64, log_uniform(1e-8, 1e-4), log_uniform(10.0, 1e4)).prop_map(|(cd, a, pt)| {
        OrificeParams {
            discharge_coefficient: cd,
            max_area_m2: a,
            transition_pressure_pa: pt,
        }
    })
}

proptest! {
    // Seeded (style guide P13), so CI sees the same 64 cases every run; widen locally with
    // PROPTEST_CASES=… and a different seed when hunting.
    #![proptest_config(ProptestConfig {
        rng_seed: RngSeed::Fixed(SEED),
        ..ProptestConfig::with_cases(64)
    })]

    /// Tolerance 1e-5 for all Jacobian checks: the FD step is 1e-6 relative, so truncation and
    /// round-off are ~1e-9 of the block scale; a wrong coefficient or sign is off by O(1).
    #[test]
    fn accumulator_jacobian_matches_finite_differences(
        (p, v) in accumulator(), q in signed(1e-9, 1e-3),
    ) {
        let acc = Accumulator::new(p).unwrap();
        let res = check_jacobian_fd(&acc, 0.0, &[v], &[q], 1e-5);
        prop_assert!(res.is_ok(), "{}", res.unwrap_err());
    }

    /// Tolerance 1e-4: `check_power_balance` moves the gas volume by 1e-3 of itself, so its
    /// central difference of E has a truncation error ≈ (1e-3)²·n(n+1)/6 · p_abs/p_g ≤ 1e-6 ·
    /// p_abs/p_g relative to the power; states where the gauge pressure is within 5 % of
    /// zero relative to the absolute one (p_abs/p_g > 20) are skipped.
    #[test]
    fn accumulator_power_balance_holds((p, v) in accumulator(), q in signed(1e-9, 1e-3)) {
        let acc = Accumulator::new(p).unwrap();
        let (pg, pa) = (acc.gauge_pressure_pa(v).unwrap(), acc.absolute_pressure_pa(v).unwrap());
        prop_assume!(pg.abs() > 0.05 * pa);
        let res = check_power_balance(&acc, 0.0, &[v], &[q], 1e-4);
        prop_assert!(res.is_ok(), "{}", res.unwrap_err());
    }

    /// Pumps in all four quadrants, with and without efficiency losses. The pressure is drawn
    /// as Δp = c·ω with |c| ≤ 1e4 Pa·s/rad: `check_jacobian_fd` steps ω by 1e-6 of itself, and
    /// the torque's round-off ε·|Δp D/2π| divided by that step must stay below the tolerance
    /// (a 1 rad/s shaft against 3 MPa gave a 1e-3 mismatch in ∂τ/∂ω from round-off alone).
    #[test]
    fn pump_jacobian_and_power_balance(
        p in pump(), w in signed(1e-2, 2000.0), c in signed(1e-2, 1e4),
    ) {
        let dp = c * w.abs();
        let pump = Pump::new(p).unwrap();
        let res = check_jacobian_fd(&pump, 0.0, &[], &[w, dp], 1e-5);
        prop_assert!(res.is_ok(), "{}", res.unwrap_err());
        // Balance to 1e-9: in − out − losses is an algebraic identity up to round-off.
        let res = check_power_balance(&pump, 0.0, &[], &[w, dp], 1e-9);
        prop_assert!(res.is_ok(), "{}", res.unwrap_err());
    }

    /// Relief pressures below, inside and above the regulation range, away from the two kinks of
    /// the opening law (1 % of the range, so the 1e-6 relative FD step never straddles them).
    #[test]
    fn relief_jacobian_and_power_balance(p in relief(), where_ in -2.0..3.0f64) {
        let valve = ReliefValve::new(p.clone(), &water()).unwrap();
        let pr = p.set_gauge_pressure_pa + where_ * p.regulation_range_pa;
        let near_kink = (where_.abs() < 1e-2) || ((where_ - 1.0).abs() < 1e-2);
        prop_assume!(!near_kink);
        let res = check_jacobian_fd(&valve, 0.0, &[], &[pr], 1e-5);
        prop_assert!(res.is_ok(), "{}", res.unwrap_err());
        let res = check_power_balance(&valve, 0.0, &[], &[pr], 1e-12);
        prop_assert!(res.is_ok(), "{}", res.unwrap_err());
    }

    #[test]
    fn orifice_jacobian_and_power_balance(
        p in orifice(), dp in signed(1e-3, 2e7), u in 0.01..0.99f64,
    ) {
        let o = Orifice::new(p, &water()).unwrap();
        let res = check_jacobian_fd(&o, 0.0, &[], &[dp, u], 1e-5);
        prop_assert!(res.is_ok(), "{}", res.unwrap_err());
        let res = check_power_balance(&o, 0.0, &[], &[dp, u], 1e-12);
        prop_assert!(res.is_ok(), "{}", res.unwrap_err());
        prop_assert!(o.dissipated_power_w(dp, u).unwrap() >= 0.0);
    }

    /// r'(Δp) against a central difference, everywhere including through 0 (1e-7 relative plus
    /// 1e-9 of the peak slope 1/√Δp_t).
    #[test]
    fn regularised_sqrt_slope_matches_finite_differences(
        dp in -1e6..1e6f64, pt in log_uniform(1.0, 1e4),
    ) {
        let fd = central_difference(|x| regularised_sqrt(x, pt), dp, pt, 1e-6);
        let an = regularised_sqrt_slope(dp, pt);
        prop_assert!(close(an, fd, 1e-7, 1e-9 / pt.sqrt()), "{an} vs {fd}");
    }

    /// The line's partials against central differences in each argument (1e-6 relative to the
    /// largest of the three, as the v|v| term is C¹ only at Q_m = 0).
    #[test]
    fn line_partials_match_finite_differences(
        p_acc in 0.0..1e6f64, q_p in -1e-5..1e-5f64, q_m in signed(1e-9, 1e-5),
        k in 0.0..100.0f64, a_acc in log_uniform(1e-5, 1e-2), a_in in log_uniform(1e-6, 1e-3),
    ) {
        let line = SupplyLine::new(SupplyLineParams {
            accumulator_area_m2: a_acc, inlet_area_m2: a_in, loss_coefficient: k,
        }, &water()).unwrap();
        let pt = line.evaluate(p_acc, q_p, q_m).unwrap();
        let f = |a: f64, b: f64, c: f64| line.evaluate(a, b, c).unwrap().inlet_gauge_pressure_pa;
        let d_pa = central_difference(|x| f(x, q_p, q_m), p_acc, 1.0, 1e-6);
        // The flow partials are taken at P_acc = 0: P_acc enters additively (slope 1, checked
        // above), and at 1e5 Pa it would drown the ~1e-4 Pa kinetic terms in round-off.
        let d_qp = central_difference(|x| f(0.0, x, q_m), q_p, 1e-7, 1e-6);
        let d_qm = central_difference(|x| f(0.0, q_p, x), q_m, 1e-9, 1e-6);
        prop_assert!(close(pt.d_accumulator_pressure, d_pa, 1e-6, 0.0));
        let scale = pt.d_pump_flow.abs().max(pt.d_muscle_flow.abs());
        prop_assert!(close(pt.d_pump_flow, d_qp, 1e-6, 1e-6 * scale), "{} {d_qp}", pt.d_pump_flow);
        prop_assert!(close(pt.d_muscle_flow, d_qm, 1e-6, 1e-6 * scale), "{} {d_qm}", pt.d_muscle_flow);
        prop_assert!(pt.loss_power_w >= 0.0);
    }

    /// Any accepted parameter set survives params → JSON → params bit for bit, and so does the
    /// whole supply inside the parameter-file layout.
    #[test]
    fn json_round_trip_is_exact(
        (a, _) in accumulator(), pu in pump(), r in relief(), o in orifice(),
        rho in 500.0..2000.0f64, lo in 1e5..1e6f64,
    ) {
        let supply = SupplyParams {
            fluid: FluidParams { density_kg_per_m3: rho },
            pump: pu,
            accumulator: a,
            relief: r,
            line: SupplyLineParams {
                accumulator_area_m2: 4.9e-4, inlet_area_m2: 3.2674e-5, loss_coefficient: 10.0,
            },
            pressure_switch: hydraulics::PressureSwitchParams {
                low_gauge_pressure_pa: lo, high_gauge_pressure_pa: 1.1 * lo,
            },
        };
        prop_assert!(hydraulics::Supply::new(supply.clone()).is_ok());
        let file = ParamFile { source: "test".to_string(), params: supply.clone() };
        let text = serde_json::to_string_pretty(&file).unwrap();
        prop_assert_eq!(SupplyParams::from_json(&text).unwrap(), supply);
        let json = serde_json::to_string(&o).unwrap();
        prop_assert_eq!(serde_json::from_str::<OrificeParams>(&json).unwrap(), o);
    }
}
