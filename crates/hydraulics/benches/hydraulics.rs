//! Criterion benches of the hydraulic components' right-hand sides, outputs and analytic
//! Jacobians (Table 3 supply near its 689 kPa operating point).
#![allow(clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use hydraulics::{Orifice, OrificeParams, Supply};
use sim_core::{JacobianSink, Subsystem};
use std::hint::black_box;

const TABLE3_JSON: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/params/table3_supply.json"
));

/// Sums the entries so the optimiser cannot drop them.
struct Sum(f64);
impl JacobianSink for Sum {
    fn df_dx(&mut self, _: usize, _: usize, v: f64) {
        self.0 += v;
    }
    fn df_du(&mut self, _: usize, _: usize, v: f64) {
        self.0 += v;
    }
    fn dg_dx(&mut self, _: usize, _: usize, v: f64) {
        self.0 += v;
    }
    fn dg_du(&mut self, _: usize, _: usize, v: f64) {
        self.0 += v;
    }
}

fn bench_block(c: &mut Criterion, name: &str, sub: &dyn Subsystem, x: &[f64], u: &[f64]) {
    let mut dxdt = vec![0.0; x.len()];
    let mut y = vec![0.0; sub.outputs().len()];
    c.bench_function(&format!("rhs/{name}"), |b| {
        b.iter(|| {
            sub.eval_derivatives(0.0, black_box(x), black_box(u), &mut dxdt)
                .unwrap();
            black_box(&dxdt);
        })
    });
    c.bench_function(&format!("outputs/{name}"), |b| {
        b.iter(|| {
            sub.eval_outputs(0.0, black_box(x), black_box(u), &mut y)
                .unwrap();
            black_box(&y);
        })
    });
    c.bench_function(&format!("jacobian/{name}"), |b| {
        b.iter(|| {
            let mut sink = Sum(0.0);
            sub.jacobian(0.0, black_box(x), black_box(u), &mut sink)
                .unwrap();
            black_box(sink.0)
        })
    });
}

fn benches(c: &mut Criterion) {
    let supply = Supply::from_json(TABLE3_JSON).unwrap();
    bench_block(c, "accumulator", supply.accumulator(), &[24e-6], &[1e-6]);
    bench_block(c, "pump", supply.pump(), &[], &[453.0, 689e3]);
    bench_block(c, "relief_valve", supply.relief(), &[], &[692e3]);
    let orifice = Orifice::new(
        OrificeParams {
            discharge_coefficient: 0.7,
            max_area_m2: 1e-6,
            transition_pressure_pa: 1e3,
        },
        supply.fluid(),
    )
    .unwrap();
    bench_block(c, "orifice", &orifice, &[], &[1e5, 0.5]);
    c.bench_function("relations/supply_line", |b| {
        b.iter(|| {
            supply
                .line()
                .evaluate(black_box(689e3), black_box(1.66e-6), black_box(2e-6))
                .unwrap()
        })
    });
}

criterion_group!(hydraulics_benches, benches);
criterion_main!(hydraulics_benches);
