//! Errors name the offending field or explain why no solution exists.

use crate::{SOURCE_PA, bundle_of, ch3_bundle, ch3_muscle, muscle};
use fam_model::{FamParams, ForceLawParams, GeometryParams};
use recruitment::{
    Bundle, BundleParams, LagModel, RecruitmentError, ResistiveParams, UnitParams, size_semu,
};
use sim_core::{EvalError, ParamError};

fn unit(name: &str, count: u32, muscle: FamParams) -> UnitParams {
    UnitParams {
        name: name.into(),
        muscle_count: count,
        muscle,
    }
}

#[test]
fn invalid_bundles_are_rejected_by_name() {
    let empty = Bundle::new(BundleParams {
        units: vec![],
        lag_model: LagModel::SlackBraid,
        resistive_force: None,
    });
    assert!(matches!(
        empty,
        Err(ParamError::Inconsistent { name: "units", .. })
    ));

    let twice = Bundle::new(BundleParams {
        units: vec![
            unit("a", 1, ch3_muscle(5e-4)),
            unit("a", 1, ch3_muscle(3e-3)),
        ],
        lag_model: LagModel::SlackBraid,
        resistive_force: None,
    });
    assert!(matches!(
        twice,
        Err(ParamError::Inconsistent { name: "name", .. })
    ));

    let zero = Bundle::new(BundleParams {
        units: vec![unit("a", 0, ch3_muscle(5e-4))],
        lag_model: LagModel::SlackBraid,
        resistive_force: None,
    });
    assert!(matches!(
        zero,
        Err(ParamError::OutOfRange {
            name: "muscle_count",
            ..
        })
    ));

    let ideal = FamParams {
        geometry: GeometryParams {
            initial_length_m: 0.1,
            initial_braid_radius_m: 0.006,
            initial_braid_angle_rad: 0.4,
        },
        force_law: ForceLawParams::Ideal,
        friction: None,
    };
    let not_elastic = Bundle::new(BundleParams {
        units: vec![unit("a", 1, ideal)],
        lag_model: LagModel::SlackBraid,
        resistive_force: None,
    });
    assert!(matches!(
        not_elastic,
        Err(ParamError::Inconsistent {
            name: "force_law",
            ..
        })
    ));

    let lengths = Bundle::new(BundleParams {
        units: vec![
            unit("a", 1, ch3_muscle(5e-4)),
            unit("b", 1, muscle(0.12, 0.006, 25.0, 3e-3, 1.5e6, 0.15)),
        ],
        lag_model: LagModel::SlackBraid,
        resistive_force: None,
    });
    assert!(matches!(
        lengths,
        Err(ParamError::Inconsistent {
            name: "initial_length_m",
            ..
        })
    ));

    let resistive = Bundle::new(BundleParams {
        units: vec![unit("a", 1, ch3_muscle(5e-4))],
        lag_model: LagModel::SlackBraid,
        resistive_force: Some(ResistiveParams {
            stiffness_n: -1.0,
            buckling_force_n: 1.0,
        }),
    });
    assert!(matches!(
        resistive,
        Err(ParamError::OutOfRange {
            name: "stiffness_n",
            ..
        })
    ));
}

#[test]
fn unknown_fields_in_a_bundle_file_are_rejected() {
    let json = r#"{"source": "t", "params": {"units": [], "lag_model": "slack_braid", "lag": 1}}"#;
    let err = Bundle::from_json(json).unwrap_err();
    assert!(err.to_string().contains("lag"), "{err}");
}

#[test]
fn out_of_domain_evaluations_are_errors_not_nan() {
    let b = ch3_bundle();
    assert!(matches!(
        b.evaluate_pvr(-0.01, 1e5),
        Err(EvalError::OutOfDomain { .. })
    ));
    assert!(matches!(
        b.evaluate_pvr(0.1, -1.0),
        Err(EvalError::OutOfDomain { .. })
    ));
    assert!(matches!(
        b.evaluate_pvr(0.1, f64::NAN),
        Err(EvalError::OutOfDomain { .. })
    ));
}

#[test]
fn impossible_solves_report_no_solution() {
    let b = ch3_bundle();
    let all = b.all_recruited();
    // Below every threshold the bundle does not contract.
    assert!(matches!(
        b.free_strain(&all, 10e3),
        Err(EvalError::NoSolution { .. })
    ));
    // A load above the blocked force at the source pressure cannot be held.
    let f_bl = b.blocked_force_n(&all, SOURCE_PA).unwrap();
    let err = b.required_pressure_pa(0.0, 1.01 * f_bl, &all, SOURCE_PA);
    assert!(matches!(err, Err(EvalError::NoSolution { .. })), "{err:?}");
    assert!(matches!(
        b.required_pressure_pa(0.0, -1.0, &all, SOURCE_PA),
        Err(EvalError::NoSolution { .. })
    ));
}

