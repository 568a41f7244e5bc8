//! Criterion benchmarks of the single-muscle relations that sit in simulation hot paths
//! (force and friction evaluation) and of the derived quantities the figures sweep.
#![allow(clippy::unwrap_used, missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use fam_model::{Fam, ForceLaw, QuasiStaticRegime};
use std::hint::black_box;

fn load(name: &str) -> Fam {
    let path = format!("{}/../../data/params/{name}", env!("CARGO_MANIFEST_DIR"));
    Fam::from_json(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn benches(c: &mut Criterion) {
    let table3 = load("table3_fam.json");
    let elastic = load("ch3_fam_t3mm.json");
    c.bench_function("force/corrected", |b| {
        b.iter(|| {
            table3
                .force_law()
                .evaluate(black_box(0.1), black_box(689e3))
        })
    });
    c.bench_function("force/elastic_bladder", |b| {
        b.iter(|| {
            elastic
                .force_law()
                .evaluate(black_box(0.1), black_box(450e3))
        })
    });
    let friction = table3.friction().unwrap();
    c.bench_function("friction/dynamic", |b| {
        b.iter(|| {
            friction.force(
                table3.geometry(),
                black_box(0.1),
                black_box(689e3),
                black_box(0.02),
            )
        })
    });
    let act = table3.quasi_static(QuasiStaticRegime::Static);
    c.bench_function("quasi_static/free_strain", |b| {
        b.iter(|| act.free_strain(black_box(689e3)))
    });
    c.bench_function("quasi_static/efficiency", |b| {
        b.iter(|| act.efficiency(black_box(0.1), black_box(689e3)))
    });
}

criterion_group!(fam_model, benches);
criterion_main!(fam_model);
