//! Criterion benches of the motor's right-hand side, outputs and analytic Jacobian (Table 3
//! motor at its 8 V / 689 kPa operating point).
#![allow(clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use dc_motor::DcMotor;
use sim_core::{JacobianSink, Subsystem};
use std::hint::black_box;

const TABLE3_JSON: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/params/table3_motor.json"
));

/// Discards entries but keeps them observable to the optimiser.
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

fn benches(c: &mut Criterion) {
    let motor = DcMotor::from_json(TABLE3_JSON).unwrap();
    let x = [0.556, 453.2];
    let u = [8.0, 2.522e-3];
    c.bench_function("rhs/dc_motor", |b| {
        let mut dxdt = [0.0; 2];
        b.iter(|| {
            motor
                .eval_derivatives(0.0, black_box(&x), black_box(&u), &mut dxdt)
                .unwrap();
            black_box(dxdt)
        })
    });
    c.bench_function("outputs/dc_motor", |b| {
        let mut y = [0.0; 3];
        b.iter(|| {
            motor
                .eval_outputs(0.0, black_box(&x), black_box(&u), &mut y)
                .unwrap();
            black_box(y)
        })
    });
    c.bench_function("jacobian/dc_motor", |b| {
        b.iter(|| {
            let mut sink = Sum(0.0);
            motor
                .jacobian(0.0, black_box(&x), black_box(&u), &mut sink)
                .unwrap();
            black_box(sink.0)
        })
    });
}

criterion_group!(dc_motor_benches, benches);
criterion_main!(dc_motor_benches);
