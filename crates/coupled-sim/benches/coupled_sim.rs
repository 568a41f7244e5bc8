//! Criterion benchmarks of the coupled models' evaluations: the right-hand side and Jacobian of
//! each scenario's coupled system (model states plus energy ledger) at a representative state
//! (the supply charged and running at the end of fig05's start-up; the robot in the middle of
//! its first step; the Ch. IV AVR load in the middle of a cycle at periodic steady state), and,
//! for the supply, the assembly alone. Whole runs, backend against
//! backend, are in `benches/backends.rs`. Timings are recorded by hand, never asserted.
#![allow(clippy::unwrap_used, missing_docs)]

mod common;

use std::hint::black_box;

use common::{Case, Model};
use coupled_sim::Scenario;
use criterion::{Criterion, criterion_group, criterion_main};
use hybrid_ode::Jacobian;

/// Where each case's evaluations are benchmarked \[s\]: the end of the supply start-up (motor
/// at speed, relief regulating), the middle of the robot's first step (it ends near 3 s), the
/// middle of the Ch. IV cycle (the load near the top of its path).
fn bench_point(case: &Case) -> f64 {
    match case.model {
        Model::Supply { t_end_s, .. } => t_end_s,
        Model::Robot { .. } => 1.0,
        Model::Tracking {
            ref start, t_end_s, ..
        } => 0.5 * (start.t_s + t_end_s),
    }
}

fn bench_coupled(c: &mut Criterion, case: &Case) {
    let (t, x, mode) = case.state_at(bench_point(case));
    let n = x.len();
    case.with_system(|system| {
        let mut dxdt = vec![0.0; n];
        c.bench_function(&format!("rhs/{}/coupled", case.name), |b| {
            b.iter(|| {
                system
                    .rhs(black_box(t), black_box(&x), black_box(&mode), &mut dxdt)
                    .unwrap();
                black_box(&dxdt);
            })
        });
        let mut jac = vec![0.0; n * n];
        c.bench_function(&format!("jacobian/{}/coupled", case.name), |b| {
            b.iter(|| {
                let kind = system
                    .jacobian(black_box(t), black_box(&x), black_box(&mode), &mut jac)
                    .unwrap();
                assert_eq!(kind, Jacobian::Analytic);
                black_box(&jac);
            })
        });
    });
}

/// The supply's assembly alone (no ledger, no scenario), at the same state.
fn bench_supply_assembly(c: &mut Criterion, case: &Case) {
    let Model::Supply { model, .. } = &case.model else {
        return;
    };
    let (t, x, mode) = case.state_at(bench_point(case));
    let assembly = model.assembly();
    let n = assembly.n_states();
    let mut ext = vec![0.0; assembly.n_external()];
    model.scenario().external_inputs(t, &mode, &mut ext);
    let mut dxdt = vec![0.0; n];
    c.bench_function(&format!("rhs/{}/assembly", case.name), |b| {
        b.iter(|| {
            assembly
                .rhs(black_box(t), black_box(&x[..n]), black_box(&ext), &mut dxdt)
                .unwrap();
            black_box(&dxdt);
        })
    });
    let mut jac = vec![0.0; n * n];
    c.bench_function(&format!("jacobian/{}/assembly", case.name), |b| {
        b.iter(|| {
            assembly
                .jacobian(black_box(t), black_box(&x[..n]), black_box(&ext), &mut jac)
                .unwrap();
            black_box(&jac);
        })
    });
}

fn bench_evaluations(c: &mut Criterion) {
    let supply = common::supply_startup();
    bench_coupled(c, &supply);
    bench_supply_assembly(c, &supply);
    bench_coupled(c, &common::robot_climb(1));
    bench_coupled(c, &common::tracking_cycle());
}

criterion_group!(benches, bench_evaluations);
criterion_main!(benches);
