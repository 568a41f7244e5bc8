//! Bad inputs give named errors and never panic or produce NaN.

use crate::{deg, geometry, param_file};
use fam_model::{
    BladderParams, CorrectedForce, CorrectionParams, ElasticBladderForce, Fam, FamGeometry,
    ForceLaw, GeometryParams, IdealForce, QuasiStaticActuator, StrainEnergyKind,
};
use sim_core::{EvalError, ParamError};

fn out_of_range_name(err: &ParamError) -> &'static str {
    match err {
        ParamError::OutOfRange { name, .. } | ParamError::Inconsistent { name, .. } => name,
        ParamError::Parse { .. } => "<parse>",
    }
}

#[test]
fn negative_radius_is_named() {
    let err = FamGeometry::new(GeometryParams {
        initial_length_m: 0.1,
        initial_braid_radius_m: -3e-3,
        initial_braid_angle_rad: deg(30.0),
    })
    .unwrap_err();
    assert_eq!(out_of_range_name(&err), "initial_braid_radius_m");
    assert!(err.to_string().contains("-0.003"), "{err}");
}

#[test]
fn braid_angle_of_60_degrees_is_rejected_with_the_contraction_limit() {
    let err = FamGeometry::new(GeometryParams {
        initial_length_m: 0.1,
        initial_braid_radius_m: 3e-3,
        initial_braid_angle_rad: deg(60.0),
    })
    .unwrap_err();
    assert_eq!(out_of_range_name(&err), "initial_braid_angle_rad");
    // The message gives the allowed range, whose upper end is atan(√2).
    assert!(err.to_string().contains("0.9553166"), "{err}");
}

#[test]
fn nan_pressure_and_out_of_domain_strain_are_eval_errors() {
    let law = IdealForce::new(geometry(0.1, 3e-3, 30.0));
    let nan = law.force_n(0.1, f64::NAN).unwrap_err();
    assert!(matches!(
        nan,
        EvalError::OutOfDomain {
            quantity: "gauge_pressure_pa",
            ..
        }
    ));
    assert!(law.force_n(0.1, -1.0).is_err());
    for strain in [1.0, 1.5, -0.2, f64::NAN, f64::INFINITY] {
        let err = law.force_n(strain, 1e5).unwrap_err();
        assert!(
            matches!(
                err,
                EvalError::OutOfDomain {
                    quantity: "strain",
                    ..
                }
            ),
            "{strain}"
        );
    }
    let act = QuasiStaticActuator::new(&law, None);
    assert!(act.efficiency(0.1, 0.0).is_err());
    assert!(act.free_strain(f64::NAN).is_err());
}

/// A force law above the virtual-work bound (here `γ_F = 1.1`, or `k_ε = 0.8`: the muscle would
/// give more work than `P dV`) has no efficiency in [0, 1]; it is refused, naming the value it
/// would have had, and a law just below the bound still gives one.
#[test]
fn a_force_above_the_virtual_work_law_has_no_efficiency() {
    let g = geometry(0.165, 3.225e-3, 30.0);
    let corrected = |force_correction, strain_correction| {
        CorrectedForce::new(
            g,
            CorrectionParams {
                force_correction,
                strain_correction,
            },
        )
        .unwrap()
    };
    for (gamma, k, strain) in [(1.1, 1.0, 0.0), (1.1, 1.0, 0.1), (1.0, 0.8, 0.1)] {
        let law = corrected(gamma, k);
        let err = QuasiStaticActuator::new(&law, None)
            .efficiency(strain, 689e3)
            .unwrap_err();
        match err {
            EvalError::OutOfDomain {
                quantity, value, ..
            } => {
                assert!(quantity.starts_with("efficiency"), "{quantity}");
                assert!(value > 1.0, "{value}");
            }
            other => panic!("{other}"),
        }
    }
    let below = corrected(0.999, 1.0);
    let eta = QuasiStaticActuator::new(&below, None)
        .efficiency(0.1, 689e3)
        .unwrap();
    assert!((eta - 0.999).abs() < 1e-12, "{eta}");
}