#[test]
fn semu_sizing_fails_with_a_reason_when_no_muscle_matches() {
    // A bundle of thin-walled muscles at a low braid angle has a large free strain; a SEMU
    // forced to carry a bladder almost as thick as the braid radius cannot reach it.
    let thin = bundle_of(
        vec![("a", 1, muscle(0.1, 0.006, 12.0, 2e-4, 1.5e6, 0.15))],
        LagModel::SlackBraid,
    );
    let thick_template = muscle(0.1, 0.006, 12.0, 5.5e-3, 1.5e6, 0.15);
    let err = size_semu(&thin, &thick_template, SOURCE_PA).unwrap_err();
    let RecruitmentError::NoEquivalentMuscle { reason, .. } = &err else {
        panic!("wrong error {err:?}");
    };
    assert!(!reason.is_empty());
    assert!(
        err.to_string().contains("no single equivalent motor unit"),
        "{err}"
    );
}

#[test]
fn an_empty_mission_is_an_error_not_nan() {
    let b = ch3_bundle();
    let settings = recruitment::MissionSettings {
        source_pressure_pa: SOURCE_PA,
        cycle_period_s: 2.0,
        samples_per_cycle: 40,
    };
    let err = b.inverse_dynamics(&b.all_recruited(), &[], &settings);
    assert!(
        matches!(
            err,
            Err(EvalError::OutOfDomain {
                quantity: "number_of_cycles",
                ..
            })
        ),
        "{err:?}"
    );
}

/// Mission settings out of range are named, not clamped: one sample per cycle was silently
/// raised to two before, and a zero source pressure ran.
#[test]
fn bad_mission_settings_are_named() {
    let b = ch3_bundle();
    let cycles = [recruitment::Cycle {
        load_n: 10.0,
        stroke_m: 0.005,
    }];
    let good = recruitment::MissionSettings {
        source_pressure_pa: SOURCE_PA,
        cycle_period_s: 2.0,
        samples_per_cycle: 40,
    };
    let quantity = |settings| match b.inverse_dynamics(&b.all_recruited(), &cycles, &settings) {
        Err(EvalError::OutOfDomain { quantity, .. }) => quantity,
        other => panic!("expected a named domain error, got {other:?}"),
    };
    let one_sample = recruitment::MissionSettings {
        samples_per_cycle: 1,
        ..good
    };
    assert_eq!(quantity(one_sample), "samples_per_cycle");
    let no_source = recruitment::MissionSettings {
        source_pressure_pa: 0.0,
        ..good
    };
    assert_eq!(quantity(no_source), "source_pressure_pa");
    assert!(
        b.inverse_dynamics(&b.all_recruited(), &cycles, &good)
            .is_ok()
    );
}

/// One pressure per motor unit: a caller that passes another number gets an error naming the
/// count, not a panic (the Chapter III bundle has three units).
#[test]
fn a_wrong_number_of_pressures_is_an_error_not_a_panic() {
    let b = ch3_bundle();
    let n = b.units().len();
    for count in [0, n - 1, n + 1] {
        let result = b.evaluate(0.05, &vec![SOURCE_PA; count]);
        assert!(
            matches!(
                result,
                Err(EvalError::OutOfDomain { quantity: "pressure_count", value, .. })
                    if value == count as f64
            ),
            "{count} pressures: {result:?}"
        );
    }
    let too_short = recruitment::RecruitmentState::new(vec![true; n - 1]);
    assert!(b.evaluate_state(0.05, &too_short, SOURCE_PA).is_err());
    assert!(!too_short.is_recruited(n + 5));
}

/// Issue 19: a unit of a million muscles, a resistive force of 1e300 N or a source pressure of
/// 1 TPa is refused by name.
#[test]
fn values_outside_the_physical_range_of_a_bundle_are_named() {
    let many = Bundle::new(BundleParams {
        units: vec![unit("a", 1_000_000, ch3_muscle(5e-4))],
        lag_model: LagModel::SlackBraid,
        resistive_force: None,
    });
    assert!(matches!(
        many,
        Err(ParamError::OutOfRange {
            name: "muscle_count",
            ..
        })
    ));
    let huge = Bundle::new(BundleParams {
        units: vec![unit("a", 1, ch3_muscle(5e-4))],
        lag_model: LagModel::SlackBraid,
        resistive_force: Some(ResistiveParams {
            stiffness_n: 1.0,
            buckling_force_n: 1e300,
        }),
    });
    assert!(matches!(
        huge,
        Err(ParamError::OutOfRange {
            name: "buckling_force_n",
            ..
        })
    ));
    let bundle = ch3_bundle();
    assert!(matches!(
        recruitment::efficiency_map(&bundle, &[1.0], &[1e-3], 1e12),
        Err(RecruitmentError::Param(ParamError::OutOfRange {
            name: "source_pressure_pa",
            ..
        }))
    ));
}
