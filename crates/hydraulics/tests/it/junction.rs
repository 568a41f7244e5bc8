//! The assembly helpers: flow junction and muscle demand. Analytic Jacobians against finite
//! differences, instantaneous power balance, and the split of the demand's output into
//! hydraulic work and kinetic flux.

use hydraulics::{FlowJunction, MuscleDemand, SupplyLine, SupplyLineParams};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use sim_core::testing::{check_jacobian_fd, check_power_balance, close};
use sim_core::{EnergyAccounting, Subsystem};

const SEED: u64 = 0x00f4_2019;

fn demand(loss_coefficient: f64) -> MuscleDemand {
    let fluid = crate::table3().fluid().clone();
    let line = SupplyLine::new(
        SupplyLineParams {
            accumulator_area_m2: 4.9e-4,
            inlet_area_m2: 3.2674e-5,
            loss_coefficient,
        },
        &fluid,
    )
    .unwrap();
    MuscleDemand::new(line)
}

#[test]
fn junction_subtracts_and_carries_no_power() {
    let j = FlowJunction;
    let mut y = [0.0];
    j.eval_outputs(0.0, &[], &[3.0e-6, 1.0e-6], &mut y).unwrap();
    assert!(close(y[0], 2.0e-6, 1e-15, 0.0));
    let f = j.power_flows(0.0, &[], &[3e-6, 1e-6], &mut []).unwrap();
    assert_eq!((f.input_w, f.output_w, f.dissipated_w), (0.0, 0.0, 0.0));
    assert!(j.eval_outputs(0.0, &[], &[f64::NAN, 0.0], &mut y).is_err());
    check_jacobian_fd(&j, 0.0, &[], &[3e-6, 1e-6], 1e-7).unwrap();
}

#[test]
fn table3_demand_loss_is_far_below_one_percent() {
    // Two muscles' stroke volume (7.4 cm³) in 0.5 s through the Table 3 inlet.
    let d = crate::table3();
    let m = MuscleDemand::new(d.line().clone());
    let u = [689e3, 1.66e-6, 14.8e-6];
    let f = m.power_flows(0.0, &[], &u, &mut [0.0; 2]).unwrap();
    assert!(
        f.dissipated_w > 0.0 && f.dissipated_w < 1e-2 * f.input_w,
        "{f:?}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig {
        rng_seed: RngSeed::Fixed(SEED),
        ..ProptestConfig::with_cases(64)
    })]

    #[test]
    fn demand_jacobian_balance_and_split(
        k in 0.0..100.0f64,
        p in 1e4..2e6f64,
        q_p in -5e-6..5e-6f64,
        q_m in prop_oneof![1e-8..5e-5f64, -5e-5..-1e-8f64],
    ) {
        let m = demand(k);
        let u = [p, q_p, q_m];
        // P_app is affine in P_acc (slope 1); differences at P_acc = 0 resolve the small
        // Bernoulli and loss slopes, which rounding of a 1e6 Pa offset would swamp.
        let r = check_jacobian_fd(&m, 0.0, &[], &[0.0, q_p, q_m], 1e-6);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
        let r = check_power_balance(&m, 0.0, &[], &u, 1e-12);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
        let mut channels = [0.0; 2];
        let f = m.power_flows(0.0, &[], &u, &mut channels).unwrap();
        // The meter channel is the hydraulic work rate at the inlet, bit for bit.
        prop_assert_eq!(channels[1], m.hydraulic_power_w(&u).unwrap());
        let split = m.hydraulic_power_w(&u).unwrap() + m.kinetic_flux_w(&u).unwrap();
        prop_assert!(close(split, f.output_w, 1e-12, 1e-12 * f.input_w.abs()),
            "{split} vs {}", f.output_w);
        prop_assert!((f.input_w - f.output_w - f.dissipated_w).abs() <= 1e-12 * f.input_w.abs());
    }
}
