//! Criterion benchmarks of the bundle relations the figures sweep and simulations call:
//! PVR evaluation in each regime, required pressure, free strain, operating-point efficiency
//! and SEMU sizing.
#![allow(clippy::unwrap_used, missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use recruitment::{Bundle, OperatingPoint};
use std::hint::black_box;

fn load() -> Bundle {
    let path = format!(
        "{}/../../data/params/ch3_pvr_bundle.json",
        env!("CARGO_MANIFEST_DIR")
    );
    Bundle::from_json(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn benches(c: &mut Criterion) {
    let bundle = load();
    let all = bundle.all_recruited();
    let p_th = bundle.threshold_pressures_pa()[1];
    c.bench_function("evaluate/pvr_engaged", |b| {
        b.iter(|| bundle.evaluate_pvr(black_box(0.02), black_box(450e3)))
    });
    c.bench_function("evaluate/pvr_lag", |b| {
        b.iter(|| bundle.evaluate_pvr(black_box(0.2), black_box(p_th * 1.2)))
    });
    c.bench_function("solve/required_pressure", |b| {
        b.iter(|| bundle.required_pressure_pa(black_box(0.1), black_box(20.0), &all, 450e3))
    });
    c.bench_function("solve/free_strain", |b| {
        b.iter(|| bundle.free_strain(&all, black_box(450e3)))
    });
    c.bench_function("efficiency/operating_point", |b| {
        let point = OperatingPoint {
            force_n: 20.0,
            stroke_m: 0.01,
        };
        b.iter(|| bundle.operating_efficiency(&all, black_box(point), 450e3))
    });
    c.bench_function("semu/size", |b| {
        b.iter(|| bundle.single_equivalent(black_box(450e3)))
    });
}

criterion_group!(recruitment, benches);
criterion_main!(recruitment);
