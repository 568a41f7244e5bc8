//! Bad parameters give the named `ParamError`; out-of-domain states give `EvalError`, never NaN
//! or a panic.

use crate::{TABLE3_JSON, table3, table3_params};
use dc_motor::{DcMotor, coulomb_friction_from_no_load_n_m};
use sim_core::{EnergyAccounting, EvalError, JacobianSink, ParamError, Subsystem};

fn out_of_range_name(err: ParamError) -> &'static str {
    match err {
        ParamError::OutOfRange { name, .. } => name,
        other => panic!("expected OutOfRange, got {other:?}"),
    }
}

#[test]
fn negative_zero_or_nan_coefficients_are_named() {
    let mut p = table3_params();
    p.armature_resistance_ohm = -0.45;
    assert_eq!(
        out_of_range_name(DcMotor::new(p).unwrap_err()),
        "armature_resistance_ohm"
    );
    let mut p = table3_params();
    p.armature_inductance_h = f64::NAN;
    let err = DcMotor::new(p).unwrap_err();
    assert!(err.to_string().contains("armature_inductance_h"), "{err}");
    assert_eq!(out_of_range_name(err), "armature_inductance_h");
    let mut p = table3_params();
    p.rotor_inertia_kg_m2 = 0.0;
    assert_eq!(
        out_of_range_name(DcMotor::new(p).unwrap_err()),
        "rotor_inertia_kg_m2"
    );
    let mut p = table3_params();
    p.coulomb_friction_torque_n_m = -1e-3;
    assert_eq!(
        out_of_range_name(DcMotor::new(p).unwrap_err()),
        "coulomb_friction_torque_n_m"
    );
    let mut p = table3_params();
    p.viscous_friction_n_m_s_per_rad = f64::INFINITY;
    assert_eq!(
        out_of_range_name(DcMotor::new(p).unwrap_err()),
        "viscous_friction_n_m_s_per_rad"
    );
    let mut p = table3_params();
    p.friction_regularisation_speed_rad_per_s = 0.0;
    assert_eq!(
        out_of_range_name(DcMotor::new(p).unwrap_err()),
        "friction_regularisation_speed_rad_per_s"
    );
    // Zero viscous and Coulomb friction are allowed.
    let mut p = table3_params();
    p.viscous_friction_n_m_s_per_rad = 0.0;
    p.coulomb_friction_torque_n_m = 0.0;
    assert!(DcMotor::new(p).is_ok());
}

#[test]
fn mismatched_torque_and_back_emf_constants_are_inconsistent() {
    let mut p = table3_params();
    p.back_emf_constant_v_s_per_rad = 17.2e-3;
    match DcMotor::new(p).unwrap_err() {
        ParamError::Inconsistent { name, value, .. } => {
            assert_eq!(name, "back_emf_constant_v_s_per_rad");
            assert_eq!(value, 17.2e-3);
        }
        other => panic!("expected Inconsistent, got {other:?}"),
    }
}

#[test]
fn unknown_or_missing_json_fields_are_parse_errors() {
    let typo = TABLE3_JSON.replace("armature_inductance_h", "armature_inductance_mh");
    match DcMotor::from_json(&typo).unwrap_err() {
        ParamError::Parse { message } => {
            assert!(message.contains("armature_inductance_mh"), "{message}")
        }
        other => panic!("expected Parse, got {other:?}"),
    }
    let extra_top = TABLE3_JSON.replacen("\"source\"", "\"comment\": \"x\", \"source\"", 1);
    assert!(matches!(
        DcMotor::from_json(&extra_top),
        Err(ParamError::Parse { .. })
    ));
    assert!(matches!(
        DcMotor::from_json("{\"source\": \"s\"}"),
        Err(ParamError::Parse { .. })
    ));
    assert!(matches!(
        DcMotor::from_json("not json"),
        Err(ParamError::Parse { .. })
    ));
}

