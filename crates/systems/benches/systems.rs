//! Criterion benchmark of the speed criterion, the built-in kind against the system
//! file of the same system: the continuous supply run (2 s, 1001 samples, rtol 1e-6; the
//! `supply` kind and data/scenarios/systems/supply_continuous.toml) and the Ch. IV case (SEMU,
//! continuous pump, 0.25 Hz, 18 mm, mg/F_bl = 0.24: 20 s, 2001 samples, rtol 1e-6; the
//! `tracking` kind with the case's parameters and
//! data/scenarios/systems/tracking_semu_continuous.toml). Timings are recorded by hand (the
//! ratio in the report), never asserted. And the scaling case of issue 22: N antagonistic
//! joints on one supply (`tests/it/joints.rs`), one 2 s period at rtol 1e-6 with the default
//! linear solver, N = 1, 4, 16, 64 (the counts and the fitted exponent: `benches/scaling.rs`).
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

// The tests' file reader (some of its helpers are unused here).
#[allow(dead_code)]
#[path = "../tests/it/files.rs"]
mod files;
// The tests of the module are not run here.
#[allow(dead_code)]
#[path = "../tests/it/joints.rs"]
mod joints;

use std::hint::black_box;

use coupled_sim::supply::SupplyModel;
use coupled_sim::tracking::TrackingModel;
use coupled_sim::{Model, RunSettings};
use criterion::{Criterion, criterion_group, criterion_main};
use systems::SystemModel;

/// Times `builtin` and `system` on `settings` in group `name`.
fn compare(
    c: &mut Criterion,
    name: &str,
    builtin: &impl Model,
    system: &SystemModel,
    s: &RunSettings,
) {
    let mut group = c.benchmark_group(name);
    group.sample_size(20);
    group.bench_function("builtin_kind", |b| {
        b.iter(|| black_box(builtin.simulate(black_box(s)).unwrap()))
    });
    group.bench_function("system_file", |b| {
        b.iter(|| black_box(system.simulate(black_box(s)).unwrap()))
    });
    group.finish();
}

fn system(file: &str) -> SystemModel {
    let path = files::data_dir().join("scenarios/systems").join(file);
    let (_, _, system) = files::scenario(&path);
    SystemModel::build(&serde_json::from_value(system).unwrap()).unwrap()
}

fn bench_supply(c: &mut Criterion) {
    let dir = files::data_dir().join("scenarios");
    let (_, _, builtin) = files::scenario(&dir.join("supply_continuous.toml"));
    let builtin = SupplyModel::build(&serde_json::from_value(builtin).unwrap()).unwrap();
    let s = RunSettings {
        t_end_s: 2.0,
        output_times_s: (0..=1000).map(|k| f64::from(k) * 0.002).collect(),
        rtol: 1e-6,
    };
    compare(
        c,
        "supply_run",
        &builtin,
        &system("supply_continuous.toml"),
        &s,
    );
}

fn bench_tracking(c: &mut Criterion) {
    let (_, params) = files::ch4_case(coupled_sim::tracking::Actuator::Semu);
    let builtin = TrackingModel::build(&params).unwrap();
    let s = RunSettings {
        t_end_s: 20.0,
        output_times_s: (0..=2000).map(|k| f64::from(k) * 0.01).collect(),
        rtol: 1e-6,
    };
    let system = system("tracking_semu_continuous.toml");
    compare(c, "ch4_semu_continuous_run", &builtin, &system, &s);
}

fn bench_joints(c: &mut Criterion) {
    let mut group = c.benchmark_group("n_joints_2s");
    group.sample_size(10);
    let s = RunSettings {
        t_end_s: 2.0,
        output_times_s: (0..=400).map(|k| f64::from(k) * 0.005).collect(),
        rtol: 1e-6,
    };
    for n in [1, 4, 16, 64] {
        let model = SystemModel::new(&joints::n_joints(n)).unwrap();
        group.bench_function(format!("{n}"), |b| {
            b.iter(|| black_box(model.simulate(black_box(&s)).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_supply, bench_tracking, bench_joints);
criterion_main!(benches);
