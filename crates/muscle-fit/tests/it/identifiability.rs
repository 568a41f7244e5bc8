//! Data that cannot separate parameters give a named error listing them.

use fam_model::{Fam, ForceLawParams, FrictionParams};
use muscle_fit::{DEFAULT_FRICTION, FitError, FitOptions, FitParam, SyntheticPlan, fit, synthetic};

fn options(names: &str) -> FitOptions {
    FitOptions {
        parameters: FitParam::parse_list(names).unwrap(),
        contact_surface: None,
    }
}

fn plan(strain_fraction: f64, rates: Vec<f64>) -> SyntheticPlan {
    SyntheticPlan {
        pressures_pa: vec![150e3, 300e3, 450e3],
        points_per_pressure: 8,
        strain_fraction,
        rates_m_per_s: rates,
        force_noise_sd_n: 0.2,
        seed: 3,
    }
}

#[test]
fn bladder_modulus_and_thickness_enter_only_as_a_product() {
    let truth = crate::params_of(crate::CH3_T1MM);
    let data = synthetic(&Fam::new(truth.clone()).unwrap(), &plan(0.9, vec![])).unwrap();
    let e = fit(&truth, &data, &options("modulus,thickness,prestrain")).unwrap_err();
    assert_eq!(
        e,
        FitError::NotIdentifiable {
            groups: vec![vec!["modulus", "thickness"]]
        }
    );
    assert!(
        e.to_string().contains(
            "`modulus` and `thickness`: the fitted model depends on them only in a combination"
        ),
        "{e}"
    );
}

#[test]
fn blocked_force_data_alone_cannot_give_the_strain_correction() {
    let truth = crate::params_of(crate::TABLE3);
    let data = synthetic(&Fam::new(truth.clone()).unwrap(), &plan(0.0, vec![])).unwrap();
    let e = fit(&truth, &data, &options("gamma_f,k_eps")).unwrap_err();
    assert_eq!(
        e,
        FitError::NotIdentifiable {
            groups: vec![vec!["k_eps"]]
        }
    );
    // One parameter alone is not "separated" from anything: the model does not see it.
    let text = e.to_string();
    assert!(
        text.contains("`k_eps`: the fitted model does not change with it over these rows")
            && !text.contains("combination"),
        "{text}"
    );
}

#[test]
fn one_sliding_speed_cannot_give_three_friction_constants() {
    let mut truth = crate::params_of(crate::TABLE3);
    truth.friction = Some(FrictionParams {
        static_coefficient: 0.02,
        kinetic_coefficient: 0.008,
        stribeck_velocity_m_per_s: 0.02,
        ..DEFAULT_FRICTION
    });
    let data = synthetic(
        &Fam::new(truth.clone()).unwrap(),
        &plan(0.9, vec![0.01, -0.01]),
    )
    .unwrap();
    let e = fit(&truth, &data, &options("f_s,f_k,x_dot_s")).unwrap_err();
    let FitError::NotIdentifiable { groups } = &e else {
        panic!("{e}");
    };
    // f(ẋ) is seen at one speed only: one number for three constants, two null directions.
    let named: std::collections::BTreeSet<&str> = groups.iter().flatten().copied().collect();
    assert_eq!(
        named,
        ["f_k", "f_s", "x_dot_s"].into_iter().collect(),
        "{e}"
    );
}

#[test]
fn parameters_of_another_force_law_or_without_rates_are_refused() {
    let bladder = crate::params_of(crate::CH3_T1MM);
    let data = synthetic(&Fam::new(bladder.clone()).unwrap(), &plan(0.9, vec![])).unwrap();
    let e = fit(&bladder, &data, &options("gamma_f")).unwrap_err();
    assert!(
        matches!(
            e,
            FitError::NotInForceLaw {
                parameter: "gamma_f",
                ..
            }
        ),
        "{e}"
    );
    let e = fit(&bladder, &data, &options("f_s")).unwrap_err();
    assert_eq!(e, FitError::NeedsRate { parameter: "f_s" });
    let mut corrected = crate::params_of(crate::TABLE3);
    corrected.force_law = ForceLawParams::Ideal;
    let e = fit(&corrected, &data, &options("modulus")).unwrap_err();
    assert!(
        matches!(e, FitError::NotInForceLaw { kind: "ideal", .. }),
        "{e}"
    );
    assert!(matches!(
        FitParam::parse_list("gamma_f,gamma_f"),
        Err(FitError::RepeatedParameter { name: "gamma_f" })
    ));
    assert!(matches!(
        FitParam::parse_list(""),
        Err(FitError::NoParameters)
    ));
    let e = FitParam::parse_list("gamma").unwrap_err();
    assert!(e.to_string().contains("`k_eps`"), "{e}");
}
