//! `famsim fit` through the binary: the example table gives back the Table 3 factors with
//! standard errors in a parameter file `famsim muscle` reads; bad tables exit with status 2
//! naming the column or line and write nothing; data that cannot separate the parameters exit
//! with status 3 naming them.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::{Path, PathBuf};

use common::{famsim, json, path, rejects, root, scratch, stderr};

fn example() -> PathBuf {
    root().join("data/measurements/table3_fam_synthetic.csv")
}

fn table3() -> PathBuf {
    root().join("data/params/table3_fam.json")
}

/// A CSV file `name` in `dir` with `text`.
fn table(dir: &Path, name: &str, text: &str) -> PathBuf {
    let file = dir.join(name);
    std::fs::write(&file, text).unwrap();
    file
}

#[test]
fn the_example_table_gives_back_the_table3_factors() {
    let dir = scratch("fit-example");
    let out = dir.join("out");
    let r = famsim(&[
        "fit",
        path(&example()),
        "--params",
        path(&table3()),
        "--fit",
        "gamma_f,k_eps",
        "--out",
        path(&out),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    for f in [
        "fit.json",
        "fit.txt",
        "fitted_params.json",
        "residuals.csv",
        "residuals.svg",
        ".famsim-output",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let report = json(&out.join("fit.json"));
    // The table was made from gamma_F = 0.97, k_eps = 1.57 with 0.3 N noise: each estimate
    // lies within 3.5 standard errors of its truth (see muscle-fit's recovery tests).
    for (i, truth) in [0.97, 1.57].into_iter().enumerate() {
        let e = &report["fit"]["estimates"][i];
        let (value, se) = (
            e["value"].as_f64().unwrap(),
            e["standard_error"].as_f64().unwrap(),
        );
        assert!(se > 0.0 && (value - truth).abs() < 3.5 * se, "{e}");
    }
    let sd = report["fit"]["residual_sd_n"].as_f64().unwrap();
    assert!((0.8 * 0.3..1.2 * 0.3).contains(&sd), "{sd}");
    // The fitted file says what it was fitted to and reads back as a muscle.
    let fitted = json(&out.join("fitted_params.json"));
    let source = fitted["source"].as_str().unwrap();
    assert!(source.contains("table3_fam_synthetic.csv") && source.contains("gamma_f = "));
    assert_eq!(fitted["params"]["force_law"]["kind"], "corrected");
    let muscle_out = dir.join("muscle");
    let r = famsim(&[
        "muscle",
        path(&out.join("fitted_params.json")),
        "--out",
        path(&muscle_out),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    let csv = std::fs::read_to_string(out.join("residuals.csv")).unwrap();
    assert!(csv.starts_with("line[-],gauge_pressure[Pa],strain[-],measured_force[N]"));
    assert_eq!(csv.lines().count(), 1 + 65);
}

#[test]
fn bad_tables_are_refused_by_name_and_nothing_is_written() {
    let dir = scratch("fit-bad");
    let out = dir.join("out");
    let cases: [(&str, &str, &[&str]); 6] = [
        (
            "missing.csv",
            "pressure_kpa,contraction\n100,0\n200,0.1\n",
            &["no force column", "`force_n`"],
        ),
        (
            "units.csv",
            "pressure,contraction,force_n\n100,0,10\n200,0.1,12\n",
            &[
                "column `pressure` does not state its unit",
                "`pressure_kpa`",
            ],
        ),
        (
            "nan.csv",
            "pressure_kpa,contraction,force_n\n100,0,10\n200,0.1,NaN\n",
            &["line 3, column `force_n`", "not a finite number"],
        ),
        (
            "single.csv",
            "pressure_kpa,contraction,force_n\n100,0,10\n",
            &["1 data row(s)", "at least 2"],
        ),
        (
            "text.csv",
            "pressure_kpa,contraction,force_n\n100,0,ten\n200,0.1,12\n",
            &["line 2, column `force_n`", "`ten` is not a number"],
        ),
        (
            "length.csv",
            "pressure_kpa,length,force_n\n100,0.165,10\n200,0.15,12\n",
            &["column `length` does not state its unit"],
        ),
    ];
    for (name, text, needles) in cases {
        let file = table(&dir, name, text);
        rejects(
            &[
                "fit",
                path(&file),
                "--params",
                path(&table3()),
                "--fit",
                "gamma_f,k_eps",
                "--out",
                path(&out),
            ],
            &out,
            &[&[name][..], needles].concat(),
        );
    }
    let args = |fit: &'static str| {
        vec![
            "fit".to_owned(),
            path(&example()).to_owned(),
            "--params".to_owned(),
            path(&table3()).to_owned(),
            "--fit".to_owned(),
            fit.to_owned(),
            "--out".to_owned(),
            path(&out).to_owned(),
        ]
    };
    for (fit, needle) in [
        ("gamma", "`gamma` is not a fittable parameter"),
        ("modulus", "belongs to the elastic_bladder force law"),
        ("f_s", "needs the contraction rate"),
    ] {
        let a = args(fit);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        rejects(&a, &out, &[needle]);
    }
}

#[test]
fn data_that_cannot_separate_the_parameters_exit_3_naming_them() {
    let dir = scratch("fit-rank");
    let out = dir.join("out");
    // Blocked forces only (no contraction): nothing depends on k_eps.
    let file = table(
        &dir,
        "blocked.csv",
        "pressure_kpa,contraction,force_n\n100,0,15.9\n300,0,47.4\n500,0,79.3\n689,0,109.1\n",
    );
    let r = famsim(&[
        "fit",
        path(&file),
        "--params",
        path(&table3()),
        "--fit",
        "gamma_f,k_eps",
        "--out",
        path(&out),
    ]);
    let message = stderr(&r);
    assert_eq!(r.status.code(), Some(3), "{message}");
    assert!(
        message.contains("do not determine `k_eps`: the fitted model does not change with it"),
        "{message}"
    );
    assert!(!out.exists());
}

#[test]
fn friction_is_fitted_with_the_contact_surface_asked_for() {
    use fam_model::{ContactSurface, Fam, FrictionParams};
    use muscle_fit::{SyntheticPlan, synthetic};
    let dir = scratch("fit-friction");
    let params_file = table3();
    let text = std::fs::read_to_string(&params_file).unwrap();
    let mut truth = sim_core::ParamFile::<fam_model::FamParams>::from_json(&text)
        .unwrap()
        .params;
    truth.friction = Some(FrictionParams {
        static_coefficient: 0.02,
        kinetic_coefficient: 0.008,
        stribeck_velocity_m_per_s: 0.02,
        contact_ratio: 1.1380859374999999,
        contact_surface: ContactSurface::Lateral,
        sign_smoothing_velocity_m_per_s: 1e-4,
    });
    let plan = SyntheticPlan {
        pressures_pa: vec![200e3, 400e3, 600e3],
        points_per_pressure: 10,
        strain_fraction: 0.9,
        rates_m_per_s: vec![0.003, -0.003, 0.015, -0.015, 0.04, -0.04, 0.1, -0.1],
        force_noise_sd_n: 0.0,
        seed: 1,
    };
    let data = synthetic(&Fam::new(truth).unwrap(), &plan).unwrap();
    let file = table(&dir, "friction.csv", &data.to_csv());
    let out = dir.join("out");
    // Table 3's friction (S-a, f_s = 0.015, f_k = 0.105, x_dot_s = 0.15) is the start.
    let r = famsim(&[
        "fit",
        path(&file),
        "--params",
        path(&params_file),
        "--fit",
        "f_s,f_k,x_dot_s",
        "--contact-surface",
        "lateral",
        "--out",
        path(&out),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    let fitted = json(&out.join("fitted_params.json"));
    let friction = &fitted["params"]["friction"];
    assert_eq!(friction["contact_surface"], "lateral");
    // Noise-free data: the truth to the solver's tolerance.
    for (field, truth) in [
        ("static_coefficient", 0.02),
        ("kinetic_coefficient", 0.008),
        ("stribeck_velocity_m_per_s", 0.02),
    ] {
        let v = friction[field].as_f64().unwrap();
        assert!(((v - truth) / truth).abs() < 1e-6, "{field} = {v}");
    }
}