#[test]
fn no_load_helper_rejects_a_negative_coulomb_torque() {
    // k_t I_nl = 1.71e-3 < B ω_nl = 2.19e-3.
    match coulomb_friction_from_no_load_n_m(17.1e-3, 1.23e-6, 0.1, 1780.0) {
        Err(ParamError::Inconsistent { name, .. }) => assert_eq!(name, "no_load_current_a"),
        other => panic!("expected Inconsistent, got {other:?}"),
    }
    assert_eq!(
        out_of_range_name(
            coulomb_friction_from_no_load_n_m(17.1e-3, 1.23e-6, f64::NAN, 1780.0).unwrap_err()
        ),
        "no_load_current_a"
    );
}

struct Sink;
impl JacobianSink for Sink {
    fn df_dx(&mut self, _: usize, _: usize, _: f64) {}
    fn df_du(&mut self, _: usize, _: usize, _: f64) {}
    fn dg_dx(&mut self, _: usize, _: usize, _: f64) {}
    fn dg_du(&mut self, _: usize, _: usize, _: f64) {}
}

#[test]
fn non_finite_states_and_inputs_are_out_of_domain() {
    let motor = table3();
    let cases: [([f64; 2], [f64; 2], &str); 4] = [
        ([f64::NAN, 0.0], [8.0, 0.0], "armature_current_a"),
        ([0.0, f64::INFINITY], [8.0, 0.0], "shaft_speed_rad_per_s"),
        ([0.0, 0.0], [f64::NEG_INFINITY, 0.0], "voltage_v"),
        ([0.0, 0.0], [8.0, f64::NAN], "load_torque_n_m"),
    ];
    for (x, u, quantity) in cases {
        let is_named =
            |e: EvalError| matches!(e, EvalError::OutOfDomain { quantity: q, .. } if q == quantity);
        let mut d = [0.0; 2];
        let mut y = [0.0; 3];
        assert!(is_named(
            motor.eval_derivatives(0.0, &x, &u, &mut d).unwrap_err()
        ));
        assert!(is_named(
            motor.eval_outputs(0.0, &x, &u, &mut y).unwrap_err()
        ));
        assert!(is_named(
            motor.jacobian(0.0, &x, &u, &mut Sink).unwrap_err()
        ));
        assert!(is_named(
            motor.power_flows(0.0, &x, &u, &mut [0.0; 3]).unwrap_err()
        ));
    }
    assert!(motor.losses_at(&[f64::NAN, 1.0]).is_err());
    // Huge but finite states are fine and finite.
    let mut d = [0.0; 2];
    motor
        .eval_derivatives(0.0, &[1e6, -1e6], &[1e3, 1e3], &mut d)
        .unwrap();
    assert!(d.iter().all(|v| v.is_finite()));
}

/// Sets one field of the motor parameters.
type Setter = fn(&mut dc_motor::DcMotorParams, f64);

/// Issue 19: numbers no DC motor has are refused by name, with the physical range printed
/// readably (no 309-digit limits); the Table 3 motor stays valid.
#[test]
fn values_outside_the_physical_range_of_a_dc_motor_are_named() {
    let cases: [(&str, Setter, f64); 5] = [
        (
            "armature_resistance_ohm",
            |p, v| p.armature_resistance_ohm = v,
            1e300,
        ),
        (
            "armature_inductance_h",
            |p, v| p.armature_inductance_h = v,
            1e-300,
        ),
        ("rotor_inertia_kg_m2", |p, v| p.rotor_inertia_kg_m2 = v, 1e6),
        (
            "coulomb_friction_torque_n_m",
            |p, v| p.coulomb_friction_torque_n_m = v,
            1e9,
        ),
        (
            "friction_regularisation_speed_rad_per_s",
            |p, v| p.friction_regularisation_speed_rad_per_s = v,
            1e-300,
        ),
    ];
    for (name, set, value) in cases {
        let mut p = table3_params();
        set(&mut p, value);
        let err = DcMotor::new(p).unwrap_err();
        assert!(err.to_string().len() < 200, "{err}");
        assert_eq!(out_of_range_name(err), name);
    }
    let mut p = table3_params();
    p.torque_constant_n_m_per_a = 1e3;
    p.back_emf_constant_v_s_per_rad = 1e3;
    assert_eq!(
        out_of_range_name(DcMotor::new(p).unwrap_err()),
        "torque_constant_n_m_per_a"
    );
    assert!(DcMotor::new(table3_params()).is_ok());
}
