//! The variable-displacement pump and its pressure compensator: the pump at fraction 1 is the
//! fixed pump and scales linearly with the fraction (eq. 22 with `φ D`), partials against
//! finite differences, power balance, the compensator's three branches, and named errors.

use hydraulics::{PressureCompensator, PressureCompensatorParams, VariablePump};
use sim_core::testing::{check_jacobian_fd, check_power_balance};
use sim_core::{EnergyAccounting, ParamError, Subsystem};

fn pump() -> VariablePump {
    let mut p = super::table3_params().pump;
    // Non-ideal, so the loss scaling is exercised too.
    p.volumetric_efficiency = 0.9;
    p.mechanical_efficiency = 0.8;
    VariablePump::new(p).unwrap()
}

fn compensator() -> PressureCompensator {
    PressureCompensator::new(PressureCompensatorParams {
        full_displacement_gauge_pressure_pa: 440e3,
        zero_displacement_gauge_pressure_pa: 449e3,
        min_fraction: 0.1,
    })
    .unwrap()
}

#[test]
fn fraction_scales_the_fixed_pump() {
    let vp = pump();
    for phi in [0.0, 0.3, 1.0] {
        let mut y = [0.0; 2];
        vp.eval_outputs(0.0, &[], &[400.0, 450e3, phi], &mut y)
            .unwrap();
        let fixed = vp.full().evaluate(400.0, 450e3).unwrap();
        assert!((y[0] - phi * fixed.flow_m3_per_s).abs() <= 1e-18);
        assert!((y[1] - phi * fixed.torque_n_m).abs() <= 1e-15);
        // Closed form (eq. 22 with φD and the efficiencies at full regularisation).
        let d = vp.full().params().displacement_m3_per_rev;
        let q = phi * d * 400.0 / std::f64::consts::TAU;
        assert!((y[0] - 0.9 * q).abs() < 1e-3 * q.max(1e-12) + 1e-15);
    }
}

#[test]
fn partials_and_power_balance() {
    let vp = pump();
    for u in [[400.0, 450e3, 0.5], [50.0, 2e5, 0.98], [420.0, 4.4e5, 0.02]] {
        check_jacobian_fd(&vp, 0.0, &[], &u, 1e-6).unwrap();
        check_power_balance(&vp, 0.0, &[], &u, 1e-12).unwrap();
        let mut channels = [0.0; 2];
        let f = vp.power_flows(0.0, &[], &u, &mut channels).unwrap();
        assert!(f.dissipated_w > 0.0);
        assert!(channels.iter().all(|&c| c > 0.0), "{channels:?}");
    }
    let c = compensator();
    for p in [400e3, 445e3, 460e3] {
        check_jacobian_fd(&c, 0.0, &[], &[p], 1e-6).unwrap();
    }
}

#[test]
fn compensator_branches() {
    let c = compensator();
    assert_eq!(c.fraction(430e3).unwrap(), (1.0, 0.0));
    assert_eq!(c.fraction(455e3).unwrap(), (0.1, 0.0));
    let (phi, slope) = c.fraction(444.5e3).unwrap();
    assert!((phi - 0.5).abs() < 1e-12);
    assert!((slope + 1.0 / 9e3).abs() < 1e-15);
}

#[test]
fn errors_are_named() {
    let bad = PressureCompensator::new(PressureCompensatorParams {
        full_displacement_gauge_pressure_pa: 450e3,
        zero_displacement_gauge_pressure_pa: 440e3,
        min_fraction: 0.0,
    });
    assert!(matches!(
        bad,
        Err(ParamError::OutOfRange {
            name: "zero_displacement_gauge_pressure_pa",
            ..
        })
    ));
    let mut y = [0.0; 2];
    assert!(
        pump()
            .eval_outputs(0.0, &[], &[400.0, 4e5, 1.5], &mut y)
            .is_err()
    );
    assert!(compensator().fraction(f64::NAN).is_err());
}
