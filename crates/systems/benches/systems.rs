//! Criterion benchmark of the speed criterion: the continuous supply run (2 s, 1001
//! samples, rtol 1e-6) as the built-in `supply` kind and as the system file
//! data/scenarios/systems/supply_continuous.toml. Timings are recorded by hand (the ratio in
//! the report), never asserted.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

// The tests' file reader (its TOML-text helper is unused here).
#[allow(dead_code)]
#[path = "../tests/it/files.rs"]
mod files;

use std::hint::black_box;

use coupled_sim::supply::SupplyModel;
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

criterion_group!(benches, bench_supply);
criterion_main!(benches);