#[test]
fn unknown_json_field_is_named() {
    let json =
        param_file("table3_fam.json").replace("\"initial_length_m\"", "\"initial_length_mm\"");
    let err = Fam::from_json(&json).unwrap_err();
    assert!(matches!(err, ParamError::Parse { .. }));
    assert!(err.to_string().contains("initial_length_mm"), "{err}");
    let unknown_kind = param_file("table3_fam.json").replace("\"corrected\"", "\"magic\"");
    assert!(
        Fam::from_json(&unknown_kind)
            .unwrap_err()
            .to_string()
            .contains("magic")
    );
    let extra = param_file("table3_fam.json").replace(
        "\"strain_correction\"",
        "\"extra\": 1, \"strain_correction\"",
    );
    assert!(
        Fam::from_json(&extra)
            .unwrap_err()
            .to_string()
            .contains("extra")
    );
}

#[test]
fn bladder_parameters_are_validated() {
    let g = geometry(0.1, 6e-3, 25.0);
    let bladder = |t: f64, delta: f64, nu: f64, kind| BladderParams {
        thickness_m: t,
        youngs_modulus_pa: 1.5e6,
        poisson_ratio: nu,
        hoop_prestrain: delta,
        strain_energy: kind,
    };
    let build = |b: BladderParams| -> Result<ElasticBladderForce, ParamError> {
        ElasticBladderForce::new(g, b.material()?, b.thickness_m, b.hoop_prestrain)
    };
    let name = |b| out_of_range_name(&build(b).unwrap_err());
    assert_eq!(
        name(bladder(6e-3, 0.1, 0.5, StrainEnergyKind::Hookean)),
        "thickness_m"
    );
    assert_eq!(
        name(bladder(1e-3, -0.1, 0.5, StrainEnergyKind::Hookean)),
        "hoop_prestrain"
    );
    assert_eq!(
        name(bladder(1e-3, 0.1, 0.7, StrainEnergyKind::Hookean)),
        "poisson_ratio"
    );
    assert_eq!(
        name(bladder(1e-3, 0.1, 0.4, StrainEnergyKind::NeoHookean)),
        "poisson_ratio"
    );
    let law = build(bladder(1e-3, 0.1, 0.5, StrainEnergyKind::Hookean)).unwrap();
    // Beyond the ideal free strain no pressure holds the muscle: a domain error, not NaN.
    assert!(law.lag_pressure_pa(0.5).is_err());
    assert!(law.lag_pressure_pa(f64::NAN).is_err());
}

#[test]
fn below_threshold_there_is_no_free_strain() {
    let fam = Fam::from_json(&param_file("ch3_fam_t3mm.json")).unwrap();
    let p_th = fam.threshold_pressure_pa();
    let err = QuasiStaticActuator::new(fam.force_law(), None)
        .free_strain(0.5 * p_th)
        .unwrap_err();
    assert!(
        matches!(
            err,
            EvalError::NoSolution {
                quantity: "free_strain",
                ..
            }
        ),
        "{err}"
    );
}

/// Issue 19: a braid radius of 1e300 m (which wrote `inf` into `famsim muscle`'s CSV) and
/// other sizes no muscle has are refused by name, the limit printed readably.
#[test]
fn sizes_outside_the_physical_range_of_a_muscle_are_named() {
    for (radius, length) in [(1e300, 0.1), (1e-300, 0.1), (3e-3, 1e3), (3e-3, 1e-9)] {
        let err = FamGeometry::new(GeometryParams {
            initial_length_m: length,
            initial_braid_radius_m: radius,
            initial_braid_angle_rad: deg(30.0),
        })
        .unwrap_err();
        let expected = if (1e-6..=10.0).contains(&length) {
            "initial_braid_radius_m"
        } else {
            "initial_length_m"
        };
        assert_eq!(out_of_range_name(&err), expected);
        assert!(err.to_string().ends_with("[1e-6, 10]"), "{err}");
    }
    assert!(
        FamGeometry::new(GeometryParams {
            initial_length_m: 0.1,
            initial_braid_radius_m: 3e-3,
            initial_braid_angle_rad: deg(30.0),
        })
        .is_ok()
    );
}
