//! Criterion benchmark of the speed criterion, the built-in kind against the system
//! file of the same system: the continuous supply run (2 s, 1001 samples, rtol 1e-6; the
//! `supply` kind and data/scenarios/systems/supply_continuous.toml) and the Ch. IV case (SEMU,
//! continuous pump, 0.25 Hz, 18 mm, mg/F_bl = 0.24: 20 s, 2001 samples, rtol 1e-6; the
//! `tracking` kind with the case's parameters and
//! data/scenarios/systems/tracking_semu_continuous.toml). Timings are recorded by hand (the
//! ratio in the report), never asserted.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

// The tests' file reader (its TOML-text helper is unused here).
#[allow(dead_code)]
#[path = "../tests/it/files.rs"]
mod files;

use std::hint::black_box;

use coupled_sim::supply::SupplyModel;
use coupled_sim::tracking::{Actuator, PumpOperation, TrackingCase, TrackingModel};
use coupled_sim::{Model, RunSettings};
use criterion::{Criterion, criterion_group, criterion_main};
use systems::SystemModel;

fn settings() -> RunSettings {
    RunSettings {
        t_end_s: 2.0,
        output_times_s: (0..=1000).map(|k| f64::from(k) * 0.002).collect(),
        rtol: 1e-6,
    }
}

fn bench_supply(c: &mut Criterion) {
    let dir = files::data_dir().join("scenarios");
    let (_, _, builtin) = files::scenario(&dir.join("supply_continuous.toml"));
    let (_, _, system) = files::scenario(&dir.join("systems/supply_continuous.toml"));
    let builtin = SupplyModel::build(&serde_json::from_value(builtin).unwrap()).unwrap();
    let system = SystemModel::build(&serde_json::from_value(system).unwrap()).unwrap();
    let s = settings();
    let mut group = c.benchmark_group("supply_run");
    group.sample_size(20);
    group.bench_function("builtin_kind", |b| {
        b.iter(|| black_box(builtin.simulate(black_box(&s)).unwrap()))
    });
    group.bench_function("system_file", |b| {
        b.iter(|| black_box(system.simulate(black_box(&s)).unwrap()))
    });
    group.finish();
}

/// The `params` of a parameter file in data/params/.
fn param_file(name: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(files::data_dir().join("params").join(name)).unwrap();
    serde_json::from_str::<serde_json::Value>(&text).unwrap()["params"].clone()
}

fn bench_tracking(c: &mut Criterion) {
    let case: TrackingCase = serde_json::from_value(param_file("ch4_tracking.json")).unwrap();
    let params = case
        .params(
            &serde_json::from_value(param_file("table3_motor.json")).unwrap(),
            &serde_json::from_value(param_file("ch4_supply.json")).unwrap(),
            &serde_json::from_value(param_file("ch4_avr_bundle.json")).unwrap(),
            Actuator::Semu,
            PumpOperation::Continuous,
            case.nominal_load_ratio,
        )
        .unwrap();
    let builtin = TrackingModel::build(&params).unwrap();
    let dir = files::data_dir().join("scenarios/systems");
    let (_, _, system) = files::scenario(&dir.join("tracking_semu_continuous.toml"));
    let system = SystemModel::build(&serde_json::from_value(system).unwrap()).unwrap();
    let s = RunSettings {
        t_end_s: 20.0,
        output_times_s: (0..=2000).map(|k| f64::from(k) * 0.01).collect(),
        rtol: 1e-6,
    };
    let mut group = c.benchmark_group("ch4_semu_continuous_run");
    group.sample_size(20);
    group.bench_function("builtin_kind", |b| {
        b.iter(|| black_box(builtin.simulate(black_box(&s)).unwrap()))
    });
    group.bench_function("system_file", |b| {
        b.iter(|| black_box(system.simulate(black_box(&s)).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, bench_supply, bench_tracking);
criterion_main!(benches);
