//! Synthetic data from known parameters plus Gaussian noise are recovered within their
//! standard errors, over several seeds.
//!
//! Tolerance: for independent Gaussian noise and a model that is near-linear over a few
//! standard errors, each standardised error `z = (estimate − truth) / s.e.` is close to
//! standard normal, so a correct fit exceeds |z| = 3.5 in 0.05 % of cases; with fixed seeds the
//! test is deterministic. That bound alone would also pass with standard errors that are too
//! large, so the sum of `z²` over all seeds and parameters, a χ² variable with as many degrees
//! of freedom as terms, must also lie between its 0.1 % and 99.9 % quantiles: too small if the
//! standard errors were overestimated, too large if underestimated.

use fam_model::{ContactSurface, Fam, FamParams, ForceLawParams, FrictionParams};
use muscle_fit::{DEFAULT_FRICTION, FitOptions, FitParam, SyntheticPlan, fit, synthetic};

/// `(0.1 %, 99.9 %)` quantiles of χ² with `k` degrees of freedom, for the `k` used here.
fn chi2_bounds(k: usize) -> (f64, f64) {
    match k {
        16 => (3.942, 39.25),
        20 => (5.921, 45.31),
        25 => (8.649, 52.62),
        _ => panic!("no quantiles tabulated for {k}"),
    }
}

/// Fits `names` of `start` to data from `truth` on `plan` for each seed; returns every z.
fn standardised_errors(
    truth: &FamParams,
    start: &FamParams,
    names: &str,
    plan: &SyntheticPlan,
    seeds: std::ops::RangeInclusive<u64>,
) -> Vec<f64> {
    let fam = Fam::new(truth.clone()).unwrap();
    let parameters = FitParam::parse_list(names).unwrap();
    let options = FitOptions {
        parameters: parameters.clone(),
        contact_surface: None,
    };
    let mut zs = Vec::new();
    for seed in seeds {
        let data = synthetic(
            &fam,
            &SyntheticPlan {
                seed,
                ..plan.clone()
            },
        )
        .unwrap();
        let result = fit(start, &data, &options).unwrap();
        // The noise estimate s is the planned noise within its own sampling spread.
        let ratio = result.residual_sd_n / plan.force_noise_sd_n;
        assert!((0.8..1.2).contains(&ratio), "seed {seed}: s / sd = {ratio}");
        for (p, e) in parameters.iter().zip(&result.estimates) {
            let truth_value = p.get(truth).unwrap();
            let z = (e.value - truth_value) / e.standard_error;
            assert!(
                z.abs() < 3.5,
                "seed {seed}: {} = {} ± {} vs truth {truth_value} (z = {z})",
                e.name,
                e.value,
                e.standard_error
            );
            zs.push(z);
        }
    }
    let sum: f64 = zs.iter().map(|z| z * z).sum();
    let (lo, hi) = chi2_bounds(zs.len());
    assert!(
        (lo..hi).contains(&sum),
        "sum of z² = {sum} over {} terms",
        zs.len()
    );
    zs
}

fn static_plan(pressures_kpa: &[f64], noise: f64) -> SyntheticPlan {
    SyntheticPlan {
        pressures_pa: pressures_kpa.iter().map(|p| p * 1e3).collect(),
        points_per_pressure: 15,
        strain_fraction: 0.9,
        rates_m_per_s: vec![],
        force_noise_sd_n: noise,
        seed: 0,
    }
}

#[test]
fn correction_factors_are_recovered_from_an_ideal_start() {
    let truth = crate::params_of(crate::TABLE3);
    let mut start = truth.clone();
    start.force_law = ForceLawParams::Ideal;
    let plan = static_plan(&[150.0, 300.0, 450.0, 600.0], 0.3);
    standardised_errors(&truth, &start, "gamma_f,k_eps", &plan, 1..=8);
}

/// A muscle with Stribeck friction (static above kinetic) measured while contracting and
/// extending at four speeds that span its Stribeck velocity.
fn friction_truth(surface: ContactSurface) -> FamParams {
    let mut truth = crate::params_of(crate::TABLE3);
    truth.friction = Some(FrictionParams {
        static_coefficient: 0.02,
        kinetic_coefficient: 0.008,
        stribeck_velocity_m_per_s: 0.02,
        contact_ratio: 1.0,
        contact_surface: surface,
        sign_smoothing_velocity_m_per_s: 1e-4,
    });
    truth
}

#[test]
fn friction_and_corrections_are_recovered_together_for_both_contact_surfaces() {
    for surface in [ContactSurface::FibreCrossing, ContactSurface::Lateral] {
        let truth = friction_truth(surface);
        let mut start = truth.clone();
        start.force_law = ForceLawParams::Ideal;
        start.friction = Some(FrictionParams {
            contact_surface: surface,
            ..DEFAULT_FRICTION
        });
        let plan = SyntheticPlan {
            rates_m_per_s: vec![0.003, -0.003, 0.015, -0.015, 0.04, -0.04, 0.1, -0.1],
            ..static_plan(&[200.0, 400.0, 600.0], 0.3)
        };
        standardised_errors(
            &truth,
            &start,
            "gamma_f,k_eps,f_s,f_k,x_dot_s",
            &plan,
            1..=5,
        );
    }
}

#[test]
fn bladder_modulus_and_prestrain_are_recovered() {
    let truth = crate::params_of(crate::CH3_T1MM);
    let mut start = truth.clone();
    if let ForceLawParams::ElasticBladder(b) = &mut start.force_law {
        b.youngs_modulus_pa = 0.8e6;
        b.hoop_prestrain = 0.05;
    }
    let plan = static_plan(&[150.0, 250.0, 350.0, 450.0], 0.5);
    standardised_errors(&truth, &start, "modulus,prestrain", &plan, 1..=10);
}
