//! Criterion benchmarks of whole fits: the example table's two correction factors, and five
//! parameters (corrections and friction) from 960 rows with contraction rates.
#![allow(clippy::unwrap_used, missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use fam_model::{Fam, FamParams, ForceLawParams, FrictionParams};
use muscle_fit::{
    DEFAULT_FRICTION, FitOptions, FitParam, Measurements, SyntheticPlan, fit, synthetic,
};
use std::hint::black_box;

fn table3() -> FamParams {
    let path = format!(
        "{}/../../data/params/table3_fam.json",
        env!("CARGO_MANIFEST_DIR")
    );
    sim_core::ParamFile::<FamParams>::from_json(&std::fs::read_to_string(path).unwrap())
        .unwrap()
        .params
}

fn options(names: &str) -> FitOptions {
    FitOptions {
        parameters: FitParam::parse_list(names).unwrap(),
        contact_surface: None,
    }
}

fn benches(c: &mut Criterion) {
    let start = table3();
    let csv = std::fs::read_to_string(format!(
        "{}/../../data/measurements/table3_fam_synthetic.csv",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let geometry = *Fam::new(start.clone()).unwrap().geometry();
    let example = Measurements::from_csv(&csv, &geometry).unwrap();
    let two = options("gamma_f,k_eps");
    c.bench_function("fit/example_gamma_k", |b| {
        b.iter(|| fit(black_box(&start), &example, &two).unwrap())
    });
    let mut truth = start.clone();
    truth.friction = Some(FrictionParams {
        static_coefficient: 0.02,
        kinetic_coefficient: 0.008,
        stribeck_velocity_m_per_s: 0.02,
        ..DEFAULT_FRICTION
    });
    let plan = SyntheticPlan {
        pressures_pa: vec![200e3, 400e3, 600e3],
        points_per_pressure: 40,
        strain_fraction: 0.9,
        rates_m_per_s: vec![0.003, -0.003, 0.015, -0.015, 0.04, -0.04, 0.1, -0.1],
        force_noise_sd_n: 0.3,
        seed: 1,
    };
    let data = synthetic(&Fam::new(truth.clone()).unwrap(), &plan).unwrap();
    let mut friction_start = truth;
    friction_start.force_law = ForceLawParams::Ideal;
    friction_start.friction = Some(DEFAULT_FRICTION);
    let five = options("gamma_f,k_eps,f_s,f_k,x_dot_s");
    c.bench_function("fit/friction_960_rows", |b| {
        b.iter(|| fit(black_box(&friction_start), &data, &five).unwrap())
    });
}

criterion_group!(group, benches);
criterion_main!(group);
